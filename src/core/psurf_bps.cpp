#include "core/psurf_bps.h"

#include <fmt/format.h>

#include <bit>
#include <cstring>
#include <type_traits>

#include "core/psurf_text.h"

namespace peabody {

namespace {

// Version 1 layout (docs/bps.md): a 48-byte header, then the arrays in this
// order, each packed, all little-endian:
//   nodes            node_count * 3 f64
//   node colours     node_count * 3 f32   (only when flag kNodeColored)
//   face starts      (face_count + 1) u32
//   face vertices    vertex_count u32     (0-based node indices)
//   face attributes  face_count u32
//   component starts component_count u32
//   face smooth      face_count u8
// The byte array comes last so every wider array stays aligned to its size.
constexpr uint32_t kFlagBig = 1u << 0;
constexpr uint32_t kFlagNodeColored = 1u << 1;
constexpr uint32_t kKnownFlags = kFlagBig | kFlagNodeColored;

constexpr size_t kVersionAt = 8, kFlagsAt = 12, kNodeCountAt = 16, kFaceCountAt = 24, kVertexCountAt = 32,
                 kComponentCountAt = 40;

// Node arrays are copied as flat arrays of their components. Imath's vectors
// declare copy operations (so are not formally trivially copyable) but are
// three packed members, which is what the copies rely on.
static_assert(sizeof(Imath::V3d) == 3 * sizeof(double) && std::is_standard_layout_v<Imath::V3d>);
static_assert(sizeof(Imath::V3f) == 3 * sizeof(float) && std::is_standard_layout_v<Imath::V3f>);
static_assert(sizeof(double) == 8 && sizeof(float) == 4);

constexpr bool kLittleHost = std::endian::native == std::endian::little;
static_assert(kLittleHost || std::endian::native == std::endian::big, "mixed-endian hosts are not supported");

template <typename U>
U byte_swap(U v) {
    U out = 0;
    for (size_t i = 0; i < sizeof(U); ++i) out = static_cast<U>((out << 8) | ((v >> (8 * i)) & 0xff));
    return out;
}

// Copies `count` elements of T between the file's little-endian bytes and
// memory. On a little-endian host this is one memcpy, which is why bps loads
// at memory speed; elsewhere each element is swapped through its bits.
template <typename T>
void load_le(const char* src, size_t count, T* dst) {
    if constexpr (kLittleHost) {
        if (count > 0) std::memcpy(dst, src, count * sizeof(T));
    } else {
        using U = std::conditional_t<sizeof(T) == 8, uint64_t, std::conditional_t<sizeof(T) == 4, uint32_t, uint8_t>>;
        for (size_t i = 0; i < count; ++i) {
            U bits;
            std::memcpy(&bits, src + i * sizeof(T), sizeof(T));
            if constexpr (sizeof(U) > 1) bits = byte_swap(bits);
            std::memcpy(dst + i, &bits, sizeof(T));
        }
    }
}

template <typename T>
void store_le(const T* src, size_t count, char* dst) {
    if constexpr (kLittleHost) {
        if (count > 0) std::memcpy(dst, src, count * sizeof(T));
    } else {
        using U = std::conditional_t<sizeof(T) == 8, uint64_t, std::conditional_t<sizeof(T) == 4, uint32_t, uint8_t>>;
        for (size_t i = 0; i < count; ++i) {
            U bits;
            std::memcpy(&bits, src + i, sizeof(T));
            if constexpr (sizeof(U) > 1) bits = byte_swap(bits);
            std::memcpy(dst + i * sizeof(T), &bits, sizeof(T));
        }
    }
}

template <typename T>
T load_one(const char* src) {
    T v;
    load_le(src, 1, &v);
    return v;
}

template <typename T>
void store_one(T v, char* dst) {
    store_le(&v, 1, dst);
}

// An array's place in the file, found from the header's counts.
struct Span {
    size_t offset = 0;
    size_t count = 0;  // elements
};

// Thrown at the first problem; caught in decode_bps.
struct BpsFailure {
    std::string message;
};

[[noreturn]] void fail(std::string message) { throw BpsFailure{std::move(message)}; }

bool finite_bits(uint64_t bits) { return ((bits >> 52) & 0x7ff) != 0x7ff; }
bool finite_bits(uint32_t bits) { return ((bits >> 23) & 0xff) != 0xff; }

// Index of the first non-finite value, or count when all are finite. The
// common all-finite case is one branch-free pass the compiler vectorises.
template <typename F>
size_t first_non_finite(const F* values, size_t count) {
    using U = std::conditional_t<sizeof(F) == 8, uint64_t, uint32_t>;
    bool bad = false;
    for (size_t i = 0; i < count; ++i) bad |= !finite_bits(std::bit_cast<U>(values[i]));
    if (!bad) return count;
    for (size_t i = 0; i < count; ++i)
        if (!finite_bits(std::bit_cast<U>(values[i]))) return i;
    return count;
}

Psurf decode(std::string_view bytes) {
    if (bytes.size() < kBpsMagic.size() || bytes.substr(0, kBpsMagic.size()) != kBpsMagic)
        fail("not a bps file: wrong magic at byte 0");
    if (bytes.size() < kBpsHeaderSize)
        fail(fmt::format("truncated bps file: {} bytes, shorter than the {}-byte header", bytes.size(),
                         kBpsHeaderSize));
    const char* data = bytes.data();
    uint32_t version = load_one<uint32_t>(data + kVersionAt);
    if (version != kBpsVersion)
        fail(fmt::format("unsupported bps version {} at byte {}: this peabody reads version {}; regenerate the file "
                         "with 'peabody bps'",
                         version, kVersionAt, kBpsVersion));
    uint32_t flags = load_one<uint32_t>(data + kFlagsAt);
    if ((flags & ~kKnownFlags) != 0)
        fail(fmt::format("unknown bps flags 0x{:x} at byte {}", flags & ~kKnownFlags, kFlagsAt));
    const bool colored = (flags & kFlagNodeColored) != 0;
    uint64_t node_count = load_one<uint64_t>(data + kNodeCountAt);
    uint64_t face_count = load_one<uint64_t>(data + kFaceCountAt);
    uint64_t vertex_count = load_one<uint64_t>(data + kVertexCountAt);
    uint64_t component_count = load_one<uint64_t>(data + kComponentCountAt);

    // Indices are u32 in memory; larger counts cannot be a valid psurf.
    if (node_count == 0) fail(fmt::format("the bps psurf has no nodes (node count at byte {})", kNodeCountAt));
    if (node_count > UINT32_MAX)
        fail(fmt::format("bps node count {} at byte {} exceeds the limit of {}", node_count, kNodeCountAt,
                         UINT32_MAX));
    if (face_count >= UINT32_MAX)
        fail(fmt::format("bps face count {} at byte {} exceeds the limit of {}", face_count, kFaceCountAt,
                         UINT32_MAX - 1));
    if (vertex_count > UINT32_MAX)
        fail(fmt::format("bps face vertex count {} at byte {} exceeds the limit of {}", vertex_count, kVertexCountAt,
                         UINT32_MAX));
    if (component_count == 0 || component_count > node_count)
        fail(fmt::format("bps component count {} at byte {} is not between 1 and the node count {}", component_count,
                         kComponentCountAt, node_count));

    // Place each array, checking it fits in the file before any allocation:
    // a header claiming 2^60 nodes fails here, not in operator new.
    size_t at = kBpsHeaderSize;
    auto place = [&](size_t count, size_t element_size, const char* what) {
        size_t room = (bytes.size() - at) / element_size;
        if (count > room)
            fail(fmt::format("truncated bps file: the {} ({} x {} bytes) start at byte {} but the file ends at byte {}",
                             what, count, element_size, at, bytes.size()));
        Span s{at, count};
        at += count * element_size;
        return s;
    };
    Span nodes = place(node_count * 3, sizeof(double), "node coordinates");
    Span colors = colored ? place(node_count * 3, sizeof(float), "node colours") : Span{at, 0};
    Span starts = place(face_count + 1, sizeof(uint32_t), "face starts");
    Span verts = place(vertex_count, sizeof(uint32_t), "face vertices");
    Span attrs = place(face_count, sizeof(uint32_t), "face attributes");
    Span comps = place(component_count, sizeof(uint32_t), "component starts");
    Span smooth = place(face_count, sizeof(uint8_t), "face smooth flags");
    if (at != bytes.size())
        fail(fmt::format("{} trailing bytes after the end of the bps data at byte {}", bytes.size() - at, at));

    Psurf p;
    p.big = (flags & kFlagBig) != 0;
    p.nodes.resize(node_count);
    load_le(data + nodes.offset, nodes.count, reinterpret_cast<double*>(p.nodes.data()));
    if (size_t i = first_non_finite(reinterpret_cast<const double*>(p.nodes.data()), nodes.count); i < nodes.count)
        fail(fmt::format("node {} has a non-finite coordinate at byte {}", i / 3 + 1, nodes.offset + i * 8));
    if (colored) {
        p.node_colors.resize(node_count);
        load_le(data + colors.offset, colors.count, reinterpret_cast<float*>(p.node_colors.data()));
        if (size_t i = first_non_finite(reinterpret_cast<const float*>(p.node_colors.data()), colors.count);
            i < colors.count)
            fail(fmt::format("node {} has a non-finite colour at byte {}", i / 3 + 1, colors.offset + i * 4));
    }

    p.face_start.resize(starts.count);
    load_le(data + starts.offset, starts.count, p.face_start.data());
    if (p.face_start[0] != 0)
        fail(fmt::format("the first face starts at vertex {}, not 0, at byte {}", p.face_start[0], starts.offset));
    {
        // size - 1 as unsigned is >= the limit both for an empty or backwards
        // face (wraps) and for one over the limit: one vectorisable test.
        bool bad = false;
        for (size_t f = 0; f < face_count; ++f)
            bad |= p.face_start[f + 1] - p.face_start[f] - 1 >= Psurf::kMaxFaceVertices;
        if (bad) {
            for (size_t f = 0; f < face_count; ++f) {
                uint32_t a = p.face_start[f], b = p.face_start[f + 1];
                size_t byte = starts.offset + (f + 1) * 4;
                if (b <= a)
                    fail(fmt::format("face starts are not increasing: face {} starts at vertex {} and ends at {}, at "
                                     "byte {}",
                                     f + 1, a, b, byte));
                if (b - a > Psurf::kMaxFaceVertices)
                    fail(fmt::format("face {} has {} vertices; the limit is {} (face starts at byte {})", f + 1, b - a,
                                     Psurf::kMaxFaceVertices, byte));
            }
        }
    }
    if (p.face_start.back() != vertex_count)
        fail(fmt::format("the face starts end at vertex {} but the file has {} face vertices, at byte {}",
                         p.face_start.back(), vertex_count, starts.offset + face_count * 4));

    p.face_vertices.resize(verts.count);
    load_le(data + verts.offset, verts.count, p.face_vertices.data());
    {
        uint32_t highest = 0;
        for (uint32_t v : p.face_vertices) highest = v > highest ? v : highest;
        if (!p.face_vertices.empty() && highest >= node_count) {
            for (size_t i = 0; i < verts.count; ++i)
                if (p.face_vertices[i] >= node_count)
                    fail(fmt::format("face vertex {} at byte {} is node index {} (0-based), out of range: the psurf "
                                     "has {} nodes",
                                     i + 1, verts.offset + i * 4, p.face_vertices[i], node_count));
        }
    }

    p.face_attribute.resize(attrs.count);
    load_le(data + attrs.offset, attrs.count, p.face_attribute.data());
    {
        uint32_t highest = 0;
        for (uint32_t a : p.face_attribute) highest = a > highest ? a : highest;
        if (highest > kMaxPsurfAttribute) {
            for (size_t f = 0; f < face_count; ++f)
                if (p.face_attribute[f] > kMaxPsurfAttribute)
                    fail(fmt::format("face {} has attribute index {} at byte {}; the limit is {}", f + 1,
                                     p.face_attribute[f], attrs.offset + f * 4, kMaxPsurfAttribute));
        }
    }

    p.component_first_face.resize(comps.count);
    load_le(data + comps.offset, comps.count, p.component_first_face.data());
    if (p.component_first_face[0] != 0)
        fail(fmt::format("the first component starts at face {}, not 0, at byte {}", p.component_first_face[0],
                         comps.offset));
    for (size_t c = 1; c < comps.count; ++c) {
        uint32_t a = p.component_first_face[c - 1], b = p.component_first_face[c];
        if (b < a || b > face_count)
            fail(fmt::format("component {} starts at face {}, not between {} and the face count {}, at byte {}", c + 1,
                             b, a, face_count, comps.offset + c * 4));
    }

    p.face_smooth.resize(smooth.count);
    load_le(data + smooth.offset, smooth.count, p.face_smooth.data());
    {
        uint8_t any = 0;
        for (uint8_t s : p.face_smooth) any |= s;
        if ((any & ~1u) != 0) {
            for (size_t f = 0; f < face_count; ++f)
                if (p.face_smooth[f] > 1)
                    fail(fmt::format("face {} has smooth flag {} at byte {}; it must be 0 or 1", f + 1,
                                     p.face_smooth[f], smooth.offset + f));
        }
    }
    return p;
}

}  // namespace

bool has_bps_magic(std::string_view bytes) { return bytes.substr(0, kBpsMagic.size()) == kBpsMagic; }

std::string encode_bps(const Psurf& p) {
    const size_t n = p.nodes.size(), faces = p.face_count(), verts = p.face_vertices.size();
    const size_t comps = p.component_first_face.size();
    const bool colored = p.node_colored();
    size_t size = kBpsHeaderSize + n * 24 + (colored ? n * 12 : 0) + (faces + 1) * 4 + verts * 4 + faces * 4 +
                  comps * 4 + faces;
    std::string out(size, '\0');
    char* d = out.data();
    std::memcpy(d, kBpsMagic.data(), kBpsMagic.size());
    store_one<uint32_t>(kBpsVersion, d + kVersionAt);
    store_one<uint32_t>((p.big ? kFlagBig : 0) | (colored ? kFlagNodeColored : 0), d + kFlagsAt);
    store_one<uint64_t>(n, d + kNodeCountAt);
    store_one<uint64_t>(faces, d + kFaceCountAt);
    store_one<uint64_t>(verts, d + kVertexCountAt);
    store_one<uint64_t>(comps, d + kComponentCountAt);
    size_t at = kBpsHeaderSize;
    store_le(reinterpret_cast<const double*>(p.nodes.data()), n * 3, d + at);
    at += n * 24;
    if (colored) {
        store_le(reinterpret_cast<const float*>(p.node_colors.data()), n * 3, d + at);
        at += n * 12;
    }
    store_le(p.face_start.data(), faces + 1, d + at);
    at += (faces + 1) * 4;
    store_le(p.face_vertices.data(), verts, d + at);
    at += verts * 4;
    store_le(p.face_attribute.data(), faces, d + at);
    at += faces * 4;
    store_le(p.component_first_face.data(), comps, d + at);
    at += comps * 4;
    store_le(p.face_smooth.data(), faces, d + at);
    return out;
}

std::optional<Psurf> decode_bps(std::string_view bytes, const std::string& path, DiagnosticSink& sink) {
    try {
        return decode(bytes);
    } catch (BpsFailure& failure) {
        sink.file_error(path, std::move(failure.message));
        return std::nullopt;
    }
}

}  // namespace peabody
