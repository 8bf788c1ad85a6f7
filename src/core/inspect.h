// `peabody inspect`: the posed scene as JSON (schema in docs/inspect.md) or
// as a canonical text dump used for text goldens.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "core/posing.h"
#include "core/scene.h"

namespace peabody {

nlohmann::ordered_json inspect_json(const Scene& scene, const PosedScene& posed);

// Fixed-precision text, one construct per line: stable across platforms, so
// tests can compare it literally.
std::string inspect_text(const Scene& scene, const PosedScene& posed);

}  // namespace peabody
