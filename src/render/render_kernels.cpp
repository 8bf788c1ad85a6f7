// Highway's dynamic dispatch: foreach_target.h compiles this file once per
// instruction set, each copy in its own namespace (HWY_NAMESPACE), and
// HWY_DYNAMIC_DISPATCH calls the best copy for this CPU.
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "render/render_kernels.cpp"
#include <hwy/foreach_target.h>  // IWYU pragma: keep

#include <hwy/contrib/math/math-inl.h>
#include <hwy/highway.h>

#include "render/render_kernels.h"
#include "render/sampling.h"

HWY_BEFORE_NAMESPACE();
namespace peabody {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

using DF = hn::ScalableTag<float>;
using DU = hn::RebindToUnsigned<DF>;
using DI = hn::RebindToSigned<DF>;
using VF = hn::Vec<DF>;
using VU = hn::Vec<DU>;

// Kensler's hashed permutation of [0, l) keyed on p, lane by lane: the
// do-while loop runs until every lane has landed in [0, l). The final
// rotation by `rot` (in [0, l)) is sampling.cpp's multiply-shift of p.
HWY_INLINE VU permute(DU du, VU i, uint32_t l, VU p, VU rot) {
    uint32_t w = l - 1;
    w |= w >> 1;
    w |= w >> 2;
    w |= w >> 4;
    w |= w >> 8;
    w |= w >> 16;
    const VU vw = hn::Set(du, w), vl = hn::Set(du, l);
    const VU mul27 = hn::Or(hn::Set(du, 1u), hn::ShiftRight<27>(p));
    const DI di;
    const auto lm1 = hn::Set(di, static_cast<int32_t>(l - 1));
    auto todo = hn::FirstN(di, hn::Lanes(di));
    for (;;) {
        VU j = hn::Xor(i, p);
        j = hn::Mul(j, hn::Set(du, 0xe170893du));
        j = hn::Xor(j, hn::ShiftRight<16>(p));
        j = hn::Xor(j, hn::ShiftRight<4>(hn::And(j, vw)));
        j = hn::Xor(j, hn::ShiftRight<8>(p));
        j = hn::Mul(j, hn::Set(du, 0x0929eb3fu));
        j = hn::Xor(j, hn::ShiftRight<23>(p));
        j = hn::Xor(j, hn::ShiftRight<1>(hn::And(j, vw)));
        j = hn::Mul(j, mul27);
        j = hn::Mul(j, hn::Set(du, 0x6935fa69u));
        j = hn::Xor(j, hn::ShiftRight<11>(hn::And(j, vw)));
        j = hn::Mul(j, hn::Set(du, 0x74dcb303u));
        j = hn::Xor(j, hn::ShiftRight<2>(hn::And(j, vw)));
        j = hn::Mul(j, hn::Set(du, 0x9e501cc3u));
        j = hn::Xor(j, hn::ShiftRight<2>(hn::And(j, vw)));
        j = hn::Mul(j, hn::Set(du, 0xc860a3dfu));
        j = hn::And(j, vw);
        j = hn::Xor(j, hn::ShiftRight<5>(j));
        i = hn::IfThenElse(hn::RebindMask(du, todo), j, i);
        // i & w < 2^31, so the comparison can be signed.
        todo = hn::And(todo, hn::Gt(hn::BitCast(di, i), lm1));
        if (hn::AllFalse(di, todo)) break;
    }
    const VU x = hn::Add(i, rot);
    return hn::IfThenElse(hn::RebindMask(du, hn::Gt(hn::BitCast(di, x), lm1)), hn::Sub(x, vl), x);
}

// The rotation of permute(): ((p >> 16) * l) >> 16, in [0, l) for l <= 2^16.
HWY_INLINE VU rotation(DU du, VU p, uint32_t l) { return hn::ShiftRight<16>(hn::Mul(hn::ShiftRight<16>(p), hn::Set(du, l))); }

// A hashed value in [0, 1) with 24 bits, exact in float.
HWY_INLINE VF rand_unit(DF df, DU du, VU i, VU p) {
    i = hn::Xor(i, p);
    i = hn::Xor(i, hn::ShiftRight<17>(i));
    i = hn::Xor(i, hn::ShiftRight<10>(i));
    i = hn::Mul(i, hn::Set(du, 0xb36534e5u));
    i = hn::Xor(i, hn::ShiftRight<12>(i));
    i = hn::Xor(i, hn::ShiftRight<21>(i));
    i = hn::Mul(i, hn::Set(du, 0x93fc4795u));
    i = hn::Xor(i, hn::Set(du, 0xdf6e307fu));
    i = hn::Xor(i, hn::ShiftRight<17>(i));
    i = hn::Mul(i, hn::Or(hn::Set(du, 1u), hn::ShiftRight<18>(p)));
    const DI di;
    return hn::Mul(hn::ConvertTo(df, hn::BitCast(di, hn::ShiftRight<8>(i))), hn::Set(df, 1.0f / 16777216.0f));
}

// The filter's offset for u in [0, 1): from the inverse table, linearly
// between its entries (PixelFilter::offset_f, the same operations).
HWY_INLINE VF filter_offset(DF df, VF u, const float* table) {
    const DI di;
    const auto upper = hn::Gt(u, hn::Set(df, 0.5f));
    const VF v = hn::IfThenElse(upper, hn::Sub(hn::Set(df, 1.0f), u), u);
    const VF t = hn::Mul(hn::Sqrt(hn::Add(v, v)), hn::Set(df, static_cast<float>(PixelFilter::kInverseSteps)));
    const auto k = hn::Min(hn::ConvertTo(di, t), hn::Set(di, PixelFilter::kInverseSteps - 1));  // truncates; t >= 0
    const VF f = hn::Sub(t, hn::ConvertTo(df, k));
    const VF a = hn::GatherIndex(df, table, k), b = hn::GatherIndex(df, table + 1, k);
    const VF x = hn::Add(a, hn::Mul(f, hn::Sub(b, a)));
    return hn::IfThenElse(upper, hn::Neg(x), x);
}

// sampling.cpp's mix(), the finaliser of MurmurHash3.
HWY_INLINE VU mix(DU du, VU h) {
    h = hn::Xor(h, hn::ShiftRight<16>(h));
    h = hn::Mul(h, hn::Set(du, 0x85ebca6bu));
    h = hn::Xor(h, hn::ShiftRight<13>(h));
    h = hn::Mul(h, hn::Set(du, 0xc2b2ae35u));
    return hn::Xor(h, hn::ShiftRight<16>(h));
}

void BlockPatterns(uint32_t frame, PixelBlock& block) {
    const DU du;
    const DI di;
    const size_t n = hn::Lanes(du);
    const VU keyed = mix(du, hn::Set(du, frame * 0x9e3779b9u + 0x7f4a7c15u));
    for (size_t k = 0; k < static_cast<size_t>(kPacketWidth); k += n) {
        // Lane k is pixel (x0 + k % 4, y0 + k / 4), as CameraPacket has it.
        const auto lane = hn::Iota(di, static_cast<int32_t>(k));
        const VU x = hn::BitCast(du, hn::Add(hn::Set(di, block.x0), hn::And(lane, hn::Set(di, 3))));
        const VU y = hn::BitCast(du, hn::Add(hn::Set(di, block.y0), hn::ShiftRight<2>(lane)));
        const VU p = mix(du, hn::Add(mix(du, hn::Xor(keyed, x)), hn::Mul(y, hn::Set(du, 0x632be5abu))));
        const auto valid = hn::RebindMask(du, hn::Lt(hn::LoadU(di, block.valid.lane + k), hn::Zero(di)));
        hn::StoreU(hn::IfThenElseZero(valid, p), du, block.pattern + k);
    }
}

void CameraPacket(const CameraBasis& cam, const SampleSetup& smp, const PixelBlock& block, uint32_t s,
                  RayPacket& rays, float* offset2) {
    const DF df;
    const DU du;
    const DI di;
    const size_t n = hn::Lanes(df);
    const uint32_t m = smp.columns, rows = smp.rows;
    const VF below_one = hn::Set(df, 0x1.fffffep-1f);
    for (size_t k = 0; k < static_cast<size_t>(kPacketWidth); k += n) {
        const VU p = hn::LoadU(du, block.pattern + k);
        // Sample s of this pixel's pattern (sampling.cpp, cmj_sample_f).
        const VU p1 = hn::Mul(p, hn::Set(du, 0x51633e2du)), p2 = hn::Mul(p, hn::Set(du, 0x68bc21ebu)),
                 p3 = hn::Mul(p, hn::Set(du, 0x02e5be93u)), p4 = hn::Mul(p, hn::Set(du, 0x967a889bu)),
                 p5 = hn::Mul(p, hn::Set(du, 0x368cc8b7u));
        const VU sp = permute(du, hn::Set(du, s), smp.spp, p1, rotation(du, p1, smp.spp));
        const VF spf = hn::ConvertTo(df, hn::BitCast(di, sp));
        VU sd = hn::BitCast(
            du, hn::ConvertTo(di, hn::Floor(hn::Div(hn::Add(spf, hn::Set(df, 0.5f)), hn::Set(df, static_cast<float>(m))))));
        // Through float the quotient can be one off for s' above 2^23 (2^24
        // samples at most); one step each way puts it right.
        sd = hn::IfThenElse(hn::RebindMask(du, hn::Gt(hn::BitCast(di, hn::Mul(sd, hn::Set(du, m))), hn::BitCast(di, sp))),
                            hn::Sub(sd, hn::Set(du, 1u)), sd);
        sd = hn::IfThenElse(hn::RebindMask(du, hn::Gt(hn::BitCast(di, hn::Sub(sp, hn::Mul(sd, hn::Set(du, m)))),
                                                      hn::Set(di, static_cast<int32_t>(m) - 1))),
                            hn::Add(sd, hn::Set(du, 1u)), sd);
        const VU sm = hn::Sub(sp, hn::Mul(sd, hn::Set(du, m)));
        const VU sx = permute(du, sm, m, p2, rotation(du, p2, m));
        const VU sy = permute(du, sd, rows, p3, rotation(du, p3, rows));
        const VF jx = rand_unit(df, du, sp, p4), jy = rand_unit(df, du, sp, p5);
        const VF fm = hn::Set(df, static_cast<float>(m)), frows = hn::Set(df, static_cast<float>(rows));
        const VF ux = hn::Min(
            hn::Div(hn::Add(hn::ConvertTo(df, hn::BitCast(di, sm)), hn::Div(hn::Add(hn::ConvertTo(df, hn::BitCast(di, sy)), jx), frows)), fm),
            below_one);
        const VF uy = hn::Min(
            hn::Div(hn::Add(hn::ConvertTo(df, hn::BitCast(di, sd)), hn::Div(hn::Add(hn::ConvertTo(df, hn::BitCast(di, sx)), jy), fm)), frows),
            below_one);
        const VF ox = filter_offset(df, ux, smp.filter_inverse), oy = filter_offset(df, uy, smp.filter_inverse);
        hn::StoreU(hn::Add(hn::Mul(ox, ox), hn::Mul(oy, oy)), df, offset2 + k);

        // Lane k is pixel (x0 + k % 4, y0 + k / 4); its film position is the
        // pixel's centre plus the offset.
        const auto lane = hn::Iota(di, static_cast<int32_t>(k));
        const VF x = hn::ConvertTo(df, hn::Add(hn::Set(di, block.x0), hn::And(lane, hn::Set(di, 3))));
        const VF y = hn::ConvertTo(df, hn::Add(hn::Set(di, block.y0), hn::ShiftRight<2>(lane)));
        const VF fx = hn::Add(hn::Add(x, hn::Set(df, 0.5f)), ox), fy = hn::Add(hn::Add(y, hn::Set(df, 0.5f)), oy);
        float* dir[3] = {rays.dir_x + k, rays.dir_y + k, rays.dir_z + k};
        float* org[3] = {rays.org_x + k, rays.org_y + k, rays.org_z + k};
        for (int c = 0; c < 3; ++c) {
            const VF d = hn::Add(hn::Add(hn::Set(df, cam.base[c]), hn::Mul(fx, hn::Set(df, cam.dx[c]))),
                                 hn::Mul(fy, hn::Set(df, cam.dy[c])));
            hn::StoreU(d, df, dir[c]);
            hn::StoreU(hn::Set(df, cam.origin[c]), df, org[c]);
        }
        hn::StoreU(hn::Zero(df), df, rays.tnear + k);
        hn::StoreU(hn::Set(df, std::numeric_limits<float>::infinity()), df, rays.tfar + k);
        hn::StoreU(hn::Zero(df), df, rays.time + k);
        hn::StoreU(hn::Set(du, 0xffffffffu), du, rays.mask + k);
        hn::StoreU(hn::BitCast(du, lane), du, rays.id + k);
        hn::StoreU(hn::Zero(du), du, rays.flags + k);
        hn::StoreU(hn::Set(du, kNoHit), du, rays.geom + k);
        hn::StoreU(hn::Set(du, kNoHit), du, rays.inst + k);
    }
}

HWY_INLINE VF dot(VF ax, VF ay, VF az, VF bx, VF by, VF bz) { return hn::Add(hn::Add(hn::Mul(ax, bx), hn::Mul(ay, by)), hn::Mul(az, bz)); }

void ShadeLight(const HitBatch& h, const LightSample& light, ShadowStream& out) {
    const DF df;
    const DU du;
    const DI di;
    const size_t n = hn::Lanes(df);
    const VF zero = hn::Zero(df), one = hn::Set(df, 1.0f);
    const VF lx = hn::Set(df, light.position[0]), ly = hn::Set(df, light.position[1]), lz = hn::Set(df, light.position[2]);
    size_t count = out.count;
    for (size_t i = 0; i < h.count; i += n) {
        auto load = [&](const PaddedFloats& a) { return hn::LoadU(df, a.data() + i); };
        const auto in_range = hn::FirstN(df, h.count - i);
        const VF px = load(h.px), py = load(h.py), pz = load(h.pz);
        const VF tx = hn::Sub(lx, px), ty = hn::Sub(ly, py), tz = hn::Sub(lz, pz);
        const VF dist = hn::Sqrt(dot(tx, ty, tz, tx, ty, tz));
        const VF inv = hn::Div(one, dist);
        const VF dx = hn::Mul(tx, inv), dy = hn::Mul(ty, inv), dz = hn::Mul(tz, inv);
        const VF nx = load(h.nx), ny = load(h.ny), nz = load(h.nz);
        const VF n_dot_l = dot(nx, ny, nz, dx, dy, dz);
        // Lit hits of the face's front side, with the light in front of the
        // face itself and of the shading normal (phong_direct's test).
        auto lit = hn::And(in_range, hn::Gt(load(h.lit), zero));
        lit = hn::And(lit, hn::Gt(dist, zero));
        lit = hn::And(lit, hn::Gt(dot(load(h.gx), load(h.gy), load(h.gz), dx, dy, dz), zero));
        lit = hn::And(lit, hn::Gt(n_dot_l, zero));
        if (hn::AllFalse(df, lit)) {
            hn::StoreU(hn::Zero(df), df, out.visible.data() + i);
            continue;
        }

        // R . V with R = L mirrored about N, clamped to 1 (rounding can put
        // it a few ulps above, where a huge glossiness would overflow).
        const VF two_ndl = hn::Add(n_dot_l, n_dot_l);
        const VF rx = hn::Sub(hn::Mul(nx, two_ndl), dx), ry = hn::Sub(hn::Mul(ny, two_ndl), dy),
                 rz = hn::Sub(hn::Mul(nz, two_ndl), dz);
        const VF r_dot_v = hn::Min(dot(rx, ry, rz, load(h.vx), load(h.vy), load(h.vz)), one);
        // r_dot_v ^ glossiness as exp(glossiness * log(r_dot_v)); exactly 1
        // at the mirror direction and 0 where R.V <= 0.
        // Where no lit hit is glossy (no specular colour, the default), the
        // highlight is left at 0: it is then a finite value in [0, e] times
        // a zero specular colour, which gives the same signed zero as 0
        // would. The glossiness bound keeps it finite (exp of at most
        // 1e6 times the logarithm's rounding near 1).
        const VF gloss = load(h.glossiness);
        const auto dull = hn::And(hn::And(hn::Eq(load(h.ks_r), zero), hn::Eq(load(h.ks_g), zero)),
                                  hn::And(hn::Eq(load(h.ks_b), zero),
                                          hn::And(hn::Ge(gloss, zero), hn::Le(gloss, hn::Set(df, 1e6f)))));
        VF highlight = zero;
        if (!hn::AllFalse(df, hn::AndNot(dull, lit))) {
            const VF safe = hn::Max(r_dot_v, hn::Set(df, 1e-30f));
            highlight = hn::Exp(df, hn::Mul(gloss, hn::Log(df, safe)));
            highlight = hn::IfThenElse(hn::Eq(r_dot_v, one), one, highlight);
            highlight = hn::IfThenElseZero(hn::Gt(r_dot_v, zero), highlight);
        }
        VF scale = hn::Set(df, 1.0f);
        if (light.inverse_square) {
            const VF q = hn::Div(hn::Set(df, 100.0f), hn::Max(dist, hn::Set(df, 1e-3f)));
            scale = hn::Mul(q, q);
        }
        // The light's colour is left out: the renderer multiplies it in, in
        // double, so each light layer stays exactly linear in its colour
        // (what relighting relies on).
        const VF cr = hn::Mul(hn::Add(hn::Mul(load(h.kd_r), n_dot_l), hn::Mul(load(h.ks_r), highlight)), scale);
        const VF cg = hn::Mul(hn::Add(hn::Mul(load(h.kd_g), n_dot_l), hn::Mul(load(h.ks_g), highlight)), scale);
        const VF cb = hn::Mul(hn::Add(hn::Mul(load(h.kd_b), n_dot_l), hn::Mul(load(h.ks_b), highlight)), scale);

        // The shadow ray runs from the pushed-off origin to just short of
        // the light.
        const VF ox = load(h.ox), oy = load(h.oy), oz = load(h.oz);
        const VF sx = hn::Sub(lx, ox), sy = hn::Sub(ly, oy), sz = hn::Sub(lz, oz);
        const VF od = hn::Sqrt(dot(sx, sy, sz, sx, sy, sz));
        const VF oinv = hn::Div(one, od);
        const VF tfar = hn::Mul(od, hn::Set(df, 1.0f - 1e-6f));

        auto store = [&](VF v, PaddedFloats& a) { hn::CompressStore(v, lit, df, a.data() + count); };
        store(ox, out.ox);
        store(oy, out.oy);
        store(oz, out.oz);
        store(hn::Mul(sx, oinv), out.dx);
        store(hn::Mul(sy, oinv), out.dy);
        store(hn::Mul(sz, oinv), out.dz);
        store(tfar, out.tfar);
        hn::StoreU(cr, df, out.r.data() + i);
        hn::StoreU(cg, df, out.g.data() + i);
        hn::StoreU(cb, df, out.b.data() + i);
        hn::StoreU(hn::Zero(df), df, out.visible.data() + i);
        const auto index = hn::BitCast(du, hn::Iota(di, static_cast<int32_t>(i)));
        count += hn::CompressStore(index, hn::RebindMask(du, lit), du, out.hit.data() + count);
    }
    out.count = count;
}

void AddLight(const ShadowStream& st, const double* color, size_t entries, size_t plane, double* rgb, double* layer) {
    const hn::ScalableTag<double> dd;
    const hn::Rebind<float, decltype(dd)> dh;
    const size_t n = hn::Lanes(dd);
    const PaddedFloats* terms[3] = {&st.r, &st.g, &st.b};
    for (size_t i = 0; i < entries; i += n) {
        const auto visible = hn::Gt(hn::PromoteTo(dd, hn::LoadU(dh, st.visible.data() + i)), hn::Zero(dd));
        if (hn::AllFalse(dd, visible)) continue;
        for (size_t c = 0; c < 3; ++c) {
            const auto value = hn::Mul(hn::Set(dd, color[c]), hn::PromoteTo(dd, hn::LoadU(dh, terms[c]->data() + i)));
            double* sum = rgb + c * plane + i;
            const auto old = hn::LoadU(dd, sum);
            hn::StoreU(hn::IfThenElse(visible, hn::Add(old, value), old), dd, sum);
            if (!layer) continue;
            double* own = layer + c * plane + i;
            const auto before = hn::LoadU(dd, own);
            hn::StoreU(hn::IfThenElse(visible, hn::Add(before, value), before), dd, own);
        }
    }
}

}  // namespace HWY_NAMESPACE
}  // namespace peabody
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace peabody {

HWY_EXPORT(BlockPatterns);
HWY_EXPORT(CameraPacket);
HWY_EXPORT(ShadeLight);
HWY_EXPORT(AddLight);

void block_patterns(uint32_t frame, PixelBlock& block) { HWY_DYNAMIC_DISPATCH(BlockPatterns)(frame, block); }

void camera_packet(const CameraBasis& camera, const SampleSetup& samples, const PixelBlock& block, uint32_t s,
                   RayPacket& rays, float* offset2) {
    HWY_DYNAMIC_DISPATCH(CameraPacket)(camera, samples, block, s, rays, offset2);
}

void shade_light(const HitBatch& hits, const LightSample& light, ShadowStream& out) {
    HWY_DYNAMIC_DISPATCH(ShadeLight)(hits, light, out);
}

void add_light(const ShadowStream& st, const double* color, size_t entries, size_t plane, double* rgb, double* layer) {
    HWY_DYNAMIC_DISPATCH(AddLight)(st, color, entries, plane, rgb, layer);
}

void HitBatch::reserve(size_t n) {
    for (PaddedFloats* a : {&px, &py, &pz, &ox, &oy, &oz, &gx, &gy, &gz, &nx, &ny, &nz, &vx, &vy, &vz, &kd_r, &kd_g,
                            &kd_b, &ks_r, &ks_g, &ks_b, &glossiness, &lit})
        a->resize(n);
}

void ShadowStream::reserve(size_t n) {
    hit.resize(n + kPacketWidth);
    for (PaddedFloats* a : {&ox, &oy, &oz, &dx, &dy, &dz, &tfar, &r, &g, &b, &visible}) a->resize(n);
}

}  // namespace peabody
#endif  // HWY_ONCE
