// peabody:fingerprint: what a frame's files depend on besides the frame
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

// A digest of this peabody, every setting of `shot` and `image` that
// changes the bytes of `outputs` (for display-referred ones also the
// display, the view and the OpenColorIO config, by content), the camera as
// the shot chose it (a fixed or automatic view by its transform), and the
// content of every file the scene read (`sources`, and every psurf of
// `scene` as loaded), but not their paths: the same files give the same
// fingerprint wherever they are (a farm's nodes). Threads, progress and
// --stamp change no pixel and are left out.
std::string render_fingerprint(const ShotRenderer& shot, const ImageOptions& image,
                               const std::vector<std::string>& outputs, const SourceManager& sources,
                               const Scene& scene);

}  // namespace peabody::cli
