// Relighting: the recombination of src/render/relight.h on hand-made
// pixels, the peabody:lights text, and `peabody relight` as a user runs it,
// checked against fresh renders of the same scene with the new colours
// written into it (docs/relight.md).
//
// The expectations never come from the code under test: layer scales are
// worked out here from the colours the test chose, and the reference for a
// relit image is `peabody render` of a scene text with those colours.
#include "render/relight.h"

#include <OpenImageIO/imageio.h>
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>

#include "render/contact_sheet.h"
#include "render/light_record.h"
#include "support/test_support.h"

using namespace peabody;
using peabody::test::error_of;
using peabody::test::read_text;
using peabody::test::run_peabody;
using peabody::test::TempDir;
namespace fs = std::filesystem;

// ---- The peabody:lights text -----------------------------------------------

TEST(LightRecordText, EveryDoubleReadsBackExactly) {
    // Doubles whose shortest text is long or unusual: a sum that is not the
    // double nearest its decimal, a third, the smallest subnormal, a huge
    // value, negative zero, and a name that needs escaping.
    const std::vector<LightRecord> lights{
        {"key_bulb", {0.1 + 0.2, 1.0 / 3.0, 5e-324}, {1e300, -0.0, 0.7}},
        {"odd \"name\"\\", {2.0 / 3.0, 0.1, 123456.789e-3}, {0, 0, 0}},
    };
    const std::string text = lights_to_text(lights);
    std::vector<LightRecord> back;
    ASSERT_EQ(error_of([&] { back = lights_from_text(text); }), "") << text;
    ASSERT_EQ(back.size(), 2u);
    for (size_t l = 0; l < 2; ++l) {
        EXPECT_EQ(back[l].layer, lights[l].layer);
        for (int c = 0; c < 3; ++c) {
            // Bit for bit: == would also accept -0.0 for 0.0.
            EXPECT_EQ(std::signbit(back[l].color[c]), std::signbit(lights[l].color[c]));
            EXPECT_EQ(back[l].color[c], lights[l].color[c]) << l << " " << c;
            EXPECT_EQ(back[l].ambient[c], lights[l].ambient[c]) << l << " " << c;
        }
    }
    // It is the JSON the documentation describes, readable by anything.
    const nlohmann::json j = nlohmann::json::parse(text);
    EXPECT_EQ(j[0]["layer"], "key_bulb");
    EXPECT_EQ(j[0]["color"][0].get<double>(), 0.1 + 0.2);
}

TEST(LightRecordText, MalformedTextIsRefusedWithTheReason) {
    auto error = [](const std::string& text) { return error_of([&] { lights_from_text(text); }); };
    EXPECT_EQ(error("not json"), "it is not a JSON array");
    EXPECT_EQ(error("{}"), "it is not a JSON array");
    EXPECT_EQ(error(R"([{"color":[1,1,1],"ambient":[0,0,0]}])"), "light 1 has no layer name");
    EXPECT_EQ(error(R"([{"layer":"a","color":[1,1],"ambient":[0,0,0]}])"),
              "light 'a' has no colour of three finite numbers");
    EXPECT_EQ(error(R"([{"layer":"a","color":[1,1,1],"ambient":[0,"x",0]}])"),
              "light 'a' has no ambient colour of three finite numbers");
    EXPECT_EQ(error(R"([{"layer":"a","color":[1,1,1],"ambient":[0,0,0]},)"
                    R"({"layer":"a","color":[1,1,1],"ambient":[0,0,0]}])"),
              "light 'a' is listed twice");
    EXPECT_EQ(error("[]"), "");
    EXPECT_TRUE(lights_from_text("[]").empty());
}

// ---- Relighting semantics ---------------------------------------------------

namespace {

const std::vector<LightRecord> kTwoLights{
    {"key_bulb", {1, 0.5, 0.25}, {0.2, 0.4, 0.1}},
    {"fill_bulb", {0, 1, 1}, {0.2, 0.1, 0.1}},
};

}  // namespace

TEST(Relighting, SettingsThenTheAmbientMultiplier) {
    Relighting r;
    r.lights = {{"fill_bulb", false, {3, 3, 3}}, {"key_bulb", false, {0.5, 1, 0}}, {"fill_bulb", true, {}}};
    r.ambient_scale = {2, 0.5, 1};
    std::vector<LightRecord> out;
    ASSERT_EQ(error_of([&] { out = apply_relighting(kTwoLights, r); }), "");
    // key: the new colour; its ambient colour as rendered, times the multiplier.
    EXPECT_EQ(out[0].color, Imath::V3d(0.5, 1, 0));
    EXPECT_EQ(out[0].ambient, Imath::V3d(0.4, 0.2, 0.1));
    // fill: the last setting (off) wins over the colour before it.
    EXPECT_EQ(out[1].color, Imath::V3d(0, 0, 0));
    EXPECT_EQ(out[1].ambient, Imath::V3d(0, 0, 0));
    // A colour after off restores the rendered ambient colour: each setting
    // is the light's whole new state.
    r.lights.push_back({"fill_bulb", false, {1, 1, 1}});
    ASSERT_EQ(error_of([&] { out = apply_relighting(kTwoLights, r); }), "");
    EXPECT_EQ(out[1].ambient, Imath::V3d(0.4, 0.05, 0.1));
}

TEST(Relighting, UnknownLightsAreNamedWithASuggestion) {
    EXPECT_EQ(error_of([] { check_light(kTwoLights, "key_bulb", "'a.exr'"); }), "");
    EXPECT_EQ(error_of([] { check_light(kTwoLights, "key_blub", "'a.exr'"); }),
              "no light 'key_blub' in 'a.exr' (lights: key_bulb, fill_bulb) (did you mean 'key_bulb'?)");
    EXPECT_EQ(error_of([] { check_light(kTwoLights, "sun", "'a.exr'"); }),
              "no light 'sun' in 'a.exr' (lights: key_bulb, fill_bulb)");
    Relighting r;
    r.lights = {{"sun", true, {}}};
    EXPECT_NE(error_of([&] { apply_relighting(kTwoLights, r); }), "");
}

TEST(Relighting, LightAloneTurnsEveryOtherLightOff) {
    std::vector<LightRecord> out;
    ASSERT_EQ(error_of([&] { out = apply_relighting(kTwoLights, light_alone(kTwoLights, 1)); }), "");
    EXPECT_EQ(out[0].color, Imath::V3d(0, 0, 0));
    EXPECT_EQ(out[0].ambient, Imath::V3d(0, 0, 0));
    EXPECT_EQ(out[1].color, kTwoLights[1].color);
    EXPECT_EQ(out[1].ambient, kTwoLights[1].ambient);
}

TEST(LayerScales, ChannelByChannelAndZeroChannelsRefused) {
    std::vector<LightRecord> relit = kTwoLights;
    relit[0].color = {0.5, 1, 0};
    relit[0].ambient = {0.4, 0.2, 0.1};
    relit[1].color = {0, 0, 0};  // fill off: 0 red stays 0, which is fine
    relit[1].ambient = {0, 0, 0};
    LayerScales s;
    ASSERT_EQ(error_of([&] { s = layer_scales(kTwoLights, relit); }), "");
    EXPECT_EQ(unscalable_layer(kTwoLights, relit), std::nullopt);
    EXPECT_EQ(s.lights[0], Imath::V3d(0.5, 2, 0));
    EXPECT_EQ(s.lights[1], Imath::V3d(0, 0, 0));
    // Sum of ambients: rendered (0.4, 0.5, 0.2), relit (0.4, 0.2, 0.1).
    EXPECT_EQ(s.ambient, Imath::V3d(0.4 / 0.4, 0.2 / 0.5, 0.1 / 0.2));

    // fill was rendered with no red: its layer holds none to scale up.
    relit[1].color = {0.5, 1, 1};
    EXPECT_EQ(error_of([&] { layer_scales(kTwoLights, relit); }),
              "light 'fill_bulb' was rendered with no red (colour (0, 1, 1)), so its layer has no red to scale to 0.5; "
              "render it with some red first");
    EXPECT_EQ(unscalable_layer(kTwoLights, relit), 1u);

    // Nor can an ambient channel rendered as 0 everywhere become non-zero.
    std::vector<LightRecord> dark = kTwoLights;
    dark[0].ambient = dark[1].ambient = {0.1, 0, 0.1};
    relit = dark;
    relit[1].ambient = {0.1, 0.3, 0.1};
    EXPECT_NE(error_of([&] { layer_scales(dark, relit); }).find("no green ambient"), std::string::npos);
    EXPECT_EQ(unscalable_layer(dark, relit), 2u);
}

// ---- Recombining pixels -----------------------------------------------------

namespace {

// One pixel with two lights, worked out by hand:
//   ambient (0.1, 0.2, 0.3), unlit (0.5, 0, 0.25),
//   light key (0.4, 0.3, 0.2), light fill (0, 0.1, 0.1),
//   beauty = their sum (1.0, 0.6, 0.85), alpha 1, Z 7.
const std::vector<std::string> kChannels{"R",
                                         "G",
                                         "B",
                                         "A",
                                         "ambient.R",
                                         "ambient.G",
                                         "ambient.B",
                                         "unlit.R",
                                         "unlit.G",
                                         "unlit.B",
                                         "light.key_bulb.R",
                                         "light.key_bulb.G",
                                         "light.key_bulb.B",
                                         "light.fill_bulb.R",
                                         "light.fill_bulb.G",
                                         "light.fill_bulb.B",
                                         "Z"};
const std::vector<float> kPixel{1.0f,  0.6f, 0.85f, 1,    0.1f, 0.2f, 0.3f, 0.5f, 0,
                                0.25f, 0.4f, 0.3f,  0.2f, 0,    0.1f, 0.1f, 7};

}  // namespace

TEST(RelightPixels, ScalesTheLayersAndSumsTheBeauty) {
    LayerChannels ch;
    ASSERT_EQ(error_of([&] { ch = find_layer_channels(kChannels, kTwoLights); }), "");
    EXPECT_EQ(ch.alpha, 3);
    // key to (0.5, 1, 0): x(0.5, 2, 0); fill off; ambient multiplier (2, 0.5, 1).
    // Ambient colours: key (0.4, 0.2, 0.1), fill 0; the rendered sum was
    // (0.4, 0.5, 0.2), so the ambient layer scales by (1, 0.4, 0.5).
    LayerScales s;
    s.lights = {{0.5, 2, 0}, {0, 0, 0}};
    s.ambient = {1, 0.4, 0.5};
    std::vector<float> px = kPixel;
    const std::vector<float> beauty = relit_beauty(px.data(), 1, kChannels.size(), ch, s);
    EXPECT_EQ(px, kPixel) << "relit_beauty leaves the pixels alone";
    relight_pixels(px.data(), 1, kChannels.size(), ch, s);
    // ambient (0.1, 0.08, 0.15); key (0.2, 0.6, 0); fill 0;
    // beauty = 0.5 + 0.1 + 0.2, 0 + 0.08 + 0.6, 0.25 + 0.15 + 0 = (0.8, 0.68, 0.4).
    const std::vector<float> want{0.8f, 0.68f, 0.4f, 1, 0.1f, 0.08f, 0.15f, 0.5f, 0, 0.25f, 0.2f, 0.6f, 0, 0, 0, 0, 7};
    ASSERT_EQ(px.size(), want.size());
    for (size_t i = 0; i < want.size(); ++i) EXPECT_NEAR(px[i], want[i], 1e-6) << kChannels[i];
    EXPECT_EQ(px[3], 1.0f);
    EXPECT_EQ(px[16], 7.0f) << "other channels are untouched";
    for (int c = 0; c < 4; ++c) EXPECT_EQ(beauty[c], px[c]) << "the same beauty as relight_pixels writes";
}

TEST(RelightPixels, MissingLayersAreNamed) {
    std::vector<std::string> no_unlit = kChannels;
    no_unlit.erase(no_unlit.begin() + 7, no_unlit.begin() + 10);
    EXPECT_EQ(error_of([&] { find_layer_channels(no_unlit, kTwoLights); }), "it has no unlit layer (unlit.R/G/B)");
    const std::vector<std::string> rgba{"R", "G", "B", "A"};
    EXPECT_EQ(error_of([&] { find_layer_channels(rgba, kTwoLights); }), "it has no ambient layer (ambient.R/G/B)");
    std::vector<LightRecord> three = kTwoLights;
    three.push_back({"rim_bulb", {1, 1, 1}, {0, 0, 0}});
    EXPECT_EQ(error_of([&] { find_layer_channels(kChannels, three); }),
              "it has no layer for its light 'rim_bulb' (light.rim_bulb.R/G/B)");
}

// ---- `peabody relight` against fresh renders ----------------------------------

namespace {

using V3 = std::array<double, 3>;

// The colours of the scene's two lights: what the scene text says, hence
// what a fresh render uses and what relighting should reproduce.
struct Rig {
    V3 key, key_ambient, fill, fill_ambient;
};

// As rendered: every channel non-zero, so any colour can be relit to.
const Rig kRendered{{1, 0.85, 0.7}, {0.1, 0.08, 0.06}, {0.3, 0.45, 0.9}, {0.05, 0.05, 0.1}};

V3 times(const V3& a, const V3& b) { return {a[0] * b[0], a[1] * b[1], a[2] * b[2]}; }

std::string triplet(const V3& v) { return fmt::format("({}, {}, {})", v[0], v[1], v[2]); }  // shortest round trip

// A floor, a block casting shadows from both lights, a node-coloured cube
// (unlit), two coloured lights with ambient parts, a camera.
std::string scene_text(const Rig& r) {
    return fmt::format(R"(
attribute paint {{ ambient = (0.3, 0.25, 0.2); diffuse = (0.7, 0.8, 0.6); specular = (0.3, 0.3, 0.3); glossiness = 20; }}
figure floor {{
    segment slab {{ psurf = "floor.pss"; attribute = paint; site base->location = trans(0cm,0cm,0cm); }}
    root = slab.base;
}}
figure block {{
    segment body {{ psurf = "block.pss"; attribute = paint; site base->location = trans(0cm,0cm,0cm); }}
    root = body.base;
    location = trans(-70cm,0cm,10cm);
}}
figure cube {{
    segment body {{ psurf = "cube_node_colored.pss"; site base->location = trans(0cm,0cm,0cm); }}
    root = body.base;
    location = trans(20cm,0cm,-90cm);
}}
figure key {{
    light bulb {{ site base->location = trans(0cm,0cm,0cm); color = {}; ambient = {}; }}
    root = bulb.base;
    location = trans(-160cm,180cm,120cm);
}}
figure fill {{
    light bulb {{ site base->location = trans(0cm,0cm,0cm); color = {}; ambient = {}; }}
    root = bulb.base;
    location = trans(200cm,70cm,140cm);
}}
camera view {{ location = xyz(-28deg,0deg,0deg) * trans(0cm,210cm,380cm); fov = 45deg; }}
)",
                       triplet(r.key), triplet(r.key_ambient), triplet(r.fill), triplet(r.fill_ambient));
}

struct Exr {
    OIIO::ImageSpec spec;
    std::vector<float> px;
    size_t pixels() const { return static_cast<size_t>(spec.width) * spec.height; }
    float at(size_t p, const std::string& channel) const {
        const int c = spec.channelindex(channel);
        if (c < 0) throw std::runtime_error("no channel " + channel);
        return px[p * spec.nchannels + c];
    }
};

Exr read_exr(const fs::path& path) {
    Exr e;
    auto in = OIIO::ImageInput::open(path.string());
    if (!in) throw std::runtime_error("cannot open " + path.string() + ": " + OIIO::geterror());
    e.spec = in->spec();
    e.px.resize(e.pixels() * e.spec.nchannels);
    if (!in->read_image(0, 0, 0, e.spec.nchannels, OIIO::TypeDesc::FLOAT, e.px.data()))
        throw std::runtime_error(in->geterror());
    return e;
}

struct Studio {
    TempDir dir;
    Studio() {
        for (const char* name : {"floor.pss", "block.pss"})
            fs::copy_file(fs::path(PEABODY_SCENES) / "golden" / name, dir.path() / name);
        fs::copy_file(fs::path(PEABODY_TEST_DATA) / "psurf/cube_node_colored.pss",
                      dir.path() / "cube_node_colored.pss");
    }
    // Renders the scene with `rig` to `outputs` (64x48, 4 spp, frame 1).
    void render(const Rig& rig, const std::vector<std::string>& outputs, std::vector<std::string> flags = {}) const {
        const std::string env = fmt::format("scene{}.env", renders_++);
        dir.write(env, scene_text(rig));
        std::vector<std::string> args{"render", env, "--res", "64x48", "--spp", "4", "-q"};
        for (const std::string& o : outputs) args.insert(args.end(), {"-o", o});
        args.insert(args.end(), flags.begin(), flags.end());
        const auto r = run_peabody(args, dir.path().string());
        ASSERT_EQ(r.exit_code, 0) << r.err;
    }
    peabody::test::RunResult relight(std::vector<std::string> args) const {
        args.insert(args.begin(), "relight");
        return run_peabody(args, dir.path().string());
    }
    fs::path operator/(const std::string& name) const { return dir.path() / name; }
    mutable int renders_ = 0;
};

// The per-channel factors from `from` to `to`, worked out from the colours:
// each light's layer by its colour ratio, the ambient layer by the ratio of
// the sums of ambient colours.
struct Scales {
    V3 key, fill, ambient;
};

Scales scales_between(const Rig& from, const Rig& to) {
    Scales s;
    for (int c = 0; c < 3; ++c) {
        s.key[c] = to.key[c] / from.key[c];
        s.fill[c] = to.fill[c] / from.fill[c];
        s.ambient[c] = (to.key_ambient[c] + to.fill_ambient[c]) / (from.key_ambient[c] + from.fill_ambient[c]);
    }
    return s;
}

// Compares a relit image with a fresh render, value by value, within the
// bound that rounding allows. Each stored value is its exact (double) value
// rounded once to the file's precision, with relative error at most u
// (float 2^-24, half 2^-11); a layer that was itself relit g times carries up
// to (g + 1) u. The relit beauty is sum_i s_i L_i over the input's layers
// (unlit, ambient, the lights), summed in double and rounded once; the
// fresh one is the same exact sum rounded once. So
//
//   |relit - fresh| <= u ((g + 1) sum_i |s_i L_i| + |relit| + |fresh|)
//
// plus, for half, half a subnormal step (2^-25) per rounding below 2^-14,
// and 1e-12 for the double sums of the renderer, which differ from the
// layers' sum in the 16th digit. Every layer is compared the same way (a
// layer is a sum of one term).
struct Comparison {
    size_t values = 0, failures = 0;
    double worst = 0, bound_at_worst = 0, largest_bound = 0;
    std::string first_failure;
};

Comparison compare_relit(const Exr& input, const Exr& relit, const Exr& fresh, const Scales& s, bool half,
                         int generations) {
    const double u = half ? std::ldexp(1.0, -11) : std::ldexp(1.0, -24);
    const char* rgb[] = {"R", "G", "B"};
    Comparison cmp;
    for (size_t p = 0; p < input.pixels(); ++p)
        for (int c = 0; c < 3; ++c) {
            const std::string C = rgb[c];
            struct Layer {
                std::string name;
                std::vector<std::pair<std::string, double>> terms;
            };
            const std::vector<std::pair<std::string, double>> beauty_terms{{"unlit." + C, 1.0},
                                                                           {"ambient." + C, s.ambient[c]},
                                                                           {"light.key_bulb." + C, s.key[c]},
                                                                           {"light.fill_bulb." + C, s.fill[c]}};
            const std::vector<Layer> layers{{C, beauty_terms},
                                            {"ambient." + C, {{"ambient." + C, s.ambient[c]}}},
                                            {"light.key_bulb." + C, {{"light.key_bulb." + C, s.key[c]}}},
                                            {"light.fill_bulb." + C, {{"light.fill_bulb." + C, s.fill[c]}}}};
            for (const Layer& l : layers) {
                double terms = 0;
                for (const auto& [name, scale] : l.terms) terms += std::abs(scale * input.at(p, name));
                const double a = relit.at(p, l.name), b = fresh.at(p, l.name);
                const double roundings = static_cast<double>(l.terms.size()) + 2;
                const double bound = u * ((generations + 1) * terms + std::abs(a) + std::abs(b)) +
                                     (half ? roundings * std::ldexp(1.0, -25) : 0.0) + 1e-12;
                const double error = std::abs(a - b);
                ++cmp.values;
                cmp.largest_bound = std::max(cmp.largest_bound, bound);
                if (error > cmp.worst) {
                    cmp.worst = error;
                    cmp.bound_at_worst = bound;
                }
                if (error > bound && cmp.failures++ == 0)
                    cmp.first_failure =
                        fmt::format("pixel {} {}: relit {} fresh {} (bound {})", p, l.name, a, b, bound);
            }
        }
    return cmp;
}

// The largest difference of any colour value between two images.
double max_beauty_difference(const Exr& a, const Exr& b) {
    double d = 0;
    for (size_t p = 0; p < a.pixels(); ++p)
        for (const char* c : {"R", "G", "B"}) d = std::max(d, double(std::abs(a.at(p, c) - b.at(p, c))));
    return d;
}

std::vector<LightRecord> lights_of(const Exr& e) {
    return lights_from_text(e.spec.get_string_attribute("peabody:lights"));
}

::testing::AssertionResult same(const Imath::V3d& got, const V3& want) {
    if (got.x == want[0] && got.y == want[1] && got.z == want[2]) return ::testing::AssertionSuccess();
    return ::testing::AssertionFailure() << fmt::format("got ({}, {}, {}), want {}", got.x, got.y, got.z,
                                                        triplet(want));
}

std::vector<std::string> files_in(const fs::path& dir) {
    std::vector<std::string> names;
    for (const auto& e : fs::recursive_directory_iterator(dir))
        if (e.is_regular_file()) names.push_back(fs::relative(e.path(), dir).string());
    std::sort(names.begin(), names.end());
    return names;
}

// The relightings the tests ask for, and the scenes that should match them.
// A: both lights recoloured (some channels up, some down), ambient halved.
const std::vector<std::string> kArgsA{
    "--light", "key_bulb=0.5,0.9,0.2", "--light", "fill_bulb=1.2,0.3,0.6", "--ambient", "0.5"};
const Rig kRigA{{0.5, 0.9, 0.2},
                times(kRendered.key_ambient, {0.5, 0.5, 0.5}),
                {1.2, 0.3, 0.6},
                times(kRendered.fill_ambient, {0.5, 0.5, 0.5})};
// B: fill off (colour and ambient), ambient multiplied per channel.
const std::vector<std::string> kArgsB{"--light", "fill_bulb=off", "--ambient", "1.5,1,0.5"};
const Rig kRigB{kRendered.key, times(kRendered.key_ambient, {1.5, 1, 0.5}), {0, 0, 0}, {0, 0, 0}};

void expect_matches_fresh(const Studio& s, const std::string& input, const std::vector<std::string>& args,
                          const Rig& from, const Rig& to, bool half, int generations, const std::string& what) {
    std::vector<std::string> relight_args{input, "-o", what + ".relit.exr", "-q"};
    relight_args.insert(relight_args.end(), args.begin(), args.end());
    const auto r = s.relight(relight_args);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    std::vector<std::string> flags;
    if (!half) flags.push_back("--float");
    s.render(to, {what + ".fresh.exr"}, flags);
    const Exr in = read_exr(s / input), relit = read_exr(s / (what + ".relit.exr")),
              fresh = read_exr(s / (what + ".fresh.exr"));
    ASSERT_EQ(relit.spec.channelformat(0), half ? OIIO::TypeDesc::HALF : OIIO::TypeDesc::FLOAT) << "precision kept";
    // The comparison can fail: the fresh render is far from the input.
    EXPECT_GT(max_beauty_difference(in, fresh), 0.05) << what;
    const Comparison cmp = compare_relit(in, relit, fresh, scales_between(from, to), half, generations);
    EXPECT_EQ(cmp.failures, 0u) << what << ": " << cmp.failures << " of " << cmp.values << " values, first "
                                << cmp.first_failure;
    // The bound itself is tight, not a licence: a few ulps of values below 2.
    EXPECT_LT(cmp.largest_bound, half ? 6e-3 : 1e-6) << what;
    std::printf("[ relight ] %s: worst |relit - fresh| %.3g (bound there %.3g), largest bound %.3g, %zu values\n",
                what.c_str(), cmp.worst, cmp.bound_at_worst, cmp.largest_bound, cmp.values);
    // Alpha and every layer that does not depend on colour are copied as they were.
    for (size_t p = 0; p < in.pixels(); ++p)
        for (const char* c : {"A", "Z", "N.X", "N.Y", "N.Z", "albedo.R", "albedo.G", "albedo.B", "segment_id",
                              "figure_id", "unlit.R", "unlit.G", "unlit.B"})
            ASSERT_EQ(relit.at(p, c), in.at(p, c)) << what << " " << c << " pixel " << p;
}

}  // namespace

TEST(RelightCli, FloatMatchesAFreshRenderWithTheNewColours) {
    Studio s;
    s.render(kRendered, {"base.exr"}, {"--float"});
    expect_matches_fresh(s, "base.exr", kArgsA, kRendered, kRigA, false, 0, "float-A");
    expect_matches_fresh(s, "base.exr", kArgsB, kRendered, kRigB, false, 0, "float-B");
}

TEST(RelightCli, HalfMatchesAFreshRenderWithTheNewColours) {
    Studio s;
    s.render(kRendered, {"base.exr"});
    expect_matches_fresh(s, "base.exr", kArgsA, kRendered, kRigA, true, 0, "half-A");
    expect_matches_fresh(s, "base.exr", kArgsB, kRendered, kRigB, true, 0, "half-B");
}

TEST(RelightCli, ARelitImageCanBeRelitAgain) {
    Studio s;
    s.render(kRendered, {"base.exr"}, {"--float"});
    ASSERT_EQ(
        s.relight({"base.exr", "-o", "a.exr", "-q", kArgsA[0], kArgsA[1], kArgsA[2], kArgsA[3], kArgsA[4], kArgsA[5]})
            .exit_code,
        0);
    // From A: the key back to its rendered colour, the fill grey, the
    // ambient doubled back (0.5 * 2 is exact).
    const Rig twice{kRendered.key, kRendered.key_ambient, {0.6, 0.6, 0.6}, kRendered.fill_ambient};
    expect_matches_fresh(s, "a.exr",
                         {"--light", "key_bulb=1,0.85,0.7", "--light", "fill_bulb=0.6,0.6,0.6", "--ambient", "2"},
                         kRigA, twice, false, 1, "float-relit-twice");
}

TEST(RelightCli, MetadataRecordsTheColoursLosslessly) {
    Studio s;
    s.render(kRendered, {"base.exr"});
    std::vector<LightRecord> l = lights_of(read_exr(s / "base.exr"));
    ASSERT_EQ(l.size(), 2u);
    EXPECT_EQ(l[0].layer, "key_bulb");
    EXPECT_TRUE(same(l[0].color, kRendered.key));  // 0.85 and 0.7 are no exact binary fractions
    EXPECT_TRUE(same(l[0].ambient, kRendered.key_ambient));
    EXPECT_EQ(l[1].layer, "fill_bulb");
    EXPECT_TRUE(same(l[1].color, kRendered.fill));
    EXPECT_TRUE(same(l[1].ambient, kRendered.fill_ambient));

    // A relit image records the colours its layers now hold.
    ASSERT_EQ(s.relight({"base.exr", "-o", "b.exr", "-q", kArgsB[0], kArgsB[1], kArgsB[2], kArgsB[3]}).exit_code, 0);
    l = lights_of(read_exr(s / "b.exr"));
    EXPECT_TRUE(same(l[0].color, kRigB.key));
    EXPECT_TRUE(same(l[0].ambient, kRigB.key_ambient));
    EXPECT_TRUE(same(l[1].color, {0, 0, 0}));
    EXPECT_TRUE(same(l[1].ambient, {0, 0, 0}));
}

TEST(RelightCli, MetadataIsTheColourAtTheFrame) {
    Studio s;
    // The key light goes from (0.25, 0.5, 1) to (0.75, 1, 0) over 2 s at
    // constant speed: at frame 24 of 24 fps (1 s) it is halfway,
    // (0.5, 0.75, 0.5) exactly (binary fractions, whatever the formula's order).
    s.dir.write("moving.env", scene_text(kRendered) + R"(
motion warm_up {
    figure = (figure)key;
    type = "light";
    starttime = 0sec;
    duration = 2sec;
    velocitycontrol = "constant";
    data = (segmentref((figure)key, "bulb"), (0.25,0.5,1), (0.75,1,0));
}
)");
    const auto r =
        run_peabody({"render", "moving.env", "--res", "16x12", "--spp", "1", "-q", "--frame", "24", "-o", "m.exr"},
                    s.dir.path().string());
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const std::vector<LightRecord> l = lights_of(read_exr(s / "m.exr"));
    EXPECT_TRUE(same(l[0].color, {0.5, 0.75, 0.5}));
    EXPECT_TRUE(same(l[0].ambient, kRendered.key_ambient));
}

TEST(RelightCli, KeepsEveryLayerAndItsType) {
    Studio s;
    s.render(kRendered, {"base.exr"}, {"--compression", "piz"});
    ASSERT_EQ(s.relight({"base.exr", "-o", "out/relit.exr", kArgsA[0], kArgsA[1]}).exit_code, 0);
    const Exr in = read_exr(s / "base.exr"), out = read_exr(s / "out/relit.exr");
    ASSERT_EQ(out.spec.channelnames, in.spec.channelnames);
    for (int c = 0; c < in.spec.nchannels; ++c)
        EXPECT_EQ(out.spec.channelformat(c), in.spec.channelformat(c)) << in.spec.channelnames[c];
    EXPECT_EQ(out.spec.channelformat(out.spec.channelindex("Z")), OIIO::TypeDesc::FLOAT);
    EXPECT_EQ(out.spec.channelformat(out.spec.channelindex("R")), OIIO::TypeDesc::HALF);
    EXPECT_EQ(out.spec.get_string_attribute("compression"), "piz");
    for (const char* a : {"peabody:scene", "peabody:camera", "peabody:segment_ids", "peabody:figure_ids", "Software"})
        EXPECT_EQ(out.spec.get_string_attribute(a), in.spec.get_string_attribute(a)) << a;
    EXPECT_EQ(out.spec.get_int_attribute("peabody:frame"), 1);
    EXPECT_NE(out.spec.find_attribute("worldToCamera", OIIO::TypeMatrix44), nullptr);
    EXPECT_EQ(files_in(s / "out"), (std::vector<std::string>{"relit.exr"})) << "no temporary file is left";

    // The same input and settings give the same bytes.
    ASSERT_EQ(s.relight({"base.exr", "-o", "again.exr", "-q", kArgsA[0], kArgsA[1]}).exit_code, 0);
    EXPECT_EQ(read_text((s / "again.exr").string()), read_text((s / "out/relit.exr").string()));
}

TEST(RelightCli, PngGoesThroughTheDisplayTransformAsRenderDoes) {
    Studio s;
    s.render(kRendered, {"base.exr"}, {"--float"});
    std::vector<std::string> args{"base.exr", "-o", "relit.png", "-q"};
    args.insert(args.end(), kArgsA.begin(), kArgsA.end());
    ASSERT_EQ(s.relight(args).exit_code, 0);
    s.render(kRigA, {"fresh.png"});
    auto read8 = [](const fs::path& p) {
        auto in = OIIO::ImageInput::open(p.string());
        std::vector<unsigned char> px(static_cast<size_t>(in->spec().width) * in->spec().height * in->spec().nchannels);
        in->read_image(0, 0, 0, in->spec().nchannels, OIIO::TypeDesc::UINT8, px.data());
        return std::make_pair(in->spec(), px);
    };
    const auto [rs, relit] = read8(s / "relit.png");
    const auto [fs_, fresh] = read8(s / "fresh.png");
    ASSERT_EQ(rs.nchannels, 4);
    ASSERT_EQ(relit.size(), fresh.size());
    // A few float ulps apart before quantising: at most one 8-bit step
    // where a value lies on a rounding boundary.
    int worst = 0;
    for (size_t i = 0; i < relit.size(); ++i) worst = std::max(worst, std::abs(int(relit[i]) - int(fresh[i])));
    EXPECT_LE(worst, 1);
    EXPECT_EQ(rs.get_string_attribute("oiio:ColorSpace"), fs_.get_string_attribute("oiio:ColorSpace"));
    EXPECT_NE(rs.get_string_attribute("peabody:lights").find("\"fill_bulb\",\"color\":[1.2,0.3,0.6]"),
              std::string::npos)
        << rs.get_string_attribute("peabody:lights");
}

TEST(RelightCli, SequencesThroughPatterns) {
    Studio s;
    s.render(kRendered, {"seq/shot.####.exr"}, {"--frames", "1-3"});
    auto r = s.relight(
        {"seq/shot.####.exr", "-o", "out/warm.####.exr", "-o", "out/warm.####.png", "--light", "key_bulb=1,0.7,0.4"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(files_in(s / "out"), (std::vector<std::string>{"warm.0001.exr", "warm.0001.png", "warm.0002.exr",
                                                             "warm.0002.png", "warm.0003.exr", "warm.0003.png"}));
    EXPECT_EQ(read_exr(s / "out/warm.0002.exr").spec.get_int_attribute("peabody:frame"), 2);
    r = s.relight({"seq/shot.####.exr", "--frames", "2", "-o", "one/x.####.exr", "--light", "key_bulb=off"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(files_in(s / "one"), (std::vector<std::string>{"x.0002.exr"}));
    // Several frames into one name, or a study of several frames: refused.
    r = s.relight({"seq/shot.####.exr", "-o", "x.exr"});
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.err.find("-o x.exr names one file for 3 frames"), std::string::npos) << r.err;
    r = s.relight({"seq/shot.####.exr", "--study", "s.png"});
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.err.find("--study makes a sheet of one image"), std::string::npos) << r.err;
    r = s.relight({"seq/shot.####.exr", "--frames", "1-5", "-o", "y.####.exr"});
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.err.find("2 of 5 frames of 'seq/shot.####.exr' are missing: 4-5"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(s / "x.exr"));
    EXPECT_FALSE(fs::exists(s / "y.0001.exr"));
}

TEST(RelightCli, BadInputIsRefusedAndNothingIsWritten) {
    Studio s;
    s.render(kRendered, {"base.exr"});
    s.render(kRendered, {"plain.exr"}, {"--aov", "none"});
    ASSERT_EQ(s.relight({"base.exr", "-o", "off.exr", "-q", "--light", "fill_bulb=off"}).exit_code, 0);
    const std::vector<std::string> before = files_in(s.dir.path());
    struct Case {
        std::vector<std::string> args;
        std::string err;  // the whole of stderr
    };
    const Case cases[] = {
        {{"base.exr", "-o", "x.exr", "--light", "key_blub=1,1,1"},
         "--light:1:1: error: no light 'key_blub' in 'base.exr' (lights: key_bulb, fill_bulb) (did you mean "
         "'key_bulb'?)\nkey_blub=1,1,1\n^\n"},
        {{"off.exr", "-o", "x.exr", "--light", "key_bulb=1,1,1", "--light", "fill_bulb=1,1,1"},
         "--light:1:1: error: 'off.exr': light 'fill_bulb' was rendered with no red (colour (0, 0, 0)), so its layer "
         "has no red to scale to 1; render it with some red first\nfill_bulb=1,1,1\n^\n"},
        {{"base.exr", "-o", "x.exr", "--light", "key_bulb=1,x,1", "--ambient", "1,2"},
         "--light:1:12: error: expected a finite number, not 'x'\nkey_bulb=1,x,1\n           ^\n"
         "--ambient:1:1: error: expected one number K or three R,G,B, not 2 numbers\n1,2\n^\n"},
        {{"base.exr", "-o", "x.exr", "--light", "key_bulb"},
         "--light:1:1: error: expected NAME=R,G,B or NAME=off, e.g. key_bulb=1,0.8,0.6\nkey_bulb\n^\n"},
        {{"base.exr", "-o", "x.exr", "--light", "key_bulb=1,1"},
         "--light:1:10: error: expected a colour of three numbers R,G,B, not 2 numbers\nkey_bulb=1,1\n         ^\n"},
        {{"base.exr", "--study", "s.png", "--variant", "warm: key_bulb=1,1,1 fil_bulb=off"},
         "--variant:1:22: error: no light 'fil_bulb' in 'base.exr' (lights: key_bulb, fill_bulb) (did you mean "
         "'fill_bulb'?)\nwarm: key_bulb=1,1,1 fil_bulb=off\n                     ^\n"},
        {{"base.exr", "--study", "s.png", "--variant", "warm key_bulb=off"},
         "--variant:1:1: error: expected 'NAME: SETTING ...', e.g. \"warm: key_bulb=1,0.8,0.6 fill_bulb=off "
         "ambient=0.5\"\nwarm key_bulb=off\n^\n"},
        {{"plain.exr", "-o", "x.exr"},
         "peabody relight: error: 'plain.exr' cannot be relit: it has no ambient layer (ambient.R/G/B); render it "
         "with the light layers (--aov all, or at least ambient,unlit,lights)\n"},
        {{"base.exr"}, "peabody relight: error: nothing to write: give -o OUTPUT, --study SHEET or both\n"},
        {{"base.exr", "-o", "x.exr", "--variant", "a: key_bulb=off"},
         "peabody relight: error: --variant makes a tile of the study; give --study SHEET too\n"},
        {{"base.exr", "-o", "base.exr"},
         "peabody relight: error: -o base.exr would overwrite its input 'base.exr'; write the relit image elsewhere\n"},
        {{"base.exr", "-o", "x.hdr"},
         "peabody relight: error: 'x.hdr': a recombined image is written as OpenEXR (every layer) or "
         "display-referred (.png, .jpg, .tif), not .hdr\n"},
        {{"nosuch.exr", "-o", "x.exr"}, "peabody relight: error: cannot read 'nosuch.exr': no such file\n"},
        {{"base.exr", "--frames", "1", "-o", "x.exr"},
         "peabody relight: error: --frames needs an input with a frame number (#### or %04d), and 'base.exr' has "
         "none\n"},
    };
    for (const Case& c : cases) {
        const auto r = s.relight(c.args);
        EXPECT_EQ(r.exit_code, 2) << c.err;
        EXPECT_EQ(r.err, c.err);
        EXPECT_EQ(r.out, "");
    }
    EXPECT_EQ(files_in(s.dir.path()), before) << "nothing was written";
}

TEST(RelightCli, AnUnwritableOutputIsAnIoFailure) {
    Studio s;
    s.render(kRendered, {"base.exr"});
    s.dir.write("file", "not a folder");
    const auto r = s.relight({"base.exr", "-o", "file/x.exr", "-o", "ok.exr", "--light", "key_bulb=off"});
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_NE(r.err.find("peabody relight: error: cannot write 'file/x.exr'"), std::string::npos) << r.err;
    EXPECT_TRUE(fs::exists(s / "ok.exr")) << "the other output is still written";
}

// ---- The study ----------------------------------------------------------------

TEST(RelightCli, StudyTilesEachLightAloneAllAndTheVariants) {
    Studio s;
    s.render(kRendered, {"base.exr", "base.png"}, {"--float"});
    const auto r = s.relight({"base.exr", "--study", "study.png", "--tile-width", "64", "--variant",
                              "warm: key_bulb=1,0.7,0.4 fill_bulb=off ambient=0.5", "--variant",
                              "cool:  key_bulb=0.2,0.3,1   ambient=2"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(r.out, "wrote study.png (5 tiles)\n");

    // Fresh renders of what each tile should show: a light alone is the
    // scene with the other light's colour and ambient at 0.
    const V3 zero{0, 0, 0};
    s.render({kRendered.key, kRendered.key_ambient, zero, zero}, {"key.png"});
    s.render({zero, zero, kRendered.fill, kRendered.fill_ambient}, {"fill.png"});
    s.render({{1, 0.7, 0.4}, times(kRendered.key_ambient, {0.5, 0.5, 0.5}), zero, zero}, {"warm.png"});
    s.render({{0.2, 0.3, 1},
              times(kRendered.key_ambient, {2, 2, 2}),
              kRendered.fill,
              times(kRendered.fill_ambient, {2, 2, 2})},
             {"cool.png"});
    const std::vector<std::string> expected{"key.png", "fill.png", "base.png", "warm.png", "cool.png"};

    // Layout (src/render/contact_sheet.h) of 5 tiles 64 wide from 64x48
    // images: H = 48, glyph scale 1, label strip 9, gap 8. Columns nearest
    // 16:9: 2 give 152x203 (|ln(0.749/1.778)| = 0.86), 3 give 224x138
    // (0.09), 4 give 296x138 (0.19): 3 columns, 2 rows.
    auto in = OIIO::ImageInput::open((s / "study.png").string());
    ASSERT_TRUE(in);
    ASSERT_EQ(in->spec().width, 224);
    ASSERT_EQ(in->spec().height, 138);
    std::vector<unsigned char> sheet(224 * 138 * 3);
    ASSERT_TRUE(in->read_image(0, 0, 0, 3, OIIO::TypeDesc::UINT8, sheet.data()));
    auto sheet_at = [&](int x, int y, int c) { return int(sheet[(static_cast<size_t>(y) * 224 + x) * 3 + c]); };
    for (size_t i = 0; i < expected.size(); ++i) {
        const int x0 = 8 + static_cast<int>(i % 3) * 72, y0 = 8 + static_cast<int>(i / 3) * 65;
        auto ref = OIIO::ImageInput::open((s / expected[i]).string());
        ASSERT_TRUE(ref);
        std::vector<unsigned char> px(64 * 48 * 4);
        ASSERT_TRUE(ref->read_image(0, 0, 0, 4, OIIO::TypeDesc::UINT8, px.data()));
        // Opaque pixels only: elsewhere the sheet shows its background
        // through. The tile is the image's size, so it is pasted unresized.
        int compared = 0, worst = 0;
        for (int y = 0; y < 48; ++y)
            for (int x = 0; x < 64; ++x) {
                const unsigned char* p = &px[(static_cast<size_t>(y) * 64 + x) * 4];
                if (p[3] != 255) continue;
                ++compared;
                for (int c = 0; c < 3; ++c) worst = std::max(worst, std::abs(sheet_at(x0 + x, y0 + y, c) - int(p[c])));
            }
        EXPECT_GT(compared, 64 * 48 / 3) << expected[i];  // the floor and the objects: about 40%
        // "all" is the stored beauty itself: exact. The others are sums of
        // layers a few float ulps from the fresh render: one 8-bit step.
        EXPECT_LE(worst, i == 2 ? 0 : 1) << expected[i];
    }
    // The labels: "all" in the 5x7 font is 'a' (14 pixels) and two 'l' (10
    // each), 34 pixels of the label colour (0.85: 217) in its strip.
    int lit = 0;
    for (int y = 8 + 48; y < 8 + 48 + 9; ++y)
        for (int x = 8 + 2 * 72; x < 8 + 2 * 72 + 64; ++x)
            lit += sheet_at(x, y, 0) == 217 && sheet_at(x, y, 1) == 217 && sheet_at(x, y, 2) == 217;
    EXPECT_EQ(lit, 34);
}

TEST(RelightCli, StudyAddsTheCommandLineLighting) {
    Studio s;
    s.render(kRendered, {"base.exr"});
    const auto r = s.relight({"base.exr", "--study", "study.png", "-o", "relit.exr", "--tile-width", "64", "--columns",
                              "4", "--light", "key_bulb=off"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(r.out, "wrote study.png (4 tiles)\nwrote relit.exr\n");
    auto in = OIIO::ImageInput::open((s / "study.png").string());
    ASSERT_TRUE(in);
    EXPECT_EQ(in->spec().width, 4 * 64 + 5 * 8);  // key_bulb, fill_bulb, all, relit
    EXPECT_EQ(in->spec().height, 48 + 9 + 2 * 8);
}
