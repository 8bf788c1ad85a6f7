// `peabody inspect`: a scene and its pose at a time, read through a
// PoseView, as JSON (schema in docs/inspect.md) or as a canonical text dump
// used for text goldens.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "core/pose_view.h"

namespace peabody {

nlohmann::ordered_json inspect_json(const PoseView& view);

// Fixed-precision text, one construct per line: stable across platforms, so
// tests can compare it literally.
std::string inspect_text(const PoseView& view);

}  // namespace peabody
