// Shared by the fuzz targets: oracles that turn a broken promise of the
// library into a crash libFuzzer can report and minimise.
#pragma once

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "core/diagnostics.h"
#include "core/psurf.h"
#include "core/psurf_text.h"
#include "core/source.h"

namespace peabody::fuzz {

// Aborts with a message: libFuzzer saves the input as a crash.
[[noreturn]] inline void die(const char* what, const std::string& detail = {}) {
    std::fprintf(stderr, "\n==peabody-fuzz== broken invariant: %s\n%s\n", what, detail.c_str());
    std::fflush(stderr);
    std::abort();
}

#define PEABODY_FUZZ_CHECK(cond, ...)                                                         \
    do {                                                                                      \
        if (!(cond)) ::peabody::fuzz::die(#cond __VA_OPT__(, ) __VA_ARGS__);                   \
    } while (0)

// What docs/bps.md promises of every psurf the text parser or the bps decoder
// returns: consistent array lengths, node indices in range, faces of 1 to 256
// vertices, finite numbers, attribute indices within kMaxPsurfAttribute,
// components that start at face 0 and never go backwards.
inline void check_psurf_invariants(const Psurf& p) {
    const size_t faces = p.face_count();
    PEABODY_FUZZ_CHECK(!p.nodes.empty(), "a psurf without nodes");
    PEABODY_FUZZ_CHECK(p.node_colors.empty() || p.node_colors.size() == p.nodes.size());
    PEABODY_FUZZ_CHECK(p.face_start.size() == faces + 1);
    PEABODY_FUZZ_CHECK(p.face_smooth.size() == faces);
    PEABODY_FUZZ_CHECK(p.face_start[0] == 0);
    PEABODY_FUZZ_CHECK(p.face_start.back() == p.face_vertices.size());
    for (size_t f = 0; f < faces; ++f) {
        PEABODY_FUZZ_CHECK(p.face_start[f] < p.face_start[f + 1], "face " + std::to_string(f + 1) + " is empty");
        PEABODY_FUZZ_CHECK(p.face_size(f) <= Psurf::kMaxFaceVertices);
        PEABODY_FUZZ_CHECK(p.face_smooth[f] <= 1);
        PEABODY_FUZZ_CHECK(p.face_attribute[f] <= kMaxPsurfAttribute);
    }
    for (uint32_t v : p.face_vertices) PEABODY_FUZZ_CHECK(v < p.nodes.size(), "node index " + std::to_string(v));
    for (const auto& n : p.nodes)
        PEABODY_FUZZ_CHECK(std::isfinite(n.x) && std::isfinite(n.y) && std::isfinite(n.z));
    for (const auto& c : p.node_colors)
        PEABODY_FUZZ_CHECK(std::isfinite(c.x) && std::isfinite(c.y) && std::isfinite(c.z));
    PEABODY_FUZZ_CHECK(!p.component_first_face.empty());
    PEABODY_FUZZ_CHECK(p.component_first_face[0] == 0);
    PEABODY_FUZZ_CHECK(p.component_first_face.size() <= p.nodes.size());
    for (size_t c = 1; c < p.component_first_face.size(); ++c) {
        PEABODY_FUZZ_CHECK(p.component_first_face[c - 1] <= p.component_first_face[c]);
        PEABODY_FUZZ_CHECK(p.component_first_face[c] <= faces);
    }
}

// Every diagnostic with a position points inside the text it was read from
// (or at its end), and formats without trouble.
inline void check_diagnostics(const DiagnosticSink& sink, const SourceManager& sources) {
    for (const Diagnostic& d : sink.diagnostics()) {
        if (!d.loc.valid()) continue;
        PEABODY_FUZZ_CHECK(d.loc.inclusion < sources.inclusion_count(), d.message);
        PEABODY_FUZZ_CHECK(d.loc.offset <= sources.file_of(d.loc).text.size(), d.message);
        (void)format_location(d.loc, sources);
        (void)sources.line_text(d.loc);
    }
    std::string all = format_diagnostics(sink, sources);
    PEABODY_FUZZ_CHECK(sink.diagnostics().empty() || !all.empty());
}

}  // namespace peabody::fuzz
