#include "core/spline.h"

#include <Imath/ImathMatrixAlgo.h>

#include <algorithm>
#include <stdexcept>

namespace peabody {

namespace {

Imath::Quatd rotation_of(const Transform& m) {
    // The rotation part, in Imath's row-vector convention; the transforms of
    // sites are rigid, so the upper 3x3 is a rotation matrix.
    Imath::Quatd q = Imath::extractQuat(m);
    return q.normalize();
}

}  // namespace

PathSpline::PathSpline(std::vector<SplineKey> keys) : keys_(std::move(keys)) {
    if (keys_.empty()) throw std::invalid_argument("a path spline needs at least one key");
    for (const SplineKey& k : keys_) {
        points_.emplace_back(k.transform[3][0], k.transform[3][1], k.transform[3][2]);
        rotations_.push_back(rotation_of(k.transform));
    }
    // Keep neighbouring quaternions in the same hemisphere, so each slerp
    // takes the short way round.
    for (size_t i = 1; i < rotations_.size(); ++i)
        if ((rotations_[i] ^ rotations_[i - 1]) < 0) rotations_[i] = -rotations_[i];
    const size_t n = keys_.size();
    tangents_.assign(n, Imath::V3d(0, 0, 0));
    for (size_t i = 0; i < n && n > 1; ++i) {
        const size_t a = i == 0 ? 0 : i - 1, b = i + 1 == n ? n - 1 : i + 1;
        tangents_[i] = (points_[b] - points_[a]) / (keys_[b].t - keys_[a].t);
    }
}

size_t PathSpline::segment(double t) const {
    auto it = std::upper_bound(keys_.begin(), keys_.end(), t, [](double v, const SplineKey& k) { return v < k.t; });
    const size_t i = static_cast<size_t>(it - keys_.begin());
    return std::min(i == 0 ? 0 : i - 1, keys_.size() - 2);
}

Imath::V3d PathSpline::position(double t) const {
    if (keys_.size() == 1 || t <= keys_.front().t) return points_.front();
    if (t >= keys_.back().t) return points_.back();
    const size_t i = segment(t);
    const double h = keys_[i + 1].t - keys_[i].t, s = (t - keys_[i].t) / h;
    const double s2 = s * s, s3 = s2 * s;
    // Cubic Hermite basis.
    const double h00 = 2 * s3 - 3 * s2 + 1, h10 = s3 - 2 * s2 + s, h01 = -2 * s3 + 3 * s2, h11 = s3 - s2;
    return points_[i] * h00 + tangents_[i] * (h10 * h) + points_[i + 1] * h01 + tangents_[i + 1] * (h11 * h);
}

Imath::Quatd PathSpline::orientation(double t) const {
    if (keys_.size() == 1 || t <= keys_.front().t) return rotations_.front();
    if (t >= keys_.back().t) return rotations_.back();
    const size_t i = segment(t);
    const double s = (t - keys_[i].t) / (keys_[i + 1].t - keys_[i].t);
    return Imath::slerpShortestArc(rotations_[i], rotations_[i + 1], s);
}

Transform PathSpline::transform(double t) const {
    Transform m = orientation(t).toMatrix44();
    const Imath::V3d p = position(t);
    m[3][0] = p.x;
    m[3][1] = p.y;
    m[3][2] = p.z;
    return m;
}

std::vector<Transform> PathSpline::samples(int n) const {
    std::vector<Transform> out;
    const double t0 = keys_.front().t, t1 = keys_.back().t;
    for (int k = 0; k < n; ++k) out.push_back(transform(n == 1 ? t0 : t0 + (t1 - t0) * k / (n - 1)));
    return out;
}

std::optional<PathSpline> path_spline(const Segment& s) {
    if (!s.path || s.path->point_sites.empty()) return std::nullopt;
    std::vector<SplineKey> keys;
    for (size_t i = 0; i < s.path->points.size(); ++i) {
        const int site = s.path->point_sites[i];
        if (site < 0) return std::nullopt;
        keys.push_back(SplineKey{s.path->points[i].t, s.sites[static_cast<size_t>(site)].location});
    }
    return PathSpline(std::move(keys));
}

}  // namespace peabody
