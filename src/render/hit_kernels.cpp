// Highway's dynamic dispatch, as in render_kernels.cpp: this file is
// compiled once per instruction set and HWY_DYNAMIC_DISPATCH calls the best.
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "render/hit_kernels.cpp"
#include <hwy/foreach_target.h>  // IWYU pragma: keep

#include <hwy/highway.h>

#include <cstring>
#include <limits>

#include "render/hit_kernels.h"

HWY_BEFORE_NAMESPACE();
namespace peabody {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

// Doubles, and floats as many to a vector (half as wide): each float is
// turned into its double, exactly, or rounded from one.
using DD = hn::ScalableTag<double>;
using DF = hn::Rebind<float, DD>;
using VD = hn::Vec<DD>;
using VF = hn::Vec<DF>;
using MD = hn::Mask<DD>;
using MF = hn::Mask<DF>;

struct V3 {
    VD x, y, z;
};

// Imath's operations on V3d, in their order of operations.
HWY_INLINE VD dot(const V3& a, const V3& b) {
    return hn::Add(hn::Add(hn::Mul(a.x, b.x), hn::Mul(a.y, b.y)), hn::Mul(a.z, b.z));
}
HWY_INLINE V3 scale(const V3& a, VD s) { return {hn::Mul(a.x, s), hn::Mul(a.y, s), hn::Mul(a.z, s)}; }
HWY_INLINE V3 add(const V3& a, const V3& b) { return {hn::Add(a.x, b.x), hn::Add(a.y, b.y), hn::Add(a.z, b.z)}; }
HWY_INLINE V3 sub(const V3& a, const V3& b) { return {hn::Sub(a.x, b.x), hn::Sub(a.y, b.y), hn::Sub(a.z, b.z)}; }
HWY_INLINE V3 select(MD m, const V3& a, const V3& b) {
    return {hn::IfThenElse(m, a.x, b.x), hn::IfThenElse(m, a.y, b.y), hn::IfThenElse(m, a.z, b.z)};
}

// v * m for a row vector and a 3x3 matrix (Imath's V3d * M33d).
HWY_INLINE V3 times(const V3& v, const double (&m)[3][3]) {
    const DD dd;
    auto column = [&](int j) {
        return hn::Add(hn::Add(hn::Mul(v.x, hn::Set(dd, m[0][j])), hn::Mul(v.y, hn::Set(dd, m[1][j]))),
                       hn::Mul(v.z, hn::Set(dd, m[2][j])));
    };
    return {column(0), column(1), column(2)};
}

// Imath's Vec3::length(): the square root of the squared length, or for
// lengths so small that their square is denormal, lengthTiny()'s scaled
// version (its absolute value keeps -0 as -0, as its `x >= 0 ? x : -x`).
HWY_INLINE VD length(const V3& v) {
    const DD dd;
    const VD l2 = dot(v, v);
    const VD plain = hn::Sqrt(l2);
    const MD tiny = hn::Lt(l2, hn::Set(dd, 2 * std::numeric_limits<double>::min()));
    if (HWY_LIKELY(hn::AllFalse(dd, tiny))) return plain;
    auto abs = [](VD x) { return hn::IfThenElse(hn::Ge(x, hn::Zero(DD())), x, hn::Neg(x)); };
    const VD ax = abs(v.x), ay = abs(v.y), az = abs(v.z);
    VD max = ax;
    max = hn::IfThenElse(hn::Lt(max, ay), ay, max);
    max = hn::IfThenElse(hn::Lt(max, az), az, max);
    const VD sx = hn::Div(ax, max), sy = hn::Div(ay, max), sz = hn::Div(az, max);
    const VD scaled = hn::Mul(max, hn::Sqrt(dot({sx, sy, sz}, {sx, sy, sz})));
    const VD small = hn::IfThenElse(hn::Eq(max, hn::Zero(dd)), hn::Zero(dd), scaled);
    return hn::IfThenElse(tiny, small, plain);
}

// renderer.cpp's unit(): v times one over its length, one division.
HWY_INLINE V3 unit(const V3& v) { return scale(v, hn::Div(hn::Set(DD(), 1.0), length(v))); }

// render/ray_offset.h's ternaries, lane by lane, NaNs included.
HWY_INLINE VD abs_of(VD x) { return hn::IfThenElse(hn::Lt(x, hn::Zero(DD())), hn::Neg(x), x); }
HWY_INLINE VD max3(VD a, VD b, VD c) {
    return hn::IfThenElse(hn::Gt(a, b), hn::IfThenElse(hn::Gt(a, c), a, c), hn::IfThenElse(hn::Gt(b, c), b, c));
}
HWY_INLINE VD min3(VD a, VD b, VD c) {
    return hn::IfThenElse(hn::Lt(a, b), hn::IfThenElse(hn::Lt(a, c), a, c), hn::IfThenElse(hn::Lt(b, c), b, c));
}
HWY_INLINE VD extent(const V3& p) { return max3(abs_of(p.x), abs_of(p.y), abs_of(p.z)); }
HWY_INLINE VD spread(VD a, VD b, VD c) { return hn::Sub(max3(a, b, c), min3(a, b, c)); }

// shadow_ray_offset(shadow_ray_offset_input<double>(c0, c1, c2, pl, pw,
// stretch, inverse_stretch)), step by step.
HWY_INLINE VD shadow_offset(const V3& c0, const V3& c1, const V3& c2, const V3& pl, const V3& pw, double stretch,
                 double inverse_stretch) {
    const DD dd;
    const VD zero = hn::Zero(dd), one = hn::Set(dd, 1.0);
    // shadow_ray_offset_input
    const VD world_point = extent(pw), local_point = extent(pl);
    const VD triangle_extent = max3(spread(c0.x, c1.x, c2.x), spread(c0.y, c1.y, c2.y), spread(c0.z, c1.z, c2.z));
    const VD ax = hn::Sub(c1.x, c0.x), ay = hn::Sub(c1.y, c0.y), az = hn::Sub(c1.z, c0.z);
    const VD bx = hn::Sub(c2.x, c0.x), by = hn::Sub(c2.y, c0.y), bz = hn::Sub(c2.z, c0.z);
    const VD nx = hn::Sub(hn::Mul(ay, bz), hn::Mul(az, by)), ny = hn::Sub(hn::Mul(az, bx), hn::Mul(ax, bz)),
             nz = hn::Sub(hn::Mul(ax, by), hn::Mul(ay, bx));
    const VD area2 = hn::Sqrt(hn::Add(hn::Add(hn::Mul(nx, nx), hn::Mul(ny, ny)), hn::Mul(nz, nz)));
    const MD in_plane = hn::Or(hn::Or(hn::And(hn::Eq(c0.x, c1.x), hn::Eq(c1.x, c2.x)),
                                      hn::And(hn::Eq(c0.y, c1.y), hn::Eq(c1.y, c2.y))),
                               hn::And(hn::Eq(c0.z, c1.z), hn::Eq(c1.z, c2.z)));
    // shadow_ray_offset; its products of constants are the same in scalar.
    const double k = stretch * inverse_stretch;
    const VD u = hn::Set(dd, 1.0 / 16777216.0);
    const VD frame =
        hn::Add(hn::Mul(u, hn::Add(hn::Mul(hn::Set(dd, 27.0 * k), world_point),
                                   hn::Mul(hn::Set(dd, 70.0 * k * k * k * k * stretch), local_point))),
                zero);  // + point_error, 0: it turns a -0 into +0 as the scalar code does
    const VD S = triangle_extent;
    const VD A = hn::Add(S, hn::Mul(hn::Set(dd, 2.0 * inverse_stretch), frame));
    const VD plane_terms =
        hn::Mul(u, hn::Add(hn::Mul(hn::Set(dd, 7.0), A),
                           hn::Div(hn::Mul(hn::Mul(hn::Mul(hn::Set(dd, 24.0), A), S), hn::Add(S, A)), area2)));
    const VD plane = hn::IfThenElseZero(hn::AndNot(in_plane, hn::Gt(area2, zero)), plane_terms);
    const VD largest = hn::IfThenElse(hn::Gt(world_point, local_point), world_point, local_point);
    const VD before = hn::Mul(hn::Set(dd, 1e-5), hn::IfThenElse(hn::Gt(largest, one), largest, one));
    const VD bound = hn::Add(frame, hn::Mul(hn::Set(dd, stretch), plane));
    return hn::IfThenElse(hn::Gt(bound, before), bound, before);
}

// Lanes k to k + N - 1 of a 16-bit lane set, as a mask of `d`.
template <class D>
HWY_INLINE hn::Mask<D> lanes_mask(D d, uint32_t lanes, size_t k) {
    const uint64_t bits = static_cast<uint64_t>(lanes) >> k;
    uint8_t bytes[8];
    std::memcpy(bytes, &bits, sizeof bytes);
    return hn::LoadMaskBits(d, bytes);
}

// The float mask of the same lanes as a double mask.
HWY_INLINE MF float_mask(MD m) {
    uint8_t bytes[8] = {};
    hn::StoreMaskBits(DD(), m, bytes);
    return hn::LoadMaskBits(DF(), bytes);
}

// A packet's triangles in the instance's frame, by axis (and corner), one
// lane each.
struct alignas(64) LaneTriangles {
    float normal[3][kPacketWidth];         // the face's normal
    float corner_normal[9][kPacketWidth];  // [3 * corner + axis]
    float corner[9][kPacketWidth];         // the corners' positions, [3 * corner + axis]
};

// Four float triples, each read as four floats from p[j] (the fourth is
// not used), to x, y and z, four lanes each.
HWY_INLINE void transpose_triples(const float* const* p, float* x, float* y, float* z) {
#if HWY_TARGET == HWY_SCALAR
    for (int j = 0; j < 4; ++j) {
        x[j] = p[j][0];
        y[j] = p[j][1];
        z[j] = p[j][2];
    }
#else
    const hn::Full128<float> d4;
    const hn::Full128<uint64_t> d64;
    const auto a = hn::LoadU(d4, p[0]), b = hn::LoadU(d4, p[1]), c = hn::LoadU(d4, p[2]), d = hn::LoadU(d4, p[3]);
    const auto ab01 = hn::BitCast(d64, hn::InterleaveLower(d4, a, b));  // a0 b0 a1 b1
    const auto cd01 = hn::BitCast(d64, hn::InterleaveLower(d4, c, d));  // c0 d0 c1 d1
    const auto ab23 = hn::BitCast(d64, hn::InterleaveUpper(d4, a, b));  // a2 b2 a3 b3
    const auto cd23 = hn::BitCast(d64, hn::InterleaveUpper(d4, c, d));  // c2 d2 c3 d3
    hn::StoreU(hn::BitCast(d4, hn::InterleaveLower(d64, ab01, cd01)), d4, x);
    hn::StoreU(hn::BitCast(d4, hn::InterleaveUpper(d64, ab01, cd01)), d4, y);
    hn::StoreU(hn::BitCast(d4, hn::InterleaveLower(d64, ab23, cd23)), d4, z);
#endif
}

// The triangles of the lanes `lanes`, four lanes at a time: each lane's
// triples are read whole, 16 bytes at a time, and turned into lanes. A
// lane outside `lanes` reads the first one's triangle. The last triangle of
// the mesh is read from a copy, as its last triples end the arrays; the
// positions have their float of padding.
void load_triangles(const HitMesh& mesh, const uint32_t* prim, uint32_t lanes, LaneTriangles& out) {
    const int some = __builtin_ctz(lanes);
    alignas(16) float last[3 + 9 + 1] = {};
    bool have_last = false;
    for (int q = 0; q < kPacketWidth; q += 4) {
        if (((lanes >> q) & 0xfu) == 0) continue;
        const float* normal[4];
        const float* corner_normal[3][4];
        const float* corner[3][4];
        for (int j = 0; j < 4; ++j) {
            const int lane = (lanes >> (q + j)) & 1u ? q + j : some;
            const size_t t = prim[lane];
            const float* tn = mesh.triangle_normal + 3 * t;
            const float* cn = mesh.corner_normal + 9 * t;
            if (t + 1 >= mesh.triangles) {
                if (!have_last) {
                    std::memcpy(last, tn, 3 * sizeof(float));
                    std::memcpy(last + 3, cn, 9 * sizeof(float));
                    have_last = true;
                }
                tn = last;
                cn = last + 3;
            }
            normal[j] = tn;
            const uint32_t* idx = mesh.indices + 3 * t;
            for (int k = 0; k < 3; ++k) {
                corner_normal[k][j] = cn + 3 * k;
                corner[k][j] = mesh.positions + 3 * static_cast<size_t>(idx[k]);
            }
        }
        transpose_triples(normal, out.normal[0] + q, out.normal[1] + q, out.normal[2] + q);
        for (int k = 0; k < 3; ++k) {
            transpose_triples(corner_normal[k], out.corner_normal[3 * k] + q, out.corner_normal[3 * k + 1] + q,
                              out.corner_normal[3 * k + 2] + q);
            transpose_triples(corner[k], out.corner[3 * k] + q, out.corner[3 * k + 1] + q, out.corner[3 * k + 2] + q);
        }
    }
}

void AddInstanceHits(const RayPacket& rays, const float* offset2, const HitMesh& mesh, const float* materials,
                     const uint32_t* material, bool uniform, const HitInstance& inst, const HitSetup& setup,
                     uint32_t lanes, size_t first, TileSums& sums, HitBatch& batch) {
    const DD dd;
    const DF df;
    const hn::Rebind<int32_t, DD> di;
    LaneTriangles tri;
    load_triangles(mesh, rays.prim, lanes, tri);
    const float* uniform_material = materials + kMaterialFloats * material[__builtin_ctz(lanes)];
    const size_t n = hn::Lanes(dd);
    const VD one = hn::Set(dd, 1.0);
    const AovSelection& aovs = setup.aovs;
    constexpr size_t kPlane = kTilePixels;
    for (size_t k = 0; k < static_cast<size_t>(kPacketWidth); k += n) {
        const MD m = lanes_mask(dd, lanes, k);
        if (hn::AllFalse(dd, m)) continue;
        auto wide = [&](const float* p) { return hn::PromoteTo(dd, hn::LoadU(df, p + k)); };
        auto wide3 = [&](const float (*p)[kPacketWidth], int first_row) {
            return V3{wide(p[first_row]), wide(p[first_row + 1]), wide(p[first_row + 2])};
        };
        // Material field f of each lane, in float.
        auto field = [&](size_t f) {
            if (uniform) return hn::Set(df, uniform_material[f]);
            const auto index = hn::Mul(hn::LoadU(di, reinterpret_cast<const int32_t*>(material) + k),
                                       hn::Set(di, static_cast<int32_t>(kMaterialFloats)));
            return hn::GatherIndex(df, materials + f, index);
        };
        const V3 dir{wide(rays.dir_x), wide(rays.dir_y), wide(rays.dir_z)};
        const VD u = wide(rays.u), v = wide(rays.v);

        // The geometric normal, and which side of it the camera sees.
        const V3 ng = times(wide3(tri.normal, 0), inst.normal_to_world);
        const MD front = hn::Lt(dot(ng, dir), hn::Zero(dd));
        const V3 gn = unit(ng);

        // The shading normal: the corners' normals by the barycentric
        // coordinates, or the geometric normal where they cancel.
        const VD w = hn::Sub(hn::Sub(one, u), v);
        const V3 ns = add(add(scale(wide3(tri.corner_normal, 0), w), scale(wide3(tri.corner_normal, 3), u)),
                          scale(wide3(tri.corner_normal, 6), v));
        const V3 sn = select(hn::Gt(dot(ns, ns), hn::Zero(dd)), unit(times(ns, inst.normal_to_world)), gn);

        // The hit point from the triangle's corners (renderer.cpp says why),
        // in the world, and where its shadow rays start.
        const V3 c0 = wide3(tri.corner, 0), c1 = wide3(tri.corner, 3), c2 = wide3(tri.corner, 6);
        const V3 local = add(add(scale(c0, w), scale(c1, u)), scale(c2, v));
        const auto& mw = inst.object_to_world;
        auto world = [&](int j) {
            return hn::Add(hn::Add(hn::Add(hn::Mul(local.x, hn::Set(dd, mw[0][j])), hn::Mul(local.y, hn::Set(dd, mw[1][j]))),
                                   hn::Mul(local.z, hn::Set(dd, mw[2][j]))),
                           hn::Set(dd, mw[3][j]));
        };
        V3 p{world(0), world(1), world(2)};
        if (!inst.affine) {
            const VD pw = world(3);
            p = {hn::Div(p.x, pw), hn::Div(p.y, pw), hn::Div(p.z, pw)};
        }
        const VD offset = shadow_offset(c0, c1, c2, local, p, inst.stretch, inst.inverse_stretch);
        const size_t i = first + k;

        if (aovs.z || aovs.ids) {
            // Depth along the view axis: from Embree's t where it is finite,
            // else to the hit point (renderer.cpp's depth()).
            const V3 forward{hn::Set(dd, setup.forward[0]), hn::Set(dd, setup.forward[1]), hn::Set(dd, setup.forward[2])};
            const V3 eye{hn::Set(dd, setup.camera_origin[0]), hn::Set(dd, setup.camera_origin[1]),
                         hn::Set(dd, setup.camera_origin[2])};
            const VD t = wide(rays.tfar);
            const VD depth = hn::IfThenElse(hn::IsFinite(t), hn::Mul(t, dot(dir, forward)), dot(sub(p, eye), forward));
            const VF o2 = hn::LoadU(df, offset2 + k), nearest = hn::LoadU(df, sums.nearest.data() + i);
            const MF closer = hn::AndNot(hn::Ge(o2, nearest), float_mask(m));
            hn::StoreU(hn::IfThenElse(closer, o2, nearest), df, sums.nearest.data() + i);
            auto put = [&](std::vector<float>& layer, VF value) {
                hn::StoreU(hn::IfThenElse(closer, value, hn::LoadU(df, layer.data() + i)), df, layer.data() + i);
            };
            put(sums.z, hn::DemoteTo(df, depth));
            put(sums.segment_id, hn::Set(df, inst.segment_id));
            put(sums.figure_id, hn::Set(df, inst.figure_id));
        }

        auto accumulate = [&](double* sum, VD value) {
            const VD old = hn::LoadU(dd, sum);
            hn::StoreU(hn::IfThenElse(m, hn::Add(old, value), old), dd, sum);
        };
        accumulate(sums.coverage.data() + i, one);
        if (aovs.normal) {
            accumulate(sums.normal.data() + i, sn.x);
            accumulate(sums.normal.data() + kPlane + i, sn.y);
            accumulate(sums.normal.data() + 2 * kPlane + i, sn.z);
        }
        for (size_t c = 0; c < 3; ++c) {
            const VD ambient = hn::Mul(hn::PromoteTo(dd, field(c)), hn::Set(dd, setup.ambient_sum[c]));
            accumulate(sums.rgb.data() + c * kPlane + i, ambient);
            if (aovs.ambient) accumulate(sums.ambient.data() + c * kPlane + i, ambient);
        }
        if (aovs.albedo)
            for (size_t c = 0; c < 3; ++c)
                accumulate(sums.albedo.data() + c * kPlane + i, hn::PromoteTo(dd, field(3 + c)));

        // The lit hits, in float, for the lights.
        if (!setup.lights) continue;
        const MD lit = hn::And(m, front);
        if (hn::AllFalse(dd, lit)) continue;
        const MF litf = float_mask(lit);
        auto out = [&](PaddedFloats& a, VD value) { hn::BlendedStore(hn::DemoteTo(df, value), litf, df, a.data() + i); };
        out(batch.px, p.x);
        out(batch.py, p.y);
        out(batch.pz, p.z);
        // Pushed off the surface along the geometric normal, on the front
        // side (the only side lights reach).
        out(batch.ox, hn::Add(p.x, hn::Mul(gn.x, offset)));
        out(batch.oy, hn::Add(p.y, hn::Mul(gn.y, offset)));
        out(batch.oz, hn::Add(p.z, hn::Mul(gn.z, offset)));
        out(batch.gx, gn.x);
        out(batch.gy, gn.y);
        out(batch.gz, gn.z);
        out(batch.nx, sn.x);
        out(batch.ny, sn.y);
        out(batch.nz, sn.z);
        const V3 to_eye = unit(dir);
        out(batch.vx, hn::Neg(to_eye.x));
        out(batch.vy, hn::Neg(to_eye.y));
        out(batch.vz, hn::Neg(to_eye.z));
        auto copy = [&](PaddedFloats& a, size_t f) { hn::BlendedStore(field(f), litf, df, a.data() + i); };
        copy(batch.kd_r, 3);
        copy(batch.kd_g, 4);
        copy(batch.kd_b, 5);
        copy(batch.ks_r, 6);
        copy(batch.ks_g, 7);
        copy(batch.ks_b, 8);
        copy(batch.glossiness, 9);
        hn::BlendedStore(hn::Set(df, 1.0f), litf, df, batch.lit.data() + i);
    }
}

void AddMisses(const float* offset2, uint32_t lanes, size_t first, TileSums& sums) {
    const DF df;
    const size_t n = hn::Lanes(df);
    for (size_t k = 0; k < static_cast<size_t>(kPacketWidth); k += n) {
        const MF m = lanes_mask(df, lanes, k);
        const size_t i = first + k;
        const VF o2 = hn::LoadU(df, offset2 + k), nearest = hn::LoadU(df, sums.nearest.data() + i);
        const MF closer = hn::AndNot(hn::Ge(o2, nearest), m);
        if (hn::AllFalse(df, closer)) continue;
        hn::BlendedStore(o2, closer, df, sums.nearest.data() + i);
        hn::BlendedStore(hn::Set(df, std::numeric_limits<float>::infinity()), closer, df, sums.z.data() + i);
        hn::BlendedStore(hn::Zero(df), closer, df, sums.segment_id.data() + i);
        hn::BlendedStore(hn::Zero(df), closer, df, sums.figure_id.data() + i);
    }
}

}  // namespace HWY_NAMESPACE
}  // namespace peabody
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace peabody {

HWY_EXPORT(AddInstanceHits);
HWY_EXPORT(AddMisses);

void add_instance_hits(const RayPacket& rays, const float* offset2, const HitMesh& mesh, const float* materials,
                       const uint32_t* material, bool uniform, const HitInstance& instance, const HitSetup& setup,
                       uint32_t lanes, size_t first, TileSums& sums, HitBatch& batch) {
    HWY_DYNAMIC_DISPATCH(AddInstanceHits)
    (rays, offset2, mesh, materials, material, uniform, instance, setup, lanes, first, sums, batch);
}

void add_misses(const float* offset2, uint32_t lanes, size_t first, TileSums& sums) {
    HWY_DYNAMIC_DISPATCH(AddMisses)(offset2, lanes, first, sums);
}

}  // namespace peabody
#endif  // HWY_ONCE
