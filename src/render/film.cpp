#include "render/film.h"

#include <limits>

namespace peabody {

Film::Film(int w, int h, AovSelection a, std::vector<std::string> names) { reset(w, h, a, std::move(names)); }

void Film::reset(int w, int h, AovSelection a, std::vector<std::string> names) {
    width = w;
    height = h;
    aovs = a;
    light_names = std::move(names);
    const size_t n = pixels();
    // A film reused for a sequence's frames keeps its memory and is not
    // cleared: render_image writes every value of every layer it keeps. A
    // layer left out is emptied.
    auto layer = [n](std::vector<float>& v, bool on, size_t per_pixel, float value) { v.resize(on ? n * per_pixel : 0, value); };
    layer(rgba, true, 4, 0.0f);
    layer(z, aovs.z, 1, std::numeric_limits<float>::infinity());
    layer(normal, aovs.normal, 3, 0.0f);
    layer(albedo, aovs.albedo, 3, 0.0f);
    layer(segment_id, aovs.ids, 1, 0.0f);
    layer(figure_id, aovs.ids, 1, 0.0f);
    layer(ambient, aovs.ambient, 3, 0.0f);
    layer(unlit, aovs.unlit, 3, 0.0f);
    layer(lights, aovs.lights, 3 * light_names.size(), 0.0f);
}

}  // namespace peabody
