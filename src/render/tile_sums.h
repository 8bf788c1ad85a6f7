// One tile's per-pixel sums while it is rendered, and their copy into the
// film. The sums are kept in double, each pixel's in sample order, and only
// for the layers the film keeps.
//
// Pixels are in packet order: the tile is 4x4 blocks of 4x4 pixels, block
// b's pixels are entries 16 b to 16 b + 15, lane by lane as the block's
// packet holds them (render_kernels.h, PixelBlock). A packet's hits are then
// 16 consecutive entries of every layer, and adding them is whole-vector
// work (hit_kernels.h).
#pragma once

#include <cstddef>
#include <vector>

#include "render/film.h"

namespace peabody {

inline constexpr int kTile = 16;  // pixels; a multiple of the 4x4 packet block
inline constexpr int kBlock = 4;
inline constexpr int kBlocksPerTile = (kTile / kBlock) * (kTile / kBlock);
inline constexpr int kTilePixels = kTile * kTile;

struct TileSums {
    int x0 = 0, y0 = 0, w = 0, h = 0;
    size_t lights = 0;
    // Channel c of a three-channel layer at [c * kTilePixels + entry];
    // light l's channel c at [(3 * l + c) * kTilePixels + entry]. A layer
    // left out is empty.
    std::vector<double> rgb, coverage, normal, albedo, ambient, unlit, light;
    // The data layers' sample: the one nearest the pixel centre (its
    // squared distance in `nearest`).
    std::vector<float> nearest, z, segment_id, figure_id;

    // Starts the tile of w x h pixels at (x, y) of the image, every sum 0.
    void reset(int x, int y, int tw, int th, size_t light_count, const AovSelection& aovs);

    // The entry of pixel (x, y) of the tile.
    static size_t entry(int x, int y) {
        return static_cast<size_t>((y / kBlock) * (kTile / kBlock) + x / kBlock) * (kBlock * kBlock) +
               static_cast<size_t>((y % kBlock) * kBlock + x % kBlock);
    }
};

// Copies a tile's sums into the film, divided by the sample count.
void store_tile(Film& film, const TileSums& sums, int spp);

}  // namespace peabody
