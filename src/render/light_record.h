// The lights an image was rendered with, as its metadata records them
// (`peabody:lights`, docs/rendering.md): each light's layer name and its
// colour and ambient colour as evaluated at the image's frame (light motions
// animate colours). Relighting (render/relight.h) needs the original colours
// to rescale the layers, so the text is lossless: every number is written as
// the shortest decimal that reads back to the same double.
#pragma once

#include <Imath/ImathVec.h>

#include <string>
#include <vector>

namespace peabody {

struct LightRecord {
    std::string layer;          // <figure>_<segment>: the light's EXR layer is light.<layer>.R/G/B
    Imath::V3d color, ambient;  // at the image's frame
};

// The attribute's text: a JSON array, one object per light in layer order,
// e.g. [{"layer":"key_bulb","color":[1,0.8,0.6],"ambient":[0.05,0.05,0.05]}].
std::string lights_to_text(const std::vector<LightRecord>& lights);

// Parses that text. Throws an Error saying what is wrong and where.
std::vector<LightRecord> lights_from_text(const std::string& text);

}  // namespace peabody
