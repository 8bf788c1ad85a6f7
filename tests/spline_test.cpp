// Path splines (A.3.3, docs/motion.md): through every key at its time, C1,
// clamped outside, linear data reproduced exactly, orientations slerped.
#include <gtest/gtest.h>

#include <cmath>

#include "core/spline.h"
#include "support/test_support.h"

using namespace peabody;
using peabody::test::matrix_near;

namespace {

constexpr double kDeg = M_PI / 180;

std::vector<double> flat(const Transform& m) {
    std::vector<double> v;
    for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c) v.push_back(m[r][c]);
    return v;
}

std::vector<SplineKey> curvy_keys() {
    return {{0.0, xyz(0, 0, 0) * translate(0, 62, 0)},
            {0.2, xyz(0, 30 * kDeg, 0) * translate(50, 62, 10)},
            {0.7, xyz(10 * kDeg, 80 * kDeg, 0) * translate(80, 62, 90)},
            {1.0, xyz(0, 120 * kDeg, 5 * kDeg) * translate(20, 62, 140)}};
}

}  // namespace

TEST(Spline, PassesThroughEveryKeyAtItsTime) {
    const auto keys = curvy_keys();
    const PathSpline s(keys);
    for (const SplineKey& k : keys) EXPECT_TRUE(matrix_near(s.transform(k.t), flat(k.transform), 1e-9)) << "t = " << k.t;
}

TEST(Spline, VelocityIsContinuousAtTheKeys) {
    const PathSpline s(curvy_keys());
    for (double t : {0.2, 0.7}) {
        const double h = 1e-6;
        const Imath::V3d left = (s.position(t) - s.position(t - h)) / h;
        const Imath::V3d right = (s.position(t + h) - s.position(t)) / h;
        EXPECT_NEAR((left - right).length(), 0, 1e-3 * left.length()) << "t = " << t;
    }
}

TEST(Spline, TimesOutsideClampToTheEnds) {
    const auto keys = curvy_keys();
    const PathSpline s(keys);
    EXPECT_TRUE(matrix_near(s.transform(-1), flat(keys.front().transform), 1e-9));
    EXPECT_TRUE(matrix_near(s.transform(2), flat(keys.back().transform), 1e-9));
}

TEST(Spline, LinearDataIsReproducedAtAnyTimes) {
    // Points on a line at uneven times, moving at 100 cm per unit time.
    const PathSpline s({{0.0, translate(0, 0, 0)}, {0.1, translate(10, 0, 0)}, {0.6, translate(60, 0, 0)},
                        {1.0, translate(100, 0, 0)}});
    for (double t = 0; t <= 1; t += 0.05) EXPECT_NEAR(s.position(t).x, 100 * t, 1e-9) << t;
}

TEST(Spline, OrientationSlerpsBetweenKeys) {
    const PathSpline s({{0.0, translate(0, 0, 0)}, {1.0, rotate_y(90 * kDeg) * translate(0, 0, 0)}});
    EXPECT_TRUE(matrix_near(s.transform(0.5), flat(rotate_y(45 * kDeg)), 1e-9));
    EXPECT_TRUE(matrix_near(s.transform(0.25), flat(rotate_y(22.5 * kDeg)), 1e-9));
}

TEST(Spline, SamplesSpanTheKeys) {
    const auto keys = curvy_keys();
    const PathSpline s(keys);
    const std::vector<Transform> samples = s.samples(31);
    ASSERT_EQ(samples.size(), 31u);
    EXPECT_TRUE(matrix_near(samples.front(), flat(keys.front().transform), 1e-9));
    EXPECT_TRUE(matrix_near(samples.back(), flat(keys.back().transform), 1e-9));
}
