#include "render/tile_sums.h"

#include <algorithm>
#include <limits>

namespace peabody {

void TileSums::reset(int x, int y, int tw, int th, size_t light_count, const AovSelection& aovs) {
    x0 = x;
    y0 = y;
    w = tw;
    h = th;
    lights = light_count;
    // Whole tiles' worth whatever the tile's size, so that a thread's
    // arrays keep their memory from tile to tile.
    auto clear = [](std::vector<double>& v, size_t channels, bool used) {
        v.resize(used ? channels * kTilePixels : 0);
        std::fill(v.begin(), v.end(), 0.0);
    };
    clear(rgb, 3, true);
    clear(coverage, 1, true);
    clear(normal, 3, aovs.normal);
    clear(albedo, 3, aovs.albedo);
    clear(ambient, 3, aovs.ambient);
    clear(unlit, 3, aovs.unlit);
    clear(light, 3 * lights, aovs.lights);
    const bool data = aovs.z || aovs.ids;
    auto fill = [data](std::vector<float>& v, float value) {
        v.resize(data ? kTilePixels : 0);
        std::fill(v.begin(), v.end(), value);
    };
    fill(nearest, std::numeric_limits<float>::infinity());
    fill(z, std::numeric_limits<float>::infinity());
    fill(segment_id, 0);
    fill(figure_id, 0);
}

void store_tile(Film& film, const TileSums& acc, int spp) {
    const double inv = 1.0 / spp;
    const size_t lights = film.light_names.size();
    const AovSelection& a = film.aovs;
    constexpr size_t n = kTilePixels;
    for (int y = 0; y < acc.h; ++y)
        for (int x = 0; x < acc.w; ++x) {
            const size_t i = TileSums::entry(x, y);
            const size_t p = static_cast<size_t>(acc.y0 + y) * film.width + acc.x0 + x;
            for (size_t c = 0; c < 3; ++c) film.rgba[4 * p + c] = static_cast<float>(acc.rgb[c * n + i] * inv);
            film.rgba[4 * p + 3] = static_cast<float>(acc.coverage[i] * inv);
            if (a.z) film.z[p] = acc.z[i];
            if (a.ids) {
                film.segment_id[p] = acc.segment_id[i];
                film.figure_id[p] = acc.figure_id[i];
            }
            auto copy3 = [&](bool on, std::vector<float>& out, const std::vector<double>& in) {
                if (!on) return;
                for (size_t c = 0; c < 3; ++c) out[3 * p + c] = static_cast<float>(in[c * n + i] * inv);
            };
            copy3(a.normal, film.normal, acc.normal);
            copy3(a.albedo, film.albedo, acc.albedo);
            copy3(a.ambient, film.ambient, acc.ambient);
            copy3(a.unlit, film.unlit, acc.unlit);
            if (a.lights)
                for (size_t l = 0; l < lights; ++l)
                    for (size_t c = 0; c < 3; ++c)
                        film.lights[3 * (p * lights + l) + c] = static_cast<float>(acc.light[(3 * l + c) * n + i] * inv);
        }
}

}  // namespace peabody
