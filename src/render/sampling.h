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
// points are stratified in both 1D projections and in 2D for any n. In
// float, as the renderer's SIMD kernel (render_kernels.h) computes it, bit
// for bit; n up to 2^24. The rotation that ends each permutation (sampling.cpp)
// draws from the first 65536 values when n is larger, which keeps it a
// permutation.
Imath::V2f cmj_sample(uint32_t s, uint32_t n, uint32_t p);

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
    // The renderer inverts the filter from a float table of the inverse
    // cumulative distribution at kInverseSteps + 1 points, evenly spaced in
    // w = sqrt(2 min(u, 1 - u)), linearly between them: off by less than
    // 1e-3 pixel from the exact inverse, monotone (so it keeps the samples'
    // stratification) and exactly symmetric.
    static constexpr int kInverseSteps = 2048;
    PixelFilter();
    // Offset from the pixel centre, in pixels, for u in [0,1)^2: the exact
    // inverse, in double.
    Imath::V2d offset(const Imath::V2d& u) const { return Imath::V2d(invert(u.x), invert(u.y)); }
    // The renderer's offset for u in [0,1), from the table, bit for bit as
    // its SIMD kernel computes it.
    float offset_f(float u) const;
    const std::vector<float>& inverse_table() const { return inverse_; }

private:
    double invert(double u) const;
    std::vector<float> inverse_;  // kInverseSteps + 1 entries
    std::vector<double> cdf_;  // at kTable + 1 evenly spaced points over [-r, r]
    std::vector<uint16_t> guide_;  // per 1/kGuide step of u: the last interval starting at or below it
};

}  // namespace peabody
