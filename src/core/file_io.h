// Reading whole files, with errors as messages rather than exceptions.
#pragma once

#include <cstdint>
#include <string>
#include <variant>

namespace peabody {

struct FileReadError {
    std::string message;  // e.g. "No such file or directory", "is a directory"
};

// Reads the whole file in binary mode. A directory, a missing or unreadable
// file, or one of more than `max_bytes` (a device or pipe is read only that
// far), gives an error message fit to follow "cannot read 'path': ".
std::variant<std::string, FileReadError> read_file(const std::string& path, uint64_t max_bytes = UINT64_MAX);

// "it is larger than the limit file-bytes (N bytes)".
std::string too_large_message(uint64_t max_bytes);

// Writes atomically: a temporary file in the same folder, then rename, so a
// crash never leaves a truncated file under the final name. Creates the
// missing folders of `path` first. Returns an empty string on success, else
// the error message (to follow "cannot write 'PATH': ").
std::string write_file_atomic(const std::string& path, std::string_view bytes);

}  // namespace peabody
