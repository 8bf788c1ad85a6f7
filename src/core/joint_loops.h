// Closed loops of joints (A.1.1.1: "It is not allowable to define figures
// with closed loops of joints"), found in declaration order so that the
// report is at the joint whose declaration closes each loop and names the
// whole loop, however the figure is rooted.
#pragma once

#include <cstdint>
#include <vector>

#include "core/diagnostics.h"
#include "core/scene.h"

namespace peabody {

// Reports each loop among the figure's valid joints at its closing joint (the
// last of the loop declared) and returns, per joint, 1 for those closing
// joints: posing leaves them out, so the rest of the figure is a tree.
std::vector<uint8_t> find_joint_loops(const Figure& f, DiagnosticSink& sink);

}  // namespace peabody
