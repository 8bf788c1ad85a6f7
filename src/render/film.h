// The rendered image and its AOVs, in scene-linear float, before any file
// format or display transform is chosen. Every channel is premultiplied by
// coverage (alpha), as OpenEXR expects, except the "data" channels Z,
// segment_id and figure_id, which come unfiltered from the sample nearest the
// pixel centre so that depths and ids stay exact values.
//
// The colour layers add up to the beauty, beauty = ambient + unlit + sum of
// lights, each a linear function of its lights' colours: what relighting
// (render/relight.h) recombines.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace peabody {

// Which layers besides RGBA an image carries.
struct AovSelection {
    bool z = true;
    bool normal = true;   // N.X/Y/Z: world-space shading normal
    bool albedo = true;   // albedo.R/G/B: diffuse colour (node colour when unlit)
    bool ids = true;      // segment_id, figure_id: 1-based, 0 where nothing was hit
    bool ambient = true;  // ambient.R/G/B: sum over lights of ka * ambient_l
    bool unlit = true;    // unlit.R/G/B: node-coloured surfaces, which no light changes
    bool lights = true;   // light.<figure>_<segment>.R/G/B, one per light

    static AovSelection none() { return AovSelection{false, false, false, false, false, false, false}; }
};

struct Film {
    int width = 0, height = 0;
    AovSelection aovs;
    std::vector<std::string> light_names;  // <figure>_<segment>, one per light layer

    std::vector<float> rgba;        // 4 per pixel, row by row from the top
    std::vector<float> z;           // camera-space depth (cm); +inf where nothing was hit
    std::vector<float> normal;      // 3 per pixel
    std::vector<float> albedo;      // 3 per pixel
    std::vector<float> segment_id;  // 1 per pixel
    std::vector<float> figure_id;   // 1 per pixel
    std::vector<float> ambient;     // 3 per pixel
    std::vector<float> unlit;       // 3 per pixel
    std::vector<float> lights;      // 3 per light per pixel: pixel-major, then light

    Film() = default;
    Film(int w, int h, AovSelection a, std::vector<std::string> names);
    // Sizes the film for another image; what it held is overwritten by the
    // next render, not cleared.
    void reset(int w, int h, AovSelection a, std::vector<std::string> names);
    size_t pixels() const { return static_cast<size_t>(width) * height; }
};

}  // namespace peabody
