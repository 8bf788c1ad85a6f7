#include "render/relight.h"

#include <fmt/format.h>

#include "core/error.h"
#include "core/suggest.h"

namespace peabody {

namespace {

const char* const kChannelNames[] = {"red", "green", "blue"};

// The factor that turns `from` into `to`; 0 when `from` is 0 (a channel 0
// in both stays 0: its layer holds zeros; unscalable_channel finds the
// others).
double ratio(double from, double to) { return from != 0 ? to / from : 0; }

// The first channel no factor scales from `from` to `to`: 0 in `from`, not
// in `to`; -1 when there is none.
int unscalable_channel(const Imath::V3d& from, const Imath::V3d& to) {
    for (int c = 0; c < 3; ++c)
        if (from[c] == 0 && to[c] != 0) return c;
    return -1;
}

// The lights' ambient colours added up: what the ambient layer was rendered
// with (ka times this sum).
Imath::V3d ambient_sum(const std::vector<LightRecord>& lights) {
    Imath::V3d sum(0, 0, 0);
    for (const LightRecord& l : lights) sum += l.ambient;
    return sum;
}

std::string triplet_text(const Imath::V3d& v) { return fmt::format("({}, {}, {})", v.x, v.y, v.z); }

// One colour: unlit + ambient * a + sum of light_l * s_l, in double.
void relit_pixel(const float* px, const LayerChannels& ch, const LayerScales& scales, double out[3]) {
    for (int c = 0; c < 3; ++c) {
        double sum = double(px[ch.unlit[c]]) + double(px[ch.ambient[c]]) * scales.ambient[c];
        for (size_t l = 0; l < ch.lights.size(); ++l) sum += double(px[ch.lights[l][c]]) * scales.lights[l][c];
        out[c] = sum;
    }
}

}  // namespace

void check_light(const std::vector<LightRecord>& rendered, const std::string& layer, const std::string& image) {
    std::vector<std::string_view> names;
    std::string list;
    for (const LightRecord& l : rendered) {
        if (l.layer == layer) return;
        names.push_back(l.layer);
        list += (list.empty() ? "" : ", ") + l.layer;
    }
    throw input_error(fmt::format("no light '{}' in {} ({}){}", layer, image,
                                  list.empty() ? "it has none" : "lights: " + list, did_you_mean(layer, names)));
}

std::vector<LightRecord> apply_relighting(const std::vector<LightRecord>& rendered, const Relighting& change) {
    std::vector<LightRecord> relit = rendered;
    for (const LightSetting& s : change.lights) {
        check_light(rendered, s.layer);
        for (size_t i = 0; i < rendered.size(); ++i) {
            if (rendered[i].layer != s.layer) continue;
            // Each setting starts from the light as rendered, so the last
            // one for a light is the whole of its new state.
            relit[i] = rendered[i];
            if (s.off)
                relit[i].color = relit[i].ambient = Imath::V3d(0, 0, 0);
            else
                relit[i].color = s.color;
        }
    }
    for (LightRecord& l : relit)
        for (int c = 0; c < 3; ++c) l.ambient[c] *= change.ambient_scale[c];
    return relit;
}

Relighting light_alone(const std::vector<LightRecord>& rendered, size_t index) {
    Relighting r;
    for (size_t i = 0; i < rendered.size(); ++i)
        if (i != index) r.lights.push_back(LightSetting{rendered[i].layer, true, {}});
    return r;
}

std::optional<size_t> unscalable_layer(const std::vector<LightRecord>& rendered,
                                       const std::vector<LightRecord>& relit) {
    for (size_t l = 0; l < rendered.size(); ++l)
        if (unscalable_channel(rendered[l].color, relit[l].color) >= 0) return l;
    if (unscalable_channel(ambient_sum(rendered), ambient_sum(relit)) >= 0) return rendered.size();
    return std::nullopt;
}

LayerScales layer_scales(const std::vector<LightRecord>& rendered, const std::vector<LightRecord>& relit) {
    if (relit.size() != rendered.size()) throw Error("the relit lights are not the lights rendered");
    const Imath::V3d ambient_from = ambient_sum(rendered), ambient_to = ambient_sum(relit);
    if (const std::optional<size_t> l = unscalable_layer(rendered, relit); l && *l < rendered.size()) {
        const int c = unscalable_channel(rendered[*l].color, relit[*l].color);
        throw Error(fmt::format(
            "light '{}' was rendered with no {} (colour {}), so its layer has no {} to scale to {}; render it with "
            "some {} first",
            rendered[*l].layer, kChannelNames[c], triplet_text(rendered[*l].color), kChannelNames[c],
            relit[*l].color[c], kChannelNames[c]));
    } else if (l) {
        const int c = unscalable_channel(ambient_from, ambient_to);
        throw Error(fmt::format(
            "the lights were rendered with no {} ambient (their ambient colours add up to {}), so the ambient layer "
            "holds no {} to scale to {}",
            kChannelNames[c], triplet_text(ambient_from), kChannelNames[c], ambient_to[c]));
    }
    LayerScales scales;
    scales.lights.assign(rendered.size(), Imath::V3d(1, 1, 1));
    for (size_t l = 0; l < rendered.size(); ++l)
        for (int c = 0; c < 3; ++c) scales.lights[l][c] = ratio(rendered[l].color[c], relit[l].color[c]);
    for (int c = 0; c < 3; ++c) scales.ambient[c] = ratio(ambient_from[c], ambient_to[c]);
    return scales;
}

LayerChannels find_layer_channels(const std::vector<std::string>& channels, const std::vector<LightRecord>& lights) {
    auto index = [&](const std::string& name) {
        for (size_t i = 0; i < channels.size(); ++i)
            if (channels[i] == name) return static_cast<int>(i);
        return -1;
    };
    auto layer = [&](const std::string& prefix, std::array<int, 3>& at) {
        const char* rgb[] = {"R", "G", "B"};
        for (int c = 0; c < 3; ++c)
            if ((at[c] = index(prefix + rgb[c])) < 0) return false;
        return true;
    };
    LayerChannels found;
    if (!layer("", found.beauty)) throw Error("it has no R, G and B channels");
    found.alpha = index("A");
    if (!layer("ambient.", found.ambient)) throw Error("it has no ambient layer (ambient.R/G/B)");
    if (!layer("unlit.", found.unlit)) throw Error("it has no unlit layer (unlit.R/G/B)");
    found.lights.assign(lights.size(), {});
    for (size_t l = 0; l < lights.size(); ++l)
        if (!layer("light." + lights[l].layer + ".", found.lights[l]))
            throw Error(
                fmt::format("it has no layer for its light '{}' (light.{}.R/G/B)", lights[l].layer, lights[l].layer));
    return found;
}

void relight_pixels(float* pixels, size_t count, size_t nch, const LayerChannels& ch, const LayerScales& scales) {
    for (size_t p = 0; p < count; ++p) {
        float* px = pixels + p * nch;
        double beauty[3];
        // The beauty from the unrounded scaled layers: one rounding, not two.
        relit_pixel(px, ch, scales, beauty);
        for (int c = 0; c < 3; ++c) {
            px[ch.ambient[c]] = static_cast<float>(double(px[ch.ambient[c]]) * scales.ambient[c]);
            for (size_t l = 0; l < ch.lights.size(); ++l)
                px[ch.lights[l][c]] = static_cast<float>(double(px[ch.lights[l][c]]) * scales.lights[l][c]);
            px[ch.beauty[c]] = static_cast<float>(beauty[c]);
        }
    }
}

std::vector<float> relit_beauty(const float* pixels, size_t count, size_t nch, const LayerChannels& ch,
                                const LayerScales& scales) {
    std::vector<float> rgba(count * 4);
    for (size_t p = 0; p < count; ++p) {
        const float* px = pixels + p * nch;
        double beauty[3];
        relit_pixel(px, ch, scales, beauty);
        for (int c = 0; c < 3; ++c) rgba[4 * p + c] = static_cast<float>(beauty[c]);
        rgba[4 * p + 3] = ch.alpha >= 0 ? px[ch.alpha] : 1.0f;
    }
    return rgba;
}

}  // namespace peabody
