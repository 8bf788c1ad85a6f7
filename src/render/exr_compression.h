// The compressions an EXR may be written with, OpenEXR's names as
// OpenImageIO takes them. Header-only, so that the peabody executable can
// offer them as `render --compression`'s choices (--help, completion)
// without linking the renderer; check_image_output refuses any other.
#pragma once

#include <array>
#include <string_view>

namespace peabody {

inline constexpr std::array<std::string_view, 10> kExrCompressions{"none", "rle",  "zips", "zip",  "piz",
                                                                   "pxr24", "b44", "b44a", "dwaa", "dwab"};

}  // namespace peabody
