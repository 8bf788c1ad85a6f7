// Finding and reading the files an environment names (docs/conventions.md
// "Finding files"): the folder of the file that names it, then each -I
// folder, then each folder of PEABODY_PATH.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "core/file_io.h"

namespace peabody {

// Where files come from: the disk, or memory (tests and fuzzing serve
// includes from memory).
class FileProvider {
public:
    virtual ~FileProvider() = default;
    virtual bool is_file(const std::string& path) const = 0;
    virtual bool is_directory(const std::string& path) const { return false; }
    // The whole file, or an error; more than `max_bytes` is an error.
    virtual std::variant<std::string, FileReadError> read(const std::string& path, uint64_t max_bytes) const = 0;
    // A key that is equal for two paths naming the same file (cycle checks).
    virtual std::string identity(const std::string& path) const = 0;
};

class DiskFiles final : public FileProvider {
public:
    bool is_file(const std::string& path) const override;
    bool is_directory(const std::string& path) const override;
    std::variant<std::string, FileReadError> read(const std::string& path, uint64_t max_bytes) const override;
    std::string identity(const std::string& path) const override;
};

class MemoryFiles final : public FileProvider {
public:
    void add(std::string path, std::string text) { files_[std::move(path)] = std::move(text); }
    bool is_file(const std::string& path) const override;
    std::variant<std::string, FileReadError> read(const std::string& path, uint64_t max_bytes) const override;
    std::string identity(const std::string& path) const override;

private:
    std::map<std::string, std::string> files_;
};

struct SearchPath {
    std::vector<std::string> include_dirs;  // -I, in order
    std::vector<std::string> peabody_path;  // PEABODY_PATH, split at ':'
};

// Splits a PEABODY_PATH value (colon-separated, empty parts ignored).
std::vector<std::string> split_search_path(const std::string& value);

// Finds `name` as named from a file in folder `from_dir`. An absolute name is
// taken as it is. Returns the path found, or nullopt with `tried` listing the
// candidates in order, each once (folders naming the same one are skipped). When only a folder of that name exists, it is
// returned, so that reading it reports "is a directory".
std::optional<std::string> find_file(const FileProvider& files, const std::string& name, const std::string& from_dir,
                                     const SearchPath& search, std::vector<std::string>* tried);

std::string folder_of(const std::string& path);

// "cannot find psurf 'x.pss' (looked for a/x.pss, b/x.pss)".
std::string not_found_message(const char* what, const std::string& name, const std::vector<std::string>& tried);

}  // namespace peabody
