// Checks of a loaded psurf that are not syntax: the face orientation rules of
// reference A.4.5, faces without area and faces that cross themselves. They only warn: open objects break
// the rules legitimately (A.4.5 says so), and a bad face still renders.
#pragma once

#include <functional>
#include <string>

#include "core/diagnostics.h"
#include "core/psurf.h"

namespace peabody {

// The warning `message` about face `face` (0-based), pointing where the
// caller can: the face's line in a text psurf, the file of a bps.
using FaceWarning = std::function<Diagnostic(uint32_t face, std::string message)>;

// At most one warning per rule, each naming the first offenders by 1-based
// face number as a user counts faces in the file (across concatenated
// components), each face once, and edges by their 1-based node numbers in
// the order the faces list them:
//  - an edge (unordered pair of nodes) walked more than twice: in more than
//    two faces, or by a face that walks it twice;
//  - an edge walked twice in the same direction (inconsistent orientation);
//  - faces of 3 or more vertices with zero area (collinear or repeated
//    vertices, or parts turning opposite ways whose areas cancel), whose
//    normal is undefined;
//  - faces whose outline, seen in the face's plane, crosses itself (a bow
//    tie, a star drawn in one stroke), which the renderer fills by the
//    nonzero rule, and apart from them those that cross themselves more
//    than kMaxOutlineCrossings times, which it does not draw.
// Each warning is made by `warning` for the face where a reader going down
// the file meets its first offender: the later face of a same-direction
// pair, the face of an edge's third walk, the first face without area, the
// first face that crosses itself.
// Faces of 1 or 2 vertices are skipped (they are not rendered). Linear time
// apart from sorting the edges around each node; a million faces take well
// under a second.
void check_psurf_orientation(const Psurf& psurf, const FaceWarning& warning, DiagnosticSink& sink);

// The same with every warning at `where` (where a scene names the psurf, or
// nowhere).
void check_psurf_orientation(const Psurf& psurf, SourceLoc where, DiagnosticSink& sink);

}  // namespace peabody
