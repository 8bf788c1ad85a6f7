// Tracing and shading one image of an Embree scene, tiles of 16x16 pixels in
// parallel with oneTBB. Each tile is rendered in waves, one per sample index:
// camera rays for each 4x4-pixel block as a coherent 16-wide packet (samples
// and rays computed across SIMD lanes, render_kernels.h), then the hits'
// Phong terms for each light across lanes, with the shadow rays of each
// light compacted into full 16-wide packets. Each pixel's value depends only
// on (frame, pixel, sample) and the scene, so the image is bit-identical
// whatever the thread count or tile order.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "core/limits.h"
#include "render/camera.h"
#include "render/embree_scene.h"
#include "render/film.h"
#include "render/shading.h"

namespace peabody {

struct RenderSettings {
    int spp = 16;
    uint32_t frame = 1;  // keys the sample pattern
    Falloff falloff = Falloff::None;
    AovSelection aovs;
    // Checked between tiles: when it becomes true the render stops early and
    // its film is incomplete (the caller writes nothing). Not owned.
    const std::atomic<bool>* cancel = nullptr;
    // When set, every packet traced is copied here, by tile (benchmarks).
    struct RayLog* ray_log = nullptr;
};

// Every ray packet a render traced, by tile in the film's tile order, as it
// went to Embree: for benchmarks that trace the very same rays with Embree's
// own calls.
struct RayLog {
    struct Primary {
        RayPacket rays;
        LaneMask valid;
    };
    struct Shadow {
        RayPacket rays;
        LaneMask valid;
        uint32_t scene = 0;  // EmbreeDevice scene
    };
    struct Tile {
        std::vector<Primary> primary;
        std::vector<Shadow> shadow;
    };
    std::vector<Tile> tiles;
};

struct RenderStats {
    uint64_t primary_rays = 0, shadow_rays = 0;
    double seconds = 0;  // tracing and shading only
};

// The light used when a scene has none (documented in docs/rendering.md): a
// white headlight at the camera, so every visible front face is lit and
// nothing is shadowed.
RenderLight default_light(const RenderCamera& camera);

// Embree traces rays only within about +-1.8e18 and float coordinates that
// far out are centimetres apart anyway: a scene, camera or light beyond this
// is refused with a message rather than handed to Embree.
inline constexpr double kMaxCoordinate = kMaxDistanceCm;  // cm

// Throws an input Error when something to render (geometry, a light, the
// camera) lies beyond kMaxCoordinate or is not finite.
void check_render_extent(const EmbreeScene& scene, const std::vector<RenderLight>& lights, const RenderCamera& camera);

// Renders `lights` (normally scene.lights(), or the default light) as seen by
// `camera` into `film`, whose memory is reused when its size and layers
// stay the same (a sequence's frames). Threads come from the caller's oneTBB
// arena.
void render_image(const EmbreeScene& scene, const std::vector<RenderLight>& lights, const RenderCamera& camera,
                  const RenderSettings& settings, Film& film, RenderStats* stats = nullptr);

// The working memory render_image's threads use (each its tile's sums, ray
// packets, hit and shadow batches), kept by a caller that renders frame
// after frame, so that each frame finds it allocated: fresh memory comes
// from the kernel a page fault at a time. Not to be used by two renders at
// once.
class RenderWorkspace {
public:
    RenderWorkspace();
    ~RenderWorkspace();
    RenderWorkspace(const RenderWorkspace&) = delete;
    RenderWorkspace& operator=(const RenderWorkspace&) = delete;

    struct PerThread;  // renderer.cpp's

private:
    friend void render_image(const EmbreeScene&, const std::vector<RenderLight>&, const RenderCamera&,
                             const RenderSettings&, Film&, RenderWorkspace&, RenderStats*);
    std::unique_ptr<PerThread> per_thread_;
};

// render_image with the working memory of `workspace`.
void render_image(const EmbreeScene& scene, const std::vector<RenderLight>& lights, const RenderCamera& camera,
                  const RenderSettings& settings, Film& film, RenderWorkspace& workspace,
                  RenderStats* stats = nullptr);
Film render_image(const EmbreeScene& scene, const std::vector<RenderLight>& lights, const RenderCamera& camera,
                  const RenderSettings& settings, RenderStats* stats = nullptr);

}  // namespace peabody
