#include "render/sampling.h"

#include <algorithm>
#include <cmath>

namespace peabody {

namespace {

constexpr int kTable = 1024;
constexpr int kGuide = 4096;  // a power of two: u * kGuide is exact

// Kensler's hashed permutation of [0, l) keyed on p. Its last step, a
// rotation by p modulo l in the paper, is a rotation by ((p >> 16) * l) >> 16
// here: as good a key and, without a division, cheap across SIMD lanes.
uint32_t permute(uint32_t i, uint32_t l, uint32_t p) {
    uint32_t w = l - 1;
    w |= w >> 1;
    w |= w >> 2;
    w |= w >> 4;
    w |= w >> 8;
    w |= w >> 16;
    do {
        i ^= p;
        i *= 0xe170893d;
        i ^= p >> 16;
        i ^= (i & w) >> 4;
        i ^= p >> 8;
        i *= 0x0929eb3f;
        i ^= p >> 23;
        i ^= (i & w) >> 1;
        i *= 1 | p >> 27;
        i *= 0x6935fa69;
        i ^= (i & w) >> 11;
        i *= 0x74dcb303;
        i ^= (i & w) >> 2;
        i *= 0x9e501cc3;
        i ^= (i & w) >> 2;
        i *= 0xc860a3df;
        i &= w;
        i ^= i >> 5;
    } while (i >= l);
    const uint32_t x = i + (((p >> 16) * l) >> 16);
    return x >= l ? x - l : x;
}

// 24 hashed bits as a float in [0, 1), exact.
float rand_unit(uint32_t i, uint32_t p) {
    i ^= p;
    i ^= i >> 17;
    i ^= i >> 10;
    i *= 0xb36534e5;
    i ^= i >> 12;
    i ^= i >> 21;
    i *= 0x93fc4795;
    i ^= 0xdf6e307f;
    i ^= i >> 17;
    i *= 1 | p >> 18;
    return static_cast<float>(i >> 8) * (1.0f / 16777216.0f);
}

uint32_t mix(uint32_t h) {  // the finaliser of MurmurHash3
    h ^= h >> 16;
    h *= 0x85ebca6b;
    h ^= h >> 13;
    h *= 0xc2b2ae35;
    h ^= h >> 16;
    return h;
}

double gaussian(double x) { return std::exp(-x * x / (2 * PixelFilter::kSigma * PixelFilter::kSigma)); }

}  // namespace

uint32_t pixel_pattern(uint32_t frame, uint32_t x, uint32_t y) {
    return mix(mix(mix(frame * 0x9e3779b9u + 0x7f4a7c15u) ^ x) + y * 0x632be5abu);
}

Imath::V2f cmj_sample(uint32_t s, uint32_t n, uint32_t p) {
    const uint32_t m = std::max<uint32_t>(1, static_cast<uint32_t>(std::sqrt(static_cast<double>(n))));
    const uint32_t rows = (n + m - 1) / m;
    s = permute(s, n, p * 0x51633e2d);
    // s / m and s % m as the kernel computes them, through float.
    uint32_t sd = static_cast<uint32_t>(std::floor((static_cast<float>(s) + 0.5f) / static_cast<float>(m)));
    // Through float the quotient can be one off for s above 2^23; one step
    // each way puts it right.
    if (sd * m > s) --sd;
    if (s - sd * m > m - 1) ++sd;
    const uint32_t sm = s - sd * m;
    const uint32_t sx = permute(sm, m, p * 0x68bc21eb);
    const uint32_t sy = permute(sd, rows, p * 0x02e5be93);
    const float jx = rand_unit(s, p * 0x967a889b), jy = rand_unit(s, p * 0x368cc8b7);
    const float fm = static_cast<float>(m), frows = static_cast<float>(rows);
    // Both below 1 against rounding at the top end.
    constexpr float kBelowOne = 0x1.fffffep-1f;
    return Imath::V2f(std::min((static_cast<float>(sm) + (static_cast<float>(sy) + jx) / frows) / fm, kBelowOne),
                      std::min((static_cast<float>(sd) + (static_cast<float>(sx) + jy) / fm) / frows, kBelowOne));
}

PixelFilter::PixelFilter() : cdf_(kTable + 1) {
    // Truncated Gaussian, shifted down so it reaches zero at the radius
    // instead of stepping there.
    const double floor = gaussian(kRadius);
    double sum = 0;
    cdf_[0] = 0;
    for (int i = 1; i <= kTable; ++i) {
        const double x0 = -kRadius + 2 * kRadius * (i - 1) / kTable, x1 = -kRadius + 2 * kRadius * i / kTable;
        // Trapezoid rule on a fine table: exact enough that the filter's
        // shape errors are far below a half-float's precision.
        sum += 0.5 * (std::max(0.0, gaussian(x0) - floor) + std::max(0.0, gaussian(x1) - floor)) * (x1 - x0);
        cdf_[i] = sum;
    }
    for (double& c : cdf_) c /= sum;
    guide_.resize(kGuide + 1);
    int i = 0;
    for (int k = 0; k <= kGuide; ++k) {
        while (i < kTable - 1 && cdf_[i + 1] <= static_cast<double>(k) / kGuide) ++i;
        guide_[k] = static_cast<uint16_t>(i);
    }
    // Near the filter's edges the inverse has a square-root shape (the
    // density falls linearly to zero there), which a table uniform in u
    // would follow badly; uniform in w = sqrt(2 min(u, 1 - u)) it is smooth.
    inverse_.resize(kInverseSteps + 1);
    for (int k = 0; k <= kInverseSteps; ++k) {
        const double w = static_cast<double>(k) / kInverseSteps;
        inverse_[k] = k == 0 ? static_cast<float>(-kRadius) : static_cast<float>(invert(w * w / 2));
    }
}

float PixelFilter::offset_f(float u) const {
    const bool upper = u > 0.5f;
    const float v = upper ? 1.0f - u : u;  // exact
    const float t = std::sqrt(v + v) * static_cast<float>(kInverseSteps);
    const int k = std::min(static_cast<int>(t), kInverseSteps - 1);
    const float f = t - static_cast<float>(k);
    const float a = inverse_[k], b = inverse_[k + 1];
    const float x = a + f * (b - a);
    return upper ? -x : x;
}

double PixelFilter::invert(double u) const {
    // The guide table jumps straight to the right interval or just below it;
    // a binary search over the 1025 values, twice per sample, cost more than
    // tracing (its branches mispredict). The interval found is the same.
    int i = guide_[static_cast<int>(u * kGuide)];
    while (i < kTable - 1 && cdf_[i + 1] <= u) ++i;
    const double span = cdf_[i + 1] - cdf_[i];
    const double t = span > 0 ? (u - cdf_[i]) / span : 0.5;
    return -kRadius + 2 * kRadius * (i + t) / kTable;
}

}  // namespace peabody
