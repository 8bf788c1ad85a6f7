// Reading environments: constructs, block structure, arrow notation,
// qualified names, files with parameters, includes, postures, motions.
#include <gtest/gtest.h>

#include "core/inspect.h"
#include "core/posing.h"
#include "support/test_support.h"

using namespace peabody;
using peabody::test::inspect_json_of;
using peabody::test::inspect_text_of;
using peabody::test::load_text;
using peabody::test::matrix_near;

namespace {
constexpr double kDeg = kPi / 180.0;
const std::vector<double> kIdentity{1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};

std::vector<double> translation(double x, double y, double z) { return {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, x, y, z, 1}; }

const Site& site_of(const test::Loaded& l, const std::string& fig, const std::string& seg, const std::string& site) {
    const Segment* s = l.figure(fig).find_segment(seg);
    if (!s) throw std::runtime_error("no segment " + seg);
    const Site* st = s->find_site(site);
    if (!st) throw std::runtime_error("no site " + site);
    return *st;
}
}  // namespace

TEST(Loader, ArrowNotationEqualsBlocks) {
    auto blocks = load_text(R"(
figure fred {
    segment arm {
        site base->location = trans(1cm, 2cm, 3cm);
        psurf = "arm.pss";
    }
    location = trans(0, 10, 0);
}
)", {{"arm.pss", ""}});
    auto arrows = load_text(R"(
site fred.arm.base->location = trans(1cm, 2cm, 3cm);
segment fred.arm->psurf = "arm.pss";
figure fred->location = trans(0, 10, 0);
)", {{"arm.pss", ""}});
    ASSERT_FALSE(blocks->sink.has_errors()) << blocks->diagnostics();
    ASSERT_FALSE(arrows->sink.has_errors()) << arrows->diagnostics();
    EXPECT_EQ(inspect_text_of(blocks->scene), inspect_text_of(arrows->scene));
    EXPECT_TRUE(matrix_near(site_of(*arrows, "fred", "arm", "base").location, translation(1, 2, 3)));
    EXPECT_EQ(arrows->figure("fred").find_segment("arm")->psurf_file, "arm.pss");
}

TEST(Loader, TerseSiteDeclarationCreatesEverything) {
    // A.3.9: "site fred.arm.base->location = trans(0,0,0); is a valid figure definition".
    auto l = load_text("site fred.arm.base->location = trans(0,0,0);");
    ASSERT_FALSE(l->sink.has_errors()) << l->diagnostics();
    ASSERT_EQ(l->scene.figures.size(), 1u);
    EXPECT_EQ(l->figure("fred").segments.size(), 1u);
    EXPECT_EQ(l->figure("fred").root_segment, 0);
    EXPECT_EQ(l->figure("fred").root_site, 0);
}

TEST(Loader, QualifiedNamesInsideBlocks) {
    auto l = load_text(R"(
figure fred {
    site arm.tip->location = trans(0,0,5);
    segment fred.arm { site fred.arm.base->location = trans(0,0,0); }
    joint elbow { connect arm.tip to hand.base; }
    segment hand { site base->location = trans(0,0,0); }
}
joint fred.elbow->displacement = trans(0,0,1);
)");
    ASSERT_FALSE(l->sink.has_errors()) << l->diagnostics();
    const Figure& f = l->figure("fred");
    EXPECT_EQ(f.segments.size(), 2u);
    EXPECT_TRUE(matrix_near(f.joints[0].free_transform, translation(0, 0, 1)));
}

TEST(Loader, RepeatedDeclarationsResetFields) {
    auto l = load_text(R"(
site f.s.base->location = trans(1,0,0);
site f.s.base->location = trans(2,0,0);
figure f { segment s { site base->location = trans(3,0,0); } }
)");
    ASSERT_FALSE(l->sink.has_errors()) << l->diagnostics();
    EXPECT_EQ(l->figure("f").segments[0].sites.size(), 1u);
    EXPECT_TRUE(matrix_near(site_of(*l, "f", "s", "base").location, translation(3, 0, 0)));
}

TEST(Loader, ReadingTheSameFileTwiceChangesNothing) {
    std::map<std::string, std::string> files{{"fig.env", R"(
figure f {
    segment a { site base->location = trans(0,0,0); site p->location = trans(0,10,0); }
    segment b { site base->location = trans(0,0,0); }
    joint j { connect a.p to b.base; type = R(1,0,0); displacement = (30deg); }
    attribute red { rgb = (1,0,0); ambient = 0.1; diffuse = 0.9; }
}
motion m { figure = (figure)f; type = "figure"; starttime = 0; duration = 1; data = (trans(1,0,0)); }
)"}};
    auto once = load_text("include \"fig.env\";", files);
    auto twice = load_text("include \"fig.env\";\ninclude \"fig.env\";", files);
    ASSERT_FALSE(once->sink.has_errors()) << once->diagnostics();
    ASSERT_FALSE(twice->sink.has_errors()) << twice->diagnostics();
    EXPECT_EQ(inspect_json_of(once->scene).dump(),
              inspect_json_of(twice->scene).dump());
    EXPECT_EQ(twice->scene.motions.size(), 1u);
}

TEST(Loader, EachKindHasItsOwnNames) {
    auto l = load_text(R"(
attribute ground { rgb = (0.5, 0.5, 0.5); }
figure ground {
    segment ground { attribute = ground; site base->location = trans(0,0,0); }
    joint ground { connect ground.base to other.base; }
    segment other { site base->location = trans(0,0,0); }
}
)");
    EXPECT_FALSE(l->sink.has_errors()) << l->diagnostics();
}

TEST(Loader, AttributesScalarAndTripletForms) {
    auto l = load_text(R"(
attribute skin { ambient = 0.2; diffuse = 0.8; rgb = (1, 0.5, 0.25); specular = (0.1, 0.2, 0.3); glossiness = 8; }
attribute brown { diffuse = (0.48, 0.26, 0.00); }
figure f {
    attribute skin { ambient = (0.3, 0.3, 0.3); diffuse = 0.5; }
    segment s { attributes = skin, brown; site base->location = trans(0,0,0); }
    segment t { attributes = (brown); site base->location = trans(0,0,0);
                attribute brown { rgb = (0, 0, 1); } }
}
)");
    ASSERT_FALSE(l->sink.has_errors()) << l->diagnostics();
    const Segment& s = *l->figure("f").find_segment("s");
    ASSERT_EQ(s.materials.size(), 2u);
    // The figure's own skin hides the top-level one: ambient (0.3,..), diffuse 0.5 * white.
    EXPECT_EQ(s.materials[0].ambient, Imath::V3d(0.3, 0.3, 0.3));
    EXPECT_EQ(s.materials[0].diffuse, Imath::V3d(0.5, 0.5, 0.5));
    // brown: diffuse as given, ambient a quarter of it (documented default).
    EXPECT_EQ(s.materials[1].diffuse, Imath::V3d(0.48, 0.26, 0.0));
    EXPECT_EQ(s.materials[1].ambient, Imath::V3d(0.12, 0.065, 0.0));
    const Segment& t = *l->figure("f").find_segment("t");
    ASSERT_EQ(t.materials.size(), 1u);
    EXPECT_EQ(t.materials[0].diffuse, Imath::V3d(0, 0, 0.8));  // the segment's own brown
    auto g = load_text(R"(
attribute skin { ambient = 0.2; diffuse = 0.8; rgb = (1, 0.5, 0.25); specular = (0.1, 0.2, 0.3); glossiness = 8; }
figure f { segment s { attribute = skin; site base->location = trans(0,0,0); } }
)");
    const Material& m = g->figure("f").segments[0].materials[0];
    EXPECT_EQ(m.ambient, Imath::V3d(0.2, 0.1, 0.05));
    EXPECT_EQ(m.diffuse, Imath::V3d(0.8, 0.4, 0.2));
    EXPECT_EQ(m.specular, Imath::V3d(0.1, 0.2, 0.3));
    EXPECT_EQ(m.glossiness, 8);
}

TEST(Loader, TableA1AttributeWordsAreKept) {
    auto l = load_text(R"(
attribute glass { rgb = (1,1,1); transparency = 0.5; refraction = 1.5; shademode = "phong"; }
figure f { segment s { mass = 5; site base->location = trans(0,0,0); } }
)");
    ASSERT_FALSE(l->sink.has_errors()) << l->diagnostics();
    ASSERT_EQ(l->scene.attributes[0].extra.size(), 3u);
    EXPECT_EQ(l->scene.attributes[0].extra[0].first, "transparency");
    EXPECT_EQ(l->figure("f").segments[0].extra[0].first, "mass");
}

TEST(Loader, Lights) {
    // A.3.8: a light is a segment with ambient and color.
    auto l = load_text(R"(
figure foo {
    light bar {
        site base->location = trans(0cm,0cm,0cm);
        color = (1,0.5,0.25);
        ambient = (0.1,0.1,0.1);
    }
    location = trans(10, 200, 30);
}
)");
    ASSERT_FALSE(l->sink.has_errors()) << l->diagnostics();
    PosedScene posed = posed_scene(l->scene);
    ASSERT_EQ(posed.lights.size(), 1u);
    EXPECT_EQ(posed.lights[0].figure, "foo");
    EXPECT_EQ(posed.lights[0].segment, "bar");
    EXPECT_EQ(posed.lights[0].position, Imath::V3d(10, 200, 30));
    EXPECT_EQ(posed.lights[0].color, Imath::V3d(1, 0.5, 0.25));
    EXPECT_EQ(posed.lights[0].ambient, Imath::V3d(0.1, 0.1, 0.1));
}

TEST(Loader, CommentsAndTypesetStrings) {
    auto l = load_text(R"(
/* a block comment
   over lines */
figure f { // a line comment
    segment s { psurf = ''s.pss''; site base->location = trans(0,0,0); }
}
)", {{"s.pss", ""}});
    ASSERT_FALSE(l->sink.has_errors()) << l->diagnostics();
    EXPECT_EQ(l->figure("f").segments[0].psurf_file, "s.pss");
}

TEST(Loader, VariablesAnywhere) {
    auto l = load_text(R"(
len = 10cm;
figure f {
    half = len / 2;
    segment s { site base->location = trans(half, len, 0); }
}
)");
    ASSERT_FALSE(l->sink.has_errors()) << l->diagnostics();
    EXPECT_TRUE(matrix_near(site_of(*l, "f", "s", "base").location, translation(5, 10, 0)));
}

TEST(FigureFiles, InstantiatedWithParameters) {
    // A.3.9.2 with the braces the scan misplaced put right.
    std::map<std::string, std::string> files{{"thing.fig", R"(
figure (height,width) {
    segment x { site base->location = trans(0,0,0); site p->location = trans(width,height,0); }
    segment y { site base->location = trans(0,0,0); }
    joint elbow { connect x.p to y.base; }
}
)"}};
    auto l = load_text(R"(
figure ["thing.fig"] (50cm,100cm) a;
figure ["thing.fig"] (40cm,200cm) b { location = trans(0, 0, 150); }
)", files);
    ASSERT_FALSE(l->sink.has_errors()) << l->diagnostics();
    EXPECT_TRUE(matrix_near(site_of(*l, "a", "x", "p").location, translation(100, 50, 0)));
    EXPECT_TRUE(matrix_near(site_of(*l, "b", "x", "p").location, translation(200, 40, 0)));
    PosedScene posed = posed_scene(l->scene);
    EXPECT_TRUE(matrix_near(posed.figures[1].segments[1].global, translation(200, 40, 150)));
    EXPECT_EQ(l->figure("a").figure_file, "thing.fig");
}

TEST(FigureFiles, WithoutParameters) {
    std::map<std::string, std::string> files{{"thing.fig", R"(
figure {
    segment x { site base->location = trans(0,0,0); site p->location = trans(100,100,100); }
    segment y { site base->location = trans(0,0,0); }
    joint elbow { connect x.p to y.base; }
}
)"}};
    auto l = load_text("figure [\"thing.fig\"] a;\nfigure [\"thing.fig\"] b;", files);
    ASSERT_FALSE(l->sink.has_errors()) << l->diagnostics();
    EXPECT_EQ(l->scene.figures.size(), 2u);
    PosedScene posed = posed_scene(l->scene);
    EXPECT_TRUE(matrix_near(posed.figures[1].segments[1].global, translation(100, 100, 100)));
}

TEST(FigureFiles, VariablesStayInTheirFile) {
    std::map<std::string, std::string> files{{"t.fig", "figure (w) { tmp = w * 2; segment x { site p->location = trans(tmp, len, 0); } }"}};
    auto l = load_text("tmp = 7;\nlen = 3;\nfigure [\"t.fig\"] (5) a;\nsite b.y.p->location = trans(tmp, 0, 0);\n", files);
    ASSERT_FALSE(l->sink.has_errors()) << l->diagnostics();
    // The file sees the caller's len; its own tmp does not replace the caller's.
    EXPECT_TRUE(matrix_near(site_of(*l, "a", "x", "p").location, translation(10, 3, 0)));
    EXPECT_TRUE(matrix_near(site_of(*l, "b", "y", "p").location, translation(7, 0, 0)));
}

TEST(FigureFiles, ParameterCountMustMatch) {
    std::map<std::string, std::string> files{{"thing.fig", "figure (height,width) { segment x { site base->location = trans(0,0,0); } }"}};
    auto l = load_text("figure [\"thing.fig\"] (50cm) a;", files);
    ASSERT_EQ(l->messages().size(), 1u);
    EXPECT_EQ(l->messages()[0],
              "main.env:1:23: error: 'thing.fig' takes 2 parameters (height, width), but 1 was given");
}

TEST(Includes, FoundFromTheNamingFileThenSearchPath) {
    std::map<std::string, std::string> files{
        {"sub/a.env", "include \"b.env\";"},  // found beside sub/a.env
        {"sub/b.env", "site f.s.base->location = trans(1,0,0);"},
        {"lib/c.env", "site g.s.base->location = trans(2,0,0);"},
    };
    MemoryFiles memory;
    for (auto& [p, t] : files) memory.add(p, t);
    LoadOptions options;
    options.files = &memory;
    options.search.include_dirs = {"lib"};
    SourceManager sources;
    DiagnosticSink sink;
    Scene scene = load_scene_text("main.env", "include \"sub/a.env\";\ninclude \"c.env\";", options, sources, sink);
    EXPECT_FALSE(sink.has_errors()) << format_diagnostics(sink, sources);
    EXPECT_NE(scene.find_figure("f"), nullptr);
    EXPECT_NE(scene.find_figure("g"), nullptr);
    // The same through PEABODY_PATH's folders.
    LoadOptions by_path = options;
    by_path.search.include_dirs.clear();
    by_path.search.peabody_path = split_search_path("nowhere::lib");
    DiagnosticSink sink2;
    Scene scene2 = load_scene_text("main.env", "include \"c.env\";", by_path, sources, sink2);
    EXPECT_FALSE(sink2.has_errors());
    EXPECT_NE(scene2.find_figure("g"), nullptr);
}

// -I naming the naming file's own folder (spelt differently, even) finds the
// same candidates again: each is looked for, and listed, once.
TEST(Includes, EachCandidateIsListedOnce) {
    MemoryFiles memory;
    memory.add("lib1/box.env", "figure f { segment s { psurf = \"box.pss\"; } }\ninclude \"gone.env\";\n");
    LoadOptions options;
    options.files = &memory;
    options.load_psurfs = false;
    options.search.include_dirs = {"lib1", "./lib1/", "other"};
    SourceManager sources;
    DiagnosticSink sink;
    load_scene_text("main.env", "include \"lib1/box.env\";\n", options, sources, sink);
    std::vector<std::string> messages;
    for (const Diagnostic& d : sink.diagnostics()) messages.push_back(format_location(d.loc, sources) + ": " + d.message);
    EXPECT_EQ(messages, (std::vector<std::string>{
                            // The loader's error, then the resolver's.
                            "lib1/box.env:2:9: cannot find include file 'gone.env' (looked for lib1/gone.env, "
                            "other/gone.env)",
                            "lib1/box.env:1:32: cannot find psurf 'box.pss' (looked for lib1/box.pss, other/box.pss, "
                            "lib1/box.bps, other/box.bps)",
                        }));
}

TEST(Includes, InsideABlockInsertsIntoTheBlock) {
    auto l = load_text("figure f { include \"seg.env\"; }", {{"seg.env", "segment s { site base->location = trans(0,0,4); }"}});
    ASSERT_FALSE(l->sink.has_errors()) << l->diagnostics();
    EXPECT_TRUE(matrix_near(site_of(*l, "f", "s", "base").location, translation(0, 0, 4)));
}

TEST(Includes, EightLevelsAllowedNineRejected) {
    // main.env includes i1 ... i8: eight levels of nesting (A.3.12).
    std::map<std::string, std::string> files;
    for (int i = 1; i <= 9; ++i) files["i" + std::to_string(i) + ".env"] = "include \"i" + std::to_string(i + 1) + ".env\";";
    files["i8.env"] = "site f.s.base->location = trans(0,0,0);";
    auto ok = load_text("include \"i1.env\";", files);
    EXPECT_FALSE(ok->sink.has_errors()) << ok->diagnostics();
    files["i8.env"] = "include \"i9.env\";";
    files["i9.env"] = "site f.s.base->location = trans(0,0,0);";
    auto deep = load_text("include \"i1.env\";", files);
    ASSERT_EQ(deep->messages().size(), 1u);
    EXPECT_EQ(deep->messages()[0],
              "i8.env:1:9: error: files nested more than 8 levels deep: main.env -> i1.env -> i2.env -> i3.env -> "
              "i4.env -> i5.env -> i6.env -> i7.env -> i8.env -> i9.env");
    // The chain of includes is shown before the message.
    EXPECT_NE(deep->diagnostics().find("in file included from i7.env:1:9:\n"), std::string::npos);
    EXPECT_NE(deep->diagnostics().find("in file included from main.env:1:9:\n"), std::string::npos);
}

TEST(Includes, CycleNamesTheChain) {
    auto l = load_text("include \"a.env\";", {{"a.env", "include \"b.env\";"}, {"b.env", "include \"a.env\";"}});
    ASSERT_EQ(l->messages().size(), 1u);
    EXPECT_EQ(l->messages()[0], "b.env:1:9: error: include file cycle: a.env -> b.env -> a.env");
    auto self = load_text("include \"main.env\";", {{"main.env", ""}});
    ASSERT_EQ(self->messages().size(), 1u);
    EXPECT_EQ(self->messages()[0], "main.env:1:9: error: include file cycle: main.env -> main.env");
}

TEST(Postures, InstantiationAppliesTheFileInOrder) {
    std::map<std::string, std::string> files{
        {"standing.post", R"(
posture (length) {
    root = b.base;
    joint j->displacement = (45deg);
    location = trans(length, 0cm, 0cm);
}
)"},
        {"bent.post", "posture { joint j->displacement = (90deg); }"},
    };
    const std::string human = R"(
figure human {
    segment a { site base->location = trans(0,0,0); site p->location = trans(0,0,10); }
    segment b { site base->location = trans(0,0,0); }
    joint j { connect a.p to b.base; type = R(1,0,0); }
)";
    auto l = load_text(human + R"(
    posture ["standing.post"] (10cm) standup;
    postureref ["never_read.post"] (1, 2) later;
}
)", files);
    ASSERT_FALSE(l->sink.has_errors()) << l->diagnostics();
    const Figure& f = l->figure("human");
    EXPECT_EQ(f.root_segment, 1);
    EXPECT_NEAR(f.joints[0].values[0], 45 * kDeg, 1e-12);
    EXPECT_TRUE(matrix_near(f.location, translation(10, 0, 0)));
    ASSERT_EQ(f.postures.size(), 2u);
    EXPECT_TRUE(f.postures[0].instantiated);
    EXPECT_FALSE(f.postures[1].instantiated);
    EXPECT_EQ(f.postures[1].file, "never_read.post");
    EXPECT_EQ(f.postures[1].args.size(), 2u);
    // A second posture applied after the first wins.
    auto two = load_text(human + R"(
    posture ["standing.post"] (10cm) standup;
    posture ["bent.post"] bend;
}
)", files);
    ASSERT_FALSE(two->sink.has_errors()) << two->diagnostics();
    EXPECT_NEAR(two->figure("human").joints[0].values[0], 90 * kDeg, 1e-12);
    EXPECT_TRUE(matrix_near(two->figure("human").location, translation(10, 0, 0)));
}

TEST(Motions, GroupFileWithParameters) {
    std::map<std::string, std::string> files{{"move.mgp", R"(
motiongroup (fig, start, durate) {
    motion arm4 arm1 {
        figure = fig;
        type = "joint";
        starttime = start + (0 * durate);
        duration = 0.67 * durate;
        velocitycontrol = "constant";
        data = (1, jointref(fig, ''joint4''), (10deg, 20deg));
    }
    motion chain {
        figure = fig;
        type = "figure";
        starttime = start + (0.33 * durate);
        duration = 0.67 * durate;
        velocitycontrol = "constant";
        data = (trans(5.62cm, 0.00cm, -202.27cm));
    }
}
)"}};
    auto l = load_text(R"(
figure chain {
    segment a { site base->location = trans(0,0,0); site p->location = trans(0,30,0); }
    segment b { site base->location = trans(0,0,0); }
    joint joint4 { connect a.p to b.base; type = R(0,0,1) * R(1,0,0); }
}
motiongroup ["move.mgp"] ((figure)chain, 1sec, 1.50sec) move;
motion hand {
    figure = (figure)chain;
    type = "hand control";
    starttime = 0sec;
    duration = 2sec;
    off = 1;
    velocitycontrol = "ease in/ease out";
    data = ("right", "site", (site)chain.a.base, "waist");
}
)", files);
    ASSERT_FALSE(l->sink.has_errors()) << l->diagnostics();
    ASSERT_EQ(l->scene.motions.size(), 3u);
    const Motion& m = l->scene.motions[0];
    EXPECT_EQ(m.name, "arm4 arm1");
    EXPECT_EQ(m.group, "move");
    EXPECT_EQ(m.figure->ref.str(), "chain");
    EXPECT_DOUBLE_EQ(m.starttime, 1.0);
    EXPECT_DOUBLE_EQ(m.duration, 0.67 * 1.5);
    EXPECT_EQ(m.data->items[1].ref.str(), "chain.joint4");
    EXPECT_EQ(m.data->items[1].ref.kind, CastKind::Joint);
    // The data read by the motion's type: one goal for joint4, in radians.
    ASSERT_EQ(m.joint_goals.size(), 1u);
    EXPECT_EQ(m.joint_goals[0].joint, 0);
    EXPECT_NEAR(m.joint_goals[0].values[1], 20 * kDeg, 1e-12);
    EXPECT_TRUE(matrix_near(l->scene.motions[1].goal, translation(5.62, 0, -202.27)));
    EXPECT_DOUBLE_EQ(l->scene.motions[1].starttime, 1.0 + 0.33 * 1.5);
    const Motion& hand = l->scene.motions[2];
    EXPECT_EQ(hand.group, "default");
    EXPECT_TRUE(hand.off);
    EXPECT_EQ(hand.velocity_control, "ease in/ease out");
    ASSERT_EQ(l->scene.motion_groups.size(), 1u);
    EXPECT_EQ(l->scene.motion_groups[0].args.size(), 3u);
}

TEST(Motions, InlineGroup) {
    auto l = load_text(R"(
figure f { segment a { site base->location = trans(0,0,0); } }
motiongroup walk {
    motion step { figure = (figure)f; type = "figure"; starttime = 0; duration = 1; data = (trans(10,0,0)); }
}
)");
    ASSERT_FALSE(l->sink.has_errors()) << l->diagnostics();
    EXPECT_EQ(l->scene.motions[0].group, "walk");
    EXPECT_DOUBLE_EQ(l->scene.motions[0].duration, 1.0);
}

TEST(Paths, SplineFieldOfASegment) {
    auto l = load_text(R"(
figure f {
segment paths {
    site base->location = trans(0cm,0cm,0cm);
    site point->location = trans(0cm,0cm,0cm);
    site pnt0->location = trans(0cm,0cm,0cm);
    site pnt1->location = xyz(0deg,0deg,-38deg) * trans(3cm,62cm,-11cm);
    site pnt2->location = trans(136cm,62cm,75cm);
    path = ("spline", 31, (site)point, (site)pnt0, 0, (site)pnt1, 0.5, (site)pnt2, 1);
}
}
)");
    ASSERT_FALSE(l->sink.has_errors()) << l->diagnostics();
    const Path& p = *l->figure("f").segments[0].path;
    EXPECT_EQ(p.method, "spline");
    EXPECT_EQ(p.samples, 31);
    EXPECT_EQ(p.point_site, 1);
    ASSERT_EQ(p.points.size(), 3u);
    EXPECT_EQ(p.point_sites, (std::vector<int>{2, 3, 4}));
    EXPECT_DOUBLE_EQ(p.points[1].t, 0.5);
}

TEST(Constraints, ParsedAndKept) {
    auto l = load_text(R"(
figure f {
    segment a { site base->location = trans(0,0,0); site tip->location = trans(0,0,9); }
    constraint reach {
        type = ("orientation", "position", 0.5);
        end = (site)a.tip;
        goal = trans(10, 0, 0);
        weight = 1;
    }
}
)");
    ASSERT_FALSE(l->sink.has_errors()) << l->diagnostics();
    ASSERT_EQ(l->scene.constraints.size(), 1u);
    const Constraint& c = l->scene.constraints[0];
    EXPECT_EQ(c.figure, "f");
    EXPECT_EQ(c.end->ref.str(), "a.tip");
    EXPECT_EQ(c.goal->kind, ValueKind::Matrix);
    EXPECT_FALSE(c.startjoint.has_value());
    nlohmann::ordered_json j = inspect_json_of(l->scene);
    EXPECT_EQ(j["constraints"][0]["end"], "(site)a.tip");
    EXPECT_EQ(j["constraints"][0]["figure"], "f");
    EXPECT_TRUE(j["constraints"][0]["startjoint"].is_null());
}

TEST(Loader, NearMissOfAFieldWarns) {
    auto l = load_text("figure f { segment s { site base->location = trans(0,0,0); } joint j { displacment = (1); } }");
    bool warned = false;
    for (const std::string& m : l->messages())
        if (m == "main.env:1:72: warning: 'displacment' is not a field of a joint; it is assigned as a variable (did "
                 "you mean 'displacement'?)")
            warned = true;
    EXPECT_TRUE(warned) << l->diagnostics();
}

TEST(Loader, ArchiveIsKeptWithAWarning) {
    auto l = load_text("figure f {\n    archive = \"parts.ar\";\n}\n");
    EXPECT_EQ(l->figure("f").archive, "parts.ar");
    ASSERT_EQ(l->messages().size(), 1u);
    EXPECT_EQ(l->messages()[0], "main.env:2:15: warning: archive files are not read; the psurfs of figure 'f' are looked for in folders only");
}

TEST(Motions, DataIsReadByType) {
    const std::string figure = R"(
figure chain {
    segment a { site base->location = trans(0,0,0); site p->location = trans(0,30,0); }
    segment b { site base->location = trans(0,0,0); }
    joint joint1 { connect a.p to b.base; type = R(0,0,1) * R(1,0,0); }
}
figure bulb { light lamp { site base->location = trans(0,0,0); } }
figure track { segment route { site point->location = trans(0,0,0); site p0->location = trans(0,0,0);
                               site p1->location = trans(9,0,0);
                               path = ("spline", (site)point, (site)p0, 0, (site)p1, 1); } }
)";
    struct Case {
        const char* motion;
        const char* first_message;  // "" when the motion is good
    };
    const Case cases[] = {
        {"motion m { figure = (figure)nochain; type = \"figure\"; starttime = 0; duration = 1; data = (trans(0,0,0)); }",
         "main.env:11:21: error: motion 'm' names unknown figure 'nochain' (did you mean 'chain'?)"},
        {"motion m { figure = (figure)chain; type = \"joint\"; starttime = 0; duration = 1; data = (1, jointref(\"chain\",\"nosuch\"), (10deg,0deg)); }",
         "main.env:11:92: error: motion 'm' names unknown joint 'nosuch' of figure 'chain'"},
        {"motion m { figure = (figure)chain; type = \"joint\"; starttime = 0; duration = 1; data = (2, jointref(\"chain\",\"joint1\"), (10deg,0deg)); }",
         "main.env:11:88: error: a \"joint\" motion for 2 joints has 5 data values (n, then a joint and a displacement each); this one has 3"},
        {"motion m { figure = (figure)chain; type = \"joint\"; starttime = 0; duration = 1; data = (1, jointref(\"chain\",\"joint1\"), (10deg)); }",
         "main.env:11:120: error: joint 'joint1' has 2 degrees of freedom (R(0,0,1) * R(1,0,0)), but the goal has 1 value"},
        {"motion m { figure = (figure)chain; type = \"figure\"; starttime = 0; duration = 1; data = (5); }",
         "main.env:11:89: error: expected a transform such as trans(x,y,z) or xyz(a,b,c), found a number"},
        {"motion m { figure = (figure)chain; type = \"light\"; starttime = 0; duration = 1; data = (segmentref(chain, \"b\"), (-1,-1,-1), (1,0,0)); }",
         "main.env:11:100: error: segmentref needs a figure name or figure reference first, not a number"},
        {"motion m { figure = (figure)chain; type = \"light\"; starttime = 0; duration = 1; data = (segmentref(\"chain\", \"b\"), (-1,-1,-1), (1,0,0)); }",
         "main.env:11:89: error: motion 'm': segment 'b' is not a light"},
        {"motion m { figure = (figure)chain; type = \"light\"; starttime = 0; duration = 1; data = (segmentref(\"bulb\", \"lamp\"), (-1,-1,-1), (1,0,0)); }", ""},
        {"motion m { figure = (figure)chain; type = \"path\"; starttime = 0; duration = 1; data = (segmentref(\"chain\", \"a\"), \"forward\"); }",
         "main.env:11:88: error: motion 'm': segment 'a' has no path (A.3.3)"},
        {"motion m { figure = (figure)chain; type = \"path\"; starttime = 0; duration = 1; data = (segmentref(\"track\", \"route\"), \"sideways\"); }",
         "main.env:11:118: error: the traversal is \"forward\" or \"reverse\", not \"sideways\""},
        {"motion m { figure = (figure)chain; type = \"figure path\"; starttime = 0; duration = 1; data = (segmentref(\"track\", \"route\"), \"reverse\", (figure)chain); }", ""},
        {"motion m { figure = (figure)chain; type = \"camera\"; starttime = 0; duration = 1; data = (trans(0,0,500), \"main\", 500cm); }", ""},
    };
    for (const Case& c : cases) {
        auto l = load_text(figure + c.motion + "\n");
        std::vector<std::string> m = l->messages();
        if (std::string(c.first_message).empty()) {
            EXPECT_FALSE(l->sink.has_errors()) << c.motion << "\n" << l->diagnostics();
        } else {
            EXPECT_NE(std::find(m.begin(), m.end(), c.first_message), m.end()) << "expected: " << c.first_message << "\n"
                                                                                << l->diagnostics();
        }
    }
    auto ok = load_text(figure + "motion m { figure = (figure)chain; type = \"light\"; starttime = 0; duration = 1; data = (segmentref(\"bulb\", \"lamp\"), (-1,-1,-1), (1,0,0)); }\n");
    EXPECT_TRUE(ok->scene.motions[0].start_from_current);
    EXPECT_EQ(ok->scene.motions[0].end_color, Imath::V3d(1, 0, 0));
    auto cam = load_text(figure + "motion m { figure = (figure)chain; type = \"camera\"; starttime = 0; duration = 1; data = (trans(0,0,500), \"main\", 5m); }\n");
    EXPECT_EQ(cam->scene.motions[0].window, "main");
    EXPECT_DOUBLE_EQ(cam->scene.motions[0].vrpd, 500);
    auto cmd = load_text(figure + "motion m { figure = (figure)chain; type = \"command\"; starttime = 0; duration = 1; data = (\"a\", \"b\", \"c\"); }\n");
    ASSERT_EQ(cmd->messages().size(), 1u);
    EXPECT_EQ(cmd->messages()[0], "main.env:11:1: warning: motion 'm': JCL commands are kept but not executed");
    EXPECT_EQ(cmd->scene.motions[0].commands, (std::vector<std::string>{"a", "b", "c"}));
}

TEST(Loader, ConnectAfterAnArrowShowsTheBlockForm) {
    // `connect` is a statement of a joint block (A.3.5), not a field, so the
    // arrow form cannot set it; the message shows the block to write, with
    // the names as they were written, and points at `connect`. The joint is
    // still read as that block: no warning that the hand falls off the arm.
    auto top = load_text(R"(figure fred {
    segment arm { site end->location = trans(0,0,0); }
    segment hand { site base->location = trans(0,0,0); }
}
joint fred.wrist->connect fred.arm.end to fred.hand.base;
)");
    EXPECT_EQ(top->diagnostics(),
              "main.env:5:19: error: 'connect' is a statement, not a field, so it cannot follow '->'; write the joint "
              "as a block: joint fred.wrist { connect fred.arm.end to fred.hand.base; }\n"
              "joint fred.wrist->connect fred.arm.end to fred.hand.base;\n"
              "                  ^\n");
    auto inner = load_text(R"(figure fred {
    segment arm { site end->location = trans(0,0,0); }
    segment hand { site base->location = trans(0,0,0); }
    joint wrist->connect arm.end hand.base;
}
)");
    // Not a whole connect statement after it ('to' is missing): the block
    // form with placeholders, and the statement is skipped, so the segments
    // stay apart.
    EXPECT_EQ(inner->messages(),
              (std::vector<std::string>{"main.env:4:18: error: 'connect' is a statement, not a field, so it cannot "
                                        "follow '->'; write the joint as a block: joint wrist { connect SEGMENT.SITE to "
                                        "SEGMENT.SITE; }",
                                        "main.env:3:13: warning: segment 'hand' of figure 'fred' is not connected by "
                                        "joints to the root segment 'arm'; placed at the figure's location"}));
    // Any other construct: connect belongs to joints.
    auto segment = load_text("segment fred.arm->connect a.b to c.d;\n");
    EXPECT_EQ(segment->messages(), (std::vector<std::string>{"main.env:1:19: error: 'connect' is a statement of a "
                                                             "joint block, not a field of a segment"}));
}

TEST(Motions, ACastNamesTheConstructThoughAVariableHasItsName) {
    // A.3.11: "precede a figure name with the (figure) casting operator". A
    // variable holding a number cannot name a figure, so it does not hide
    // the figure of the same name; each kind of name has its own space.
    const std::string scene = R"(camera = 3;
figure camera { segment s { site base->location = trans(camera,0,0); } }
who = "camera";
motion m { figure = (figure)camera; type = "figure"; starttime = 0; duration = 1; data = (trans(1,0,0)); }
motion n { figure = (figure)who; type = "figure"; starttime = 0; duration = 1; data = (trans(2,0,0)); }
)";
    auto l = load_text(scene);
    EXPECT_EQ(l->diagnostics(), "");
    ASSERT_EQ(l->scene.motions.size(), 2u);
    EXPECT_EQ(l->scene.motions[0].figure_index, 0);
    // A variable holding a name (a string, a reference: a motion group's
    // parameter) is re-cast: who names the figure camera too.
    EXPECT_EQ(l->scene.motions[1].figure_index, 0);
    // The variable is still 3 where a value is read.
    EXPECT_TRUE(matrix_near(site_of(*l, "camera", "s", "base").location, translation(3, 0, 0)));
    // Without such a figure, the message names the figure looked for.
    auto none = load_text("camera = 3;\nmotion m { figure = (figure)camera; type = \"figure\"; starttime = 0; duration = 1; "
                          "data = (trans(1,0,0)); }\n");
    EXPECT_EQ(none->messages(), (std::vector<std::string>{"main.env:2:21: error: motion 'm' names unknown figure 'camera'"}));
}

TEST(Loader, KeptFieldsWarnOnceEach) {
    // Table A.1 fields that peabody keeps but nothing uses (docs/language.md
    // lists them) warn at the field: one warning for each as written, however
    // often its text is read (thing.fig, instantiated twice, warns once).
    // Fields that do something (rgb, location, a camera's vrpd, which
    // camera motions animate) do not warn.
    auto l = load_text(R"(figure f {
    light lamp { site base->location = trans(0,0,0); intensity = 2; mass = 1; }
    segment s { site base->location = trans(0,0,0); density = 3; }
    joint j { connect lamp.base to s.base; stiffness = 4; }
    attribute glass { rgb = (1,1,1); transparency = 0.5; }
    constraint c { goal = trans(0,0,0); weight = 1; tolerance = 0.1; }
}
segment f.s->globalforce = (0,1,0);
camera view { location = trans(0,0,500); vrpd = 5m; }
figure ["thing.fig"] a;
figure ["thing.fig"] b;
)",
                       {{"thing.fig", "figure {\n    segment x { site base->location = trans(0,0,0); moment = 2; }\n}\n"}});
    const char* const constraint = "is kept, has no effect on rendering (peabody does not solve constraints)";
    EXPECT_EQ(l->messages(), (std::vector<std::string>{
                                 "main.env:2:54: warning: 'intensity' is kept, has no effect on rendering",
                                 "main.env:2:69: warning: 'mass' is kept, has no effect on rendering",
                                 "main.env:3:53: warning: 'density' is kept, has no effect on rendering",
                                 "main.env:4:44: warning: 'stiffness' is kept, has no effect on rendering",
                                 "main.env:5:38: warning: 'transparency' is kept, has no effect on rendering",
                                 std::string("main.env:6:20: warning: 'goal' ") + constraint,
                                 std::string("main.env:6:41: warning: 'weight' ") + constraint,
                                 std::string("main.env:6:53: warning: 'tolerance' ") + constraint,
                                 "main.env:8:14: warning: 'globalforce' is kept, has no effect on rendering",
                                 "thing.fig:2:53: warning: 'moment' is kept, has no effect on rendering",
                             }));
    // Kept all the same.
    EXPECT_EQ(l->figure("f").segments[0].extra[0].first, "intensity");
    EXPECT_EQ(l->figure("b").segments[0].extra[0].first, "moment");
    EXPECT_EQ(l->scene.constraints[0].extra[0].first, "tolerance");
}
