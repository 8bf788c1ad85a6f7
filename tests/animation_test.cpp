// Motion evaluation (A.3.11, docs/motion.md): the posed scene at chosen
// times against poses worked out by hand from the documented rules.
#include <cmath>

#include <gtest/gtest.h>

#include "core/posing.h"
#include "motion/animation.h"
#include "support/test_support.h"

using namespace peabody;
using peabody::test::load_text;
using peabody::test::matrix_near;
using peabody::test::posed_segment;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180;

// The corrected elbow of A.3.5 (as in posing_test): the lower arm hangs from
// the upper arm's distal site, 30 cm down its z axis, bent about x.
const char* kElbow = R"(
figure arm {
    segment upper_arm { site proximal->location = trans(0,0,0); site distal->location = trans(0cm,0cm,30cm); }
    segment lower_arm { site proximal->location = trans(0,0,0); }
    joint elbow {
        connect upper_arm.distal to lower_arm.proximal;
        type = R(1,0,0);
        displacement = (90deg);
        ulimit = (180deg);
        llimit = (0deg);
    }
    root = upper_arm.proximal;
    location = trans(0cm,100cm,0cm);
}
)";

std::string motion(const std::string& name, const std::string& type, double start, double duration,
                   const std::string& control, const std::string& data, const std::string& figure = "arm",
                   bool off = false) {
    return "motion " + name + " {\n  figure = (figure)" + figure + ";\n  type = \"" + type +
           "\";\n  starttime = " + std::to_string(start) + "sec;\n  duration = " + std::to_string(duration) + "sec;\n" +
           (off ? "  off = 1;\n" : "") + "  velocitycontrol = \"" + control + "\";\n  data = " + data + ";\n}\n";
}

std::string elbow_to(double deg) { return "(1, jointref((figure)arm, \"elbow\"), (" + std::to_string(deg) + "deg))"; }

double elbow_deg(const Animation& a, double t) { return a.state_at(t).figures[0].joints[0].values[0] / kDeg; }

// Rx(a) * trans(0,0,30) * trans(0,100,0): the lower arm with the elbow at a.
std::vector<double> lower_arm_at(double deg) {
    const double c = std::cos(deg * kDeg), s = std::sin(deg * kDeg);
    return {1, 0, 0, 0, 0, c, s, 0, 0, -s, c, 0, 0, 100, 30, 1};
}

}  // namespace

// Each control takes the elbow from 90 deg to 0 deg over [1 s, 5 s]; at
// u = 0, 1/4, 1/2, 3/4, 1 the angle is 90 * (1 - s(u)) with s from the table
// of docs/motion.md.
TEST(Animation, JointUnderEachVelocityControl) {
    struct Case {
        const char* control;
        double s[5];
    };
    const Case cases[] = {{"constant", {0, 0.25, 0.5, 0.75, 1}},
                          {"accelerate", {0, 0.0625, 0.25, 0.5625, 1}},
                          {"decelerate", {0, 0.4375, 0.75, 0.9375, 1}},
                          {"ease in/ease out", {0, 0.15625, 0.5, 0.84375, 1}}};
    for (const Case& c : cases) {
        auto l = load_text(std::string(kElbow) + motion("bend", "joint", 1, 4, c.control, elbow_to(0)));
        ASSERT_FALSE(l->sink.has_errors()) << l->diagnostics();
        Animation a(l->scene);
        for (int i = 0; i < 5; ++i) EXPECT_NEAR(elbow_deg(a, 1 + i), 90 * (1 - c.s[i]), 1e-9) << c.control << " u=" << i / 4.0;
        EXPECT_NEAR(elbow_deg(a, 0), 90, 1e-12) << "before its start a motion has not moved";
        EXPECT_NEAR(elbow_deg(a, 100), 0, 1e-12) << "after its end the goal holds";
    }
}

TEST(Animation, JointMotionPosesTheFigure) {
    auto l = load_text(std::string(kElbow) + motion("bend", "joint", 0, 2, "constant", elbow_to(0)));
    ASSERT_FALSE(l->sink.has_errors()) << l->diagnostics();
    Animation a(l->scene);
    // t = 0.5: a quarter of the way from 90 to 0, so 67.5 deg.
    PosedScene p = posed_scene(l->scene, a.state_at(0.5));
    EXPECT_TRUE(matrix_near(posed_segment(p, "arm", "lower_arm").global, lower_arm_at(67.5)));
    EXPECT_TRUE(matrix_near(posed_segment(p, "arm", "upper_arm").global, {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 100, 0, 1}));
    EXPECT_NEAR(p.figures[0].joints[0].displacement.values[0], 67.5 * kDeg, 1e-12);
    EXPECT_TRUE(matrix_near(posed_scene(l->scene, a.state_at(2)).figures[0].segments[1].global, lower_arm_at(0)));
}

// m1 takes the elbow 90 -> 0 over [0, 2]; m2 starts at 1 (when m1 has it at
// 45) and takes it to 60 over [1, 3]. At 2: 45 + (60 - 45) / 2 = 52.5.
TEST(Animation, LaterMotionStartsFromThePoseAtItsStartAndOverrides) {
    const std::string m1 = motion("m1", "joint", 0, 2, "constant", elbow_to(0));
    const std::string m2 = motion("m2", "joint", 1, 2, "constant", elbow_to(60));
    for (const std::string& order : {m1 + m2, m2 + m1}) {
        auto l = load_text(std::string(kElbow) + order);
        ASSERT_FALSE(l->sink.has_errors()) << l->diagnostics();
        Animation a(l->scene);
        EXPECT_NEAR(elbow_deg(a, 0.5), 67.5, 1e-9);
        EXPECT_NEAR(elbow_deg(a, 1), 45, 1e-9);
        EXPECT_NEAR(elbow_deg(a, 2), 52.5, 1e-9);
        EXPECT_NEAR(elbow_deg(a, 3), 60, 1e-9);
        EXPECT_NEAR(elbow_deg(a, 9), 60, 1e-9);
    }
}

// Two motions starting together: the one written later is in force and starts
// from the same pose; a motion after both have ended starts from the end.
TEST(Animation, TiesGoToTheLaterWrittenMotion) {
    auto l = load_text(std::string(kElbow) + motion("a", "joint", 1, 2, "constant", elbow_to(0)) +
                       motion("b", "joint", 1, 2, "constant", elbow_to(170)) +
                       motion("c", "joint", 5, 1, "constant", elbow_to(100)));
    ASSERT_FALSE(l->sink.has_errors()) << l->diagnostics();
    Animation a(l->scene);
    EXPECT_NEAR(elbow_deg(a, 2), 130, 1e-9);  // 90 + (170 - 90) / 2
    EXPECT_NEAR(elbow_deg(a, 4), 170, 1e-9);
    EXPECT_NEAR(elbow_deg(a, 5.5), 135, 1e-9);  // 170 + (100 - 170) / 2
}

TEST(Animation, OffMotionsAndZeroDurations) {
    auto l = load_text(std::string(kElbow) + motion("disabled", "joint", 0, 2, "constant", elbow_to(0), "arm", true) +
                       motion("snap", "joint", 3, 0, "constant", elbow_to(10)));
    ASSERT_FALSE(l->sink.has_errors()) << l->diagnostics();
    Animation a(l->scene);
    EXPECT_NEAR(elbow_deg(a, 1), 90, 1e-12);
    EXPECT_NEAR(elbow_deg(a, 2.999), 90, 1e-12);
    EXPECT_NEAR(elbow_deg(a, 3), 10, 1e-12);  // a zero duration steps at its start
    EXPECT_EQ(a.executed_motions(), 1u);
    ASSERT_TRUE(a.span());
    EXPECT_EQ(a.span()->first, 3);
    EXPECT_EQ(a.span()->second, 3);
}

// The figure goes from trans(0,100,0) to xyz(0,90deg,0) * trans(100,100,0)
// over [0, 2]. At 1: 45 deg about y (slerp) and halfway in translation.
TEST(Animation, FigureMotionSlerpsRotationAndLerpsTranslation) {
    auto l = load_text(std::string(kElbow) +
                       motion("walk", "figure", 0, 2, "constant", "(xyz(0deg,90deg,0deg) * trans(100cm,100cm,0cm))"));
    ASSERT_FALSE(l->sink.has_errors()) << l->diagnostics();
    Animation a(l->scene);
    const double h = std::sqrt(0.5);
    // Ry(45) in row-vector form: x goes to (cos, 0, -sin).
    EXPECT_TRUE(matrix_near(a.state_at(1).figures[0].location, {h, 0, -h, 0, 0, 1, 0, 0, h, 0, h, 0, 50, 100, 0, 1}));
    EXPECT_TRUE(matrix_near(a.state_at(2).figures[0].location, {0, 0, -1, 0, 0, 1, 0, 0, 1, 0, 0, 0, 100, 100, 0, 1}));
    EXPECT_TRUE(matrix_near(a.state_at(-1).figures[0].location, {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 100, 0, 1}));
    // The whole figure moves with its location: the upper arm is at it.
    PosedScene p = posed_scene(l->scene, a.state_at(1));
    EXPECT_TRUE(matrix_near(posed_segment(p, "arm", "upper_arm").global, {h, 0, -h, 0, 0, 1, 0, 0, h, 0, h, 0, 50, 100, 0, 1}));
}

namespace {

const char* kLamp = R"(
figure lamp {
    light bulb { color = (1,1,1); ambient = (0.1,0.1,0.1); site base->location = trans(0,0,0); }
    location = trans(0cm,200cm,0cm);
}
)";

}  // namespace

TEST(Animation, LightFromItsCurrentColourOrAGivenStart) {
    auto l = load_text(std::string(kLamp) +
                       motion("dim", "light", 0, 2, "constant", "(segmentref((figure)lamp, \"bulb\"), (-1,-1,-1), (1,0,0))",
                              "lamp") +
                       motion("blue", "light", 4, 2, "decelerate", "(segmentref((figure)lamp, \"bulb\"), (0,0,1), (0,1,0))",
                              "lamp"));
    ASSERT_FALSE(l->sink.has_errors()) << l->diagnostics();
    Animation a(l->scene);
    auto color = [&](double t) { return posed_scene(l->scene, a.state_at(t)).lights.at(0).color; };
    EXPECT_EQ(color(-1), Imath::V3d(1, 1, 1));
    EXPECT_TRUE((color(1) - Imath::V3d(1, 0.5, 0.5)).length() < 1e-12);  // from its colour (1,1,1) halfway to red
    EXPECT_EQ(color(3), Imath::V3d(1, 0, 0));
    // The second starts from its own start colour: at u = 1/2, s = 0.75.
    EXPECT_TRUE((color(5) - Imath::V3d(0, 0.75, 0.25)).length() < 1e-12);
    EXPECT_EQ(color(7), Imath::V3d(0, 1, 0));
    EXPECT_EQ(posed_scene(l->scene, a.state_at(1)).lights.at(0).ambient, Imath::V3d(0.1, 0.1, 0.1));
}

TEST(Animation, CameraOfTheWindowMovesAndAWindowWithoutOneGetsACamera) {
    auto l = load_text(std::string(kLamp) + R"(
camera main_view { location = trans(0cm,0cm,100cm); window = "main"; }
camera side { location = trans(300cm,0cm,0cm); }
)" + motion("dolly", "camera", 0, 2, "constant", "(trans(0cm,0cm,500cm), \"main\", 400cm)", "lamp") +
                       motion("crane", "camera", 1, 1, "constant", "(trans(0cm,50cm,0cm), \"overhead\", 0cm)", "lamp"));
    ASSERT_FALSE(l->sink.has_errors()) << l->diagnostics();
    Animation a(l->scene);
    SceneState s = a.state_at(1);
    ASSERT_EQ(s.cameras.size(), 3u);
    EXPECT_EQ(s.cameras[0].name, "main_view");
    EXPECT_TRUE(matrix_near(s.cameras[0].global, {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 300, 1}));
    EXPECT_NEAR(s.cameras[0].vrpd, 200, 1e-12);  // from unset (0) to 400
    EXPECT_TRUE(matrix_near(s.cameras[1].global, {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 300, 0, 0, 1}));
    EXPECT_EQ(s.cameras[2].name, "overhead");
    EXPECT_EQ(s.cameras[2].window, "overhead");
    EXPECT_TRUE(matrix_near(s.cameras[2].global, {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 50, 0, 1}));
    EXPECT_NEAR(s.cameras[2].fov, 40 * kDeg, 1e-12);
}

namespace {

// The path of A.3.3 (scenes/reference/path.env) with a marker on the point
// site, and a second figure that can follow the path.
std::string route_scene() {
    return R"(
figure route {
    segment paths {
        site base->location = trans(0cm,0cm,0cm);
        site point->location = trans(0cm,0cm,0cm);
        site pnt0->location = trans(0cm,0cm,0cm);
        site pnt1->location = xyz(0deg,0deg,-38deg) * trans(3cm,62cm,-11cm);
        site pnt2->location = xyz(-180deg,-75deg,141deg) * trans(45cm,62cm,-86cm);
        site pnt3->location = xyz(-180deg,-10deg,141deg) * trans(112cm,62cm,-1cm);
        site pnt4->location = trans(136cm,62cm,75cm);
        path = ("spline", 31, (site)point, (site)pnt0, 0, (site)pnt1, 0.25, (site)pnt2, 0.50, (site)pnt3, 0.75, (site)pnt4, 1);
    }
    segment marker { site base->location = trans(0,0,0); }
    joint ride { connect paths.point to marker.base; }
    root = paths.base;
    location = trans(10cm,0cm,0cm);
}
figure rider {
    segment body { site base->location = trans(0,0,0); }
    location = trans(0cm,0cm,0cm);
}
)";
}

const PosedSite& site(const PosedSegment& s, const std::string& name) {
    for (const PosedSite& x : s.sites)
        if (x.name == name) return x;
    throw std::runtime_error("no site " + name);
}

}  // namespace

// Over [0, 4] at constant speed, t = 1, 2, 3 are the path times 0.25, 0.5,
// 0.75: the point site (and the marker riding it) is at pnt1, pnt2, pnt3
// exactly, position and orientation; "reverse" runs the other way.
TEST(Animation, PathMovesThePointSiteThroughItsSites) {
    for (const char* traversal : {"forward", "reverse"}) {
        auto l = load_text(route_scene() + motion("go", "path", 0, 4, "constant",
                                                  std::string("(segmentref((figure)route, \"paths\"), \"") + traversal + "\")",
                                                  "route"));
        ASSERT_FALSE(l->sink.has_errors()) << l->diagnostics();
        Animation a(l->scene);
        PosedScene still = posed_scene(l->scene);
        const bool forward = std::string(traversal) == "forward";
        for (int i = 0; i <= 4; ++i) {
            PosedScene p = posed_scene(l->scene, a.state_at(i));
            const PosedSegment& paths = posed_segment(p, "route", "paths");
            const std::string key = "pnt" + std::to_string(forward ? i : 4 - i);
            const Transform& want = site(posed_segment(still, "route", "paths"), key).global;
            EXPECT_TRUE(site(paths, "point").global.equalWithAbsError(want, 1e-9)) << traversal << " t=" << i;
            EXPECT_TRUE(posed_segment(p, "route", "marker").global.equalWithAbsError(want, 1e-9)) << traversal << " t=" << i;
        }
    }
}

TEST(Animation, FigurePathPlacesTheFigureOnThePathPoint) {
    auto l = load_text(route_scene() +
                       motion("follow", "figure path", 0, 4, "constant",
                              "(segmentref((figure)route, \"paths\"), \"forward\", (figure)rider)", "route"));
    ASSERT_FALSE(l->sink.has_errors()) << l->diagnostics();
    Animation a(l->scene);
    PosedScene still = posed_scene(l->scene);
    for (int i = 0; i <= 4; ++i) {
        PosedScene p = posed_scene(l->scene, a.state_at(i));
        const Transform& want = site(posed_segment(still, "route", "paths"), "pnt" + std::to_string(i)).global;
        EXPECT_TRUE(posed_segment(p, "rider", "body").global.equalWithAbsError(want, 1e-9)) << "t=" << i;
        EXPECT_TRUE(site(posed_segment(p, "route", "paths"), "point").global.equalWithAbsError(want, 1e-9)) << "t=" << i;
    }
    // pnt2 = xyz(-180,-75,141) * trans(45,62,-86), moved by the route's location.
    const Transform body = posed_segment(posed_scene(l->scene, a.state_at(2)), "rider", "body").global;
    EXPECT_NEAR(body[3][0], 55, 1e-9);
    EXPECT_NEAR(body[3][1], 62, 1e-9);
    EXPECT_NEAR(body[3][2], -86, 1e-9);
}

// A figure motion after a figure path starts where the path left the figure.
TEST(Animation, FigureMotionAfterAPathStartsAtThePathsEnd) {
    auto l = load_text(route_scene() +
                       motion("follow", "figure path", 0, 4, "constant",
                              "(segmentref((figure)route, \"paths\"), \"forward\", (figure)rider)", "route") +
                       motion("home", "figure", 4, 2, "constant", "(trans(146cm,0cm,75cm))", "rider"));
    ASSERT_FALSE(l->sink.has_errors()) << l->diagnostics();
    Animation a(l->scene);
    // At 4 the rider is at pnt4 = (146, 62, 75) unrotated; halfway home: (146, 31, 75).
    EXPECT_TRUE(matrix_near(a.state_at(5).figures[1].location, {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 146, 31, 75, 1}));
}

TEST(Animation, AFigureCannotFollowAPathOnItself) {
    auto l = load_text(route_scene() + motion("loop", "figure path", 0, 4, "constant",
                                              "(segmentref((figure)route, \"paths\"), \"forward\", (figure)route)", "route"));
    ASSERT_TRUE(l->sink.has_errors());
    EXPECT_NE(l->diagnostics().find("a figure cannot follow a site of its own"), std::string::npos) << l->diagnostics();
}

TEST(Animation, JointGoalBeyondItsLimitIsReported) {
    auto l = load_text(std::string(kElbow) + motion("over", "joint", 0, 1, "constant", elbow_to(200)));
    ASSERT_FALSE(l->sink.has_errors()) << l->diagnostics();
    EXPECT_NE(l->diagnostics().find("goal 200deg for degree of freedom 1 of joint 'elbow' is above its upper limit 180deg"),
              std::string::npos)
        << l->diagnostics();
}

// A joint without type moves rigidly between transforms: halfway from
// trans(0,0,0) to xyz(90deg,0,0) * trans(0,20,0) is Rx(45) at (0,10,0).
TEST(Animation, JointWithoutTypeInterpolatesItsTransform) {
    auto l = load_text(R"(
figure f {
    segment a { site s->location = trans(0,0,0); }
    segment b { site s->location = trans(0,0,0); }
    joint free { connect a.s to b.s; }
    location = trans(0,0,0);
}
)" + motion("m", "joint", 0, 2, "constant", "(1, \"free\", xyz(90deg,0deg,0deg) * trans(0cm,20cm,0cm))", "f"));
    ASSERT_FALSE(l->sink.has_errors()) << l->diagnostics();
    Animation a(l->scene);
    const double h = std::sqrt(0.5);
    EXPECT_TRUE(matrix_near(a.state_at(1).figures[0].joints[0].free_transform,
                            {1, 0, 0, 0, 0, h, h, 0, 0, -h, h, 0, 0, 10, 0, 1}));
}

// The pose at a time does not depend on which times were asked before.
TEST(Animation, EvaluationIsAPureFunctionOfTime) {
    auto l = load_text(std::string(kElbow) + motion("m1", "joint", 0, 2, "ease in/ease out", elbow_to(0)) +
                       motion("m2", "figure", 0.5, 3, "accelerate", "(trans(50cm,0cm,0cm))"));
    ASSERT_FALSE(l->sink.has_errors()) << l->diagnostics();
    Animation a(l->scene);
    SceneState first = a.state_at(1.7);
    for (double t : {3.0, 0.0, 1.2, 9.0}) (void)a.state_at(t);
    SceneState again = a.state_at(1.7);
    EXPECT_EQ(first.figures[0].joints[0].values, again.figures[0].joints[0].values);
    EXPECT_EQ(first.figures[0].location, again.figures[0].location);
    Animation fresh(l->scene);
    EXPECT_EQ(fresh.state_at(1.7).figures[0].location, first.figures[0].location);
}

// The motion group of move.mgp (scenes/reference/motions.env): arm4
// straightens joints 2-4 from 30 deg over [0, 1.005]; chain moves the figure
// over [0.495, 1.5]; bend takes joint3 to 45 deg over [1.5, 2.5].
TEST(Animation, ReferenceMotionGroup) {
    SourceManager sources;
    DiagnosticSink sink;
    Scene scene = load_scene(std::string(PEABODY_SCENES) + "/reference/motions.env", LoadOptions{}, sources, sink);
    ASSERT_FALSE(sink.has_errors()) << format_diagnostics(sink, sources);
    Animation a(scene);
    ASSERT_TRUE(a.span());
    EXPECT_EQ(a.span()->first, 0);
    EXPECT_NEAR(a.span()->second, 2.5, 1e-12);
    const Figure& chain = scene.figures[0];
    auto joint_deg = [&](double t, const char* name) {
        return a.state_at(t).figures[0].joints[chain.joint_index.at(name)].values[0] / kDeg;
    };
    EXPECT_NEAR(joint_deg(0.5025, "joint4"), 15, 1e-9);
    EXPECT_NEAR(joint_deg(1.2, "joint2"), 0, 1e-12);
    EXPECT_NEAR(joint_deg(2, "joint3"), 22.5, 1e-9);
    EXPECT_NEAR(joint_deg(3, "joint3"), 45, 1e-12);
    // Halfway through chain (t = 0.9975) the figure is halfway to its goal.
    EXPECT_TRUE(matrix_near(a.state_at(0.9975).figures[0].location, {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 2.81, 0, -101.135, 1}));
    EXPECT_TRUE(matrix_near(a.state_at(1.5).figures[0].location, {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 5.62, 0, -202.27, 1}));
}

// A motion group file with parameters (A.3.11): the figure and the times come
// from the instantiation, and jointref resolves against the figure given, so
// the same file moves each figure it is given.
TEST(Animation, MotionGroupParameters) {
    const std::string mgp = R"(
motiongroup (fig, start, length) {
    motion straighten {
        figure = fig;
        type = "joint";
        starttime = start;
        duration = length;
        velocitycontrol = "constant";
        data = (1, jointref(fig, "elbow"), (0deg));
    }
}
)";
    std::string text = R"(
figure ["arm.fig"] left;
figure ["arm.fig"] right;
motiongroup ["straighten.mgp"] ((figure)left, 1sec, 2sec) early;
motiongroup ["straighten.mgp"] ((figure)right, 3sec, 4sec) late;
)";
    // arm.fig: the elbow above as a figure file.
    std::string fig = kElbow;
    fig.replace(fig.find("figure arm {"), 12, "figure {");
    auto l = load_text(text, {{"arm.fig", fig}, {"straighten.mgp", mgp}});
    ASSERT_FALSE(l->sink.has_errors()) << l->diagnostics();
    ASSERT_EQ(l->scene.motions.size(), 2u);
    EXPECT_EQ(l->scene.motions[0].group, "early");
    Animation a(l->scene);
    auto elbow = [&](double t, size_t figure) { return a.state_at(t).figures[figure].joints[0].values[0] / kDeg; };
    EXPECT_NEAR(elbow(2, 0), 45, 1e-9);  // left: halfway over [1, 3]
    EXPECT_NEAR(elbow(2, 1), 90, 1e-9);  // right has not started
    EXPECT_NEAR(elbow(5, 0), 0, 1e-9);
    EXPECT_NEAR(elbow(5, 1), 45, 1e-9);  // halfway over [3, 7]
    ASSERT_TRUE(a.span());
    EXPECT_EQ(a.span()->first, 1);
    EXPECT_EQ(a.span()->second, 7);
}

// A motion may be declared in pieces (A.3.9, "reading a file again resets
// the fields it gives"): '->' statements and later blocks set the fields they
// name and keep the others; the field order applies within one declaration,
// and a motion that is still missing a field once everything is read is an
// error.
TEST(Animation, MotionsDeclaredInPieces) {
    auto l = load_text(std::string(kElbow) + motion("m", "joint", 0, 1, "constant", elbow_to(10)) + R"(
motion m->duration = 4sec;
motion n->figure = (figure)arm;
motion n->type = "joint";
motion n->starttime = 0sec;
motion n->duration = 2sec;
motion n->data = (1, jointref((figure)arm, "elbow"), (30deg));
motion n { duration = 3sec; }
)");
    ASSERT_FALSE(l->sink.has_errors()) << l->diagnostics();
    ASSERT_EQ(l->scene.motions.size(), 2u);
    EXPECT_EQ(l->scene.motions[0].duration, 4);
    EXPECT_EQ(l->scene.motions[0].type, "joint");
    EXPECT_EQ(l->scene.motions[1].duration, 3);
    Animation a(l->scene);
    // n (written later, same start) is in force: 90 -> 30 over [0, 3]; at 1 s, 70.
    EXPECT_NEAR(elbow_deg(a, 1), 70, 1e-9);

    auto lone = load_text(std::string(kElbow) + "motion lone->duration = 2sec;\n");
    EXPECT_EQ(lone->messages(), (std::vector<std::string>{"main.env:15:1: error: motion 'lone' has no 'figure' field",
                                                          "main.env:15:1: error: motion 'lone' has no 'type' field",
                                                          "main.env:15:1: error: motion 'lone' has no 'starttime' field",
                                                          "main.env:15:1: error: motion 'lone' has no 'data' field"}));
}

TEST(Animation, CameraMotionDepthCannotBeNegative) {
    auto l = load_text(std::string(kLamp) +
                       motion("dolly", "camera", 0, 1, "constant", "(trans(0cm,0cm,100cm), \"w\", -30cm)", "lamp"));
    ASSERT_TRUE(l->sink.has_errors());
    EXPECT_NE(l->diagnostics().find("motion 'dolly': vrpd is a depth and cannot be negative"), std::string::npos)
        << l->diagnostics();
}

// A joint named in another figure that has no such joint is reported as
// unknown there, not as belonging to it.
TEST(Animation, UnknownJointOfAnotherFigure) {
    auto l = load_text(std::string(kElbow) + std::string(kLamp) +
                       motion("m", "joint", 0, 1, "constant", "(1, \"lamp.zz\", (10deg))"));
    ASSERT_TRUE(l->sink.has_errors());
    EXPECT_NE(l->diagnostics().find("names unknown joint 'zz' of figure 'lamp'"), std::string::npos) << l->diagnostics();
}

// A camera added for a window without one starts where the earliest of its
// motions goes, whatever order they are written in; motions with no window
// name share one camera, "camera".
TEST(Animation, AddedCameraStartsAtItsEarliestMotionsGoal) {
    auto l = load_text(std::string(kLamp) +
                       motion("late", "camera", 2, 1, "constant", "(trans(0cm,0cm,900cm), \"w\", 0cm)", "lamp") +
                       motion("early", "camera", 0, 1, "constant", "(trans(0cm,0cm,100cm), \"w\", 0cm)", "lamp") +
                       motion("a", "camera", 0, 1, "constant", "(trans(0cm,10cm,0cm), \"\", 0cm)", "lamp") +
                       motion("b", "camera", 1, 1, "constant", "(trans(0cm,30cm,0cm), \"\", 0cm)", "lamp"));
    ASSERT_FALSE(l->sink.has_errors()) << l->diagnostics();
    Animation a(l->scene);
    ASSERT_EQ(a.state_at(0).cameras.size(), 2u);
    auto z = [&](double t) { return a.state_at(t).cameras[0].global[3][2]; };
    EXPECT_NEAR(z(-1), 100, 1e-9);
    EXPECT_NEAR(z(1.5), 100, 1e-9);
    EXPECT_NEAR(z(2.5), 500, 1e-9);  // halfway from 100 to 900
    EXPECT_EQ(a.state_at(0).cameras[1].name, "camera");
    EXPECT_NEAR(a.state_at(1.5).cameras[1].global[3][1], 20, 1e-9);  // halfway from 10 to 30
}
