// Psurf loading speed: the text parser against tinyobjloader on the same
// mesh, and the binary psurf against the text.
//
// One mesh of about a million triangles (a torus, closed and consistently
// oriented) is written once to a temporary folder as mesh.pss, as mesh.obj
// with the same numbers and triangles, and as mesh_binary.bps (a stem of its
// own, so loading mesh.pss never picks the .bps up). Each timed iteration
// reads its file from disk (the page cache, after the first) and builds the
// in-memory mesh. The orientation check is a separate pass and is timed on its
// own, outside the ratios.
//
// The last line printed is the summary scripts/bench promises:
//   psurf: text_vs_tinyobjloader=R1 bps_vs_text=R2
// with R1 = tinyobjloader time / text time and R2 = text time / bps time,
// from the medians of the repetitions.
#include <benchmark/benchmark.h>
#include <fmt/format.h>
#include <tiny_obj_loader.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <string>
#include <variant>

#include "core/diagnostics.h"
#include "summary_reporter.h"
#include "core/file_io.h"
#include "core/psurf_bps.h"
#include "core/psurf_checks.h"
#include "core/psurf_file.h"
#include "core/psurf_text.h"
#include "core/source.h"

namespace {

namespace fs = std::filesystem;
using namespace peabody;

// 1000 x 500 cells of two triangles: 500,000 nodes, 1,000,000 triangles.
constexpr uint32_t kAround = 1000;
constexpr uint32_t kAcross = 500;
constexpr size_t kTriangles = size_t{2} * kAround * kAcross;

struct Files {
    fs::path dir;
    std::string pss, obj, bps;
    size_t pss_bytes = 0, obj_bytes = 0, bps_bytes = 0;
};
Files g_files;

void write_or_die(const std::string& path, const std::string& bytes) {
    std::string message = write_file_atomic(path, bytes);
    if (!message.empty()) {
        std::fprintf(stderr, "cannot write %s: %s\n", path.c_str(), message.c_str());
        std::exit(1);
    }
}

// Writes the mesh in both text formats from one list of formatted numbers, so
// the two parsers read the same digits.
void make_files() {
    g_files.dir = fs::temp_directory_path() / fmt::format("peabody-psurf-bench-{}", ::getpid());
    fs::create_directories(g_files.dir);
    g_files.pss = (g_files.dir / "mesh.pss").string();
    g_files.obj = (g_files.dir / "mesh.obj").string();
    g_files.bps = (g_files.dir / "mesh_binary.bps").string();

    std::string pss = "{ benchmark torus: 500000 nodes, 1000000 triangles }\n";
    std::string obj = "# benchmark torus: 500000 vertices, 1000000 triangles\n";
    const double pi = std::acos(-1.0);
    for (uint32_t i = 0; i < kAround; ++i) {
        for (uint32_t j = 0; j < kAcross; ++j) {
            double u = 2 * pi * i / kAround, v = 2 * pi * j / kAcross;
            // A little bump so the coordinates are not all round numbers.
            double r = 20 + 0.3 * std::sin(7 * u) * std::cos(5 * v);
            std::string xyz = fmt::format("{:.6f} {:.6f} {:.6f}", (60 + r * std::cos(v)) * std::cos(u),
                                          (60 + r * std::cos(v)) * std::sin(u), r * std::sin(v));
            pss += xyz;
            pss += '\n';
            obj += "v ";
            obj += xyz;
            obj += '\n';
        }
    }
    pss += ";;\n";
    auto node = [](uint32_t i, uint32_t j) { return (i % kAround) * kAcross + (j % kAcross) + 1; };
    for (uint32_t i = 0; i < kAround; ++i) {
        for (uint32_t j = 0; j < kAcross; ++j) {
            std::string t1 = fmt::format("{} {} {}", node(i, j), node(i + 1, j), node(i + 1, j + 1));
            std::string t2 = fmt::format("{} {} {}", node(i, j), node(i + 1, j + 1), node(i, j + 1));
            pss += t1 + ";\n" + t2 + ";\n";
            obj += "f " + t1 + "\nf " + t2 + "\n";
        }
    }
    pss += ";;\n";
    write_or_die(g_files.pss, pss);
    write_or_die(g_files.obj, obj);

    SourceManager sources;
    DiagnosticSink sink;
    uint32_t inclusion = sources.add_inclusion(sources.add_file(g_files.pss, pss), InclusionKind::Root, {});
    std::optional<Psurf> p = parse_psurf_text(pss, inclusion, sink);
    if (!p || p->face_count() != kTriangles) {
        std::fprintf(stderr, "the generated psurf does not parse:\n%s", format_diagnostics(sink, sources).c_str());
        std::exit(1);
    }
    std::string bps = encode_bps(*p);
    write_or_die(g_files.bps, bps);
    g_files.pss_bytes = pss.size();
    g_files.obj_bytes = obj.size();
    g_files.bps_bytes = bps.size();
}

void BM_psurf_text(benchmark::State& state) {
    for (auto _ : state) {
        auto text = read_file(g_files.pss);
        if (!std::holds_alternative<std::string>(text)) {
            state.SkipWithError("cannot read mesh.pss");
            break;
        }
        DiagnosticSink sink;
        std::optional<Psurf> p = parse_psurf_text(std::get<std::string>(text), 0, sink);
        if (!p || p->face_count() != kTriangles) {
            state.SkipWithError("mesh.pss did not parse");
            break;
        }
        benchmark::DoNotOptimize(p->face_vertices.data());
    }
    state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * g_files.pss_bytes));
}

void BM_tinyobjloader(benchmark::State& state) {
    for (auto _ : state) {
        tinyobj::ObjReader reader;  // default config: triangulate, vertex colours
        if (!reader.ParseFromFile(g_files.obj) || reader.GetShapes().size() != 1 ||
            reader.GetShapes()[0].mesh.indices.size() != 3 * kTriangles) {
            state.SkipWithError("mesh.obj did not load");
            break;
        }
        benchmark::DoNotOptimize(reader.GetAttrib().vertices.data());
    }
    state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * g_files.obj_bytes));
}

void BM_psurf_bps(benchmark::State& state) {
    for (auto _ : state) {
        // The loader's own path for a .bps: read the file, decode, validate.
        SourceManager sources;
        DiagnosticSink sink;
        std::shared_ptr<const Psurf> p = load_psurf_file(g_files.bps, sources, sink, SourceLoc{});
        if (!p || p->face_count() != kTriangles) {
            state.SkipWithError("mesh_binary.bps did not load");
            break;
        }
        benchmark::DoNotOptimize(p->face_vertices.data());
    }
    state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * g_files.bps_bytes));
}

void BM_orientation_check(benchmark::State& state) {
    SourceManager sources;
    DiagnosticSink load_sink;
    std::shared_ptr<const Psurf> p = load_psurf_file(g_files.bps, sources, load_sink, SourceLoc{});
    if (!p) {
        state.SkipWithError("mesh_binary.bps did not load");
        return;
    }
    for (auto _ : state) {
        DiagnosticSink sink;
        check_psurf_orientation(*p, SourceLoc{}, sink);
        if (sink.warning_count() != 0) {
            state.SkipWithError("the torus should be clean");
            break;
        }
    }
}

// Every benchmark: wall time (the file read is I/O), milliseconds, the median
// of several repetitions so one noisy run cannot swing a ratio.
void configure(benchmark::internal::Benchmark* b) {
    b->Unit(benchmark::kMillisecond)->UseRealTime()->Repetitions(5)->ReportAggregatesOnly(true);
}
BENCHMARK(BM_psurf_text)->Apply(configure);
BENCHMARK(BM_tinyobjloader)->Apply(configure);
BENCHMARK(BM_psurf_bps)->Apply(configure);
BENCHMARK(BM_orientation_check)->Apply(configure);

}  // namespace

int main(int argc, char** argv) {
    benchmark::Initialize(&argc, argv);
    if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
    make_files();
    std::fprintf(stderr, "psurf bench files: %s (pss %.1f MB, obj %.1f MB, bps %.1f MB)\n", g_files.dir.c_str(),
                 g_files.pss_bytes / 1e6, g_files.obj_bytes / 1e6, g_files.bps_bytes / 1e6);
    peabody::bench::SummaryReporter reporter;
    benchmark::RunSpecifiedBenchmarks(&reporter);
    benchmark::Shutdown();
    std::error_code ec;
    fs::remove_all(g_files.dir, ec);

    // Medians in milliseconds.
    std::map<std::string, double> m;
    for (const auto& [name, seconds] : reporter.median_s) m[name] = seconds * 1e3;
    if (!m.count("BM_psurf_text") || !m.count("BM_tinyobjloader") || !m.count("BM_psurf_bps")) {
        std::fprintf(stderr, "psurf: missing results (filtered out or failed); no ratios\n");
        return 1;
    }
    double text = m["BM_psurf_text"], obj = m["BM_tinyobjloader"], bps = m["BM_psurf_bps"];
    std::printf("psurf medians: text=%.1f ms tinyobjloader=%.1f ms bps=%.1f ms", text, obj, bps);
    if (m.count("BM_orientation_check")) std::printf(" orientation_check=%.1f ms", m["BM_orientation_check"]);
    std::printf("\npsurf: text_vs_tinyobjloader=%.2f bps_vs_text=%.2f\n", obj / text, text / bps);
    return 0;
}
