// Malformed input, as a user meets it: `peabody check` prints a positioned
// diagnostic (path:line:col: error: message, the line, a caret), exits with
// status 2, and never crashes. Each expected position was counted by hand.
#include <gtest/gtest.h>

#include <filesystem>

#include "support/test_support.h"

using peabody::test::run_peabody;
using peabody::test::TempDir;

namespace {

struct Case {
    const char* name;
    std::map<std::string, std::string> files;  // main.env and whatever it names
    const char* diagnostic;                     // the exact first line expected
    const char* source_line = nullptr;          // the line printed under it, when worth checking
};

// Printed by name, so that test listings (and ctest's names) stay stable
// instead of showing the struct's bytes.
void PrintTo(const Case& c, std::ostream* os) { *os << c.name; }

class Malformed : public ::testing::TestWithParam<Case> {};

std::string deep_expression(int depth) {
    std::string s = "x = ";
    for (int i = 0; i < depth; ++i) s += "(";
    s += "1";
    for (int i = 0; i < depth; ++i) s += ")";
    return s + ";\n";
}

const Case kCases[] = {
    {"unterminated_string",
     {{"main.env", "figure f {\n    segment s {\n        psurf = \"abc;\n    }\n}\n"}},
     "main.env:3:17: error: unterminated string",
     "        psurf = \"abc;"},
    {"unterminated_comment", {{"main.env", "x = 1;\n/* never closed\n"}},
     "main.env:2:1: error: unterminated comment: '/*' has no matching '*/'"},
    {"unknown_unit", {{"main.env", "site f.s.b->location = trans(\n    10furlongs, 0, 0);\n"}},
     "main.env:2:7: error: unknown unit 'furlongs' after 10 (known: mm cm m in ft yd deg rad sec s ms; a name cannot "
     "start with a digit)"},
    {"missing_semicolon_at_end_of_file", {{"main.env", "x = 1;\ninclude \"a.env\"\n\n"}, {"a.env", ""}},
     "main.env:2:16: error: expected ';' after the include statement, found end of file",
     "include \"a.env\""},
    {"joint_name_misspelt_in_posture",
     {{"main.env", "figure f {\n    segment a { site p->location = trans(0,0,0); }\n    segment b { site p->location = trans(0,0,0); }\n"
                   "    joint left_shoulder { connect a.p to b.p; type = R(1,0,0); }\n    posture [\"p.post\"] up;\n}\n"},
      {"p.post", "posture {\n    joint left_shoulder->displacement = (10deg);\n    joint left_shouldr->displacement = (20deg);\n}\n"}},
     "p.post:3:11: error: joint 'left_shouldr' has no 'connect' statement (did you mean 'left_shoulder'?)"},
    {"stray_character", {{"main.env", "@\n"}}, "main.env:1:1: error: unexpected character '@'"},
    {"lone_quote", {{"main.env", "x = 'a';\n"}}, "main.env:1:5: error: unexpected character '''"},
    {"missing_semicolon", {{"main.env", "figure f {\n    location = trans(0,0,0)\n}\n"}},
     "main.env:3:1: error: expected ';' after the assignment, found '}'"},
    {"unmatched_brace", {{"main.env", "}\n"}}, "main.env:1:1: error: unmatched '}'"},
    {"unclosed_block", {{"main.env", "figure f {\n"}}, "main.env:1:10: error: this '{' has no matching '}'"},
    {"unknown_construct", {{"main.env", "widget w { }\n"}},
     "main.env:1:1: error: unknown construct 'widget' (known: figure segment site joint light attribute constraint "
     "motion motiongroup posture postureref camera)"},
    {"keyword_as_name", {{"main.env", "figure location { }\n"}},
     "main.env:1:8: error: 'location' is a keyword and cannot name a figure"},
    {"keyword_as_variable", {{"main.env", "\nscale = 2;\n"}},
     "main.env:2:1: error: 'scale' is a keyword and cannot name a variable"},
    {"unknown_field_arrow", {{"main.env", "figure f->locaton = trans(0,0,0);\n"}},
     "main.env:1:11: error: 'locaton' is not a field of a figure (did you mean 'location'?)"},
    {"field_of_another_construct", {{"main.env", "figure f {\n    psurf = \"x.pss\";\n}\n"}},
     "main.env:2:5: error: 'psurf' is not a field of a figure"},
    {"segment_unqualified_at_top", {{"main.env", "segment s { }\n"}},
     "main.env:1:9: error: a segment at top level is named FIGURE.SEGMENT, not 's'"},
    {"string_times_transform", {{"main.env", "x = \"a\" * trans(0,0,0);\n"}},
     "main.env:1:9: error: cannot multiply a string by a transform"},
    {"angle_plus_distance", {{"main.env", "x = 1deg + 2cm;\n"}}, "main.env:1:10: error: cannot add an angle and a distance"},
    {"division_by_zero", {{"main.env", "x = 1 / 0;\n"}}, "main.env:1:7: error: division by zero"},
    {"trans_arity", {{"main.env", "site f.s.b->location = trans(1, 2);\n"}},
     "main.env:1:24: error: trans takes 3 distances, but 2 were given"},
    {"xyz_of_distance", {{"main.env", "site f.s.b->location = xyz(1cm,0,0);\n"}},
     "main.env:1:28: error: expected an angle, found a distance"},
    {"location_not_transform", {{"main.env", "site f.s.b->location = 5;\n"}},
     "main.env:1:24: error: expected a transform such as trans(x,y,z) or xyz(a,b,c), found a number"},
    {"same_segment_joint",
     {{"main.env",
       "figure f {\n    segment lower_arm { site proximal->location = trans(0,0,0); site distal->location = trans(0,0,9); }\n"
       "    joint elbow {\n        connect lower_arm.proximal to lower_arm.distal;\n    }\n}\n"}},
     "main.env:4:39: error: joint 'elbow' connects two sites of the same segment 'lower_arm'; a joint connects sites on "
     "two different segments"},
    {"joint_loop",
     {{"main.env",
       "figure f {\n    segment a { site p->location = trans(0,0,0); }\n    segment b { site p->location = trans(0,0,0); }\n"
       "    joint one { connect a.p to b.p; }\n    joint two { connect b.p to a.p; }\n}\n"}},
     "main.env:5:17: error: joint 'two' closes a loop of joints between segments 'b' and 'a'; figures may not have "
     "closed loops (A.1.1.1)"},
    {"joint_between_figures",
     {{"main.env", "site f.a.p->location = trans(0,0,0);\nsite g.b.p->location = trans(0,0,0);\n"
                   "joint f.j {\n    connect a.p to g.b.p;\n}\n"}},
     "main.env:4:20: error: joint 'j' of figure 'f' names a site of figure 'g'; joints and roots stay within one figure"},
    {"unknown_segment_in_connect",
     {{"main.env", "figure f {\n    segment a { site p->location = trans(0,0,0); }\n    joint j { connect a.p to ghost.p; }\n}\n"}},
     "main.env:3:30: error: joint 'j' names a site of unknown segment 'ghost' in figure 'f'"},
    {"unknown_segment_misspelt",
     {{"main.env", "figure f {\n    segment upper_arm { site p->location = trans(0,0,0); }\n"
                   "    segment lower_arm { site p->location = trans(0,0,0); }\n"
                   "    joint j { connect uper_arm.p to lower_arm.p; }\n}\n"}},
     "main.env:4:23: error: joint 'j' names a site of unknown segment 'uper_arm' in figure 'f' (did you mean 'upper_arm'?)"},
    {"unknown_attribute_misspelt",
     {{"main.env", "attribute skin { rgb = (1,0.8,0.7); }\nsite f.s.p->location = trans(0,0,0);\nsegment f.s->attribute = skni;\n"}},
     "main.env:3:26: error: unknown attribute 'skni' (segment 's' of figure 'f') (did you mean 'skin'?)"},
    {"unit_after_space", {{"main.env", "x = 10 cm;\n"}},
     "main.env:1:8: error: a unit follows its number without a space: write 10cm"},
    {"root_not_a_site",
     {{"main.env", "figure f {\n    segment a { site p->location = trans(0,0,0); }\n    root = a.q;\n}\n"}},
     "main.env:3:12: error: the root of figure 'f' names unknown site 'q' of segment 'a'"},
    {"displacement_count",
     {{"main.env", "figure f {\n    segment a { site p->location = trans(0,0,0); }\n    segment b { site p->location = trans(0,0,0); }\n"
                   "    joint j {\n        connect a.p to b.p;\n        type = R(1,0,0) * R(0,1,0);\n"
                   "        displacement = (10deg);\n    }\n}\n"}},
     "main.env:7:24: error: joint 'j' has 2 degrees of freedom (R(1,0,0) * R(0,1,0)), but its displacement has 1 value"},
    {"too_many_primitives",
     {{"main.env", "figure f {\n    joint j {\n        type = R(1,0,0) * R(0,1,0) * R(0,0,1) * T(1,0,0);\n    }\n}\n"}},
     "main.env:3:16: error: a joint type has at most three primitives; this one has 4"},
    {"include_missing", {{"main.env", "include \"missing.env\";\n"}},
     "main.env:1:9: error: cannot find include file 'missing.env' (looked for missing.env)"},
    {"include_cycle", {{"main.env", "include \"a.env\";\n"}, {"a.env", "\ninclude \"main.env\";\n"}},
     "a.env:2:9: error: include file cycle: main.env -> a.env -> main.env"},
    {"include_directory", {{"main.env", "include \"folder\";\n"}, {"folder/x.env", ""}},
     "main.env:1:9: error: cannot read 'folder': is a directory"},
    {"include_depth_nine",
     {{"main.env", "include \"1.env\";\n"},
      {"1.env", "include \"2.env\";\n"},
      {"2.env", "include \"3.env\";\n"},
      {"3.env", "include \"4.env\";\n"},
      {"4.env", "include \"5.env\";\n"},
      {"5.env", "include \"6.env\";\n"},
      {"6.env", "include \"7.env\";\n"},
      {"7.env", "include \"8.env\";\n"},
      {"8.env", "include \"9.env\";\n"},
      {"9.env", "x = 1;\n"}},
     "8.env:1:9: error: files nested more than 8 levels deep: main.env -> 1.env -> 2.env -> 3.env -> 4.env -> 5.env -> "
     "6.env -> 7.env -> 8.env -> 9.env"},
    {"figure_file_without_block", {{"main.env", "figure [\"t.fig\"] a;\n"}, {"t.fig", "segment x { }\n"}},
     "t.fig:1:1: error: a figure file holds one 'figure (parameters) { ... }' block; found another statement"},
    {"figure_file_parameters",
     {{"main.env", "figure [\"t.fig\"] (1cm, 2cm, 3cm) a;\n"}, {"t.fig", "figure (w) { segment x { } }\n"}},
     "main.env:1:19: error: 't.fig' takes 1 parameter (w), but 3 were given"},
    {"figure_without_name_in_env", {{"main.env", "figure {\n}\n"}},
     "main.env:1:1: error: a figure without a name belongs in a figure file; read it with figure [\"file\"] NAME;"},
    {"motion_field_order",
     {{"main.env", "motion m {\n    type = \"joint\";\n    figure = (figure)f;\n}\n"}},
     "main.env:3:5: error: motion field 'figure' must come before 'type' (A.3.11 order: figure, type, starttime, "
     "duration, off, velocitycontrol, data)"},
    {"motion_type_unknown",
     {{"main.env", "motion m {\n    figure = (figure)f;\n    type = \"dance\";\n}\n"}},
     "main.env:3:12: error: unknown motion type \"dance\" (known: \"joint\", \"figure\", \"camera\", \"light\", \"path\", "
     "\"figure path\", \"command\", \"hand control\")"},
    {"velocity_control_unknown",
     {{"main.env", "motion m {\n    figure = (figure)f;\n    type = \"joint\";\n    starttime = 0;\n    duration = 1;\n"
                   "    velocitycontrol = \"fast\";\n    data = (0);\n}\n"}},
     "main.env:6:23: error: unknown velocity control \"fast\" (known: \"constant\", \"accelerate\", \"decelerate\", "
     "\"ease in/ease out\")"},
    {"motion_missing_fields", {{"main.env", "motion m {\n    figure = (figure)f;\n}\n"}},
     "main.env:1:1: error: motion 'm' has no 'type' field"},
    {"motion_in_figure", {{"main.env", "figure f {\n    motion m { }\n}\n"}},
     "main.env:2:5: error: a motion must be declared at top level or inside a motiongroup (A.3.11)"},
    {"starttime_not_time",
     {{"main.env", "motion m {\n    figure = (figure)f;\n    type = \"joint\";\n    starttime = 11/24sec;\n}\n"}},
     "main.env:4:17: error: expected a time, found a value of dimension time^-1"},
    {"path_method_unknown",
     {{"main.env", "figure f {\n    segment p {\n        path = (\"bezier\", 3, (site)a, (site)b, 0, (site)c, 1);\n    }\n}\n"}},
     "main.env:3:17: error: unknown path method \"bezier\" (known: \"spline\")"},
    {"unknown_attribute",
     {{"main.env", "figure f {\n    segment s {\n        attribute = skn;\n    }\n}\n"}},
     "main.env:3:21: error: unknown attribute 'skn' (segment 's' of figure 'f')"},
    {"psurf_missing", {{"main.env", "figure f {\n    segment s {\n        psurf = \"nothere.pss\";\n    }\n}\n"}},
     "main.env:3:17: error: cannot find psurf 'nothere.pss' (looked for nothere.pss, nothere.bps)"},
    {"psurf_index_out_of_range",
     {{"main.env", "figure f {\n    segment s {\n        psurf = \"bad.pss\";\n    }\n}\n"},
      {"bad.pss", "0 0 0\n1 0 0\n0 1 0\n;;\n1 2 9;\n;;\n"}},
     "bad.pss:5:5: error: face index 9 is out of range: the psurf has 3 nodes"},
    {"expression_too_deep", {{"main.env", deep_expression(10000)}},
     "main.env:1:261: error: expression nested more than 256 levels deep (the limit expression-depth)"},
    {"number_out_of_range", {{"main.env", "x = 1e999;\n"}}, "main.env:1:5: error: number '1e999' is out of range"},
    {"connect_outside_joint", {{"main.env", "figure f {\n    connect a.b to c.d;\n}\n"}},
     "main.env:2:5: error: 'connect' belongs inside a joint block"},
    {"connect_without_to", {{"main.env", "joint f.j {\n    connect a.b c.d;\n}\n"}},
     "main.env:2:17: error: expected 'to' between the two sites of 'connect', found 'c'"},
    {"posture_file_missing",
     {{"main.env", "figure f {\n    segment s { site p->location = trans(0,0,0); }\n    posture [\"gone.post\"] g;\n}\n"}},
     "main.env:3:14: error: cannot find posture file 'gone.post' (looked for gone.post)"},
    {"site_in_world", {{"main.env", "site world.base->location = trans(1,0,0);\n"}},
     "main.env:1:6: error: the sites of the world cannot be declared; world.base is fixed at the origin"},
    {"light_color_not_triplet",
     {{"main.env", "figure f {\n    light bulb {\n        color = (1, 1);\n    }\n}\n"}},
     "main.env:3:17: error: expected the light colour as a triplet (r, g, b), found a vector of 2 values"},
    {"negative_glossiness",
     {{"main.env", "attribute shiny {\n    glossiness = -2;\n}\n"}},
     "main.env:2:18: error: glossiness is an exponent and cannot be negative, not -2"},
};

INSTANTIATE_TEST_SUITE_P(Inputs, Malformed, ::testing::ValuesIn(kCases),
                         [](const ::testing::TestParamInfo<Case>& param_info) { return std::string(param_info.param.name); });

TEST_P(Malformed, ReportsPreciselyAndExitsTwo) {
    const Case& c = GetParam();
    TempDir dir;
    for (const auto& [path, text] : c.files) dir.write(path, text);
    peabody::test::RunResult r = run_peabody({"check", "main.env"}, dir.path().string());
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_NE(r.err.find(std::string(c.diagnostic) + "\n"), std::string::npos)
        << "expected: " << c.diagnostic << "\nstderr:\n"
        << r.err;
    if (c.source_line) {
        EXPECT_NE(r.err.find(std::string(c.diagnostic) + "\n" + c.source_line + "\n"), std::string::npos) << r.err;
    }
}

TEST(MalformedFiles, MissingEnvironment) {
    TempDir dir;
    peabody::test::RunResult r = run_peabody({"check", "nothere.env"}, dir.path().string());
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_EQ(r.err.substr(0, r.err.find('\n')), "nothere.env: error: cannot read 'nothere.env': No such file or directory");
}

TEST(MalformedFiles, EnvironmentIsADirectory) {
    TempDir dir;
    std::filesystem::create_directory(dir.path() / "scene.env");
    peabody::test::RunResult r = run_peabody({"check", "scene.env"}, dir.path().string());
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_EQ(r.err.substr(0, r.err.find('\n')), "scene.env: error: cannot read 'scene.env': is a directory");
}

TEST(MalformedFiles, CaretUnderTheColumn) {
    TempDir dir;
    dir.write("main.env", "figure f {\n\tlocation = 5;\n}\n");
    peabody::test::RunResult r = run_peabody({"check", "main.env"}, dir.path().string());
    EXPECT_EQ(r.exit_code, 2);
    // A tab in the source line is kept in the caret line so the caret lines up.
    EXPECT_NE(r.err.find("main.env:2:13: error: expected a transform such as trans(x,y,z) or xyz(a,b,c), found a number\n"
                         "\tlocation = 5;\n"
                         "\t           ^\n"),
              std::string::npos)
        << r.err;
}

TEST(MalformedFiles, RecoversAndReportsEveryError) {
    TempDir dir;
    dir.write("main.env", "x = 1 / 0;\nfigure f {\n    location = 5;\n    root = ;\n}\ny = 1deg + 1cm;\n");
    peabody::test::RunResult r = run_peabody({"check", "main.env"}, dir.path().string());
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.err.find("main.env:1:7: error: division by zero\n"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("main.env:3:16: error: expected a transform"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("main.env:4:12: error: expected a value, found ';'\n"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("main.env:6:10: error: cannot add an angle and a distance\n"), std::string::npos) << r.err;
}

TEST(MalformedFiles, IncludeChainShownBeforeTheMessage) {
    TempDir dir;
    dir.write("main.env", "x = 1;\ninclude \"sub/a.env\";\n");
    dir.write("sub/a.env", "y = 2cm + 1deg;\n");
    peabody::test::RunResult r = run_peabody({"check", "main.env"}, dir.path().string());
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.err.find("in file included from main.env:2:9:\nsub/a.env:1:9: error: cannot add a distance and an angle\n"
                         "y = 2cm + 1deg;\n        ^\n"),
              std::string::npos)
        << r.err;
}

}  // namespace
