// The renderer's per-lane arithmetic, in float across SIMD lanes: camera
// rays with their samples, and Phong shading with the shadow rays it needs.
// Written once with Google Highway and compiled for several instruction sets
// (SSE4, AVX2, AVX-512 and a portable fallback); the widest this CPU has is
// chosen at run time, so one binary runs at full speed on AVX2 and AVX-512
// machines and still runs on baseline x86-64.
//
// Each lane's result depends only on its own inputs, never on the vector
// width or its neighbours, so images do not depend on how lanes are grouped;
// every function has a scalar reference in sampling.h or tests/ that the
// tests compare against.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "render/camera.h"
#include "render/embree_device.h"

namespace peabody {

// What every pixel's samples share: the sample count, the correlated
// multi-jittered grid (columns x rows) and the pixel filter's inverse table.
struct SampleSetup {
    uint32_t spp = 1, columns = 1, rows = 1;
    const float* filter_inverse = nullptr;  // PixelFilter::inverse_table()
};

// A 4x4 block of pixels, one lane each: lane k is pixel (x0 + k % 4, y0 + k / 4).
struct PixelBlock {
    alignas(64) uint32_t pattern[kPacketWidth];  // pixel_pattern() of each lane's pixel
    LaneMask valid;                              // -1 for the lanes inside the image
    int32_t x0 = 0, y0 = 0;
};

// Sets `block`'s patterns: pixel_pattern(frame, x, y) for each valid lane's
// pixel, 0 for the others.
void block_patterns(uint32_t frame, PixelBlock& block);

// Sample `s` of every valid lane of `block` as a camera ray in `rays` (ray
// id = lane); `offset2` gets each lane's squared distance, in pixels, from
// its pixel's centre. The sample positions equal cmj_sample_f and
// PixelFilter::offset_f exactly.
void camera_packet(const CameraBasis& camera, const SampleSetup& samples, const PixelBlock& block, uint32_t s,
                   RayPacket& rays, float* offset2);

// Float arrays padded for whole vectors: `size` entries and room for one
// more vector's worth, as Highway's compressing stores may write it.
struct PaddedFloats {
    std::vector<float> v;
    void resize(size_t n) { v.resize(n + kPacketWidth); }
    float* data() { return v.data(); }
    const float* data() const { return v.data(); }
};

// The hits of one wave of primary rays over a tile, ready for the lights,
// structure of arrays: entry i is the tile's pixel i (render/tile_sums.h's
// order), lit or not. Positions and directions are world space and unit
// length where they are directions.
struct HitBatch {
    size_t count = 0;
    PaddedFloats px, py, pz;     // hit point
    PaddedFloats ox, oy, oz;     // shadow rays' origin: the hit point pushed off the surface
    PaddedFloats gx, gy, gz;     // geometric normal, towards the front side
    PaddedFloats nx, ny, nz;     // shading normal
    PaddedFloats vx, vy, vz;     // towards the eye
    PaddedFloats kd_r, kd_g, kd_b, ks_r, ks_g, ks_b, glossiness;
    PaddedFloats lit;            // 1 where lights apply (a hit on the front of a material), 0 elsewhere

    void reserve(size_t n);
};

struct LightSample {
    float position[3];
    bool inverse_square = false;  // Falloff::InverseSquare
};

// The shadow rays of one light over a HitBatch, compacted: entry j is for
// hit `hit[j]`. What the light gives each hit of the batch if nothing lies
// between, the light's colour times (r, g, b), is kept by batch entry, and
// `visible` says (1, else 0) where it does reach: for the hits with a
// shadow ray, whoever traces them sets it.
struct ShadowStream {
    size_t count = 0;
    std::vector<uint32_t> hit;
    PaddedFloats ox, oy, oz, dx, dy, dz, tfar;  // by stream entry
    PaddedFloats r, g, b, visible;              // by batch entry

    void reserve(size_t n);
};

// Phong shading of `light` at every lit hit of `hits` that faces it
// (render/shading.h's phong_direct and falloff_scale, in float, for a white
// light): appends a shadow ray and the light's contribution for each hit the
// light would brighten, none for the others.
void shade_light(const HitBatch& hits, const LightSample& light, ShadowStream& out);

// Adds light `st` of colour `color` to the first `entries` entries of the
// sums `rgb` and, unless null, `layer` (three planes each, `plane` doubles
// apart: render/tile_sums.h) where it is visible: color times (r, g, b) in
// double, as phong_direct multiplies the colour in.
void add_light(const ShadowStream& st, const double* color, size_t entries, size_t plane, double* rgb, double* layer);

}  // namespace peabody
