// Text goldens of posed scenes (golden/poses/): `peabody inspect SCENE --time
// T` must print exactly the stored dump. The references are written only by
// scripts/update-pose-goldens; the lines checked by hand below guard the
// references themselves.
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "support/test_support.h"

using peabody::test::read_text;
using peabody::test::run_peabody;

namespace {

struct PoseCase {
    std::string name, scene, time;
};

std::vector<PoseCase> cases() {
    std::vector<PoseCase> out;
    std::istringstream in(read_text(std::string(PEABODY_GOLDEN) + "/poses/cases.txt"));
    for (std::string line; std::getline(in, line);) {
        line = line.substr(0, line.find('#'));
        std::istringstream fields(line);
        PoseCase c;
        if (fields >> c.name >> c.scene >> c.time) out.push_back(c);
    }
    return out;
}

std::string pose_text(const PoseCase& c) {
    peabody::test::RunResult r = run_peabody({"inspect", c.scene, "--time", c.time}, PEABODY_SCENES);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return r.out;
}

}  // namespace

TEST(PoseGolden, EveryCaseMatchesItsReference) {
    const std::vector<PoseCase> all = cases();
    ASSERT_GE(all.size(), 5u);
    for (const PoseCase& c : all) {
        const std::string got = pose_text(c);
        const std::string want = read_text(std::string(PEABODY_GOLDEN) + "/poses/" + c.name + ".txt");
        if (got == want) continue;
        std::istringstream g(got), w(want);
        std::string gl, wl;
        int line = 1;
        while (std::getline(g, gl) && std::getline(w, wl) && gl == wl) ++line;
        const std::string actual = testing::TempDir() + "/" + c.name + ".txt";
        std::ofstream(actual) << got;
        ADD_FAILURE() << c.name << " (" << c.scene << " at " << c.time << " s) differs first at line " << line
                      << ":\n  want: " << wl << "\n  got:  " << gl << "\nwhole output: " << actual
                      << "\n(if the change is right: scripts/update-pose-goldens, review, commit)";
    }
}

// Values in the references worked out by hand from the motions.
TEST(PoseGolden, ReferencesHoldHandComputedValues) {
    auto has = [](const std::string& name, const std::string& text) {
        return read_text(std::string(PEABODY_GOLDEN) + "/poses/" + name + ".txt").find(text) != std::string::npos;
    };
    // motions.env at 2 s: bend (ease in/ease out over [1.5, 2.5]) is halfway,
    // s = 0.5, joint3 from 0 to 45 deg; chain's goal trans(5.62, 0, -202.27).
    EXPECT_TRUE(has("motions_2", "joint joint3 link2.distal -> link3.proximal R(0,0,1) * R(1,0,0) (22.500000, 0.000000)"));
    EXPECT_TRUE(has("motions_2", "| 5.620000 0.000000 -202.270000 1.000000"));
    // At 0.5025 s arm4 (constant over [0, 1.005]) is halfway from 30 to 0.
    EXPECT_TRUE(has("motions_0.5025", "joint joint4 link3.distal -> link4.proximal R(0,0,1) * R(1,0,0) (15.000000, 0.000000)"));
    // shot at 1.5 s: the key light (constant over [1, 4]) is 1/6 of the way
    // from (1, 0.95, 0.85) to (1, 0.55, 0.3); the camera (ease over [0, 4],
    // u = 0.375, s = 0.31640625) has vrpd 420 - 20 s = 413.671875 and x
    // 284 - 154 s = 235.2734375.
    EXPECT_TRUE(has("shot_1.5", "color (1, 0.883333, 0.758333)"));
    EXPECT_TRUE(has("shot_1.5", "camera shot fov 35.000000 vrpd 413.671875"));
    EXPECT_TRUE(has("shot_1.5", "| 235.273438 187.988281 334.882812 1.000000"));
    // The drawer (accelerate over [1, 2]) at u = 0.5: 30 - 30 * 0.25 = 22.5 cm.
    EXPECT_TRUE(has("shot_1.5", "joint slide frame.slot -> drawer.base T(0,0,1) (22.500000)"));
    // shot at 4 s: everything at its goal: the human turned 35 deg to the desk.
    EXPECT_TRUE(has("shot_4", "location 0.819152 0.000000 -0.573576 0.000000 | 0.000000 1.000000 0.000000 0.000000 | "
                              "0.573576 0.000000 0.819152 0.000000 | 0.000000 91.000000 0.000000 1.000000"));
    EXPECT_TRUE(has("shot_4", "color (1, 0.55, 0.3)"));
}
