// Velocity control (A.3.11): how a motion moves through its duration.
//
// Each control is a time warp s(u) of the motion's normalised time
// u = (t - starttime) / duration, clamped to [0, 1], with s(0) = 0, s(1) = 1
// and s monotone (docs/motion.md):
//
//   constant           s = u                  speed 1 throughout
//   accelerate         s = u^2                starts at zero speed
//   decelerate         s = 1 - (1 - u)^2      ends at zero speed
//   ease in/ease out   s = 3u^2 - 2u^3        zero speed at both ends (smoothstep)
//
// Each is the simplest polynomial with those end speeds; accelerate and
// decelerate mirror each other, s_dec(u) = 1 - s_acc(1 - u).
#pragma once

#include <optional>
#include <string_view>

namespace peabody {

enum class VelocityControl { Constant, Accelerate, Decelerate, EaseInEaseOut };

// The control named as A.3.11 writes it ("ease in/ease out"); none for any other name.
std::optional<VelocityControl> velocity_control_named(std::string_view name);

// s(u) for u in [0, 1]; u outside is clamped.
double time_warp(VelocityControl control, double u);

// The warped progress of a motion at time t (seconds): 0 before it starts,
// 1 after it ends. A motion of zero duration jumps from 0 to 1 at its start.
double motion_progress(VelocityControl control, double starttime, double duration, double t);

}  // namespace peabody
