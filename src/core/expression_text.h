// Values given on the command line in the peabody expression language, such
// as `--camera-xform "xyz(-20deg,30deg,0deg) * trans(0,150cm,400cm)"`.
#pragma once

#include <optional>
#include <string>

#include "core/diagnostics.h"
#include "core/source.h"
#include "core/transform.h"

namespace peabody {

// Parses and evaluates `text` as a transform. The text is registered with
// `sources` under `origin` (e.g. "--camera-xform") so that diagnostics point
// into it like into a file. Returns nothing after reporting an error.
std::optional<Transform> evaluate_transform_text(const std::string& origin, const std::string& text,
                                                 SourceManager& sources, DiagnosticSink& sink);

}  // namespace peabody
