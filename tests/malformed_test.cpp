// Malformed input of every file kind (environments, includes, figure files,
// postures, motion groups, text and binary psurfs), as a user meets it:
// `peabody render` prints a positioned diagnostic (path:line:col: error:
// message, the line, a caret; for a binary psurf the byte offset), exits with
// status 2, writes no image, and stays within a time and a memory bound
// measured by the harness. Each expected position was counted by hand.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <limits>

#include "core/psurf_bps.h"
#include "support/test_support.h"

using peabody::test::run_peabody;
using peabody::test::TempDir;

namespace fs = std::filesystem;

namespace {

// Bounds on one run of a malformed input: far above what any case needs
// (a fraction of a second, under 100 MiB even under ASan), far below what a
// hang or a runaway allocation reaches.
constexpr double kTimeBoundSeconds = 30;
constexpr long kMemoryBoundKb = 768 * 1024;

struct Case {
    const char* name;
    std::map<std::string, std::string> files;  // main.env and whatever it names
    const char* diagnostic;                     // the exact first line expected (with any "in ... from" lines)
    const char* source_line = nullptr;          // the line printed under it, when worth checking
    std::vector<std::string> args = {};         // extra arguments to render
};

// A text psurf (one triangle) and the figure naming it, for psurf cases.
const char* const kTriangle = "0 0 0\n10 0 0\n0 10 0\n;;\n1 2 3;\n;\n";
const char* const kPsurfFigure =
    "figure f {\n    segment s {\n        psurf = \"p.pss\";\n        site base->location = trans(0cm,0cm,0cm);\n    }\n}\n";
const char* const kBpsFigure = "figure f {\n    segment s {\n        psurf = \"t.bps\";\n    }\n}\n";

// The same triangle as a bps (docs/bps.md): a 48-byte header, then the node
// coordinates at byte 48, face starts at 120, face vertices at 128,
// attributes at 140, component starts at 144, smooth flags at 148; 149 bytes.
std::string triangle_bps() {
    peabody::Psurf p;
    p.nodes = {{0, 0, 0}, {10, 0, 0}, {0, 10, 0}};
    p.face_start = {0, 3};
    p.face_vertices = {0, 1, 2};
    p.face_attribute = {0};
    p.face_smooth = {0};
    p.component_first_face = {0};
    return peabody::encode_bps(p);
}
template <typename T>
std::string patched(std::string bytes, size_t at, T value) {
    std::memcpy(bytes.data() + at, &value, sizeof value);  // little-endian host, as the format
    return bytes;
}
std::string repeated(const std::string& s, int n) {
    std::string out;
    for (int i = 0; i < n; ++i) out += s;
    return out;
}
std::string numbered_nodes(int n) {
    std::string out;
    for (int i = 0; i < n; ++i) out += std::to_string(i) + " 0 0\n";
    return out;
}
std::string face_of(int n) {
    std::string out;
    for (int i = 1; i <= n; ++i) out += std::to_string(i) + (i == n ? ";\n" : " ");
    return out;
}
std::string sum_of_ones(int n) {
    std::string out = "x = 1";
    for (int i = 1; i < n; ++i) out += "+1";
    return out + ";\n";
}
const char* const kTwoSegmentJoint =
    "figure f {\n    segment a { site p->location = trans(0,0,0); }\n    segment b { site p->location = trans(0,0,0); }\n"
    "    joint j { connect a.p to b.p; type = R(1,0,0); }\n    posture [\"p.post\"] up;\n}\n";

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
     "main.env:5:17: error: joints 'one' and 'two' form a loop through segments 'a' and 'b'; figures may not have "
     "closed loops of joints (A.1.1.1)"},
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
    // ---- numbers ----
    {"nan_literal", {{"main.env", "x = nan;\n"}},
     "main.env:1:5: error: 'nan' is not a number in peabody: numbers must be finite (and no variable 'nan' has been "
     "assigned)",
     "x = nan;"},
    {"inf_literal", {{"main.env", "site f.s.p->location = trans(inf, 0, 0);\n"}},
     "main.env:1:30: error: 'inf' is not a number in peabody: numbers must be finite (and no variable 'inf' has been "
     "assigned)"},
    {"overflowing_product", {{"main.env", "x = 1e300 * 1e300;\n"}},
     "main.env:1:11: error: the result is not a finite number"},
    {"overflowing_power", {{"main.env", "x = 10 ^ 400;\n"}}, "main.env:1:8: error: the result is not a finite number"},
    {"distance_beyond_rendering",
     {{"main.env", std::string(kPsurfFigure).replace(std::string(kPsurfFigure).find("trans(0cm"), 9, "trans(1e300cm")},
      {"p.pss", kTriangle}},
     "main.env:4:37: error: distance 1e+300 cm is beyond the +-1e+15 cm that peabody can place and render",
     "        site base->location = trans(1e300cm,0cm,0cm);"},
    {"zero_over_zero_distance", {{"main.env", "x = 0cm / 0cm;\n"}}, "main.env:1:9: error: division by zero"},
    {"angle_for_distance", {{"main.env", "site f.s.p->location = trans(1deg, 0, 0);\n"}},
     "main.env:1:30: error: expected a distance, found an angle"},
    {"time_minus_distance", {{"main.env", "x = 1sec - 1cm;\n"}},
     "main.env:1:10: error: cannot subtract a distance from a time"},
    // ---- depth: each level is counted, never recursed past the limit ----
    {"sum_of_300000_terms", {{"main.env", sum_of_ones(300000)}},
     "main.env:1:516: error: expression nested more than 256 levels deep (the limit expression-depth)"},
    {"casts_100000_deep", {{"main.env", "x = " + repeated("(site)", 100000) + "a;\n"}},
     "main.env:1:1541: error: expression nested more than 256 levels deep (the limit expression-depth)"},
    {"blocks_70_deep", {{"main.env", "figure f {\n" + repeated("segment s {\n", 70) + repeated("}\n", 71)}},
     "main.env:65:11: error: blocks nested more than 64 deep (the limit block-depth)", "segment s {"},
    {"expression_depth_lowered", {{"main.env", "x = ((1));\n"}},
     "main.env:1:7: error: expression nested more than 2 levels deep (the limit expression-depth)", nullptr,
     {"--limit", "expression-depth=2"}},
    // ---- bytes ----
    {"nul_byte", {{"main.env", std::string("x = 1;\ny = \0;\n", 13)}}, "main.env:2:5: error: unexpected byte 0x00",
     "y = ?;"},
    {"invalid_utf8", {{"main.env", "x = 1;\n\xff\xfe = 2;\n"}}, "main.env:2:1: error: unexpected byte 0xff"},
    {"newline_in_string", {{"main.env", "figure f {\n    segment s {\n        psurf = \"a\nb.pss\";\n    }\n}\n"}},
     "main.env:3:17: error: unterminated string"},
    // ---- files ----
    {"include_empty_name", {{"main.env", "include \"\";\n"}},
     "main.env:1:9: error: the name of the include file is empty"},
    {"include_self", {{"main.env", "include \"main.env\";\n"}},
     "main.env:1:9: error: include file cycle: main.env -> main.env"},
    {"include_device", {{"main.env", "include \"/dev/zero\";\n"}},
     "main.env:1:9: error: cannot read '/dev/zero': is a device, not a file"},
    {"include_over_file_bytes", {{"main.env", "x = 1;\ninclude \"big.env\";\n"}, {"big.env", repeated("y = 2;\n", 100)}},
     "main.env:2:9: error: cannot read 'big.env': it is larger than the limit file-bytes (100 bytes)", nullptr,
     {"--limit", "file-bytes=100"}},
    {"environment_missing", {}, "main.env: error: cannot read 'main.env': No such file or directory"},
    {"environment_is_directory", {{"main.env/x", ""}}, "main.env: error: cannot read 'main.env': is a directory"},
    {"figure_file_missing", {{"main.env", "figure [\"nofile.fig\"] a;\n"}},
     "main.env:1:9: error: cannot find figure file 'nofile.fig' (looked for nofile.fig)"},
    {"figure_file_directory", {{"main.env", "figure [\"dir.fig\"] a;\n"}, {"dir.fig/x", ""}},
     "main.env:1:9: error: cannot read 'dir.fig': is a directory"},
    // ---- postures and motion groups ----
    {"posture_missing_semicolon",
     {{"main.env", kTwoSegmentJoint}, {"p.post", "posture {\n    joint j->displacement = (10deg)\n}\n"}},
     "in posture file instantiated from main.env:5:14:\np.post:3:1: error: expected ';' after the assignment, found '}'"},
    {"posture_wrong_count",
     {{"main.env", kTwoSegmentJoint}, {"p.post", "posture {\n    joint j->displacement = (10deg, 20deg);\n}\n"}},
     "in posture file instantiated from main.env:5:14:\np.post:2:29: error: joint 'j' has 1 degree of freedom "
     "(R(1,0,0)), but its displacement has 2 values"},
    {"motion_group_missing", {{"main.env", "motiongroup [\"gone.mgp\"] g;\n"}},
     "main.env:1:14: error: cannot find motion group file 'gone.mgp' (looked for gone.mgp)"},
    {"motion_group_parameters", {{"main.env", "motiongroup [\"w.mgp\"] (1, 2) g;\n"}, {"w.mgp", "motiongroup (a) {\n}\n"}},
     "main.env:1:24: error: 'w.mgp' takes 1 parameter (a), but 2 were given"},
    {"motion_group_syntax",
     {{"main.env", "motiongroup [\"w.mgp\"] g;\n"},
      {"w.mgp", "motiongroup {\n    motion m {\n        figure = (figure)f\n    }\n}\n"}},
     "in motion group file instantiated from main.env:1:14:\nw.mgp:4:5: error: expected ';' after the assignment, "
     "found '}'"},
    {"motion_negative_duration",
     {{"main.env", "figure f {\n    segment a { site p->location = trans(0,0,0); }\n    segment b { site p->location = "
                   "trans(0,0,0); }\n    joint j { connect a.p to b.p; type = R(1,0,0); }\n}\nmotion m {\n    figure = "
                   "(figure)f;\n    type = \"joint\";\n    starttime = 0;\n    duration = -1;\n    data = ((joint)j, "
                   "(10deg));\n}\n"}},
     "main.env:10:16: error: a motion's duration cannot be negative"},
    {"camera_negative_fov", {{"main.env", "camera c {\n    fov = -10deg;\n}\n"}},
     "main.env:2:11: error: a camera's fov must lie between 0deg and 180deg, not -10deg"},
    // ---- text psurfs ----
    {"psurf_truncated_in_nodes", {{"main.env", kPsurfFigure}, {"p.pss", "0 0 0\n10 0 0\n0 10"}},
     "in psurf named from main.env:3:17:\np.pss:3:5: error: unexpected end of file in the node table: expected ';;' "
     "after the nodes"},
    {"psurf_truncated_in_faces", {{"main.env", kPsurfFigure}, {"p.pss", "0 0 0\n10 0 0\n0 10 0\n;;\n1 2 3"}},
     "in psurf named from main.env:3:17:\np.pss:5:6: error: unexpected end of file in face 1: expected ';'"},
    {"psurf_node_of_two_coordinates", {{"main.env", kPsurfFigure}, {"p.pss", "0 0 0\n10 0\n;;\n1 2;\n;\n"}},
     "in psurf named from main.env:3:17:\np.pss:2:1: error: node 2 has only 2 coordinates; a node needs 3 (x y z)"},
    {"psurf_face_index_zero", {{"main.env", kPsurfFigure}, {"p.pss", "0 0 0\n10 0 0\n0 10 0\n;;\n0 1 2;\n;\n"}},
     "in psurf named from main.env:3:17:\np.pss:5:1: error: face index 0 is out of range: indices start at 1"},
    {"psurf_face_of_257_vertices", {{"main.env", kPsurfFigure}, {"p.pss", numbered_nodes(300) + ";;\n" + face_of(257) + ";\n"}},
     "in psurf named from main.env:3:17:\np.pss:302:1: error: face 1 has 257 vertices; the limit is 256"},
    {"psurf_nan", {{"main.env", kPsurfFigure}, {"p.pss", "0 0 nan\n10 0 0\n0 10 0\n;;\n1 2 3;\n;\n"}},
     "in psurf named from main.env:3:17:\np.pss:1:5: error: 'nan' is not allowed: psurf numbers must be finite"},
    {"psurf_inf", {{"main.env", kPsurfFigure}, {"p.pss", "0 0 inf\n10 0 0\n0 10 0\n;;\n1 2 3;\n;\n"}},
     "in psurf named from main.env:3:17:\np.pss:1:5: error: 'inf' is not allowed: psurf numbers must be finite"},
    {"psurf_number_out_of_range", {{"main.env", kPsurfFigure}, {"p.pss", "0 0 1e999\n10 0 0\n0 10 0\n;;\n1 2 3;\n;\n"}},
     "in psurf named from main.env:3:17:\np.pss:1:5: error: number '1e999' is out of range"},
    {"psurf_unknown_face_option", {{"main.env", kPsurfFigure}, {"p.pss", "0 0 0\n10 0 0\n0 10 0\n;;\n1 2 3 [shiny];\n;\n"}},
     "in psurf named from main.env:3:17:\np.pss:5:7: error: unknown face option '[shiny]': expected [smooth] or "
     "[attribute N]"},
    {"psurf_empty", {{"main.env", kPsurfFigure}, {"p.pss", ""}},
     "in psurf named from main.env:3:17:\np.pss:1:1: error: psurf file is empty"},
    {"psurf_is_directory", {{"main.env", kPsurfFigure}, {"p.pss/x", ""}},
     "main.env:3:17: error: cannot read 'p.pss': is a directory"},
    {"psurf_attribute_index_huge",
     {{"main.env", kPsurfFigure}, {"p.pss", "0 0 0\n10 0 0\n0 10 0\n;;\n1 2 3 [attribute 99999999];\n;\n"}},
     "in psurf named from main.env:3:17:\np.pss:5:18: error: attribute index 99999999 is too large; the limit is 65535"},
    {"psurf_rgb_of_two", {{"main.env", kPsurfFigure}, {"p.pss", "0 0 0 [rgb(1,0)]\n10 0 0\n0 10 0\n;;\n1 2 3;\n;\n"}},
     "in psurf named from main.env:3:17:\np.pss:1:15: error: expected 3 numbers in rgb(...), found 2 before ')'"},
    {"psurf_over_node_limit", {{"main.env", kPsurfFigure}, {"p.pss", kTriangle}},
     "in psurf named from main.env:3:17:\np.pss:3:1: error: the psurf has more than 2 nodes (the limit psurf-nodes)",
     nullptr, {"--limit", "psurf-nodes=2"}},
    {"psurf_over_face_limit", {{"main.env", kPsurfFigure}, {"p.pss", "0 0 0\n10 0 0\n0 10 0\n;;\n1 2 3;\n3 2 1;\n;\n"}},
     "in psurf named from main.env:3:17:\np.pss:6:1: error: the psurf has more than 1 faces (the limit psurf-faces)",
     nullptr, {"--limit", "psurf-faces=1"}},
    // ---- binary psurfs: no lines, so the byte offset ----
    {"bps_bad_magic", {{"main.env", kBpsFigure}, {"t.bps", patched(triangle_bps(), 0, 'X')}},
     "in psurf named from main.env:3:17:\nt.bps: error: not a bps file: wrong magic at byte 0"},
    {"bps_empty", {{"main.env", kBpsFigure}, {"t.bps", ""}},
     "in psurf named from main.env:3:17:\nt.bps: error: not a bps file: wrong magic at byte 0"},
    {"bps_truncated_header", {{"main.env", kBpsFigure}, {"t.bps", triangle_bps().substr(0, 20)}},
     "in psurf named from main.env:3:17:\nt.bps: error: truncated bps file: 20 bytes, shorter than the 48-byte header"},
    {"bps_unknown_version", {{"main.env", kBpsFigure}, {"t.bps", patched(triangle_bps(), 8, uint32_t{7})}},
     "in psurf named from main.env:3:17:\nt.bps: error: unsupported bps version 7 at byte 8: this peabody reads "
     "version 1; regenerate the file with 'peabody bps'"},
    {"bps_truncated_arrays", {{"main.env", kBpsFigure}, {"t.bps", triangle_bps().substr(0, 139)}},
     "in psurf named from main.env:3:17:\nt.bps: error: truncated bps file: the face vertices (3 x 4 bytes) start at "
     "byte 128 but the file ends at byte 139"},
    {"bps_trailing_bytes", {{"main.env", kBpsFigure}, {"t.bps", triangle_bps() + "xx"}},
     "in psurf named from main.env:3:17:\nt.bps: error: 2 trailing bytes after the end of the bps data at byte 149"},
    {"bps_vertex_out_of_range", {{"main.env", kBpsFigure}, {"t.bps", patched(triangle_bps(), 136, uint32_t{9})}},
     "in psurf named from main.env:3:17:\nt.bps: error: face vertex 3 at byte 136 is node index 9 (0-based), out of "
     "range: the psurf has 3 nodes"},
    {"bps_nan_coordinate",
     {{"main.env", kBpsFigure}, {"t.bps", patched(triangle_bps(), 48, std::numeric_limits<double>::quiet_NaN())}},
     "in psurf named from main.env:3:17:\nt.bps: error: node 1 has a non-finite coordinate at byte 48"},
    {"bps_huge_node_count", {{"main.env", kBpsFigure}, {"t.bps", patched(triangle_bps(), 16, uint64_t{1} << 60)}},
     "in psurf named from main.env:3:17:\nt.bps: error: bps node count 1152921504606846976 at byte 16 exceeds the "
     "limit of 4294967295"},
    {"bps_face_of_257_vertices", {{"main.env", kBpsFigure}, {"t.bps", patched(triangle_bps(), 124, uint32_t{257})}},
     "in psurf named from main.env:3:17:\nt.bps: error: face 1 has 257 vertices; the limit is 256 (face starts at "
     "byte 124)"},
    // ---- found by fuzzing (fuzz/regressions/parser) ----
    {"include_fan_out", {{"main.env", repeated("include \"a.env\";\n", 5)}, {"a.env", "x = 1;\n"}},
     "main.env:5:9: error: more than 5 files read (the limit files-read); is a file included over and over?", nullptr,
     {"--limit", "files-read=5"}},
    {"path_samples_add_up",
     {{"main.env", "figure f {\n    segment p {\n        path = (\"spline\", 31, (site)a, (site)b, 0, (site)c, 1);\n    }\n"
                   "    segment q {\n        path = (\"spline\", 31, (site)a, (site)b, 0, (site)c, 1);\n    }\n}\n"}},
     "main.env:6:27: error: the paths' samples add up to more than 40 (the limit path-samples)", nullptr,
     {"--limit", "path-samples=40"}},
    {"transform_product_beyond_rendering",
     {{"main.env", "site f.s.p->location = trans(1e15cm,0,0) * trans(1e15cm,0,0);\n"}},
     "main.env:1:42: error: the result moves 2e+15 cm, beyond the +-1e+15 cm that peabody can place and render"},
    {"transform_power_beyond_rendering", {{"main.env", "x = trans(1e10cm,0,0)^1000000;\n"}},
     "main.env:1:22: error: the result moves 1e+16 cm, beyond the +-1e+15 cm that peabody can place and render"},
    {"vector_copies_add_up", {{"main.env", "a = (1,2,3);\nb = (a, a);\n"}},
     "main.env:2:6: error: the vectors built hold more than 5 values in all (the limit vector-values)", nullptr,
     {"--limit", "vector-values=5"}},
    {"path_times_too_close",
     {{"main.env", "figure f {\n    segment p {\n        path = (\"spline\", 3, (site)a, (site)b, 0, (site)c, 1e-320);\n"
                   "    }\n}\n"}},
     // 1e-320 is subnormal: printed as the double it reads as.
     "main.env:3:60: error: path times 0 and 9.99989e-321 are closer than 1e-09; they must differ by at least that"},
};

INSTANTIATE_TEST_SUITE_P(Inputs, Malformed, ::testing::ValuesIn(kCases),
                         [](const ::testing::TestParamInfo<Case>& param_info) { return std::string(param_info.param.name); });

TEST_P(Malformed, ReportsPreciselyExitsTwoAndWritesNothing) {
    const Case& c = GetParam();
    TempDir dir;
    for (const auto& [path, text] : c.files) dir.write(path, text);
    std::vector<std::string> args = {"render", "main.env", "-o", "out/img.####.png", "-o", "out/img.####.exr",
                                     "--res",  "16x9",     "--spp", "1", "-f", "0"};
    args.insert(args.end(), c.args.begin(), c.args.end());
    peabody::test::RunResult r = run_peabody(args, dir.path().string(), {}, kTimeBoundSeconds);
    EXPECT_FALSE(r.timed_out) << "still running after " << kTimeBoundSeconds << " s";
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_LT(r.max_rss_kb, kMemoryBoundKb) << "peak memory";
    EXPECT_NE(r.err.find(std::string(c.diagnostic) + "\n"), std::string::npos)
        << "expected: " << c.diagnostic << "\nstderr:\n"
        << r.err.substr(0, 4000);
    if (c.source_line) {
        EXPECT_NE(r.err.find(std::string(c.diagnostic) + "\n" + c.source_line + "\n"), std::string::npos)
            << r.err.substr(0, 4000);
    }
    // No image and no temporary: the output folder was never even made.
    EXPECT_FALSE(fs::exists(dir.path() / "out"));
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
