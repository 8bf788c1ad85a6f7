// The binary psurf, "bps" (reference A.4.6): the same Psurf as the text form,
// in a form that loads by copying arrays. The byte layout, the versioning rule
// and how the loader chooses between .pss and .bps are in docs/bps.md.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "core/diagnostics.h"
#include "core/limits.h"
#include "core/psurf.h"

namespace peabody {

// The 8 bytes every bps file starts with: a non-ASCII first byte, then "BPS",
// then CR LF, SUB, LF, so a text-mode transfer or a truncated header shows.
inline constexpr std::string_view kBpsMagic{"\x89" "BPS\r\n\x1a\n", 8};
// The layout version written; decoding accepts exactly this one.
constexpr uint32_t kBpsVersion = 1;
constexpr size_t kBpsHeaderSize = 48;

// Encodes a psurf; decode_bps(encode_bps(p)) == p for every psurf the text
// parser or decode_bps produce (coordinates are stored as doubles).
std::string encode_bps(const Psurf& psurf);

// Decodes and validates a whole bps file. Every problem (wrong magic, unknown
// version or flags, counts larger than the file, truncated arrays, trailing
// bytes, face starts not increasing, faces over 256 vertices, node indices out
// of range, non-finite numbers) is one sink.file_error(path, ...) naming the
// byte offset, and gives nullopt. Sizes are checked against the file before
// anything is allocated, so a corrupt count cannot exhaust memory; counts and
// the file's size are also held to `limits`.
std::optional<Psurf> decode_bps(std::string_view bytes, const std::string& path, DiagnosticSink& sink,
                                const InputLimits& limits = {});

// decode_bps over an open file: reads each array with pread straight into the
// psurf's vectors, so a large file is copied once and never buffered whole.
// `size` is the file's size (fstat); a file that shrinks while being read, or
// a read error, is reported like a corrupt file.
std::optional<Psurf> decode_bps_file(int fd, uint64_t size, const std::string& path, DiagnosticSink& sink,
                                     const InputLimits& limits = {});

// True when `bytes` starts with kBpsMagic.
bool has_bps_magic(std::string_view bytes);

}  // namespace peabody
