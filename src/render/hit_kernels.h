// The renderer's per-hit arithmetic, in double across SIMD lanes: from what
// Embree returns for a packet of primary rays (instance, triangle, u, v, t)
// to each hit's world-space normals, point and shadow-ray origin, added to
// the tile's sums and set out for the lights. Written with Google Highway
// and chosen at run time, like render_kernels.h.
//
// Every lane gives, bit for bit, what the scalar code in tests/
// hit_kernels_test.cpp gives (Imath's vector and matrix operations, in
// their order, and render/ray_offset.h): each multiply, add, division and
// square root is done alone and correctly rounded, in the same order, so
// the vector width changes nothing.
#pragma once

#include <cstddef>
#include <cstdint>

#include "render/embree_device.h"
#include "render/film.h"
#include "render/render_kernels.h"
#include "render/tile_sums.h"

namespace peabody {

// The mesh a group of a packet's lanes hit, as RenderMesh holds it.
struct HitMesh {
    const float* triangle_normal = nullptr;  // 3 per triangle
    const float* corner_normal = nullptr;    // 9 per triangle: 3 per corner
    const uint32_t* indices = nullptr;       // 3 per triangle
    const float* positions = nullptr;        // 3 per vertex, then one float of padding
    size_t triangles = 0;
};

// The scene's materials as hits read them: ShadingMaterial's ten floats
// (ambient, diffuse and specular colours, glossiness) one after the other,
// material after material.
inline constexpr size_t kMaterialFloats = 10;

// An instance's placement, as hits on it need it.
struct HitInstance {
    double normal_to_world[3][3];  // RenderInstance's, row vectors
    double object_to_world[4][4];
    bool affine = true;            // RenderInstance::affine
    double stretch = 1, inverse_stretch = 1;
    float segment_id = 0, figure_id = 0;  // the id layers' values
};

// What every packet of an image shares.
struct HitSetup {
    double forward[3];        // the camera's unit view axis, CameraBasis::forward
    double camera_origin[3];  // RenderCamera::origin()
    double ambient_sum[3];    // the lights' ambient colours, summed
    bool lights = false;      // whether there are lights: hits are lit only then
    AovSelection aovs;
};

// Adds the hits of the lanes `lanes` (bit k for lane k) of `rays`, which
// all hit triangles of `mesh` placed by `instance`, to `sums` at entries
// `first` + k: coverage, the ambient term, the normal, albedo and ambient
// layers, and the data layers where the sample is the nearest to its
// pixel's centre yet (`offset2`, camera_packet's). Lane k's material is
// entry material[k] of `materials` (every lane's must be an entry); when
// `uniform` they are all material[first lane of `lanes`]. Those on the front
// side of their triangle, when there are lights, are set out in `batch` at
// the same entries for the lights (lit = 1, the material's diffuse and
// specular colours and glossiness); no other entry of `batch` or `sums` is
// changed.
void add_instance_hits(const RayPacket& rays, const float* offset2, const HitMesh& mesh, const float* materials,
                       const uint32_t* material, bool uniform, const HitInstance& instance, const HitSetup& setup,
                       uint32_t lanes, size_t first, TileSums& sums, HitBatch& batch);

// The data layers of the lanes `lanes`, which hit nothing: infinite depth
// and no ids where the sample is the nearest to its pixel's centre yet.
void add_misses(const float* offset2, uint32_t lanes, size_t first, TileSums& sums);

}  // namespace peabody
