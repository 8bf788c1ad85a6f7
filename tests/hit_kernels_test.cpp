// The hit kernels (render/hit_kernels.h) compute across SIMD lanes what the
// renderer once computed lane by lane with Imath in double; each lane must
// equal that scalar code bit for bit, whatever the vector width, or images
// would change. The scalar code is kept here as the reference.
#include <gtest/gtest.h>

#include <Imath/ImathMatrix.h>
#include <Imath/ImathVec.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

#include "core/transform.h"
#include "render/embree_scene.h"
#include "render/hit_kernels.h"
#include "render/ray_offset.h"

namespace peabody {
namespace {


// One triangle per lane (triangle k for lane k, which hit it), as a
// RenderMesh holds them, and each lane's material.
struct Lanes {
    float normal[3][kPacketWidth];
    float corner_normal[9][kPacketWidth];  // [3 * corner + axis]
    float corner[9][kPacketWidth];         // [3 * corner + axis]
    float ambient[3][kPacketWidth];
};

struct Mesh {
    std::vector<float> triangle_normal, corner_normal, positions;
    std::vector<uint32_t> indices;

    // Lane k's triangle is triangle k, its corners vertices 3k to 3k + 2,
    // stored in the order a mesh stores them.
    explicit Mesh(const Lanes& l) {
        for (int t = 0; t < kPacketWidth; ++t) {
            for (int a = 0; a < 3; ++a) triangle_normal.push_back(l.normal[a][t]);
            for (int k = 0; k < 9; ++k) {
                corner_normal.push_back(l.corner_normal[k][t]);
                positions.push_back(l.corner[k][t]);
            }
            for (int k = 0; k < 3; ++k) indices.push_back(static_cast<uint32_t>(3 * t + k));
        }
        positions.push_back(0);  // RenderMesh's padding
    }
    HitMesh view() const {
        return HitMesh{triangle_normal.data(), corner_normal.data(), indices.data(), positions.data(), kPacketWidth};
    }
};

// The renderer's scalar hit, as it was before the kernels.
struct ReferenceHit {
    bool front = false;
    Imath::V3d gn, sn, position, origin, to_eye;
    double depth = 0;
};

Imath::V3d unit(const Imath::V3d& v) { return v * (1.0 / v.length()); }

ReferenceHit reference_hit(const RayPacket& rays, const Lanes& tri, const RenderInstance& inst,
                           const HitSetup& setup, int lane) {
    ReferenceHit h;
    auto v3f = [lane](const float (*p)[kPacketWidth], int row) {
        return Imath::V3f(p[row][lane], p[row + 1][lane], p[row + 2][lane]);
    };
    const double u = rays.u[lane], v = rays.v[lane];
    const Imath::V3d n = Imath::V3d(v3f(tri.normal, 0)) * inst.normal_to_world;
    h.front = n.x * rays.dir_x[lane] + n.y * rays.dir_y[lane] + n.z * rays.dir_z[lane] < 0;
    h.gn = unit(n);
    const double w = 1 - u - v;
    const Imath::V3d ns = Imath::V3d(v3f(tri.corner_normal, 0)) * w + Imath::V3d(v3f(tri.corner_normal, 3)) * u +
                          Imath::V3d(v3f(tri.corner_normal, 6)) * v;
    h.sn = ns.length2() > 0 ? unit(ns * inst.normal_to_world) : h.gn;
    const Imath::V3d c[3] = {Imath::V3d(v3f(tri.corner, 0)), Imath::V3d(v3f(tri.corner, 3)),
                             Imath::V3d(v3f(tri.corner, 6))};
    const Imath::V3d local = c[0] * (1 - u - v) + c[1] * u + c[2] * v;
    h.position = inst.to_world(local);
    const double offset = shadow_ray_offset(
        shadow_ray_offset_input<double>(c[0], c[1], c[2], local, h.position, inst.stretch, inst.inverse_stretch));
    h.origin = h.position + h.gn * offset;
    const Imath::V3d dir(rays.dir_x[lane], rays.dir_y[lane], rays.dir_z[lane]);
    h.to_eye = -unit(dir);
    const Imath::V3d forward(setup.forward[0], setup.forward[1], setup.forward[2]);
    const Imath::V3d eye(setup.camera_origin[0], setup.camera_origin[1], setup.camera_origin[2]);
    const double t = rays.tfar[lane];
    h.depth = std::isfinite(t) ? t * dir.dot(forward) : (h.position - eye).dot(forward);
    return h;
}

// Bit for bit, or both NaN.
template <class T>
bool same(T a, T b) {
    return std::memcmp(&a, &b, sizeof a) == 0 || (std::isnan(a) && std::isnan(b));
}

class Random {
public:
    explicit Random(uint32_t seed) : rng_(seed) {}
    double uniform(double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng_); }
    float f(double lo, double hi) { return static_cast<float>(uniform(lo, hi)); }
    int pick(int n) { return std::uniform_int_distribution<int>(0, n - 1)(rng_); }
    bool chance(double p) { return uniform(0, 1) < p; }

private:
    std::mt19937 rng_;
};

// An instance the renderer could meet: rigid, scaled, sheared, far out,
// or with a projective last column.
RenderInstance random_instance(Random& r) {
    Transform t = xyz(r.uniform(-3, 3), r.uniform(-3, 3), r.uniform(-3, 3)) *
                  translate(r.uniform(-500, 500), r.uniform(-500, 500), r.uniform(-500, 500));
    RenderInstance inst;
    Imath::M44d m = t;
    const int kind = r.pick(5);
    switch (kind) {
        case 1: {  // scaled and sheared
            Imath::M44d s;
            s[0][0] = r.uniform(0.1, 5);
            s[1][1] = r.uniform(0.1, 5);
            s[2][2] = r.uniform(0.1, 5);
            s[1][0] = r.uniform(-1, 1);
            m = s * m;
            break;
        }
        case 2:  // far from the origin
            m[3][0] = r.uniform(-1e9, 1e9);
            m[3][2] = r.uniform(-1e9, 1e9);
            break;
        case 3:  // projective: w is not 1
            m[0][3] = r.uniform(-1e-3, 1e-3);
            m[3][3] = r.uniform(0.5, 2);
            break;
        case 4:  // a normal matrix so small that normals have a denormal square (below)
            break;
        default:
            break;
    }
    inst.object_to_world = m;
    inst.affine = m[0][3] == 0 && m[1][3] == 0 && m[2][3] == 0 && m[3][3] == 1;
    const Imath::M33d linear(m[0][0], m[0][1], m[0][2], m[1][0], m[1][1], m[1][2], m[2][0], m[2][1], m[2][2]);
    inst.normal_to_world = linear.inverse().transposed();
    if (kind == 4) inst.normal_to_world *= 1e-160;
    inst.stretch = stretch_bound<double>(m);
    inst.inverse_stretch = stretch_bound<double>(inst.normal_to_world);
    inst.segment_id = static_cast<uint32_t>(r.pick(1000));
    inst.figure = static_cast<uint32_t>(r.pick(10));
    return inst;
}

HitInstance hit_instance(const RenderInstance& inst) {
    HitInstance h;
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) h.normal_to_world[i][j] = inst.normal_to_world[i][j];
    for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 4; ++j) h.object_to_world[i][j] = inst.object_to_world[i][j];
    h.affine = inst.affine;
    h.stretch = inst.stretch;
    h.inverse_stretch = inst.inverse_stretch;
    h.segment_id = static_cast<float>(inst.segment_id);
    h.figure_id = static_cast<float>(inst.figure + 1);
    return h;
}

// A lane's triangle: mostly ordinary, sometimes in a coordinate plane,
// degenerate, with normals that cancel or are too small to square.
void random_lane(Random& r, int lane, RayPacket& rays, Lanes& tri) {
    const double scale = r.chance(0.2) ? 1e6 : r.chance(0.2) ? 1e-3 : 50;
    for (int k = 0; k < 9; ++k) tri.corner[k][lane] = r.f(-scale, scale);
    if (r.chance(0.2)) {  // level: one coordinate shared exactly
        const int axis = r.pick(3);
        tri.corner[3 + axis][lane] = tri.corner[axis][lane];
        tri.corner[6 + axis][lane] = tri.corner[axis][lane];
    }
    if (r.chance(0.05))  // degenerate: two corners the same
        for (int a = 0; a < 3; ++a) tri.corner[3 + a][lane] = tri.corner[a][lane];
    for (int k = 0; k < 3; ++k) tri.normal[k][lane] = r.f(-1, 1);
    for (int k = 0; k < 9; ++k) tri.corner_normal[k][lane] = r.f(-1, 1);
    switch (r.pick(12)) {
        case 0:  // squared length denormal: Imath's lengthTiny
            for (int k = 0; k < 3; ++k) tri.normal[k][lane] = r.f(-1e-38, 1e-38) * 1e-3f;
            break;
        case 1:  // zero normal
            for (int k = 0; k < 3; ++k) tri.normal[k][lane] = r.chance(0.5) ? 0.0f : -0.0f;
            break;
        case 2:  // corner normals that cancel
            for (int k = 0; k < 3; ++k) {
                tri.corner_normal[k][lane] = 0;
                tri.corner_normal[3 + k][lane] = 0;
                tri.corner_normal[6 + k][lane] = 0;
            }
            break;
        case 3:  // tiny corner normals
            for (int k = 0; k < 9; ++k) tri.corner_normal[k][lane] = r.f(-1e-30, 1e-30);
            break;
        default:
            break;
    }
    for (int k = 0; k < 3; ++k) tri.ambient[k][lane] = r.f(0, 1);
    const double u = r.uniform(0, 1), v = r.uniform(0, 1 - u);
    rays.u[lane] = static_cast<float>(u);
    rays.v[lane] = static_cast<float>(v);
    rays.dir_x[lane] = r.f(-1, 1);
    rays.dir_y[lane] = r.f(-1, 1);
    rays.dir_z[lane] = r.f(-1, 1);
    rays.tfar[lane] = r.chance(0.1) ? std::numeric_limits<float>::infinity() : r.f(0, 1e4);
}

TEST(HitKernels, EveryLaneEqualsTheScalarCode) {
    Random r(20240917);
    TileSums sums;
    HitBatch batch;
    batch.reserve(kTilePixels);
    AovSelection aovs;
    sums.reset(0, 0, kTile, kTile, 2, aovs);
    HitSetup setup;
    for (int c = 0; c < 3; ++c) {
        setup.forward[c] = r.uniform(-1, 1);
        setup.camera_origin[c] = r.uniform(-300, 300);
        setup.ambient_sum[c] = r.uniform(0, 2);
    }
    setup.lights = true;
    setup.aovs = aovs;
    alignas(64) float offset2[kPacketWidth];
    for (int round = 0; round < 3000; ++round) {
        RayPacket rays{};
        Lanes tri{};
        for (int lane = 0; lane < kPacketWidth; ++lane) {
            random_lane(r, lane, rays, tri);
            offset2[lane] = r.f(0, 2);
            rays.prim[lane] = static_cast<uint32_t>(lane);
        }
        const Mesh mesh(tri);
        // Every lane its own material, or all the same one.
        const bool uniform = r.chance(0.5);
        std::vector<float> materials;
        alignas(64) uint32_t material[kPacketWidth];
        for (int lane = 0; lane < kPacketWidth; ++lane) {
            material[lane] = static_cast<uint32_t>(uniform ? 0 : lane);
            if (uniform && lane > 0) continue;
            for (int k = 0; k < 3; ++k) materials.push_back(tri.ambient[k][lane]);
            for (int k = 0; k < 7; ++k) materials.push_back(r.f(0, 1));
        }
        if (uniform)
            for (int lane = 1; lane < kPacketWidth; ++lane)
                for (int k = 0; k < 3; ++k) tri.ambient[k][lane] = tri.ambient[k][0];
        const RenderInstance inst = random_instance(r);
        const HitInstance hinst = hit_instance(inst);
        const uint32_t lanes = static_cast<uint32_t>(1 + r.pick((1 << kPacketWidth) - 1));
        const size_t first = static_cast<size_t>(r.pick(kBlocksPerTile)) * kPacketWidth;
        // Sums and batch entries as an earlier sample left them.
        for (std::vector<double>* layer : {&sums.rgb, &sums.coverage, &sums.normal, &sums.albedo, &sums.ambient})
            for (double& x : *layer) x = r.uniform(0, 4);
        for (float& x : sums.nearest) x = r.chance(0.2) ? std::numeric_limits<float>::infinity() : r.f(0, 2);
        for (PaddedFloats* a : {&batch.kd_r, &batch.ks_b, &batch.glossiness, &batch.px, &batch.ox, &batch.vz, &batch.lit})
            for (size_t i = 0; i < kTilePixels; ++i) a->data()[i] = r.f(0, 1);
        const TileSums before = sums;
        const HitBatch batch_before = batch;

        add_instance_hits(rays, offset2, mesh.view(), materials.data(), material, uniform, hinst, setup, lanes, first,
                          sums, batch);

        for (int lane = 0; lane < kPacketWidth; ++lane) {
            const size_t i = first + static_cast<size_t>(lane);
            const bool on = (lanes >> lane) & 1;
            SCOPED_TRACE(testing::Message() << "round " << round << " lane " << lane << (on ? " on" : " off"));
            if (!on) {
                for (size_t c = 0; c < 3; ++c) {
                    ASSERT_TRUE(same(sums.rgb[c * kTilePixels + i], before.rgb[c * kTilePixels + i]));
                    ASSERT_TRUE(same(sums.normal[c * kTilePixels + i], before.normal[c * kTilePixels + i]));
                }
                ASSERT_TRUE(same(sums.coverage[i], before.coverage[i]));
                ASSERT_TRUE(same(sums.nearest[i], before.nearest[i]));
                ASSERT_TRUE(same(batch.lit.data()[i], batch_before.lit.data()[i]));
                ASSERT_TRUE(same(batch.px.data()[i], batch_before.px.data()[i]));
                continue;
            }
            const ReferenceHit h = reference_hit(rays, tri, inst, setup, lane);
            ASSERT_TRUE(same(sums.coverage[i], before.coverage[i] + 1));
            for (size_t c = 0; c < 3; ++c) {
                const int a = static_cast<int>(c);
                const double ambient = static_cast<double>(tri.ambient[c][lane]) * setup.ambient_sum[c];
                ASSERT_TRUE(same(sums.rgb[c * kTilePixels + i], before.rgb[c * kTilePixels + i] + ambient));
                ASSERT_TRUE(same(sums.ambient[c * kTilePixels + i], before.ambient[c * kTilePixels + i] + ambient));
                ASSERT_TRUE(same(sums.normal[c * kTilePixels + i], before.normal[c * kTilePixels + i] + h.sn[a]))
                    << "axis " << c;
                const float* m = &materials[kMaterialFloats * material[lane]];
                ASSERT_TRUE(same(sums.albedo[c * kTilePixels + i],
                                 before.albedo[c * kTilePixels + i] + static_cast<double>(m[3 + c])));
            }
            const bool closer = !(offset2[lane] >= before.nearest[i]);
            ASSERT_TRUE(same(sums.nearest[i], closer ? offset2[lane] : before.nearest[i]));
            ASSERT_TRUE(same(sums.z[i], closer ? static_cast<float>(h.depth) : before.z[i]));
            ASSERT_TRUE(same(sums.segment_id[i], closer ? hinst.segment_id : before.segment_id[i]));
            if (!h.front) {
                ASSERT_TRUE(same(batch.lit.data()[i], batch_before.lit.data()[i]));
                continue;
            }
            ASSERT_EQ(batch.lit.data()[i], 1.0f);
            const float* m = &materials[kMaterialFloats * material[lane]];
            const PaddedFloats* terms[7] = {&batch.kd_r, &batch.kd_g, &batch.kd_b, &batch.ks_r,
                                            &batch.ks_g, &batch.ks_b, &batch.glossiness};
            for (int f = 0; f < 7; ++f) ASSERT_EQ(terms[f]->data()[i], m[3 + f]) << "material term " << f;
            auto check = [&](const PaddedFloats& x, const PaddedFloats& y, const PaddedFloats& z,
                             const Imath::V3d& want, const char* what) {
                ASSERT_TRUE(same(x.data()[i], static_cast<float>(want.x))) << what;
                ASSERT_TRUE(same(y.data()[i], static_cast<float>(want.y))) << what;
                ASSERT_TRUE(same(z.data()[i], static_cast<float>(want.z))) << what;
            };
            check(batch.px, batch.py, batch.pz, h.position, "position");
            check(batch.ox, batch.oy, batch.oz, h.origin, "shadow origin");
            check(batch.gx, batch.gy, batch.gz, h.gn, "geometric normal");
            check(batch.nx, batch.ny, batch.nz, h.sn, "shading normal");
            check(batch.vx, batch.vy, batch.vz, h.to_eye, "to the eye");
        }
    }
}

TEST(HitKernels, MissesGetInfiniteDepthAndNoIdsWhereNearest) {
    TileSums sums;
    sums.reset(0, 0, kTile, kTile, 0, AovSelection{});
    alignas(64) float offset2[kPacketWidth];
    for (int lane = 0; lane < kPacketWidth; ++lane) {
        offset2[lane] = 0.1f * lane;
        sums.nearest[16 + lane] = 0.75f;
        sums.z[16 + lane] = 5;
        sums.segment_id[16 + lane] = 3;
    }
    add_misses(offset2, 0x00ffu, 16, sums);
    for (int lane = 0; lane < kPacketWidth; ++lane) {
        const bool changed = lane < 8 && offset2[lane] < 0.75f;
        EXPECT_EQ(sums.nearest[16 + lane], changed ? offset2[lane] : 0.75f) << lane;
        EXPECT_EQ(sums.z[16 + lane], changed ? std::numeric_limits<float>::infinity() : 5.0f) << lane;
        EXPECT_EQ(sums.segment_id[16 + lane], changed ? 0.0f : 3.0f) << lane;
    }
}

}  // namespace
}  // namespace peabody
