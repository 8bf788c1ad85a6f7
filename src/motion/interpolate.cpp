#include "motion/interpolate.h"

#include <Imath/ImathMatrixAlgo.h>
#include <Imath/ImathQuat.h>

namespace peabody {

namespace {

struct Decomposed {
    Imath::V3d scale{1, 1, 1};
    Imath::Quatd rotation;
    Imath::V3d translation;
};

Decomposed decompose(const Transform& m) {
    Decomposed d;
    d.translation = Imath::V3d(m[3][0], m[3][1], m[3][2]);
    Imath::M44d r = m;
    Imath::V3d shear;
    // A transform the user wrote may carry a scale (or be singular); only a
    // proper rotation goes into the quaternion.
    if (!Imath::extractAndRemoveScalingAndShear(r, d.scale, shear, false)) d.scale = Imath::V3d(1, 1, 1), r = m;
    d.rotation = Imath::extractQuat(r).normalize();
    return d;
}

}  // namespace

Transform interpolate_rigid(const Transform& a, const Transform& b, double s) {
    if (s <= 0) return a;
    if (s >= 1) return b;
    const Decomposed da = decompose(a), db = decompose(b);
    const Imath::Quatd q = Imath::slerpShortestArc(da.rotation, db.rotation, s);
    const Imath::V3d scale = da.scale + (db.scale - da.scale) * s;
    const Imath::V3d t = da.translation + (db.translation - da.translation) * s;
    Transform m;
    m.setScale(scale);
    m = m * q.toMatrix44();
    m[3][0] = t.x;
    m[3][1] = t.y;
    m[3][2] = t.z;
    return m;
}

}  // namespace peabody
