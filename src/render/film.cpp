#include "render/film.h"

#include <limits>

namespace peabody {

Film::Film(int w, int h, AovSelection a, std::vector<std::string> names)
    : width(w), height(h), aovs(a), light_names(std::move(names)) {
    const size_t n = pixels();
    rgba.assign(n * 4, 0.0f);
    if (aovs.z) z.assign(n, std::numeric_limits<float>::infinity());
    if (aovs.normal) normal.assign(n * 3, 0.0f);
    if (aovs.albedo) albedo.assign(n * 3, 0.0f);
    if (aovs.ids) {
        segment_id.assign(n, 0.0f);
        figure_id.assign(n, 0.0f);
    }
    if (aovs.ambient) ambient.assign(n * 3, 0.0f);
    if (aovs.unlit) unlit.assign(n * 3, 0.0f);
    if (aovs.lights) lights.assign(n * 3 * light_names.size(), 0.0f);
}

}  // namespace peabody
