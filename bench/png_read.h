// Reading back the PNGs `peabody render` writes, to check them: 8-bit RGB or
// RGBA, not interlaced, decoded with zlib alone. The shot benchmark's
// process also runs the minimal renderer, which must not pay for loading
// OpenImageIO and the 260 libraries it brings (about half a second at
// every start on the development machine), so it does not link it.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace peabody::bench {

struct PngImage {
    int width = 0, height = 0, channels = 0;  // 3 (RGB) or 4 (RGBA)
    std::vector<uint8_t> pixels;              // row by row, top first, `channels` bytes a pixel
};

// Decodes the file at `path`; throws std::runtime_error when it is not a PNG
// of that kind or does not decode.
PngImage read_png(const std::string& path);

}  // namespace peabody::bench
