// Contact sheets and movies: the layout formula of src/render/contact_sheet.h
// with exact numbers, exact tile colours from PNG frames and the display
// transform of EXR frames, labels only in their strips, atomic writes, the
// ffmpeg command line (through a stand-in ffmpeg that records it), and the
// `peabody contact-sheet` command.
//
// Frames are flat colours, so a tile's pixels are known without a golden:
// a frame the tile's size reaches the sheet untouched, and 8-bit values
// must match exactly. EXR frames go through OpenColorIO's sRGB curve in
// float and are quantised once, so they get +-1 of the hand-computed value.
#include "render/contact_sheet.h"

#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <array>
#include <cstdlib>
#include <filesystem>

#include "support/test_support.h"

using namespace peabody;
using peabody::test::error_of;
using peabody::test::read_text;
using peabody::test::run_peabody;
using peabody::test::TempDir;
namespace fs = std::filesystem;

namespace {

using Rgb8 = std::array<int, 3>;

void write_png(const fs::path& path, int w, int h, Rgb8 c) {
    std::vector<unsigned char> px(static_cast<size_t>(w) * h * 3);
    for (size_t p = 0; p < px.size(); p += 3)
        for (int k = 0; k < 3; ++k) px[p + k] = static_cast<unsigned char>(c[k]);
    auto out = OIIO::ImageOutput::create(path.string());
    ASSERT_TRUE(out && out->open(path.string(), OIIO::ImageSpec(w, h, 3, OIIO::TypeDesc::UINT8)) &&
                out->write_image(OIIO::TypeDesc::UINT8, px.data()) && out->close())
        << path;
}

// Scene-linear RGBA, premultiplied as peabody renders it.
void write_exr(const fs::path& path, int w, int h, std::array<float, 4> c) {
    std::vector<float> px(static_cast<size_t>(w) * h * 4);
    for (size_t p = 0; p < px.size(); p += 4)
        for (int k = 0; k < 4; ++k) px[p + k] = c[k];
    OIIO::ImageSpec spec(w, h, 4, OIIO::TypeDesc::FLOAT);
    spec.alpha_channel = 3;
    auto out = OIIO::ImageOutput::create(path.string());
    ASSERT_TRUE(out && out->open(path.string(), spec) && out->write_image(OIIO::TypeDesc::FLOAT, px.data()) &&
                out->close())
        << path;
}

struct Image8 {
    int width = 0, height = 0, nch = 0;
    std::vector<unsigned char> px;
    Rgb8 at(int x, int y) const {
        const unsigned char* p = &px[(static_cast<size_t>(y) * width + x) * nch];
        return {p[0], p[1], p[2]};
    }
};

Image8 read8(const fs::path& path) {
    Image8 img;
    auto in = OIIO::ImageInput::open(path.string());
    if (!in) throw std::runtime_error("cannot open " + path.string() + ": " + OIIO::geterror());
    img.width = in->spec().width;
    img.height = in->spec().height;
    img.nch = in->spec().nchannels;
    img.px.resize(static_cast<size_t>(img.width) * img.height * img.nch);
    if (!in->read_image(0, 0, 0, img.nch, OIIO::TypeDesc::UINT8, img.px.data()))
        throw std::runtime_error(in->geterror());
    return img;
}

std::vector<std::string> files_in(const fs::path& dir) {
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
    std::sort(names.begin(), names.end());
    return names;
}

::testing::AssertionResult near(Rgb8 got, Rgb8 want, int tol) {
    for (int k = 0; k < 3; ++k)
        if (std::abs(got[k] - want[k]) > tol)
            return ::testing::AssertionFailure() << "got (" << got[0] << ", " << got[1] << ", " << got[2] << "), want ("
                                                 << want[0] << ", " << want[1] << ", " << want[2] << ") +-" << tol;
    return ::testing::AssertionSuccess();
}

// Four 32x18 frames, and options that make the sheet small and exact: a
// background of 64/255 and white labels quantise to themselves.
const std::vector<Rgb8> kColors{{255, 0, 0}, {0, 255, 0}, {0, 0, 255}, {128, 64, 32}};
constexpr Rgb8 kBackground{64, 64, 64};
constexpr Rgb8 kWhite{255, 255, 255};

ContactSheetOptions small_options(bool labels) {
    ContactSheetOptions o;
    o.columns = 2;
    o.tile_width = 32;
    o.gap = 4;
    o.labels = labels;
    o.background = {64 / 255.0f, 64 / 255.0f, 64 / 255.0f};
    o.label_color = {1, 1, 1};
    return o;
}

std::vector<ContactSheetFrame> four_pngs(const TempDir& dir) {
    std::vector<ContactSheetFrame> frames;
    for (int i = 0; i < 4; ++i) {
        const fs::path p = dir.path() / ("shot.000" + std::to_string(i + 1) + ".png");
        write_png(p, 32, 18, kColors[static_cast<size_t>(i)]);
        frames.push_back({p.string(), "000" + std::to_string(i + 1)});
    }
    return frames;
}

}  // namespace

// ---- Layout ---------------------------------------------------------------

TEST(ContactSheetLayout, FollowsTheDocumentedFormula) {
    // 2 columns x 2 rows of 32 x 18 (18 = round(32 * 18 / 32)), gap 4:
    // width 2 * 32 + 3 * 4 = 76, height 2 * 18 + 3 * 4 = 48.
    ContactSheetLayout l = contact_sheet_layout(4, 32, 18, small_options(false));
    EXPECT_EQ(l.columns, 2);
    EXPECT_EQ(l.rows, 2);
    EXPECT_EQ(l.tile_height, 18);
    EXPECT_EQ(l.label_height, 0);
    EXPECT_EQ(l.width, 76);
    EXPECT_EQ(l.height, 48);
    EXPECT_EQ(l.tile_x(3), 40);  // 4 + 1 * (32 + 4)
    EXPECT_EQ(l.tile_y(3), 26);  // 4 + 1 * (18 + 4)

    // Labels add a strip of 9 * s under each tile, s = max(1, 32 / 120) = 1.
    l = contact_sheet_layout(4, 32, 18, small_options(true));
    EXPECT_EQ(l.label_scale, 1);
    EXPECT_EQ(l.label_height, 9);
    EXPECT_EQ(l.height, 66);     // 2 * (18 + 9) + 3 * 4
    EXPECT_EQ(l.tile_y(2), 35);  // 4 + 1 * (18 + 9 + 4)

    // 5 frames in 2 columns take 3 rows, the last one half full.
    l = contact_sheet_layout(5, 32, 18, small_options(false));
    EXPECT_EQ(l.rows, 3);
    EXPECT_EQ(l.height, 70);  // 3 * 18 + 4 * 4

    // The defaults: 240-pixel tiles of a 960x540 render are 135 high, with
    // glyphs doubled (s = 240 / 120 = 2) in an 18-pixel strip, gap 8.
    ContactSheetOptions defaults;
    defaults.columns = 4;
    l = contact_sheet_layout(8, 960, 540, defaults);
    EXPECT_EQ(l.tile_height, 135);
    EXPECT_EQ(l.label_scale, 2);
    EXPECT_EQ(l.label_height, 18);
    EXPECT_EQ(l.width, 4 * 240 + 5 * 8);
    EXPECT_EQ(l.height, 2 * (135 + 18) + 3 * 8);
}

TEST(ContactSheetLayout, DefaultColumnsMakeTheSheetNearest16By9) {
    ContactSheetOptions o = small_options(false);
    o.columns = 0;
    // 4 frames 32x18, gap 4: 1 column is 40x88 (0.45), 2 are 76x48 (1.58),
    // 3 are 112x48 (2.33), 4 are 148x26 (5.69). |ln(aspect / 1.778)| is
    // smallest, 0.116, for 2.
    EXPECT_EQ(contact_sheet_layout(4, 32, 18, o).columns, 2);
    // 9 square frames: 4 columns (148x112, 1.32, distance 0.297) beat 5
    // (184x76, 2.42, distance 0.309) and 3 (112x112, distance 0.575).
    EXPECT_EQ(contact_sheet_layout(9, 32, 32, o).columns, 4);
    EXPECT_EQ(contact_sheet_layout(1, 32, 32, o).columns, 1);
}

// ---- Pixels ---------------------------------------------------------------

TEST(ContactSheet, PngFramesArePastedExactlyAndTheRestIsBackground) {
    TempDir dir;
    const auto frames = four_pngs(dir);
    const fs::path sheet = dir.path() / "sheet.png";
    ASSERT_EQ(error_of([&] { write_contact_sheet(frames, small_options(false), sheet.string()); }), "");
    const Image8 img = read8(sheet);
    ASSERT_EQ(img.width, 76);
    ASSERT_EQ(img.height, 48);
    EXPECT_EQ(img.nch, 3);
    const ContactSheetLayout l = contact_sheet_layout(4, 32, 18, small_options(false));
    // Every pixel: its tile's colour inside a tile, the background elsewhere.
    int wrong = 0;
    for (int y = 0; y < img.height; ++y)
        for (int x = 0; x < img.width; ++x) {
            Rgb8 want = kBackground;
            for (size_t i = 0; i < 4; ++i)
                if (x >= l.tile_x(i) && x < l.tile_x(i) + 32 && y >= l.tile_y(i) && y < l.tile_y(i) + 18)
                    want = kColors[i];
            wrong += img.at(x, y) != want;
        }
    EXPECT_EQ(wrong, 0);
    EXPECT_EQ(img.at(4 + 16, 4 + 9), kColors[0]);    // centre of tile 0
    EXPECT_EQ(img.at(40 + 16, 26 + 9), kColors[3]);  // centre of tile 3
    EXPECT_EQ(files_in(dir.path()).size(), 5u) << "four frames and the sheet, no temporary file";
}

TEST(ContactSheet, ExrFramesGoThroughTheDisplayTransform) {
    TempDir dir;
    // Linear 0.21586 is sRGB 128/255 (((128/255 + 0.055) / 1.055)^2.4);
    // linear 1 and 0 are 255 and 0. A premultiplied half-covered 0.21586 is
    // un-premultiplied before the curve, then laid over the black
    // background: 128 * 0.5 = 64.
    const std::vector<std::array<float, 4>> linear{
        {0.21586f, 0.21586f, 0.21586f, 1}, {1, 0, 0, 1}, {0, 0, 0, 1}, {0.10793f, 0.10793f, 0.10793f, 0.5f}};
    const std::vector<Rgb8> want{{128, 128, 128}, {255, 0, 0}, {0, 0, 0}, {64, 64, 64}};
    std::vector<ContactSheetFrame> frames;
    for (size_t i = 0; i < linear.size(); ++i) {
        const fs::path p = dir.path() / ("f" + std::to_string(i) + ".exr");
        write_exr(p, 32, 18, linear[i]);
        frames.push_back({p.string(), ""});
    }
    ContactSheetOptions o = small_options(false);
    o.background = {0, 0, 0};
    const fs::path sheet = dir.path() / "sheet.png";
    ASSERT_EQ(error_of([&] { write_contact_sheet(frames, o, sheet.string()); }), "");
    const Image8 img = read8(sheet);
    const ContactSheetLayout l = contact_sheet_layout(4, 32, 18, o);
    for (size_t i = 0; i < 4; ++i)
        EXPECT_TRUE(near(img.at(l.tile_x(i) + 16, l.tile_y(i) + 9), want[i], 1)) << "frame " << i;

    // The Raw view leaves values alone: 0.21586 * 255 = 55.
    o.view = "Raw";
    ASSERT_EQ(error_of([&] { write_contact_sheet(frames, o, sheet.string()); }), "");
    EXPECT_TRUE(near(read8(sheet).at(4 + 16, 4 + 9), {55, 55, 55}, 1));
}

TEST(ContactSheet, FramesOfOtherSizesAreFittedAndCentred) {
    TempDir dir;
    // The first frame (32x18) sets the tile: 32 x 18. A 16x16 frame fits as
    // 18x18 (scale min(32/16, 18/16) = 1.125) at x + 7; a 64x18 one as
    // 32x9 at y + 4 (the rest of its tile is background).
    write_png(dir.path() / "a.png", 32, 18, {0, 255, 0});
    write_png(dir.path() / "b.png", 16, 16, {255, 0, 0});
    write_png(dir.path() / "c.png", 64, 18, {0, 0, 255});
    const std::vector<ContactSheetFrame> frames{{(dir.path() / "a.png").string(), ""},
                                                {(dir.path() / "b.png").string(), ""},
                                                {(dir.path() / "c.png").string(), ""}};
    ContactSheetOptions o = small_options(false);
    o.columns = 3;
    const fs::path sheet = dir.path() / "sheet.png";
    ASSERT_EQ(error_of([&] { write_contact_sheet(frames, o, sheet.string()); }), "");
    const Image8 img = read8(sheet);
    ASSERT_EQ(img.width, 3 * 32 + 4 * 4);
    ASSERT_EQ(img.height, 18 + 2 * 4);
    const int bx = 4 + 36, cx = 4 + 72, y = 4;
    EXPECT_EQ(img.at(bx + 6, y + 9), kBackground) << "left of the fitted square";
    EXPECT_EQ(img.at(bx + 16, y + 9), (Rgb8{255, 0, 0}));
    EXPECT_EQ(img.at(bx + 25, y + 9), kBackground) << "right of the fitted square (7 + 18 = 25)";
    EXPECT_EQ(img.at(cx + 16, y + 3), kBackground) << "above the fitted strip";
    EXPECT_EQ(img.at(cx + 16, y + 8), (Rgb8{0, 0, 255}));
    EXPECT_EQ(img.at(cx + 16, y + 13), kBackground) << "below the fitted strip (4 + 9 = 13)";
}

// ---- Labels ---------------------------------------------------------------

TEST(ContactSheet, LabelsChangeOnlyTheirStrips) {
    TempDir dir;
    const auto frames = four_pngs(dir);  // labels 0001 .. 0004
    const fs::path on = dir.path() / "on.png", off = dir.path() / "off.png";
    ASSERT_EQ(error_of([&] { write_contact_sheet(frames, small_options(true), on.string()); }), "");
    ASSERT_EQ(error_of([&] { write_contact_sheet(frames, small_options(false), off.string()); }), "");
    const Image8 a = read8(on), b = read8(off);
    const ContactSheetLayout la = contact_sheet_layout(4, 32, 18, small_options(true));
    const ContactSheetLayout lb = contact_sheet_layout(4, 32, 18, small_options(false));
    ASSERT_EQ(a.height, la.height);
    for (size_t i = 0; i < 4; ++i) {
        // The tile itself is the same with and without labels.
        int differ = 0;
        for (int y = 0; y < 18; ++y)
            for (int x = 0; x < 32; ++x)
                differ += a.at(la.tile_x(i) + x, la.tile_y(i) + y) != b.at(lb.tile_x(i) + x, lb.tile_y(i) + y);
        EXPECT_EQ(differ, 0) << "tile " << i;
        // The strip holds white glyph pixels on the background, nothing else.
        // "0001": '0' has 19 pixels in the 5x7 font, '1' 10: 3 * 19 + 10;
        // "0002".."0004": '2' has 14, '3' 14, '4' 14.
        const int want_lit = 3 * 19 + (i == 0 ? 10 : 14);
        int lit = 0, other = 0;
        for (int y = 0; y < 9; ++y)
            for (int x = 0; x < 32; ++x) {
                const Rgb8 p = a.at(la.tile_x(i) + x, la.tile_y(i) + 18 + y);
                lit += p == kWhite;
                other += p != kWhite && p != kBackground;
            }
        EXPECT_EQ(lit, want_lit) << "tile " << i;
        EXPECT_EQ(other, 0) << "tile " << i;
    }
    // Placement: "0001" is 4 * 6 - 1 = 23 wide, centred from x + 4; the top
    // row of '0' (.###.) is one pixel below the tile.
    EXPECT_EQ(a.at(4 + 4, 4 + 18 + 1), kBackground);
    EXPECT_EQ(a.at(4 + 5, 4 + 18 + 1), kWhite);
    // Outside the tiles and strips, all background: the gaps have no text.
    int outside = 0;
    for (int y = 0; y < a.height; ++y)
        for (int x = 0; x < a.width; ++x) {
            bool in_cell = false;
            for (size_t i = 0; i < 4; ++i)
                in_cell |= x >= la.tile_x(i) && x < la.tile_x(i) + 32 && y >= la.tile_y(i) && y < la.tile_y(i) + 27;
            outside += !in_cell && a.at(x, y) != kBackground;
        }
    EXPECT_EQ(outside, 0);
}

TEST(ContactSheet, LongLabelsAreClippedToTheirTile) {
    TempDir dir;
    auto frames = four_pngs(dir);
    for (auto& f : frames) f.label = "0123456789:-./_";  // 89 pixels wide for a 32-pixel tile
    const fs::path sheet = dir.path() / "sheet.png";
    ASSERT_EQ(error_of([&] { write_contact_sheet(frames, small_options(true), sheet.string()); }), "");
    const Image8 img = read8(sheet);
    // The gap columns between and around tiles stay background in every row.
    int in_gaps = 0;
    for (int y = 0; y < img.height; ++y)
        for (int x : {0, 1, 2, 3, 36, 37, 38, 39, 72, 73, 74, 75}) in_gaps += img.at(x, y) != kBackground;
    EXPECT_EQ(in_gaps, 0);
}

// ---- Errors and atomic writes ---------------------------------------------

TEST(ContactSheet, NothingIsWrittenOnError) {
    TempDir dir;
    auto frames = four_pngs(dir);
    const fs::path sheet = dir.path() / "sheet.png";
    ASSERT_EQ(error_of([&] { write_contact_sheet(frames, small_options(false), sheet.string()); }), "");
    const std::string before = read_text(sheet.string());

    // A frame that cannot be read: the error names it, the old sheet stays.
    frames[2].path = (dir.path() / "nosuch.png").string();
    const std::string error = error_of([&] { write_contact_sheet(frames, small_options(false), sheet.string()); });
    EXPECT_NE(error.find("nosuch.png"), std::string::npos) << error;
    EXPECT_EQ(read_text(sheet.string()), before);

    // A file that is not an image.
    const std::string junk = dir.write("junk.png", "not a png");
    frames[2].path = junk;
    EXPECT_NE(error_of([&] { write_contact_sheet(frames, small_options(false), sheet.string()); }).find("junk.png"),
              std::string::npos);
    EXPECT_EQ(read_text(sheet.string()), before);
    EXPECT_EQ(files_in(dir.path()).size(), 6u) << "four frames, junk, the sheet: no temporary file";
}

TEST(ContactSheet, RefusesSceneLinearAndUnknownOutputsAndBadOptions) {
    ContactSheetOptions o = small_options(false);
    EXPECT_NE(error_of([&] { check_contact_sheet_output("sheet.exr", o); }).find("display-referred"),
              std::string::npos);
    EXPECT_NE(error_of([&] { check_contact_sheet_output("sheet.nosuchformat", o); }).find("no image format"),
              std::string::npos);
    EXPECT_EQ(error_of([&] { check_contact_sheet_output("sheet.jpg", o); }), "");
    o.view = "Filmic";
    EXPECT_NE(error_of([&] { check_contact_sheet_output("sheet.png", o); }).find("view 'Filmic'"), std::string::npos);
    o = small_options(false);
    o.tile_width = 0;
    EXPECT_NE(error_of([&] { check_contact_sheet_output("sheet.png", o); }).find("tile width"), std::string::npos);
    TempDir dir;
    EXPECT_NE(error_of([&] { write_contact_sheet(four_pngs(dir), o, (dir.path() / "s.png").string()); }), "");
    EXPECT_FALSE(fs::exists(dir.path() / "s.png"));
    EXPECT_EQ(error_of([&] { write_contact_sheet({}, small_options(false), (dir.path() / "s.png").string()); }),
              "a contact sheet needs at least one frame");
}

// ---- Movie ----------------------------------------------------------------

TEST(FindExecutable, SearchesThePathForAnExecutableFile) {
    TempDir dir;
    const std::string tool = dir.write("bin/tool", "#!/bin/sh\n");
    chmod(tool.c_str(), 0755);
    dir.write("bin/plain", "");
    fs::create_directories(dir.path() / "bin/folder");
    const std::string bin = (dir.path() / "bin").string();
    EXPECT_EQ(find_executable("tool", "/nonexistent::" + bin), tool);
    EXPECT_EQ(find_executable("plain", bin), "") << "not executable";
    EXPECT_EQ(find_executable("folder", bin), "") << "a folder";
    EXPECT_EQ(find_executable("tool", ""), "");
}

namespace {

// A stand-in ffmpeg: records its arguments one a line, the names of the
// numbered inputs, and a copy of input 1, then writes `movie` to its last
// argument, and exits with `status`.
std::string fake_ffmpeg(const TempDir& dir, int status) {
    const std::string rec = (dir.path() / "record").string();
    fs::create_directories(rec);
    const std::string script = dir.write("bin/ffmpeg", R"(#!/bin/sh
for a in "$@"; do printf '%s\n' "$a"; done > )" + rec + R"(/args
prev=
for a in "$@"; do
    if [ "$prev" = -i ]; then input=$a; fi
    prev=$a
    last=$a
done
for f in "${input%/*}"/*.png; do printf '%s\n' "${f##*/}"; done > )" +
                                                           rec + R"(/inputs
if [ -e "${input%/*}/000001.png" ]; then cp "${input%/*}/000001.png" )" +
                                                           rec + R"(/; fi
printf movie > "$last"
exit )" + std::to_string(status) + "\n");
    chmod(script.c_str(), 0755);
    return script;
}

std::vector<std::string> lines(const std::string& text) {
    std::vector<std::string> out;
    std::stringstream in(text);
    for (std::string line; std::getline(in, line);) out.push_back(line);
    return out;
}

}  // namespace

TEST(Movie, RunsFfmpegWithNumberedInputsAndRenamesItsOutput) {
    TempDir dir;
    // An odd-sized PNG first (the movie is its size rounded up to even),
    // then an EXR, which is converted to an sRGB PNG for ffmpeg.
    write_png(dir.path() / "a.png", 33, 19, {255, 0, 0});
    write_exr(dir.path() / "b.exr", 32, 18, {0.21586f, 0.21586f, 0.21586f, 1});
    const std::vector<ContactSheetFrame> frames{{(dir.path() / "a.png").string(), ""},
                                                {(dir.path() / "b.exr").string(), ""}};
    const std::string ffmpeg = fake_ffmpeg(dir, 0);
    MovieOptions o;
    o.fps = 23.976;
    const fs::path movie = dir.path() / "out/movie.mp4";
    ASSERT_EQ(error_of([&] { write_movie(frames, o, ffmpeg, movie.string()); }), "");
    EXPECT_EQ(read_text(movie.string()), "movie");
    EXPECT_EQ(files_in(dir.path() / "out"), (std::vector<std::string>{"movie.mp4"})) << "the temporary name is gone";

    const std::vector<std::string> args = lines(read_text((dir.path() / "record/args").string()));
    ASSERT_EQ(args.size(), 25u) << read_text((dir.path() / "record/args").string());
    const std::vector<std::string> head(args.begin(), args.begin() + 6);
    EXPECT_EQ(head, (std::vector<std::string>{"-nostdin", "-loglevel", "error", "-y", "-framerate", "23.976"}));
    EXPECT_EQ(args[6], "-i");
    EXPECT_EQ(fs::path(args[7]).filename(), "%06d.png");
    EXPECT_FALSE(fs::exists(fs::path(args[7]).parent_path())) << "the folder of inputs is removed";
    EXPECT_EQ(args[9],
              "scale=33:19:force_original_aspect_ratio=decrease,pad=34:20:(ow-iw)/2:(oh-ih)/2,"
              "scale=out_color_matrix=bt709:out_range=tv,format=yuv420p");
    const std::vector<std::string> codec(args.begin() + 10, args.begin() + 14);
    EXPECT_EQ(codec, (std::vector<std::string>{"-c:v", "libx264", "-pix_fmt", "yuv420p"}));
    const std::vector<std::string> tags(args.begin() + 14, args.begin() + 24);
    EXPECT_EQ(tags, (std::vector<std::string>{"-colorspace", "bt709", "-color_primaries", "bt709", "-color_trc",
                                              "iec61966-2-1", "-color_range", "tv", "-f", "mp4"}));
    EXPECT_EQ(fs::path(args[24]).parent_path(), movie.parent_path()) << "written beside the movie, then renamed";
    EXPECT_EQ(fs::path(args[24]).filename().string().rfind(".movie.mp4.", 0), 0u) << args[24];

    EXPECT_EQ(read_text((dir.path() / "record/inputs").string()), "000000.png\n000001.png\n");
    const Image8 converted = read8(dir.path() / "record/000001.png");
    EXPECT_EQ(converted.nch, 3);
    EXPECT_TRUE(near(converted.at(16, 9), {128, 128, 128}, 1)) << "the EXR through the sRGB display";
}

TEST(Movie, AFailingFfmpegLeavesNothing) {
    TempDir dir;
    write_png(dir.path() / "a.png", 32, 18, {255, 0, 0});
    const std::string ffmpeg = fake_ffmpeg(dir, 3);
    const fs::path movie = dir.path() / "movie.mp4";
    const std::string error = error_of([&] {
        write_movie({{(dir.path() / "a.png").string(), ""}}, MovieOptions{}, ffmpeg, movie.string());
    });
    EXPECT_NE(error.find("failed with exit status 3"), std::string::npos) << error;
    EXPECT_EQ(files_in(dir.path()), (std::vector<std::string>{"a.png", "bin", "record"}))
        << "no movie, no temporary file";
}

TEST(Movie, RealFfmpegWritesAnMp4) {
    const char* path = std::getenv("PATH");
    const std::string ffmpeg = find_executable("ffmpeg", path ? path : "");
    if (ffmpeg.empty()) GTEST_SKIP() << "ffmpeg is not installed on this machine (not on $PATH)";
    TempDir dir;
    std::vector<ContactSheetFrame> frames;
    for (int i = 0; i < 3; ++i) {
        const fs::path p = dir.path() / ("f" + std::to_string(i) + ".png");
        write_png(p, 33, 19, kColors[static_cast<size_t>(i)]);
        frames.push_back({p.string(), ""});
    }
    write_exr(dir.path() / "f3.exr", 32, 18, {0.21586f, 0.21586f, 0.21586f, 1});
    frames.push_back({(dir.path() / "f3.exr").string(), ""});
    const fs::path movie = dir.path() / "movie.mp4";
    ASSERT_EQ(error_of([&] { write_movie(frames, MovieOptions{}, ffmpeg, movie.string()); }), "");
    const std::string bytes = read_text(movie.string());
    ASSERT_GT(bytes.size(), 8u);
    EXPECT_EQ(bytes.substr(4, 4), "ftyp") << "an ISO media file";

    // Read back through ffmpeg itself: its stream, then each frame's middle
    // pixel, decoded to RGB.
    auto run = [](const std::string& command) {
        std::string out;
        FILE* pipe = popen(command.c_str(), "r");
        if (!pipe) return out;
        char buf[4096];
        for (size_t n; (n = std::fread(buf, 1, sizeof buf, pipe)) > 0;) out.append(buf, n);
        pclose(pipe);
        return out;
    };
    const std::string ffprobe = (fs::path(ffmpeg).parent_path() / "ffprobe").string();
    ASSERT_TRUE(fs::exists(ffprobe)) << "ffprobe comes with ffmpeg";
    // The first frame's 33x19 rounded up to even; four frames.
    EXPECT_EQ(run("'" + ffprobe + "' -v error -select_streams v:0 -count_frames -show_entries "
                  "stream=codec_name,width,height,nb_read_frames -of csv=p=0 '" + movie.string() + "'"),
              "h264,34,20,4\n");
    const std::string rgb = run("'" + ffmpeg + "' -v error -i '" + movie.string() + "' -f rawvideo -pix_fmt rgb24 -");
    ASSERT_EQ(rgb.size(), 4u * 34 * 20 * 3);
    // Red, green, blue, then the EXR's 0.21586 (sRGB 128) grey, each within
    // H.264's loss at the frame's middle, far from the padding.
    const std::vector<Rgb8> want{kColors[0], kColors[1], kColors[2], {128, 128, 128}};
    for (size_t f = 0; f < 4; ++f) {
        const size_t at = ((f * 20 + 10) * 34 + 16) * 3;
        for (int c = 0; c < 3; ++c)
            EXPECT_NEAR(static_cast<unsigned char>(rgb[at + c]), want[f][c], 12) << "frame " << f << " channel " << c;
    }
}

// ---- The command line -----------------------------------------------------
//
// These run the built `peabody`.

namespace {

struct Sequence {
    TempDir dir;
    explicit Sequence(const std::vector<int>& numbers) {
        for (int n : numbers) {
            const std::string name = "shot." + std::string(n < 10 ? "000" : "00") + std::to_string(n) + ".png";
            write_png(dir.path() / name, 32, 18, kColors[static_cast<size_t>(n) % 4]);
        }
    }
    peabody::test::RunResult run(std::vector<std::string> args, const std::vector<std::string>& env = {}) const {
        args.insert(args.begin(), {"contact-sheet", "shot.####.png", "--tile-width", "32", "--gap", "4"});
        return run_peabody(args, dir.path().string(), env);
    }
    fs::path operator/(const std::string& name) const { return dir.path() / name; }
};

}  // namespace

TEST(ContactSheetCli, WritesTheSheetOfTheFramesListed) {
    Sequence s({1, 2, 3, 4});
    auto r = s.run({"--frames", "1-4", "-o", "sheet.png", "--columns", "2", "--no-labels"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(r.out, "wrote sheet.png (4 frames)\n");
    const Image8 img = read8(s / "sheet.png");
    EXPECT_EQ(img.width, 76);
    EXPECT_EQ(img.height, 48);
    EXPECT_EQ(img.at(4 + 16, 4 + 9), kColors[1]);    // frame 1
    EXPECT_EQ(img.at(40 + 16, 26 + 9), kColors[0]);  // frame 4
    // With labels (the default) each row grows by the 9-pixel strip.
    r = s.run({"--frames", "1-4", "-o", "labelled.png", "--columns", "2"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(read8(s / "labelled.png").height, 66);
}

TEST(ContactSheetCli, WithoutFramesTakesTheMatchingFilesInOrder) {
    Sequence s({10, 2, 1, 3});
    s.dir.write("shot.12.png", "not frame 12 of shot.####.png");
    s.dir.write("shot.abcd.png", "");
    s.dir.write("other.0005.png", "");
    auto r = s.run({"-o", "sheet.png", "--columns", "4", "--no-labels"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(r.out, "wrote sheet.png (4 frames)\n");
    const Image8 img = read8(s / "sheet.png");
    ASSERT_EQ(img.width, 4 * 32 + 5 * 4);
    EXPECT_EQ(img.at(4 + 16, 13), kColors[1]);           // frame 1
    EXPECT_EQ(img.at(4 + 3 * 36 + 16, 13), kColors[2]);  // frame 10 last
}

TEST(ContactSheetCli, MissingFramesAreListedAndNothingIsWritten) {
    Sequence s({1, 2, 4});
    auto r = s.run({"--frames", "1-7", "-o", "sheet.png", "--mp4", "movie.mp4"});
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_EQ(r.err,
              "peabody contact-sheet: error: 4 of 7 frames of 'shot.####.png' are missing: 3, 5-7 "
              "(first: 'shot.0003.png'); nothing written\n");
    EXPECT_EQ(files_in(s.dir.path()), (std::vector<std::string>{"shot.0001.png", "shot.0002.png", "shot.0004.png"}));
}

TEST(ContactSheetCli, FrameListErrorsPointIntoTheText) {
    Sequence s({1});
    auto r = s.run({"--frames", "1-x", "-o", "sheet.png"});
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_EQ(r.err, "--frames:1:3: error: expected the last frame of the range\n1-x\n  ^\n");
    r = s.run({"--frames", "5-2", "-o", "sheet.png"});
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_EQ(r.err, "--frames:1:3: error: the range ends at 2 before it starts at 5\n5-2\n  ^\n");
    EXPECT_FALSE(fs::exists(s / "sheet.png"));
}

TEST(ContactSheetCli, UsageErrors) {
    Sequence s({1});
    struct Case {
        std::vector<std::string> args;
        const char* message;
    } cases[] = {
        {{"contact-sheet", "shot.png", "-o", "sheet.png"}, "'shot.png' has no frame number; put #### or %04d in it"},
        {{"contact-sheet", "shot.####.png"}, "nothing to write: give -o SHEET, --mp4 MOVIE or both"},
        {{"contact-sheet", "shot.####.png", "-o", "sheet.exr"}, "a contact sheet is display-referred"},
        {{"contact-sheet", "nope.####.png", "-o", "sheet.png"}, "no file matches 'nope.####.png'"},
    };
    for (const Case& c : cases) {
        auto r = run_peabody(c.args, s.dir.path().string());
        EXPECT_EQ(r.exit_code, 2) << c.message;
        EXPECT_NE(r.err.find(c.message), std::string::npos) << r.err;
    }
    EXPECT_EQ(files_in(s.dir.path()), (std::vector<std::string>{"shot.0001.png"}));
}

TEST(ContactSheetCli, WithoutFfmpegTheSheetIsStillWritten) {
    Sequence s({1, 2});
    TempDir empty;
    auto r = s.run({"-o", "sheet.png", "--mp4", "movie.mp4"}, {"PATH=" + empty.path().string()});
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(r.err, "peabody contact-sheet: warning: ffmpeg not found; no MP4 written\n");
    EXPECT_TRUE(fs::exists(s / "sheet.png"));
    EXPECT_FALSE(fs::exists(s / "movie.mp4"));
}

TEST(ContactSheetCli, FindsFfmpegOnThePath) {
    Sequence s({1, 2});
    TempDir tools;
    fake_ffmpeg(tools, 0);
    auto r =
        s.run({"--mp4", "movie.mp4", "--fps", "12"}, {"PATH=" + (tools.path() / "bin").string() + ":/usr/bin:/bin"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(r.out, "wrote movie.mp4 (2 frames at 12 fps)\n");
    EXPECT_EQ(read_text((s / "movie.mp4").string()), "movie");
    EXPECT_EQ(lines(read_text((tools.path() / "record/args").string()))[5], "12");
}

TEST(ContactSheetCli, RealFfmpegWritesAnMp4) {
    const char* path = std::getenv("PATH");
    if (find_executable("ffmpeg", path ? path : "").empty())
        GTEST_SKIP() << "ffmpeg is not installed on this machine (not on $PATH)";
    Sequence s({1, 2, 3});
    auto r = s.run({"-o", "sheet.png", "--mp4", "movie.mp4"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_GT(fs::file_size(s / "movie.mp4"), 0u);
}
