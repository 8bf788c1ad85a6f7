// `peabody posture`: a figure's pose at a time written as a posture file
// (src/core/posture_capture.h, docs/posture.md).
//
// The promise: read back with `posture ["file.post"] FIGURE.NAME;` into the
// scene it came from, the file gives every segment the world transform the
// motions gave it at that time. Also: the text for a small figure, written by
// hand; gimbal lock; what cannot be captured is a warning; errors write
// nothing.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fmt/format.h>
#include <random>
#include <regex>

#include "core/loader.h"
#include "core/parser.h"
#include "core/posing.h"
#include "core/posture_capture.h"
#include "core/printer.h"
#include "core/version.h"
#include "motion/animation.h"
#include "support/test_support.h"

using namespace peabody;
using peabody::test::read_text;
using peabody::test::run_peabody;
using peabody::test::TempDir;

namespace fs = std::filesystem;

namespace {

constexpr double kDeg = kPi / 180.0;

struct Loaded {
    SourceManager sources;
    DiagnosticSink sink;
    Scene scene;
    std::string diagnostics() const { return format_diagnostics(sink, sources); }
};

// From the disk, psurfs found but not read (nothing here looks at geometry).
std::unique_ptr<Loaded> load(const std::string& path) {
    auto l = std::make_unique<Loaded>();
    LoadOptions options;
    options.load_psurfs = false;
    l->scene = load_scene(path, options, l->sources, l->sink);
    return l;
}

double max_difference(const Transform& a, const Transform& b) {
    double worst = 0;
    for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c) worst = std::max(worst, std::abs(a[r][c] - b[r][c]));
    return worst;
}

const std::string kShot = std::string(PEABODY_SCENES) + "/shot/shot.env";

}  // namespace

// 50 times over the demo shot, each figure's posture written, read back into
// the shot (no motion applied) and posed: every segment, site and light as the
// motions had them.
//
// Tolerance 1e-9 (cm, or unitless for rotation entries): decomposing a
// transform, printing the shortest decimal and reading it back each cost a
// few units in the last place (1e-16 relative), grown along a chain of up to
// 16 segments at a few hundred cm; a real fault (an angle order, degrees for
// radians, a joint left out) is 1e-3 or more.
TEST(PostureRoundTrip, DemoShotAtRandomTimes) {
    auto shot = load(kShot);
    ASSERT_FALSE(shot->sink.has_errors()) << shot->diagnostics();
    const Animation animation(shot->scene);
    ASSERT_TRUE(animation.span());
    const auto [t0, t1] = *animation.span();
    const std::vector<Figure>& figures = shot->scene.figures;
    ASSERT_GE(figures.size(), 6u);
    TempDir dir;
    std::string env = "include \"" + kShot + "\";\n";
    for (const Figure& f : figures) env += "posture [\"" + f.name + ".post\"] " + f.name + ".captured;\n";
    const std::string env_path = dir.write("captured.env", env);

    std::mt19937_64 rng(20240611);
    std::uniform_real_distribution<double> when(t0, t1);
    size_t moved = 0;  // figure poses at t that differ from the unanimated pose
    const PosedScene still = posed_scene(shot->scene);
    for (int i = 0; i < 50; ++i) {
        const double t = when(rng);
        const SceneState state = animation.state_at(t);
        const PosedScene expected = posed_scene(shot->scene, state);
        Pose pose(shot->scene);
        pose_scene(shot->scene, state, pose);
        const PoseView view(shot->scene, pose, state);
        for (size_t fi = 0; fi < figures.size(); ++fi) {
            DiagnosticSink sink;
            const std::string text = print_file(capture_posture(view, fi, t, {}, sink));
            EXPECT_EQ(sink.warning_count() + sink.error_count(), 0u) << figures[fi].name << " at " << t;
            dir.write(figures[fi].name + ".post", text);
        }
        auto captured = load(env_path);
        ASSERT_FALSE(captured->sink.has_errors()) << captured->diagnostics();
        const PosedScene actual = posed_scene(captured->scene);  // no motion applied
        ASSERT_EQ(actual.figures.size(), expected.figures.size());
        for (size_t fi = 0; fi < figures.size(); ++fi) {
            const PosedFigure& e = expected.figures[fi];
            const PosedFigure& a = actual.figures[fi];
            ASSERT_EQ(a.segments.size(), e.segments.size());
            bool differs_from_still = false;
            for (size_t s = 0; s < e.segments.size(); ++s) {
                EXPECT_LE(max_difference(a.segments[s].global, e.segments[s].global), 1e-9)
                    << e.name << "." << e.segments[s].name << " at t = " << t;
                for (size_t k = 0; k < e.segments[s].sites.size(); ++k)
                    EXPECT_LE(max_difference(a.segments[s].sites[k].global, e.segments[s].sites[k].global), 1e-9)
                        << e.name << "." << e.segments[s].name << "." << e.segments[s].sites[k].name << " at " << t;
                differs_from_still |= max_difference(e.segments[s].global, still.figures[fi].segments[s].global) > 1e-3;
            }
            moved += differs_from_still;
        }
        ASSERT_EQ(actual.lights.size(), expected.lights.size());
        for (size_t l = 0; l < expected.lights.size(); ++l)
            EXPECT_LE((actual.lights[l].color - expected.lights[l].color).length(), 1e-12)
                << expected.lights[l].figure << " at " << t;
    }
    // The motions really move things: human, desk, rover, track and the drone
    // at nearly every time. A capture that wrote the unanimated pose fails above.
    EXPECT_GT(moved, 150u);
}

// A small figure by hand: joint values in deg and cm, a free joint's
// transform, and the location of A.2.3.1's example, xyz(90deg,0,0) *
// trans(0,100cm,0), exactly as Jack writes them.
TEST(PostureText, SmallFigureByHand) {
    TempDir dir;
    dir.write("arm.env", R"(figure arm {
    segment upper_arm { site proximal->location = trans(0,0,0); site distal->location = trans(0,0,30); }
    segment lower_arm { site proximal->location = trans(0,0,0); site distal->location = trans(0,0,25); }
    segment hand { site base->location = trans(0,0,0); site tip->location = trans(0,0,10); }
    segment finger { site base->location = trans(0,0,0); }
    joint elbow { connect upper_arm.distal to lower_arm.proximal; type = R(1,0,0); displacement = (30deg); }
    joint wrist { connect lower_arm.distal to hand.base; type = R(0,0,1) * T(0,1,0); displacement = (-45deg, 25mm); }
    joint grip { connect hand.tip to finger.base; displacement = xyz(0deg,0deg,90deg) * trans(1cm,2cm,3cm); }
    location = xyz(90deg,0deg,0deg) * trans(0cm,100cm,0cm);
}
)");
    auto r = run_peabody({"posture", "arm.env", "--figure", "arm", "--time", "0"}, dir.path().string());
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_TRUE(r.err.empty()) << r.err;
    EXPECT_EQ(r.out, std::string("// Posture of figure arm at 0sec in arm.env, written by peabody ") + kVersion +
                         ".\n"
                         "// Names are relative to the figure (A.3.10); in a figure block, posture [\"FILE.post\"] "
                         "NAME; reads it.\n"
                         "posture {\n"
                         "    root = upper_arm.proximal;\n"
                         "    location = xyz(90deg, 0deg, 0deg) * trans(0cm, 100cm, 0cm);\n"
                         "    joint elbow->displacement = (30deg);\n"
                         "    joint wrist->displacement = (-45deg, 2.5cm);\n"
                         "    joint grip->displacement = xyz(0deg, 0deg, 90deg) * trans(1cm, 2cm, 3cm);\n"
                         "}\n");
    // The same text to a file with -o, nothing on standard output.
    auto o = run_peabody({"posture", "arm.env", "--figure", "arm", "--time", "0", "-o", "arm.post"},
                         dir.path().string());
    ASSERT_EQ(o.exit_code, 0) << o.err;
    EXPECT_TRUE(o.out.empty()) << o.out;
    EXPECT_EQ(read_text((dir.path() / "arm.post").string()), r.out);
    // The writer is the fmt printer: the file is already canonical.
    EXPECT_EQ(run_peabody({"fmt", "--check", "arm.post"}, dir.path().string()).exit_code, 0);
}

// --frame: the time is FRAME/fps, and the motions are applied.
TEST(PostureText, FrameAppliesTheMotions) {
    TempDir dir;
    dir.write("arm.env", R"(figure arm {
    segment a { site p->location = trans(0,0,0); site d->location = trans(0,0,30); }
    segment b { site p->location = trans(0,0,0); }
    joint elbow { connect a.d to b.p; type = R(1,0,0); displacement = (30deg); }
}
motion bend { figure = (figure)arm; type = "joint"; starttime = 0sec; duration = 1sec;
              velocitycontrol = "constant"; data = (1, jointref((figure)arm, "elbow"), (90deg)); }
motion move { figure = (figure)arm; type = "figure"; starttime = 0sec; duration = 1sec;
              data = (trans(0cm, 0cm, 80cm)); }
)");
    auto r = run_peabody({"posture", "arm.env", "--figure", "arm", "--frame", "12", "--fps", "24"},
                         dir.path().string());
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(r.out.substr(0, r.out.find('\n')),
              std::string("// Posture of figure arm at 0.5sec (frame 12 at 24 fps) in arm.env, written by peabody ") +
                  kVersion + ".");
    // Half way: the elbow from 30 to 90 degrees is at 60, the figure half of
    // its 80 cm along z (to the last few digits: interpolated in radians).
    std::smatch m;
    ASSERT_TRUE(std::regex_search(r.out, m, std::regex(R"(joint elbow->displacement = \(([0-9.]+)deg\);)"))) << r.out;
    EXPECT_NEAR(std::stod(m[1]), 60, 1e-12);
    EXPECT_NE(r.out.find("    location = trans(0cm, 0cm, 40cm);\n"), std::string::npos) << r.out;
}

// Locked (b = +-90deg): c is written 0 and a carries a + c (or a - c); read
// back, the location is the same transform.
TEST(PostureText, GimbalLockLocation) {
    struct Lock {
        const char* location;
        double b, a;  // expected: b exactly, a to rounding
    };
    for (const Lock& lock : {Lock{"xyz(10deg,90deg,20deg) * trans(1cm,2cm,3cm)", 90, 30},
                             Lock{"xyz(10deg,-90deg,20deg) * trans(1cm,2cm,3cm)", -90, -10}}) {
        TempDir dir;
        dir.write("g.env", std::string("figure g { segment s { site base->location = trans(0,0,0); }\n    location = ") +
                               lock.location + "; }\n");
        auto r = run_peabody({"posture", "g.env", "--figure", "g", "--time", "0", "-o", "g.post"}, dir.path().string());
        ASSERT_EQ(r.exit_code, 0) << r.err;
        const std::string text = read_text((dir.path() / "g.post").string());
        std::smatch m;
        ASSERT_TRUE(std::regex_search(
            text, m, std::regex(R"(location = xyz\((-?[0-9.]+)deg, (-?[0-9.]+)deg, 0deg\) \* trans\(1cm, 2cm, 3cm\);)")))
            << text;
        EXPECT_EQ(std::stod(m[2]), lock.b) << text;
        EXPECT_NEAR(std::stod(m[1]), lock.a, 1e-9) << text;
        // Read back into the figure: the same location.
        dir.write("back.env", "include \"g.env\";\nposture [\"g.post\"] g.back;\n");
        auto original = load((dir.path() / "g.env").string());
        auto back = load((dir.path() / "back.env").string());
        ASSERT_FALSE(back->sink.has_errors()) << back->diagnostics();
        EXPECT_LE(max_difference(back->scene.figures[0].location, original->scene.figures[0].location), 1e-12);
    }
}

// A pose made of exact angles is written with them: 90deg, not the
// 89.99999999999999deg its rotation decomposes to, and 37.5deg for the
// 37.49999999999999deg a quarter of the way from 30deg to 60deg comes to in
// radians. Each number is the shortest that keeps the pose, read back,
// within 1e-9 cm of the captured one.
TEST(PostureText, ExactAnglesAreWrittenShort) {
    TempDir dir;
    const std::string env = dir.write("m.env", R"(figure f {
    segment a { site base->location = trans(0,0,0); site tip->location = trans(0,0,30); }
    segment b { site base->location = trans(0,0,0); site end->location = trans(0,0,20); }
    joint j { connect a.tip to b.base; type = R(1,0,0); displacement = (30deg); }
    location = xyz(0deg,0deg,45deg) * trans(10cm,0cm,0cm) * xyz(0deg,0deg,45deg);
}
motion bend { figure = (figure)f; type = "joint"; starttime = 0sec; duration = 1sec;
              velocitycontrol = "constant"; data = (1, jointref((figure)f, "j"), (60deg)); }
)");
    auto r = run_peabody({"posture", "m.env", "--figure", "f", "--time", "0.25", "-o", "f.post"}, dir.path().string());
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const std::string text = read_text((dir.path() / "f.post").string());
    // By hand: the location turns 45deg twice about z, so 90deg, and moves
    // (10, 0, 0) turned by 45deg: (5 sqrt 2, 5 sqrt 2, 0) = 7.0710678118654752...
    // The seven numbers (three angles, three distances, the joint) share the
    // 1e-9 cm: the fourth may bring the error to 4/7 of it, 5.7e-10 cm.
    // 7.07106781 is 1.9e-9 off, 7.071067812 is 1.3e-10 off: ten digits, for
    // x and for y (the y entry has its own error, also 1.3e-10 <= 5/7e-9).
    EXPECT_NE(text.find("    location = xyz(0deg, 0deg, 90deg) * trans(7.071067812cm, 7.071067812cm, 0cm);\n"),
              std::string::npos)
        << text;
    EXPECT_NE(text.find("    joint j->displacement = (37.5deg);\n"), std::string::npos) << text;

    // Read back through the loader, posed without motion: every segment and
    // site within 1e-9 of the motion's pose at 0.25 s.
    dir.write("back.env", "include \"m.env\";\nposture [\"f.post\"] f.back;\n");
    auto original = load(env);
    auto back = load((dir.path() / "back.env").string());
    ASSERT_FALSE(back->sink.has_errors()) << back->diagnostics();
    const PosedScene expected = posed_scene(original->scene, Animation(original->scene).state_at(0.25));
    const PosedScene actual = posed_scene(back->scene);
    const PosedFigure& e = expected.figures[0];
    const PosedFigure& a = actual.figures[0];
    ASSERT_EQ(a.segments.size(), 2u);
    for (size_t s = 0; s < e.segments.size(); ++s) {
        EXPECT_LE(max_difference(a.segments[s].global, e.segments[s].global), 1e-9) << e.segments[s].name;
        for (size_t k = 0; k < e.segments[s].sites.size(); ++k)
            EXPECT_LE(max_difference(a.segments[s].sites[k].global, e.segments[s].sites[k].global), 1e-9)
                << e.segments[s].name << "." << e.segments[s].sites[k].name;
    }
    // The shortening is real: the old spelling was 1e-15 off, the new 1.3e-10.
    EXPECT_GT(max_difference(a.segments[0].global, e.segments[0].global), 1e-11);
}

// Numbers are the shortest text that reads back to the same value.
TEST(PostureText, ShortestDecimals) {
    EXPECT_EQ(shortest_decimal(30 * kDeg, kDeg), "30");  // not 29.999999999999996
    EXPECT_EQ(shortest_decimal(0.1 * kDeg, kDeg), "0.1");
    EXPECT_EQ(shortest_decimal(2.5), "2.5");
    EXPECT_EQ(shortest_decimal(1e-5), "1e-05");
    EXPECT_EQ(shortest_decimal(0.0), "0");
    std::mt19937_64 rng(3);
    std::uniform_int_distribution<int> hundredths(0, 36000);
    std::uniform_real_distribution<double> any(0, 7);
    for (int i = 0; i < 1000; ++i) {
        // An angle written with two decimals comes back as written.
        const int h = hundredths(rng);
        const double written = std::strtod(fmt::format("{}.{:02}", h / 100, h % 100).c_str(), nullptr);
        const std::string text = shortest_decimal(written * kDeg, kDeg);
        EXPECT_EQ(std::strtod(text.c_str(), nullptr), written) << text;
        EXPECT_LE(text.size(), 6u) << text;
        // Any angle in radians (a motion's interpolation) reads back through
        // "deg" exactly, or, where no decimal times the degree is that
        // double, to the neighbouring double.
        const double v = any(rng);
        const double back = std::strtod(shortest_decimal(v, kDeg).c_str(), nullptr) * kDeg;
        EXPECT_LE(std::abs(back - v), std::nextafter(v, 10.0) - v) << v;
        EXPECT_EQ(std::strtod(shortest_decimal(v).c_str(), nullptr), v);  // no unit factor: always exact
    }
}

// What a posture cannot hold is a warning, positioned where the scene says it.
TEST(PostureWarnings, WhatIsNotCaptured) {
    TempDir dir;
    dir.write("w.env", R"(figure w {
    segment s { }
    constraint c { weight = 1; }
}
motion reach { figure = (figure)w; type = "hand control"; starttime = 1sec; duration = 1sec; data = ("right"); }
)");
    // Before the hand control motion starts: the root and the constraint.
    auto before = run_peabody({"posture", "w.env", "--figure", "w", "--time", "0.5"}, dir.path().string());
    ASSERT_EQ(before.exit_code, 0) << before.err;
    EXPECT_NE(before.err.find("w.env:1:8: warning: figure 'w' is rooted at the origin of segment 's', which has no "
                              "site to name: the posture has no root"),
              std::string::npos)
        << before.err;
    EXPECT_NE(before.err.find("w.env:3:5: warning: constraint 'c' of figure 'w' is not captured"), std::string::npos)
        << before.err;
    EXPECT_EQ(before.err.find("hand control\") of figure"), std::string::npos) << before.err;
    EXPECT_EQ(before.out.find("root ="), std::string::npos) << before.out;
    EXPECT_NE(before.out.find("    location = trans(0cm, 0cm, 0cm);\n"), std::string::npos) << before.out;
    // Once it has started: the motion too.
    auto after = run_peabody({"posture", "w.env", "--figure", "w", "--time", "1.5"}, dir.path().string());
    ASSERT_EQ(after.exit_code, 0) << after.err;
    EXPECT_NE(after.err.find("w.env:5:1: warning: motion 'reach' (\"hand control\") of figure 'w' has started by "
                             "1.5sec but is not evaluated"),
              std::string::npos)
        << after.err;
}

// The language cannot write a transform that scales, but a pose handed to
// the capture can hold one: a warning at the figure's location statement.
TEST(PostureWarnings, TransformThatIsNotRigid) {
    TempDir dir;
    const std::string path = dir.write("s.env", "figure f {\n    segment s { site b->location = trans(0,0,0); }\n"
                                                "    location = trans(1,2,3);\n}\n");
    auto l = load(path);
    ASSERT_FALSE(l->sink.has_errors()) << l->diagnostics();
    SceneState state = initial_state(l->scene);
    state.figures[0].location.scale(Imath::V3d(2, 1, 1));
    Pose pose(l->scene);
    pose_scene(l->scene, state, pose);
    DiagnosticSink sink;
    const std::string text = print_file(capture_posture(PoseView(l->scene, pose, state), 0, 0, {}, sink));
    ASSERT_EQ(sink.warning_count(), 1u);
    const Diagnostic& d = sink.diagnostics()[0];
    EXPECT_EQ(format_location(d.loc, l->sources), path + ":3:16");
    EXPECT_NE(d.message.find("the location of figure 'f' at 0sec is not a rotation and a translation"),
              std::string::npos)
        << d.message;
    EXPECT_NE(text.find("location = trans(1cm, 2cm, 3cm);"), std::string::npos) << text;
}

TEST(PostureCli, Errors) {
    TempDir dir;
    dir.write("a.env", "figure human { segment s { site b->location = trans(0,0,0); } }\n");
    dir.write("bad.env", "figure f { location = 5; }\n");
    const std::string out = (dir.path() / "out.post").string();
    struct Bad {
        std::vector<std::string> args;
        std::string message;  // in the error output
    };
    const Bad cases[] = {
        {{"a.env", "--figure", "hman", "--time", "1"},
         "a.env: error: no figure 'hman' in the scene (figures: human) (did you mean 'human'?)"},
        {{"bad.env", "--figure", "f", "--time", "1"}, "bad.env:1:23: error:"},
        {{"a.env", "--figure", "human"}, "--time"},
        {{"a.env", "--figure", "human", "--time", "1", "--frame", "3"}, "excludes"},
        {{"a.env", "--figure", "human", "--time", "soon"}, "soon"},
        {{"a.env", "--figure", "human", "--time", "nan"}, "nan"},
        {{"a.env", "--figure", "human", "--frame", "-1"}, "--frame"},
        {{"a.env", "--time", "1"}, "--figure"},
        {{"none.env", "--figure", "human", "--time", "1"}, "cannot read"},
    };
    for (const Bad& bad : cases) {
        std::vector<std::string> args{"posture"};
        args.insert(args.end(), bad.args.begin(), bad.args.end());
        args.insert(args.end(), {"-o", out});
        auto r = run_peabody(args, dir.path().string());
        EXPECT_EQ(r.exit_code, 2) << bad.message;
        EXPECT_NE(r.err.find(bad.message), std::string::npos) << r.err;
        EXPECT_TRUE(r.out.empty()) << r.out;
        EXPECT_FALSE(fs::exists(out)) << bad.message;
    }
    // A folder that does not exist is created, as render creates its output's.
    auto r = run_peabody({"posture", "a.env", "--figure", "human", "--time", "0", "-o", "no/such/x.post"},
                         dir.path().string());
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_TRUE(fs::is_regular_file(dir.path() / "no/such/x.post"));
    // One that cannot be (a file in the way): exit 1, and no temporary left behind.
    dir.write("blocker", "a file");
    auto blocked = run_peabody({"posture", "a.env", "--figure", "human", "--time", "0", "-o", "blocker/x.post"},
                               dir.path().string());
    EXPECT_EQ(blocked.exit_code, 1);
    EXPECT_EQ(blocked.err, "peabody posture: error: cannot write 'blocker/x.post': cannot create the folder "
                           "'blocker': Not a directory\n");
}
