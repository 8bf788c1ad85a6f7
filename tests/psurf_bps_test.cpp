// The binary psurf (bps) encoding, its validation of corrupt files, and the
// loader that picks between a .pss and its .bps. Byte offsets in the expected
// messages follow the layout in docs/bps.md, worked out in the comments.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <memory>
#include <new>
#include <string>

#include "core/diagnostics.h"
#include "core/inspect.h"
#include "core/loader.h"
#include "core/posing.h"
#include "core/psurf_bps.h"
#include "core/psurf_file.h"
#include "core/psurf_text.h"
#include "core/source.h"
#include "support/test_support.h"

// The largest single allocation since reset, to prove that a corrupt count is
// rejected before anything is allocated for it. The replacement global
// operator new/delete pair malloc with free, as the standard allows; GCC's
// -Wmismatched-new-delete cannot see that the pair is replaced together.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
static std::atomic<size_t> g_largest_allocation{0};

void* operator new(size_t size) {
    size_t seen = g_largest_allocation.load(std::memory_order_relaxed);
    while (size > seen && !g_largest_allocation.compare_exchange_weak(seen, size)) {
    }
    if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
    throw std::bad_alloc();
}
void* operator new[](size_t size) { return operator new(size); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, size_t) noexcept { std::free(p); }
void operator delete[](void* p, size_t) noexcept { std::free(p); }
// The nothrow forms too (std::stable_sort's temporary buffer uses them):
// left to the runtime, they would allocate what the replaced deletes free
// with free(), a mismatch AddressSanitizer aborts on.
void* operator new(size_t size, const std::nothrow_t&) noexcept {
    try {
        return operator new(size);
    } catch (const std::bad_alloc&) {
        return nullptr;
    }
}
void* operator new[](size_t size, const std::nothrow_t&) noexcept {
    try {
        return operator new(size);
    } catch (const std::bad_alloc&) {
        return nullptr;
    }
}
void operator delete(void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { std::free(p); }

namespace peabody {
namespace {

namespace fs = std::filesystem;
using ::testing::ElementsAre;

std::string data_path(const std::string& name) { return std::string(PEABODY_TEST_DATA) + "/psurf/" + name; }

Psurf parse_or_die(const std::string& text) {
    SourceManager sources;
    DiagnosticSink sink;
    uint32_t inclusion = sources.add_inclusion(sources.add_file("t.pss", text), InclusionKind::Root, {});
    std::optional<Psurf> p = parse_psurf_text(sources.file(0).text, inclusion, sink);
    EXPECT_TRUE(p) << format_diagnostics(sink, sources);
    return p ? *p : Psurf{};
}

// One error naming `path`, with exactly this message.
void expect_corrupt(const std::string& bytes, const std::string& message, const InputLimits& limits = {}) {
    DiagnosticSink sink;
    EXPECT_FALSE(decode_bps(bytes, "x.bps", sink, limits));
    ASSERT_EQ(sink.error_count(), 1u);
    EXPECT_EQ(sink.diagnostics()[0].path, "x.bps");
    EXPECT_FALSE(sink.diagnostics()[0].loc.valid());
    EXPECT_EQ(sink.diagnostics()[0].message, message);
}

void put_u32(std::string& b, size_t at, uint32_t v) {
    for (int i = 0; i < 4; ++i) b[at + i] = static_cast<char>((v >> (8 * i)) & 0xff);
}
void put_u64(std::string& b, size_t at, uint64_t v) {
    for (int i = 0; i < 8; ++i) b[at + i] = static_cast<char>((v >> (8 * i)) & 0xff);
}
std::string hex(const std::string& b, size_t at, size_t n) {
    std::string out;
    for (size_t i = 0; i < n; ++i) {
        static const char* digits = "0123456789abcdef";
        auto u = static_cast<unsigned char>(b.at(at + i));
        out += digits[u >> 4];
        out += digits[u & 15];
        if (i + 1 < n) out += ' ';
    }
    return out;
}

// 3 nodes, 1 face of 3 vertices, 1 component, not coloured. Layout:
// header 0..48, nodes 48..120, face starts 120..128, vertices 128..140,
// attributes 140..144, component starts 144..148, smooth 148..149.
const char* kTriangle = "[big] 0 0 0 1 0 0 0 1 0 ;; 1 2 3 [smooth] [attribute 2]; ;;";
// 4 nodes, 2 faces of 3: nodes 48..144, face starts 144..156, vertices
// 156..180, attributes 180..188, component starts 188..192, smooth 192..194.
const char* kTwoTriangles = "0 0 0 1 0 0 1 1 0 0 1 0 ;; 1 2 3; 1 3 4; ;;";

TEST(PsurfBps, HeaderAndLayoutAreAsDocumented) {
    std::string b = encode_bps(parse_or_die(kTriangle));
    ASSERT_EQ(b.size(), 149u);
    EXPECT_EQ(hex(b, 0, 8), "89 42 50 53 0d 0a 1a 0a");      // magic
    EXPECT_EQ(hex(b, 8, 4), "01 00 00 00");                  // version 1
    EXPECT_EQ(hex(b, 12, 4), "01 00 00 00");                 // flags: big
    EXPECT_EQ(hex(b, 16, 8), "03 00 00 00 00 00 00 00");     // nodes
    EXPECT_EQ(hex(b, 24, 8), "01 00 00 00 00 00 00 00");     // faces
    EXPECT_EQ(hex(b, 32, 8), "03 00 00 00 00 00 00 00");     // face vertices
    EXPECT_EQ(hex(b, 40, 8), "01 00 00 00 00 00 00 00");     // components
    EXPECT_EQ(hex(b, 72, 8), "00 00 00 00 00 00 f0 3f");     // node 2 x = 1.0
    EXPECT_EQ(hex(b, 120, 8), "00 00 00 00 03 00 00 00");    // face starts 0 3
    EXPECT_EQ(hex(b, 128, 12), "00 00 00 00 01 00 00 00 02 00 00 00");  // 0-based
    EXPECT_EQ(hex(b, 140, 4), "02 00 00 00");                // attribute 2
    EXPECT_EQ(hex(b, 144, 4), "00 00 00 00");                // component 1 at face 0
    EXPECT_EQ(hex(b, 148, 1), "01");                         // smooth
}

TEST(PsurfBps, NodeColorsFollowTheNodes) {
    std::string b = encode_bps(parse_or_die("0 0 0 [rgb(1,0.5,0)] 1 0 0 0 1 0 ;; 1 2 3; ;"));
    // 48 + 72 nodes + 36 colours + 8 + 12 + 4 + 4 + 1.
    ASSERT_EQ(b.size(), 185u);
    EXPECT_EQ(hex(b, 12, 4), "02 00 00 00");  // flags: node-coloured
    EXPECT_EQ(hex(b, 120, 12), "00 00 80 3f 00 00 00 3f 00 00 00 00");  // 1.0f 0.5f 0.0f
    EXPECT_EQ(hex(b, 132, 12), "00 00 80 3f 00 00 80 3f 00 00 80 3f");  // white
}

TEST(PsurfBps, RoundTripOfEveryTestPsurf) {
    for (const char* name : {"cube_corner.pss", "cube_centred.pss", "cube_node_colored.pss", "big_after_comments.pss",
                             "commas.pss", "numbers.pss", "attributes.pss", "concatenated.pss", "degenerate.pss"}) {
        SCOPED_TRACE(name);
        std::string text = test::read_text(data_path(name));
        ASSERT_FALSE(text.empty());
        Psurf p = parse_or_die(text);
        ASSERT_GT(p.nodes.size(), 0u);
        DiagnosticSink sink;
        std::optional<Psurf> back = decode_bps(encode_bps(p), "x.bps", sink);
        ASSERT_TRUE(back);
        EXPECT_EQ(sink.diagnostics().size(), 0u);
        EXPECT_TRUE(*back == p);
    }
}

TEST(PsurfBps, RoundTripIsBitExactForAwkwardNumbers) {
    Psurf p = parse_or_die(
        "0.1 0.2 0.30000000000000004 1e-300 -123456.78901234567 4.9e-324 1.7976931348623157e308 -0 .3 ;; 1 2 3; ;");
    DiagnosticSink sink;
    std::optional<Psurf> back = decode_bps(encode_bps(p), "x.bps", sink);
    ASSERT_TRUE(back);
    ASSERT_EQ(back->nodes.size(), 3u);
    for (size_t i = 0; i < 3; ++i)
        for (int k = 0; k < 3; ++k)
            EXPECT_EQ(std::memcmp(&back->nodes[i][k], &p.nodes[i][k], sizeof(double)), 0) << i << " " << k;
    EXPECT_EQ(back->nodes[1].z, 4.9e-324);  // the smallest denormal
    EXPECT_TRUE(std::signbit(back->nodes[2].y));  // -0 keeps its sign
}

TEST(PsurfBps, RoundTripOfALargerMesh) {
    std::string text;
    for (int i = 0; i < 300; ++i) text += std::to_string(i * 0.37) + " " + std::to_string(i % 7) + " -" + std::to_string(i) + "\n";
    text += ";;\n";
    for (int i = 1; i + 2 <= 300; ++i)
        text += std::to_string(i) + " " + std::to_string(i + 1) + " " + std::to_string(i + 2) +
                (i % 5 == 0 ? " [smooth]" : "") + (i % 11 == 0 ? " [attribute " + std::to_string(i % 4) + "]" : "") +
                ";\n";
    text += ";;\n";
    Psurf p = parse_or_die(text);
    ASSERT_EQ(p.face_count(), 298u);
    DiagnosticSink sink;
    std::optional<Psurf> back = decode_bps(encode_bps(p), "x.bps", sink);
    ASSERT_TRUE(back);
    EXPECT_TRUE(*back == p);
}

TEST(PsurfBpsCorrupt, BadMagic) {
    std::string b = encode_bps(parse_or_die(kTriangle));
    b[1] = 'X';
    expect_corrupt(b, "not a bps file: wrong magic at byte 0");
    expect_corrupt("", "not a bps file: wrong magic at byte 0");
    expect_corrupt("0 0 0 ;; ;", "not a bps file: wrong magic at byte 0");
}

TEST(PsurfBpsCorrupt, BadVersionAndFlags) {
    std::string b = encode_bps(parse_or_die(kTriangle));
    put_u32(b, 8, 2);
    expect_corrupt(b, "unsupported bps version 2 at byte 8: this peabody reads version 1; regenerate the file with "
                      "'peabody bps'");
    b = encode_bps(parse_or_die(kTriangle));
    put_u32(b, 12, 5);
    expect_corrupt(b, "unknown bps flags 0x4 at byte 12");
}

TEST(PsurfBpsCorrupt, TruncatedAtSeveralPoints) {
    const std::string b = encode_bps(parse_or_die(kTriangle));
    ASSERT_EQ(b.size(), 149u);
    expect_corrupt(b.substr(0, 20), "truncated bps file: 20 bytes, shorter than the 48-byte header");
    expect_corrupt(b.substr(0, 48),
                   "truncated bps file: the node coordinates (9 x 8 bytes) start at byte 48 but the file ends at byte "
                   "48");
    expect_corrupt(b.substr(0, 100),
                   "truncated bps file: the node coordinates (9 x 8 bytes) start at byte 48 but the file ends at byte "
                   "100");
    expect_corrupt(b.substr(0, 124),
                   "truncated bps file: the face starts (2 x 4 bytes) start at byte 120 but the file ends at byte 124");
    expect_corrupt(b.substr(0, 130),
                   "truncated bps file: the face vertices (3 x 4 bytes) start at byte 128 but the file ends at byte "
                   "130");
    expect_corrupt(b.substr(0, 146),
                   "truncated bps file: the component starts (1 x 4 bytes) start at byte 144 but the file ends at "
                   "byte 146");
    expect_corrupt(b.substr(0, 148),
                   "truncated bps file: the face smooth flags (1 x 1 bytes) start at byte 148 but the file ends at "
                   "byte 148");
    // Every prefix fails cleanly, and only the whole file decodes.
    for (size_t n = 0; n < b.size(); ++n) {
        DiagnosticSink sink;
        std::unique_ptr<char[]> exact(new char[n + 1]);
        std::memcpy(exact.get(), b.data(), n);
        EXPECT_FALSE(decode_bps(std::string_view(exact.get(), n), "x.bps", sink)) << n;
        EXPECT_EQ(sink.error_count(), 1u) << n;
    }
}

TEST(PsurfBpsCorrupt, TrailingBytes) {
    std::string b = encode_bps(parse_or_die(kTriangle)) + "abc";
    expect_corrupt(b, "3 trailing bytes after the end of the bps data at byte 149");
}

TEST(PsurfBpsCorrupt, HugeCountsAllocateNothing) {
    const std::string good = encode_bps(parse_or_die(kTriangle));
    std::string b = good;
    put_u64(b, 16, uint64_t{1} << 60);
    expect_corrupt(b, "bps node count 1152921504606846976 at byte 16 exceeds the limit of 4294967295");

    // Counts within the format's limits but beyond the default InputLimits.
    b = good;
    put_u64(b, 16, 16'000'001);
    expect_corrupt(b, "bps node count 16000001 at byte 16 is more than the limit psurf-nodes (16000000)");
    b = good;
    put_u64(b, 24, 16'000'001);
    expect_corrupt(b, "bps face count 16000001 at byte 24 is more than the limit psurf-faces (16000000)");
    b = good;
    put_u64(b, 32, 64'000'001);
    expect_corrupt(b,
                   "bps face vertex count 64000001 at byte 32 is more than the limit psurf-face-vertices (64000000)");

    // Counts within every limit (raised here) but far beyond the file:
    // caught by size before any array is allocated.
    InputLimits raised;
    raised.psurf_nodes = raised.psurf_faces = raised.psurf_face_vertices = UINT32_MAX;
    b = good;
    put_u64(b, 16, UINT32_MAX);
    g_largest_allocation = 0;
    expect_corrupt(b,
                   "truncated bps file: the node coordinates (12884901885 x 8 bytes) start at byte 48 but the file "
                   "ends at byte 149",
                   raised);
    EXPECT_LT(g_largest_allocation.load(), size_t{1} << 16);

    b = good;
    put_u64(b, 24, uint64_t{1} << 40);
    expect_corrupt(b, "bps face count 1099511627776 at byte 24 exceeds the limit of 4294967294");
    b = good;
    put_u64(b, 24, 1000000);
    g_largest_allocation = 0;
    expect_corrupt(b,
                   "truncated bps file: the face starts (1000001 x 4 bytes) start at byte 120 but the file ends at "
                   "byte 149");
    EXPECT_LT(g_largest_allocation.load(), size_t{1} << 16);
    b = good;
    put_u64(b, 32, uint64_t{1} << 33);
    expect_corrupt(b, "bps face vertex count 8589934592 at byte 32 exceeds the limit of 4294967295");
    // A bps file larger than the limit file-bytes is refused before its header is read.
    InputLimits small;
    small.file_bytes = 100;
    expect_corrupt(good, "it is larger than the limit file-bytes (100 bytes)", small);
    b = good;
    put_u64(b, 40, 0);
    expect_corrupt(b, "bps component count 0 at byte 40 is not between 1 and the node count 3");
    b = good;
    put_u64(b, 16, 0);
    expect_corrupt(b, "the bps psurf has no nodes (node count at byte 16)");
}

TEST(PsurfBpsCorrupt, IndexOutOfRange) {
    std::string b = encode_bps(parse_or_die(kTriangle));
    put_u32(b, 136, 3);  // the third vertex: node index 3 of 0..2
    expect_corrupt(b, "face vertex 3 at byte 136 is node index 3 (0-based), out of range: the psurf has 3 nodes");
}

TEST(PsurfBpsCorrupt, FaceStarts) {
    const std::string good = encode_bps(parse_or_die(kTwoTriangles));
    ASSERT_EQ(good.size(), 194u);
    std::string b = good;
    put_u32(b, 148, 7);  // face starts 0 7 6
    expect_corrupt(b, "face starts are not increasing: face 2 starts at vertex 7 and ends at 6, at byte 152");
    b = good;
    put_u32(b, 148, 300);  // face 1 would have 300 vertices
    expect_corrupt(b, "face 1 has 300 vertices; the limit is 256 (face starts at byte 148)");
    b = good;
    put_u32(b, 144, 1);
    expect_corrupt(b, "the first face starts at vertex 1, not 0, at byte 144");
    b = good;
    put_u32(b, 152, 5);  // face starts 0 3 5, but 6 vertices
    expect_corrupt(b, "the face starts end at vertex 5 but the file has 6 face vertices, at byte 152");
}

TEST(PsurfBpsCorrupt, FieldValues) {
    const std::string good = encode_bps(parse_or_die(kTriangle));
    std::string b = good;
    b[148] = 2;
    expect_corrupt(b, "face 1 has smooth flag 2 at byte 148; it must be 0 or 1");
    b = good;
    put_u32(b, 140, 70000);
    expect_corrupt(b, "face 1 has attribute index 70000 at byte 140; the limit is 65535");
    b = good;
    put_u64(b, 80, 0x7ff8000000000000ull);  // node 2's y (the 5th double)
    expect_corrupt(b, "node 2 has a non-finite coordinate at byte 80");
    // A node-coloured triangle: colours follow the 72 bytes of nodes at 120;
    // float 7 (node 3's green) is at 120 + 7 * 4 = 148.
    std::string colored = encode_bps(parse_or_die("0 0 0 [rgb(1,0,0)] 1 0 0 [rgb(0,1,0)] 0 1 0 [rgb(0,0,1)] ;; 1 2 3; ;;"));
    put_u32(colored, 148, 0x7f800000u);  // +inf
    expect_corrupt(colored, "node 3 has a non-finite colour at byte 148");
    b = good;
    put_u32(b, 144, 1);
    expect_corrupt(b, "the first component starts at face 1, not 0, at byte 144");
}

TEST(PsurfBpsCorrupt, ComponentStartsBeyondTheFaces) {
    // Two components of one face each: component starts 0 1 at 188..196.
    Psurf p = parse_or_die("0 0 0 1 0 0 0 1 0 ;; 1 2 3; ; 0 0 1 1 0 1 0 1 1 ;; 1 2 3; ;");
    ASSERT_THAT(p.component_first_face, ElementsAre(0, 1));
    std::string b = encode_bps(p);
    // 48 + 144 nodes; face starts 192..204; vertices 204..228; attributes
    // 228..236; component starts 236..244; smooth 244..246.
    ASSERT_EQ(b.size(), 246u);
    put_u32(b, 240, 3);
    expect_corrupt(b, "component 2 starts at face 3, not between 0 and the face count 2, at byte 240");
}

TEST(PsurfBps, HasBpsMagic) {
    EXPECT_TRUE(has_bps_magic(encode_bps(parse_or_die(kTriangle))));
    EXPECT_FALSE(has_bps_magic("\x89" "BPS"));
    EXPECT_FALSE(has_bps_magic("0 0 0 ;;"));
}

// ---- load_psurf_file and write_bps_file ----

TEST(PsurfFile, DefaultBpsPath) {
    EXPECT_EQ(default_bps_path("a/b.pss"), "a/b.bps");
    EXPECT_EQ(default_bps_path("a/b"), "a/b.bps");
    EXPECT_EQ(default_bps_path("a.v2/b.pss"), "a.v2/b.bps");
    EXPECT_EQ(default_bps_path("cube.PSS"), "cube.bps");
}

struct Files {
    test::TempDir dir;
    std::string cube_pss, cube_bps, triangle_pss;
    Psurf cube, triangle;

    Files() {
        std::string cube_text = test::read_text(data_path("cube_corner.pss"));
        cube_pss = dir.write("cube.pss", cube_text);
        cube_bps = (dir.path() / "cube.bps").string();
        triangle_pss = dir.write("triangle.pss", kTriangle);
        cube = parse_or_die(cube_text);
        triangle = parse_or_die(kTriangle);
    }
    // Puts the triangle's bps under the cube's .bps name, so which file was
    // loaded shows in the result.
    void write_decoy_bps() {
        SourceManager sources;
        DiagnosticSink sink;
        ASSERT_TRUE(write_bps_file(triangle_pss, cube_bps, sources, sink)) << format_diagnostics(sink, sources);
    }
    void set_bps_age(std::chrono::seconds relative_to_pss) {
        fs::last_write_time(cube_bps, fs::last_write_time(cube_pss) + relative_to_pss);
    }
};

struct Loaded {
    SourceManager sources;
    DiagnosticSink sink;
    std::shared_ptr<const Psurf> psurf;
};

std::unique_ptr<Loaded> load(const std::string& path, SourceLoc named_at = {}) {
    auto r = std::make_unique<Loaded>();
    r->psurf = load_psurf_file(path, r->sources, r->sink, named_at);
    return r;
}

TEST(PsurfFile, LoadsTextAndRecordsTheSource) {
    Files f;
    auto r = load(f.cube_pss);
    ASSERT_TRUE(r->psurf) << format_diagnostics(r->sink, r->sources);
    EXPECT_TRUE(*r->psurf == f.cube);
    ASSERT_TRUE(r->sources.find_file(f.cube_pss));
    ASSERT_EQ(r->sources.inclusion_count(), 1u);
    EXPECT_EQ(r->sources.inclusion(0).kind, InclusionKind::Psurf);
}

TEST(PsurfFile, PrefersAnUpToDateBps) {
    Files f;
    f.write_decoy_bps();
    f.set_bps_age(std::chrono::seconds(10));  // newer than the .pss
    auto r = load(f.cube_pss);
    ASSERT_TRUE(r->psurf) << format_diagnostics(r->sink, r->sources);
    EXPECT_TRUE(*r->psurf == f.triangle);
    EXPECT_FALSE(r->sources.find_file(f.cube_pss));  // the text was never read
    EXPECT_EQ(r->sink.diagnostics().size(), 0u);

    f.set_bps_age(std::chrono::seconds(0));  // same time: not older, still used
    r = load(f.cube_pss);
    ASSERT_TRUE(r->psurf);
    EXPECT_TRUE(*r->psurf == f.triangle);
}

TEST(PsurfFile, IgnoresAStaleBps) {
    Files f;
    f.write_decoy_bps();
    f.set_bps_age(std::chrono::seconds(-10));  // the .pss was edited since
    auto r = load(f.cube_pss);
    ASSERT_TRUE(r->psurf) << format_diagnostics(r->sink, r->sources);
    EXPECT_TRUE(*r->psurf == f.cube);
    EXPECT_EQ(r->sink.diagnostics().size(), 0u);
}

TEST(PsurfFile, CorruptUpToDateBpsFallsBackToTheTextWithAWarning) {
    Files f;
    f.dir.write("cube.bps", "garbage");
    f.set_bps_age(std::chrono::seconds(10));
    auto r = load(f.cube_pss);
    ASSERT_TRUE(r->psurf) << format_diagnostics(r->sink, r->sources);
    EXPECT_TRUE(*r->psurf == f.cube);
    EXPECT_EQ(r->sink.error_count(), 0u);
    ASSERT_EQ(r->sink.warning_count(), 1u);
    EXPECT_EQ(r->sink.diagnostics()[0].message, "ignoring '" + f.cube_bps +
                                                    "' (not a bps file: wrong magic at byte 0); reading '" +
                                                    f.cube_pss + "' instead");
}

TEST(PsurfFile, BpsWithoutItsText) {
    Files f;
    f.write_decoy_bps();
    fs::remove(f.cube_pss);
    auto r = load(f.cube_pss);
    ASSERT_TRUE(r->psurf) << format_diagnostics(r->sink, r->sources);
    EXPECT_TRUE(*r->psurf == f.triangle);
}

TEST(PsurfFile, BpsByExtensionAndByMagic) {
    Files f;
    f.write_decoy_bps();
    auto r = load(f.cube_bps);
    ASSERT_TRUE(r->psurf);
    EXPECT_TRUE(*r->psurf == f.triangle);

    std::string odd = (f.dir.path() / "mesh.dat").string();
    fs::copy_file(f.cube_bps, odd);
    r = load(odd);
    ASSERT_TRUE(r->psurf) << format_diagnostics(r->sink, r->sources);
    EXPECT_TRUE(*r->psurf == f.triangle);

    std::string text = f.dir.write("mesh.txt", test::read_text(f.cube_pss));
    r = load(text);
    ASSERT_TRUE(r->psurf) << format_diagnostics(r->sink, r->sources);
    EXPECT_TRUE(*r->psurf == f.cube);
}

TEST(PsurfFile, CorruptBpsIsAnErrorOnItsPath) {
    Files f;
    std::string b = encode_bps(f.triangle);
    b.resize(100);
    std::string path = f.dir.write("broken.bps", b);
    auto r = load(path);
    EXPECT_FALSE(r->psurf);
    ASSERT_EQ(r->sink.error_count(), 1u);
    EXPECT_EQ(r->sink.diagnostics()[0].path, path);
    EXPECT_EQ(r->sink.diagnostics()[0].message,
              "truncated bps file: the node coordinates (9 x 8 bytes) start at byte 48 but the file ends at byte 100");
}

// A scene that names a psurf on line 4, column 12.
struct Scene {
    SourceManager sources;
    SourceLoc named_at;
    Scene() {
        uint32_t file = sources.add_file("scene.env", "figure f {\n  segment s {\n    attribute = skin;\n   psurf = "
                                                      "\"x.pss\";\n  }\n}\n");
        uint32_t inclusion = sources.add_inclusion(file, InclusionKind::Root, {});
        // Line 4 starts after three newlines: "figure f {\n" (11) +
        // "  segment s {\n" (14) + "    attribute = skin;\n" (22) = 47;
        // "   psurf = " is 11 characters, so column 12 is the opening quote.
        named_at = SourceLoc{inclusion, 47 + 11};
    }
};

TEST(PsurfFile, ReadErrorsAreAtTheNamingPlace) {
    Files f;
    Scene scene;
    ASSERT_EQ(scene.sources.line_col(scene.named_at).line, 4u);
    ASSERT_EQ(scene.sources.line_col(scene.named_at).col, 12u);
    DiagnosticSink sink;
    std::string missing = (f.dir.path() / "nope.pss").string();
    EXPECT_FALSE(load_psurf_file(missing, scene.sources, sink, scene.named_at));
    ASSERT_EQ(sink.error_count(), 1u);
    EXPECT_EQ(format_diagnostic(sink.diagnostics()[0], scene.sources),
              "scene.env:4:12: error: cannot read '" + missing +
                  "': No such file or directory\n   psurf = \"x.pss\";\n           ^\n");
}

TEST(PsurfFile, ReadErrorsWithoutANamingPlaceNameThePath) {
    Files f;
    std::string dir_pss = (f.dir.path() / "folder.pss").string();
    fs::create_directory(dir_pss);
    auto r = load(dir_pss);
    EXPECT_FALSE(r->psurf);
    ASSERT_EQ(r->sink.error_count(), 1u);
    EXPECT_EQ(r->sink.diagnostics()[0].path, dir_pss);
    EXPECT_EQ(r->sink.diagnostics()[0].message, "cannot read '" + dir_pss + "': is a directory");
}

TEST(PsurfFile, ErrorsInsideThePsurfShowWhereItWasNamed) {
    Files f;
    Scene scene;
    std::string bad = f.dir.write("bad.pss", "0 0 0 1 0 0 0 1 0 ;;\n1 2 9;\n;;\n");
    DiagnosticSink sink;
    EXPECT_FALSE(load_psurf_file(bad, scene.sources, sink, scene.named_at));
    ASSERT_EQ(sink.error_count(), 1u);
    EXPECT_EQ(format_diagnostic(sink.diagnostics()[0], scene.sources),
              "in psurf named from scene.env:4:12:\n" + bad +
                  ":2:5: error: face index 9 is out of range: the psurf has 3 nodes\n1 2 9;\n    ^\n");
}

// A scene naming x.pss with an up-to-date x.bps beside it reads the bps, and
// says so wherever it names the file: the segment's psurf_path, the psurfs
// list, and the warnings.
TEST(PsurfFile, SceneNamesTheBpsItRead) {
    Files f;
    f.write_decoy_bps();  // the triangle, whose face uses attribute 2
    f.set_bps_age(std::chrono::seconds(10));
    const std::string env = f.dir.write("scene.env", "figure f { segment s { psurf = \"cube.pss\"; } }\n");
    SourceManager sources;
    DiagnosticSink sink;
    peabody::Scene scene = load_scene(env, LoadOptions{}, sources, sink);
    ASSERT_FALSE(sink.has_errors()) << format_diagnostics(sink, sources);
    EXPECT_EQ(scene.figures[0].segments[0].psurf_path, f.cube_bps);
    ASSERT_EQ(scene.psurfs.size(), 1u);
    EXPECT_EQ(scene.psurfs[0].path, f.cube_bps);
    const nlohmann::ordered_json j = peabody::test::inspect_json_of(scene);
    EXPECT_EQ(j["figures"][0]["segments"][0]["psurf"], "cube.pss");  // as written
    EXPECT_EQ(j["figures"][0]["segments"][0]["psurf_path"], f.cube_bps);
    EXPECT_EQ(j["psurfs"][0]["file"], f.cube_bps);
    ASSERT_EQ(sink.warning_count(), 1u);
    EXPECT_EQ(sink.diagnostics()[0].message, "psurf '" + f.cube_bps +
                                                 "' uses 3 attribute indices, but segment 's' names no attributes; "
                                                 "all faces get the default material");
}

// Nodes on lines 1-2, then one face a line. Face 2 (line 4) walks edge 2>1
// twice, and face 1 walks it 1>2: three walks by two faces. Faces 3 and 4
// (lines 5, 6) both walk 3>6. Face 5 (line 7) runs along the x axis: nodes
// 1, 9 and 10 are collinear.
const char* kOddPsurf =
    "0 0 0  1 0 0  0 1 0  0 0 1  0 -1 0\n"
    "1 1 0  0 1 1  1 1 1  5 0 0  6 0 0 ;;\n"
    "1 2 3;\n"
    "2 1 4 2 1 5;\n"
    "3 6 7;\n"
    "3 6 8;\n"
    "1 9 10;\n"
    ";;\n";

// "figure f { segment s { psurf = " is 31 bytes: the name's quote is column 32.
const char* kOddScene = "figure f { segment s { psurf = \"odd.pss\"; } }\n";

// The orientation and zero-area warnings of a text psurf point at the line of
// the face they are about, each face named once.
TEST(PsurfFile, CheckWarningsPointAtTheFaceLine) {
    test::TempDir dir;
    const std::string pss = dir.write("odd.pss", kOddPsurf);
    const std::string env = dir.write("scene.env", kOddScene);
    SourceManager sources;
    DiagnosticSink sink;
    load_scene(env, LoadOptions{}, sources, sink);
    EXPECT_EQ(sink.error_count(), 0u);
    const std::string named = "in psurf named from " + env + ":1:32:\n";
    EXPECT_EQ(format_diagnostics(sink, sources),
              named + pss +
                  ":4:1: warning: edge 1-2 is walked 3 times, by faces 1 and 2; an edge should be in at most two "
                  "faces and walked at most twice (A.4.5)\n"
                  "2 1 4 2 1 5;\n^\n" +
                  named + pss +
                  ":6:1: warning: edge 3-6 is used in the same direction by faces 3 and 4; faces must be oriented "
                  "consistently (A.4.5), so one of each pair is likely flipped\n"
                  "3 6 8;\n^\n" +
                  named + pss +
                  ":7:1: warning: face 5 has zero area (collinear or repeated vertices, or parts turning opposite ways whose areas cancel); its normal is undefined\n"
                  "1 9 10;\n^\n");
}

// A bps has no lines: its warnings name the file read, say where the scene
// named it, and name the faces.
TEST(PsurfFile, CheckWarningsOfABpsNameTheFile) {
    test::TempDir dir;
    const std::string pss = dir.write("odd.pss", kOddPsurf);
    const std::string bps = (dir.path() / "odd.bps").string();
    const std::string env = dir.write("scene.env", kOddScene);
    {
        SourceManager sources;
        DiagnosticSink sink;
        ASSERT_TRUE(write_bps_file(pss, bps, sources, sink)) << format_diagnostics(sink, sources);
    }
    fs::last_write_time(bps, fs::last_write_time(pss) + std::chrono::seconds(10));
    SourceManager sources;
    DiagnosticSink sink;
    load_scene(env, LoadOptions{}, sources, sink);
    const std::string named = "in psurf named from " + env + ":1:32:\n";
    EXPECT_EQ(format_diagnostics(sink, sources),
              named + bps +
                  ": warning: edge 3-6 is used in the same direction by faces 3 and 4; faces must be oriented "
                  "consistently (A.4.5), so one of each pair is likely flipped\n" +
                  named + bps +
                  ": warning: edge 1-2 is walked 3 times, by faces 1 and 2; an edge should be in at most two faces "
                  "and walked at most twice (A.4.5)\n" +
                  named + bps +
                  ": warning: face 5 has zero area (collinear or repeated vertices, or parts turning opposite ways whose areas cancel); its normal is undefined\n");
}

TEST(PsurfFile, WriteBpsFileWritesWhatDecodesToTheText) {
    Files f;
    SourceManager sources;
    DiagnosticSink sink;
    ASSERT_TRUE(write_bps_file(f.cube_pss, f.cube_bps, sources, sink));
    DiagnosticSink decode_sink;
    std::optional<Psurf> back = decode_bps(test::read_text(f.cube_bps), f.cube_bps, decode_sink);
    ASSERT_TRUE(back);
    EXPECT_TRUE(*back == f.cube);
}

TEST(PsurfFile, WriteBpsFileReadsTheTextNeverAStaleBps) {
    Files f;
    f.write_decoy_bps();
    f.set_bps_age(std::chrono::seconds(10));
    // cube.bps holds the triangle and is "up to date"; regenerating it must
    // still come from cube.pss.
    SourceManager sources;
    DiagnosticSink sink;
    ASSERT_TRUE(write_bps_file(f.cube_pss, f.cube_bps, sources, sink));
    DiagnosticSink decode_sink;
    std::optional<Psurf> back = decode_bps(test::read_text(f.cube_bps), f.cube_bps, decode_sink);
    ASSERT_TRUE(back);
    EXPECT_TRUE(*back == f.cube);
}

TEST(PsurfFile, WriteBpsFileWritesNothingOnError) {
    Files f;
    std::string bad = f.dir.write("bad.pss", "0 0 0 ;; 1 2;\n;;\n");
    std::string out = (f.dir.path() / "bad.bps").string();
    SourceManager sources;
    DiagnosticSink sink;
    EXPECT_FALSE(write_bps_file(bad, out, sources, sink));
    EXPECT_EQ(sink.error_count(), 1u);
    EXPECT_EQ(sink.diagnostics()[0].message, "face index 2 is out of range: the psurf has 1 node");
    EXPECT_FALSE(fs::exists(out));

    DiagnosticSink sink2;
    EXPECT_FALSE(write_bps_file((f.dir.path() / "none.pss").string(), out, sources, sink2));
    EXPECT_EQ(sink2.error_count(), 1u);
    EXPECT_FALSE(fs::exists(out));

    DiagnosticSink sink3;
    EXPECT_FALSE(write_bps_file(f.cube_pss, f.cube_pss, sources, sink3));
    EXPECT_EQ(sink3.diagnostics().at(0).message,
              "refusing to overwrite the text psurf '" + f.cube_pss + "' with its bps");
    EXPECT_EQ(test::read_text(f.cube_pss), test::read_text(data_path("cube_corner.pss")));
}

}  // namespace
}  // namespace peabody
