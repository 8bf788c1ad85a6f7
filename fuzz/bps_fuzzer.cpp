// libFuzzer target: the binary psurf decoder (decode_bps) on a buffer and
// (decode_bps_file) on a file descriptor, and the bps round trip.
//
// The input is the whole .bps file. Oracles besides the sanitizers
// (src/core/psurf_bps.h, docs/bps.md):
//  - a failed decode is exactly one error on the path, a successful one none;
//  - decode_bps_file (pread from a memfd) agrees with decode_bps;
//  - a decoded psurf holds what the rest of peabody relies on (fuzz_support.h);
//  - decode_bps(encode_bps(p)) == p, and since the layout has no slack (no
//    padding, flags and counts implied by the arrays), encode_bps(decode_bps(b))
//    gives back the very bytes b;
//  - the InputLimits are exact: with file-bytes, psurf-nodes, -faces and
//    -face-vertices set to what the file has it decodes the same, and with
//    one of them one lower it is one error.
#include <sys/mman.h>
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <string_view>

#include "core/diagnostics.h"
#include "core/limits.h"
#include "core/psurf_bps.h"
#include "core/psurf_checks.h"
#include "core/source.h"
#include "fuzz_support.h"

using namespace peabody;

namespace {

std::string first_message(const DiagnosticSink& sink) {
    return sink.diagnostics().empty() ? std::string("(none)") : sink.diagnostics()[0].message;
}

// The same bytes through decode_bps_file; nullopt when a memfd is unavailable.
std::optional<std::optional<Psurf>> decode_through_fd(std::string_view bytes, DiagnosticSink& sink) {
    static int fd = ::memfd_create("peabody-bps-fuzz", MFD_CLOEXEC);
    if (fd < 0) return std::nullopt;
    if (::ftruncate(fd, 0) != 0) return std::nullopt;
    size_t done = 0;
    while (done < bytes.size()) {
        ssize_t n = ::pwrite(fd, bytes.data() + done, bytes.size() - done, static_cast<off_t>(done));
        if (n <= 0) return std::nullopt;
        done += static_cast<size_t>(n);
    }
    return decode_bps_file(fd, bytes.size(), "fuzz.bps", sink);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    std::string_view bytes(reinterpret_cast<const char*>(data), size);
    DiagnosticSink sink;
    std::optional<Psurf> p = decode_bps(bytes, "fuzz.bps", sink);
    PEABODY_FUZZ_CHECK(sink.error_count() == (p ? 0u : 1u), first_message(sink));
    for (const Diagnostic& d : sink.diagnostics()) PEABODY_FUZZ_CHECK(!d.loc.valid() && d.path == "fuzz.bps");
    (void)format_diagnostics(sink, SourceManager{});

    DiagnosticSink fd_sink;
    if (auto from_fd = decode_through_fd(bytes, fd_sink)) {
        PEABODY_FUZZ_CHECK(from_fd->has_value() == p.has_value(), first_message(sink) + " / " + first_message(fd_sink));
        if (p) PEABODY_FUZZ_CHECK(**from_fd == *p, "decode_bps_file and decode_bps decode different psurfs");
        if (!p) PEABODY_FUZZ_CHECK(first_message(fd_sink) == first_message(sink), first_message(sink) + " / " + first_message(fd_sink));
    }
    if (!p) return 0;

    fuzz::check_psurf_invariants(*p);
    std::string again = encode_bps(*p);
    PEABODY_FUZZ_CHECK(again == bytes, "encode_bps(decode_bps(b)) != b");
    DiagnosticSink round_sink;
    std::optional<Psurf> back = decode_bps(again, "fuzz.bps", round_sink);
    PEABODY_FUZZ_CHECK(back.has_value(), first_message(round_sink));
    PEABODY_FUZZ_CHECK(*back == *p, "decode_bps(encode_bps(p)) != p");

    InputLimits exact;
    exact.file_bytes = size;
    exact.psurf_nodes = p->nodes.size();
    exact.psurf_faces = p->face_count();
    exact.psurf_face_vertices = p->face_vertices.size();
    DiagnosticSink exact_sink;
    std::optional<Psurf> same = decode_bps(bytes, "fuzz.bps", exact_sink, exact);
    PEABODY_FUZZ_CHECK(same && *same == *p, "limits equal to the file's counts reject it: " + first_message(exact_sink));
    InputLimits lower = exact;
    uint64_t* fields[] = {&lower.file_bytes, &lower.psurf_nodes, &lower.psurf_faces, &lower.psurf_face_vertices};
    uint64_t* one = fields[size % 4];
    if (*one > 0) {
        --*one;
        DiagnosticSink lower_sink;
        std::optional<Psurf> over = decode_bps(bytes, "fuzz.bps", lower_sink, lower);
        PEABODY_FUZZ_CHECK(!over && lower_sink.error_count() == 1, "a limit one below the file's count: " +
                                                                      first_message(lower_sink));
    }

    // The orientation checks run on every psurf a scene loads; they only warn.
    DiagnosticSink check_sink;
    check_psurf_orientation(*p, SourceLoc{}, check_sink);
    PEABODY_FUZZ_CHECK(!check_sink.has_errors());
    (void)format_diagnostics(check_sink, SourceManager{});
    return 0;
}
