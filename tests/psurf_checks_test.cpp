// The face orientation rules of reference A.4.5 and the zero-area check. The
// psurfs are built directly (not parsed) and every expected face and edge
// number is worked out by hand in the comments.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "core/diagnostics.h"
#include "core/psurf_checks.h"

namespace peabody {
namespace {

using Imath::V3d;

// Faces as 1-based node lists, as a psurf file writes them.
Psurf make_psurf(std::vector<V3d> nodes, const std::vector<std::vector<uint32_t>>& faces) {
    Psurf p;
    p.nodes = std::move(nodes);
    for (const auto& face : faces) {
        for (uint32_t index : face) p.face_vertices.push_back(index - 1);
        p.face_start.push_back(static_cast<uint32_t>(p.face_vertices.size()));
        p.face_attribute.push_back(0);
        p.face_smooth.push_back(0);
    }
    p.component_first_face.push_back(0);
    return p;
}

std::vector<std::string> warnings_of(const Psurf& p) {
    DiagnosticSink sink;
    check_psurf_orientation(p, SourceLoc{}, sink);
    std::vector<std::string> out;
    for (const Diagnostic& d : sink.diagnostics()) {
        EXPECT_EQ(d.severity, Severity::Warning);
        out.push_back(d.message);
    }
    return out;
}

// Reference Figure A.1: every face counter-clockwise seen from outside.
const std::vector<V3d> kCubeNodes = {{0, 0, 0},     {0, 100, 0},   {100, 100, 0}, {100, 0, 0},
                                     {0, 0, 100},   {0, 100, 100}, {100, 100, 100}, {100, 0, 100}};
const std::vector<std::vector<uint32_t>> kCubeFaces = {{1, 2, 3, 4}, {1, 4, 8, 5}, {3, 7, 8, 4},
                                                      {1, 5, 6, 2}, {5, 8, 7, 6}, {2, 6, 7, 3}};

const char* kSameDirectionTail = "; faces must be oriented consistently (A.4.5), so one of each pair is likely flipped";

// A psurf with nodes but no face, or only faces of one or two vertices, has
// no edge to check: nothing to report, and (under UBSan, as the fuzzer found)
// no arithmetic on an empty array's null pointer.
TEST(PsurfChecks, NoEdgesNothingToCheck) {
    EXPECT_TRUE(warnings_of(make_psurf({V3d(0, 0, 0)}, {})).empty());
    EXPECT_TRUE(warnings_of(make_psurf({V3d(0, 0, 0), V3d(1, 0, 0)}, {{1, 2}, {1}})).empty());
}

TEST(PsurfChecks, ClosedCubeIsClean) {
    EXPECT_TRUE(warnings_of(make_psurf(kCubeNodes, kCubeFaces)).empty());
}

TEST(PsurfChecks, FlippedCubeFaceIsNamed) {
    auto faces = kCubeFaces;
    faces[4] = {6, 7, 8, 5};  // face 5 (front) reversed: edges 6>7, 7>8, 8>5, 5>6
    // Face 2 walks 8>5, face 3 7>8, face 4 5>6, face 6 6>7: all the same way as
    // the flipped face. Ordered by the later face, then the earlier one.
    std::vector<std::string> w = warnings_of(make_psurf(kCubeNodes, faces));
    ASSERT_EQ(w.size(), 1u);
    EXPECT_EQ(w[0], std::string("edge 8-5 is used in the same direction by faces 2 and 5, edge 7-8 by faces 3 and 5, "
                                "edge 5-6 by faces 4 and 5 (and 1 more edge)") +
                        kSameDirectionTail);
}

TEST(PsurfChecks, ThreeFacesOnOneEdge) {
    // Faces 1, 2 and 3 all contain edge 1-2; every other edge is in one face.
    Psurf p = make_psurf({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}}, {{1, 2, 3}, {2, 1, 4}, {1, 2, 5}});
    std::vector<std::string> w = warnings_of(p);
    ASSERT_EQ(w.size(), 1u);
    EXPECT_EQ(w[0], "edge 1-2 is used by more than two faces (faces 1, 2 and 3); an edge should be in at most two "
                    "faces (A.4.5)");
}

// A face that walks an edge twice is one face: named once, and the edge is
// reported for its walks, not for faces it does not have.
TEST(PsurfChecks, AFaceWalkingAnEdgeTwiceIsNamedOnce) {
    // Face 1 (1 2 3) walks 1>2; face 2 (1 2 4 1 2 5) walks 1>2 twice: three
    // walks of edge 1-2, by two faces. Face 3 (1 2 6 1 2 7 1 2 8) walks it
    // three more times, so with it the edge is in three faces.
    const std::vector<V3d> nodes = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {0, -1, 1},
                                    {0, 1, 1}, {1, 1, 1}, {0, 0, -1}};
    std::vector<std::string> w = warnings_of(make_psurf(nodes, {{1, 2, 3}, {1, 2, 4, 1, 2, 5}}));
    ASSERT_EQ(w.size(), 1u);
    EXPECT_EQ(w[0], "edge 1-2 is walked 3 times, by faces 1 and 2; an edge should be in at most two faces and walked "
                    "at most twice (A.4.5)");
    w = warnings_of(make_psurf(nodes, {{1, 2, 3}, {1, 2, 4, 1, 2, 5}, {1, 2, 6, 1, 2, 7, 1, 2, 8}}));
    ASSERT_EQ(w.size(), 2u);
    EXPECT_EQ(w[0], "edge 1-2 is used by more than two faces (faces 1, 2 and 3); an edge should be in at most two "
                    "faces (A.4.5)");
    // Face 3 also crosses itself: 2-6 runs from (1,0,0) to (0,1,1), 7-1 from
    // (1,1,1) to (0,0,0), and both pass through (1/2, 1/2, 1/2).
    EXPECT_EQ(w[1], "the outline of face 3 crosses itself (edges 2-6 and 7-1 cross); a face should be a simple "
                    "polygon: it is drawn filled where its outline winds around, as with the nonzero rule");
    // Only face 1 (1 2 3 1 2 4) walks 1>2, twice: one face, not "faces 1 and 1".
    w = warnings_of(make_psurf(nodes, {{1, 2, 3, 1, 2, 4}}));
    ASSERT_EQ(w.size(), 1u);
    EXPECT_EQ(w[0], "edge 1-2 is walked twice in the same direction by face 1; a face that walks an edge twice the "
                    "same way crosses itself (A.4.5)");
}

// Each warning points at one face, through the caller's function: the face
// where a reader going down the file meets the problem.
TEST(PsurfChecks, WarningsPointAtAFace) {
    // Faces 1 (1 2 3) and 2 (1 2 5) both walk 1>2: met at face 2. Faces 3
    // (3 4 6: 3>4), 4 (4 3 7: 4>3) and 5 (3 4 8: 3>4) walk edge 3-4 three
    // times: met at face 5. Face 6 (2 9 10) runs along the x axis.
    const std::vector<V3d> nodes = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {0, -1, 0},
                                    {1, 1, 0}, {1, 0, 1}, {0, 1, 1}, {2, 0, 0}, {3, 0, 0}};
    Psurf p = make_psurf(nodes, {{1, 2, 3}, {1, 2, 5}, {3, 4, 6}, {4, 3, 7}, {3, 4, 8}, {2, 9, 10}});
    DiagnosticSink sink;
    std::vector<uint32_t> pointed;
    check_psurf_orientation(
        p,
        [&](uint32_t face, std::string message) {
            pointed.push_back(face + 1);
            return DiagnosticSink::make(Severity::Warning, {}, "p.bps", std::move(message));
        },
        sink);
    ASSERT_EQ(sink.warning_count(), 3u);
    EXPECT_EQ(sink.diagnostics()[0].message,
              std::string("edge 1-2 is used in the same direction by faces 1 and 2") + kSameDirectionTail);
    EXPECT_EQ(sink.diagnostics()[1].message,
              "edge 3-4 is used by more than two faces (faces 3, 4 and 5); an edge should be in at most two faces "
              "(A.4.5)");
    EXPECT_EQ(sink.diagnostics()[2].message,
              "face 6 has zero area (collinear or repeated vertices, or parts turning opposite ways whose areas cancel); its normal is undefined");
    EXPECT_EQ(pointed, (std::vector<uint32_t>{2, 5, 6}));
}

TEST(PsurfChecks, ManyFacesOnOneEdgeAreCounted) {
    // A book of 6 pages on the spine 1-2: faces 1..6 each 1 2 k.
    std::vector<V3d> nodes = {{0, 0, 0}, {0, 0, 1}};
    std::vector<std::vector<uint32_t>> faces;
    for (uint32_t k = 0; k < 6; ++k) {
        nodes.emplace_back(std::cos(k), std::sin(k), 0.5);
        faces.push_back({1, 2, k + 3});
    }
    std::vector<std::string> w = warnings_of(make_psurf(nodes, faces));
    ASSERT_EQ(w.size(), 1u);
    EXPECT_EQ(w[0], "edge 1-2 is used by more than two faces (faces 1, 2, 3, 4 and 2 more); an edge should be in at "
                    "most two faces (A.4.5)");
}

// A cone: apex node 1, base ring nodes 2..41 counter-clockwise seen from
// above, 40 fan triangles (faces 1..40: 1, ring i, ring i+1) and the base as
// one 40-gon (face 41) walked clockwise from above so its normal points down.
// The apex has 40 edges, more than the small-bucket sort handles.
Psurf make_cone() {
    std::vector<V3d> nodes = {{0, 0, 1}};
    const double pi = std::acos(-1.0);
    for (int k = 0; k < 40; ++k) nodes.emplace_back(std::cos(2 * pi * k / 40), std::sin(2 * pi * k / 40), 0);
    std::vector<std::vector<uint32_t>> faces;
    for (uint32_t i = 0; i < 40; ++i) faces.push_back({1, i + 2, (i + 1) % 40 + 2});
    std::vector<uint32_t> base;
    for (uint32_t k = 40; k-- > 0;) base.push_back(k + 2);
    faces.push_back(base);
    return make_psurf(nodes, faces);
}

TEST(PsurfChecks, ClosedConeWithAHubNodeIsClean) { EXPECT_TRUE(warnings_of(make_cone()).empty()); }

TEST(PsurfChecks, FlippedFanTriangle) {
    Psurf p = make_cone();
    // Face 17 is 1 18 19 (ring 16, 17); reversed it walks 1>19, 19>18, 18>1.
    // Face 16 (1 17 18) walks 18>1, face 18 (1 19 20) walks 1>19, and the base
    // (face 41) walks 19>18.
    uint32_t begin = p.face_start[16];
    std::swap(p.face_vertices[begin + 1], p.face_vertices[begin + 2]);
    std::vector<std::string> w = warnings_of(p);
    ASSERT_EQ(w.size(), 1u);
    EXPECT_EQ(w[0], std::string("edge 18-1 is used in the same direction by faces 16 and 17, edge 1-19 by faces 17 "
                                "and 18, edge 19-18 by faces 17 and 41") +
                        kSameDirectionTail);
}

TEST(PsurfChecks, OpenSurfaceIsClean) {
    // A.4.5 allows open objects: edges used once are fine.
    Psurf p = make_psurf({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}}, {{1, 2, 3}, {1, 3, 4}});
    EXPECT_TRUE(warnings_of(p).empty());
}

TEST(PsurfChecks, ZeroAreaFaces) {
    // Face 1: collinear nodes 1 2 3. Face 2: a real triangle. Face 3: node 5
    // repeated, so it encloses nothing. Face 4: collinear decimal coordinates,
    // which are not exactly collinear in binary.
    Psurf p = make_psurf({{0, 0, 0},
                          {1, 1, 1},
                          {2, 2, 2},
                          {5, 0, 0},
                          {6, 0, 0},
                          {0, 0, 5},
                          {1, 0, 5},
                          {0, 1, 5},
                          {0.1, 0.2, 0.3},
                          {0.2, 0.4, 0.6},
                          {0.3, 0.6, 0.9}},
                         {{1, 2, 3}, {6, 7, 8}, {4, 5, 5}, {9, 10, 11}});
    std::vector<std::string> w = warnings_of(p);
    ASSERT_EQ(w.size(), 1u);
    EXPECT_EQ(w[0], "3 faces have zero area (collinear or repeated vertices, or parts turning opposite ways whose areas cancel): faces 1, 3 and 4; their normals are "
                    "undefined");
}

TEST(PsurfChecks, ManyZeroAreaFacesAreCounted) {
    std::vector<V3d> nodes = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}};
    std::vector<std::vector<uint32_t>> faces(7, std::vector<uint32_t>{1, 2, 3});
    // Seven copies of one collinear face; also edges 1-2, 2-3, 3-1 in 7 faces.
    std::vector<std::string> w = warnings_of(make_psurf(nodes, faces));
    ASSERT_EQ(w.size(), 2u);
    EXPECT_EQ(w[0], "edge 1-2 is used by more than two faces (faces 1, 2, 3, 4 and 3 more), edge 1-3 (faces 1, 2, 3, "
                    "4 and 3 more), edge 2-3 (faces 1, 2, 3, 4 and 3 more); an edge should be in at most two faces "
                    "(A.4.5)");
    EXPECT_EQ(w[1], "7 faces have zero area (collinear or repeated vertices, or parts turning opposite ways whose areas cancel): faces 1, 2, 3, 4 and 3 more; their "
                    "normals are undefined");
}

TEST(PsurfChecks, OneZeroAreaFace) {
    Psurf p = make_psurf({{0, 0, 0}, {1, 0, 0}, {3, 0, 0}, {0, 1, 0}}, {{1, 2, 4}, {1, 3, 2}});
    // Face 2 (1 3 2) is collinear; its edges 1>3, 3>2, 2>1: 2>1 meets face
    // 1's 1>2 the right way.
    std::vector<std::string> w = warnings_of(p);
    ASSERT_EQ(w.size(), 1u);
    EXPECT_EQ(w[0], "face 2 has zero area (collinear or repeated vertices, or parts turning opposite ways whose areas cancel); its normal is undefined");
}

TEST(PsurfChecks, ThinButRealFaceIsNotZeroArea) {
    // Base 1000, height 0.001: area 0.5, far from nothing.
    Psurf p = make_psurf({{0, 0, 0}, {1000, 0, 0}, {0, 0.001, 0}}, {{1, 2, 3}});
    EXPECT_TRUE(warnings_of(p).empty());
}

TEST(PsurfChecks, FarFromTheOriginIsNotZeroArea) {
    // A unit triangle a million units out: the textbook Newell sum would lose
    // it to cancellation.
    Psurf p = make_psurf({{1e6, 1e6, 1e6}, {1e6 + 1, 1e6, 1e6}, {1e6, 1e6 + 1, 1e6}}, {{1, 2, 3}});
    EXPECT_TRUE(warnings_of(p).empty());
}

TEST(PsurfChecks, PointsAndWireEdgesAreSkipped) {
    // Face 7 (a wire edge 1 2) and face 8 (a point) would otherwise put edge
    // 1-2 in three faces and a point in none.
    auto faces = kCubeFaces;
    faces.push_back({1, 2});
    faces.push_back({3});
    EXPECT_TRUE(warnings_of(make_psurf(kCubeNodes, faces)).empty());
}

TEST(PsurfChecks, ConcatenatedCubesNumberFacesAcrossTheFile) {
    // Two cubes; the second (faces 7..12, nodes 9..16) has its face 4 (face 10
    // of the file: 9 13 14 10) reversed to 10 14 13 9.
    std::vector<V3d> nodes = kCubeNodes;
    for (const V3d& n : kCubeNodes) nodes.push_back(n + V3d(500, 0, 0));
    auto faces = kCubeFaces;
    for (auto f : kCubeFaces) {
        for (auto& i : f) i += 8;
        faces.push_back(f);
    }
    faces[9] = {10, 14, 13, 9};
    Psurf p = make_psurf(nodes, faces);
    p.component_first_face = {0, 6};
    // Reversed face 10 walks 10>14, 14>13, 13>9, 9>10. Face 7 (9 10 11 12)
    // walks 9>10, face 8 (9 12 16 13) 13>9, face 11 (13 16 15 14) 14>13,
    // face 12 (10 14 15 11) 10>14.
    std::vector<std::string> w = warnings_of(p);
    ASSERT_EQ(w.size(), 1u);
    EXPECT_EQ(w[0], std::string("edge 9-10 is used in the same direction by faces 7 and 10, edge 13-9 by faces 8 and "
                                "10, edge 14-13 by faces 10 and 11 (and 1 more edge)") +
                        kSameDirectionTail);
}

// A torus of triangles: closed, consistently oriented, every node of degree
// 6. Big enough to exercise the counting sort; flipping one triangle must be
// found among thousands.
Psurf make_torus(uint32_t around, uint32_t across) {
    std::vector<V3d> nodes;
    const double pi = std::acos(-1.0);
    for (uint32_t i = 0; i < around; ++i)
        for (uint32_t j = 0; j < across; ++j) {
            double u = 2 * pi * i / around, v = 2 * pi * j / across;
            nodes.emplace_back((3 + std::cos(v)) * std::cos(u), (3 + std::cos(v)) * std::sin(u), std::sin(v));
        }
    auto node = [&](uint32_t i, uint32_t j) { return (i % around) * across + (j % across) + 1; };
    std::vector<std::vector<uint32_t>> faces;
    for (uint32_t i = 0; i < around; ++i)
        for (uint32_t j = 0; j < across; ++j) {
            faces.push_back({node(i, j), node(i + 1, j), node(i + 1, j + 1)});
            faces.push_back({node(i, j), node(i + 1, j + 1), node(i, j + 1)});
        }
    return make_psurf(nodes, faces);
}

TEST(PsurfChecks, LargeTorus) {
    Psurf p = make_torus(100, 40);  // 8000 triangles
    EXPECT_TRUE(warnings_of(p).empty());
    // Node (i, j) is i*40 + j + 1; cell (i, j) holds faces 2(40i + j) + 1 and
    // + 2. Face 4001 is the first triangle of cell (50, 0): nodes 2001 2041
    // 2042; reversed to 2001 2042 2041 it walks 2001>2042, 2042>2041 and
    // 2041>2001. The same ways are walked by face 4002 (cell (50, 0): 2001
    // 2042 2002), face 4080 (cell (50, 39): 2040 2041 2001) and face 4082
    // (cell (51, 0): 2041 2082 2042).
    uint32_t begin = p.face_start[4000];
    ASSERT_EQ(p.face_vertices[begin], 2000u);
    ASSERT_EQ(p.face_vertices[begin + 1], 2040u);
    ASSERT_EQ(p.face_vertices[begin + 2], 2041u);
    std::swap(p.face_vertices[begin + 1], p.face_vertices[begin + 2]);
    std::vector<std::string> w = warnings_of(p);
    ASSERT_EQ(w.size(), 1u);
    EXPECT_EQ(w[0], std::string("edge 2001-2042 is used in the same direction by faces 4001 and 4002, edge 2041-2001 "
                                "by faces 4001 and 4080, edge 2042-2041 by faces 4001 and 4082") +
                        kSameDirectionTail);
}

// A face whose outline crosses itself is named with the first two edges
// that cross; one that crosses itself too often to be filled apart.
TEST(PsurfChecks, FacesCrossingThemselvesAreNamed) {
    // Face 1, (0,0) (4,2) (4,0) (0,1): edges 1-2 and 3-4 cross at (4/3, 2/3).
    // Face 2 is a plain triangle, face 3 the same bow tie shifted along z.
    const std::vector<V3d> nodes = {{0, 0, 0}, {4, 2, 0}, {4, 0, 0}, {0, 1, 0}, {0, 0, 1}, {4, 2, 1}, {4, 0, 1},
                                    {0, 1, 1}};
    std::vector<std::string> w = warnings_of(make_psurf(nodes, {{1, 2, 3, 4}}));
    ASSERT_EQ(w.size(), 1u);
    EXPECT_EQ(w[0], "the outline of face 1 crosses itself (edges 1-2 and 3-4 cross); a face should be a simple "
                    "polygon: it is drawn filled where its outline winds around, as with the nonzero rule");
    w = warnings_of(make_psurf(nodes, {{1, 2, 3, 4}, {1, 3, 2}, {5, 6, 7, 8}}));
    ASSERT_EQ(w.size(), 1u);
    EXPECT_EQ(w[0], "2 faces have outlines that cross themselves: faces 1 and 3 (in face 1, edges 1-2 and 3-4 "
                    "cross); a face should be a simple polygon: they are drawn filled where their outlines wind "
                    "around, as with the nonzero rule");
    // A square with a slit to a square hole touches itself along the slit
    // but does not cross: no warning.
    const std::vector<V3d> keyhole = {{0, 0, 0}, {4, 0, 0}, {4, 4, 0}, {0, 4, 0},
                                      {1, 1, 0}, {1, 3, 0}, {3, 3, 0}, {3, 1, 0}};
    EXPECT_TRUE(warnings_of(make_psurf(keyhole, {{1, 2, 3, 4, 1, 5, 6, 7, 8, 5}})).empty());
}

TEST(PsurfChecks, AFaceCrossingItselfTooOftenIsNotDrawn) {
    // {21/10}: 21 corners on a circle, each joined to the tenth next, crosses
    // itself 21 * 9 = 189 times; {41/20} 41 * 19 = 779 times, over 256.
    auto star = [](int n, int m) {
        std::vector<V3d> out;
        std::vector<uint32_t> face;
        for (int i = 0; i < n; ++i) {
            const double a = 2 * M_PI * i * m / n;
            out.emplace_back(std::cos(a), std::sin(a), 0);
            face.push_back(static_cast<uint32_t>(i + 1));
        }
        return make_psurf(out, {face});
    };
    std::vector<std::string> w = warnings_of(star(21, 10));
    ASSERT_EQ(w.size(), 1u);
    EXPECT_EQ(w[0].rfind("the outline of face 1 crosses itself (edges 1-2 and ", 0), 0u) << w[0];
    w = warnings_of(star(41, 20));
    ASSERT_EQ(w.size(), 1u);
    EXPECT_EQ(w[0], "the outline of face 1 crosses itself more than 256 times; a face should be a simple polygon, "
                    "and such a face is not drawn");
}

}  // namespace
}  // namespace peabody
