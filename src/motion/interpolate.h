// Interpolating between two transforms the way a figure or camera moves:
// the rotation by quaternion slerp (the short way round, constant angular
// speed), the translation linearly, any scale linearly (docs/motion.md).
#pragma once

#include "core/transform.h"

namespace peabody {

// a at s = 0 and b at s = 1, exactly.
Transform interpolate_rigid(const Transform& a, const Transform& b, double s);

}  // namespace peabody
