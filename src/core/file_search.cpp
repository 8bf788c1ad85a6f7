#include "core/file_search.h"

#include <sys/stat.h>

#include <algorithm>
#include <filesystem>

namespace peabody {

namespace fs = std::filesystem;

bool DiskFiles::is_file(const std::string& path) const {
    struct stat st {};
    return ::stat(path.c_str(), &st) == 0 && !S_ISDIR(st.st_mode);
}

bool DiskFiles::is_directory(const std::string& path) const {
    struct stat st {};
    return ::stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode);
}

std::variant<std::string, FileReadError> DiskFiles::read(const std::string& path, uint64_t max_bytes) const {
    return read_file(path, max_bytes);
}

std::string DiskFiles::identity(const std::string& path) const {
    std::error_code ec;
    fs::path canonical = fs::weakly_canonical(fs::path(path), ec);
    return ec ? fs::path(path).lexically_normal().string() : canonical.string();
}

bool MemoryFiles::is_file(const std::string& path) const {
    return files_.count(fs::path(path).lexically_normal().string()) > 0;
}

std::variant<std::string, FileReadError> MemoryFiles::read(const std::string& path, uint64_t max_bytes) const {
    auto it = files_.find(fs::path(path).lexically_normal().string());
    if (it == files_.end()) return FileReadError{"No such file or directory"};
    if (it->second.size() > max_bytes) return FileReadError{too_large_message(max_bytes)};
    return it->second;
}

std::string MemoryFiles::identity(const std::string& path) const { return fs::path(path).lexically_normal().string(); }

std::vector<std::string> split_search_path(const std::string& value) {
    std::vector<std::string> dirs;
    size_t start = 0;
    while (start <= value.size()) {
        size_t colon = value.find(':', start);
        std::string part = value.substr(start, colon == std::string::npos ? std::string::npos : colon - start);
        if (!part.empty()) dirs.push_back(part);
        if (colon == std::string::npos) break;
        start = colon + 1;
    }
    return dirs;
}

std::string folder_of(const std::string& path) {
    fs::path p(path);
    return p.has_parent_path() ? p.parent_path().string() : std::string(".");
}

std::string not_found_message(const char* what, const std::string& name, const std::vector<std::string>& tried) {
    if (name.empty()) return "the name of the " + std::string(what) + " is empty";
    std::string looked;
    for (const std::string& t : tried) looked += (looked.empty() ? "" : ", ") + t;
    return "cannot find " + std::string(what) + " '" + name + "' (looked for " + looked + ")";
}

std::optional<std::string> find_file(const FileProvider& files, const std::string& name, const std::string& from_dir,
                                     const SearchPath& search, std::vector<std::string>* tried) {
    if (name.empty()) return std::nullopt;  // not the naming file's own folder
    fs::path n(name);
    if (n.is_absolute()) {
        if (tried) tried->push_back(name);
        if (files.is_file(name) || files.is_directory(name)) return name;
        return std::nullopt;
    }
    std::vector<std::string> dirs;
    dirs.push_back(from_dir.empty() ? std::string(".") : from_dir);
    dirs.insert(dirs.end(), search.include_dirs.begin(), search.include_dirs.end());
    dirs.insert(dirs.end(), search.peabody_path.begin(), search.peabody_path.end());
    std::optional<std::string> folder;
    // An -I folder may be the naming file's own, or another spelling of an
    // earlier one ("lib", "./lib/"): a file already looked for is not looked
    // for, nor listed, again.
    std::vector<std::string> seen;
    for (const std::string& dir : dirs) {
        std::string candidate = (fs::path(dir) / n).lexically_normal().string();
        std::string id = files.identity(candidate);
        if (std::find(seen.begin(), seen.end(), id) != seen.end()) continue;
        seen.push_back(std::move(id));
        if (tried) tried->push_back(candidate);
        if (files.is_file(candidate)) return candidate;
        if (!folder && files.is_directory(candidate)) folder = candidate;
    }
    return folder;
}

}  // namespace peabody
