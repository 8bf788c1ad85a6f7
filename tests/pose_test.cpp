// The flat pose (core/pose.h, posing.h, pose_view.h): the ids, every number
// equal bit for bit to forward kinematics computed here on its own (the
// rules of docs/conventions.md "Posing", walked as the posing plan orders
// them), and posing a frame again allocating nothing.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <new>

#include "core/loader.h"
#include "core/pose.h"
#include "core/pose_view.h"
#include "core/posing.h"
#include "motion/animation.h"
#include "motion/frame_list.h"
#include "support/test_support.h"

// Every operator new of this test executable is counted, so that a test can
// say that a call allocated nothing (the count before and after it is the
// same). A counter is the one thing that can see that; only these tests
// read it. Every form that is not over-aligned is replaced, throwing and
// not, single and array, so that each delete meets the new it belongs to
// (AddressSanitizer checks that they match).
namespace {
std::atomic<size_t> g_allocations{0};

void* counted_allocation(std::size_t n) noexcept {
    ++g_allocations;
    return std::malloc(n ? n : 1);
}
void* counted_allocation_or_throw(std::size_t n) {
    if (void* p = counted_allocation(n)) return p;
    throw std::bad_alloc();
}
}  // namespace

// (GCC, seeing a delete inlined where the pointer came from new, does not
// know that this new is malloc.)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void* operator new(std::size_t n) { return counted_allocation_or_throw(n); }
void* operator new[](std::size_t n) { return counted_allocation_or_throw(n); }
void* operator new(std::size_t n, const std::nothrow_t&) noexcept { return counted_allocation(n); }
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept { return counted_allocation(n); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { std::free(p); }
#pragma GCC diagnostic pop

using namespace peabody;
using peabody::test::load_text;
using peabody::test::matrix_near;

namespace {

namespace fs = std::filesystem;

const std::string kShot = std::string(PEABODY_SCENES) + "/shot/shot.env";

// ---- forward kinematics on its own ----

Transform inverse_of(const Transform& m) {
    if (std::abs(m.determinant()) < 1e-300) return m;
    return m.gjInverse();
}

// Each segment's global transform: the root segment hangs from its root
// site at the figure's location; a segment reached across a joint in its
// direction is location(to)^-1 * J * location(from) * global(from segment),
// against it location(from)^-1 * J^-1 * location(to) * global(to segment);
// anything else stays at the figure's location.
std::vector<Transform> globals_of(const Figure& f, const FigureState& state) {
    std::vector<Transform> global(f.segments.size(), state.location);
    auto site = [&](int segment, int s) {
        return site_location(f.segments[static_cast<size_t>(segment)], segment, s, state);
    };
    for (const PoseStep& step : f.plan) {
        const size_t placed = static_cast<size_t>(step.segment);
        if (step.joint < 0) {
            global[placed] = step.segment == f.root_segment ? inverse_of(site(step.segment, f.root_site)) * state.location
                                                            : state.location;
            continue;
        }
        const Joint& j = f.joints[static_cast<size_t>(step.joint)];
        const Transform jt = joint_transform(j, state.joints[static_cast<size_t>(step.joint)]);
        if (step.forward)
            global[static_cast<size_t>(j.to_segment)] = inverse_of(site(j.to_segment, j.to_site)) * jt *
                                                        (site(j.from_segment, j.from_site) *
                                                         global[static_cast<size_t>(j.from_segment)]);
        else
            global[static_cast<size_t>(j.from_segment)] = inverse_of(site(j.from_segment, j.from_site)) *
                                                          inverse_of(jt) *
                                                          (site(j.to_segment, j.to_site) *
                                                           global[static_cast<size_t>(j.to_segment)]);
    }
    return global;
}

// Every number of `pose` and what `view` shows equal, bit for bit, to
// forward kinematics of `state` computed on its own; `where` names the case.
void expect_pose_of(const Scene& scene, const SceneState& state, const Pose& pose, const std::string& where) {
    const PoseView view(scene, pose, state);
    ASSERT_EQ(view.figure_count(), scene.figures.size()) << where;
    uint32_t id = 0;
    size_t light = 0;
    for (size_t f = 0; f < scene.figures.size(); ++f) {
        const Figure& fig = scene.figures[f];
        const FigureState& fs = state.figures[f];
        const std::vector<Transform> expected = globals_of(fig, fs);
        const FigureView figure = view.figure(f);
        EXPECT_EQ(figure.name(), fig.name) << where;
        EXPECT_EQ(figure.location(), fs.location) << where;
        for (size_t s = 0; s < fig.segments.size(); ++s, ++id) {
            const Segment& seg = fig.segments[s];
            const std::string at = where + ": " + fig.name + "." + seg.name;
            const SegmentView segment = figure.segment(s);
            EXPECT_EQ(segment.id(), id) << at;
            EXPECT_EQ(segment.name(), seg.name) << at;
            // Exact: the same operations in the same order give the same bits.
            EXPECT_EQ(pose.segments[id], expected[s]) << at;
            EXPECT_EQ(segment.global(), expected[s]) << at;
            for (size_t k = 0; k < seg.sites.size(); ++k) {
                EXPECT_EQ(segment.site_name(k), seg.sites[k].name) << at;
                EXPECT_EQ(segment.site_global(k),
                          site_location(seg, static_cast<int>(s), static_cast<int>(k), fs) * expected[s])
                    << at << "." << seg.sites[k].name;
            }
            if (!seg.is_light) continue;
            ASSERT_LT(light, view.light_count()) << at;
            const LightView l = view.light(light);
            EXPECT_EQ(l.figure_name(), fig.name) << at;
            EXPECT_EQ(l.segment_name(), seg.name) << at;
            EXPECT_EQ(l.position(), Imath::V3d(expected[s][3][0], expected[s][3][1], expected[s][3][2])) << at;
            EXPECT_EQ(l.color(), fs.light_colors[s]) << at;
            EXPECT_EQ(l.ambient(), seg.light_ambient) << at;
            ++light;
        }
        for (size_t j = 0; j < fig.joints.size(); ++j) {
            EXPECT_EQ(figure.joint(j).name(), fig.joints[j].name) << where;
            EXPECT_EQ(figure.joint(j).transform(), joint_transform(fig.joints[j], fs.joints[j])) << where;
        }
    }
    EXPECT_EQ(pose.segments.size(), id) << where;
    EXPECT_EQ(view.light_count(), light) << where;
    ASSERT_EQ(view.camera_count(), state.cameras.size()) << where;
    for (size_t c = 0; c < state.cameras.size(); ++c) {
        const CameraView camera = view.camera(c);
        EXPECT_EQ(camera.name(), state.cameras[c].name) << where;
        EXPECT_EQ(camera.window(), state.cameras[c].window) << where;
        EXPECT_EQ(camera.global(), state.cameras[c].global) << where;
        EXPECT_EQ(camera.fov(), state.cameras[c].fov) << where;
        EXPECT_EQ(camera.vrpd(), state.cameras[c].vrpd) << where;
    }
}

// The frames a render of the scene's motions takes at 24 fps, every
// `step`-th and the last; frame 0 alone without motions.
std::vector<double> times_of(const Animation& animation, int step) {
    std::vector<double> times;
    if (!animation.span()) return {0.0};
    const FrameList span = frames_spanning(animation.span()->first, animation.span()->second, 24);
    for (size_t i = 0; i < span.frames.size(); ++i)
        if (i % static_cast<size_t>(step) == 0 || i + 1 == span.frames.size())
            times.push_back(frame_time(span.frames[i], 24));
    return times;
}

// An arm re-rooted at its hand end, so that both joints are walked against
// their direction; a lamp on the forearm whose colour a light motion
// changes; a figure motion; a camera moved by a motion, and one a camera
// motion adds for its window.
const char* kReRooted = R"(
figure arm {
    segment upper_arm { site proximal->location = trans(0,0,0); site distal->location = trans(0cm,0cm,30cm); }
    segment lower_arm {
        site proximal->location = trans(0,0,0);
        site socket->location = trans(0cm,3cm,10cm);
        site distal->location = xyz(0deg,20deg,0deg) * trans(0cm,0cm,25cm);
    }
    segment hand { site wrist->location = trans(0,0,0); site tip->location = trans(0cm,2cm,8cm); }
    light lamp { color = (1,0.5,0.25); ambient = (0.1,0.1,0.1); site base->location = trans(0,0,0); }
    joint elbow { connect upper_arm.distal to lower_arm.proximal; type = R(1,0,0); displacement = (90deg); }
    joint wrist { connect lower_arm.distal to hand.wrist; type = R(0,0,1) * T(0,1,0); displacement = (30deg, 2cm); }
    joint bulb { connect lower_arm.socket to lamp.base; displacement = trans(0,5,0); }
    root = hand.tip;
    location = xyz(0deg,90deg,0deg) * trans(10cm,100cm,-5cm);
}
figure floor { segment slab { site base->location = trans(0,0,0); } }
camera c { location = trans(0cm,100cm,500cm); fov = 50deg; window = "main"; }
motion bend {
    figure = (figure)arm; type = "joint"; starttime = 0sec; duration = 2sec; velocitycontrol = "constant";
    data = (1, jointref((figure)arm, "elbow"), (10deg));
}
motion turn {
    figure = (figure)arm; type = "joint"; starttime = 0.5sec; duration = 1sec; velocitycontrol = "ease in/ease out";
    data = (1, jointref((figure)arm, "wrist"), (-45deg, 0cm));
}
motion move {
    figure = (figure)arm; type = "figure"; starttime = 1sec; duration = 1sec; velocitycontrol = "accelerate";
    data = (xyz(0deg,45deg,0deg) * trans(0cm,120cm,0cm));
}
motion warm {
    figure = (figure)arm; type = "light"; starttime = 0sec; duration = 2sec; velocitycontrol = "decelerate";
    data = (segmentref((figure)arm, "lamp"), (-1,-1,-1), (1,0.3,0.1));
}
motion dolly {
    figure = (figure)arm; type = "camera"; starttime = 0sec; duration = 2sec; velocitycontrol = "constant";
    data = (trans(0cm,100cm,300cm), "main", 250cm);
}
motion pan {
    figure = (figure)arm; type = "camera"; starttime = 0.5sec; duration = 1sec; velocitycontrol = "constant";
    data = (xyz(0deg,90deg,0deg) * trans(400cm,100cm,0cm), "side", 0cm);
}
)";

}  // namespace

TEST(FlatPose, IdsAreFigureByFigureAndLightsInOrder) {
    auto l = load_text(R"(
figure a {
    segment s0 { site base->location = trans(0,0,0); }
    light s1 { site base->location = trans(0,0,0); }
    segment s2 { site base->location = trans(0,0,0); }
}
figure b { location = trans(0,0,0); }
figure c { light t0 { site base->location = trans(0,0,0); } light t1 { site base->location = trans(0,0,0); } }
)");
    ASSERT_FALSE(l->sink.has_errors()) << l->diagnostics();
    const Pose pose(l->scene);
    const PoseLayout& layout = pose.layout;
    ASSERT_EQ(layout.figure_count(), 3u);
    EXPECT_EQ(layout.segment_count(), 5u);
    EXPECT_EQ(layout.first_segment(0), 0u);
    EXPECT_EQ(layout.first_segment(1), 3u);
    EXPECT_EQ(layout.segments_of(1), 0u);
    EXPECT_EQ(layout.first_segment(2), 3u);
    EXPECT_EQ(layout.segment_id(2, 1), 4u);
    EXPECT_EQ(layout.lights(), (std::vector<SegmentRef>{{0, 1}, {2, 0}, {2, 1}}));
    EXPECT_EQ(pose.segments.size(), 5u);
    EXPECT_EQ(pose.lights.size(), 3u);
    EXPECT_TRUE(layout.fits(l->scene));

    // Another scene's layout does not fit, and posing into its pose makes
    // the pose again for this scene.
    auto other = load_text("figure a { light s0 { site base->location = trans(0,0,0); } segment s1 { } segment s2 { } }\n");
    ASSERT_FALSE(other->sink.has_errors()) << other->diagnostics();
    EXPECT_FALSE(layout.fits(other->scene));
    Pose reused(l->scene);
    const SceneState state = initial_state(other->scene);
    pose_scene(other->scene, state, reused);
    EXPECT_TRUE(reused.layout.fits(other->scene));
    expect_pose_of(other->scene, state, reused, "the other scene");
}

TEST(FlatPose, ReRootedFigureEqualsForwardKinematicsBitForBit) {
    auto l = load_text(kReRooted);
    ASSERT_FALSE(l->sink.has_errors()) << l->diagnostics();
    const Scene& scene = l->scene;
    // Every joint is walked against its direction but the bulb's.
    size_t backward = 0;
    for (const PoseStep& step : scene.figures[0].plan) backward += step.joint >= 0 && !step.forward;
    EXPECT_EQ(backward, 2u);
    const Animation animation(scene);
    SceneState state = initial_state(scene);
    Pose pose(scene);
    pose_scene(scene, state, pose);
    expect_pose_of(scene, state, pose, "initial state");
    // The hand's tip is the root, where the figure's location puts it.
    const PoseView view(scene, pose, state);
    const SegmentView hand = view.figure(0).segment(2);
    EXPECT_TRUE(matrix_near(hand.site_global(1), {0, 0, -1, 0, 0, 1, 0, 0, 1, 0, 0, 0, 10, 100, -5, 1}, 1e-12));
    // The elbow stays where both its sites meet.
    const Transform distal = view.figure(0).segment(0).site_global(1);
    const Transform proximal = view.figure(0).segment(1).site_global(0);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(distal[3][c], proximal[3][c], 1e-9);
    for (double t : {0.0, 0.25, 0.5, 0.75, 1.0, 1.3, 1.5, 2.0, 2.5}) {
        animation.state_at(t, state);
        pose_scene(scene, state, pose);
        expect_pose_of(scene, state, pose, "t = " + std::to_string(t));
        EXPECT_EQ(state.cameras.size(), 2u);
    }
}

TEST(FlatPose, EveryShippedSceneEqualsForwardKinematicsBitForBit) {
    size_t scenes = 0, poses = 0;
    for (const auto& entry : fs::recursive_directory_iterator(PEABODY_SCENES)) {
        if (entry.path().extension() != ".env") continue;
        SourceManager sources;
        DiagnosticSink sink;
        const Scene scene = load_scene(entry.path().string(), LoadOptions{}, sources, sink);
        if (sink.has_errors()) continue;
        ++scenes;
        const Animation animation(scene);
        // One state and one pose for every time, as a shot poses its frames.
        SceneState state = initial_state(scene);
        Pose pose(scene);
        pose_scene(scene, state, pose);
        expect_pose_of(scene, state, pose, entry.path().string() + " as written");
        for (double t : times_of(animation, 5)) {
            animation.state_at(t, state);
            pose_scene(scene, state, pose);
            expect_pose_of(scene, state, pose, entry.path().string() + " at " + std::to_string(t));
            ++poses;
        }
    }
    EXPECT_GE(scenes, 10u);
    EXPECT_GE(poses, 30u);
}

// A state and a pose filled frame after frame keep their memory: evaluating
// and posing a frame again allocates nothing. The demo shot has every motion
// type, a figure path among them.
TEST(FlatPose, PosingAnotherFrameAllocatesNothing) {
    SourceManager sources;
    DiagnosticSink sink;
    const Scene scene = load_scene(kShot, LoadOptions{}, sources, sink);
    ASSERT_FALSE(sink.has_errors());
    const Animation animation(scene);
    SceneState state;
    Pose pose(scene);
    animation.state_at(1.0, state);
    pose_scene(scene, state, pose);
    const Transform* segments = pose.segments.data();
    for (double t : {2.5, 0.1, 3.9, 1.0}) {
        const size_t before = g_allocations.load();
        animation.state_at(t, state);
        const size_t evaluating = g_allocations.load();
        pose_scene(scene, state, pose);
        const size_t posing = g_allocations.load();
        EXPECT_EQ(evaluating - before, 0u) << "Animation::state_at allocated at " << t;
        EXPECT_EQ(posing - evaluating, 0u) << "pose_scene allocated at " << t;
        EXPECT_EQ(pose.segments.data(), segments);
    }
    // The same as a fresh state and pose give (which allocate: the count sees it).
    const size_t before = g_allocations.load();
    const SceneState fresh = animation.state_at(1.0);
    EXPECT_GT(g_allocations.load() - before, 0u);
    Pose fresh_pose(scene);
    pose_scene(scene, fresh, fresh_pose);
    EXPECT_EQ(pose.segments, fresh_pose.segments);
    expect_pose_of(scene, fresh, pose, "t = 1 after other frames");
}
