// Loading psurf files from disk: text (.pss) or binary (.bps), preferring an
// up-to-date .bps beside a .pss (reference A.4.6), and writing .bps files.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "core/diagnostics.h"
#include "core/limits.h"
#include "core/psurf.h"
#include "core/source.h"

namespace peabody {

// Loads the psurf at `path` (already resolved by the caller's search rules).
//  - "*.bps", or any name whose bytes start with the bps magic: decoded as bps.
//  - "*.pss" (and any other name): text, unless the sibling default_bps_path()
//    exists and its modification time is not older than the .pss, or the .pss
//    is missing and the .bps exists; then that .bps is loaded instead. A .bps
//    that fails to decode is ignored with a warning when the .pss is readable.
// The text goes into `sources` with an inclusion of kind Psurf from
// `named_at`, so its diagnostics print "in psurf named from scene.env:4:12:".
// A file that cannot be read is an error at `named_at` when it is valid, else
// a file_error on the path. Returns null after any error.
//
// `source`, when given, says which file was read, so that what the scene
// reports about the psurf names that file and not the one it was asked for,
// and points into its text when it has one.
struct PsurfSource {
    std::string path;  // the file read: `path`, or the .bps read in its place
    uint32_t inclusion = SourceLoc::kNone;  // a text psurf: the inclusion of its text
    std::vector<uint32_t> face_offsets;     // a text psurf: each face's byte offset in it

    // A warning about face `face` (0-based): at the face's line in a text
    // psurf; on the file, with where it was named, for a bps (no lines).
    Diagnostic face_warning(uint32_t face, std::string message, SourceLoc named_at) const;

    // The checks of psurf_checks.h on `psurf`, read from this source, each
    // warning made by face_warning.
    void check(const Psurf& psurf, SourceLoc named_at, DiagnosticSink& sink) const;
};
std::shared_ptr<const Psurf> load_psurf_file(const std::string& path, SourceManager& sources, DiagnosticSink& sink,
                                             SourceLoc named_at, const InputLimits& limits = {},
                                             PsurfSource* source = nullptr);

// load_psurf_file, then the checks of psurf_checks.h on what it read (edge
// orientation, edges of more than two faces, faces without area), each
// warning at its face's line in a text psurf, or on the bps file with where
// it was named. What a scene's segments and `peabody check FILE.pss` read.
std::shared_ptr<const Psurf> load_checked_psurf_file(const std::string& path, SourceManager& sources,
                                                     DiagnosticSink& sink, SourceLoc named_at,
                                                     const InputLimits& limits = {}, PsurfSource* source = nullptr);

// Whether `path` names a psurf file by its extension (.pss or .bps, any case).
bool is_psurf_file_name(const std::string& path);

// What write_bps_file did, for its message and exit status.
struct BpsWritten {
    size_t nodes = 0, faces = 0;  // of the psurf written
    bool write_failed = false;    // the text was good, the file could not be written
};

// Parses the text psurf at `pss_path` (never a .bps beside it), checks it as
// load_checked_psurf_file does, and writes its bps encoding to `bps_path`
// atomically, creating missing folders. On any error writes nothing and
// returns false; warnings (faces of one or two vertices, inconsistent
// orientation, faces without area) still go to `sink`, at the face's line.
// Fills `written` when given.
bool write_bps_file(const std::string& pss_path, const std::string& bps_path, SourceManager& sources,
                    DiagnosticSink& sink, const InputLimits& limits = {}, BpsWritten* written = nullptr);

// `pss_path` with its extension replaced by ".bps" (added when it has none).
std::string default_bps_path(const std::string& pss_path);

}  // namespace peabody
