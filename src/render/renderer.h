// Tracing and shading one image of an Embree scene: primary rays in coherent
// 8-wide packets over 4x2-pixel blocks, one shadow packet per light, tiles in
// parallel with oneTBB. Each pixel's value depends only on (frame, pixel,
// sample) and the scene, so the image is bit-identical whatever the thread
// count or tile order.
#pragma once

#include <atomic>
#include <cstdint>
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

// An error message when something to render lies beyond kMaxCoordinate or
// is not finite; empty when the render can go ahead.
std::string check_render_extent(const EmbreeScene& scene, const std::vector<RenderLight>& lights,
                                const RenderCamera& camera);

// Renders `lights` (normally scene.lights(), or the default light) as seen by
// `camera`. Threads come from the caller's oneTBB arena.
Film render_image(const EmbreeScene& scene, const std::vector<RenderLight>& lights, const RenderCamera& camera,
                  const RenderSettings& settings, RenderStats* stats = nullptr);

}  // namespace peabody
