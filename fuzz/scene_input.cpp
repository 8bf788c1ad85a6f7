#include "scene_input.h"

#include <signal.h>
#include <sys/stat.h>
#include <sys/time.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <utility>

namespace fs = std::filesystem;

namespace peabody::fuzz {

namespace {

constexpr std::string_view kSeparator = "#### ";
constexpr std::string_view kLineSeparator = "\n#### ";
constexpr size_t kMaxFiles = 32;
constexpr size_t kMaxNameLength = 96;

// A file name safe to create under the root: printable name characters
// only, no absolute paths, at most one ".." above the main folder.
std::optional<std::string> place(const std::string& root, const std::string& raw) {
    std::string name;
    for (char c : raw.substr(0, kMaxNameLength)) {
        bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '.' ||
                  c == '_' || c == '-' || c == '/';
        name += ok ? c : '_';
    }
    while (!name.empty() && name.front() == '/') name.erase(0, 1);
    if (name.empty()) return std::nullopt;
    fs::path full = (fs::path(root) / "scene" / name).lexically_normal();
    std::string s = full.string();
    if (s.size() <= root.size() + 1 || s.compare(0, root.size() + 1, root + "/") != 0) return std::nullopt;
    if (s.back() == '/') return std::nullopt;
    return s;
}

// Writes `text` at `path` with modification time 2001-01-01 + `order` seconds.
void write_on_disk(const std::string& path, std::string_view text, int order) {
    std::error_code ec;
    fs::path p(path);
    fs::create_directories(p.parent_path(), ec);
    if (fs::is_directory(p, ec)) return;  // "a" after "a/b.env": the folder wins
    {
        std::ofstream out(path, std::ios::binary | std::ios::trunc);
        if (!out) return;
        out.write(text.data(), static_cast<std::streamsize>(text.size()));
    }
    struct timeval times[2];
    times[0].tv_sec = times[1].tv_sec = 978307200 + order;
    times[0].tv_usec = times[1].tv_usec = 0;
    ::utimes(path.c_str(), times);
}

}  // namespace

std::vector<InputFile> split_input(std::string_view in) {
    std::vector<InputFile> files;
    std::string name = "main.env";
    size_t start = 0;  // where the current file's text begins
    size_t from = 0;   // where to look for the next separator line
    for (;;) {
        size_t sep = std::string_view::npos;  // the "#### " starting a line
        if (from == 0 && in.starts_with(kSeparator)) {
            sep = 0;
        } else if (size_t nl = in.find(kLineSeparator, from); nl != std::string_view::npos) {
            sep = nl + 1;
        }
        if (sep == std::string_view::npos || files.size() + 1 == kMaxFiles) {
            files.push_back({name, in.substr(start)});
            return files;
        }
        // The newline before the separator line is not part of the text.
        size_t end = sep == 0 ? 0 : sep - 1;
        files.push_back({name, in.substr(start, end > start ? end - start : 0)});
        size_t name_begin = sep + kSeparator.size();
        size_t name_end = std::min(in.find('\n', name_begin), in.size());
        name = std::string(in.substr(name_begin, name_end - name_begin));
        start = std::min(name_end + 1, in.size());
        from = name_end;  // its newline may begin the next separator (an empty file)
    }
}

ScratchFolder::ScratchFolder(std::string_view target) {
    const char* tmp = std::getenv("TMPDIR");
    const fs::path base = fs::weakly_canonical(fs::path(tmp && *tmp ? tmp : "/tmp"));
    const std::string prefix = "peabody-" + std::string(target) + "-fuzz.";
    std::error_code ec;
    for (const auto& entry : fs::directory_iterator(base, ec)) {
        std::string name = entry.path().filename().string();
        if (name.rfind(prefix, 0) != 0) continue;
        char* end = nullptr;
        long pid = std::strtol(name.c_str() + prefix.size(), &end, 10);
        if (pid > 0 && end && *end == '\0' && ::kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH)
            fs::remove_all(entry.path(), ec);
    }
    root_ = (base / (prefix + std::to_string(::getpid()))).string();
    fs::remove_all(root_, ec);
    if (!fs::create_directories(root_, ec)) {
        std::fprintf(stderr, "%.*s_fuzzer: cannot create %s: %s\n", static_cast<int>(target.size()), target.data(),
                     root_.c_str(), ec.message().c_str());
        std::abort();
    }
}

ScratchFolder::~ScratchFolder() {
    std::error_code ec;
    fs::remove_all(root_, ec);
}

void ScratchFolder::clear() const {
    std::error_code ec;
    for (const auto& entry : fs::directory_iterator(root_, ec)) fs::remove_all(entry.path(), ec);
}

void FuzzFiles::add(const std::string& path, std::string text) {
    memory_.add(path, std::move(text));
    for (fs::path p = fs::path(path).parent_path(); !p.empty() && p != p.root_path(); p = p.parent_path())
        folders_.insert(p.string());
}

bool FuzzFiles::is_directory(const std::string& path) const {
    return folders_.count(fs::path(path).lexically_normal().string()) > 0;
}

std::variant<std::string, FileReadError> FuzzFiles::read(const std::string& path, uint64_t max_bytes) const {
    if (is_directory(path)) return FileReadError{"is a directory"};
    return memory_.read(path, max_bytes);
}

LoadOptions SceneInput::load_options() const {
    LoadOptions options;
    options.files = &provider;
    options.search.include_dirs = {lib_dir};
    options.load_psurfs = true;
    return options;
}

SceneInput place_input(std::string_view data, const ScratchFolder& scratch) {
    SceneInput input;
    input.files = split_input(data);
    input.main_path = scratch.root() + "/scene/main.env";
    input.lib_dir = scratch.root() + "/lib";

    scratch.clear();
    // The main file is served too, so that an include of it is a cycle.
    input.provider.add(input.main_path, std::string(input.files[0].text));
    int order = 0;
    for (size_t i = 1; i < input.files.size(); ++i) {
        std::optional<std::string> path = place(scratch.root(), input.files[i].name);
        if (!path || *path == input.main_path || input.provider.is_directory(*path)) continue;
        input.provider.add(*path, std::string(input.files[i].text));
        write_on_disk(*path, input.files[i].text, ++order);
    }
    write_on_disk(input.main_path, input.files[0].text, 0);
    return input;
}

bool verbose_from_environment() {
    const char* verbose = std::getenv("PEABODY_FUZZ_VERBOSE");
    return verbose && *verbose && std::string(verbose) != "0";
}

}  // namespace peabody::fuzz
