// Files that appear whole or not at all: each is written under a hidden
// temporary name in its target's folder, flushed to disk, then renamed into
// place, so a crash, a kill or a full disk never leaves a truncated file under
// the final name (docs/rendering.md "Atomic writes"). Shared by every writer
// of images, sheets, movies and difference pictures (images through
// image_file.h).
#pragma once

#include <filesystem>
#include <functional>
#include <span>
#include <string>

namespace peabody {

// This machine's name as one path component ('/' and '.' become '_'), or
// "localhost".
std::string host_name();

// ".NAME.HOST.PID.tmp" beside `target`: the same folder, so the rename never
// crosses file systems; hidden, so no output pattern matches it; host and
// process, so writers sharing a folder (a farm) never collide and a stale one
// is known (remove_stale_temporaries in image_output.h).
std::filesystem::path temporary_path(const std::filesystem::path& target);

// Creates the missing folders of `target`. Throws an Error "cannot write
// 'TARGET': cannot create the folder ..." when it cannot.
void create_parent_folder(const std::filesystem::path& target);

// Writes `bytes` to `temp` (a new file; write() checked byte for byte, so a
// full disk is an error here, not a short file), closes it; on failure
// removes `temp` and throws an Error "cannot write 'TARGET': REASON".
// `after_create`, when given, runs once the file exists, before any byte is
// written (a test hook: fault_point.h).
void write_temporary(const std::filesystem::path& temp, const std::filesystem::path& target,
                     std::span<const unsigned char> bytes, const std::function<void()>& after_create = {});

// Flushes `temp` to disk and renames it to `target`; on failure removes
// `temp` and throws an Error "cannot write 'TARGET': REASON". `before_rename`,
// when given, runs between the flush and the rename (a test hook:
// fault_point.h).
void commit_temporary(const std::filesystem::path& temp, const std::filesystem::path& target,
                      const std::function<void()>& before_rename = {});

}  // namespace peabody
