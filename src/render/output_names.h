// Output file names with a frame number: `shot.####.exr` (one '#' per digit,
// as Blender and Nuke write it) or `shot.%04d.exr` (printf style).
#pragma once

#include <string>

namespace peabody {

// Whether `pattern` holds a frame number field.
bool has_frame_field(const std::string& pattern);

// `pattern` with its frame field replaced by `frame`, zero-padded to the
// field's width (a negative frame keeps its sign before the padding).
// A pattern without a field is returned as it is.
std::string expand_frame_pattern(const std::string& pattern, int frame);

}  // namespace peabody
