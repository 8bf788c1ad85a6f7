// Transforms in the peabody convention, checked against the worked numbers of
// docs/conventions.md "Transforms".
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "core/scene.h"
#include "core/transform.h"
#include "support/test_support.h"

using namespace peabody;
using peabody::test::matrix_near;

namespace {
constexpr double kDeg = kPi / 180.0;
}

TEST(Transform, XyzMatchesNotes) {
    // docs/conventions.md "Transforms": xyz(10deg,20deg,30deg).
    EXPECT_TRUE(matrix_near(xyz(10 * kDeg, 20 * kDeg, 30 * kDeg),
                            {0.813798, 0.543838, -0.204874, 0,  //
                             -0.469846, 0.823173, 0.318796, 0,  //
                             0.342020, -0.163176, 0.925417, 0,  //
                             0, 0, 0, 1}));
}

TEST(Transform, RotationRowsAsNotesWriteThem) {
    // Rx(a) = [1 0 0; 0 cos sin; 0 -sin cos] etc., at 90 degrees.
    EXPECT_TRUE(matrix_near(rotate_x(90 * kDeg), {1, 0, 0, 0, 0, 0, 1, 0, 0, -1, 0, 0, 0, 0, 0, 1}));
    EXPECT_TRUE(matrix_near(rotate_y(90 * kDeg), {0, 0, -1, 0, 0, 1, 0, 0, 1, 0, 0, 0, 0, 0, 0, 1}));
    EXPECT_TRUE(matrix_near(rotate_z(90 * kDeg), {0, 1, 0, 0, -1, 0, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1}));
}

TEST(Transform, ProductOrderOfA231) {
    // xyz(90deg,0,0) * trans(0,100cm,0) maps (0,0,10) to (0,90,0);
    // trans(0,100cm,0) * xyz(90deg,0,0) maps it to (0,-10,100).
    Imath::V3d p(0, 0, 10);
    Imath::V3d a = transform_point(xyz(90 * kDeg, 0, 0) * translate(0, 100, 0), p);
    Imath::V3d b = transform_point(translate(0, 100, 0) * xyz(90 * kDeg, 0, 0), p);
    EXPECT_NEAR(a.x, 0, 1e-9);
    EXPECT_NEAR(a.y, 90, 1e-9);
    EXPECT_NEAR(a.z, 0, 1e-9);
    EXPECT_NEAR(b.x, 0, 1e-9);
    EXPECT_NEAR(b.y, -10, 1e-9);
    EXPECT_NEAR(b.z, 100, 1e-9);
}

TEST(Transform, TranslationInBottomRow) {
    EXPECT_TRUE(matrix_near(translate(1, 2, 3), {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 1, 2, 3, 1}));
}

TEST(Transform, JointTypePairsAnglesWithPrimitivesInOrder) {
    // R(0,0,1) * R(0,1,0) * R(1,0,0) with (90deg,45deg,30deg) is
    // Rz(90) Ry(45) Rx(30) = xyz(30deg,45deg,90deg) (docs/conventions.md "Joints").
    std::vector<JointPrimitive> type{{false, 2, 1}, {false, 1, 1}, {false, 0, 1}};
    Transform j = joint_transform(type, {90 * kDeg, 45 * kDeg, 30 * kDeg});
    std::vector<double> expected{0, 0.866025, 0.5, 0,                //
                                 -0.707107, -0.353553, 0.612372, 0,  //
                                 0.707107, -0.353553, 0.612372, 0,   //
                                 0, 0, 0, 1};
    EXPECT_TRUE(matrix_near(j, expected));
    EXPECT_TRUE(matrix_near(xyz(30 * kDeg, 45 * kDeg, 90 * kDeg), expected));
}

TEST(Transform, NegativeAxisRotatesTheOtherWay) {
    std::vector<JointPrimitive> type{{false, 0, -1}};
    EXPECT_TRUE(matrix_near(joint_transform(type, {90 * kDeg}), {1, 0, 0, 0, 0, 0, -1, 0, 0, 1, 0, 0, 0, 0, 0, 1}));
}

TEST(Transform, TranslationPrimitive) {
    std::vector<JointPrimitive> type{{true, 1, -1}, {false, 2, 1}};
    // T(0,-1,0) by 5cm then R(0,0,1) by 90deg: trans(0,-5,0) * Rz(90).
    EXPECT_TRUE(matrix_near(joint_transform(type, {5, 90 * kDeg}), {0, 1, 0, 0, -1, 0, 0, 0, 0, 0, 1, 0, 5, 0, 0, 1}));
}

TEST(Transform, PowersAndInverse) {
    Transform t;
    ASSERT_TRUE(transform_power(translate(1, 2, 3), -1, &t));
    EXPECT_TRUE(matrix_near(t, {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, -1, -2, -3, 1}));
    ASSERT_TRUE(transform_power(rotate_z(30 * kDeg), 3, &t));
    EXPECT_TRUE(matrix_near(t, {0, 1, 0, 0, -1, 0, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1}));
    ASSERT_TRUE(transform_power(rotate_z(30 * kDeg), 0, &t));
    EXPECT_TRUE(matrix_near(t, {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1}));
    Transform singular(0.0);
    EXPECT_FALSE(transform_power(singular, -1, &t));
}

// ---- xyz(a,b,c) * trans(x,y,z) read back from a matrix (peabody posture) ----

namespace {
// The angle in (-180, 180] equal to `deg` modulo 360.
double wrap_deg(double deg) {
    double w = std::fmod(deg, 360.0);
    if (w <= -180) w += 360;
    if (w > 180) w -= 360;
    return w;
}
}  // namespace

TEST(Decompose, NotesExample) {
    const XyzTrans d = decompose_xyz_trans(xyz(10 * kDeg, 20 * kDeg, 30 * kDeg) * translate(1, -2, 3.5));
    EXPECT_NEAR(d.a / kDeg, 10, 1e-12);
    EXPECT_NEAR(d.b / kDeg, 20, 1e-12);
    EXPECT_NEAR(d.c / kDeg, 30, 1e-12);
    // The translation is the bottom row, exactly.
    EXPECT_EQ(d.translation, Imath::V3d(1, -2, 3.5));
}

TEST(Decompose, RandomAnglesComeBack) {
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> full(-179.9, 179.9), half(-89.9, 89.9);
    for (int i = 0; i < 2000; ++i) {
        const double a = full(rng), b = half(rng), c = full(rng);
        const Transform m = xyz(a * kDeg, b * kDeg, c * kDeg) * translate(full(rng), full(rng), full(rng));
        const XyzTrans d = decompose_xyz_trans(m);
        // Away from gimbal lock the angles are unique in these ranges.
        EXPECT_NEAR(d.a / kDeg, a, 1e-9) << i;
        EXPECT_NEAR(d.b / kDeg, b, 1e-9) << i;
        EXPECT_NEAR(d.c / kDeg, c, 1e-9) << i;
        EXPECT_LE(rigid_error(m, d), 1e-13) << i;
    }
}

// At b = +-90deg only a + c (b = 90) or a - c (b = -90) is fixed: c is 0 and
// a carries the whole turn.
TEST(Decompose, GimbalLock) {
    std::mt19937_64 rng(11);
    std::uniform_real_distribution<double> full(-179.9, 179.9);
    for (double b : {90.0, -90.0})
        for (int i = 0; i < 500; ++i) {
            const double a = full(rng), c = full(rng);
            const Transform m = xyz(a * kDeg, b * kDeg, c * kDeg);
            const XyzTrans d = decompose_xyz_trans(m);
            EXPECT_EQ(d.c, 0.0) << a << " " << c;
            EXPECT_EQ(d.b, b * kDeg) << a << " " << c;  // exactly: sin(b) is exactly +-1
            EXPECT_NEAR(wrap_deg(d.a / kDeg - (b > 0 ? a + c : a - c)), 0, 1e-9) << a << " " << c;
            EXPECT_LE(rigid_error(m, d), 1e-13) << a << " " << c;
        }
    // Close to the lock (cos b of 1e-9 to 1e-15) the matrix still comes back:
    // a and c are taken together, not each from its own small entries.
    for (double off : {1e-7, 1e-10, 1e-13}) {
        const Transform m = xyz(25 * kDeg, 90 * kDeg - off, -40 * kDeg);
        EXPECT_LE(rigid_error(m, decompose_xyz_trans(m)), 1e-13) << off;
    }
}

TEST(Decompose, SignedZerosAndHalfTurns) {
    const XyzTrans zero = decompose_xyz_trans(Transform());
    EXPECT_FALSE(std::signbit(zero.a) || std::signbit(zero.b) || std::signbit(zero.c));
    const XyzTrans half = decompose_xyz_trans(xyz(180 * kDeg, 0, 0));
    EXPECT_NEAR(half.a, kPi, 1e-15);
    EXPECT_LE(rigid_error(xyz(180 * kDeg, 0, 0), half), 1e-15);
}

TEST(Decompose, ScaleIsNotRigid) {
    Transform scaled = xyz(10 * kDeg, 0, 0);
    scaled.scale(Imath::V3d(2, 2, 2));
    EXPECT_GT(rigid_error(scaled, decompose_xyz_trans(scaled)), 0.5);
}
