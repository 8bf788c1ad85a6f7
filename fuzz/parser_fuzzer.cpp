// libFuzzer target: the environment parser and loader (load_scene_text), with
// every file the environment names served from the fuzz input, then posing,
// motion evaluation, the frames a render would take, `inspect` output and
// diagnostic printing; and each file through the `peabody fmt` printer.
//
// Input format (docs/fuzzing.md): a main environment, then any number of
// further files, each started by a line of its own
//
//     #### NAME
//
// i.e. "\n#### NAME\n" (or "#### NAME\n" at the very start of the input,
// which then has an empty main file). NAME is relative to the main file's
// folder and may climb out of it once ("../props/desk.fig"); a folder "lib"
// beside that one is on the -I search path ("../lib/x.env" is also found as
// "x.env"). Example:
//
//     include "a.env";
//     figure ["t.fig"] f;
//     #### a.env
//     x = 1cm;
//     #### t.fig
//     figure { segment s { psurf = "cube.pss"; site base->location = trans(0,0,0); } }
//     #### cube.pss
//     0 0 0 1 0 0 0 1 0 ;; 1 2 3; ;;
//
// Includes, figure, posture and motion group files are read through a
// MemoryFiles provider. The loader finds psurfs through the provider too, but
// load_psurf_file reads them (and the .bps beside a .pss) from the disk only,
// so every file is also written to a private temporary folder, under the same
// absolute path the provider serves it from, with modification times in input
// order (a later file is newer, so "x.pss" then "x.bps" selects the bps and
// the reverse order the text, deterministically).
#include <signal.h>
#include <sys/stat.h>
#include <sys/time.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <utility>
#include <variant>
#include <vector>

#include "core/diagnostics.h"
#include "core/file_search.h"
#include "core/inspect.h"
#include "core/loader.h"
#include "core/parser.h"
#include "core/posing.h"
#include "core/printer.h"
#include "fuzz_support.h"
#include "motion/animation.h"
#include "motion/frame_list.h"

namespace fs = std::filesystem;
using namespace peabody;

namespace {

constexpr std::string_view kSeparator = "#### ";
constexpr std::string_view kLineSeparator = "\n#### ";
constexpr size_t kMaxFiles = 32;
constexpr size_t kMaxNameLength = 96;

// <tmp>/peabody-parser-fuzz.PID; the main file is <root>/scene/main.env.
std::string g_root;
// PEABODY_FUZZ_VERBOSE=1: print each input's diagnostics (to see what a
// reproducer or a seed does).
bool g_verbose = false;

struct InputFile {
    std::string name;  // relative to the main file's folder, as written
    std::string_view text;
};

// Splits the input at lines starting with "#### ". The first part is the
// main file.
std::vector<InputFile> split(std::string_view in) {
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

// A file name safe to create under the root: printable name characters
// only, no absolute paths, at most one ".." above the main folder.
std::optional<std::string> place(const std::string& raw) {
    std::string name;
    for (char c : raw.substr(0, kMaxNameLength)) {
        bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '.' ||
                  c == '_' || c == '-' || c == '/';
        name += ok ? c : '_';
    }
    while (!name.empty() && name.front() == '/') name.erase(0, 1);
    if (name.empty()) return std::nullopt;
    fs::path full = (fs::path(g_root) / "scene" / name).lexically_normal();
    std::string s = full.string();
    if (s.size() <= g_root.size() + 1 || s.compare(0, g_root.size() + 1, g_root + "/") != 0) return std::nullopt;
    if (s.back() == '/') return std::nullopt;
    return s;
}

void clear_root() {
    std::error_code ec;
    for (const auto& entry : fs::directory_iterator(g_root, ec)) fs::remove_all(entry.path(), ec);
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

// MemoryFiles, plus the folders its files imply (MemoryFiles reports none),
// so that naming a folder ("include \"sub\";" beside "sub/a.env") reaches the
// loader's "is a directory" handling as it would on the disk.
class FuzzFiles final : public FileProvider {
public:
    void add(const std::string& path, std::string text) {
        memory_.add(path, std::move(text));
        for (fs::path p = fs::path(path).parent_path(); !p.empty() && p != p.root_path(); p = p.parent_path())
            folders_.insert(p.string());
    }
    bool is_file(const std::string& path) const override { return memory_.is_file(path); }
    bool is_directory(const std::string& path) const override {
        return folders_.count(fs::path(path).lexically_normal().string()) > 0;
    }
    std::variant<std::string, FileReadError> read(const std::string& path, uint64_t max_bytes) const override {
        if (is_directory(path)) return FileReadError{"is a directory"};
        return memory_.read(path, max_bytes);
    }
    std::string identity(const std::string& path) const override { return memory_.identity(path); }

private:
    MemoryFiles memory_;
    std::set<std::string> folders_;
};

bool finite(const Transform& m) {
    for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c)
            if (!std::isfinite(m[r][c])) return false;
    return true;
}

// docs/language.md: "results that are not finite numbers are errors". So a
// scene that loaded without errors holds finite transforms and values.
void check_finite(const Scene& scene) {
    auto where = [](const std::string& what, const std::string& name) { return what + " '" + name + "'"; };
    for (const Figure& f : scene.figures) {
        PEABODY_FUZZ_CHECK(finite(f.location), where("the location of figure", f.name));
        for (const Segment& s : f.segments)
            for (const Site& site : s.sites)
                PEABODY_FUZZ_CHECK(finite(site.location), where("the location of site", s.name + "." + site.name));
        for (const Joint& j : f.joints) {
            PEABODY_FUZZ_CHECK(finite(j.free_transform), where("the displacement of joint", j.name));
            for (double v : j.values) PEABODY_FUZZ_CHECK(std::isfinite(v), where("the displacement of joint", j.name));
        }
    }
    for (const Camera& c : scene.cameras) PEABODY_FUZZ_CHECK(finite(c.location), where("the location of camera", c.name));
    for (const Motion& m : scene.motions) {
        PEABODY_FUZZ_CHECK(finite(m.goal), where("the goal of motion", m.name));
        for (const JointGoal& g : m.joint_goals) {
            PEABODY_FUZZ_CHECK(finite(g.transform), where("a joint goal of motion", m.name));
            for (double v : g.values) PEABODY_FUZZ_CHECK(std::isfinite(v), where("a joint goal of motion", m.name));
        }
    }
}

void remove_root() {
    if (g_root.empty()) return;
    std::error_code ec;
    fs::remove_all(g_root, ec);
}

// What `peabody fmt` promises (docs/fmt.md) of a file that parses: its
// canonical form parses without error, and printing that again changes
// nothing.
void check_fmt(std::string_view text) {
    SourceManager sources;
    DiagnosticSink sink;
    const uint32_t file = sources.add_file("fmt.env", std::string(text));
    ParsedFile parsed = parse_file(sources.file(file).text, sources.add_inclusion(file, InclusionKind::Root, {}), sink);
    if (sink.has_errors()) return;
    const std::string once = print_file(parsed);
    DiagnosticSink again_sink;
    const uint32_t again_file = sources.add_file("fmt-again.env", once);
    ParsedFile again =
        parse_file(sources.file(again_file).text, sources.add_inclusion(again_file, InclusionKind::Root, {}), again_sink);
    // The detail: the canonical form, and why it does not parse.
    PEABODY_FUZZ_CHECK(!again_sink.has_errors(), once + "\n" + format_diagnostics(again_sink, sources));
    PEABODY_FUZZ_CHECK(print_file(again) == once, once);
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
    // <tmp>/peabody-parser-fuzz.PID. A crash, timeout or out-of-memory ends the
    // process without atexit, so folders of processes that are gone are
    // removed here first.
    const char* tmp = std::getenv("TMPDIR");
    const fs::path base = fs::weakly_canonical(fs::path(tmp && *tmp ? tmp : "/tmp"));
    const std::string prefix = "peabody-parser-fuzz.";
    std::error_code ec;
    for (const auto& entry : fs::directory_iterator(base, ec)) {
        std::string name = entry.path().filename().string();
        if (name.rfind(prefix, 0) != 0) continue;
        char* end = nullptr;
        long pid = std::strtol(name.c_str() + prefix.size(), &end, 10);
        if (pid > 0 && end && *end == '\0' && ::kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH)
            fs::remove_all(entry.path(), ec);
    }
    g_root = (base / (prefix + std::to_string(::getpid()))).string();
    fs::remove_all(g_root, ec);
    if (!fs::create_directories(g_root, ec)) {
        std::fprintf(stderr, "parser_fuzzer: cannot create %s: %s\n", g_root.c_str(), ec.message().c_str());
        std::abort();
    }
    std::atexit(remove_root);
    const char* verbose = std::getenv("PEABODY_FUZZ_VERBOSE");
    g_verbose = verbose && *verbose && std::string(verbose) != "0";
    return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    std::string_view in(reinterpret_cast<const char*>(data), size);
    std::vector<InputFile> files = split(in);

    clear_root();
    FuzzFiles memory;
    const std::string main_path = g_root + "/scene/main.env";
    memory.add(main_path, std::string(files[0].text));  // so that an include of it is a cycle
    int order = 0;
    for (size_t i = 1; i < files.size(); ++i) {
        std::optional<std::string> path = place(files[i].name);
        if (!path || *path == main_path || memory.is_directory(*path)) continue;
        memory.add(*path, std::string(files[i].text));
        write_on_disk(*path, files[i].text, ++order);
    }
    write_on_disk(main_path, files[0].text, 0);

    for (const InputFile& f : files) check_fmt(f.text);

    LoadOptions options;
    options.files = &memory;
    options.search.include_dirs = {g_root + "/lib"};
    options.load_psurfs = true;
    SourceManager sources;
    DiagnosticSink sink;
    Scene scene = load_scene_text(main_path, std::string(files[0].text), options, sources, sink);

    fuzz::check_diagnostics(sink, sources);
    if (g_verbose) {
        std::fprintf(stderr, "%s", format_diagnostics(sink, sources).c_str());
        std::fprintf(stderr, "parser_fuzzer: %zu files, %zu figures, %zu psurfs, %zu motions; %zu errors, %zu warnings\n",
                     files.size(), scene.figures.size(), scene.psurfs.size(), scene.motions.size(), sink.error_count(),
                     sink.warning_count());
    }
    for (const PsurfEntry& e : scene.psurfs)
        if (e.psurf) fuzz::check_psurf_invariants(*e.psurf);

    if (!sink.has_errors()) {
        check_finite(scene);
        // What `peabody inspect [--json]` and `peabody render` do with a scene
        // that loaded cleanly: pose it as written, print it, then pose it at
        // times across its motions. (The JSON is dumped as apps/peabody/main.cpp
        // dumps it: invalid UTF-8 in a name becomes U+FFFD.)
        PosedScene still = pose_scene(scene, initial_state(scene));
        (void)inspect_text(scene, still);
        (void)inspect_json(scene, still).dump(2, ' ', false, nlohmann::json::error_handler_t::replace);
        Animation animation(scene);
        std::vector<double> times{0.0, -1.0};
        if (auto span = animation.span()) {
            auto [first, last] = *span;
            (void)frames_spanning(first, last, 24, 100000);  // `peabody render` without --frames
            times.insert(times.end(), {first, std::nextafter(first, -INFINITY), first + (last - first) * 0.37, last,
                                       last + 1});
        }
        for (double t : times) {
            if (!std::isfinite(t)) continue;
            PosedScene posed = pose_scene(scene, animation.state_at(t));
            if (t == times.back()) (void)inspect_text(scene, posed);
        }
    }
    return 0;
}
