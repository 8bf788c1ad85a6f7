// Comparing a render with its reference image under three thresholds, and
// the pictures a person looks at when they differ. Used by `peabody golden
// check` (docs/golden.md), hence by the project's own golden tests.
//
// The thresholds, as in OpenImageIO's testsuite (idiff -fail, -failpercent,
// -hardfail):
//   value             a pixel fails when any channel differs by more than this
//   failing_fraction  the most failing pixels allowed, as a fraction of all
//   max_error         no channel of any pixel may differ by more than this
// An image passes when failing pixels <= floor(failing_fraction * pixels)
// and the largest difference <= max_error.
#pragma once

#include <string>

namespace peabody {

struct CompareThresholds {
    double value = 0.001;
    double failing_fraction = 0.001;
    double max_error = 0.0;
};

struct ImageComparison {
    long long pixels = 0;
    long long failing = 0;  // pixels with a channel beyond thresholds.value
    long long allowed = 0;  // floor(failing_fraction * pixels)
    double max_error = 0;   // the largest difference of any channel
    int max_x = 0, max_y = 0;
    std::string max_channel;
    double brightest_reference = 0;  // the largest value of the reference
    bool pass = false;

    double failing_percent() const { return pixels > 0 ? 100.0 * static_cast<double>(failing) / pixels : 0.0; }
};

// Compares every channel of `rendered` with `reference` (float, whatever
// the files hold). Throws an Error when the two cannot be compared: one
// cannot be read, or they differ in size or channels.
ImageComparison compare_images(const std::string& reference, const std::string& rendered,
                               const CompareThresholds& thresholds);

// The largest value of any channel of the image at `path` (for a cap
// derived from the brightest value). Throws an Error when it cannot be read.
double brightest_value(const std::string& path);

// Writes the pictures of a failing comparison, each atomically:
//   diff_exr  |rendered - reference| per channel, float EXR
//   diff_png  where it fails, display-referred: the reference dimmed to grey,
//             failing pixels red from dark (just past `value`) to full (at or
//             past max_error, or where max_error is not above `value`, as
//             under the exact rule, at the largest difference in the image)
// Throws an Error when either cannot be read or written.
void write_difference_images(const std::string& reference, const std::string& rendered,
                             const CompareThresholds& thresholds, const std::string& diff_exr,
                             const std::string& diff_png);

}  // namespace peabody
