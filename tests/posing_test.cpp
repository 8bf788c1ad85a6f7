// Forward kinematics (docs/conventions.md "Posing"), with expectations computed by hand.
#include <gtest/gtest.h>

#include "core/posing.h"
#include "support/test_support.h"

using namespace peabody;
using peabody::test::load_text;
using peabody::test::matrix_near;
using peabody::test::posed_segment;

namespace {

std::vector<double> translation(double x, double y, double z) { return {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, x, y, z, 1}; }

// The corrected elbow of A.3.5: upper arm distal end 30cm down its z axis,
// lower arm proximal end at its origin, 90deg about x.
const char* kElbow = R"(
figure arm {
    segment upper_arm { site proximal->location = trans(0,0,0); site distal->location = trans(0cm,0cm,30cm); }
    segment lower_arm { site proximal->location = trans(0,0,0); site distal->location = trans(0cm,0cm,25cm); }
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

}  // namespace

TEST(Posing, CorrectedElbow) {
    auto l = load_text(kElbow);
    ASSERT_FALSE(l->sink.has_errors()) << l->diagnostics();
    PosedScene p = posed_scene(l->scene);
    EXPECT_TRUE(matrix_near(posed_segment(p, "arm", "upper_arm").global, translation(0, 100, 0)));
    // Rx(90) * trans(0,0,30) * trans(0,100,0).
    EXPECT_TRUE(matrix_near(posed_segment(p, "arm", "lower_arm").global, {1, 0, 0, 0, 0, 0, 1, 0, 0, -1, 0, 0, 0, 100, 30, 1}));
    // The lower arm's distal site hangs straight down from the elbow.
    const PosedSite& tip = posed_segment(p, "arm", "lower_arm").sites[1];
    EXPECT_NEAR(tip.global[3][0], 0, 1e-9);
    EXPECT_NEAR(tip.global[3][1], 75, 1e-9);
    EXPECT_NEAR(tip.global[3][2], 30, 1e-9);
}

TEST(Posing, ReRootingMovesTheOtherSideAndKeepsJointValues) {
    std::string text = std::string(kElbow) + "figure arm->root = lower_arm.proximal;\nfigure arm->location = trans(0,0,0);\n";
    auto l = load_text(text);
    ASSERT_FALSE(l->sink.has_errors()) << l->diagnostics();
    EXPECT_EQ(l->figure("arm").joints[0].values[0], 90 * kPi / 180);
    PosedScene p = posed_scene(l->scene);
    EXPECT_TRUE(matrix_near(posed_segment(p, "arm", "lower_arm").global, translation(0, 0, 0)));
    // loc(upper.distal)^-1 * Rx(90)^-1 * global(lower.proximal)
    //   = trans(0,0,-30) * Rx(-90): rows [1 0 0; 0 0 -1; 0 1 0], translation (0,-30,0).
    EXPECT_TRUE(matrix_near(posed_segment(p, "arm", "upper_arm").global, {1, 0, 0, 0, 0, 0, -1, 0, 0, 1, 0, 0, 0, -30, 0, 1}));
    // The elbow stays where both sites meet.
    const PosedSite& distal = posed_segment(p, "arm", "upper_arm").sites[1];
    EXPECT_NEAR(distal.global[3][1], 0, 1e-9);
    EXPECT_NEAR(distal.global[3][2], 0, 1e-9);
}

TEST(Posing, BallJointOfA351) {
    auto l = load_text(R"(
figure luceille {
    segment torso { site base->location = trans(0,0,0); site shoulder->location = trans(20cm,55cm,0cm); }
    segment arm { site base->location = trans(0,0,0); }
    joint luceille_ball_joint {
        connect torso.shoulder to arm.base;
        type = R(0,0,1) * R(0,1,0) * R(1,0,0);
        displacement = (90deg,45deg,30deg);
        ulimit = (180deg,90deg,60deg);
        llimit = (0deg,0deg);
    }
}
)");
    ASSERT_FALSE(l->sink.has_errors()) << l->diagnostics();
    // The reference's short llimit is a warning naming both counts.
    ASSERT_EQ(l->messages().size(), 1u);
    EXPECT_EQ(l->messages()[0], "main.env:10:18: warning: llimit of joint 'luceille_ball_joint' has 2 values for 3 "
                                "degrees of freedom; the missing limits are unbounded");
    PosedScene p = posed_scene(l->scene);
    EXPECT_TRUE(matrix_near(posed_segment(p, "luceille", "arm").global, {0, 0.866025, 0.5, 0,                //
                                                                   -0.707107, -0.353553, 0.612372, 0,  //
                                                                   0.707107, -0.353553, 0.612372, 0,   //
                                                                   20, 55, 0, 1},
                            1e-6));
    ASSERT_FALSE(l->figure("luceille").joints[0].lower[2].has_value());
}

TEST(Posing, TranslationJoint) {
    auto l = load_text(R"(
figure desk {
    segment body { site base->location = trans(0,0,0); site rail->location = xyz(0,90deg,0) * trans(10,0,0); }
    segment drawer { site base->location = trans(0,0,0); }
    joint slide { connect body.rail to drawer.base; type = T(0,0,1); displacement = (20cm); }
}
)");
    ASSERT_FALSE(l->sink.has_errors()) << l->diagnostics();
    PosedScene p = posed_scene(l->scene);
    // trans(0,0,20) * Ry(90) * trans(10,0,0): the rail's z axis is world +x
    // after Ry(90)? Ry(90) rows [0 0 -1; 0 1 0; 1 0 0]: local z maps to (1,0,0).
    // (0,0,20) * Ry(90) = (20,0,0), then + (10,0,0).
    EXPECT_TRUE(matrix_near(posed_segment(p, "desk", "drawer").global, {0, 0, -1, 0, 0, 1, 0, 0, 1, 0, 0, 0, 30, 0, 0, 1}));
}

TEST(Posing, ChainWalkedAgainstItsJoints) {
    // a -> b -> c, rooted at c: both joints are walked backwards.
    auto l = load_text(R"(
figure f {
    segment a { site base->location = trans(0,0,0); site p->location = trans(0,10,0); }
    segment b { site base->location = trans(0,0,0); site p->location = trans(0,10,0); }
    segment c { site base->location = trans(0,0,0); }
    joint ab { connect a.p to b.base; type = R(0,0,1); displacement = (90deg); }
    joint bc { connect b.p to c.base; type = T(1,0,0); displacement = (5); }
    root = c.base;
    location = trans(100, 0, 0);
}
)");
    ASSERT_FALSE(l->sink.has_errors()) << l->diagnostics();
    PosedScene p = posed_scene(l->scene);
    EXPECT_TRUE(matrix_near(posed_segment(p, "f", "c").global, translation(100, 0, 0)));
    // global(b.p) = J_bc^-1 * global(c.base) = trans(-5,0,0) * trans(100,0,0);
    // global(b) = trans(0,-10,0) * that = trans(95,-10,0).
    EXPECT_TRUE(matrix_near(posed_segment(p, "f", "b").global, translation(95, -10, 0)));
    // global(a.p) = Rz(90)^-1 * global(b) = Rz(-90) then trans(95,-10,0);
    // global(a) = trans(0,-10,0) * Rz(-90) * trans(95,-10,0).
    // Rz(-90) rows [0 -1 0; 1 0 0; 0 0 1]; (0,-10,0) * Rz(-90) = (-10,0,0).
    EXPECT_TRUE(matrix_near(posed_segment(p, "f", "a").global, {0, -1, 0, 0, 1, 0, 0, 0, 0, 0, 1, 0, 85, -10, 0, 1}));
}

TEST(Posing, FreeJointUsesItsTransform) {
    auto l = load_text(R"(
figure f {
    segment a { site base->location = trans(0,0,0); site p->location = trans(1,2,3); }
    segment b { site base->location = trans(0,0,0); }
    joint j { connect a.p to b.base; displacement = trans(10,0,0); }
}
)");
    ASSERT_FALSE(l->sink.has_errors()) << l->diagnostics();
    EXPECT_TRUE(matrix_near(posed_segment(posed_scene(l->scene), "f", "b").global, translation(11, 2, 3)));
}

TEST(Posing, DefaultRootIsTheFirstSiteOfTheFirstSegment) {
    auto l = load_text(R"(
figure f {
    segment a { site top->location = trans(0,50,0); site base->location = trans(0,0,0); }
    location = trans(0,100,0);
}
)");
    ASSERT_FALSE(l->sink.has_errors()) << l->diagnostics();
    EXPECT_EQ(l->figure("f").root_site, 0);
    // global(a) = loc(a.top)^-1 * location.
    EXPECT_TRUE(matrix_near(posed_segment(posed_scene(l->scene), "f", "a").global, translation(0, 50, 0)));
}

TEST(Posing, RootSiteWithRotation) {
    auto l = load_text(R"(
figure f {
    segment a { site base->location = xyz(0,0,90deg) * trans(10,0,0); }
    root = a.base;
    location = trans(0,0,5);
}
)");
    ASSERT_FALSE(l->sink.has_errors()) << l->diagnostics();
    // loc^-1 = trans(-10,0,0) * Rz(-90); times trans(0,0,5).
    // Rz(-90) rows [0 -1 0; 1 0 0; 0 0 1]; (-10,0,0) * Rz(-90) = (0,10,0).
    EXPECT_TRUE(matrix_near(posed_segment(posed_scene(l->scene), "f", "a").global, {0, -1, 0, 0, 1, 0, 0, 0, 0, 0, 1, 0, 0, 10, 5, 1}));
}

TEST(Posing, UnreachableSegmentWarnsAndSitsAtTheLocation) {
    auto l = load_text(R"(
figure f {
    segment a { site base->location = trans(0,0,0); }
    segment lost { site base->location = trans(0,7,0); }
    location = trans(1,2,3);
}
)");
    ASSERT_FALSE(l->sink.has_errors()) << l->diagnostics();
    ASSERT_EQ(l->messages().size(), 1u);
    EXPECT_EQ(l->messages()[0], "main.env:4:13: warning: segment 'lost' of figure 'f' is not connected by joints to the "
                                "root segment 'a'; placed at the figure's location");
    EXPECT_TRUE(matrix_near(posed_segment(posed_scene(l->scene), "f", "lost").global, translation(1, 2, 3)));
    EXPECT_FALSE(l->figure("f").reachable[1]);
}

TEST(Posing, DisplacementOutsideLimitsIsReportedNotClamped) {
    auto l = load_text(R"(
figure f {
    segment a { site base->location = trans(0,0,0); }
    segment b { site base->location = trans(0,0,0); }
    joint j { connect a.base to b.base; type = R(1,0,0) * T(0,1,0); displacement = (200deg, -5cm); ulimit = (180deg, 10); llimit = (0, 0cm); }
}
)");
    ASSERT_FALSE(l->sink.has_errors()) << l->diagnostics();
    std::vector<std::string> m = l->messages();
    ASSERT_EQ(m.size(), 2u);
    EXPECT_EQ(m[0], "main.env:5:84: warning: joint 'j': displacement 200deg of degree of freedom 1 is above its upper limit 180deg");
    EXPECT_EQ(m[1], "main.env:5:84: warning: joint 'j': displacement -5cm of degree of freedom 2 is below its lower limit 0cm");
    EXPECT_NEAR(l->figure("f").joints[0].values[0], 200 * kPi / 180, 1e-12);
}

TEST(Posing, ErrorsOfStructure) {
    struct Case {
        const char* text;
        const char* message;
    };
    const Case cases[] = {
        {"figure f { segment a { site base->location = trans(0,0,0); site p->location = trans(0,0,0); }\n"
         "segment b { site base->location = trans(0,0,0); site p->location = trans(0,0,0); }\n"
         "joint j1 { connect a.p to b.base; }\njoint j2 { connect b.p to a.base; } }",
         "main.env:4:12: error: joints 'j1' and 'j2' form a loop through segments 'a' and 'b'; figures may not have "
         "closed loops of joints (A.1.1.1)"},
        {"site f.a.base->location = trans(0,0,0);\nsite g.b.base->location = trans(0,0,0);\n"
         "joint f.j { connect a.base to g.b.base; }",
         "main.env:3:31: error: joint 'j' of figure 'f' names a site of figure 'g'; joints and roots stay within one figure"},
        {"figure f { segment a { site base->location = trans(0,0,0); }\njoint j { connect a.base to nothing.base; } }",
         "main.env:2:29: error: joint 'j' names a site of unknown segment 'nothing' in figure 'f'"},
        {"figure f { segment a { site base->location = trans(0,0,0); }\nroot = b.base; }",
         "main.env:2:8: error: the root of figure 'f' names a site of unknown segment 'b' in figure 'f'"},
        {"figure f { segment a { site base->location = trans(0,0,0); }\nroot = a.tip; }",
         "main.env:2:8: error: the root of figure 'f' names unknown site 'tip' of segment 'a'"},
        {"figure f { segment lower_arm { site proximal->location = trans(0,0,0); site distal->location = trans(0,0,1); }\n"
         "joint elbow { connect lower_arm.proximal to lower_arm.distal; } }",
         "main.env:2:45: error: joint 'elbow' connects two sites of the same segment 'lower_arm'; a joint connects sites "
         "on two different segments"},
        {"figure f { segment a { site base->location = trans(0,0,0); }\njoint j { connect world.base to a.base; } }",
         "main.env:2:19: error: joint 'j' cannot use world.base; place the figure with its location instead"},
        {"figure f { segment a { site base->location = trans(0,0,0); } segment b { site base->location = trans(0,0,0); }\n"
         "joint j { connect a.base to b.base; type = R(1,0,0); displacement = (1, 2); } }",
         "main.env:2:69: error: joint 'j' has 1 degree of freedom (R(1,0,0)), but its displacement has 2 values"},
        {"figure f { segment a { site base->location = trans(0,0,0); } segment b { site base->location = trans(0,0,0); }\n"
         "joint j { connect a.base to b.base; displacement = (1, 2); } }",
         "main.env:2:52: error: joint 'j' has no type, so its displacement is a transform, not a vector of 2 values"},
        {"figure f { segment a { site base->location = trans(0,0,0); }\njoint j { type = R(1,0,0); } }",
         "main.env:2:7: error: joint 'j' has no 'connect' statement"},
    };
    for (const Case& c : cases) {
        auto l = load_text(c.text);
        ASSERT_FALSE(l->messages().empty()) << c.text;
        EXPECT_EQ(l->messages()[0], c.message) << l->diagnostics();
    }
}

TEST(Posing, ABadDisplacementIsOneErrorNotACascade) {
    auto l = load_text(R"(
figure f {
    segment a { site base->location = trans(0,0,0); site p->location = trans(0,5,0); }
    segment b { site base->location = trans(0,0,0); }
    joint j { connect a.p to b.base; type = R(1,0,0); displacement = (1cm); }
}
)");
    ASSERT_EQ(l->messages().size(), 1u) << l->diagnostics();
    EXPECT_EQ(l->messages()[0], "main.env:5:70: error: expected an angle, found a distance");
    // b still hangs from a, at the joint's zero.
    EXPECT_TRUE(l->figure("f").reachable[1]);
}

TEST(Posing, ALoopIsReportedAtTheJointThatClosesIt) {
    // j3 closes the loop a -j1- b -j2- c -j3- a: the last of the three
    // declared, wherever the figure is rooted (posing from c meets the loop
    // at j1 first, from a at j2). The loop is named joint by joint, once each.
    const std::string loop = R"(figure f {
    segment a { site p->location = trans(0,0,0); site q->location = trans(0,0,0); }
    segment b { site p->location = trans(0,0,0); site q->location = trans(0,0,0); }
    segment c { site p->location = trans(0,0,0); site q->location = trans(0,0,0); }
    joint j1 { connect a.p to b.q; }
    joint j2 { connect b.p to c.q; }
    joint j3 { connect c.p to a.q; }
)";
    const std::string message =
        "main.env:7:16: error: joints 'j1', 'j2' and 'j3' form a loop through segments 'a', 'b' and 'c'; figures may "
        "not have closed loops of joints (A.1.1.1)";
    for (const std::string root : {"", "    root = c.p;\n", "    root = b.q;\n"}) {
        auto l = load_text(loop + root + "}\n");
        EXPECT_EQ(l->messages(), std::vector<std::string>{message}) << root;
        // The figure is posed through j1 and j2; j3 is left out.
        const Figure& f = l->figure("f");
        ASSERT_EQ(f.plan.size(), 3u) << root;
        for (const PoseStep& step : f.plan) EXPECT_NE(step.joint, 2) << root;
    }
}

TEST(Posing, EachLoopIsReportedOnce) {
    // Two joints between the same two segments are a loop of two; a second,
    // separate loop (b -j3- c -j4- b) is reported at its own closing joint.
    auto l = load_text(R"(figure f {
    segment a { site p->location = trans(0,0,0); }
    segment b { site p->location = trans(0,0,0); }
    segment c { site p->location = trans(0,0,0); }
    joint j1 { connect a.p to b.p; }
    joint j2 { connect b.p to a.p; }
    joint j3 { connect b.p to c.p; }
    joint j4 { connect c.p to b.p; }
}
)");
    EXPECT_EQ(l->messages(),
              (std::vector<std::string>{"main.env:6:16: error: joints 'j1' and 'j2' form a loop through segments 'a' "
                                        "and 'b'; figures may not have closed loops of joints (A.1.1.1)",
                                        "main.env:8:16: error: joints 'j3' and 'j4' form a loop through segments 'b' "
                                        "and 'c'; figures may not have closed loops of joints (A.1.1.1)"}));
}
