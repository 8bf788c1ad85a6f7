// Builds seed inputs for the fuzz targets from real files (scripts/fuzz runs
// it on scenes/ into build-fuzz/corpus/TARGET; nothing is written beside the
// inputs).
//
//   seed_tool parser OUT_DIR SCENE.env...   one input per environment: the
//       environment, then every file it reads (includes, figure, posture and
//       motion group files) and every psurf it names, in the parser target's
//       "#### NAME" format; and a second input with the psurfs as .bps.
//       Psurfs over 2 KiB are replaced by a small cube so the seed stays
//       small and still loads without errors.
//   seed_tool bps OUT_DIR FILE.pss...       the bps encoding of each text psurf.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>
#include <variant>
#include <vector>

#include "core/diagnostics.h"
#include "core/file_search.h"
#include "core/loader.h"
#include "core/psurf_bps.h"
#include "core/psurf_file.h"
#include "core/psurf_text.h"
#include "core/source.h"

namespace fs = std::filesystem;
using namespace peabody;

namespace {

constexpr size_t kMaxSeedPsurf = 2048;
constexpr const char* kCube =
    "0 0 0 0 10 0 10 10 0 10 0 0 0 0 10 0 10 10 10 10 10 10 0 10 ;;\n"
    "1 2 3 4; 1 4 8 5; 3 7 8 4; 1 5 6 2; 5 8 7 6; 2 6 7 3;\n;;\n";

// The disk, recording each file read in order.
class RecordingFiles final : public FileProvider {
public:
    bool is_file(const std::string& path) const override { return disk_.is_file(path); }
    bool is_directory(const std::string& path) const override { return disk_.is_directory(path); }
    std::variant<std::string, FileReadError> read(const std::string& path, uint64_t max_bytes) const override {
        if (seen_.insert(path).second) order_.push_back(path);
        return disk_.read(path, max_bytes);
    }
    std::string identity(const std::string& path) const override { return disk_.identity(path); }
    const std::vector<std::string>& order() const { return order_; }

private:
    DiskFiles disk_;
    mutable std::set<std::string> seen_;
    mutable std::vector<std::string> order_;
};

std::string read_all(const std::string& path) {
    auto r = read_file(path);
    if (auto* e = std::get_if<FileReadError>(&r)) {
        std::fprintf(stderr, "seed_tool: cannot read '%s': %s\n", path.c_str(), e->message.c_str());
        return {};
    }
    return std::get<std::string>(r);
}

bool write_all(const fs::path& path, const std::string& bytes) {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    if (!out) std::fprintf(stderr, "seed_tool: cannot write '%s'\n", path.string().c_str());
    return static_cast<bool>(out);
}

std::optional<Psurf> parse_pss(const std::string& path, const std::string& text) {
    SourceManager sources;
    DiagnosticSink sink;
    uint32_t inclusion = sources.add_inclusion(sources.add_file(path, text), InclusionKind::Root, {});
    return parse_psurf_text(sources.file(0).text, inclusion, sink);
}

// A seed file name: the path with its folders joined by '_'.
std::string flat_name(const std::string& path) {
    std::string s = fs::path(path).lexically_normal().string();
    for (char& c : s)
        if (c == '/' || c == '\\') c = '_';
    while (!s.empty() && (s[0] == '.' || s[0] == '_')) s.erase(0, 1);
    return s;
}

int parser_seeds(const fs::path& out_dir, const std::vector<std::string>& scenes) {
    int written = 0;
    for (const std::string& env : scenes) {
        RecordingFiles files;
        LoadOptions options;
        options.files = &files;
        options.load_psurfs = false;
        SourceManager sources;
        DiagnosticSink sink;
        Scene scene = load_scene(env, options, sources, sink);
        if (files.order().empty()) continue;
        const fs::path dir = fs::path(env).parent_path();
        auto rel = [&](const std::string& p) { return fs::path(p).lexically_relative(dir).string(); };

        std::string text = read_all(env), with_bps = text;
        for (const std::string& p : files.order()) {
            if (p == env) continue;
            std::string chunk = "\n#### " + rel(p) + "\n" + read_all(p);
            text += chunk;
            with_bps += chunk;
        }
        std::set<std::string> psurfs;
        for (const Figure& f : scene.figures)
            for (const Segment& s : f.segments)
                if (!s.psurf_path.empty()) psurfs.insert(s.psurf_path);
        for (const std::string& p : psurfs) {
            std::string body = read_all(p);
            if (has_bps_magic(body)) continue;
            if (body.size() > kMaxSeedPsurf) body = kCube;
            text += "\n#### " + rel(p) + "\n" + body;
            // The loader falls back from a missing "x.pss" to "x.bps".
            std::optional<Psurf> parsed = parse_pss(p, body);
            if (parsed && fs::path(p).extension() == ".pss")
                with_bps += "\n#### " + rel(default_bps_path(p)) + "\n" + encode_bps(*parsed);
        }
        if (write_all(out_dir / (flat_name(env) + ".seed"), text)) ++written;
        if (!psurfs.empty() && write_all(out_dir / (flat_name(env) + ".bps.seed"), with_bps)) ++written;
    }
    std::printf("seed_tool: %d parser seeds in %s\n", written, out_dir.string().c_str());
    return 0;
}

int bps_seeds(const fs::path& out_dir, const std::vector<std::string>& psurfs) {
    int written = 0;
    for (const std::string& path : psurfs) {
        std::optional<Psurf> p = parse_pss(path, read_all(path));
        if (!p) {
            std::fprintf(stderr, "seed_tool: skipping '%s': not a valid text psurf\n", path.c_str());
            continue;
        }
        if (write_all(out_dir / (fs::path(flat_name(path)).replace_extension(".bps")), encode_bps(*p))) ++written;
    }
    std::printf("seed_tool: %d bps seeds in %s\n", written, out_dir.string().c_str());
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    if (argc < 3) {
        std::fprintf(stderr, "usage: seed_tool parser|bps OUT_DIR FILE...\n");
        return 2;
    }
    std::string mode = argv[1];
    fs::path out_dir = argv[2];
    std::error_code ec;
    fs::create_directories(out_dir, ec);
    std::vector<std::string> inputs(argv + 3, argv + argc);
    if (mode == "parser") return parser_seeds(out_dir, inputs);
    if (mode == "bps") return bps_seeds(out_dir, inputs);
    std::fprintf(stderr, "seed_tool: unknown mode '%s' (parser or bps)\n", mode.c_str());
    return 2;
}
