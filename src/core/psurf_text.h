// Parsing the text form of a psurf (reference A.4, files named *.pss).
#pragma once

#include <cstdint>
#include <optional>
#include <string_view>
#include <vector>

#include "core/diagnostics.h"
#include "core/limits.h"
#include "core/psurf.h"

namespace peabody {

// The largest [attribute N] index accepted. A guard rather than a language
// limit: the segment's attribute table gets attribute_count() entries, so one
// mistyped index must not make it allocate billions.
constexpr uint32_t kMaxPsurfAttribute = 65535;

// Parses the whole text of a psurf file. `inclusion` is the SourceManager
// inclusion the text was read under; every diagnostic is a SourceLoc into it at
// the byte offset of the offending token.
//
// Accepts what A.4 describes plus the project's resolutions (docs/conventions.md
// "Psurfs"):
// `{ }` comments anywhere, `[big]` before the first node of a component,
// nodes as three reals with optional commas and an optional `[rgb(r,g,b)]`,
// `;;` after the nodes, faces of 1-based indices with `[smooth]` and
// `[attribute N]` before their `;`, the face table ended by a lone `;` or
// `;;`, and several psurfs concatenated (each with its own 1-based indices and
// the attribute index reset to 0).
//
// Warns about faces of one or two vertices (kept, never rendered) and about
// nodes without a colour in a node-coloured psurf (they become white). On the
// first error it stops and returns nullopt: in a generated file one precise
// error is worth more than the cascade that follows it.
// `limits` bounds the nodes, faces and face vertices (InputLimits).
// `face_offsets`, when given, receives the byte offset of each face's first
// index, so that later checks can point at the face (psurf_checks.h).
std::optional<Psurf> parse_psurf_text(std::string_view text, uint32_t inclusion, DiagnosticSink& sink,
                                      const InputLimits& limits = {}, std::vector<uint32_t>* face_offsets = nullptr);

}  // namespace peabody
