// Golden-image tests: every case of golden/cases.txt is rendered by the
// peabody executable, as a user runs it, and compared with its reference
// golden/NAME.exr (scenes/golden/README.md says what each scene isolates).
//
// The references are written by scripts/update-golden only, never here: a
// test that could rewrite its own expectation would pass whatever the
// renderer did. A failing case keeps its render and a diff image in the build
// tree's golden-diffs/ folder and names the worst pixel.
#include <gtest/gtest.h>

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>
#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>
#include <vector>

#include "support/test_support.h"

namespace fs = std::filesystem;
using peabody::test::run_peabody;
using peabody::test::TempDir;

namespace {

// ---------------------------------------------------------------- thresholds
//
// A render is a pure function of (frame, pixel, sample) and the scene, so on
// the machine that wrote the references the images match bit for bit. The
// thresholds leave room only for what may honestly differ on another machine:
// Embree picks SSE, AVX or AVX2 kernels at run time, and they round the
// ray-triangle test differently, so a primary or shadow ray that grazes an
// edge within float rounding may hit on one machine and miss on another. Do
// not raise them to make a test pass: find out why the render changed.

// Per value (any of R, G, B, A): a difference above this counts as a failing
// pixel. The references are half floats, whose step is 2^-10 (0.00098) for
// values in [1, 2) and smaller below (no value here reaches 2); a few float
// ulps of difference in the shading can round a value to the neighbouring
// half, so this allows exactly one step at the top of the range and a few
// below. A real change is larger: 3% more ambient on the shadowed floor of
// shadow.env (0.048) already moves it by 0.0016.
constexpr float kPerValueThreshold = 0.001f;

// Failing pixels allowed, as a fraction of the image: 0.1%, 19 pixels at
// 160x120. Pixels whose samples graze a silhouette or a shadow edge within
// float rounding are rare (a sample has to land within about 1e-7 of the
// scene's size from an edge: well under one per image), whereas a real change
// touches a whole edge or area. Measured: moving concave_face.env's light by
// 1 cm fails 499 pixels, 3% more floor ambient in shadow.env 10263, the sharp
// highlight's glossiness 80 -> 70 in attributes.env 45.
constexpr double kMaxFailingFraction = 0.001;

// Hard cap on any one value, failing the case even if it is the only one:
// one flipped sample of `spp` changes a pixel by at most the brightest value
// in the image divided by spp (the values are not negative), and alpha by
// 1/spp; a larger difference in a single pixel means more than one sample
// changed, or the shading did (a highlight or a node colour, say). The
// brightest value of the reference sets it: at most 1.22 in these scenes, so
// about 0.078 at 16 spp.
double hard_cap(double brightest, int spp) { return kPerValueThreshold + std::max(brightest, 1.0) / spp; }

// ---------------------------------------------------------------- the cases

struct GoldenCase {
    std::string name;   // golden/NAME.exr
    std::string scene;  // under scenes/
    std::string res;    // WIDTHxHEIGHT
    int spp = 0;
    std::string frame;  // empty: the "flags" line's
};

void PrintTo(const GoldenCase& c, std::ostream* os) { *os << c.name; }

struct CaseList {
    std::vector<std::string> flags;  // for every render, from "flags ..." lines
    std::vector<GoldenCase> cases;
    std::vector<std::string> problems;  // lines that could not be read
};

fs::path golden_dir() { return PEABODY_GOLDEN; }
fs::path cases_file() { return golden_dir() / "cases.txt"; }
fs::path reference_of(const GoldenCase& c) { return golden_dir() / (c.name + ".exr"); }

std::vector<std::string> words(const std::string& line) {
    std::istringstream in(line.substr(0, line.find('#')));
    std::vector<std::string> out;
    for (std::string w; in >> w;) out.push_back(w);
    return out;
}

// Reads golden/cases.txt, the settings scripts/update-golden renders with:
// "name scene res spp [frame]" per case, "flags ..." for every case, '#'
// comments. A frame, when given, comes after the flags, so it is the one used.
CaseList read_case_list(const fs::path& path) {
    CaseList list;
    std::ifstream in(path);
    if (!in) {
        list.problems.push_back(fmt::format("cannot read {}", path.string()));
        return list;
    }
    static const std::regex kName("[A-Za-z0-9_]+"), kRes("[0-9]+x[0-9]+");
    std::set<std::string> names;
    int number = 0;
    for (std::string line; std::getline(in, line);) {
        ++number;
        const std::vector<std::string> w = words(line);
        if (w.empty()) continue;
        if (w[0] == "flags") {
            list.flags.insert(list.flags.end(), w.begin() + 1, w.end());
            continue;
        }
        const std::string where = fmt::format("{}:{}", path.string(), number);
        auto whole = [](const std::string& t) { return !t.empty() && t.find_first_not_of("0123456789") == std::string::npos; };
        if ((w.size() != 4 && w.size() != 5) || !std::regex_match(w[0], kName) || !std::regex_match(w[2], kRes) ||
            !whole(w[3]) || std::stoi(w[3]) < 1 || (w.size() == 5 && !whole(w[4]))) {
            list.problems.push_back(
                fmt::format("{}: expected 'name scene WIDTHxHEIGHT spp [frame]', got '{}'", where, line));
            continue;
        }
        if (!names.insert(w[0]).second) {
            list.problems.push_back(fmt::format("{}: case '{}' is listed twice", where, w[0]));
            continue;
        }
        list.cases.push_back(GoldenCase{w[0], w[1], w[2], std::stoi(w[3]), w.size() == 5 ? w[4] : std::string()});
    }
    return list;
}

const CaseList& case_list() {
    static const CaseList list = read_case_list(cases_file());
    return list;
}

// ---------------------------------------------------------------- rendering

// The build tree's folder for what failing cases leave behind; next to the
// peabody executable, never in the source tree.
fs::path kept_dir() { return fs::path(PEABODY_EXE).parent_path() / "golden-diffs"; }

// What a previous failing run left for this case, so the folder only ever
// shows the current failures.
void forget_kept(const GoldenCase& c) {
    for (const char* suffix : {".actual.exr", ".actual.png", ".diff.exr", ".diff.png"})
        fs::remove(kept_dir() / (c.name + suffix));
}

fs::path keep(const fs::path& file, const std::string& name) {
    fs::create_directories(kept_dir());
    const fs::path to = kept_dir() / name;
    fs::copy_file(file, to, fs::copy_options::overwrite_existing);
    return to;
}

// The render command of a case, exactly as scripts/update-golden runs it,
// writing `out` (whose extension picks the format).
std::vector<std::string> render_args(const GoldenCase& c, const fs::path& out) {
    std::vector<std::string> args = {"render", (fs::path(PEABODY_SCENES) / c.scene).string(), "-o", out.string(),
                                     "--res",  c.res, "--spp", std::to_string(c.spp), "-q"};
    args.insert(args.end(), case_list().flags.begin(), case_list().flags.end());
    if (!c.frame.empty()) args.insert(args.end(), {"--frame", c.frame});
    return args;
}

// Keeps a failing case's render, and renders it again as a display-referred
// PNG for people to look at (best effort: only on failure, so a display
// problem, say a broken $OCIO, cannot fail a case that matches). Returns
// the names kept, for the message.
std::string keep_render(const GoldenCase& c, const fs::path& exr) {
    const fs::path kept = keep(exr, c.name + ".actual.exr");
    const fs::path png = kept_dir() / (c.name + ".actual.png");
    const peabody::test::RunResult r = run_peabody(render_args(c, png));
    if (r.exit_code != 0) return fmt::format("{} (no PNG: {})", kept.string(), r.err);
    return fmt::format("{}, {}", kept.string(), png.filename().string());
}

// ---------------------------------------------------------------- comparing

std::string pixel_text(const OIIO::ImageBuf& image, int x, int y) {
    std::vector<float> v(static_cast<size_t>(image.nchannels()));
    image.getpixel(x, y, v.data(), image.nchannels());
    std::string s;
    for (size_t c = 0; c < v.size(); ++c)
        s += fmt::format("{}{}={:.5f}", s.empty() ? "" : " ", image.spec().channel_name(static_cast<int>(c)), v[c]);
    return s;
}

double brightest_value(const OIIO::ImageBuf& image) {
    const OIIO::ImageBufAlgo::PixelStats stats = OIIO::ImageBufAlgo::computePixelStats(image);
    return stats.max.empty() ? 0.0 : *std::max_element(stats.max.begin(), stats.max.end());
}

// Where a case fails, at a glance: black where every value of the pixel is
// within the per-value threshold, else from 0.25 (just beyond it) to 1 (at or
// beyond the hard cap).
OIIO::ImageBuf failure_map(const OIIO::ImageBuf& diff, double cap) {
    const OIIO::ImageSpec& ds = diff.spec();
    OIIO::ImageBuf map(OIIO::ImageSpec(ds.width, ds.height, 1, OIIO::TypeDesc::FLOAT));
    std::vector<float> v(static_cast<size_t>(ds.nchannels));
    for (int y = 0; y < ds.height; ++y)
        for (int x = 0; x < ds.width; ++x) {
            diff.getpixel(x, y, v.data(), ds.nchannels);
            const float worst = *std::max_element(v.begin(), v.end());
            const float shade = worst <= kPerValueThreshold ? 0.0f
                                                            : 0.25f + 0.75f * std::min(1.0f, worst / static_cast<float>(cap));
            map.setpixel(x, y, &shade, 1);
        }
    return map;
}

// Writes |rendered - reference| as EXR (the magnitudes, per channel) and the
// failure map as PNG; returns their names for the message.
std::string write_diff(const GoldenCase& c, const OIIO::ImageBuf& got, const OIIO::ImageBuf& ref, double cap) {
    fs::create_directories(kept_dir());
    const OIIO::ImageBuf diff = OIIO::ImageBufAlgo::absdiff(got, ref);
    const OIIO::ImageBuf map = failure_map(diff, cap);
    const fs::path exr = kept_dir() / (c.name + ".diff.exr"), png = kept_dir() / (c.name + ".diff.png");
    std::string problems;
    if (!diff.write(exr.string())) problems += " (" + diff.geterror() + ")";
    if (!map.write(png.string(), OIIO::TypeDesc::UINT8)) problems += " (" + map.geterror() + ")";
    return fmt::format("{} (|rendered - reference|), {} (white: failing, by how much){}", exr.filename().string(),
                       png.filename().string(), problems);
}

class GoldenImage : public ::testing::TestWithParam<GoldenCase> {};

TEST_P(GoldenImage, MatchesReference) {
    const GoldenCase& c = GetParam();
    forget_kept(c);
    TempDir tmp;
    const fs::path exr = tmp.path() / (c.name + ".exr");
    const peabody::test::RunResult r = run_peabody(render_args(c, exr));
    ASSERT_EQ(r.exit_code, 0) << "peabody render of scenes/" << c.scene << " failed:\n" << r.err;
    // A golden scene checks clean (--werror); a warning now means it no
    // longer says what its reference shows.
    EXPECT_EQ(r.err, "") << "scenes/" << c.scene << " renders with warnings";

    const fs::path reference = reference_of(c);
    if (!fs::exists(reference)) {
        FAIL() << fmt::format("{} is missing: run scripts/update-golden (it renders every case of golden/cases.txt)"
                              "; this render is kept as {}",
                              reference.string(), keep_render(c, exr));
    }

    OIIO::ImageBuf got(exr.string()), ref(reference.string());
    ASSERT_TRUE(got.read(0, 0, true, OIIO::TypeDesc::FLOAT)) << got.geterror();
    ASSERT_TRUE(ref.read(0, 0, true, OIIO::TypeDesc::FLOAT)) << ref.geterror();
    const OIIO::ImageSpec &gs = got.spec(), &rs = ref.spec();
    ASSERT_TRUE(gs.width == rs.width && gs.height == rs.height && gs.channelnames == rs.channelnames)
        << fmt::format("{} is {}x{} with channels {}, the render {}x{} with {}: golden/cases.txt changed since "
                       "the reference was written; run scripts/update-golden {}",
                       reference.string(), rs.width, rs.height, fmt::join(rs.channelnames, ","), gs.width, gs.height,
                       fmt::join(gs.channelnames, ","), c.name);

    const OIIO::ImageBufAlgo::CompareResults cmp =
        OIIO::ImageBufAlgo::compare(got, ref, kPerValueThreshold, kPerValueThreshold);
    // (cmp.error is also set when any value fails the threshold: OIIO 2.4
    // reports "not equal" there, so real errors are read from the buffers.)
    ASSERT_FALSE(got.has_error() || ref.has_error()) << "compare: " << got.geterror() << ref.geterror();
    const auto pixels = static_cast<OIIO::imagesize_t>(rs.width) * rs.height;
    const auto allowed = static_cast<OIIO::imagesize_t>(kMaxFailingFraction * static_cast<double>(pixels));
    const double cap = hard_cap(brightest_value(ref), c.spp);
    if (cmp.nfail <= allowed && cmp.maxerror <= cap) return;

    const std::string kept = keep_render(c, exr);
    const std::string diffs = write_diff(c, got, ref, cap);
    ADD_FAILURE() << fmt::format(
        "{}: {} of {} pixels ({:.3f}%) differ by more than {} in some channel (allowed: {}, {}%); the largest "
        "difference is {:.5f} (cap {:.4f}), in channel {} of pixel (x={}, y={}):\n"
        "  rendered  {}\n  reference {}\n"
        "Kept: {}, and in the same folder {}\n"
        "If the change is intended, look at it and run scripts/update-golden {}",
        reference.string(), cmp.nfail, pixels, 100.0 * static_cast<double>(cmp.nfail) / static_cast<double>(pixels),
        kPerValueThreshold, allowed, 100 * kMaxFailingFraction, cmp.maxerror, cap, rs.channel_name(cmp.maxc),
        cmp.maxx, cmp.maxy, pixel_text(got, cmp.maxx, cmp.maxy), pixel_text(ref, cmp.maxx, cmp.maxy),
        kept, diffs, c.name);
}

// Numbered instances, printed by name (PrintTo): CMake's test discovery then
// names each ctest entry golden_test.Scenes/GoldenImage.MatchesReference/NAME.
INSTANTIATE_TEST_SUITE_P(Scenes, GoldenImage, ::testing::ValuesIn(case_list().cases));
// With an unreadable case list there are no cases; GoldenCases.ListIsReadable
// then fails and says why.
GTEST_ALLOW_UNINSTANTIATED_PARAMETERIZED_TEST(GoldenImage);

// ---------------------------------------------------------------- the list

TEST(GoldenCases, ListIsReadable) {
    const CaseList& list = case_list();
    EXPECT_TRUE(list.problems.empty()) << fmt::format("{}", fmt::join(list.problems, "\n"));
    EXPECT_FALSE(list.cases.empty()) << cases_file().string() << " lists no case";
}

TEST(GoldenCases, EveryCaseHasAReference) {
    std::vector<std::string> missing;
    for (const GoldenCase& c : case_list().cases)
        if (!fs::exists(reference_of(c))) missing.push_back(reference_of(c).filename().string());
    EXPECT_TRUE(missing.empty()) << fmt::format("missing in {}: {}; run scripts/update-golden to render them",
                                                golden_dir().string(), fmt::join(missing, ", "));
}

TEST(GoldenCases, EveryCaseSceneExists) {
    for (const GoldenCase& c : case_list().cases)
        EXPECT_TRUE(fs::exists(fs::path(PEABODY_SCENES) / c.scene)) << c.name << ": no scene scenes/" << c.scene;
}

// A golden scene without a case would never be compared.
TEST(GoldenCases, EveryGoldenSceneHasACase) {
    std::set<std::string> listed;
    for (const GoldenCase& c : case_list().cases) listed.insert(c.scene);
    for (const auto& entry : fs::directory_iterator(fs::path(PEABODY_SCENES) / "golden"))
        if (entry.path().extension() == ".env") {
            EXPECT_TRUE(listed.count("golden/" + entry.path().filename().string()))
                << "scenes/golden/" << entry.path().filename().string() << " has no line in " << cases_file().string();
        }
}

// A reference without a case is stale: nothing compares against it.
TEST(GoldenCases, EveryReferenceHasACase) {
    std::set<std::string> names;
    for (const GoldenCase& c : case_list().cases) names.insert(c.name + ".exr");
    for (const auto& entry : fs::directory_iterator(golden_dir()))
        if (entry.path().extension() == ".exr") {
            EXPECT_TRUE(names.count(entry.path().filename().string()))
                << entry.path().string() << " is no case of " << cases_file().string() << "; remove it";
        }
}

}  // namespace
