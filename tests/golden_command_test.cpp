// `peabody golden record` and `peabody golden check` (docs/golden.md), run
// as a user runs them, on a small copy of scenes/golden/shadow.env: a block,
// its shadow on a floor, one white light.
#include <gtest/gtest.h>

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>
#include <fmt/format.h>

#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <regex>


#include "core/version.h"
#include "render/embree_device.h"
#include "support/test_support.h"

namespace fs = std::filesystem;
using peabody::test::read_text;
using peabody::test::RunResult;
using peabody::test::run_peabody;
using peabody::test::TempDir;

namespace {

// The golden scene's files copied into `dir`, with `edit` applied to the
// environment's text, so a test can change the scene without touching
// scenes/.
fs::path copy_shadow_scene(const fs::path& dir, const std::string& from = {}, const std::string& to = {}) {
    fs::create_directories(dir);
    const fs::path source = fs::path(PEABODY_SCENES) / "golden";
    for (const char* psurf : {"floor.pss", "block.pss"}) fs::copy_file(source / psurf, dir / psurf);
    std::string text = read_text(source / "shadow.env");
    if (!from.empty()) {
        const size_t at = text.find(from);
        EXPECT_NE(at, std::string::npos) << from;
        if (at != std::string::npos) text.replace(at, from.size(), to);
    }
    std::ofstream(dir / "shadow.env") << text;
    return dir / "shadow.env";
}

// The light moved 10 cm to the right: every lit pixel's shading changes.
const char* kLight = "location = trans(-100cm,180cm,-60cm);";
const char* kMovedLight = "location = trans(-90cm,180cm,-60cm);";
// A millimetre: within the default thresholds, not exact.
const char* kNudgedLight = "location = trans(-100.1cm,180cm,-60cm);";

// The rule line of a check on the machine that recorded the golden: the
// version from Embree's headers (the library loaded is the same package).
std::string exact_rule() {
    return fmt::format("rule: exact, every pixel the same (recorded with peabody {}, Embree {} ({} kernels), as here)\n",
                       peabody::kVersion, peabody::embree_build().version, peabody::embree_build().isa);
}

struct Fixture {
    TempDir tmp;
    fs::path scene = copy_shadow_scene(tmp.path() / "scene");
    fs::path golden = tmp.path() / "golden" / "shadow";
    fs::path report = tmp.path() / "report";

    // Frame 3 unless `extra` names the frames.
    RunResult record(std::vector<std::string> extra = {}) const {
        std::vector<std::string> args = {"golden", "record", scene.string(), "--dir", golden.string(),
                                         "--res",  "40x30",  "--spp",        "4"};
        if (std::find(extra.begin(), extra.end(), "--frames") == extra.end()) args.insert(args.end(), {"--frame", "3"});
        args.insert(args.end(), extra.begin(), extra.end());
        return run_peabody(args);
    }
    RunResult check(std::vector<std::string> extra = {}) const {
        std::vector<std::string> args = {"golden", "check", "--dir", golden.string(), "--report", report.string()};
        args.insert(args.end(), extra.begin(), extra.end());
        return run_peabody(args);
    }
};

std::string manifest_path(const Fixture& f) { return (f.golden / "manifest.json").string(); }

double brightest(const fs::path& exr) {
    OIIO::ImageBuf image(exr.string());
    const auto stats = OIIO::ImageBufAlgo::computePixelStats(image);
    return *std::max_element(stats.max.begin(), stats.max.end());
}

void replace_in_file(const std::string& path, const std::string& from, const std::string& to) {
    std::string text = read_text(path);
    const size_t at = text.find(from);
    ASSERT_NE(at, std::string::npos) << from << " not in " << text;
    text.replace(at, from.size(), to);
    std::ofstream(path) << text;
}

TEST(GoldenRecord, WritesTheManifestAndTheFrames) {
    Fixture f;
    const RunResult r = f.record();
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(r.err, "");
    ASSERT_TRUE(fs::exists(f.golden / "frame.0003.exr"));
    // The default hard cap is value + max(brightest, 1) / spp; no value of
    // this scene passes 1 (alpha is 1; checked), so 0.001 + 1/4.
    ASSERT_LE(brightest(f.golden / "frame.0003.exr"), 1.0);
    const std::string scene = fs::relative(f.scene, f.golden).generic_string();
    EXPECT_EQ(scene, "../../scene/shadow.env");
    EXPECT_EQ(read_text(manifest_path(f)), fmt::format(R"({{
  "format": 1,
  "peabody": "{}",
  "embree": "{}",
  "embree_isa": "{}",
  "scene": "../../scene/shadow.env",
  "render": {{
    "res": "40x30",
    "spp": 4,
    "fps": 24.0,
    "falloff": "none",
    "float": false
  }},
  "frames": "3",
  "files": "frame.####.exr",
  "thresholds": {{
    "value": 0.001,
    "failing_fraction": 0.001,
    "max_error": 0.251
  }}
}}
)",
                                                       peabody::kVersion, peabody::embree_build().version, peabody::embree_build().isa));
    // Only the frame and the manifest: no scratch folder left behind.
    EXPECT_EQ(std::distance(fs::directory_iterator(f.golden), fs::directory_iterator()), 2);
}

TEST(GoldenRecord, FlagsSetTheThresholds) {
    Fixture f;
    ASSERT_EQ(f.record({"--value", "0.01", "--failing-fraction", "0.5", "--max-error", "2"}).exit_code, 0);
    const std::string m = read_text(manifest_path(f));
    EXPECT_NE(m.find(R"("value": 0.01,)"), std::string::npos) << m;
    EXPECT_NE(m.find(R"("failing_fraction": 0.5,)"), std::string::npos) << m;
    EXPECT_NE(m.find(R"("max_error": 2.0)"), std::string::npos) << m;
}

TEST(GoldenCheck, PassesOnTheSameSceneWithATable) {
    Fixture f;
    ASSERT_EQ(f.record({"-t", "2"}).exit_code, 0);
    // Another thread count: the pixels are the same, the error exactly 0.
    const RunResult r = f.check({"-t", "1"});
    EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
    EXPECT_EQ(r.err, "");
    // 0.1% of 40 x 30 = 1.2 pixels: 1 may fail.
    EXPECT_EQ(r.out, fmt::format("golden check {}: 1 frame of {}, 40x30, 4 spp\n"
                                 "{}"
                                 "   frame   max error    failing  verdict\n"
                                 "       3     0.00000     0.000%  pass\n"
                                 "all 1 frame pass\n"
                                 "report: {}\n",
                                 f.golden.string(), (f.golden / "../../scene/shadow.env").lexically_normal().string(),
                                 exact_rule(), (f.report / "index.html").string()));
    const std::string html = read_text(f.report / "index.html");
    EXPECT_NE(html.find("all 1 frame pass"), std::string::npos);
    EXPECT_EQ(html.find("<img"), std::string::npos) << "a passing frame needs no pictures";
    // Only the report: the new renders of passing frames are not kept.
    EXPECT_EQ(std::distance(fs::directory_iterator(f.report), fs::directory_iterator()), 1);
}

TEST(GoldenCheck, AChangedSceneFailsWithDifferenceImagesAndAReport) {
    Fixture f;
    ASSERT_EQ(f.record().exit_code, 0);
    const fs::path changed = copy_shadow_scene(f.tmp.path() / "changed", kLight, kMovedLight);
    const RunResult r = f.check({changed.string()});
    EXPECT_EQ(r.exit_code, 1) << r.out << r.err;
    EXPECT_NE(r.out.find("note: checking " + changed.string() + " against frames recorded from"), std::string::npos)
        << r.out;
    // Recorded here: the exact rule, so every differing pixel fails.
    EXPECT_NE(r.out.find(exact_rule()), std::string::npos) << r.out;
    const std::regex row(R"(\n       3     ([0-9.]+)  +([0-9.]+)%  FAIL: ([0-9]+) pixels past 0 \(0 allowed\); max error ([0-9.]+) > 0 at x=[0-9]+ y=[0-9]+ [RGBA]\n)");
    std::smatch m;
    ASSERT_TRUE(std::regex_search(r.out, m, row)) << r.out;
    EXPECT_NE(r.out.find("1 of 1 frame failed\n"), std::string::npos) << r.out;

    for (const char* file : {"frame.0003.reference.png", "frame.0003.new.png", "frame.0003.diff.png",
                             "frame.0003.diff.exr", "frame.0003.new.exr", "index.html"})
        EXPECT_TRUE(fs::exists(f.report / file)) << file;
    // The difference image is |new - reference|, channel by channel.
    OIIO::ImageBuf ref((f.golden / "frame.0003.exr").string()), got((f.report / "frame.0003.new.exr").string()),
        diff((f.report / "frame.0003.diff.exr").string());
    ASSERT_TRUE(ref.read(0, 0, true, OIIO::TypeDesc::FLOAT) && got.read(0, 0, true, OIIO::TypeDesc::FLOAT) &&
                diff.read(0, 0, true, OIIO::TypeDesc::FLOAT));
    ASSERT_EQ(diff.spec().width, 40);
    ASSERT_EQ(diff.spec().height, 30);
    double largest = 0;
    long failing = 0;
    for (int y = 0; y < 30; ++y)
        for (int x = 0; x < 40; ++x) {
            float a[4], b[4], d[4];
            ref.getpixel(x, y, a, 4);
            got.getpixel(x, y, b, 4);
            diff.getpixel(x, y, d, 4);
            bool fails = false;
            for (int c = 0; c < 4; ++c) {
                EXPECT_FLOAT_EQ(d[c], std::abs(b[c] - a[c]));
                largest = std::max(largest, static_cast<double>(d[c]));
                fails |= d[c] > 0;
            }
            failing += fails;
        }
    // The table's numbers are the images' own.
    EXPECT_EQ(std::stol(m[3]), failing);
    EXPECT_NEAR(std::stod(m[4]), largest, 1e-4);
    EXPECT_GT(failing, 1);
    // Failing pixels are red in the picture, the rest grey.
    OIIO::ImageBuf picture((f.report / "frame.0003.diff.png").string());
    ASSERT_TRUE(picture.read());
    EXPECT_EQ(picture.spec().width, 40);
    EXPECT_EQ(picture.spec().nchannels, 3);
    // Under the exact rule there is no cap: a failing pixel's red runs from
    // 0.35 (a difference just past 0) to 1 at the frame's largest difference,
    // in proportion, so a small change looks smaller than a large one.
    for (int y = 0; y < 30; ++y)
        for (int x = 0; x < 40; ++x) {
            float d[4], rgb[3];
            diff.getpixel(x, y, d, 4);
            const double worst = std::max({d[0], d[1], d[2], d[3]});
            if (worst <= 0) continue;
            picture.getpixel(x, y, rgb, 3);
            EXPECT_NEAR(rgb[0], 0.35 + 0.65 * worst / largest, 1.0 / 255) << x << " " << y;
            EXPECT_EQ(rgb[1], 0.0f);
        }
    const std::string html = read_text(f.report / "index.html");
    for (const char* img : {R"(<img src="frame.0003.reference.png")", R"(<img src="frame.0003.new.png")",
                            R"(<img src="frame.0003.diff.png")"})
        EXPECT_NE(html.find(img), std::string::npos) << img;
    EXPECT_NE(html.find("<title>golden check " + f.golden.string() + ": FAIL</title>"), std::string::npos);
}

TEST(GoldenCheck, TheReportIsTheSameEveryRun) {
    Fixture f;
    ASSERT_EQ(f.record().exit_code, 0);
    const fs::path changed = copy_shadow_scene(f.tmp.path() / "changed", kLight, kMovedLight);
    ASSERT_EQ(f.check({changed.string()}).exit_code, 1);
    const std::string html = read_text(f.report / "index.html"), diff = read_text(f.report / "frame.0003.diff.png");
    ASSERT_EQ(f.check({changed.string(), "-t", "1"}).exit_code, 1);
    EXPECT_EQ(read_text(f.report / "index.html"), html);
    EXPECT_EQ(read_text(f.report / "frame.0003.diff.png"), diff);
    // A later passing check clears the failing run's pictures.
    ASSERT_EQ(f.check().exit_code, 0);
    EXPECT_FALSE(fs::exists(f.report / "frame.0003.diff.png"));
}

// An instruction set Embree has kernels for, other than this machine's: a
// manifest as another machine would record it.
std::string other_isa() { return peabody::embree_build().isa == "SSE2" ? "AVX2" : "SSE2"; }

TEST(GoldenCheck, ThresholdsComeFromTheManifest) {
    Fixture f;
    ASSERT_EQ(f.record().exit_code, 0);
    const fs::path changed = copy_shadow_scene(f.tmp.path() / "changed", kLight, kMovedLight);
    ASSERT_EQ(f.check({changed.string()}).exit_code, 1);
    // As if recorded on a machine with other Embree kernels: the thresholds
    // apply, and these let everything pass.
    replace_in_file(manifest_path(f), fmt::format(R"("embree_isa": "{}")", peabody::embree_build().isa),
                    fmt::format(R"("embree_isa": "{}")", other_isa()));
    replace_in_file(manifest_path(f), R"("failing_fraction": 0.001)", R"("failing_fraction": 1.0)");
    replace_in_file(manifest_path(f), R"("max_error": 0.251)", R"("max_error": 10.0)");
    const RunResult r = f.check({changed.string()});
    EXPECT_EQ(r.exit_code, 0) << r.out;
    EXPECT_NE(r.out.find("thresholds: value 0.001, failing 100% (1200 pixels of 1200), max error 10\n"), std::string::npos)
        << r.out;
}

// Where the golden was recorded with this peabody, this Embree and the same
// Embree kernels, renders are bit-identical: a change the thresholds would
// absorb fails. Recorded elsewhere (another ISA, another Embree), or by a
// manifest that does not say, the thresholds apply, and the table says
// which rule it used and why.
TEST(GoldenCheck, ExactWhereRecordedAlikeWithinThresholdsElsewhere) {
    Fixture f;
    ASSERT_EQ(f.record().exit_code, 0);
    const fs::path nudged = copy_shadow_scene(f.tmp.path() / "nudged", kLight, kNudgedLight);
    const RunResult exact = f.check({nudged.string()});
    EXPECT_EQ(exact.exit_code, 1) << exact.out;
    EXPECT_NE(exact.out.find(exact_rule()), std::string::npos) << exact.out;
    EXPECT_NE(exact.out.find("pixels past 0 (0 allowed); max error "), std::string::npos) << exact.out;
    EXPECT_EQ(exact.out.find("thresholds: "), std::string::npos) << exact.out;

    const std::string isa = peabody::embree_build().isa;
    replace_in_file(manifest_path(f), fmt::format(R"("embree_isa": "{}")", isa),
                    fmt::format(R"("embree_isa": "{}")", other_isa()));
    const RunResult elsewhere = f.check({nudged.string()});
    EXPECT_EQ(elsewhere.exit_code, 0) << elsewhere.out;
    EXPECT_NE(elsewhere.out.find(fmt::format(
                  "rule: within thresholds (recorded with peabody {0}, Embree {1} ({3} kernels); here peabody {0}, "
                  "Embree {1} ({2} kernels))\nthresholds: value 0.001, failing 0.1% (1 pixel of 1200), max error 0.251\n",
                  peabody::kVersion, peabody::embree_build().version, isa, other_isa())),
              std::string::npos)
        << elsewhere.out;

    // A manifest from before the Embree build was recorded.
    std::string text = read_text(manifest_path(f));
    text = std::regex_replace(text, std::regex(R"(  "embree(_isa)?": "[^"]*",\n)"), "");
    std::ofstream(manifest_path(f)) << text;
    const RunResult unsaid = f.check({nudged.string()});
    EXPECT_EQ(unsaid.exit_code, 0) << unsaid.out;
    EXPECT_NE(unsaid.out.find("rule: within thresholds (the manifest does not say which Embree recorded it; peabody "
                              "golden record adds it)\n"),
              std::string::npos)
        << unsaid.out;
    // ... by another peabody: said too.
    replace_in_file(manifest_path(f), fmt::format(R"("peabody": "{}")", peabody::kVersion), R"("peabody": "0.0.1")");
    const RunResult older = f.check({nudged.string()});
    EXPECT_NE(older.out.find(fmt::format("rule: within thresholds (the manifest does not say which Embree recorded it; "
                                         "peabody golden record adds it; recorded by peabody 0.0.1, this is peabody {})\n",
                                         peabody::kVersion)),
              std::string::npos)
        << older.out;
}

TEST(GoldenCheck, AMissingReferenceFails) {
    Fixture f;
    ASSERT_EQ(f.record().exit_code, 0);
    fs::remove(f.golden / "frame.0003.exr");
    const RunResult r = f.check();
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_NE(r.out.find(fmt::format("       3           -          -  FAIL: no reference {}\n",
                                     (f.golden / "frame.0003.exr").string())),
              std::string::npos)
        << r.out;
    EXPECT_TRUE(fs::exists(f.report / "frame.0003.new.exr"));
}

TEST(GoldenRecord, AgainKeepsTheSettingsAndDropsFramesNoLongerListed) {
    Fixture f;
    ASSERT_EQ(f.record({"--frames", "1-3"}).exit_code, 0);
    for (const char* name : {"frame.0001.exr", "frame.0002.exr", "frame.0003.exr"})
        ASSERT_TRUE(fs::exists(f.golden / name)) << name;
    const RunResult r = run_peabody({"golden", "record", "--dir", f.golden.string(), "--frames", "2", "-q"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(r.out, "");
    EXPECT_FALSE(fs::exists(f.golden / "frame.0001.exr"));
    EXPECT_TRUE(fs::exists(f.golden / "frame.0002.exr"));
    EXPECT_FALSE(fs::exists(f.golden / "frame.0003.exr"));
    const std::string m = read_text(manifest_path(f));
    EXPECT_NE(m.find(R"("frames": "2")"), std::string::npos) << m;
    EXPECT_NE(m.find(R"("res": "40x30")"), std::string::npos) << m;
    EXPECT_NE(m.find(R"("spp": 4)"), std::string::npos) << m;
    EXPECT_EQ(f.check().exit_code, 0);
}

// Re-recording with one setting changed keeps a max_error set by hand (in
// the manifest, or with --max-error), whatever else changes; a computed one
// follows the new settings: value + max(brightest, 1) / spp, here 0.001 + 1/8.
TEST(GoldenRecord, AgainKeepsAHandSetMaxErrorAndRecomputesTheDefault) {
    Fixture f;
    ASSERT_EQ(f.record().exit_code, 0);
    replace_in_file(manifest_path(f), R"("max_error": 0.251)", R"("max_error": 0.5)");
    const std::string scene = (f.golden / "../../scene/shadow.env").lexically_normal().string();
    const RunResult r = run_peabody({"golden", "record", "--dir", f.golden.string(), "--spp", "8"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(r.err, "");
    EXPECT_EQ(r.out, fmt::format("recorded 1 frame (3) of {} at 40x30, 8 spp into {}\n"
                                 "thresholds: value 0.001, failing fraction 0.001, max error 0.5 (set by hand: kept)\n",
                                 scene, manifest_path(f)));
    std::string m = read_text(manifest_path(f));
    EXPECT_NE(m.find(R"("spp": 8)"), std::string::npos) << m;
    EXPECT_NE(m.find(R"("max_error": 0.5)"), std::string::npos) << m;
    // A new value threshold does not move it either.
    ASSERT_EQ(run_peabody({"golden", "record", "--dir", f.golden.string(), "--value", "0.01", "-q"}).exit_code, 0);
    m = read_text(manifest_path(f));
    EXPECT_NE(m.find(R"("value": 0.01,)"), std::string::npos) << m;
    EXPECT_NE(m.find(R"("max_error": 0.5)"), std::string::npos) << m;

    // The default, computed by record: recomputed for the new spp.
    Fixture g;
    ASSERT_EQ(g.record().exit_code, 0);
    ASSERT_NE(read_text(manifest_path(g)).find(R"("max_error": 0.251)"), std::string::npos);
    const RunResult again = run_peabody({"golden", "record", "--dir", g.golden.string(), "--spp", "8"});
    ASSERT_EQ(again.exit_code, 0) << again.err;
    EXPECT_NE(again.out.find("thresholds: value 0.001, failing fraction 0.001, max error 0.126\n"), std::string::npos)
        << again.out;
    m = read_text(manifest_path(g));
    EXPECT_NE(m.find(R"("max_error": 0.126)"), std::string::npos) << m;
    // And again for a new value: 0.01 + 1/8.
    ASSERT_EQ(run_peabody({"golden", "record", "--dir", g.golden.string(), "--value", "0.01", "-q"}).exit_code, 0);
    m = read_text(manifest_path(g));
    EXPECT_NE(m.find(R"("max_error": 0.135)"), std::string::npos) << m;
    EXPECT_EQ(g.check().exit_code, 0);
}

TEST(GoldenRecord, AFailedRenderLeavesTheGoldenAsItWas) {
    Fixture f;
    ASSERT_EQ(f.record().exit_code, 0);
    const std::string manifest = read_text(manifest_path(f)), frame = read_text(f.golden / "frame.0003.exr");
    const fs::path broken = copy_shadow_scene(f.tmp.path() / "broken", "color = (1,1,1);", "color = (1,1);");
    const RunResult r = run_peabody({"golden", "record", broken.string(), "--dir", f.golden.string()});
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.err.find("error:"), std::string::npos) << r.err;
    EXPECT_EQ(read_text(manifest_path(f)), manifest);
    EXPECT_EQ(read_text(f.golden / "frame.0003.exr"), frame);
    EXPECT_EQ(std::distance(fs::directory_iterator(f.golden), fs::directory_iterator()), 2);
}

// This machine's name as peabody puts it in a scratch folder's name.
std::string host_component() {
    char name[256] = {};
    if (gethostname(name, sizeof name - 1) != 0 || name[0] == '\0') return "localhost";
    std::string host = name;
    std::replace(host.begin(), host.end(), '/', '_');
    std::replace(host.begin(), host.end(), '.', '_');
    return host;
}

TEST(GoldenRecord, RemovesWhatAKilledRecordLeftOnThisHost) {
    Fixture f;
    ASSERT_EQ(f.record().exit_code, 0);
    // 4194305 is past the largest pid Linux gives (pid_max <= 2^22): that
    // process is gone. Another host's folder may belong to a live record.
    const fs::path dead = f.golden / (".record." + host_component() + ".4194305");
    const fs::path other = f.golden / ".record.some_other_host.4194305";
    for (const fs::path& d : {dead, other}) {
        fs::create_directories(d);
        std::ofstream(d / "frame.0003.exr") << "half a frame";
    }
    ASSERT_EQ(f.record().exit_code, 0);
    EXPECT_FALSE(fs::exists(dead));
    EXPECT_TRUE(fs::exists(other / "frame.0003.exr"));
}

TEST(GoldenRecord, NeedsASceneForANewFolder) {
    TempDir tmp;
    const RunResult r = run_peabody({"golden", "record", "--dir", (tmp.path() / "new").string()});
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_EQ(r.err, fmt::format("peabody golden record: error: {} has no manifest yet: name the scene to record\n",
                                 (tmp.path() / "new").string()));
}

// A manifest written by hand: each problem positioned like a compiler's.
struct ManifestCase {
    const char* name;
    std::string manifest;
    std::string diagnostic;  // after "PATH:"
};

void PrintTo(const ManifestCase& c, std::ostream* os) { *os << c.name; }

const std::string kGood = R"({
  "format": 1,
  "peabody": "0.1.0",
  "scene": "../../scene/shadow.env",
  "render": { "res": "40x30", "spp": 4, "fps": 24, "falloff": "none", "float": false },
  "frames": "3",
  "files": "frame.####.exr",
  "thresholds": { "value": 0.001, "failing_fraction": 0.001, "max_error": 0.251 }
}
)";

std::string edited(const std::string& from, const std::string& to) {
    std::string text = kGood;
    text.replace(text.find(from), from.size(), to);
    return text;
}

class BadManifest : public ::testing::TestWithParam<ManifestCase> {};

TEST_P(BadManifest, IsAPositionedError) {
    Fixture f;
    ASSERT_EQ(f.record().exit_code, 0);
    std::ofstream(manifest_path(f)) << GetParam().manifest;
    const RunResult r = f.check();
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_EQ(r.err, manifest_path(f) + ":" + GetParam().diagnostic);
    EXPECT_EQ(r.out, "");
    EXPECT_FALSE(fs::exists(f.report)) << "nothing is written for bad input";
}

INSTANTIATE_TEST_SUITE_P(
    Cases, BadManifest,
    ::testing::Values(
        ManifestCase{"unknown_key", edited(R"("spp": 4)", R"("spq": 4)"),
                     "5:31: error: unknown key \"spq\" in \"render\" (known: \"res\", \"spp\", \"fps\", \"camera\", "
                     "\"camera_xform\", \"fov\", \"falloff\", \"float\") (did you mean 'spp'?)\n"
                     "  \"render\": { \"res\": \"40x30\", \"spq\": 4, \"fps\": 24, \"falloff\": \"none\", \"float\": false },\n"
                     "                              ^\n"},
        ManifestCase{"not_json", edited(R"("frames": "3",)", R"("frames": "3")"),
                     "7:3: error: the manifest is not valid JSON: syntax error while parsing object - unexpected string "
                     "literal; expected '}'\n"
                     "  \"files\": \"frame.####.exr\",\n"
                     "  ^\n"},
        ManifestCase{"bad_frames", edited(R"("frames": "3")", R"("frames": "3-x")"),
                     "6:16: error: expected the last frame of the range\n"
                     "  \"frames\": \"3-x\",\n"
                     "               ^\n"},
        ManifestCase{"negative_value", edited(R"("value": 0.001)", R"("value": -1)"),
                     "8:28: error: \"value\" must be a number from 0 to 1e+30\n"
                     "  \"thresholds\": { \"value\": -1, \"failing_fraction\": 0.001, \"max_error\": 0.251 }\n"
                     "                           ^\n"},
        ManifestCase{"newer_format", edited(R"("format": 1)", R"("format": 2)"),
                     "2:13: error: the manifest is format 2; this peabody reads format 1 (a newer peabody wrote it)\n"
                     "  \"format\": 2,\n"
                     "            ^\n"},
        ManifestCase{"unknown_isa",
                     edited(R"("peabody": "0.1.0",)",
                            "\"peabody\": \"0.1.0\",\n  \"embree\": \"3.13.5\",\n  \"embree_isa\": \"avx512\","),
                     "5:17: error: \"embree_isa\" must be \"AVX512\", \"AVX2\", \"AVX\", \"SSE4.2\" or \"SSE2\", not "
                     "\"avx512\"\n"
                     "  \"embree_isa\": \"avx512\",\n"
                     "                ^\n"},
        ManifestCase{"missing_key", edited("  \"files\": \"frame.####.exr\",\n", ""),
                     "1:1: error: the manifest has no \"files\"\n"
                     "{\n"
                     "^\n"}));

}  // namespace
