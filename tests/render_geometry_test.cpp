// The renderer's pure parts: triangulation, render meshes, sample patterns,
// the camera's matrices and output names. Expectations come from geometry
// (areas, orientations, stratification), never from the code under test.
#include <gtest/gtest.h>

#include <cmath>
#include <xmmintrin.h>
#include <cstdint>
#include <fstream>
#include <set>
#include <span>
#include <string>

#include "core/huge_pages.h"
#include "render/camera.h"
#include "render/output_names.h"
#include "render/render_kernels.h"
#include "render/render_mesh.h"
#include "render/sampling.h"
#include "render/triangulate.h"

using namespace peabody;

namespace {

double triangle_area(const std::vector<Imath::V3d>& p, const Triangle& t) {
    return 0.5 * ((p[t[1]] - p[t[0]]).cross(p[t[2]] - p[t[0]])).length();
}

Imath::V3d triangle_normal(const std::vector<Imath::V3d>& p, const Triangle& t) {
    return (p[t[1]] - p[t[0]]).cross(p[t[2]] - p[t[0]]);
}

// The triangles of a face that does not cross itself: no edge points.
size_t triangulate_polygon(std::span<const Imath::V3d> polygon, std::vector<Triangle>& out) {
    std::vector<EdgePoint> edge_points;
    const size_t added = peabody::triangulate_polygon(polygon, out, edge_points);
    EXPECT_TRUE(edge_points.empty()) << "a simple face is cut into triangles of its own corners";
    return added;
}

bool point_in_triangle_xy(const Imath::V2d& q, const std::vector<Imath::V3d>& p, const Triangle& t) {
    auto side = [&](int a, int b) {
        return (p[t[b]].x - p[t[a]].x) * (q.y - p[t[a]].y) - (p[t[b]].y - p[t[a]].y) * (q.x - p[t[a]].x);
    };
    return side(0, 1) > 0 && side(1, 2) > 0 && side(2, 0) > 0;
}

}  // namespace

TEST(Triangulate, ConvexQuadIsAFanFromTheFirstVertex) {
    const std::vector<Imath::V3d> quad{{0, 0, 0}, {2, 0, 0}, {2, 1, 0}, {0, 1, 0}};
    std::vector<Triangle> tris;
    ASSERT_EQ(triangulate_polygon(quad, tris), 2u);
    EXPECT_EQ(tris[0], (Triangle{0, 1, 2}));
    EXPECT_EQ(tris[1], (Triangle{0, 2, 3}));
}

TEST(Triangulate, ConcaveLShapeByEarClipping) {
    // An L of area 3 in the plane z = 0, counter-clockwise seen from +z; the
    // notch is the unit square [1,2]x[1,2]. A fan from vertex 0 would cover it.
    const std::vector<Imath::V3d> ell{{0, 0, 0}, {2, 0, 0}, {2, 1, 0}, {1, 1, 0}, {1, 2, 0}, {0, 2, 0}};
    EXPECT_FALSE(polygon_is_convex(ell, newell_normal(ell)));
    std::vector<Triangle> tris;
    ASSERT_EQ(triangulate_polygon(ell, tris), 4u);  // n - 2
    double area = 0;
    for (const Triangle& t : tris) {
        area += triangle_area(ell, t);
        EXPECT_GT(triangle_normal(ell, t).z, 0) << "every triangle faces the way the face does";
        EXPECT_FALSE(point_in_triangle_xy({1.5, 1.5}, ell, t)) << "no triangle covers the notch";
    }
    EXPECT_NEAR(area, 3.0, 1e-12);
}

TEST(Triangulate, ConcaveStarKeepsAreaAndOrientation) {
    // A five-pointed star (10 vertices, outer radius 2, inner 0.8) in the
    // plane x = 1, turning clockwise seen from +x: its normal is -x.
    std::vector<Imath::V3d> star;
    for (int i = 0; i < 10; ++i) {
        const double a = -i * M_PI / 5, r = i % 2 ? 0.8 : 2.0;
        star.emplace_back(1, r * std::cos(a), r * std::sin(a));
    }
    // Area of the star: 10 triangles (centre, outer, inner) of 0.5 * 2 * 0.8 * sin(36deg).
    const double expected = 10 * 0.5 * 2 * 0.8 * std::sin(M_PI / 5);
    std::vector<Triangle> tris;
    ASSERT_EQ(triangulate_polygon(star, tris), 8u);
    double area = 0;
    for (const Triangle& t : tris) {
        area += triangle_area(star, t);
        EXPECT_LT(triangle_normal(star, t).x, 0);
    }
    EXPECT_NEAR(area, expected, 1e-9);
}

TEST(Triangulate, DropsZeroAreaTrianglesAndDegenerateFaces) {
    // A square with an extra vertex in the middle of its bottom edge: three
    // triangles of positive area, none of zero area.
    const std::vector<Imath::V3d> five{{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {2, 2, 0}, {0, 2, 0}};
    std::vector<Triangle> tris;
    triangulate_polygon(five, tris);
    double area = 0;
    for (const Triangle& t : tris) {
        EXPECT_GT(triangle_area(five, t), 0);
        area += triangle_area(five, t);
    }
    EXPECT_NEAR(area, 4.0, 1e-12);
    tris.clear();
    EXPECT_EQ(triangulate_polygon(std::vector<Imath::V3d>{{0, 0, 0}, {1, 1, 1}, {2, 2, 2}}, tris), 0u);  // a line
    EXPECT_EQ(triangulate_polygon(std::vector<Imath::V3d>{{0, 0, 0}, {1, 0, 0}}, tris), 0u);             // an edge
    EXPECT_TRUE(tris.empty());
}

TEST(Triangulate, NewellNormalIsTwiceTheArea) {
    const std::vector<Imath::V3d> tri{{0, 0, 0}, {0, 3, 0}, {0, 0, 4}};  // right-hand rule: +x
    const Imath::V3d n = newell_normal(tri);
    EXPECT_NEAR(n.x, 12, 1e-12);
    EXPECT_NEAR(n.y, 0, 1e-12);
    EXPECT_NEAR(n.z, 0, 1e-12);
}

namespace {

// A unit cube (A.4.4's example order) with every face [smooth] or none.
Psurf cube(bool smooth) {
    Psurf p;
    p.nodes = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
    const std::vector<std::vector<uint32_t>> faces{{0, 3, 2, 1}, {0, 1, 5, 4}, {1, 2, 6, 5},
                                                   {2, 3, 7, 6}, {3, 0, 4, 7}, {4, 5, 6, 7}};
    for (const auto& f : faces) {
        p.face_vertices.insert(p.face_vertices.end(), f.begin(), f.end());
        p.face_start.push_back(static_cast<uint32_t>(p.face_vertices.size()));
        p.face_attribute.push_back(0);
        p.face_smooth.push_back(smooth ? 1 : 0);
    }
    p.component_first_face = {0};
    return p;
}

// One flat face through `corners`, in order, nodes 1 to 4.
Psurf one_quad(std::vector<Imath::V3d> corners) {
    Psurf p;
    p.nodes = std::move(corners);
    p.face_vertices = {0, 1, 2, 3};
    p.face_start = {0, 4};
    p.face_attribute = {0};
    p.face_smooth = {0};
    p.component_first_face = {0};
    return p;
}

}  // namespace

TEST(RenderMesh, FlatFacesUseTheirOutwardFaceNormal) {
    const RenderMesh m = build_render_mesh(cube(false));
    ASSERT_EQ(m.triangle_count(), 12u);
    for (size_t t = 0; t < m.triangle_count(); ++t) {
        const Imath::V3f n = m.triangle_normal[t];
        // Outward: from the cube's centre towards the triangle.
        Imath::V3f c(0, 0, 0);
        for (int k = 0; k < 3; ++k) {
            const uint32_t i = m.indices[3 * t + k];
            c += Imath::V3f(m.positions[3 * i], m.positions[3 * i + 1], m.positions[3 * i + 2]) / 3.0f;
        }
        EXPECT_GT(n.dot(c - Imath::V3f(0.5f, 0.5f, 0.5f)), 0) << "triangle " << t;
        for (int k = 0; k < 3; ++k) EXPECT_EQ(m.corner_normal[3 * t + k], n);
    }
    EXPECT_EQ(m.bounds.min, Imath::V3d(0, 0, 0));
    EXPECT_EQ(m.bounds.max, Imath::V3d(1, 1, 1));
}

TEST(RenderMesh, SmoothFacesAverageTheNormalsAtEachNode) {
    const RenderMesh m = build_render_mesh(cube(true));
    // Each cube corner joins three faces, so its normal is the normalised
    // sum of three axis vectors: pointing away from the centre on the diagonal.
    const float k = 1.0f / std::sqrt(3.0f);
    for (size_t c = 0; c < m.indices.size(); ++c) {
        const uint32_t i = m.indices[c];
        const Imath::V3f expected((m.positions[3 * i] * 2 - 1) * k, (m.positions[3 * i + 1] * 2 - 1) * k,
                                  (m.positions[3 * i + 2] * 2 - 1) * k);
        EXPECT_NEAR((m.corner_normal[c] - expected).length(), 0, 1e-6) << "corner " << c;
    }
}

TEST(RenderMesh, DegenerateFacesAreNotRendered) {
    Psurf p = cube(false);
    // A point and a wire edge (g-jack writes them): loaded, never rendered.
    for (const std::vector<uint32_t>& f : {std::vector<uint32_t>{0}, std::vector<uint32_t>{0, 6}}) {
        p.face_vertices.insert(p.face_vertices.end(), f.begin(), f.end());
        p.face_start.push_back(static_cast<uint32_t>(p.face_vertices.size()));
        p.face_attribute.push_back(1);
        p.face_smooth.push_back(0);
    }
    const RenderMesh m = build_render_mesh(p);
    EXPECT_EQ(m.triangle_count(), 12u);
    for (uint32_t f : m.triangle_face) EXPECT_LT(f, 6u);
}

TEST(RenderMesh, TheSameWhetherOrNotTheCallerFlushesDenormals) {
    // A 1 cm square whose corners lie denormally close to the plane z = 0
    // (1e-310 to 3e-310 cm off it): with denormals flushed to zero, as
    // Embree leaves oneTBB's tasks after a build, their z would all compare
    // as 0 and the bounds keep the first corner's alone. The build keeps
    // denormals itself, so the mesh is the one built without the flush.
    const double d = 1e-310;
    const Psurf p = one_quad({{0, 0, d}, {1, 0, 2 * d}, {1, 1, 3 * d}, {0, 1, d}});
    const RenderMesh plain = build_render_mesh(p);
    const unsigned saved = _mm_getcsr();
    _mm_setcsr(saved | 0x8040);  // FTZ and DAZ, as Embree leaves them
    const RenderMesh flushed = build_render_mesh(p);
    const unsigned after = _mm_getcsr();
    _mm_setcsr(saved);
    EXPECT_EQ(after, saved | 0x8040) << "the caller's mode is given back";
    for (const Imath::V3d& n : p.nodes) EXPECT_TRUE(flushed.bounds.intersects(n)) << n;
    EXPECT_EQ(flushed.bounds.min, plain.bounds.min);
    EXPECT_EQ(flushed.bounds.max, plain.bounds.max);
    EXPECT_EQ(flushed.indices, plain.indices);
    EXPECT_EQ(flushed.triangle_normal.size(), plain.triangle_normal.size());
    ASSERT_EQ(plain.triangle_count(), 2u);
    EXPECT_EQ(plain.bounds.min, Imath::V3d(0, 0, d));
    EXPECT_EQ(plain.bounds.max, Imath::V3d(1, 1, 3 * d));
}

TEST(Sampling, CorrelatedMultiJitterIsStratified) {
    // n = 16 and n = 12 (4x3): every sample alone in its column of width 1/n,
    // its row of height 1/n, and its cell of the m x (n/m) grid.
    for (uint32_t n : {16u, 12u, 1u}) {
        const uint32_t m = static_cast<uint32_t>(std::sqrt(static_cast<double>(n)));
        const uint32_t rows = n / m;
        for (uint32_t pattern : {0u, 1u, 0xdeadbeefu, 0x12345678u}) {
            std::set<int> xs, ys, cells;
            for (uint32_t s = 0; s < n; ++s) {
                const Imath::V2f u = cmj_sample(s, n, pattern);
                ASSERT_GE(u.x, 0);
                ASSERT_LT(u.x, 1);
                ASSERT_GE(u.y, 0);
                ASSERT_LT(u.y, 1);
                xs.insert(static_cast<int>(u.x * n));
                ys.insert(static_cast<int>(u.y * n));
                cells.insert(static_cast<int>(u.x * m) * 1000 + static_cast<int>(u.y * rows));
            }
            EXPECT_EQ(xs.size(), n);
            EXPECT_EQ(ys.size(), n);
            EXPECT_EQ(cells.size(), n);
        }
    }
}

// The renderer computes samples and camera rays across SIMD lanes
// (render_kernels.h); each lane must equal the scalar code bit for bit,
// whatever the vector width this CPU gives it.
TEST(Sampling, TheSimdKernelPlacesEverySampleAsTheScalarCode) {
    RenderCamera cam;
    cam.camera_to_world = look_at({120, 80, 200}, {0, 30, 0});
    cam.fov = 35 * M_PI / 180;
    cam.width = 320;
    cam.height = 180;
    const CameraBasis basis = camera_basis(cam);
    const PixelFilter filter;
    // Every sample of small counts; for the largest count --limit allows
    // (2^24), where s / m through float can be one off, samples around 2^23.
    const uint32_t huge = 1u << 24;
    for (uint32_t n : {1u, 2u, 4u, 9u, 12u, 16u, 33u, huge}) {
        SampleSetup setup;
        setup.spp = n;
        setup.columns = static_cast<uint32_t>(std::sqrt(static_cast<double>(n)));
        setup.rows = (n + setup.columns - 1) / setup.columns;
        setup.filter_inverse = filter.inverse_table().data();
        PixelBlock block;
        block.x0 = 36;
        block.y0 = 100;
        for (int lane = 0; lane < kPacketWidth; ++lane) {
            block.valid[lane] = -1;
            block.pattern[lane] = pixel_pattern(7, static_cast<uint32_t>(block.x0 + lane % 4),
                                                static_cast<uint32_t>(block.y0 + lane / 4));
        }
        std::vector<uint32_t> indices;
        for (uint32_t s = 0; s < std::min(n, 64u); ++s) indices.push_back(s);
        if (n == huge)
            for (uint32_t s : {8388607u, 8388608u, 8388609u, 12582911u, 12582912u, huge - 4097, huge - 4096, huge - 1})
                indices.push_back(s);
        for (uint32_t s : indices) {
            RayPacket rays;
            alignas(64) float offset2[kPacketWidth];
            camera_packet(basis, setup, block, s, rays, offset2);
            for (int lane = 0; lane < kPacketWidth; ++lane) {
                const Imath::V2f u = cmj_sample(s, n, block.pattern[lane]);
                ASSERT_TRUE(u.x >= 0 && u.x < 1 && u.y >= 0 && u.y < 1) << "n " << n << " s " << s;
                const float ox = filter.offset_f(u.x), oy = filter.offset_f(u.y);
                ASSERT_EQ(offset2[lane], ox * ox + oy * oy) << "n " << n << " s " << s << " lane " << lane;
                const float fx = (static_cast<float>(block.x0 + lane % 4) + 0.5f) + ox;
                const float fy = (static_cast<float>(block.y0 + lane / 4) + 0.5f) + oy;
                const float* dir[3] = {rays.dir_x, rays.dir_y, rays.dir_z};
                for (int c = 0; c < 3; ++c)
                    ASSERT_EQ(dir[c][lane], (basis.base[c] + fx * basis.dx[c]) + fy * basis.dy[c])
                        << "n " << n << " s " << s << " lane " << lane << " axis " << c;
                EXPECT_EQ(rays.id[lane], static_cast<uint32_t>(lane));
                EXPECT_EQ(rays.inst[lane], kNoHit);
            }
        }
    }
}

// block_patterns computes across lanes what pixel_pattern gives each pixel.
TEST(Sampling, BlockPatternsAreEachPixelsPattern) {
    for (uint32_t frame : {0u, 1u, 7u, 123456u}) {
        PixelBlock block;
        block.x0 = 1276;
        block.y0 = 716;
        for (int lane = 0; lane < kPacketWidth; ++lane) block.valid[lane] = lane % 4 < 3 ? -1 : 0;
        block_patterns(frame, block);
        for (int lane = 0; lane < kPacketWidth; ++lane)
            EXPECT_EQ(block.pattern[lane],
                      lane % 4 < 3 ? pixel_pattern(frame, static_cast<uint32_t>(block.x0 + lane % 4),
                                                   static_cast<uint32_t>(block.y0 + lane / 4))
                                   : 0u)
                << "frame " << frame << " lane " << lane;
    }
}

// The float table the renderer inverts the filter from stays within 1e-3
// pixel of the exact inverse.
TEST(Sampling, TheFilterTableIsCloseToTheExactInverse) {
    const PixelFilter f;
    double worst = 0;
    for (int i = 0; i < 100000; ++i) {
        const double u = (i + 0.5) / 100000;
        worst = std::max(worst, std::abs(f.offset_f(static_cast<float>(u)) - f.offset({u, u}).x));
    }
    EXPECT_LT(worst, 1e-3);
}

TEST(Sampling, PatternsDependOnFrameAndPixelOnly) {
    EXPECT_EQ(pixel_pattern(1, 10, 20), pixel_pattern(1, 10, 20));
    EXPECT_NE(pixel_pattern(1, 10, 20), pixel_pattern(2, 10, 20));
    EXPECT_NE(pixel_pattern(1, 10, 20), pixel_pattern(1, 11, 20));
    EXPECT_NE(pixel_pattern(1, 10, 20), pixel_pattern(1, 20, 10));
}

TEST(Sampling, FilterOffsetsAreSymmetricMonotoneAndBounded) {
    const PixelFilter f;
    EXPECT_NEAR(f.offset({0.5, 0.5}).x, 0, 1e-9);
    double last = -2;
    for (int i = 0; i < 1000; ++i) {
        const double u = (i + 0.5) / 1000;
        const double x = f.offset({u, u}).x;
        EXPECT_GE(x, -PixelFilter::kRadius);
        EXPECT_LE(x, PixelFilter::kRadius);
        EXPECT_GT(x, last);
        EXPECT_NEAR(x, -f.offset({1 - u, 1 - u}).x, 1e-9);
        last = x;
    }
    // A Gaussian of sigma 0.5: the middle half of the samples lies within
    // 0.674 sigma = 0.337 px (a little less, as the truncation trims the tails).
    EXPECT_NEAR(f.offset({0.75, 0.75}).x, 0.3372, 0.01);
}

TEST(Camera, LookAtLooksDownMinusZWithYUp) {
    const Imath::M44d m = look_at({0, 0, 10}, {0, 0, 0});
    RenderCamera cam;
    cam.camera_to_world = m;
    cam.width = 100;
    cam.height = 100;
    const Imath::V3d d = cam.direction(50, 50);
    EXPECT_NEAR((d - Imath::V3d(0, 0, -1)).length(), 0, 1e-12);
    EXPECT_GT(cam.direction(50, 0).y, 0) << "the top row looks up";
    EXPECT_GT(cam.direction(100, 50).x, 0) << "the right column looks right";
}

TEST(Camera, FieldOfViewIsVertical) {
    RenderCamera cam;
    cam.fov = 60 * M_PI / 180;
    cam.width = 200;
    cam.height = 100;
    const Imath::V3d top = cam.direction(100, 0);
    EXPECT_NEAR(std::atan2(top.y, -top.z), 30 * M_PI / 180, 1e-12);
    const Imath::V3d right = cam.direction(200, 50);
    EXPECT_NEAR(right.x / -right.z, 2 * std::tan(30 * M_PI / 180), 1e-12);  // aspect 2
}

TEST(Camera, WorldToNdcMapsEachPixelRayBackToItsPixel) {
    RenderCamera cam;
    cam.camera_to_world = look_at({120, 80, 200}, {0, 30, 0});
    cam.fov = 35 * M_PI / 180;
    cam.width = 320;
    cam.height = 180;
    const Imath::M44d ndc = cam.world_to_ndc(), w2c = cam.world_to_camera_exr();
    for (const Imath::V2d& px : {Imath::V2d(0.5, 0.5), Imath::V2d(160, 90), Imath::V2d(300.25, 17.75)}) {
        const Imath::V3d p = cam.origin() + cam.direction(px.x, px.y) * 250.0;
        Imath::V3d q;
        ndc.multVecMatrix(p, q);  // with the homogeneous divide
        EXPECT_NEAR(q.x * cam.width, px.x, 1e-9);
        EXPECT_NEAR(q.y * cam.height, px.y, 1e-9);
        Imath::V3d c;
        w2c.multVecMatrix(p, c);
        EXPECT_GT(c.z, 0) << "OpenEXR camera space looks down +z";
    }
}

TEST(Camera, AutomaticFramingSeesEveryCorner) {
    const Imath::Box3d box({-500, -2, -500}, {500, 200, 500});
    const RenderCamera cam = frame_bounds(box, 640, 360, 40 * M_PI / 180);
    const Imath::M44d ndc = cam.world_to_ndc();
    const Imath::V3d eye = cam.origin();
    EXPECT_GT(eye.x, box.max.x);  // front right, above
    EXPECT_GT(eye.y, box.max.y);
    EXPECT_GT(eye.z, box.max.z);
    double widest = 0;
    for (int k = 0; k < 8; ++k) {
        const Imath::V3d c(k & 1 ? box.max.x : box.min.x, k & 2 ? box.max.y : box.min.y, k & 4 ? box.max.z : box.min.z);
        Imath::V3d q;
        ndc.multVecMatrix(c, q);
        EXPECT_GT(q.x, 0);
        EXPECT_LT(q.x, 1);
        EXPECT_GT(q.y, 0);
        EXPECT_LT(q.y, 1);
        widest = std::max({widest, std::abs(q.x - 0.5), std::abs(q.y - 0.5)});
    }
    EXPECT_NEAR(widest, 0.5 * 0.95, 1e-6) << "tight: the outermost corner sits on the 5% margin";
}

TEST(OutputNames, FrameFields) {
    EXPECT_EQ(expand_frame_pattern("out/shot.####.exr", 7), "out/shot.0007.exr");
    EXPECT_EQ(expand_frame_pattern("out/shot.#.exr", 123), "out/shot.123.exr");
    EXPECT_EQ(expand_frame_pattern("shot.%04d.png", 42), "shot.0042.png");
    EXPECT_EQ(expand_frame_pattern("shot.%d.png", 42), "shot.42.png");
    EXPECT_EQ(expand_frame_pattern("shot.####.exr", -3), "shot.-0003.exr");
    EXPECT_EQ(expand_frame_pattern("still.exr", 9), "still.exr");
    EXPECT_EQ(expand_frame_pattern("100%.exr", 9), "100%.exr");
    EXPECT_TRUE(has_frame_field("a.####.exr"));
    EXPECT_FALSE(has_frame_field("a.exr"));
}

// ---- Faces whose outline crosses itself -----------------------------------
//
// A psurf face should be a simple planar polygon (A.4). One whose outline
// crosses itself is filled where the outline winds around (the nonzero
// rule): its triangles, with corners on its corners and on points of its
// edges, cover exactly that region, each once, facing the face's normal.
// Checked against areas worked out by hand and the winding number computed
// here, at points well inside each triangle.

namespace {

// The winding number of the closed outline `poly` (its x and y) about `q`.
int winding_about(const std::vector<Imath::V3d>& poly, const Imath::V2d& q) {
    int w = 0;
    for (size_t i = 0; i < poly.size(); ++i) {
        const Imath::V3d& a = poly[i];
        const Imath::V3d& b = poly[(i + 1) % poly.size()];
        const double side = (b.x - a.x) * (q.y - a.y) - (b.y - a.y) * (q.x - a.x);
        if (a.y <= q.y && b.y > q.y && side > 0) ++w;
        if (a.y > q.y && b.y <= q.y && side < 0) --w;
    }
    return w;
}

// A face's triangles with their corners as points.
struct Filled {
    std::vector<std::array<Imath::V3d, 3>> triangles;
    size_t edge_points = 0;
};

Filled fill(const std::vector<Imath::V3d>& poly) {
    std::vector<Triangle> tris;
    std::vector<EdgePoint> points;
    peabody::triangulate_polygon(poly, tris, points);
    Filled out;
    out.edge_points = points.size();
    for (const EdgePoint& e : points) {
        EXPECT_LT(e.from, poly.size());
        EXPECT_EQ(e.to, (e.from + 1) % poly.size()) << "an edge point lies on an edge: between neighbours";
        EXPECT_GT(e.s, 0);
        EXPECT_LT(e.s, 1);
    }
    for (const Triangle& t : tris) {
        std::array<Imath::V3d, 3> corners;
        for (int k = 0; k < 3; ++k) {
            const uint32_t i = t[k];
            EXPECT_LT(i, poly.size() + points.size());
            if (i < poly.size()) {
                corners[k] = poly[i];
            } else {
                const EdgePoint& e = points.at(i - poly.size());
                corners[k] = poly[e.from] + (poly[e.to] - poly[e.from]) * e.s;
            }
        }
        out.triangles.push_back(corners);
    }
    return out;
}

double area_xy(const std::array<Imath::V3d, 3>& t) {
    return 0.5 * ((t[1].x - t[0].x) * (t[2].y - t[0].y) - (t[1].y - t[0].y) * (t[2].x - t[0].x));
}

// Every triangle lies where the outline winds (tested at its centroid and at
// points nine tenths of the way from each corner towards it) and faces the
// way `facing` (+1: +z, -1: -z) says; returns their total area.
double expect_filled_inside(const std::vector<Imath::V3d>& poly, const Filled& f, int facing, const char* what) {
    double area = 0;
    for (const auto& t : f.triangles) {
        const Imath::V3d c = (t[0] + t[1] + t[2]) / 3;
        std::vector<Imath::V2d> inner{{c.x, c.y}};
        for (const Imath::V3d& p : t) {
            const Imath::V3d q = p + (c - p) * 0.9;
            inner.emplace_back(q.x, q.y);
        }
        for (const Imath::V2d& q : inner)
            EXPECT_NE(winding_about(poly, q), 0) << what << ": a triangle reaches outside at (" << q.x << ", " << q.y
                                                 << ")";
        EXPECT_GT(facing * area_xy(t), 0) << what << ": a triangle faces away from the face's normal";
        area += std::abs(area_xy(t));
    }
    return area;
}

std::vector<Imath::V3d> star_polygon(int points, int step, double radius) {
    std::vector<Imath::V3d> out;
    for (int i = 0; i < points; ++i) {
        const double a = M_PI / 2 + 2 * M_PI * i * step / points;
        out.emplace_back(radius * std::cos(a), radius * std::sin(a), 0);
    }
    return out;
}

// The area a star {n/m} of circumradius R encloses (all of it, points and
// middle): the concave 2n-gon of its tips and of the crossings next to them,
// which lie at r = R cos(m pi / n) / cos((m - 1) pi / n) from the centre, is
// n triangles (centre, tip, crossing) on each side of each tip:
// n R r sin(pi / n).
double star_area(int n, int m, double radius) {
    const double inner = radius * std::cos(m * M_PI / n) / std::cos((m - 1) * M_PI / n);
    return n * radius * inner * std::sin(M_PI / n);
}

}  // namespace

TEST(Triangulate, AnEvenBowTieIsNotRendered) {
    // Edges 0-1 and 2-3 cross at the middle: two lobes of equal area turning
    // opposite ways, so the Newell normal is zero and the face is dropped as
    // a degenerate one is.
    const std::vector<Imath::V3d> even{{0, 0, 0}, {2, 2, 0}, {2, 0, 0}, {0, 2, 0}};
    EXPECT_TRUE(fill(even).triangles.empty());
}

TEST(Triangulate, AnUnevenBowTieFillsBothLobes) {
    // (0,0) (4,2) (4,0) (0,1): edges 0-1 (y = x/2) and 2-3 (y = 1 - x/4)
    // cross at X = (4/3, 2/3). The lobes (0,0) X (0,1) and X (4,2) (4,0)
    // enclose 2/3 and 8/3. The larger turns clockwise seen from +z, so the
    // face's normal is -z, and every triangle of both lobes faces -z. No
    // triangle of three of the four corners lies inside: the fill must cut at X.
    const std::vector<Imath::V3d> tie{{0, 0, 0}, {4, 2, 0}, {4, 0, 0}, {0, 1, 0}};
    EXPECT_FALSE(polygon_is_convex(tie, newell_normal(tie)));
    const Filled f = fill(tie);
    EXPECT_GE(f.edge_points, 1u);
    EXPECT_NEAR(expect_filled_inside(tie, f, -1, "uneven bow tie"), 2.0 / 3 + 8.0 / 3, 1e-12);
}

TEST(Triangulate, StarPolygonsAreNotConvex) {
    // A regular star turns the same way at every corner, but its outline
    // crosses itself: a fan from its first corner would cover the outside.
    for (auto [points, step] : {std::pair{5, 2}, std::pair{7, 2}, std::pair{7, 3}}) {
        const std::vector<Imath::V3d> star = star_polygon(points, step, 1);
        EXPECT_FALSE(polygon_is_convex(star, newell_normal(star))) << points << "/" << step;
    }
}

TEST(Triangulate, StarsDrawnInOneStrokeAreFilledWhole) {
    // A pentagram and the two heptagrams, counter-clockwise seen from +z:
    // the middle winds more than once, and is covered once like the points.
    for (auto [n, m] : {std::pair{5, 2}, std::pair{7, 2}, std::pair{7, 3}}) {
        const std::vector<Imath::V3d> star = star_polygon(n, m, 2);
        const std::string what = "{" + std::to_string(n) + "/" + std::to_string(m) + "}";
        const Filled f = fill(star);
        EXPECT_NEAR(expect_filled_inside(star, f, +1, what.c_str()), star_area(n, m, 2), 1e-9) << what;
    }
    // The formula against the concave ten-corner star of
    // ConcaveStarKeepsAreaAndOrientation: outer radius 2, inner 0.8 is not a
    // pentagram's, but with r from the formula it must match 5 R r sin 36.
    const double r = 2 * std::cos(2 * M_PI / 5) / std::cos(M_PI / 5);
    EXPECT_NEAR(star_area(5, 2, 2), 5 * 2 * r * std::sin(M_PI / 5), 1e-12);
}

TEST(Triangulate, AQuadWithASlitIsNotCrossing) {
    // A square with a slit to a square hole, the slit walked there and back
    // (nodes repeated): edges touch along the slit but do not cross, so the
    // face is ear-clipped into triangles of its own corners, hole left open.
    const std::vector<Imath::V3d> keyhole{{0, 0, 0}, {4, 0, 0}, {4, 4, 0}, {0, 4, 0}, {0, 0, 0},
                                          {1, 1, 0}, {1, 3, 0}, {3, 3, 0}, {3, 1, 0}, {1, 1, 0}};
    std::vector<Triangle> tris;
    triangulate_polygon(keyhole, tris);
    double area = 0;
    for (const Triangle& t : tris) {
        area += triangle_area(keyhole, t);
        EXPECT_FALSE(point_in_triangle_xy({2, 2}, keyhole, t)) << "the hole stays open";
    }
    EXPECT_NEAR(area, 16.0 - 4.0, 1e-12);
}

TEST(Triangulate, AFaceCrossingItselfTooOftenIsNotDrawn) {
    // {255/127} crosses itself 255 * 126 times, far over kMaxOutlineCrossings;
    // {17/8} 17 * 7 = 119 times, under it, and is filled.
    EXPECT_TRUE(fill(star_polygon(255, 127, 1)).triangles.empty());
    const std::vector<Imath::V3d> star = star_polygon(17, 8, 1);
    EXPECT_NEAR(expect_filled_inside(star, fill(star), +1, "{17/8}"), star_area(17, 8, 1), 1e-9);
}

TEST(RenderMesh, AFaceCrossingItselfGetsVerticesOnItsEdges) {
    // The uneven bow tie, node-coloured: it is cut at X = (4/3, 2/3), a third
    // of the way along edge 1-2 (red to green: (2/3, 1/3, 0)) and two thirds
    // along edge 3-4 (blue to white: (2/3, 2/3, 1)). X is one vertex after
    // the four nodes, whose colour is the mean of the two, (2/3, 1/2, 1/2),
    // so the lobes meet there alike; other cuts lie on one edge each.
    Psurf p = one_quad({{0, 0, 0}, {4, 2, 0}, {4, 0, 0}, {0, 1, 0}});
    p.node_colors = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 1, 1}};
    const RenderMesh m = build_render_mesh(p);
    ASSERT_GT(m.triangle_count(), 0u);
    const size_t vertices = (m.positions.size() - 1) / 3;
    ASSERT_GT(vertices, 4u);
    ASSERT_EQ(m.node_color.size(), vertices);
    size_t at_x = 0;
    for (size_t v = 4; v < vertices; ++v) {
        const Imath::V3d at(m.positions[3 * v], m.positions[3 * v + 1], m.positions[3 * v + 2]);
        if ((at - Imath::V3d(4.0 / 3, 2.0 / 3, 0)).length() > 1e-6) continue;
        ++at_x;
        const Imath::V3f c = m.node_color[v];
        EXPECT_NEAR(c.x, 2.0 / 3, 1e-6);
        EXPECT_NEAR(c.y, 0.5, 1e-6);
        EXPECT_NEAR(c.z, 0.5, 1e-6);
    }
    EXPECT_EQ(at_x, 1u) << "the crossing is one vertex of the mesh";
    for (uint32_t i : m.indices) EXPECT_LT(i, vertices);
    for (const Imath::V3f& n : m.triangle_normal) EXPECT_NEAR(n.z, -1, 1e-6);
}

TEST(Triangulate, ANonPlanarFaceIsSplitIntoItsOwnCorners) {
    // An L-shaped hexagon (concave, so ear-clipped) with one corner lifted
    // out of the plane: split in its best-fit plane into n - 2 triangles of
    // its own corners, none outside the L seen from above, all facing +z.
    std::vector<Imath::V3d> l{{0, 0, 0}, {2, 0, 0}, {2, 1, 0.3}, {1, 1, 0}, {1, 2, 0}, {0, 2, 0}};
    const Filled f = fill(l);
    ASSERT_EQ(f.triangles.size(), 4u);
    EXPECT_EQ(f.edge_points, 0u);
    EXPECT_NEAR(expect_filled_inside(l, f, +1, "lifted L"), 3.0, 1e-12) << "the L's area seen from above";
}

namespace {

// The mapping of /proc/self/smaps that holds `address`: its lines up to the
// next mapping's header, or empty.
std::string smaps_entry_of(const void* address) {
    std::ifstream smaps("/proc/self/smaps");
    const auto at = reinterpret_cast<uintptr_t>(address);
    std::string line, entry;
    bool inside = false;
    while (std::getline(smaps, line)) {
        uintptr_t begin = 0, end = 0;
        char dash = 0;
        // A mapping's header starts "begin-end perms ...", in hexadecimal.
        if (std::sscanf(line.c_str(), "%lx%c%lx", &begin, &dash, &end) == 3 && dash == '-' &&
            line.find(':') > line.find(' ')) {
            if (inside) return entry;
            inside = begin <= at && at < end;
        }
        if (inside) entry += line + "\n";
    }
    return entry;
}

}  // namespace

TEST(HugePages, ReservedStorageIsAdvisedForHugePages) {
    std::ifstream thp("/sys/kernel/mm/transparent_hugepage/enabled");
    std::string setting;
    std::getline(thp, setting);
    if (setting.empty() || setting.find("[never]") != std::string::npos)
        GTEST_SKIP() << "this kernel offers no transparent huge pages (" << setting << ")";
    std::vector<float> v;
    reserve_huge(v, size_t{16} << 20);  // 64 MB
    ASSERT_GE(v.capacity(), size_t{16} << 20);
    // The middle of the storage lies in whole 2 MB pages, advised: the
    // kernel marks such a mapping "hg" (huge pages asked for).
    const std::string entry = smaps_entry_of(v.data() + (size_t{8} << 20));
    ASSERT_FALSE(entry.empty());
    const size_t flags = entry.find("VmFlags:");
    ASSERT_NE(flags, std::string::npos) << entry;
    EXPECT_NE(entry.find(" hg", flags), std::string::npos) << entry;
}

TEST(HugePages, SmallStorageIsLeftAlone) {
    // Less than a whole aligned 2 MB page: nothing to advise, and the
    // allocator's neighbouring memory is not touched.
    std::vector<float> v;
    reserve_huge(v, 1000);
    const std::string entry = smaps_entry_of(v.data());
    ASSERT_FALSE(entry.empty());
    EXPECT_EQ(entry.find(" hg", entry.find("VmFlags:")), std::string::npos) << entry;
    advise_huge_pages(nullptr, 0);  // nothing at all: no effect, no error
}
