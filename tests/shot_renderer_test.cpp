// The shot API (render/shot_renderer.h) in-process: what a frame looks like
// is decided there, for every caller alike: the camera chosen, the default
// headlight, the metadata, and pixels that do not depend on the frames
// rendered before.
#include <gtest/gtest.h>

#include <tbb/global_control.h>

#include <memory>
#include <optional>

#include "core/error.h"
#include "core/loader.h"
#include "motion/animation.h"
#include "render/shot_renderer.h"
#include "support/test_support.h"

using namespace peabody;
using peabody::test::TempDir;

namespace {

const std::string kShot = std::string(PEABODY_SCENES) + "/shot/shot.env";

// A scene loaded from a file, with its animation: what a shot is built from.
struct Loaded {
    SourceManager sources;
    DiagnosticSink sink;
    Scene scene;
    std::optional<Animation> animation;
    explicit Loaded(const std::string& path) : scene(load_scene(path, LoadOptions{}, sources, sink)) {
        EXPECT_FALSE(sink.has_errors()) << format_diagnostics(sink, sources);
        animation.emplace(scene);
    }
};

ShotSettings small() {
    ShotSettings s;
    s.width = 40;
    s.height = 24;
    s.spp = 2;
    return s;
}

}  // namespace

// Frame 10 rendered first equals frame 10 rendered after frames 0 to 9 by
// the same shot: posing is direct, and nothing of one frame stays in the
// next. Its metadata says which frame, time and camera it is.
TEST(ShotRenderer, AFrameDoesNotDependOnTheFramesBeforeIt) {
    tbb::global_control one_thread(tbb::global_control::max_allowed_parallelism, 1);
    Loaded shot_env(kShot);
    ShotRenderer alone(shot_env.scene, *shot_env.animation, small(), shot_env.sink);
    const ShotFrame first = alone.render(10);

    ShotRenderer sequence(shot_env.scene, *shot_env.animation, small(), shot_env.sink);
    for (int f = 0; f < 10; ++f) sequence.render(f);
    const ShotFrame tenth = sequence.render(10);
    EXPECT_EQ(first.film.rgba, tenth.film.rgba);
    EXPECT_EQ(first.film.lights, tenth.film.lights);

    const ImageMetadata& m = tenth.metadata;
    EXPECT_EQ(m.frame, 10);
    EXPECT_DOUBLE_EQ(m.time, 10 / 24.0);
    EXPECT_EQ(m.spp, 2);
    EXPECT_EQ(m.fps, 24);
    EXPECT_EQ(m.camera, sequence.camera().name);
    EXPECT_EQ(sequence.camera().kind, ShotCamera::SceneCamera);
    EXPECT_EQ(m.lights.size(), 2u);
    EXPECT_FALSE(sequence.default_lighting());
    EXPECT_TRUE(m.fingerprint.empty()) << "the command's, not the shot's";
}

TEST(ShotRenderer, AnUnknownCameraIsAnInputError) {
    Loaded shot_env(kShot);
    ShotSettings s = small();
    s.camera = "nowhere";
    try {
        ShotRenderer shot(shot_env.scene, *shot_env.animation, s, shot_env.sink);
        FAIL() << "no error";
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::Input);
        EXPECT_EQ(std::string(e.what()).rfind("--camera: no camera 'nowhere' in " + kShot + " (cameras: ", 0), 0u)
            << e.what();
    }
}

// A fixed transform wins over the scene's cameras and stays put.
TEST(ShotRenderer, ACameraTransformIsFixed) {
    Loaded shot_env(kShot);
    ShotSettings s = small();
    s.camera_transform = Transform().setTranslation(Imath::V3d(0, 150, 600));
    ShotRenderer shot(shot_env.scene, *shot_env.animation, s, shot_env.sink);
    EXPECT_EQ(shot.camera().kind, ShotCamera::Fixed);
    EXPECT_EQ(shot.camera().name, "command line");
    EXPECT_EQ(shot.render(0).metadata.world_to_camera, shot.render(40).metadata.world_to_camera);
}

// Without a light: a warning, and every frame lit by the default headlight,
// recorded as the light "default"; without a camera, the automatic view.
TEST(ShotRenderer, WithoutALightTheDefaultHeadlightAndAWarning) {
    TempDir dir;
    dir.write("wall.pss", "-50 -50 0  50 -50 0  50 50 0  -50 50 0\n;;\n1 2 3 4;\n;;\n");
    const std::string env = dir.write("dark.env", R"(
figure wall {
    segment s { psurf = "wall.pss"; site base->location = trans(0,0,0); }
    root = s.base;
}
)");
    Loaded dark(env);
    const size_t warnings = dark.sink.warning_count();
    ShotRenderer shot(dark.scene, *dark.animation, small(), dark.sink);
    EXPECT_TRUE(shot.default_lighting());
    EXPECT_EQ(dark.sink.warning_count(), warnings + 1);
    EXPECT_EQ(shot.camera().name, "auto");
    const ShotFrame f = shot.render(1);
    ASSERT_EQ(f.metadata.lights.size(), 1u);
    EXPECT_EQ(f.metadata.lights[0].layer, "default");
    EXPECT_EQ(f.film.light_names, std::vector<std::string>{"default"});
}
