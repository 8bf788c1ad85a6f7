// Reading an environment: the syntax tree of each file is executed as the
// reference describes, a sequential stream of assignments that create
// constructs on first use and reset fields on repeated use (A.3, A.3.9).
#pragma once

#include <string>
#include <string_view>

#include "core/diagnostics.h"
#include "core/file_search.h"
#include "core/limits.h"
#include "core/scene.h"

namespace peabody {

struct LoadOptions {
    SearchPath search;
    const FileProvider* files = nullptr;  // null: the disk
    bool load_psurfs = true;               // false: psurfs are found but not read
    InputLimits limits;
    // `peabody check FILE`: the root may also be a figure, posture or motion
    // group file (its one `kind (params) { ... }` block), read on its own
    // (Scene::on_its_own): a figure file gives a figure named after the file,
    // a motion group file a group; a posture's names belong to the figure
    // that reads it, so its body is checked without building one. Its
    // parameters have no value: what uses them is left unchecked.
    bool file_on_its_own = false;
};

// Reads the environment at `path` with everything it names, then resolves it
// (resolve_scene). Always returns a scene; it is complete only when `sink`
// has no errors.
Scene load_scene(const std::string& path, const LoadOptions& options, SourceManager& sources, DiagnosticSink& sink);

// The same for an environment whose text is given (the path names it in
// diagnostics and gives the folder relative names are found from).
Scene load_scene_text(const std::string& path, std::string text, const LoadOptions& options, SourceManager& sources,
                      DiagnosticSink& sink);

// Whether `word` is one of the language's keywords, which cannot name a
// figure, segment, site or variable.
bool is_keyword(std::string_view word);

// Binds references and plans posing; called by load_scene (resolve.cpp).
void resolve_scene(Scene& scene, const LoadOptions& options, SourceManager& sources, DiagnosticSink& sink);

// Reads each motion's data by its type and binds its references; called by
// resolve_scene once figures are resolved (resolve_motions.cpp).
void resolve_motions(Scene& scene, DiagnosticSink& sink);

// Table A.1 and the structural words: no construct or variable may be named so.
bool is_keyword(std::string_view word);

// Files may be nested to a level of 8 (A.3.12).
inline constexpr int kMaxFileNesting = 8;

}  // namespace peabody
