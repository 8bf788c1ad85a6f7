// Relighting a rendered image by recombining its layers (docs/relight.md).
//
// Every colour layer is linear in the lights' colours (docs/rendering.md
// "Shading"): light.<name> is color_l (per channel) times a factor that
// depends only on geometry and materials, ambient is ka times the sum of the
// lights' ambient colours, unlit does not depend on lights at all. So new
// colours give, channel by channel,
//
//     light'   = light   * color'_l / color_l
//     ambient' = ambient * (sum of ambient'_l) / (sum of ambient_l)
//     beauty'  = ambient' + unlit + sum of light'
//
// which is the beauty a fresh render with the new colours gives, up to the
// rounding of the stored layers. A channel rendered as 0 holds nothing to
// scale: asking for a non-zero value there is an error. Errors are thrown as
// Error (core/error.h).
#pragma once

#include <Imath/ImathVec.h>

#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "render/light_record.h"

namespace peabody {

// One light's new state.
struct LightSetting {
    std::string layer;
    bool off = false;  // colour (0,0,0) and ambient (0,0,0)
    Imath::V3d color;  // when not off: the new colour; the ambient colour stays
};

// A new lighting, relative to the one rendered.
struct Relighting {
    std::vector<LightSetting> lights;   // by layer name; the last setting of a light wins
    Imath::V3d ambient_scale{1, 1, 1};  // multiplies every light's ambient colour, after `lights`
};

// Throws an input Error "no light 'x' in IMAGE (lights: a, b) (did you mean
// 'a'?)", IMAGE being `image`, unless `layer` names one of `rendered`.
void check_light(const std::vector<LightRecord>& rendered, const std::string& layer,
                 const std::string& image = "the image");

// The lights after `change`. Throws an input Error for a setting naming no
// light (check_light).
std::vector<LightRecord> apply_relighting(const std::vector<LightRecord>& rendered, const Relighting& change);

// The lighting that shows one light alone: light `index` as rendered, with
// its own ambient colour; every other light off.
Relighting light_alone(const std::vector<LightRecord>& rendered, size_t index);

// Per-channel factors from the rendered lights to the relit ones (same
// layers, same order).
struct LayerScales {
    std::vector<Imath::V3d> lights;
    Imath::V3d ambient{1, 1, 1};
};

// Throws an Error naming the light (or the ambient layer) and the channel
// when a channel rendered as 0 is asked to become non-zero
// (unscalable_layer).
LayerScales layer_scales(const std::vector<LightRecord>& rendered, const std::vector<LightRecord>& relit);

// The layer layer_scales cannot scale from `rendered` to `relit` (the same
// lights): the first light with a channel rendered as 0 asked to become
// non-zero, by its index, else rendered.size() when the ambient layer has
// such a channel; nothing when every layer scales.
std::optional<size_t> unscalable_layer(const std::vector<LightRecord>& rendered, const std::vector<LightRecord>& relit);

// Where an image's colour layers are among its interleaved channels.
struct LayerChannels {
    std::array<int, 3> beauty{}, ambient{}, unlit{};
    int alpha = -1;
    std::vector<std::array<int, 3>> lights;  // in the order of the image's LightRecords
};

// Finds R G B (A), ambient.*, unlit.* and light.<layer>.* among `channels`.
// Throws an Error naming the first missing layer.
LayerChannels find_layer_channels(const std::vector<std::string>& channels, const std::vector<LightRecord>& lights);

// Rewrites, in `pixels` (count pixels of nch interleaved channels), the
// light and ambient layers by `scales` and the beauty as their sum with the
// unlit layer. Everything else is left alone. Sums are made in double.
void relight_pixels(float* pixels, size_t count, size_t nch, const LayerChannels& channels, const LayerScales& scales);

// The beauty relight_pixels would write, as premultiplied RGBA (4 floats a
// pixel; alpha copied, or 1 without an alpha channel), leaving `pixels` alone.
std::vector<float> relit_beauty(const float* pixels, size_t count, size_t nch, const LayerChannels& channels,
                                const LayerScales& scales);

}  // namespace peabody
