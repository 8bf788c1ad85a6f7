// What `peabody golden check` shows: the table on stdout and the HTML report
// with reference, new render and difference side by side (docs/golden.md).
// Both are plain functions of the results, with nothing that changes from
// run to run (no date, no absolute path), so a report can itself be
// compared.
#pragma once

#include <string>
#include <vector>

#include "golden_manifest.h"
#include "render/image_compare.h"

namespace peabody::cli {

struct FrameVerdict {
    int frame = 0;
    // Empty when compared; else why not ("no reference frame.0007.exr", a
    // size mismatch, ...), which fails the frame.
    std::string problem;
    ImageComparison comparison;
    // Files of a failing frame in the report folder, relative to it; empty
    // when not written.
    std::string reference_png, new_png, diff_png, diff_exr, new_exr;

    bool pass() const { return problem.empty() && comparison.pass; }
    // "pass", or "FAIL: 499 pixels past 0.001 (19 allowed)", ...
    std::string verdict(const CompareThresholds& t) const;
};

// Which rule a check compares by (docs/golden.md "Exact or within
// thresholds"): where the frames were recorded with this peabody, this
// Embree and the same Embree kernels, renders are bit-identical and every
// pixel must match; elsewhere the manifest's thresholds apply.
struct GoldenRule {
    bool exact = false;
    std::string why;                // "recorded with peabody 0.1.0, Embree 3.13.5 (AVX512 kernels), as here"
    CompareThresholds thresholds;  // what the frames are compared under: all 0 when exact
};

// The rule for frames recorded as `m` says, checked on `here`.
GoldenRule golden_rule(const GoldenManifest& m, const std::string& peabody_version, const std::string& embree_version,
                       const std::string& embree_isa);

struct GoldenRun {
    std::string dir;    // the golden folder, as given
    std::string scene;  // the scene rendered, as given or resolved
    GoldenManifest manifest;
    GoldenRule rule;
};

// The table: a heading, one row per frame (frame, max error, % failing,
// verdict) and a summary line.
std::string golden_table(const GoldenRun& run, const std::vector<FrameVerdict>& frames);

// The HTML report.
std::string golden_html(const GoldenRun& run, const std::vector<FrameVerdict>& frames);

}  // namespace peabody::cli
