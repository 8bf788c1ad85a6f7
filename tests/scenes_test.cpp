// The shipped scenes through `peabody inspect --json`, as a user runs it,
// against transforms derived by hand in tests/data/scenes_expected.md.
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "support/test_support.h"

using nlohmann::json;
using peabody::test::run_peabody;

namespace {

const double c15 = 0.965926, s15 = 0.258819, c20 = 0.939693, s20 = 0.342020, c30 = 0.866025, r2 = 0.707107;

json inspect(const std::string& scene) {
    peabody::test::RunResult r = run_peabody({"inspect", std::string(PEABODY_SCENES) + "/" + scene, "--json"});
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return json::parse(r.out);
}

const json& find(const json& list, const std::string& name) {
    for (const json& item : list)
        if (item.at("name") == name) return item;
    throw std::runtime_error("not found: " + name);
}

::testing::AssertionResult near(const json& m, const std::vector<double>& expected, double tol = 1e-5) {
    if (!m.is_array() || m.size() != 16) return ::testing::AssertionFailure() << "not 16 numbers: " << m.dump();
    for (size_t i = 0; i < 16; ++i)
        if (std::abs(m[i].get<double>() - expected[i]) > tol)
            return ::testing::AssertionFailure() << "entry " << i << " is " << m[i] << ", expected " << expected[i]
                                                 << "\n  " << m.dump();
    return ::testing::AssertionSuccess();
}

std::vector<double> trans(double x, double y, double z) { return {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, x, y, z, 1}; }

const json& segment(const json& scene, const std::string& fig, const std::string& seg) {
    return find(find(scene.at("figures"), fig).at("segments"), seg);
}

}  // namespace

TEST(Scenes, TwoCubes) {
    json s = inspect("reference/two_cubes.env");
    EXPECT_TRUE(near(segment(s, "corner_cube", "box").at("global"), trans(-150, 0, 0)));
    EXPECT_TRUE(near(segment(s, "centered_cube", "box").at("global"), trans(100, 50, 50)));
    // Both cubes have 8 nodes and 6 faces (Figures A.1, A.2).
    ASSERT_EQ(s.at("psurfs").size(), 2u);
    for (const json& p : s.at("psurfs")) {
        EXPECT_EQ(p.at("nodes"), 8);
        EXPECT_EQ(p.at("faces"), 6);
    }
}

TEST(Scenes, ThingsFromAFigureFile) {
    json s = inspect("reference/things.env");
    EXPECT_TRUE(near(segment(s, "a", "x").at("global"), trans(0, 0, 0)));
    EXPECT_TRUE(near(segment(s, "a", "y").at("global"), trans(100, 100, 100)));
    EXPECT_TRUE(near(segment(s, "b", "x").at("global"), trans(300, 0, 0)));
    EXPECT_TRUE(near(segment(s, "b", "y").at("global"), trans(400, 100, 100)));
    // One psurf file named by two figures is loaded once.
    EXPECT_EQ(s.at("psurfs").size(), 2u);
}

TEST(Scenes, ParameterisedFigure) {
    json s = inspect("reference/thing_params.env");
    EXPECT_TRUE(near(segment(s, "a", "y").at("global"), trans(100, 50, 0)));
    EXPECT_TRUE(near(segment(s, "b", "x").at("global"), trans(0, 0, 150)));
    EXPECT_TRUE(near(segment(s, "b", "y").at("global"), trans(200, 40, 150)));
}

TEST(Scenes, CorrectedElbow) {
    json s = inspect("reference/elbow.env");
    EXPECT_TRUE(near(segment(s, "arm", "upper_arm").at("global"), trans(0, 100, 0)));
    EXPECT_TRUE(near(segment(s, "arm", "lower_arm").at("global"), {1, 0, 0, 0, 0, 0, 1, 0, 0, -1, 0, 0, 0, 100, 30, 1}));
    const json& elbow = find(find(s.at("figures"), "arm").at("joints"), "elbow");
    EXPECT_EQ(elbow.at("from"), "upper_arm.distal");
    EXPECT_EQ(elbow.at("to"), "lower_arm.proximal");
    EXPECT_EQ(elbow.at("type"), "R(1,0,0)");
    EXPECT_NEAR(elbow.at("displacement")[0].get<double>(), 90.0, 1e-9);
    EXPECT_NEAR(elbow.at("ulimit")[0].get<double>(), 180.0, 1e-9);
    EXPECT_NEAR(elbow.at("llimit")[0].get<double>(), 0.0, 1e-9);
}

TEST(Scenes, BallJointWarnsAndPoses) {
    peabody::test::RunResult check = run_peabody({"check", std::string(PEABODY_SCENES) + "/reference/ball_joint.env"});
    EXPECT_EQ(check.exit_code, 0);
    EXPECT_NE(check.err.find("warning: llimit of joint 'luceille_ball_joint' has 2 values for 3 degrees of freedom"),
              std::string::npos)
        << check.err;
    json s = inspect("reference/ball_joint.env");
    EXPECT_TRUE(near(segment(s, "luceille", "arm").at("global"),
                     {0, c30, 0.5, 0, -r2, -0.353553, 0.612372, 0, r2, -0.353553, 0.612372, 0, 20, 55, 0, 1}));
    const json& j = find(find(s.at("figures"), "luceille").at("joints"), "luceille_ball_joint");
    EXPECT_TRUE(j.at("llimit")[2].is_null());  // the missing limit is unbounded
}

TEST(Scenes, PathSites) {
    json s = inspect("reference/path.env");
    const json& paths = segment(s, "route", "paths");
    EXPECT_TRUE(near(find(paths.at("sites"), "pnt1").at("global"),
                     {0.788011, -0.615661, 0, 0, 0.615661, 0.788011, 0, 0, 0, 0, 1, 0, 3, 62, -11, 1}));
    EXPECT_TRUE(near(find(paths.at("sites"), "pnt4").at("global"), trans(136, 62, 75)));
    EXPECT_EQ(paths.at("path").at("samples"), 31);
    EXPECT_EQ(paths.at("path").at("points").size(), 5u);
}

TEST(Scenes, Light) {
    json s = inspect("reference/light.env");
    ASSERT_EQ(s.at("lights").size(), 1u);
    const json& l = s.at("lights")[0];
    EXPECT_EQ(l.at("figure"), "foo");
    EXPECT_EQ(l.at("segment"), "bar");
    EXPECT_EQ(l.at("position"), json::array({150.0, 200.0, 250.0}));
    EXPECT_EQ(l.at("color"), json::array({1.0, 1.0, 1.0}));
    EXPECT_EQ(l.at("ambient"), json::array({0.2, 0.2, 0.2}));
}

TEST(Scenes, PostureApplied) {
    json s = inspect("reference/posture.env");
    const json& human = find(s.at("figures"), "human");
    EXPECT_EQ(human.at("root"), "lower_torso.distal");
    EXPECT_TRUE(near(segment(s, "human", "lower_torso").at("global"), trans(10, 75, 0)));
    EXPECT_TRUE(near(segment(s, "human", "upper_torso").at("global"), trans(10, 95, 0)));
    EXPECT_TRUE(near(segment(s, "human", "left_arm").at("global"), {c30, 0.5, 0, 0, -0.5, c30, 0, 0, 0, 0, 1, 0, 31, 137, 0, 1}));
    EXPECT_TRUE(near(segment(s, "human", "right_arm").at("global"), trans(-11, 137, 0)));
}

TEST(Scenes, MotionsAsDeclared) {
    json s = inspect("reference/motions.env");
    EXPECT_TRUE(near(segment(s, "chain", "link2").at("global"), {c30, 0.5, 0, 0, -0.5, c30, 0, 0, 0, 0, 1, 0, 0, 30, 0, 1}));
    EXPECT_TRUE(near(segment(s, "chain", "link4").at("global"), {0, 1, 0, 0, -1, 0, 0, 0, 0, 0, 1, 0, -40.980762, 70.980762, 0, 1}));
    EXPECT_EQ(s.at("motions").size(), 3u);
}

TEST(Scenes, DefaultHuman) {
    json s = inspect("default.env");
    const json& human = find(s.at("figures"), "human");
    EXPECT_GE(human.at("segments").size(), 15u);
    EXPECT_TRUE(near(segment(s, "human", "pelvis").at("global"), trans(0, 91, 0)));
    EXPECT_TRUE(near(segment(s, "human", "head").at("global"), {c20, 0, -s20, 0, 0, 1, 0, 0, s20, 0, c20, 0, 0, 153, 0, 1}));
    EXPECT_TRUE(near(segment(s, "human", "left_hand").at("global"),
                     {1, 0, 0, 0, 0, c15, -s15, 0, 0, s15, c15, 0, 20, 86.885929, 6.729295, 1}));
    EXPECT_TRUE(near(segment(s, "human", "left_foot").at("global"), trans(9, 8, 0)));
    EXPECT_TRUE(near(segment(s, "desk", "drawer").at("global"),
                     {c20, 0, s20, 0, 0, 1, 0, 0, -s20, 0, c20, 0, 93.070003, 59, 16.514785, 1}));
    EXPECT_GE(s.at("lights").size(), 2u);
}

TEST(Scenes, EveryShippedSceneChecksClean) {
    for (const char* scene : {"default.env", "reference/two_cubes.env", "reference/things.env", "reference/thing_params.env",
                              "reference/elbow.env", "reference/path.env", "reference/light.env", "reference/posture.env",
                              "reference/motions.env", "reference/ball_joint.env"}) {
        peabody::test::RunResult r = run_peabody({"check", std::string(PEABODY_SCENES) + "/" + scene});
        EXPECT_EQ(r.exit_code, 0) << scene << "\n" << r.err;
        EXPECT_EQ(r.err.find("error:"), std::string::npos) << scene << "\n" << r.err;
    }
}
