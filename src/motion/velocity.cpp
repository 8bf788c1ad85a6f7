#include "motion/velocity.h"

#include <algorithm>

namespace peabody {

std::optional<VelocityControl> velocity_control_named(std::string_view name) {
    if (name == "constant") return VelocityControl::Constant;
    if (name == "accelerate") return VelocityControl::Accelerate;
    if (name == "decelerate") return VelocityControl::Decelerate;
    if (name == "ease in/ease out") return VelocityControl::EaseInEaseOut;
    return std::nullopt;
}

double time_warp(VelocityControl control, double u) {
    u = std::clamp(u, 0.0, 1.0);
    switch (control) {
        case VelocityControl::Constant: return u;
        case VelocityControl::Accelerate: return u * u;
        case VelocityControl::Decelerate: return 1 - (1 - u) * (1 - u);
        case VelocityControl::EaseInEaseOut: return u * u * (3 - 2 * u);
    }
    return u;
}

double motion_progress(VelocityControl control, double starttime, double duration, double t) {
    if (t < starttime) return 0;
    if (duration <= 0 || t >= starttime + duration) return 1;
    return time_warp(control, (t - starttime) / duration);
}

}  // namespace peabody
