// The manifest of a golden folder (docs/golden.md): which scene, rendered
// how, which frames, by which peabody, and the thresholds a check compares
// under. `peabody golden record` writes it; `peabody golden check` reads it
// and renders with exactly these settings.
//
//     {
//       "format": 1,
//       "peabody": "0.1.0",
//       "embree": "3.13.5",
//       "embree_isa": "AVX512",
//       "scene": "../../scenes/golden/shadow.env",
//       "render": { "res": "160x120", "spp": 16, "fps": 24, "falloff": "none", "float": false },
//       "frames": "1",
//       "files": "frame.####.exr",
//       "thresholds": { "value": 0.001, "failing_fraction": 0.001, "max_error": 0.0773 }
//     }
//
// "embree" and "embree_isa" say which Embree and which of its kernels
// recorded the frames (render/embree_device.h, embree_build); with "peabody" they decide whether a
// check must match exactly. A manifest without them (written before they
// were recorded) is checked within its thresholds.
// "render" may also hold "camera", "camera_xform" and "fov" (degrees), as
// the render flags of those names. Every key is known: an unknown one is an
// error with a suggestion, as in the language.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "core/diagnostics.h"
#include "core/source.h"
#include "render/image_compare.h"

namespace peabody::cli {

inline constexpr int kGoldenFormat = 1;
inline constexpr const char* kGoldenManifestName = "manifest.json";
inline constexpr const char* kGoldenFiles = "frame.####.exr";

// What decides the pixels: the render flags a check must repeat.
struct GoldenRenderSettings {
    std::string resolution = "960x540";
    int spp = 16;
    double fps = 24;
    std::optional<std::string> camera, camera_xform;
    std::optional<double> fov_deg;
    std::string falloff = "none";
    bool float_exr = false;
};

struct GoldenManifest {
    int format = kGoldenFormat;
    std::string peabody_version;
    std::string embree_version, embree_isa;  // empty: not recorded
    std::string scene;  // as written: relative to the manifest's folder, or absolute
    GoldenRenderSettings render;
    std::vector<int> frames;
    std::string files = kGoldenFiles;  // frame files in the folder, #### the frame number
    CompareThresholds thresholds;
};

// Reads `path`. Problems are positioned diagnostics in `sink` (the text is
// added to `sources`); returns nothing after any error.
std::optional<GoldenManifest> read_golden_manifest(const std::string& path, SourceManager& sources,
                                                   DiagnosticSink& sink);

// The manifest as JSON text, keys in the order above, ending in a newline.
std::string golden_manifest_text(const GoldenManifest& manifest);

// Frames as the shortest --frames text: runs of consecutive frames as
// "a-b", others alone, in order: {1, 2, 3, 7} -> "1-3,7".
std::string compact_frame_list(const std::vector<int>& frames);

}  // namespace peabody::cli
