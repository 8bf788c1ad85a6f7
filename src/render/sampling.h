// Deterministic sample positions: every sample is a pure function of
// (frame, pixel, sample index), so an image does not depend on the thread
// count or the tile order, and any single pixel can be replayed alone.
#pragma once

#include <Imath/ImathVec.h>

#include <cstdint>
#include <vector>

namespace peabody {

// A 32-bit hash of the frame and pixel, the pattern key of that pixel.
uint32_t pixel_pattern(uint32_t frame, uint32_t x, uint32_t y);

// Sample `s` of `n` of pattern `p` in [0,1)^2: correlated multi-jittered
// sampling (Kensler, "Correlated Multi-Jittered Sampling", Pixar 2013). The n
// points are stratified in both 1D projections and in 2D for any n.
Imath::V2d cmj_sample(uint32_t s, uint32_t n, uint32_t p);

// The reconstruction filter, applied by importance sampling it (as pbrt-v4
// does): each sample is placed about the pixel centre with the filter's
// density and weighs the same, so every sample belongs to one pixel only and
// pixels never need their neighbours' samples. The filter is a Gaussian of
// standard deviation 0.5 pixel truncated at 1.5 pixels (pbrt's default),
// separable, so each axis maps its stratified coordinate through the inverse
// of the 1D cumulative distribution, which keeps the stratification.
class PixelFilter {
public:
    static constexpr double kRadius = 1.5, kSigma = 0.5;
    PixelFilter();
    // Offset from the pixel centre, in pixels, for u in [0,1)^2.
    Imath::V2d offset(const Imath::V2d& u) const { return Imath::V2d(invert(u.x), invert(u.y)); }

private:
    double invert(double u) const;
    std::vector<double> cdf_;  // at kTable + 1 evenly spaced points over [-r, r]
    std::vector<uint16_t> guide_;  // per 1/kGuide step of u: the last interval starting at or below it
};

}  // namespace peabody
