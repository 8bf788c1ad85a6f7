// The "spline" of a path (A.3.3): a curve through the path's pnt sites at
// their time values, for the point site to move along (docs/motion.md).
//
// Position: a cubic Hermite spline whose tangent at each key is the
// Catmull-Rom finite difference over the neighbouring keys, divided by their
// time difference (one-sided at the ends), so the curve passes through every
// key at its time and its velocity is continuous: C1, for keys at any times.
// Orientation: each key's rotation as a quaternion, slerped between
// neighbouring keys (shortest way round), so it turns smoothly from one key
// orientation to the next. Times outside the keys' span clamp to the ends.
#pragma once

#include <Imath/ImathQuat.h>
#include <Imath/ImathVec.h>

#include <optional>
#include <vector>

#include "core/scene.h"
#include "core/transform.h"

namespace peabody {

struct SplineKey {
    double t = 0;         // increasing from key to key
    Transform transform;  // rigid: rotation and translation
};

class PathSpline {
public:
    // At least one key, times strictly increasing (the resolver checks paths).
    explicit PathSpline(std::vector<SplineKey> keys);

    Imath::V3d position(double t) const;
    Imath::Quatd orientation(double t) const;
    // The rigid transform at t: orientation, then translation to position.
    Transform transform(double t) const;

    // `n` evenly spaced samples over the keys' span (what inspect shows).
    std::vector<Transform> samples(int n) const;

private:
    size_t segment(double t) const;  // i with keys_[i].t <= t < keys_[i+1].t
    std::vector<SplineKey> keys_;
    std::vector<Imath::V3d> points_, tangents_;  // per key; tangents in cm per unit t
    std::vector<Imath::Quatd> rotations_;
};

// The spline of a segment's path through its pnt sites (locations relative to
// the segment); none if the path's sites did not resolve.
std::optional<PathSpline> path_spline(const Segment& s);

}  // namespace peabody
