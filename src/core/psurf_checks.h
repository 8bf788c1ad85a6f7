// Checks of a loaded psurf that are not syntax: the face orientation rules of
// reference A.4.5 and faces without area. They only warn: open objects break
// the rules legitimately (A.4.5 says so), and a bad face still renders.
#pragma once

#include "core/diagnostics.h"
#include "core/psurf.h"

namespace peabody {

// Warns at `where` (the psurf's file, or where a scene names it), at most one
// warning per rule, each naming the first offenders by 1-based face number as
// a user counts faces in the file (across concatenated components) and edges
// by their 1-based node numbers in the order the faces list them:
//  - an edge (unordered pair of nodes) used by more than two faces;
//  - an edge traversed twice in the same direction (inconsistent orientation);
//  - faces of 3 or more vertices with zero area (collinear or repeated
//    vertices), whose normal is undefined.
// Faces of 1 or 2 vertices are skipped (they are not rendered). Linear time
// apart from sorting the edges around each node; a million faces take well
// under a second.
void check_psurf_orientation(const Psurf& psurf, SourceLoc where, DiagnosticSink& sink);

}  // namespace peabody
