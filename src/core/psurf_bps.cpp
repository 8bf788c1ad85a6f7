#include "core/psurf_bps.h"

#include <fmt/format.h>

#include <unistd.h>

#include <bit>
#include <cerrno>
#include <algorithm>
#include <cstring>
#include <memory>
#include <type_traits>

#include "core/file_io.h"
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

// The file's arrays are little-endian. On a little-endian host the bytes are
// the values, so an array is copied once, straight into its vector (which is
// why bps loads at memory speed); elsewhere each element is then swapped in
// place.
template <typename T>
void swap_to_host(T* values, size_t count) {
    if constexpr (!kLittleHost && sizeof(T) > 1) {
        using U = std::conditional_t<sizeof(T) == 8, uint64_t, uint32_t>;
        for (size_t i = 0; i < count; ++i) {
            U bits;
            std::memcpy(&bits, values + i, sizeof(T));
            bits = byte_swap(bits);
            std::memcpy(values + i, &bits, sizeof(T));
        }
    } else {
        (void)values;
        (void)count;
    }
}

template <typename T>
void store_le(const T* src, size_t count, char* dst) {
    if (count == 0) return;
    std::memcpy(dst, src, count * sizeof(T));
    swap_to_host(reinterpret_cast<T*>(dst), count);  // the swap is its own inverse
}

template <typename T>
void store_one(T v, char* dst) {
    store_le(&v, 1, dst);
}

// An array's place in the file, found from the header's counts.
struct Span {
    uint64_t offset = 0;
    size_t count = 0;  // elements
};

// Thrown at the first problem; caught in decode_bps.
struct BpsFailure {
    std::string message;
};

[[noreturn]] void fail(std::string message) { throw BpsFailure{std::move(message)}; }

// Where the bytes come from: a buffer, or an open file read with pread so the
// arrays go from the page cache into the psurf's vectors in one copy, with no
// file-sized buffer between (that buffer's page faults cost as much as the
// rest of the decoding).
class MemorySource {
public:
    explicit MemorySource(std::string_view bytes) : bytes_(bytes) {}
    uint64_t size() const { return bytes_.size(); }
    void read(uint64_t offset, size_t n, void* dst) const {
        if (n > 0) std::memcpy(dst, bytes_.data() + offset, n);
    }

private:
    std::string_view bytes_;
};

class FileSource {
public:
    FileSource(int fd, uint64_t size) : fd_(fd), size_(size) {}
    uint64_t size() const { return size_; }
    void read(uint64_t offset, size_t n, void* dst) const {
        auto* out = static_cast<char*>(dst);
        size_t done = 0;
        while (done < n) {
            ssize_t got = ::pread(fd_, out + done, n - done, static_cast<off_t>(offset + done));
            if (got < 0 && errno == EINTR) continue;
            if (got < 0) fail(fmt::format("read error at byte {}: {}", offset + done, std::strerror(errno)));
            if (got == 0)
                fail(fmt::format("the file shrank while being read: it ends at byte {}, not {}", offset + done,
                                 size_));
            done += static_cast<size_t>(got);
        }
    }

private:
    int fd_;
    uint64_t size_;
};

template <typename T, typename Source>
T read_one(const Source& src, uint64_t offset) {
    T v;
    src.read(offset, sizeof(T), &v);
    swap_to_host(&v, 1);
    return v;
}

// Arrays are read through a buffer of this many bytes: few enough reads that
// their cost vanishes, and small enough to stay in cache while each chunk is
// checked and then appended. Checking in the same pass as the copy saves a
// second trip through tens of megabytes.
constexpr size_t kChunkBytes = 256 * 1024;

// Reads the `span` elements of T chunk by chunk, calling check(chunk, n,
// first) then append(chunk, n, first), with `first` the array index of
// chunk[0]. The check loops below are written as branch-free reductions (an
// OR of values) so the compiler vectorises them; only when one fails is the
// chunk searched for the first bad value, to name it.
template <typename T, typename Source, typename Check, typename Append>
void read_chunked(const Source& src, const Span& span, Check&& check, Append&& append) {
    constexpr size_t kChunk = kChunkBytes / sizeof(T);
    std::unique_ptr<T[]> buffer(new T[std::min(kChunk, std::max<size_t>(span.count, 1))]);
    for (size_t first = 0; first < span.count; first += kChunk) {
        size_t n = std::min(kChunk, span.count - first);
        src.read(span.offset + first * sizeof(T), n * sizeof(T), buffer.get());
        swap_to_host(buffer.get(), n);
        check(buffer.get(), n, first);
        append(buffer.get(), n, first);
    }
}

// Appends to a vector reserved beforehand, so it is never zero-filled first.
template <typename T>
auto append_to(std::vector<T>& v) {
    return [&v](const T* chunk, size_t n, size_t) { v.insert(v.end(), chunk, chunk + n); };
}

// True when a double or float has the all-ones exponent of inf and NaN:
// (exponent + 1) carries into the bit above the exponent only then.
constexpr uint64_t kDoubleNonFinite = 0x800;
inline uint64_t non_finite_flag(double v) { return ((std::bit_cast<uint64_t>(v) >> 52) & 0x7ff) + 1; }
constexpr uint32_t kFloatNonFinite = 0x100;
inline uint32_t non_finite_flag(float v) { return ((std::bit_cast<uint32_t>(v) >> 23) & 0xff) + 1; }

// An OR of values exceeds a limit of the form 2^k - 1 exactly when one value does.
static_assert((kMaxPsurfAttribute & (kMaxPsurfAttribute + 1)) == 0);
static_assert(((Psurf::kMaxFaceVertices - 1) & Psurf::kMaxFaceVertices) == 0);

// Reads an array of reals, three per node, into `out`, failing at the first
// NaN or infinity with the node it belongs to. The OR of the flags keeps the
// common all-finite chunk to one pass.
template <typename Real, typename Source>
void read_finite(const Source& src, const Span& span, void* out, const char* what) {
    constexpr auto kNonFinite = std::is_same_v<Real, double> ? uint64_t{kDoubleNonFinite} : uint64_t{kFloatNonFinite};
    read_chunked<Real>(
        src, span,
        [&](const Real* c, size_t n, size_t first) {
            uint64_t flags_or = 0;
            for (size_t i = 0; i < n; ++i) flags_or |= non_finite_flag(c[i]);
            if ((flags_or & kNonFinite) == 0) return;
            for (size_t i = 0; i < n; ++i)
                if (non_finite_flag(c[i]) & kNonFinite)
                    fail(fmt::format("node {} has a non-finite {} at byte {}", (first + i) / 3 + 1, what,
                                     span.offset + (first + i) * sizeof(Real)));
        },
        [&](const Real* c, size_t n, size_t first) {
            std::memcpy(static_cast<char*>(out) + first * sizeof(Real), c, n * sizeof(Real));
        });
}

template <typename Source>
Psurf decode(const Source& src, const InputLimits& limits) {
    const uint64_t file_size = src.size();
    if (file_size > limits.file_bytes) fail(too_large_message(limits.file_bytes));
    char magic[8] = {};
    if (file_size >= kBpsMagic.size()) src.read(0, kBpsMagic.size(), magic);
    if (file_size < kBpsMagic.size() || std::string_view(magic, sizeof magic) != kBpsMagic)
        fail("not a bps file: wrong magic at byte 0");
    if (file_size < kBpsHeaderSize)
        fail(fmt::format("truncated bps file: {} bytes, shorter than the {}-byte header", file_size, kBpsHeaderSize));
    uint32_t version = read_one<uint32_t>(src, kVersionAt);
    if (version != kBpsVersion)
        fail(fmt::format("unsupported bps version {} at byte {}: this peabody reads version {}; regenerate the file "
                         "with 'peabody bps'",
                         version, kVersionAt, kBpsVersion));
    uint32_t flags = read_one<uint32_t>(src, kFlagsAt);
    if ((flags & ~kKnownFlags) != 0)
        fail(fmt::format("unknown bps flags 0x{:x} at byte {}", flags & ~kKnownFlags, kFlagsAt));
    const bool colored = (flags & kFlagNodeColored) != 0;
    uint64_t node_count = read_one<uint64_t>(src, kNodeCountAt);
    uint64_t face_count = read_one<uint64_t>(src, kFaceCountAt);
    uint64_t vertex_count = read_one<uint64_t>(src, kVertexCountAt);
    uint64_t component_count = read_one<uint64_t>(src, kComponentCountAt);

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
    auto within = [](uint64_t count, uint64_t limit, const char* what, size_t at, const char* name) {
        if (count > limit)
            fail(fmt::format("bps {} count {} at byte {} is more than the limit {} ({})", what, count, at, name, limit));
    };
    within(node_count, limits.psurf_nodes, "node", kNodeCountAt, "psurf-nodes");
    within(face_count, limits.psurf_faces, "face", kFaceCountAt, "psurf-faces");
    within(vertex_count, limits.psurf_face_vertices, "face vertex", kVertexCountAt, "psurf-face-vertices");
    if (component_count == 0 || component_count > node_count)
        fail(fmt::format("bps component count {} at byte {} is not between 1 and the node count {}", component_count,
                         kComponentCountAt, node_count));

    // Place each array, checking it fits in the file before any allocation:
    // a header claiming 2^60 nodes fails here, not in operator new.
    uint64_t at = kBpsHeaderSize;
    auto place = [&](uint64_t count, size_t element_size, const char* what) {
        uint64_t room = (file_size - at) / element_size;
        if (count > room)
            fail(fmt::format("truncated bps file: the {} ({} x {} bytes) start at byte {} but the file ends at byte {}",
                             what, count, element_size, at, file_size));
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
    if (at != file_size)
        fail(fmt::format("{} trailing bytes after the end of the bps data at byte {}", file_size - at, at));

    Psurf p;
    p.big = (flags & kFlagBig) != 0;

    // Imath vectors are not initialised by their default constructor, so this
    // resize does not touch the memory the chunks are then copied into.
    p.nodes.resize(node_count);
    read_finite<double>(src, nodes, p.nodes.data(), "coordinate");
    if (colored) {
        p.node_colors.resize(node_count);
        read_finite<float>(src, colors, p.node_colors.data(), "colour");
    }

    // Face starts: 0 first, then each face 1 to 256 vertices long. As an
    // unsigned number, size - 1 is over 255 both for an empty or backwards
    // face (it wraps) and for one over the limit.
    p.face_start.clear();
    p.face_start.reserve(starts.count);
    uint32_t previous_start = 0;
    read_chunked<uint32_t>(
        src, starts,
        [&](const uint32_t* c, size_t n, size_t first) {
            if (first == 0 && c[0] != 0)
                fail(fmt::format("the first face starts at vertex {}, not 0, at byte {}", c[0], starts.offset));
            uint32_t sizes_or = first == 0 ? 0 : c[0] - previous_start - 1;
            for (size_t i = 1; i < n; ++i) sizes_or |= c[i] - c[i - 1] - 1;
            if (sizes_or >= Psurf::kMaxFaceVertices) {
                for (size_t i = first == 0 ? 1 : 0; i < n; ++i) {
                    uint32_t a = i == 0 ? previous_start : c[i - 1], b = c[i];
                    size_t face = first + i;  // 1-based number of the face ending here
                    uint64_t byte = starts.offset + (first + i) * 4;
                    if (b <= a)
                        fail(fmt::format("face starts are not increasing: face {} starts at vertex {} and ends at "
                                         "{}, at byte {}",
                                         face, a, b, byte));
                    if (b - a > Psurf::kMaxFaceVertices)
                        fail(fmt::format("face {} has {} vertices; the limit is {} (face starts at byte {})", face,
                                         b - a, Psurf::kMaxFaceVertices, byte));
                }
            }
            previous_start = c[n - 1];
        },
        append_to(p.face_start));
    if (p.face_start.back() != vertex_count)
        fail(fmt::format("the face starts end at vertex {} but the file has {} face vertices, at byte {}",
                         p.face_start.back(), vertex_count, starts.offset + face_count * 4));

    p.face_vertices.reserve(verts.count);
    const auto nodes32 = static_cast<uint32_t>(node_count);
    read_chunked<uint32_t>(
        src, verts,
        [&](const uint32_t* c, size_t n, size_t first) {
            uint32_t out_of_range = 0;
            for (size_t i = 0; i < n; ++i) out_of_range |= c[i] >= nodes32;
            if (out_of_range == 0) return;
            for (size_t i = 0; i < n; ++i)
                if (c[i] >= nodes32)
                    fail(fmt::format("face vertex {} at byte {} is node index {} (0-based), out of range: the psurf "
                                     "has {} nodes",
                                     first + i + 1, verts.offset + (first + i) * 4, c[i], node_count));
        },
        append_to(p.face_vertices));

    p.face_attribute.reserve(attrs.count);
    read_chunked<uint32_t>(
        src, attrs,
        [&](const uint32_t* c, size_t n, size_t first) {
            uint32_t attributes_or = 0;
            for (size_t i = 0; i < n; ++i) attributes_or |= c[i];
            if (attributes_or <= kMaxPsurfAttribute) return;
            for (size_t i = 0; i < n; ++i)
                if (c[i] > kMaxPsurfAttribute)
                    fail(fmt::format("face {} has attribute index {} at byte {}; the limit is {}", first + i + 1, c[i],
                                     attrs.offset + (first + i) * 4, kMaxPsurfAttribute));
        },
        append_to(p.face_attribute));

    p.component_first_face.reserve(comps.count);
    read_chunked<uint32_t>(
        src, comps, [](const uint32_t*, size_t, size_t) {}, append_to(p.component_first_face));
    if (p.component_first_face[0] != 0)
        fail(fmt::format("the first component starts at face {}, not 0, at byte {}", p.component_first_face[0],
                         comps.offset));
    for (size_t c = 1; c < comps.count; ++c) {
        uint32_t a = p.component_first_face[c - 1], b = p.component_first_face[c];
        if (b < a || b > face_count)
            fail(fmt::format("component {} starts at face {}, not between {} and the face count {}, at byte {}", c + 1,
                             b, a, face_count, comps.offset + c * 4));
    }

    p.face_smooth.reserve(smooth.count);
    read_chunked<uint8_t>(
        src, smooth,
        [&](const uint8_t* c, size_t n, size_t first) {
            unsigned flags_or = 0;
            for (size_t i = 0; i < n; ++i) flags_or |= c[i];
            if (flags_or <= 1) return;
            for (size_t i = 0; i < n; ++i)
                if (c[i] > 1)
                    fail(fmt::format("face {} has smooth flag {} at byte {}; it must be 0 or 1", first + i + 1, c[i],
                                     smooth.offset + first + i));
        },
        append_to(p.face_smooth));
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

std::optional<Psurf> decode_bps(std::string_view bytes, const std::string& path, DiagnosticSink& sink,
                                const InputLimits& limits) {
    try {
        return decode(MemorySource(bytes), limits);
    } catch (BpsFailure& failure) {
        sink.file_error(path, std::move(failure.message));
        return std::nullopt;
    }
}

std::optional<Psurf> decode_bps_file(int fd, uint64_t size, const std::string& path, DiagnosticSink& sink,
                                     const InputLimits& limits) {
    try {
        return decode(FileSource(fd, size), limits);
    } catch (BpsFailure& failure) {
        sink.file_error(path, std::move(failure.message));
        return std::nullopt;
    }
}

}  // namespace peabody
