// peabody:fingerprint: what an output's files depend on besides the frame
// number, so that --resume keeps only frames rendered exactly as this run
// would render them (docs/rendering.md "Sequences").
#pragma once

#include <string>
#include <vector>

#include "core/scene.h"
#include "core/source.h"
#include "render/image_output.h"
#include "render/shot_renderer.h"

namespace peabody::cli {

// The fingerprint of each of `outputs` (-o patterns), in their order: a
// digest of what changes that output's files, and nothing else, so that a
// file's bytes never depend on the other outputs of the run. Every output's
// covers this peabody, the settings of `shot` that change every file
// (resolution, spp, fps, falloff), the camera as the shot chose it (a fixed
// or automatic view by its transform) and the content of every file the
// scene read (`sources`, and every psurf of `scene` as loaded), but not
// their paths: the same files give the same fingerprint wherever they are (a
// farm's nodes). Then by the kind of file: one that holds layers (OpenEXR,
// holds_layers) adds the shot's AOV selection and `image`'s float and
// compression; a display-referred one adds the display, the view and the
// OpenColorIO config, by content; another scene-linear one (Radiance HDR)
// adds nothing. Threads, progress and --stamp change no pixel and are left
// out.
std::vector<std::string> render_fingerprints(const ShotRenderer& shot, const ImageOptions& image,
                                             const std::vector<std::string>& outputs, const SourceManager& sources,
                                             const Scene& scene);

}  // namespace peabody::cli
