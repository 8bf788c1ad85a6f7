// A figure's pose captured as a posture file (A.3.10): `peabody posture`
// (docs/posture.md).
//
// The posture is built as a syntax tree, `posture { ... }`, for the canonical
// printer (printer.h) to write. Names in it are relative to the figure, so the
// file can be read into any similarly built figure with
// `posture ["file.post"] NAME;`.
#pragma once

#include <string>
#include <vector>

#include "core/ast.h"
#include "core/diagnostics.h"
#include "core/pose_view.h"
#include "core/posture_numbers.h"  // shortest_decimal
#include "core/scene.h"

namespace peabody {

// The posture of figure `figure` of a resolved scene as `view` shows it
// posed (its location, joint displacements, moved sites and light colours),
// at `time` (seconds; used only in warnings). It holds, in this order:
//
//   root = SEGMENT.SITE;                   the figure's root site
//   location = xyz(...) * trans(...);      the root's global placement
//   joint J->displacement = (...);         every joint: deg per R, cm per T;
//                                          a transform for a joint without type
//   site S.P->location = ...;              each site a path motion has moved
//   light L->color = (r, g, b);            each light whose colour differs
//                                          from its declared one
//
// Transforms are written as Jack writes them, `xyz(Adeg, Bdeg, Cdeg) *
// trans(Xcm, Ycm, Zcm)` (just `trans(...)` without rotation), numbers with
// the shortest text that keeps the pose read back within 1e-9 cm of the
// captured one (posture_numbers.h), colours exactly. `header` lines become
// `// ` comments above the block. What the posture cannot hold is a warning
// in `sink`: a root at a segment's origin (no site to name), a transform
// that is not a rotation and translation, the figure's constraints, and
// "hand control" motions of the figure started by `time`.
ParsedFile capture_posture(const PoseView& view, size_t figure, double time, const std::vector<std::string>& header,
                           DiagnosticSink& sink);

}  // namespace peabody
