// libFuzzer target: the text psurf parser (parse_psurf_text), the orientation
// checks on what it returns, and the text -> bps -> psurf round trip.
//
// The input is the whole .pss file. The parser reads the fuzzer's own buffer
// (exactly `size` bytes, so AddressSanitizer sees a read one past the end);
// the SourceManager holds a copy for the diagnostics, as the loader would.
//
// Oracles besides the sanitizers (src/core/psurf_text.h, docs/bps.md):
//  - a psurf is returned exactly when there is no error, and an error stops
//    the parser: at most one error;
//  - every diagnostic points inside the text and prints;
//  - the psurf holds what the rest of peabody relies on (fuzz_support.h);
//  - check_psurf_orientation only warns;
//  - decode_bps(encode_bps(p)) == p;
//  - the InputLimits are exact: with psurf-nodes, -faces and -face-vertices
//    set to what the psurf has it parses the same, and with one of them one
//    lower it is one error.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "core/diagnostics.h"
#include "core/limits.h"
#include "core/psurf_bps.h"
#include "core/psurf_checks.h"
#include "core/psurf_text.h"
#include "core/source.h"
#include "fuzz_support.h"

using namespace peabody;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    std::string_view text(reinterpret_cast<const char*>(data), size);
    SourceManager sources;
    uint32_t file = sources.add_file("fuzz.pss", std::string(text));
    uint32_t inclusion = sources.add_inclusion(file, InclusionKind::Root, {});
    DiagnosticSink sink;
    std::optional<Psurf> p = parse_psurf_text(text, inclusion, sink);
    fuzz::check_diagnostics(sink, sources);
    PEABODY_FUZZ_CHECK(p.has_value() == !sink.has_errors(), format_diagnostics(sink, sources));
    PEABODY_FUZZ_CHECK(sink.error_count() <= 1, format_diagnostics(sink, sources));
    if (!p) return 0;

    fuzz::check_psurf_invariants(*p);
    check_psurf_orientation(*p, SourceLoc{inclusion, 0}, sink);
    PEABODY_FUZZ_CHECK(!sink.has_errors(), "check_psurf_orientation reported an error");
    fuzz::check_diagnostics(sink, sources);

    std::string bytes = encode_bps(*p);
    DiagnosticSink bps_sink;
    std::optional<Psurf> back = decode_bps(bytes, "fuzz.bps", bps_sink);
    PEABODY_FUZZ_CHECK(back.has_value(), "the bps of a parsed psurf does not decode: " +
                                             (bps_sink.diagnostics().empty() ? std::string()
                                                                             : bps_sink.diagnostics()[0].message));
    PEABODY_FUZZ_CHECK(*back == *p, "decode_bps(encode_bps(p)) != p");

    InputLimits exact;
    exact.psurf_nodes = p->nodes.size();
    exact.psurf_faces = p->face_count();
    exact.psurf_face_vertices = p->face_vertices.size();
    DiagnosticSink exact_sink;
    std::optional<Psurf> again = parse_psurf_text(text, inclusion, exact_sink, exact);
    PEABODY_FUZZ_CHECK(again && *again == *p, "limits equal to the psurf's counts reject it: " +
                                                  format_diagnostics(exact_sink, sources));
    InputLimits lower = exact;
    uint64_t* one = size % 3 == 0 ? &lower.psurf_nodes : size % 3 == 1 ? &lower.psurf_faces : &lower.psurf_face_vertices;
    if (*one > 0) {
        --*one;
        DiagnosticSink lower_sink;
        std::optional<Psurf> over = parse_psurf_text(text, inclusion, lower_sink, lower);
        PEABODY_FUZZ_CHECK(!over && lower_sink.error_count() == 1, "a limit one below the psurf's count: " +
                                                                      format_diagnostics(lower_sink, sources));
        fuzz::check_diagnostics(lower_sink, sources);
    }
    return 0;
}
