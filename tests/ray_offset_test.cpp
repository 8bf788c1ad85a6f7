// The shadow ray's offset rule (src/render/ray_offset.h) against values
// worked out by hand. u = 2^-24 throughout; the renders that show the rule
// at work are tests/shading_test.cpp's ShadowOrigin tests.
#include "render/ray_offset.h"

#include <Imath/ImathMatrix.h>
#include <gtest/gtest.h>

#include <cmath>

using namespace peabody;

namespace {

constexpr double u = 1.0 / 16777216;

// The right triangle (0,0,0) (2000,0,0) (0,0,2000): half of a square floor
// 20 m across, S = 2000, a2 = 2000 * 2000.
ShadowRayOffsetInput<double> floor_half(double world_point, double local_point) {
    ShadowRayOffsetInput<double> in;
    in.world_point = world_point;
    in.local_point = local_point;
    in.triangle_extent = 2000;
    in.triangle_area2 = 4e6;
    return in;
}

}  // namespace

TEST(ShadowRayOffset, ALargeTriangleAtTheOriginNeedsItsOwnSize) {
    // Nothing from the point (0 in both frames); A = S = 2000:
    // u (7 * 2000 + 24 * 2000 * 2000 * 4000 / 4e6) = u (14000 + 96000)
    // = 110000 u = 0.00655651092529296875 cm, exactly.
    EXPECT_EQ(shadow_ray_offset(floor_half(0, 0)), 0.00655651092529296875);
    EXPECT_EQ(shadow_ray_offset(floor_half(0, 0)), 110000 * u);
    // Half the size, half the offset: the rule is linear in the scene's size.
    ShadowRayOffsetInput<double> small = floor_half(0, 0);
    small.triangle_extent = 1000;
    small.triangle_area2 = 1e6;
    EXPECT_EQ(shadow_ray_offset(small), 55000 * u);
}

TEST(ShadowRayOffset, FiveMetresOutThePointAddsItsFewUlps) {
    // The same triangle hit 5 m from the origin in both frames:
    // 1. u (27 * 500 + 70 * 500) = 48500 u = 0.0028908252716064453;
    // 2. A = 2000 + 2 * 48500 u = 2000.0057816505432,
    //    u A (7 + 24 * 2000 * (2000 + A) / 4e6) = 0.0065565381497618;
    // together 0.0094473634213682 cm, 0.09 mm: a board 0.5 mm above the
    // floor still shadows it.
    const double got = shadow_ray_offset(floor_half(500, 500));
    EXPECT_NEAR(got, 0.0094473634213682, 1e-16);
    EXPECT_LT(got, 0.05);
}

TEST(ShadowRayOffset, AUniformScaleLeavesTheWorldOffsetAlone) {
    // The floor half as a triangle of half the size in a frame scaled by 2:
    // S = 1000, a2 = 1e6 locally, s = 2, s' = 1/2, k = 1. Locally
    // u (7000 + 24 * 1000 * 1000 * 2000 / 1e6) = 55000 u, twice in the world:
    // the 110000 u of the unscaled floor.
    ShadowRayOffsetInput<double> in;
    in.triangle_extent = 1000;
    in.triangle_area2 = 1e6;
    in.stretch = 2;
    in.inverse_stretch = 0.5;
    EXPECT_EQ(shadow_ray_offset(in), 110000 * u);
}

TEST(ShadowRayOffset, AStretchingTransformCountsItsCondition) {
    // s = 2, s' = 1, so k = 2, on a point of extent 100 in the world and 50
    // locally, on a triangle too small to matter (S = a2 = 0 here):
    // u (27 * 2 * 100 + 70 * 2^4 * 2 * 50) = u (5400 + 112000) = 117400 u.
    ShadowRayOffsetInput<double> in;
    in.world_point = 100;
    in.local_point = 50;
    in.stretch = 2;
    in.inverse_stretch = 1;
    EXPECT_EQ(shadow_ray_offset(in), 117400 * u);
}

TEST(ShadowRayOffset, ASliverNeedsMoreThanItsSize) {
    // (0,0,0) (100,0,0) (50,1,0): S = 100, a2 = 100 (S^2 / a2 = 100),
    // at the origin: u (700 + 24 * 100 * 100 * 200 / 100) = 480700 u
    // = 0.028651952743530273 cm, against 5500 u for a right triangle of
    // legs 100.
    ShadowRayOffsetInput<double> in;
    in.triangle_extent = 100;
    in.triangle_area2 = 100;
    EXPECT_EQ(shadow_ray_offset(in), 480700 * u);
    in.triangle_area2 = 100 * 100;
    EXPECT_EQ(shadow_ray_offset(in), 5500 * u);
}

TEST(ShadowRayOffset, AHitPointsOwnErrorAdds) {
    // point_error adds to the offset, and to A through 1.: A = 2000.002,
    // u A (7 + 24 * 2000 * (2000 + A) / 4e6) = 110000.158 u; with the
    // 1e-3 cm itself 0.0075565203428297 cm.
    ShadowRayOffsetInput<double> in = floor_half(0, 0);
    in.point_error = 1e-3;
    EXPECT_NEAR(shadow_ray_offset(in), 0.0075565203428297, 1e-16);
    EXPECT_NEAR(shadow_ray_offset(in) - 1e-3, 110000.158 * u, 1e-6 * u);
}

TEST(ShadowRayOffset, ADegenerateTriangleAddsNothing) {
    // a2 = 0: Embree never reports a hit on it. 10 cm out, the point's own
    // terms are u (27 * 10) = 1.6e-5 cm, below the earlier rule's 1e-4.
    ShadowRayOffsetInput<double> in;
    in.world_point = 10;
    in.triangle_extent = 10;
    EXPECT_EQ(shadow_ray_offset(in), 1e-4);
    in.world_point = 1e3;  // 27000 u = 0.0016 cm, below 0.01 cm
    EXPECT_EQ(shadow_ray_offset(in), 1e-2);
}

TEST(ShadowRayOffset, ATriangleInACoordinatePlaneNeedsOnlyTheEarlierRule) {
    // The floor half at y = 0 in its frame: Embree's test of it is exact in
    // sign, so only the point's terms count, and the earlier rule, 1e-5 of
    // the largest of 1 cm, Pw and Pl, covers them: 1e-5 cm at the origin,
    // 5e-3 cm 5 m out (the point's terms 48500 u = 2.9e-3 cm).
    ShadowRayOffsetInput<double> in = floor_half(0, 0);
    in.in_coordinate_plane = true;
    EXPECT_EQ(shadow_ray_offset(in), 1e-5);
    in.world_point = in.local_point = 500;
    EXPECT_EQ(shadow_ray_offset(in), 5e-3);
    // In a frame stretched by 4 (k = 4 here), the point's terms grow past it:
    // u (27 * 4 * 500 + 70 * 4^4 * 4 * 500) = 35894000 u = 2.139 cm.
    in.stretch = 4;
    EXPECT_EQ(shadow_ray_offset(in), 35894000 * u);
}

TEST(ShadowRayOffset, TheInputFromATrianglesCorners) {
    // The floor half of floor_half() from its corners, hit at (10, 0, 20),
    // in a segment turned 90 degrees about y and moved 300 cm along x.
    const Imath::V3d c0(0, 0, 0), c1(2000, 0, 0), c2(0, 0, 2000), pl(10, 0, 20);
    Imath::M44d m;
    m.setAxisAngle(Imath::V3d(0, 1, 0), M_PI / 2);
    m = m * Imath::M44d().setTranslation(Imath::V3d(300, 0, 0));
    const Imath::V3d pw = pl * m;
    Imath::M33d linear(m[0][0], m[0][1], m[0][2], m[1][0], m[1][1], m[1][2], m[2][0], m[2][1], m[2][2]);
    const ShadowRayOffsetInput<double> in =
        shadow_ray_offset_input<double>(c0, c1, c2, pl, pw, m, linear.inverse().transposed());
    EXPECT_EQ(in.local_point, 20);
    EXPECT_NEAR(in.world_point, 320, 1e-12);  // (320, 0, -10)
    EXPECT_EQ(in.triangle_extent, 2000);
    EXPECT_EQ(in.triangle_area2, 4e6);
    EXPECT_NEAR(in.stretch, 1, 1e-15);
    EXPECT_NEAR(in.inverse_stretch, 1, 1e-15);
    EXPECT_TRUE(in.in_coordinate_plane);
    EXPECT_EQ(in.point_error, 0);
    // Tilted out of y = 0 by one node, it is no longer in a coordinate plane.
    EXPECT_FALSE(
        shadow_ray_offset_input<double>(c0, c1, Imath::V3d(0, 1, 2000), pl, pw, m, linear).in_coordinate_plane);
    // The same in float, as a float path would fill it.
    const ShadowRayOffsetInput<float> f =
        shadow_ray_offset_input<float>(Imath::V3f(c0), Imath::V3f(c1), Imath::V3f(c2), Imath::V3f(pl), Imath::V3f(pw),
                                       Imath::M44f(m), Imath::M33f(linear.inverse().transposed()));
    EXPECT_EQ(f.triangle_extent, 2000.0f);
    EXPECT_EQ(f.triangle_area2, 4e6f);
    EXPECT_TRUE(f.in_coordinate_plane);
    EXPECT_NEAR(shadow_ray_offset(f), shadow_ray_offset(in), 1e-6 * shadow_ray_offset(in));
}

TEST(ShadowRayOffset, FloatGivesTheSameOffset) {
    // The float path's offset differs only by float's rounding of the
    // formula itself: a few u of it.
    ShadowRayOffsetInput<float> f;
    f.world_point = 500;
    f.local_point = 500;
    f.triangle_extent = 2000;
    f.triangle_area2 = 4e6f;
    const double d = shadow_ray_offset(floor_half(500, 500));
    EXPECT_NEAR(shadow_ray_offset(f), d, 8 * u * d);
}

TEST(StretchBound, IsExactForRotationsAndUniformScales) {
    Imath::M44d r;
    r.setEulerAngles(Imath::V3d(0.3, -1.1, 2.5));
    EXPECT_NEAR(stretch_bound<double>(r), 1.0, 1e-15);
    Imath::M44d scaled = r * Imath::M44d().setScale(2.5);
    EXPECT_NEAR(stretch_bound<double>(scaled), 2.5, 1e-14);
    // The translation row takes no part.
    scaled = scaled * Imath::M44d().setTranslation(Imath::V3d(1e6, -3, 7));
    EXPECT_NEAR(stretch_bound<double>(scaled), 2.5, 1e-14);
}

TEST(StretchBound, BoundsTheLargestSingularValue) {
    // diag(2, 3, 0.5): m^T m = diag(4, 9, 0.25), its largest row sum 9: 3.
    const Imath::M33d diagonal(2, 0, 0, 0, 3, 0, 0, 0, 0.5);
    EXPECT_EQ(stretch_bound<double>(diagonal), 3.0);
    // Its inverse, given as the normal matrix (inverse transposed): 2.
    EXPECT_EQ(stretch_bound<double>(diagonal.inverse().transposed()), 2.0);
    // The shear (1 1 0; 0 1 0; 0 0 1): m^T m = (1 1 0; 1 2 0; 0 0 1), row
    // sums 2, 3, 1: sqrt 3 = 1.732, above the largest singular value, the
    // golden ratio 1.618.
    const Imath::M33d shear(1, 1, 0, 0, 1, 0, 0, 0, 1);
    EXPECT_DOUBLE_EQ(stretch_bound<double>(shear), std::sqrt(3.0));
    EXPECT_GT(stretch_bound<double>(shear), (1 + std::sqrt(5.0)) / 2);
    // Float, as a float path would call it.
    EXPECT_EQ(stretch_bound<float>(Imath::M33f(2, 0, 0, 0, 3, 0, 0, 0, 0.5f)), 3.0f);
}
