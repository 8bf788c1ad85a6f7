// `peabody render` as a user meets it: files written (and only those), exit
// statuses, EXR layers and metadata, the display transform of PNGs, $OCIO,
// and errors found before any rendering.
#include <gtest/gtest.h>

#include <array>

#include <OpenImageIO/imageio.h>

#include <cmath>
#include <filesystem>
#include <sstream>

#include "support/test_support.h"

using peabody::test::run_peabody;
using peabody::test::TempDir;
namespace fs = std::filesystem;

namespace {

// A 1 m wall in the plane z = 0 facing the camera (+z), lit from behind: the
// light cannot reach its front, so the front shows ka * ambient only. With
// ka = 0.21586 and ambient 1 that is the linear value whose sRGB encoding is
// 128/255 (((128/255 + 0.055) / 1.055)^2.4 = 0.21586).
const char* kWallPss = R"({ a square facing +z }
-50 -50 0  50 -50 0  50 50 0  -50 50 0
;;
1 2 3 4;
;;
)";

const char* kWallEnv = R"(
figure wall {
    attribute paint { ambient = (0.21586, 0.21586, 0.21586); diffuse = (1, 1, 1); }
    segment s { psurf = "wall.pss"; attribute = paint; site base->location = trans(0,0,0); }
    root = s.base;
}
figure lamp {
    light bulb { site base->location = trans(0,0,0); color = (1, 1, 1); ambient = (1, 1, 1); }
    root = bulb.base;
    location = trans(0cm, 0cm, -100cm);
}
camera front { location = trans(0cm, 0cm, 100cm); fov = 10deg; }
camera side { location = xyz(0deg, 90deg, 0deg) * trans(100cm, 0cm, 0cm); }
)";

struct Image {
    OIIO::ImageSpec spec;
    std::vector<float> pixels;
    float at(int x, int y, int c) const { return pixels[(static_cast<size_t>(y) * spec.width + x) * spec.nchannels + c]; }
};

Image read_image(const fs::path& path) {
    Image img;
    auto in = OIIO::ImageInput::open(path.string());
    if (!in) throw std::runtime_error("cannot open " + path.string() + ": " + OIIO::geterror());
    img.spec = in->spec();
    img.pixels.resize(static_cast<size_t>(img.spec.width) * img.spec.height * img.spec.nchannels);
    if (!in->read_image(0, 0, 0, img.spec.nchannels, OIIO::TypeDesc::FLOAT, img.pixels.data()))
        throw std::runtime_error(in->geterror());
    return img;
}

std::vector<std::string> files_in(const fs::path& dir) {
    std::vector<std::string> names;
    if (!fs::exists(dir)) return names;
    for (const auto& e : fs::recursive_directory_iterator(dir))
        if (e.is_regular_file()) names.push_back(fs::relative(e.path(), dir).string());
    std::sort(names.begin(), names.end());
    return names;
}

struct WallScene {
    TempDir dir;
    WallScene() {
        dir.write("wall.pss", kWallPss);
        dir.write("wall.env", kWallEnv);
    }
    peabody::test::RunResult render(std::vector<std::string> args, const std::vector<std::string>& env = {}) const {
        args.insert(args.begin(), {"render", "wall.env", "--res", "32x24", "--spp", "4"});
        return run_peabody(args, dir.path().string(), env);
    }
    fs::path operator/(const std::string& name) const { return dir.path() / name; }
};

}  // namespace

TEST(RenderCli, WritesExrAndPngAndNothingElse) {
    WallScene s;
    auto r = s.render({"-o", "out/wall.exr", "-o", "out/wall.png"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.out.find("wrote out/wall.exr"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("wrote out/wall.png"), std::string::npos) << r.out;
    EXPECT_EQ(files_in(s / "out"), (std::vector<std::string>{"wall.exr", "wall.png"})) << "no temporary file is left";
}

TEST(RenderCli, StampRecordsDateAndRenderTime) {
    WallScene s;
    ASSERT_EQ(s.render({"-o", "wall.exr", "--stamp"}).exit_code, 0);
    const Image img = read_image(s / "wall.exr");
    const std::string date = img.spec.get_string_attribute("DateTime");
    // "YYYY:MM:DD HH:MM:SS", as EXIF and OIIO write it.
    ASSERT_EQ(date.size(), 19u) << date;
    EXPECT_EQ(date[4], ':');
    EXPECT_EQ(date[10], ' ');
    const OIIO::ParamValue* t = img.spec.find_attribute("peabody:render_time");
    ASSERT_NE(t, nullptr);
    EXPECT_GT(t->get_float(), 0.0f);
}

TEST(RenderCli, APngHoldsTheNumbersAsText) {
    // A PNG keeps text only: the frame, samples, time and frame rate (and
    // with --stamp the render time) are written as they print.
    WallScene s;
    ASSERT_EQ(s.render({"-o", "wall.png", "--stamp", "--frame", "36"}).exit_code, 0);
    const Image img = read_image(s / "wall.png");
    EXPECT_EQ(img.spec.get_string_attribute("peabody:frame"), "36");
    EXPECT_EQ(img.spec.get_string_attribute("peabody:spp"), "4");
    EXPECT_EQ(img.spec.get_string_attribute("peabody:time"), "1.5");  // 36 / 24
    EXPECT_EQ(img.spec.get_string_attribute("peabody:fps"), "24");
    EXPECT_GT(std::stod(img.spec.get_string_attribute("peabody:render_time", "0")), 0.0);
    EXPECT_EQ(img.spec.get_string_attribute("DateTime").size(), 19u);
}

TEST(RenderCli, ExrLayersPrecisionAndMetadata) {
    WallScene s;
    ASSERT_EQ(s.render({"-o", "wall.exr"}).exit_code, 0);
    const Image img = read_image(s / "wall.exr");
    const std::vector<std::string> expected{"R", "G", "B", "A", "Z", "N.X", "N.Y", "N.Z", "albedo.R", "albedo.G",
                                            "albedo.B", "segment_id", "figure_id", "ambient.R", "ambient.G", "ambient.B",
                                            "unlit.R", "unlit.G", "unlit.B",
                                            "light.lamp_bulb.R", "light.lamp_bulb.G", "light.lamp_bulb.B"};
    for (const std::string& name : expected)
        EXPECT_GE(img.spec.channelindex(name), 0) << "missing channel " << name;
    EXPECT_EQ(img.spec.nchannels, static_cast<int>(expected.size()));
    EXPECT_EQ(img.spec.channelformat(img.spec.channelindex("R")), OIIO::TypeDesc::HALF);  // half by default
    EXPECT_EQ(img.spec.channelformat(img.spec.channelindex("Z")), OIIO::TypeDesc::FLOAT);  // depth stays float
    EXPECT_EQ(img.spec.channelformat(img.spec.channelindex("segment_id")), OIIO::TypeDesc::FLOAT);
    EXPECT_EQ(img.spec.get_string_attribute("compression"), "zip");
    EXPECT_EQ(std::string(img.spec.get_string_attribute("Software")).substr(0, 8), "peabody ");
    // The scene as an absolute path, so farm and local renders record the same.
    EXPECT_EQ(img.spec.get_string_attribute("peabody:scene"),
              std::filesystem::weakly_canonical(s / "wall.env").string());
    EXPECT_EQ(img.spec.get_string_attribute("peabody:camera"), "front");
    EXPECT_EQ(img.spec.get_int_attribute("peabody:frame"), 1);
    // Every segment has its id, the light's too (it has no geometry).
    EXPECT_EQ(img.spec.get_string_attribute("peabody:segment_ids"), "1=wall.s;2=lamp.bulb");
    const OIIO::ParamValue* w2c = img.spec.find_attribute("worldToCamera", OIIO::TypeMatrix44);
    ASSERT_NE(w2c, nullptr);
    // The camera sits at z = 100 looking down -z; OpenEXR's camera space looks
    // down +z, so the world origin is 100 in front: the bottom row is (0, 0, 100, 1).
    const float* m = static_cast<const float*>(w2c->data());
    EXPECT_FLOAT_EQ(m[14], 100.0f);
    EXPECT_FLOAT_EQ(m[10], -1.0f);
    EXPECT_NE(img.spec.find_attribute("worldToNDC", OIIO::TypeMatrix44), nullptr);
    // Nothing that changes between identical renders, unless --stamp asks.
    EXPECT_EQ(img.spec.find_attribute("peabody:render_time"), nullptr);
    EXPECT_EQ(img.spec.get_string_attribute("DateTime"), "");
    // The middle pixel: the ambient value, depth 100 cm, the wall's ids.
    const int x = 16, y = 12;
    EXPECT_NEAR(img.at(x, y, 0), 0.21586, 2e-4);  // half precision
    EXPECT_EQ(img.at(x, y, img.spec.channelindex("A")), 1.0f);
    EXPECT_NEAR(img.at(x, y, img.spec.channelindex("Z")), 100.0f, 1e-3);
    EXPECT_EQ(img.at(x, y, img.spec.channelindex("segment_id")), 1.0f);
    EXPECT_EQ(img.at(x, y, img.spec.channelindex("figure_id")), 1.0f);
    EXPECT_NEAR(img.at(x, y, img.spec.channelindex("N.Z")), 1.0f, 1e-3);
    EXPECT_EQ(img.at(x, y, img.spec.channelindex("light.lamp_bulb.R")), 0.0f) << "lit from behind";
}

// The ids number every segment of every figure in order, with geometry or
// not, and each has its name: a light figure declared first and a segment
// without a psurf before the wall's take ids 1 and 2, the wall's segment 3,
// and the attribute names all three, so the segment_id layer's value at the
// wall is the id of the name "wall.s".
TEST(RenderCli, SegmentIdsNameSegmentsWithoutGeometryToo) {
    TempDir dir;
    dir.write("wall.pss", kWallPss);
    dir.write("lit.env", R"(
figure lamp {
    light bulb { site base->location = trans(0,0,0); color = (1, 1, 1); ambient = (1, 1, 1); }
    root = bulb.base;
    location = trans(0cm, 0cm, 100cm);
}
figure wall {
    segment handle { site base->location = trans(0,0,0); site tip->location = trans(0,0,0); }
    segment s { psurf = "wall.pss"; site base->location = trans(0,0,0); }
    joint grip { connect handle.tip to s.base; type = R(0,0,1); }
    root = handle.base;
}
camera front { location = trans(0cm, 0cm, 100cm); fov = 10deg; }
)");
    const auto r = run_peabody({"render", "lit.env", "-o", "lit.exr", "--res", "32x24", "--spp", "1", "--aov", "ids"},
                               dir.path().string());
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const Image img = read_image(dir.path() / "lit.exr");
    const std::string ids = img.spec.get_string_attribute("peabody:segment_ids");
    EXPECT_EQ(ids, "1=lamp.bulb;2=wall.handle;3=wall.s");
    // "ID=NAME" entries, each id the one after the last, no name empty.
    std::vector<std::string> names;
    std::stringstream entries(ids);
    for (std::string entry; std::getline(entries, entry, ';');) {
        const size_t eq = entry.find('=');
        ASSERT_NE(eq, std::string::npos) << entry;
        EXPECT_EQ(entry.substr(0, eq), std::to_string(names.size() + 1)) << ids;
        names.push_back(entry.substr(eq + 1));
        EXPECT_FALSE(names.back().empty()) << ids;
    }
    const float id = img.at(16, 12, img.spec.channelindex("segment_id"));
    ASSERT_GE(id, 1.0f);
    ASSERT_LE(id, static_cast<float>(names.size())) << ids;
    EXPECT_EQ(names[static_cast<size_t>(id) - 1], "wall.s") << "the wall's pixel, id " << id;
}

TEST(RenderCli, FloatAovSelectionAndCompression) {
    WallScene s;
    ASSERT_EQ(s.render({"-o", "wall.exr", "--float", "--aov", "Z,ids", "--compression", "piz"}).exit_code, 0);
    const Image img = read_image(s / "wall.exr");
    EXPECT_EQ(img.spec.nchannels, 7);  // RGBA, Z, segment_id, figure_id
    EXPECT_EQ(img.spec.channelformat(0), OIIO::TypeDesc::FLOAT);
    EXPECT_EQ(img.spec.get_string_attribute("compression"), "piz");
    EXPECT_NEAR(img.at(16, 12, 0), 0.21586, 1e-6);
    ASSERT_EQ(s.render({"-o", "none.exr", "--aov", "none"}).exit_code, 0);
    EXPECT_EQ(read_image(s / "none.exr").spec.nchannels, 4);
}

TEST(RenderCli, PngIsSrgbThroughOpenColorIO) {
    WallScene s;
    ASSERT_EQ(s.render({"-o", "wall.png"}).exit_code, 0);
    const Image img = read_image(s / "wall.png");
    EXPECT_EQ(img.spec.nchannels, 4);
    EXPECT_EQ(img.spec.format, OIIO::TypeDesc::UINT8);
    EXPECT_EQ(std::lround(img.at(16, 12, 0) * 255), 128) << "linear 0.21586 is sRGB 128/255";
    EXPECT_EQ(std::lround(img.at(16, 12, 3) * 255), 255);
    EXPECT_EQ(std::lround(img.at(0, 0, 3) * 255), 255) << "the wall fills the view";
    // The Raw view writes the linear value: round(0.21586 * 255) = 55.
    ASSERT_EQ(s.render({"-o", "raw.png", "--view", "Raw"}).exit_code, 0);
    EXPECT_EQ(std::lround(read_image(s / "raw.png").at(16, 12, 0) * 255), 55);
}

TEST(RenderCli, OcioEnvironmentVariableIsHonoured) {
    WallScene s;
    s.dir.write("test.ocio", R"(ocio_profile_version: 2
roles:
  default: lin
  scene_linear: lin
file_rules:
  - !<Rule> {name: Default, colorspace: default}
displays:
  Lab:
    - !<View> {name: Doubled, colorspace: doubled}
colorspaces:
  - !<ColorSpace> {name: lin}
  - !<ColorSpace>
    name: doubled
    from_scene_reference: !<MatrixTransform> {matrix: [2, 0, 0, 0, 0, 2, 0, 0, 0, 0, 2, 0, 0, 0, 0, 1]}
)");
    const std::vector<std::string> env{"OCIO=" + (s / "test.ocio").string()};
    auto r = s.render({"-o", "lab.png"}, env);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(std::lround(read_image(s / "lab.png").at(16, 12, 0) * 255), 110);  // round(2 * 0.21586 * 255)
    r = s.render({"-o", "bad.png", "--display", "sRGB"}, env);
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.err.find("display 'sRGB' is not in $OCIO"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("Lab (views: Doubled)"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(s / "bad.png"));
}

TEST(RenderCli, CamerasByNameAndFromTheCommandLine) {
    WallScene s;
    // The side camera looks along -x at the wall's edge: the wall is seen edge-on.
    ASSERT_EQ(s.render({"-o", "side.exr", "--camera", "side", "--aov", "none"}).exit_code, 0);
    EXPECT_EQ(read_image(s / "side.exr").spec.get_string_attribute("peabody:camera"), "side");
    // With a 40 cm marker across the wall, facing +x: the side camera sees
    // it face-on in the middle of its view, by ambient light only (the lamp
    // at z = -100 cm is square to its normal, N.L = 0), so (0.5, 0.25, 0).
    // A camera looking away would see black, one looking along -z the wall.
    s.dir.write("marker.pss", "{ a square facing +x }\n0 -20 -20  0 -20 20  0 20 20  0 20 -20\n;;\n1 2 3 4;\n;;\n");
    s.dir.write("side.env", std::string(kWallEnv) + R"(
figure marker {
    attribute orange { ambient = (0.5, 0.25, 0); diffuse = (1, 1, 1); }
    segment s { psurf = "marker.pss"; attribute = orange; site base->location = trans(0,0,0); }
    root = s.base;
}
)");
    const auto marked = run_peabody({"render", "side.env", "--res", "32x24", "--spp", "4", "-o", "marked.exr", "--camera",
                                     "side", "--aov", "none", "--float"},
                                    s.dir.path().string());
    ASSERT_EQ(marked.exit_code, 0) << marked.err;
    const Image side = read_image(s / "marked.exr");
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(side.at(16, 12, c), (std::array<double, 3>{0.5, 0.25, 0})[c], 1e-6) << c;
    EXPECT_FLOAT_EQ(side.at(16, 12, 3), 1.0f);
    EXPECT_FLOAT_EQ(side.at(0, 0, 3), 0.0f) << "the corner sees past the marker";
    // The same as the front camera, given as an expression.
    ASSERT_EQ(s.render({"-o", "cli.exr", "--camera-xform", "trans(0cm, 0cm, 100cm)", "--fov", "10", "--float"}).exit_code, 0);
    const Image img = read_image(s / "cli.exr");
    EXPECT_EQ(img.spec.get_string_attribute("peabody:camera"), "command line");
    EXPECT_NEAR(img.at(16, 12, 0), 0.21586, 1e-6);

    auto r = s.render({"-o", "x.exr", "--camera", "fornt"});
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.err.find("no camera 'fornt' in wall.env (cameras: front, side) (did you mean 'front'?)"), std::string::npos)
        << r.err;
    r = s.render({"-o", "x.exr", "--camera-xform", "trans(1, 2"});
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_EQ(r.err.rfind("--camera-xform:1:11: error:", 0), 0u) << r.err;
    EXPECT_FALSE(fs::exists(s / "x.exr"));
}

TEST(RenderCli, FramePatternNamesTheFile) {
    WallScene s;
    ASSERT_EQ(s.render({"-o", "seq/wall.####.png", "--frame", "12"}).exit_code, 0);
    EXPECT_EQ(files_in(s / "seq"), (std::vector<std::string>{"wall.0012.png"}));
}

TEST(RenderCli, BadInputIsFoundBeforeRenderingAndWritesNothing) {
    WallScene s;
    struct Case {
        std::vector<std::string> args;
        const char* message;
    };
    const Case cases[] = {
        {{"-o", "x.nosuchformat"}, "no image format is known for the extension '.nosuchformat'"},
        {{"-o", "x.null"}, "'x.null': the 'null' format writes nothing; write .exr, .png"},
        {{"-o", "x.term"}, "'x.term': the 'term' format prints to the terminal instead of writing a file"},
        {{"-o", "x.zfile"}, "'x.zfile': the 'zfile' format holds one depth channel, not a colour image"},
        {{"-o", "x.exr", "--res", "640"}, "--res: expected WIDTHxHEIGHT"},
        {{"-o", "x.exr", "--res", "64 x48"}, "--res: expected WIDTHxHEIGHT such as 1920x1080, not '64 x48'"},
        {{"-o", "x.exr", "--res", "+64x48"}, "--res: expected WIDTHxHEIGHT such as 1920x1080, not '+64x48'"},
        {{"-o", "x.exr", "--res", "64x48 "}, "--res: expected WIDTHxHEIGHT such as 1920x1080, not '64x48 '"},
        {{"-o", "x.exr", "--res", "64x-48"}, "--res: expected WIDTHxHEIGHT such as 1920x1080, not '64x-48'"},
        {{"-o", "x.exr", "--res", "0x10"}, "each side must be 1 to"},
        {{"-o", "x.exr", "--res", "100000x100000"}, "each side must be 1 to"},
        {{"-o", "x.exr", "--spp", "0"}, "--spp"},
        {{"-o", "x.exr", "--aov", "Z,normals"}, "--aov: unknown layer 'normals'"},
        {{"-o", "x.exr", "--compression", "lzma"}, "--compression: unknown value 'lzma' (known: none, rle, zips, zip"},
        {{"-o", "x.png", "--view", "Filmic"}, "view 'Filmic' is not a view of display 'sRGB'"},
        {{"-o", "x.exr", "--falloff", "linear"}, "--falloff"},
    };
    for (const Case& c : cases) {
        auto r = s.render(c.args);
        EXPECT_EQ(r.exit_code, 2) << c.args[1];
        EXPECT_NE(r.err.find(c.message), std::string::npos) << c.args[1] << " " << c.args.back() << ": " << r.err;
    }
    s.dir.write("broken.env", "figure f { segment s { psurf = \"missing.pss\"; } }\n");
    auto r = run_peabody({"render", "broken.env", "-o", "x.exr"}, s.dir.path().string());
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.err.find("broken.env:1:32: error: cannot find psurf 'missing.pss'"), std::string::npos) << r.err;
    EXPECT_EQ(files_in(s.dir.path()), (std::vector<std::string>{"broken.env", "wall.env", "wall.pss"}));
}

TEST(RenderCli, APsurfOnItsOwnIsRenderedAsTheOneSegmentOfAFigureAtTheOrigin) {
    // `render wall.pss` shows what an environment holding just that psurf,
    // as a segment at the origin, shows: framed and lit by default.
    TempDir dir;
    dir.write("wall.pss", kWallPss);
    dir.write("segment.pss", kWallPss);  // a keyword cannot name the figure
    dir.write("by_hand.env", R"(
figure wall {
    segment wall { psurf = "wall.pss"; site base->location = trans(0cm,0cm,0cm); }
    root = wall.base;
}
)");
    const std::vector<std::string> settings = {"--res", "32x24", "--spp", "4"};
    auto render = [&](const std::string& scene, const std::string& out) {
        std::vector<std::string> args = {"render", scene, "-o", out};
        args.insert(args.end(), settings.begin(), settings.end());
        return run_peabody(args, dir.path().string());
    };
    const auto lone = render("wall.pss", "lone.png");
    ASSERT_EQ(lone.exit_code, 0) << lone.err;
    EXPECT_EQ(lone.err, "") << "no light is what was asked for: nothing to warn about";
    const auto keyword = render("segment.pss", "keyword.png");
    ASSERT_EQ(keyword.exit_code, 0) << keyword.err;
    const auto by_hand = render("by_hand.env", "by_hand.png");
    ASSERT_EQ(by_hand.exit_code, 0) << by_hand.err;
    EXPECT_NE(by_hand.err.find("the scene has no light"), std::string::npos) << by_hand.err;

    const Image expected = read_image(dir.path() / "by_hand.png");
    for (const char* name : {"lone.png", "keyword.png"}) {
        const Image got = read_image(dir.path() / name);
        EXPECT_EQ(got.pixels, expected.pixels) << name;
    }
    EXPECT_EQ(expected.at(16, 12, 3), 1.0f) << "the wall fills the middle of the automatic view";

    const auto missing = render("nothere.pss", "missing.png");
    EXPECT_EQ(missing.exit_code, 2);
    EXPECT_NE(missing.err.find("nothere.pss: error: cannot read 'nothere.pss': No such file or directory"),
              std::string::npos)
        << missing.err;
    EXPECT_FALSE(fs::exists(dir.path() / "missing.png"));
}

TEST(RenderCli, UnwritableOutputFailsAndLeavesNothing) {
    WallScene s;
    s.dir.write("file", "not a folder");
    auto r = s.render({"-o", "file/wall.exr", "-o", "ok.png"});
    EXPECT_EQ(r.exit_code, 1) << "an image was not written";
    EXPECT_NE(r.err.find("file/wall.exr"), std::string::npos) << r.err;
    EXPECT_TRUE(fs::exists(s / "ok.png")) << "the other output is still written";
    EXPECT_EQ(files_in(s.dir.path()), (std::vector<std::string>{"file", "ok.png", "wall.env", "wall.pss"}));
}

TEST(RenderCli, NoLightMeansTheDefaultLightAndAWarning) {
    TempDir dir;
    dir.write("wall.pss", kWallPss);
    dir.write("dark.env", "figure wall { segment s { psurf = \"wall.pss\"; } }\n");
    auto r = run_peabody({"render", "dark.env", "-o", "dark.exr", "--res", "16x16", "--spp", "1", "--float"},
                         dir.path().string());
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(r.err.rfind("dark.env:1:1: warning: the scene has no light", 0), 0u) << r.err;
    const Image img = read_image(dir.path() / "dark.exr");
    EXPECT_GE(img.spec.channelindex("light.default.R"), 0);
    EXPECT_GT(img.at(8, 8, 0), 0.2f) << "the auto-framed wall is lit";
}

TEST(RenderCli, RefusesWhatCannotBeRayTraced) {
    WallScene s;
    // A distance written beyond the bound is refused where it is written...
    auto r = s.render({"-o", "far.exr", "--camera-xform", "trans(0, 0, 1e18)"});
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.err.find("--camera-xform:1:13: error: distance 1e+18 cm is beyond the +-1e+15 cm that peabody can place "
                         "and render"),
              std::string::npos)
        << r.err;
    // ... and one reached by posing (two offsets of 9e14 cm in a row) before
    // the frame: the light's segment origin lies 1.8e15 cm out.
    s.dir.write("far.env", std::string(kWallEnv) +
                               "site lamp.bulb.far->location = trans(0cm, 0cm, 9e14cm);\n"
                               "figure lamp->root = bulb.far;\nfigure lamp->location = trans(0cm, 0cm, -9e14cm);\n");
    r = run_peabody({"render", "far.env", "-o", "far.exr"}, s.dir.path().string());
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.err.find("light 'lamp_bulb' is at (0, 0, -1.8e+15) cm"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(s / "far.exr"));
}

TEST(RenderCli, EmptyNamesAndUnusedViewsAreStillChecked) {
    WallScene s;
    auto r = s.render({"-o", "x.exr", "--camera", ""});
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.err.find("--camera needs the name"), std::string::npos) << r.err;
    r = s.render({"-o", "x.exr", "--camera-xform", ""});
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.err.find("--camera-xform needs a transform"), std::string::npos) << r.err;
    r = s.render({"-o", "x.exr", "--view", "Filmic"});  // no display-referred output, still a typo
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.err.find("view 'Filmic' is not a view of display 'sRGB'"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(s / "x.exr"));
}

// render --help tells the truth about the frames: -f shows no default (a
// scene with motions renders its whole span without it), says what happens
// without -f and --frames, and that -f and --frames exclude each other.
TEST(RenderCli, HelpSaysWhichFramesRenderByDefault) {
    const auto r = run_peabody({"render", "--help"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    // Each option's lines: its names and type, and its description on the
    // same line or the next.
    std::string frame, frames, *current = nullptr;
    std::istringstream lines(r.out);
    for (std::string line; std::getline(lines, line);) {
        const size_t text = line.find_first_not_of(' ');
        if (text != std::string::npos && line[text] == '-')
            current = line.rfind("  -f,--frame ", 0) == 0 ? &frame : line.rfind("  --frames ", 0) == 0 ? &frames : nullptr;
        if (current) *current += line + "\n";
    }
    ASSERT_FALSE(frame.empty()) << r.out;
    ASSERT_FALSE(frames.empty()) << r.out;
    EXPECT_EQ(frame.find("=1"), std::string::npos) << frame;
    EXPECT_NE(frame.find("Render only this frame (not with --frames)"), std::string::npos) << frame;
    EXPECT_NE(frame.find("Without -f or --frames: every frame the motions span, or frame 1 for a still scene"),
              std::string::npos)
        << frame;
    EXPECT_NE(frames.find("(not with -f)"), std::string::npos) << frames;
}

// An image name where -o was meant: the error suggests the flag.
TEST(RenderCli, AnImageNameWithoutItsFlagIsSuggestedOne) {
    WallScene s;
    auto r = run_peabody({"render", "wall.env", "out.png"}, s.dir.path().string());
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_EQ(r.err, "peabody render: error: --output is required (did you mean -o out.png?)\n");
    EXPECT_EQ(r.out, "");
    auto two = run_peabody({"render", "wall.env", "-o", "a.exr", "shot.####.png"}, s.dir.path().string());
    EXPECT_EQ(two.exit_code, 2);
    EXPECT_EQ(two.err,
              "peabody render: error: unexpected argument 'shot.####.png' (did you mean -o shot.####.png?)\n");
    // Anything else left over is not taken for an image.
    auto other = run_peabody({"render", "wall.env", "notes.txt"}, s.dir.path().string());
    EXPECT_EQ(other.exit_code, 2);
    EXPECT_EQ(other.err, "peabody render: error: --output is required\n");
    EXPECT_EQ(files_in(s.dir.path()), (std::vector<std::string>{"wall.env", "wall.pss"}));
}
