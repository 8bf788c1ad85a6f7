// The text psurf parser (reference A.4). Expected arrays are written out by
// hand from the files; malformed inputs assert the exact message and the
// line:column where it points.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstring>
#include <memory>
#include <string>

#include "core/diagnostics.h"
#include "core/psurf_text.h"
#include "core/source.h"
#include "support/test_support.h"

namespace peabody {
namespace {

using Imath::V3d;
using Imath::V3f;
using ::testing::ElementsAre;
using ::testing::HasSubstr;

struct Parsed {
    SourceManager sources;
    DiagnosticSink sink;
    std::optional<Psurf> psurf;

    std::string diagnostics() const { return format_diagnostics(sink, sources); }
    LineCol where(size_t i) const { return sources.line_col(sink.diagnostics().at(i).loc); }
};

std::unique_ptr<Parsed> parse(std::string text, std::string name = "test.pss") {
    auto r = std::make_unique<Parsed>();
    uint32_t file = r->sources.add_file(std::move(name), std::move(text));
    uint32_t inclusion = r->sources.add_inclusion(file, InclusionKind::Root, {});
    r->psurf = parse_psurf_text(r->sources.file(file).text, inclusion, r->sink);
    return r;
}

std::unique_ptr<Parsed> parse_data(const std::string& name) {
    std::string path = std::string(PEABODY_TEST_DATA) + "/psurf/" + name;
    std::string text = test::read_text(path);
    EXPECT_FALSE(text.empty()) << path;
    return parse(text, path);
}

std::vector<std::vector<uint32_t>> faces_of(const Psurf& p) {
    std::vector<std::vector<uint32_t>> faces;
    for (size_t f = 0; f < p.face_count(); ++f)
        faces.emplace_back(p.face_vertices.begin() + p.face_start[f], p.face_vertices.begin() + p.face_start[f + 1]);
    return faces;
}

// One error, at line:col, with exactly this message; no psurf.
void expect_error(const std::string& text, uint32_t line, uint32_t col, const std::string& message) {
    SCOPED_TRACE(text);
    auto r = parse(text);
    EXPECT_FALSE(r->psurf.has_value());
    ASSERT_EQ(r->sink.error_count(), 1u) << r->diagnostics();
    const Diagnostic& d = r->sink.diagnostics().back();
    EXPECT_EQ(d.severity, Severity::Error);
    EXPECT_EQ(d.message, message);
    LineCol lc = r->sources.line_col(d.loc);
    EXPECT_EQ(lc.line, line) << r->diagnostics();
    EXPECT_EQ(lc.col, col) << r->diagnostics();
}

// The cube of Figures A.1/A.4: faces as 0-based node lists.
const std::vector<std::vector<uint32_t>> kCubeFaces = {{0, 1, 2, 3}, {0, 3, 7, 4}, {2, 6, 7, 3},
                                                      {0, 4, 5, 1}, {4, 7, 6, 5}, {1, 5, 6, 2}};

TEST(PsurfText, CubeWithOriginAtACorner) {
    auto r = parse_data("cube_corner.pss");
    ASSERT_TRUE(r->psurf) << r->diagnostics();
    EXPECT_EQ(r->sink.diagnostics().size(), 0u) << r->diagnostics();
    const Psurf& p = *r->psurf;
    EXPECT_FALSE(p.big);
    EXPECT_THAT(p.nodes, ElementsAre(V3d(0, 0, 0), V3d(0, 100, 0), V3d(100, 100, 0), V3d(100, 0, 0), V3d(0, 0, 100),
                                     V3d(0, 100, 100), V3d(100, 100, 100), V3d(100, 0, 100)));
    EXPECT_TRUE(p.node_colors.empty());
    EXPECT_EQ(faces_of(p), kCubeFaces);
    EXPECT_THAT(p.face_start, ElementsAre(0, 4, 8, 12, 16, 20, 24));
    EXPECT_THAT(p.face_attribute, ElementsAre(0, 0, 0, 0, 0, 0));
    EXPECT_THAT(p.face_smooth, ElementsAre(0, 0, 0, 0, 0, 0));
    EXPECT_THAT(p.component_first_face, ElementsAre(0));
    EXPECT_EQ(p.attribute_count(), 1u);
}

TEST(PsurfText, CubeWithOriginAtTheCentre) {
    auto r = parse_data("cube_centred.pss");
    ASSERT_TRUE(r->psurf) << r->diagnostics();
    EXPECT_EQ(r->sink.diagnostics().size(), 0u);
    EXPECT_THAT(r->psurf->nodes,
                ElementsAre(V3d(-50, -50, -50), V3d(-50, 50, -50), V3d(50, 50, -50), V3d(50, -50, -50),
                            V3d(-50, -50, 50), V3d(-50, 50, 50), V3d(50, 50, 50), V3d(50, -50, 50)));
    EXPECT_EQ(faces_of(*r->psurf), kCubeFaces);
}

TEST(PsurfText, NodeColoredCube) {
    auto r = parse_data("cube_node_colored.pss");
    ASSERT_TRUE(r->psurf) << r->diagnostics();
    EXPECT_EQ(r->sink.diagnostics().size(), 0u) << r->diagnostics();
    const Psurf& p = *r->psurf;
    ASSERT_TRUE(p.node_colored());
    V3f white(1, 1, 1), red(1, 0, 0);
    EXPECT_THAT(p.node_colors, ElementsAre(white, white, white, white, white, white, red, white));
    EXPECT_EQ(p.nodes[6], V3d(100, 100, 100));
    EXPECT_EQ(faces_of(p), kCubeFaces);
    EXPECT_THAT(p.face_smooth, ElementsAre(1, 1, 1, 1, 1, 1));
    EXPECT_THAT(p.face_attribute, ElementsAre(0, 0, 0, 0, 0, 0));
}

TEST(PsurfText, NodesWithoutRgbInAColoredPsurfAreWhiteWithOneWarning) {
    auto r = parse(
        "0 0 0\n"
        "1 0 0 [rgb(0.5,0.25,0)]\n"
        "0 1 0\n"
        "0 0 1 [ rgb ( 0 , 0 , 1 ) ]\n"
        ";;\n1 2 3;\n;\n");
    ASSERT_TRUE(r->psurf) << r->diagnostics();
    EXPECT_THAT(r->psurf->node_colors, ElementsAre(V3f(1, 1, 1), V3f(0.5f, 0.25f, 0), V3f(1, 1, 1), V3f(0, 0, 1)));
    ASSERT_EQ(r->sink.warning_count(), 1u) << r->diagnostics();
    EXPECT_EQ(r->sink.diagnostics()[0].message,
              "the psurf is node-coloured but 2 of its 4 nodes have no [rgb], this one first; they are white (1,1,1)");
    EXPECT_EQ(r->where(0).line, 1u);
    EXPECT_EQ(r->where(0).col, 1u);
}

TEST(PsurfText, BigAfterLeadingComments) {
    auto r = parse_data("big_after_comments.pss");
    ASSERT_TRUE(r->psurf) << r->diagnostics();
    EXPECT_TRUE(r->psurf->big);
    EXPECT_THAT(r->psurf->nodes, ElementsAre(V3d(0, 0, 0), V3d(1, 0, 0), V3d(0, 1, 0)));
    EXPECT_EQ(faces_of(*r->psurf), (std::vector<std::vector<uint32_t>>{{0, 1, 2}}));
}

TEST(PsurfText, OptionalCommas) {
    auto r = parse_data("commas.pss");
    ASSERT_TRUE(r->psurf) << r->diagnostics();
    EXPECT_THAT(r->psurf->nodes, ElementsAre(V3d(0, 0, 0), V3d(1, 0, 0), V3d(1, 1, 0), V3d(0, 1, 0)));
    EXPECT_EQ(faces_of(*r->psurf), (std::vector<std::vector<uint32_t>>{{0, 1, 2, 3}}));
}

TEST(PsurfText, NumberSpellings) {
    auto r = parse_data("numbers.pss");
    ASSERT_TRUE(r->psurf) << r->diagnostics();
    const auto& n = r->psurf->nodes;
    ASSERT_EQ(n.size(), 4u);
    EXPECT_EQ(n[0], V3d(1, 2, 0.5));
    EXPECT_EQ(n[1], V3d(-1, 2, -0.25));
    EXPECT_EQ(n[2], V3d(150, 0.002, -30));
    EXPECT_EQ(n[3], V3d(0.0001, 1, 0));
}

TEST(PsurfText, BothFaceTableEndings) {
    // A lone ';' after the last face, or ';;', with space or comments between.
    for (std::string end : {";", ";;", "; ;", ";{x};", "\n;\n"}) {
        auto r = parse("0 0 0 1 0 0 0 1 0 ;;\n1 2 3;" + end + "\n");
        ASSERT_TRUE(r->psurf) << end << "\n" << r->diagnostics();
        EXPECT_EQ(r->psurf->face_count(), 1u);
    }
}

TEST(PsurfText, NodeTableEndWithSpaceAndCommentBetweenTheSemicolons) {
    auto r = parse("0 0 0 1 0 0 0 1 0 ; { between } ;\n1 2 3;\n;\n");
    ASSERT_TRUE(r->psurf) << r->diagnostics();
    EXPECT_EQ(r->psurf->nodes.size(), 3u);
}

TEST(PsurfText, PsurfWithoutFaces) {
    auto r = parse("0 0 0 ;; ;;");
    ASSERT_TRUE(r->psurf) << r->diagnostics();
    EXPECT_EQ(r->psurf->face_count(), 0u);
    EXPECT_THAT(r->psurf->face_start, ElementsAre(0));
    EXPECT_EQ(r->psurf->attribute_count(), 0u);
}

TEST(PsurfText, AttributeCarriesOverAndSmoothDoesNot) {
    auto r = parse_data("attributes.pss");
    ASSERT_TRUE(r->psurf) << r->diagnostics();
    EXPECT_THAT(r->psurf->face_attribute, ElementsAre(0, 2, 2, 2, 1, 0, 0));
    EXPECT_THAT(r->psurf->face_smooth, ElementsAre(0, 0, 0, 1, 1, 1, 0));
    EXPECT_EQ(r->psurf->attribute_count(), 3u);
}

TEST(PsurfText, ConcatenatedPsurfs) {
    auto r = parse_data("concatenated.pss");
    ASSERT_TRUE(r->psurf) << r->diagnostics();
    const Psurf& p = *r->psurf;
    EXPECT_TRUE(p.big);  // [big] at the start of the second file
    EXPECT_THAT(p.nodes, ElementsAre(V3d(0, 0, 0), V3d(1, 0, 0), V3d(0, 1, 0), V3d(10, 0, 0), V3d(11, 0, 0),
                                     V3d(11, 1, 0), V3d(10, 1, 0)));
    // The second component's indices 1..4 are nodes 3..6 of the whole psurf.
    EXPECT_EQ(faces_of(p), (std::vector<std::vector<uint32_t>>{{0, 1, 2}, {3, 4, 5, 6}, {6, 5, 4, 3}}));
    EXPECT_THAT(p.component_first_face, ElementsAre(0, 1));
    // The attribute index resets to 0 for the second component.
    EXPECT_THAT(p.face_attribute, ElementsAre(3, 0, 1));
}

TEST(PsurfText, IndicesOfALaterComponentAreCheckedAgainstItsOwnNodes) {
    expect_error("0 0 0 1 0 0 0 1 0 ;; 1 2 3; ;;\n0 0 0 1 0 0 0 1 0 ;;\n1 2 4;\n;;\n", 3, 5,
                 "face index 4 is out of range: psurf component 2 has 3 nodes");
}

TEST(PsurfText, DegenerateFacesAreLoadedWithAWarning) {
    auto r = parse_data("degenerate.pss");
    ASSERT_TRUE(r->psurf) << r->diagnostics();
    EXPECT_EQ(faces_of(*r->psurf), (std::vector<std::vector<uint32_t>>{{0, 1, 2}, {0}, {1, 2}}));
    EXPECT_FALSE(r->psurf->face_degenerate(0));
    EXPECT_TRUE(r->psurf->face_degenerate(1));
    EXPECT_TRUE(r->psurf->face_degenerate(2));
    ASSERT_EQ(r->sink.warning_count(), 2u);
    EXPECT_EQ(r->sink.diagnostics()[0].message, "face 2 has 1 vertex; points and wire edges are loaded but not rendered");
    EXPECT_EQ(r->where(0).line, 7u);
    EXPECT_EQ(r->where(0).col, 1u);
    EXPECT_EQ(r->sink.diagnostics()[1].message,
              "face 3 has 2 vertices; points and wire edges are loaded but not rendered");
    EXPECT_EQ(r->where(1).line, 8u);
}

TEST(PsurfText, ManyDegenerateFacesGiveOneSummary) {
    std::string text = "0 0 0 1 0 0 ;;\n";
    for (int i = 0; i < 25; ++i) text += "1 2;\n";  // faces 1..25 on lines 2..26
    text += ";\n";
    auto r = parse(text);
    ASSERT_TRUE(r->psurf) << r->diagnostics();
    EXPECT_EQ(r->psurf->face_count(), 25u);
    ASSERT_EQ(r->sink.warning_count(), 11u) << r->diagnostics();
    EXPECT_EQ(r->sink.diagnostics()[9].message,
              "face 10 has 2 vertices; points and wire edges are loaded but not rendered");
    EXPECT_EQ(r->sink.diagnostics()[10].message,
              "15 more faces have 1 or 2 vertices, this one first; points and wire edges are loaded but not rendered");
    EXPECT_EQ(r->where(10).line, 12u);  // face 11
}

TEST(PsurfText, DiagnosticsShowTheFileLineAndCaret) {
    auto r = parse("0 0 0\n1 0 0\n0 1 0\n;;\n1 2 9;\n;;\n", "cube.pss");
    EXPECT_EQ(r->diagnostics(),
              "cube.pss:5:5: error: face index 9 is out of range: the psurf has 3 nodes\n"
              "1 2 9;\n"
              "    ^\n");
}

// ---- malformed files: exact message, exact position ----

TEST(PsurfTextErrors, IndexZero) {
    expect_error("0 0 0\n1 0 0\n0 1 0\n;;\n1 0 2;\n;;\n", 5, 3, "face index 0 is out of range: indices start at 1");
}

TEST(PsurfTextErrors, IndexOutOfRange) {
    expect_error("0 0 0 1 0 0 0 1 0 ;;\n1 2 3;\n  2 3 12 ;\n;;\n", 3, 7,
                 "face index 12 is out of range: the psurf has 3 nodes");
}

TEST(PsurfTextErrors, HugeIndexDoesNotWrap) {
    expect_error("0 0 0 1 0 0 0 1 0 ;;\n1 2 18446744073709551617;\n;;\n", 2, 5,
                 "face index 18446744073709551617 is out of range: the psurf has 3 nodes");
}

TEST(PsurfTextErrors, FaceOverTheVertexLimit) {
    std::string text = "0 0 0 1 0 0 0 1 0 ;;\n1 2 3;\n";
    for (int i = 0; i < 257; ++i) text += i % 2 ? "1 " : "2 ";
    text += ";\n;;\n";
    expect_error(text, 3, 1, "face 2 has 257 vertices; the limit is 256");
}

TEST(PsurfTextErrors, FaceAtTheVertexLimitIsFine) {
    std::string text = "0 0 0 1 0 0 ;;\n";
    for (int i = 0; i < 256; ++i) text += i % 2 ? "1 " : "2 ";
    text += ";\n;;\n";
    auto r = parse(text);
    ASSERT_TRUE(r->psurf) << r->diagnostics();
    EXPECT_EQ(r->psurf->face_size(0), 256u);
}

TEST(PsurfTextErrors, NaNAndInfinity) {
    expect_error("0 0 0\n1 nan 0\n", 2, 3, "'nan' is not allowed: psurf numbers must be finite");
    expect_error("0 0 0\n1 0 -Infinity\n", 2, 5, "'-Infinity' is not allowed: psurf numbers must be finite");
    expect_error("0 0 INF\n", 1, 5, "'INF' is not allowed: psurf numbers must be finite");
    expect_error("0 0 0 [rgb(1, NaN, 0)]\n", 1, 15, "'NaN' is not allowed: psurf numbers must be finite");
    expect_error("0 1e999 0\n", 1, 3, "number '1e999' is out of range");
}

TEST(PsurfTextErrors, MalformedNumbers) {
    expect_error("0 0 0\n1 2.5.1 0\n", 2, 3, "malformed number '2.5.1'");
    expect_error("0 0 0\n1 2e 0\n", 2, 3, "malformed number '2e'");
    expect_error("0 0 +-1\n", 1, 5, "malformed number '+-1'");
    expect_error("0 0 abc\n", 1, 5, "expected a node coordinate or ';;', found 'abc'");
}

TEST(PsurfTextErrors, TruncatedInsideAFace) {
    expect_error("0 0 0\n1 0 0\n0 1 0\n;;\n1 2 3;\n2 3", 6, 4, "unexpected end of file in face 2: expected ';'");
    expect_error("0 0 0 1 0 0 0 1 0 ;;\n1 2 3 [smooth", 2, 7, "unterminated [smooth: the file ends before its ']'");
    expect_error("0 0 0 1 0 0 0 1 0 ;;\n1 2 3 [attribute 2]\n", 2, 20,
                 "unexpected end of file in face 1: expected ';'");
}

TEST(PsurfTextErrors, TruncatedFaceTable) {
    expect_error("0 0 0 1 0 0 0 1 0 ;;\n1 2 3;\n", 2, 7,
                 "unexpected end of file in the face table: expected ';' to end it");
    expect_error("0 0 0 1 0 0 0 1 0 ;;", 1, 21, "unexpected end of file in the face table: expected ';' to end it");
}

TEST(PsurfTextErrors, TruncatedNodeTable) {
    expect_error("0 0 0\n1 0 0\n0 1 0\n", 3, 6, "unexpected end of file in the node table: expected ';;' after the nodes");
    expect_error("0 0 0\n1 0 0\n0 1 0\n;", 4, 1, "expected a second ';' to end the node table, found the end of the file");
    expect_error("0 0 0 [rgb(1, 1", 1, 16, "expected 3 numbers in rgb(...), found 2 before the end of the file");
}

TEST(PsurfTextErrors, SingleSemicolonAfterNodes) {
    expect_error("0 0 0 1 0 0 0 1 0 ;\n1 2 3;\n;;\n", 2, 1, "expected a second ';' to end the node table, found '1'");
}

TEST(PsurfTextErrors, UnterminatedComment) {
    expect_error("0 0 0 1 0 0 0 1 0 ;;\n1 2 3; { the end\n;;\n", 2, 8,
                 "unterminated comment: this '{' has no matching '}'");
    expect_error("{ never closed", 1, 1, "unterminated comment: this '{' has no matching '}'");
}

TEST(PsurfTextErrors, BadAttribute) {
    expect_error("0 0 0 1 0 0 0 1 0 ;;\n1 2 3 [attribute x];\n;;\n", 2, 18,
                 "expected an attribute index (a whole number) after 'attribute', found 'x'");
    expect_error("0 0 0 1 0 0 0 1 0 ;;\n1 2 3 [attribute 1.5];\n;;\n", 2, 18,
                 "expected an attribute index (a whole number) after 'attribute', found '1.5'");
    expect_error("0 0 0 1 0 0 0 1 0 ;;\n1 2 3 [attribute 70000];\n;;\n", 2, 18,
                 "attribute index 70000 is too large; the limit is 65535");
    expect_error("0 0 0 1 0 0 0 1 0 ;;\n1 2 3 [attribute 2 3];\n;;\n", 2, 20, "expected ']' to close [attribute, found '3'");
}

TEST(PsurfTextErrors, UnknownOption) {
    expect_error("0 0 0 1 0 0 0 1 0 ;;\n1 2 3 [foo];\n;;\n", 2, 7,
                 "unknown face option '[foo]': expected [smooth] or [attribute N]");
    expect_error("0 0 0 [shiny] 1 0 0 0 1 0 ;;\n", 1, 7, "unknown option '[shiny]' after a node: expected [rgb(r,g,b)]");
    expect_error("[huge]\n0 0 0 ;;\n", 1, 1, "unknown option '[huge]' before the nodes: expected [big]");
    expect_error("0 0 0 [big] ;;\n", 1, 7, "[big] must come before the first node");
}

TEST(PsurfTextErrors, OptionsMustBeBeforeTheSemicolonAndAfterTheIndices) {
    expect_error("0 0 0 1 0 0 0 1 0 ;;\n1 2 [smooth] 3;\n;;\n", 2, 14, "expected ';' after [smooth], found '3'");
    expect_error("0 0 0 1 0 0 0 1 0 ;;\n[smooth] 1 2 3;\n;;\n", 2, 1, "expected a node index (1 to 3) or ';', found '['");
}

TEST(PsurfTextErrors, NodeCountNotAMultipleOfThree) {
    // 8 numbers: node 3 has only x and y; the error points at its first number.
    expect_error("0 0 0\n1 0 0\n0 1\n;;\n1 2 3;\n;;\n", 3, 1, "node 3 has only 2 coordinates; a node needs 3 (x y z)");
    expect_error("0 0 0 1 [rgb(1,1,1)]\n;;\n", 1, 7, "node 2 has only 1 coordinate; a node needs 3 (x y z)");
}

TEST(PsurfTextErrors, RgbPlacement) {
    expect_error("[rgb(1,1,1)] 0 0 0 ;;\n", 1, 1, "[rgb(...)] must follow the three coordinates of a node");
    expect_error("0 0 0 [rgb(1,1,1)] [rgb(1,0,0)] ;;\n", 1, 20, "node 1 already has an [rgb]");
    expect_error("0 0 0 [rgb 1,1,1] ;;\n", 1, 12, "expected '(' after 'rgb', found '1'");
}

TEST(PsurfTextErrors, Commas) {
    expect_error(", 0 0 0 ;;\n", 1, 1, "unexpected ',' before the first node");
    expect_error("0 0 0,, 1 0 0 ;;\n", 1, 7, "expected a number after ',', found ','");
    expect_error("0 0 0, ;;\n", 1, 8, "expected a number after ',', found ';'");
    expect_error("0 0 0 1 0 0 0 1 0 ;;\n1, 2, 3;\n;;\n", 2, 2,
                 "expected a node index (1 to 3), an option or ';' in face 1, found ','");
}

TEST(PsurfTextErrors, NonIntegerAndNegativeIndices) {
    expect_error("0 0 0 1 0 0 0 1 0 ;;\n1 2.0 3;\n;;\n", 2, 3, "face index '2.0' is not a whole number");
    expect_error("0 0 0 1 0 0 0 1 0 ;;\n-1 2 3;\n;;\n", 2, 1, "expected a node index (1 to 3) or ';', found '-1'");
}

TEST(PsurfTextErrors, EmptyAndNodeless) {
    expect_error("", 1, 1, "psurf file is empty");
    expect_error("  { only a comment }\n\n", 1, 1, "psurf file has no nodes: it holds only comments and spaces");
    expect_error("{ nodes? } ;; ;;\n", 1, 12, "the psurf has no nodes");
}

TEST(PsurfTextErrors, GarbageAfterTheFaceTable) {
    expect_error("0 0 0 1 0 0 0 1 0 ;;\n1 2 3;\n;;\n;\n", 4, 1,
                 "expected another psurf's nodes or the end of the file after the face table, found ';'");
    expect_error("0 0 0 1 0 0 0 1 0 ;;\n1 2 3;\n;;\nend\n", 4, 1,
                 "expected another psurf's nodes or the end of the file after the face table, found 'end'");
}

TEST(PsurfTextErrors, StrayClosingBrace) {
    expect_error("0 0 0 } 1 0 0 0 1 0 ;;\n", 1, 7, "expected a node coordinate or ';;', found '}'");
}

TEST(PsurfTextErrors, ControlCharactersAreShownEscaped) {
    expect_error(std::string("0 0 0\n1 \x01 0\n", 12), 2, 3, "expected a node coordinate or ';;', found '\\x01'");
}

TEST(PsurfText, WarningsBeforeAnErrorAreKept) {
    auto r = parse("0 0 0 1 0 0 0 1 0 ;;\n1 2;\n1 2 4;\n;;\n");
    EXPECT_FALSE(r->psurf);
    EXPECT_EQ(r->sink.warning_count(), 1u);
    EXPECT_EQ(r->sink.error_count(), 1u);
    EXPECT_THAT(r->diagnostics(), HasSubstr("face 1 has 2 vertices"));
}

// Every prefix of a valid file is either a valid psurf or one error, never a
// read past the end (the sanitizer build checks the latter).
TEST(PsurfText, EveryTruncationIsOneErrorOrAPsurf) {
    std::string full = test::read_text(std::string(PEABODY_TEST_DATA) + "/psurf/cube_node_colored.pss");
    ASSERT_GT(full.size(), 100u);
    ASSERT_EQ(full.substr(full.size() - 5), ";\n;;\n");
    size_t valid_prefixes = 0;
    for (size_t n = 0; n <= full.size(); ++n) {
        // A heap block of exactly n bytes, so AddressSanitizer catches a read
        // one past the end (a std::string would hide it behind its NUL).
        std::unique_ptr<char[]> exact(new char[n == 0 ? 1 : n]);
        std::memcpy(exact.get(), full.data(), n);
        SourceManager sources;
        uint32_t inclusion = sources.add_inclusion(sources.add_file("prefix.pss", full.substr(0, n)),
                                                   InclusionKind::Root, {});
        DiagnosticSink sink;
        std::optional<Psurf> p = parse_psurf_text(std::string_view(exact.get(), n), inclusion, sink);
        if (p) {
            ++valid_prefixes;
            EXPECT_EQ(p->face_count(), 6u);
        } else {
            EXPECT_EQ(sink.error_count(), 1u) << n << ":\n" << format_diagnostics(sink, sources);
            // The position is inside the prefix (or at its end).
            ASSERT_FALSE(sink.diagnostics().empty());
            EXPECT_LE(sink.diagnostics().back().loc.offset, n);
        }
    }
    // Complete: ending with the lone ';' after the last face, with the
    // optional second ';', and with the final newline.
    EXPECT_EQ(valid_prefixes, 3u);
}

}  // namespace
}  // namespace peabody
