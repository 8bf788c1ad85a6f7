// Velocity control time warps (docs/motion.md) at u = 0, 1/4, 1/2, 3/4, 1,
// against the documented formulas evaluated by hand, and their properties.
#include <gtest/gtest.h>

#include "motion/velocity.h"

using namespace peabody;

namespace {

struct Expected {
    VelocityControl control;
    double at[5];  // u = 0, 0.25, 0.5, 0.75, 1
};

// By hand: u^2; 1 - (1-u)^2; 3u^2 - 2u^3.
const Expected kExpected[] = {
    {VelocityControl::Constant, {0, 0.25, 0.5, 0.75, 1}},
    {VelocityControl::Accelerate, {0, 0.0625, 0.25, 0.5625, 1}},
    {VelocityControl::Decelerate, {0, 0.4375, 0.75, 0.9375, 1}},
    {VelocityControl::EaseInEaseOut, {0, 0.15625, 0.5, 0.84375, 1}},
};

double speed(VelocityControl c, double u) {
    const double h = 1e-6;
    const double a = std::max(0.0, u - h), b = std::min(1.0, u + h);
    return (time_warp(c, b) - time_warp(c, a)) / (b - a);
}

}  // namespace

TEST(Velocity, DocumentedValues) {
    for (const Expected& e : kExpected)
        for (int i = 0; i < 5; ++i)
            EXPECT_DOUBLE_EQ(time_warp(e.control, i * 0.25), e.at[i]) << static_cast<int>(e.control) << " at " << i * 0.25;
}

TEST(Velocity, MonotoneAndClamped) {
    for (const Expected& e : kExpected) {
        double last = 0;
        for (int i = 0; i <= 1000; ++i) {
            const double s = time_warp(e.control, i / 1000.0);
            EXPECT_GE(s, last);
            last = s;
        }
        EXPECT_EQ(time_warp(e.control, -3), 0.0);
        EXPECT_EQ(time_warp(e.control, 7), 1.0);
    }
}

TEST(Velocity, EndSpeeds) {
    EXPECT_NEAR(speed(VelocityControl::Constant, 0), 1, 1e-6);
    EXPECT_NEAR(speed(VelocityControl::Accelerate, 0), 0, 1e-5);
    EXPECT_NEAR(speed(VelocityControl::Accelerate, 1), 2, 1e-5);
    EXPECT_NEAR(speed(VelocityControl::Decelerate, 0), 2, 1e-5);
    EXPECT_NEAR(speed(VelocityControl::Decelerate, 1), 0, 1e-5);
    EXPECT_NEAR(speed(VelocityControl::EaseInEaseOut, 0), 0, 1e-5);
    EXPECT_NEAR(speed(VelocityControl::EaseInEaseOut, 1), 0, 1e-5);
    EXPECT_NEAR(speed(VelocityControl::EaseInEaseOut, 0.5), 1.5, 1e-5);
}

TEST(Velocity, NamesAsTheReferenceWritesThem) {
    EXPECT_EQ(velocity_control_named("constant"), VelocityControl::Constant);
    EXPECT_EQ(velocity_control_named("accelerate"), VelocityControl::Accelerate);
    EXPECT_EQ(velocity_control_named("decelerate"), VelocityControl::Decelerate);
    EXPECT_EQ(velocity_control_named("ease in/ease out"), VelocityControl::EaseInEaseOut);
    EXPECT_FALSE(velocity_control_named("ease"));
}

TEST(Velocity, MotionProgressOverTime) {
    // A motion from 2 s to 6 s: u = (t - 2) / 4.
    EXPECT_EQ(motion_progress(VelocityControl::Accelerate, 2, 4, 1), 0.0);
    EXPECT_EQ(motion_progress(VelocityControl::Accelerate, 2, 4, 2), 0.0);
    EXPECT_DOUBLE_EQ(motion_progress(VelocityControl::Accelerate, 2, 4, 3), 0.0625);
    EXPECT_DOUBLE_EQ(motion_progress(VelocityControl::Accelerate, 2, 4, 4), 0.25);
    EXPECT_EQ(motion_progress(VelocityControl::Accelerate, 2, 4, 6), 1.0);
    EXPECT_EQ(motion_progress(VelocityControl::Accelerate, 2, 4, 60), 1.0);
    // Zero duration: a step at the start time.
    EXPECT_EQ(motion_progress(VelocityControl::Constant, 2, 0, 1.999), 0.0);
    EXPECT_EQ(motion_progress(VelocityControl::Constant, 2, 0, 2), 1.0);
}
