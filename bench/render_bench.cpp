// Render speed: the renderer's rays per second against raw Embree tracing the
// very same rays, plus the bottom-level build, the top-level re-commit after a
// new pose, and peak memory.
//
// The scene is generated in memory: 20 segments in two figures, each its own
// psurf of about 47,500 triangles (smooth spheres and tori, flat boxes,
// cylinders with 200-gon caps; quads and triangles mixed), on a 5 x 4 grid
// standing on a ground that reaches out of view, about a million triangles in
// all, and two lights on segments without geometry. It is rendered at
// 1280x720, 4 spp, all figures in view and nearly every pixel covered.
//
// The raw baseline traces the renderer's own rays: a render with a ray log
// (RenderSettings::ray_log) records every primary and shadow packet it
// traced, all before timing. Each raw variant then lays them out as its
// Embree call wants them and times only its Embree calls, tile-parallel with
// oneTBB over the renderer's 16x16 tiles, against the renderer's own Embree
// scenes (EmbreeDevice::raw_scene). The fastest primary variant plus the
// fastest shadow variant is the baseline.
//
// The last line printed is the summary scripts/bench promises:
//   render: vs_raw_embree=R mrays_per_s=M recommit_ms=T
// R = renderer rays/s / raw rays/s, M = renderer Mrays/s (all AOVs, the CLI's
// default), T = median top-level re-commit after moving every instance.
#include <benchmark/benchmark.h>
#include <embree3/rtcore.h>
#include <fmt/format.h>
#include <sys/resource.h>
#include <tbb/blocked_range.h>
#include <tbb/info.h>
#include <tbb/parallel_for.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "core/pose.h"
#include "core/posed_scene.h"
#include "core/posing.h"
#include "core/psurf.h"
#include "core/transform.h"
#include "core/units.h"
#include "render/camera.h"
#include "render/embree_scene.h"
#include "render/renderer.h"
#include "render/sampling.h"
#include "box_cells.h"
#include "summary_reporter.h"

namespace {

using namespace peabody;
using Clock = std::chrono::steady_clock;

constexpr int kWidth = 1280, kHeight = 720, kSpp = 4;
constexpr uint32_t kFrame = 1;  // RenderSettings' default, which keys the sample pattern
// renderer.cpp's tiling: 16x16 tiles.
constexpr int kTile = 16;
// Whole tiles only, so every packet is full, in the renderer as here.
static_assert(kWidth % kTile == 0 && kHeight % kTile == 0);
constexpr int kTilesX = kWidth / kTile, kTiles = kTilesX * (kHeight / kTile);
constexpr int kTilePixels = kTile * kTile;
constexpr int kTileRays = kTilePixels * kSpp;
constexpr int kSegments = 20;

double seconds_since(Clock::time_point start) { return std::chrono::duration<double>(Clock::now() - start).count(); }

double peak_rss_mb() {
    rusage usage{};
    getrusage(RUSAGE_SELF, &usage);
    return usage.ru_maxrss / 1024.0;  // kilobytes on Linux
}

// ---------------------------------------------------------------- the scene

void add_face(Psurf& p, std::span<const uint32_t> nodes, bool smooth) {
    p.face_vertices.insert(p.face_vertices.end(), nodes.begin(), nodes.end());
    p.face_start.push_back(static_cast<uint32_t>(p.face_vertices.size()));
    p.face_attribute.push_back(0);
    p.face_smooth.push_back(smooth ? 1 : 0);
}

// A grid cell a-b-c-d (counter-clockwise seen from outside) as one quad, or as
// two triangles when `split`: real psurfs mix both.
void add_cell(Psurf& p, uint32_t a, uint32_t b, uint32_t c, uint32_t d, bool split, bool smooth) {
    if (split) {
        add_face(p, std::array{a, b, c}, smooth);
        add_face(p, std::array{a, c, d}, smooth);
    } else {
        add_face(p, std::array{a, b, c, d}, smooth);
    }
}

// Six times the enclosed volume, positive when every face is
// counter-clockwise seen from outside: a generator that got a winding wrong
// would leave its shape unlit and the benchmark without shadow rays.
double signed_volume(const Psurf& p) {
    double v = 0;
    for (size_t f = 0; f < p.face_count(); ++f) {
        const Imath::V3d& a = p.nodes[p.face_vertices[p.face_start[f]]];
        for (uint32_t k = p.face_start[f] + 1; k + 1 < p.face_start[f + 1]; ++k)
            v += a.dot(p.nodes[p.face_vertices[k]].cross(p.nodes[p.face_vertices[k + 1]]));
    }
    return v;
}

// UV sphere: quads, triangle fans at the poles, smooth.
Psurf make_sphere(double radius, uint32_t around, uint32_t rings, double bump) {
    Psurf p;
    auto at = [&](double theta, double phi) {
        const double r = radius * (1 + bump * std::sin(5 * phi) * std::sin(3 * theta));
        return Imath::V3d(r * std::sin(theta) * std::cos(phi), r * std::cos(theta),
                          r * std::sin(theta) * std::sin(phi));
    };
    p.nodes.push_back(at(0, 0));
    for (uint32_t j = 1; j < rings; ++j)
        for (uint32_t i = 0; i < around; ++i) p.nodes.push_back(at(kPi * j / rings, 2 * kPi * i / around));
    p.nodes.push_back(at(kPi, 0));
    const uint32_t north = 0, south = static_cast<uint32_t>(p.nodes.size() - 1);
    auto ring = [&](uint32_t j, uint32_t i) { return 1 + (j - 1) * around + i % around; };
    for (uint32_t i = 0; i < around; ++i) add_face(p, std::array{north, ring(1, i + 1), ring(1, i)}, true);
    for (uint32_t j = 1; j + 1 < rings; ++j)
        for (uint32_t i = 0; i < around; ++i)
            add_cell(p, ring(j, i), ring(j, i + 1), ring(j + 1, i + 1), ring(j + 1, i), false, true);
    for (uint32_t i = 0; i < around; ++i)
        add_face(p, std::array{ring(rings - 1, i), ring(rings - 1, i + 1), south}, true);
    return p;
}

// Torus about the y axis, smooth; every third ring of cells split into triangles.
Psurf make_torus(double major, double minor, uint32_t around, uint32_t across, double bump) {
    Psurf p;
    for (uint32_t i = 0; i < around; ++i)
        for (uint32_t j = 0; j < across; ++j) {
            const double u = 2 * kPi * i / around, v = 2 * kPi * j / across;
            const double r = minor * (1 + bump * std::sin(7 * u) * std::cos(3 * v));
            p.nodes.emplace_back((major + r * std::cos(v)) * std::cos(u), r * std::sin(v),
                                 (major + r * std::cos(v)) * std::sin(u));
        }
    auto node = [&](uint32_t i, uint32_t j) { return (i % around) * across + j % across; };
    for (uint32_t i = 0; i < around; ++i)
        for (uint32_t j = 0; j < across; ++j)
            add_cell(p, node(i, j), node(i, j + 1), node(i + 1, j + 1), node(i + 1, j), j % 3 == 0, true);
    return p;
}

// Box of n x n cells a side, flat-shaded, cells split in a checkerboard.
// Nodes are shared along the edges, so the box is closed.
Psurf make_box(const Imath::V3d& half, uint32_t n) {
    Psurf p;
    peabody::bench::box_cells(
        n,
        [&](const std::array<uint32_t, 3>& c) {
            p.nodes.emplace_back(half.x * (2.0 * c[0] / n - 1), half.y * (2.0 * c[1] / n - 1),
                                 half.z * (2.0 * c[2] / n - 1));
            return static_cast<uint32_t>(p.nodes.size() - 1);
        },
        [&](uint32_t a, uint32_t b, uint32_t c, uint32_t d, uint32_t j, uint32_t k) {
            add_cell(p, a, b, c, d, (j + k) % 2 == 0, false);
        });
    return p;
}

// Cylinder about y: smooth sides (every fourth ring split into triangles) and
// two flat caps, each one polygon of `around` vertices, the long fans psurf
// caps become.
Psurf make_cylinder(double radius, double height, uint32_t around, uint32_t rows, double bump) {
    Psurf p;
    for (uint32_t k = 0; k <= rows; ++k) {
        const double y = height * (static_cast<double>(k) / rows - 0.5);
        const double r = radius * (1 + bump * std::sin(6 * kPi * k / rows));
        for (uint32_t i = 0; i < around; ++i) {
            const double phi = 2 * kPi * i / around;
            p.nodes.emplace_back(r * std::cos(phi), y, -r * std::sin(phi));
        }
    }
    auto ring = [&](uint32_t k, uint32_t i) { return k * around + i % around; };
    for (uint32_t k = 0; k < rows; ++k)
        for (uint32_t i = 0; i < around; ++i)
            add_cell(p, ring(k, i), ring(k, i + 1), ring(k + 1, i + 1), ring(k + 1, i), k % 4 == 0, true);
    std::vector<uint32_t> top, bottom;
    for (uint32_t i = 0; i < around; ++i) {
        top.push_back(ring(rows, i));
        bottom.push_back(ring(0, around - 1 - i));
    }
    add_face(p, top, false);
    add_face(p, bottom, false);
    return p;
}

// The ground: a flat grid facing +y.
Psurf make_ground(double x0, double x1, double z0, double z1, uint32_t nx, uint32_t nz) {
    Psurf p;
    for (uint32_t i = 0; i <= nx; ++i)
        for (uint32_t k = 0; k <= nz; ++k) p.nodes.emplace_back(x0 + (x1 - x0) * i / nx, 0, z0 + (z1 - z0) * k / nz);
    auto node = [&](uint32_t i, uint32_t k) { return i * (nz + 1) + k; };
    for (uint32_t i = 0; i < nx; ++i)
        for (uint32_t k = 0; k < nz; ++k)
            add_cell(p, node(i, k), node(i, k + 1), node(i + 1, k + 1), node(i + 1, k), false, false);
    return p;
}

// Segment k's shape: the four kinds in turn, each a little different, so
// every segment has its own psurf and its own bottom-level build, as the
// parts of a figure do.
std::shared_ptr<const Psurf> make_shape(int k) {
    const double vary = 1 + 0.03 * k;
    switch (k % 4) {
        case 0:
            return std::make_shared<Psurf>(make_sphere(25 * vary, 240, 100, 0.02));  // 47,520 triangles
        case 1:
            return std::make_shared<Psurf>(make_torus(22 * vary, 8, 240, 100, 0.05));  // 48,000
        case 2:
            return std::make_shared<Psurf>(make_box(Imath::V3d(20, 18, 15) * vary, 63));  // 47,628
        default:
            return std::make_shared<Psurf>(make_cylinder(18 * vary, 45, 200, 118, 0.04));  // 47,596
    }
}

Material material_for(int k) {
    static const Imath::V3d kPalette[] = {
        {0.8, 0.3, 0.2}, {0.2, 0.6, 0.8}, {0.7, 0.7, 0.2}, {0.3, 0.8, 0.4}, {0.6, 0.4, 0.8}};
    Material m;
    m.diffuse = kPalette[k % 5];
    m.ambient = m.diffuse * 0.25;
    // Every other segment glossy, so the specular term is paid as in real scenes.
    if (k % 2 == 0) m.specular = Imath::V3d(0.4, 0.4, 0.4);
    m.glossiness = 10 + 5 * (k % 7);
    return m;
}

// Segment k on a 5 x 4 grid, tilted and turned; `moved` is a second pose in
// which every instance has a different transform.
Transform placement(int k, bool moved) {
    const double x = (k % 5 - 2) * 75.0, z = (k / 5 - 1.5) * 75.0;
    Transform t = xyz(0.3 * k, 0.7 * k, 0.1 * k) * translate(x, 30, z);
    if (moved) t = rotate_y(0.35 + 0.01 * k) * t * translate(0, 3, 0);
    return t;
}

struct Shapes {
    std::vector<std::shared_ptr<const Psurf>> segments;
    std::shared_ptr<const Psurf> ground;
};

Shapes make_shapes() {
    Shapes s;
    for (int k = 0; k < kSegments; ++k) {
        s.segments.push_back(make_shape(k));
        if (signed_volume(*s.segments.back()) <= 0) {
            std::fprintf(stderr, "render bench: shape %d is inside out\n", k);
            std::exit(1);
        }
    }
    // Far wider than the figures, so it fills the frame up to near the horizon.
    s.ground = std::make_shared<Psurf>(make_ground(-1500, 1500, -1500, 1500, 150, 150));  // 45,000 triangles
    return s;
}

PosedScene make_posed_scene(const Shapes& shapes, bool moved) {
    PosedScene scene;
    for (int f = 0; f < 2; ++f) {
        PosedFigure fig;
        fig.name = f == 0 ? "figure_a" : "figure_b";
        for (int k = f * kSegments / 2; k < (f + 1) * kSegments / 2; ++k) {
            PosedSegment seg;
            seg.name = fmt::format("part_{}", k);
            seg.global = placement(k, moved);
            seg.psurf = shapes.segments[k];
            seg.materials = {material_for(k)};
            fig.segments.push_back(std::move(seg));
        }
        scene.figures.push_back(std::move(fig));
    }
    PosedFigure stage;
    stage.name = "stage";
    PosedSegment ground;
    ground.name = "ground";
    ground.global = moved ? translate(0, -1, 0) : Transform();
    ground.psurf = shapes.ground;
    Material grey;
    grey.diffuse = Imath::V3d(0.6, 0.6, 0.6);
    ground.materials = {grey};
    stage.segments.push_back(std::move(ground));
    scene.figures.push_back(std::move(stage));

    // Two lights on geometry-less segments: both trace in the top-level scene.
    PosedFigure lamps;
    lamps.name = "lamps";
    for (const char* name : {"key", "fill"}) {
        PosedSegment seg;
        seg.name = name;
        lamps.segments.push_back(std::move(seg));
    }
    scene.figures.push_back(std::move(lamps));
    scene.lights.push_back(
        {"lamps", "key", Imath::V3d(-250, 450, 350), Imath::V3d(0.9, 0.85, 0.8), Imath::V3d(0.1, 0.1, 0.1)});
    scene.lights.push_back(
        {"lamps", "fill", Imath::V3d(350, 250, -150), Imath::V3d(0.3, 0.35, 0.45), Imath::V3d(0.05, 0.05, 0.05)});
    return scene;
}

// ------------------------------------------------------------------- rays

// The renderer's own rays, as a first render logged them (RenderSettings::
// ray_log): per tile, its primary packets (4x4-pixel blocks, one sample
// index each) and its shadow packets (each light's rays compacted into full
// packets, with the device scene they are traced in).
struct PrimaryRays {
    std::vector<std::vector<RayLog::Primary>> tiles;
};

struct ShadowRay {
    Imath::V3f org, dir;
    float tfar = 0;
    uint32_t scene = 0;
};

// The shadow rays of every tile in the renderer's order: tile t's are
// rays[first[t] .. first[t+1]), and packets[t] its packets as traced.
struct ShadowRays {
    std::vector<ShadowRay> rays;
    std::vector<size_t> first;
    std::vector<std::vector<RayLog::Shadow>> packets;
};

template <int K>
struct PacketTypes;
template <>
struct PacketTypes<8> {
    using Ray = RTCRay8;
    using RayHit = RTCRayHit8;
};
template <>
struct PacketTypes<16> {
    using Ray = RTCRay16;
    using RayHit = RTCRayHit16;
};

template <int K>
struct PrimaryPacket {
    alignas(4 * K) int valid[K];
    typename PacketTypes<K>::RayHit rh;
};
template <int K>
struct ShadowPacket {
    alignas(4 * K) int valid[K];
    typename PacketTypes<K>::Ray ray;
};

void intersect(const int* valid, RTCScene scene, RTCIntersectContext* ctx, RTCRayHit8* rh) {
    rtcIntersect8(valid, scene, ctx, rh);
}
void intersect(const int* valid, RTCScene scene, RTCIntersectContext* ctx, RTCRayHit16* rh) {
    rtcIntersect16(valid, scene, ctx, rh);
}
void occluded(const int* valid, RTCScene scene, RTCIntersectContext* ctx, RTCRay8* ray) {
    rtcOccluded8(valid, scene, ctx, ray);
}
void occluded(const int* valid, RTCScene scene, RTCIntersectContext* ctx, RTCRay16* ray) {
    rtcOccluded16(valid, scene, ctx, ray);
}

// Lane `lane` of a packet of any width.
template <class RayK>
void set_lane(RayK& r, int lane, const Imath::V3f& org, const Imath::V3f& dir, float tfar) {
    r.org_x[lane] = org.x;
    r.org_y[lane] = org.y;
    r.org_z[lane] = org.z;
    r.dir_x[lane] = dir.x;
    r.dir_y[lane] = dir.y;
    r.dir_z[lane] = dir.z;
    r.tnear[lane] = 0;
    r.tfar[lane] = tfar;
    r.time[lane] = 0;
    r.mask[lane] = 0xffffffffu;
    r.id[lane] = static_cast<unsigned>(lane);
    r.flags[lane] = 0;
}

void set_ray(RTCRay& r, const Imath::V3f& org, const Imath::V3f& dir, float tfar) {
    r.org_x = org.x;
    r.org_y = org.y;
    r.org_z = org.z;
    r.dir_x = dir.x;
    r.dir_y = dir.y;
    r.dir_z = dir.z;
    r.tnear = 0;
    r.tfar = tfar;
    r.time = 0;
    r.mask = 0xffffffffu;
    r.id = 0;
    r.flags = 0;
}

constexpr float kInfinity = std::numeric_limits<float>::infinity();

Imath::V3f lane_org(const RayPacket& p, int k) { return Imath::V3f(p.org_x[k], p.org_y[k], p.org_z[k]); }
Imath::V3f lane_dir(const RayPacket& p, int k) { return Imath::V3f(p.dir_x[k], p.dir_y[k], p.dir_z[k]); }

RTCIntersectContext make_context(bool coherent) {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    if (coherent) ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
    return ctx;
}

// Runs `trace_tile` on every tile in parallel, as render_image schedules
// tiles, and returns the wall-clock seconds: the Embree calls only, every ray
// having been written beforehand.
double time_tiles(const std::function<void(int tile)>& trace_tile) {
    const auto start = Clock::now();
    tbb::parallel_for(
        tbb::blocked_range<int>(0, kTiles, 1),
        [&](const tbb::blocked_range<int>& range) {
            for (int t = range.begin(); t != range.end(); ++t) trace_tile(t);
        },
        tbb::simple_partitioner());
    return seconds_since(start);
}

// One way of tracing one pass (primary or shadow) of the rays through raw
// Embree. The rays live in the layout the API wants, written by reset().
class RawPass {
public:
    virtual ~RawPass() = default;
    virtual void reset() = 0;           // (re)writes every ray; not timed
    virtual double trace() = 0;         // seconds in the Embree calls
    virtual uint64_t hits() const = 0;  // primary rays that hit, or shadow rays occluded
};

// Primary packets of K lanes: the renderer's own 4x4 blocks for K = 16,
// each split into its two 4x2 halves for K = 8.
template <int K>
class PrimaryPackets final : public RawPass {
public:
    static_assert(K == 8 || K == 16);
    PrimaryPackets(const PrimaryRays& rays, RTCScene scene) : rays_(rays), scene_(scene) {
        first_.push_back(0);
        for (const auto& tile : rays.tiles) first_.push_back(first_.back() + tile.size() * (kPacketWidth / K));
        packets_.resize(first_.back());
    }

    void reset() override {
        tbb::parallel_for(0, kTiles, [&](int tile) {
            PrimaryPacket<K>* out = &packets_[first_[tile]];
            for (const RayLog::Primary& in : rays_.tiles[tile])
                for (int half = 0; half < kPacketWidth / K; ++half, ++out)
                    for (int lane = 0; lane < K; ++lane) {
                        const int k = half * K + lane;
                        out->valid[lane] = in.valid[k];
                        set_lane(out->rh.ray, lane, lane_org(in.rays, k), lane_dir(in.rays, k), kInfinity);
                        out->rh.hit.geomID[lane] = RTC_INVALID_GEOMETRY_ID;
                        out->rh.hit.instID[0][lane] = RTC_INVALID_GEOMETRY_ID;
                    }
        });
    }

    double trace() override {
        return time_tiles([&](int tile) {
            RTCIntersectContext ctx = make_context(true);
            for (size_t p = first_[tile]; p < first_[tile + 1]; ++p)
                intersect(packets_[p].valid, scene_, &ctx, &packets_[p].rh);
        });
    }

    uint64_t hits() const override {
        uint64_t n = 0;
        for (const PrimaryPacket<K>& packet : packets_)
            for (int lane = 0; lane < K; ++lane)
                n += packet.valid[lane] && packet.rh.hit.instID[0][lane] != RTC_INVALID_GEOMETRY_ID;
        return n;
    }

private:
    const PrimaryRays& rays_;
    RTCScene scene_;
    std::vector<size_t> first_;  // per tile, into packets_
    std::vector<PrimaryPacket<K>> packets_;
};

// Primary rays one by one (rtcIntersect1) or as one stream per tile
// (rtcIntersect1M), in the renderer's order, so neighbours in the stream are
// neighbours on the image.
class PrimarySingle final : public RawPass {
public:
    PrimarySingle(const PrimaryRays& rays, RTCScene scene, bool stream) : rays_(rays), scene_(scene), stream_(stream) {
        first_.push_back(0);
        for (const auto& tile : rays.tiles) {
            size_t n = 0;
            for (const RayLog::Primary& p : tile)
                for (int k = 0; k < kPacketWidth; ++k) n += p.valid[k] != 0;
            first_.push_back(first_.back() + n);
        }
        rays_hits_.resize(first_.back());
    }

    void reset() override {
        tbb::parallel_for(0, kTiles, [&](int tile) {
            RTCRayHit* rh = &rays_hits_[first_[tile]];
            for (const RayLog::Primary& p : rays_.tiles[tile])
                for (int k = 0; k < kPacketWidth; ++k) {
                    if (!p.valid[k]) continue;
                    set_ray(rh->ray, lane_org(p.rays, k), lane_dir(p.rays, k), kInfinity);
                    rh->hit.geomID = RTC_INVALID_GEOMETRY_ID;
                    rh->hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
                    ++rh;
                }
        });
    }

    double trace() override {
        return time_tiles([&](int tile) {
            RTCIntersectContext ctx = make_context(true);
            RTCRayHit* rh = &rays_hits_[first_[tile]];
            const size_t n = first_[tile + 1] - first_[tile];
            if (stream_)
                rtcIntersect1M(scene_, &ctx, rh, static_cast<unsigned>(n), sizeof(RTCRayHit));
            else
                for (size_t i = 0; i < n; ++i) rtcIntersect1(scene_, &ctx, &rh[i]);
        });
    }

    uint64_t hits() const override {
        return static_cast<uint64_t>(std::count_if(rays_hits_.begin(), rays_hits_.end(), [](const RTCRayHit& rh) {
            return rh.hit.instID[0] != RTC_INVALID_GEOMETRY_ID;
        }));
    }

private:
    const PrimaryRays& rays_;
    RTCScene scene_;
    bool stream_;
    std::vector<size_t> first_;
    std::vector<RTCRayHit> rays_hits_;
};

// Shadow packets of K lanes. `as_renderer`: exactly the renderer's packets
// (K = 16); otherwise each tile's rays towards one scene are packed into
// full packets of K, the fewest calls for the same rays.
template <int K>
class ShadowPackets final : public RawPass {
public:
    ShadowPackets(const ShadowRays& rays, const EmbreeScene& scene, bool as_renderer, bool coherent)
        : rays_(rays), scene_(scene), coherent_(coherent), tile_first_{0} {
        static_assert(K == 8 || K == 16);
        for (int tile = 0; tile < kTiles; ++tile) {
            const size_t begin = rays.first[tile], end = rays.first[tile + 1];
            if (as_renderer) {
                size_t i = begin;
                for (const RayLog::Shadow& p : rays.packets[tile]) {
                    add_packet(p.scene);
                    for (int k = 0; k < K; ++k)
                        if (p.valid[k]) members_.back()[k] = static_cast<int64_t>(i++);
                }
            } else {
                std::vector<uint32_t> scenes;
                for (size_t i = begin; i < end; ++i)
                    if (std::find(scenes.begin(), scenes.end(), rays.rays[i].scene) == scenes.end())
                        scenes.push_back(rays.rays[i].scene);
                for (uint32_t sc : scenes) {
                    int lane = K;
                    for (size_t i = begin; i < end; ++i) {
                        if (rays.rays[i].scene != sc) continue;
                        if (lane == K) {
                            add_packet(sc);
                            lane = 0;
                        }
                        members_.back()[lane++] = static_cast<int64_t>(i);
                    }
                }
            }
            tile_first_.push_back(members_.size());
        }
        packets_.resize(members_.size());
    }

    void reset() override {
        tbb::parallel_for(size_t{0}, packets_.size(), [&](size_t p) {
            for (int lane = 0; lane < K; ++lane) {
                const int64_t i = members_[p][lane];
                packets_[p].valid[lane] = i >= 0 ? -1 : 0;
                if (i >= 0) {
                    const ShadowRay& r = rays_.rays[i];
                    set_lane(packets_[p].ray, lane, r.org, r.dir, r.tfar);
                } else {
                    set_lane(packets_[p].ray, lane, Imath::V3f(0, 0, 0), Imath::V3f(0, 0, 1), 0);
                }
            }
        });
    }

    double trace() override {
        return time_tiles([&](int tile) {
            RTCIntersectContext ctx = make_context(coherent_);
            for (size_t p = tile_first_[tile]; p < tile_first_[tile + 1]; ++p)
                occluded(packets_[p].valid, scene_.device().raw_scene(scene_of_[p]), &ctx, &packets_[p].ray);
        });
    }

    uint64_t hits() const override {
        uint64_t n = 0;
        for (const ShadowPacket<K>& packet : packets_)
            for (int lane = 0; lane < K; ++lane) n += packet.valid[lane] && packet.ray.tfar[lane] < 0;
        return n;
    }

private:
    void add_packet(uint32_t scene) {
        members_.emplace_back();
        members_.back().fill(-1);
        scene_of_.push_back(scene);
    }

    const ShadowRays& rays_;
    const EmbreeScene& scene_;
    bool coherent_;
    std::vector<std::array<int64_t, K>> members_;  // ray index per lane, -1 for an idle lane
    std::vector<uint32_t> scene_of_;
    std::vector<size_t> tile_first_;
    std::vector<ShadowPacket<K>> packets_;
};

// Shadow rays one by one (rtcOccluded1) or one stream per tile and scene
// (rtcOccluded1M; incoherent only: docs/rendering.md "Embree's coherent
// occlusion bug").
class ShadowSingle final : public RawPass {
public:
    ShadowSingle(const ShadowRays& rays, const EmbreeScene& scene, bool stream) : rays_(rays), scene_(scene), stream_(stream) {
        // Grouped by tile, then scene, so each stream is one contiguous range.
        first_.push_back(0);
        for (int tile = 0; tile < kTiles; ++tile) {
            std::vector<uint32_t> scenes;
            for (size_t i = rays.first[tile]; i < rays.first[tile + 1]; ++i)
                if (std::find(scenes.begin(), scenes.end(), rays.rays[i].scene) == scenes.end())
                    scenes.push_back(rays.rays[i].scene);
            for (uint32_t sc : scenes) {
                for (size_t i = rays.first[tile]; i < rays.first[tile + 1]; ++i)
                    if (rays.rays[i].scene == sc) order_.push_back(i);
                first_.push_back(order_.size());
                scene_of_.push_back(sc);
            }
            tile_streams_.push_back(scene_of_.size());
        }
        buffer_.resize(order_.size());
    }

    void reset() override {
        tbb::parallel_for(size_t{0}, order_.size(), [&](size_t k) {
            const ShadowRay& r = rays_.rays[order_[k]];
            set_ray(buffer_[k], r.org, r.dir, r.tfar);
        });
    }

    double trace() override {
        return time_tiles([&](int tile) {
            RTCIntersectContext ctx = make_context(false);
            for (size_t st = tile == 0 ? 0 : tile_streams_[tile - 1]; st < tile_streams_[tile]; ++st) {
                const size_t begin = first_[st], end = first_[st + 1];
                RTCScene scene = scene_.device().raw_scene(scene_of_[st]);
                if (stream_)
                    rtcOccluded1M(scene, &ctx, &buffer_[begin], static_cast<unsigned>(end - begin), sizeof(RTCRay));
                else
                    for (size_t k = begin; k < end; ++k) rtcOccluded1(scene, &ctx, &buffer_[k]);
            }
        });
    }

    uint64_t hits() const override {
        return static_cast<uint64_t>(
            std::count_if(buffer_.begin(), buffer_.end(), [](const RTCRay& r) { return r.tfar < 0; }));
    }

private:
    const ShadowRays& rays_;
    const EmbreeScene& scene_;
    bool stream_;
    std::vector<size_t> order_;         // into rays_.rays
    std::vector<size_t> first_;         // per stream into order_
    std::vector<uint32_t> scene_of_;    // per stream
    std::vector<size_t> tile_streams_;  // per tile: the end of its streams
    std::vector<RTCRay> buffer_;
};

// The rays of one render, from its log.
void rays_from_log(RayLog& log, PrimaryRays& primary, ShadowRays& shadow) {
    primary.tiles.clear();
    shadow = ShadowRays{};
    shadow.first.push_back(0);
    for (RayLog::Tile& tile : log.tiles) {
        primary.tiles.push_back(std::move(tile.primary));
        for (const RayLog::Shadow& p : tile.shadow)
            for (int k = 0; k < kPacketWidth; ++k)
                if (p.valid[k]) shadow.rays.push_back({lane_org(p.rays, k), lane_dir(p.rays, k), p.rays.tfar[k], p.scene});
        shadow.first.push_back(shadow.rays.size());
        shadow.packets.push_back(std::move(tile.shadow));
    }
    log.tiles.clear();
}

// ------------------------------------------------------------ the fixture

struct Fixture {
    Shapes shapes;
    PosedScene posed;  // as built by hand, for its names
    // Its description (core/posed_scene.h), the pose the rays are made for
    // and the second pose bench_recommit alternates with.
    DescribedPose described;
    Pose moved;
    std::unique_ptr<EmbreeScene> embree;
    EmbreeStats first_stats;  // of the first construction, in a fresh process
    RenderCamera camera;
    Film film;
    RenderWorkspace workspace;
    PrimaryRays primary;
    ShadowRays shadow;
    uint64_t primary_rays = 0, shadow_rays = 0;    // the renderer's counts
    uint64_t renderer_hits = 0, primary_hits = 0;  // primary hits: the renderer's, the raw setup pass's
    double rss_scene_mb = 0, rss_render_mb = 0;
    std::map<std::string, uint64_t> raw_hits;  // per raw benchmark, to check they all traced the same rays
    std::vector<double> recommit_ms, update_ms;
};
Fixture* g = nullptr;

RenderSettings settings_with(AovSelection aovs) {
    RenderSettings s;
    s.spp = kSpp;
    s.frame = kFrame;
    s.aovs = aovs;
    return s;
}

// The renderer's time is the one it reports itself (RenderStats::seconds:
// tracing, shading and storing into the film, reused from frame to frame,
// not the caller's writing).
void bench_render(benchmark::State& state, AovSelection aovs) {
    const RenderSettings settings = settings_with(aovs);
    RenderStats stats;
    // One film and one workspace for every frame, as a sequence renders:
    // the fixture's, which outlive the repetitions (each may be a single
    // iteration).
    Film& film = g->film;
    for (auto _ : state) {
        render_image(*g->embree, g->embree->lights(), g->camera, settings, film, g->workspace, &stats);
        benchmark::DoNotOptimize(film.rgba.data());
        state.SetIterationTime(stats.seconds);
    }
    const double rays = static_cast<double>(stats.primary_rays + stats.shadow_rays);
    state.counters["Mrays/s"] = benchmark::Counter(rays * state.iterations() / 1e6, benchmark::Counter::kIsRate);
}

std::unique_ptr<RawPass> make_raw_pass(const std::string& name);

void bench_raw(benchmark::State& state, const std::string& name, uint64_t rays) {
    std::unique_ptr<RawPass> pass = make_raw_pass(name);
    for (auto _ : state) {
        pass->reset();
        state.SetIterationTime(pass->trace());
    }
    g->raw_hits[name] = pass->hits();
    state.counters["Mrays/s"] =
        benchmark::Counter(static_cast<double>(rays) * state.iterations() / 1e6, benchmark::Counter::kIsRate);
}

// Every instance moves (the two poses alternate); the time is the top-level
// commit EmbreeScene reports, without placing the instances.
void bench_recommit(benchmark::State& state) {
    bool to_moved = true;
    for (auto _ : state) {
        const auto start = Clock::now();
        g->embree->update(to_moved ? g->moved : g->described.pose);
        g->update_ms.push_back(seconds_since(start) * 1e3);
        g->recommit_ms.push_back(g->embree->stats().top_commit_ms);
        state.SetIterationTime(g->embree->stats().top_commit_ms / 1e3);
        to_moved = !to_moved;
    }
    g->embree->update(g->described.pose);  // back to the pose the rays were made for
}

void bench_blas_build(benchmark::State& state) {
    for (auto _ : state) {
        EmbreeScene scene(g->described.scene, g->described.pose);
        state.SetIterationTime(scene.stats().blas_build_ms / 1e3);
    }
}

const char* const kPrimaryVariants[] = {"raw_primary/intersect1", "raw_primary/intersect8", "raw_primary/intersect16",
                                        "raw_primary/intersect1M"};
// Not among them: occlusion with the coherent flag at 16 lanes or in
// streams. In Debian's Embree 3.13.5 (AVX-512 kernels) its coherent 16-wide
// occlusion kernel for instanced scenes can loop for ever
// (docs/rendering.md "Embree's coherent occlusion bug"); the 8-wide one is
// not affected.
const char* const kShadowVariants[] = {"raw_shadow/occluded1", "raw_shadow/occluded16_renderer_packets",
                                       "raw_shadow/occluded8", "raw_shadow/occluded8_coherent",
                                       "raw_shadow/occluded16", "raw_shadow/occluded1M"};

std::unique_ptr<RawPass> make_raw_pass(const std::string& name) {
    const EmbreeScene& s = *g->embree;
    RTCScene top = s.device().raw_scene(0);
    const bool coherent = name.ends_with("_coherent");
    if (name == "raw_primary/intersect1") return std::make_unique<PrimarySingle>(g->primary, top, false);
    if (name == "raw_primary/intersect8") return std::make_unique<PrimaryPackets<8>>(g->primary, top);
    if (name == "raw_primary/intersect16") return std::make_unique<PrimaryPackets<16>>(g->primary, top);
    if (name == "raw_primary/intersect1M") return std::make_unique<PrimarySingle>(g->primary, top, true);
    if (name == "raw_shadow/occluded1") return std::make_unique<ShadowSingle>(g->shadow, s, false);
    // The renderer's shadow packets, with its context (incoherent).
    if (name == "raw_shadow/occluded16_renderer_packets")
        return std::make_unique<ShadowPackets<16>>(g->shadow, s, true, false);
    if (name.starts_with("raw_shadow/occluded8"))
        return std::make_unique<ShadowPackets<8>>(g->shadow, s, false, coherent);
    if (name == "raw_shadow/occluded16") return std::make_unique<ShadowPackets<16>>(g->shadow, s, false, false);
    return std::make_unique<ShadowSingle>(g->shadow, s, true);
}

void register_benchmarks() {
    // Each repetition runs until it has 0.5 s of measured time; the summary
    // takes the median of the repetitions.
    auto configure = [](benchmark::internal::Benchmark* b, benchmark::TimeUnit unit = benchmark::kMillisecond) {
        b->Unit(unit)->UseManualTime()->Repetitions(5)->ReportAggregatesOnly(true);
    };
    configure(benchmark::RegisterBenchmark("render/aovs_all", bench_render, AovSelection{}));
    configure(benchmark::RegisterBenchmark("render/aovs_none", bench_render, AovSelection::none()));
    for (const char* name : kPrimaryVariants)
        configure(benchmark::RegisterBenchmark(name, bench_raw, std::string(name), g->primary_rays));
    for (const char* name : kShadowVariants)
        configure(benchmark::RegisterBenchmark(name, bench_raw, std::string(name), g->shadow_rays));
    // A fixed count of commits per repetition: each is tens of microseconds.
    configure(benchmark::RegisterBenchmark("recommit", bench_recommit)->Iterations(200), benchmark::kMicrosecond);
    configure(benchmark::RegisterBenchmark("blas_build", bench_blas_build)->Iterations(1));
}

double median(std::vector<double> v) {
    if (v.empty()) return 0;
    std::sort(v.begin(), v.end());
    return v.size() % 2 ? v[v.size() / 2] : (v[v.size() / 2 - 1] + v[v.size() / 2]) / 2;
}

// The fastest of `variants` that ran: its name and median seconds.
std::pair<std::string, double> fastest(const std::map<std::string, double>& medians,
                                       std::span<const char* const> variants) {
    std::pair<std::string, double> best{"", std::numeric_limits<double>::infinity()};
    for (const char* name : variants) {
        auto it = medians.find(name);
        if (it != medians.end() && it->second < best.second) best = *it;
    }
    return best;
}

// A first render, before any raw ray exists (so the peak memory after it is
// the renderer's): its ray counts and its primary hits (alpha is hits / spp).
// A second one logs its rays for the raw passes.
void first_render() {
    RenderStats stats;
    Film& film = g->film;
    render_image(*g->embree, g->embree->lights(), g->camera, settings_with(AovSelection{}), film, &stats);
    g->rss_render_mb = peak_rss_mb();
    RayLog log;
    RenderSettings logged = settings_with(AovSelection{});
    logged.ray_log = &log;
    render_image(*g->embree, g->embree->lights(), g->camera, logged, film);
    rays_from_log(log, g->primary, g->shadow);
    PrimaryPackets<16> check(g->primary, g->embree->device().raw_scene(0));
    check.reset();
    check.trace();
    g->primary_hits = check.hits();
    g->primary_rays = stats.primary_rays;
    g->shadow_rays = stats.shadow_rays;
    double coverage = 0;
    for (size_t p = 0; p < film.pixels(); ++p) coverage += film.rgba[4 * p + 3] * kSpp;
    g->renderer_hits = static_cast<uint64_t>(std::llround(coverage));
}

// The raw rays must be the renderer's: as many primary rays, the same
// primary hits, as many shadow rays.
bool same_rays_as_renderer() {
    const uint64_t raw_primary = static_cast<uint64_t>(kTiles) * kTileRays;
    // The renderer finds the same hits when it traces the same rays again.
    if (g->primary_rays == raw_primary && g->renderer_hits == g->primary_hits &&
        g->shadow_rays == g->shadow.rays.size())
        return true;
    std::fprintf(stderr,
                 "render bench: the raw rays are not the renderer's: primary %llu vs %llu, hits %llu vs %llu, "
                 "shadow %llu vs %zu\n",
                 static_cast<unsigned long long>(g->primary_rays), static_cast<unsigned long long>(raw_primary),
                 static_cast<unsigned long long>(g->renderer_hits), static_cast<unsigned long long>(g->primary_hits),
                 static_cast<unsigned long long>(g->shadow_rays), g->shadow.rays.size());
    return false;
}

// World bounds of the figures' segments, the ground left out: the automatic
// framing of just the figures, standing on a floor that reaches out of view.
Imath::Box3d figure_bounds(const EmbreeScene& scene, const PosedScene& posed) {
    Imath::Box3d box;
    for (const RenderInstance& inst : scene.instances()) {
        if (posed.figures[inst.figure].name == "stage") continue;
        const Imath::Box3d& b = scene.meshes()[inst.mesh].bounds;
        for (int k = 0; k < 8; ++k)
            box.extendBy(Imath::V3d(k & 1 ? b.max.x : b.min.x, k & 2 ? b.max.y : b.min.y, k & 4 ? b.max.z : b.min.z) *
                         inst.object_to_world);
    }
    return box;
}

// The automatic framing keeps every corner of the bounds in view, which
// leaves the figures small; a quarter closer they fill the frame and all of
// them stay in view.
RenderCamera close_up(RenderCamera camera, const Imath::V3d& center) {
    camera.camera_to_world = look_at(center + (camera.origin() - center) * 0.75, center);
    return camera;
}

void setup() {
    g->shapes = make_shapes();
    g->posed = make_posed_scene(g->shapes, false);
    g->described = describe(g->posed);
    g->moved = flat_pose(make_posed_scene(g->shapes, true), PoseLayout(g->described.scene));
    g->embree = std::make_unique<EmbreeScene>(g->described.scene, g->described.pose);
    g->first_stats = g->embree->stats();
    g->rss_scene_mb = peak_rss_mb();
    const Imath::Box3d figures = figure_bounds(*g->embree, g->posed);
    g->camera = close_up(frame_bounds(figures, kWidth, kHeight, 40 * kDegree), figures.center());
    first_render();
}

// Every raw variant traced the same rays, so each must find what the setup
// pass found (primary hits) or what the renderer's own packets found
// (occluded shadow rays); a variant that differs is named.
void print_consistency(const std::map<std::string, double>& m) {
    const auto reference = g->raw_hits.find("raw_shadow/occluded16_renderer_packets");
    int differing = 0;
    for (const auto& [name, hits] : g->raw_hits) {
        if (!m.count(name)) continue;
        const bool primary = name.starts_with("raw_primary");
        if (!primary && reference == g->raw_hits.end()) continue;
        const uint64_t expected = primary ? g->primary_hits : reference->second;
        if (hits == expected) continue;
        std::printf("  note: %s found %llu, expected %llu\n", name.c_str(), static_cast<unsigned long long>(hits),
                    static_cast<unsigned long long>(expected));
        ++differing;
    }
    if (differing == 0) std::printf("  every raw variant found the same primary hits and occluded shadow rays\n");
}

// What this CPU gives Embree: a device of its own, configured as
// EmbreeScene's (the default), only to ask.
std::string embree_native_widths() {
    RTCDevice device = rtcNewDevice(nullptr);
    if (!device) return "unknown";
    auto has = [&](RTCDeviceProperty p) { return rtcGetDeviceProperty(device, p) != 0 ? "yes" : "no"; };
    std::string text =
        fmt::format("native packets 4={} 8={} 16={}, streams={}", has(RTC_DEVICE_PROPERTY_NATIVE_RAY4_SUPPORTED),
                    has(RTC_DEVICE_PROPERTY_NATIVE_RAY8_SUPPORTED), has(RTC_DEVICE_PROPERTY_NATIVE_RAY16_SUPPORTED),
                    has(RTC_DEVICE_PROPERTY_RAY_STREAM_SUPPORTED));
    rtcReleaseDevice(device);
    return text;
}

// Prints what was measured, then the summary line; false when a result the
// summary needs is missing.
bool print_summary(const std::map<std::string, double>& m) {
    const auto [best_primary, primary_s] = fastest(m, kPrimaryVariants);
    const auto [best_shadow, shadow_s] = fastest(m, kShadowVariants);
    if (!m.count("render/aovs_all") || best_primary.empty() || best_shadow.empty() || g->recommit_ms.empty()) {
        std::fprintf(stderr, "render: missing results (filtered out or failed); no ratio\n");
        return false;
    }
    const EmbreeStats& st = g->first_stats;
    const double rays = static_cast<double>(g->primary_rays + g->shadow_rays);
    std::printf(
        "render scene: %zu instances, %zu triangles built (%zu instanced), %dx%d, %d spp, %zu lights, %d threads\n",
        g->embree->instances().size(), st.triangles, st.instanced_triangles, kWidth, kHeight, kSpp,
        g->embree->lights().size(), tbb::info::default_concurrency());
    std::printf("render rays: primary=%llu (%.2f%% hit) shadow=%llu\n",
                static_cast<unsigned long long>(g->primary_rays), 100.0 * g->primary_hits / g->primary_rays,
                static_cast<unsigned long long>(g->shadow_rays));
    for (const char* name : {"render/aovs_all", "render/aovs_none"})
        if (m.count(name))
            std::printf("  %-40s %8.1f ms %7.2f Mrays/s\n", name, m.at(name) * 1e3, rays / m.at(name) / 1e6);
    auto print_raw = [&](std::span<const char* const> variants, uint64_t n) {
        for (const char* name : variants) {
            if (!m.count(name)) continue;
            const uint64_t hits = g->raw_hits[name];
            std::printf("  %-40s %8.1f ms %7.2f Mrays/s  %s=%llu\n", name, m.at(name) * 1e3, n / m.at(name) / 1e6,
                        std::string_view(name).starts_with("raw_primary") ? "hits" : "occluded",
                        static_cast<unsigned long long>(hits));
        }
    };
    std::printf("raw embree %d.%d.%d: %s\n", RTC_VERSION_MAJOR, RTC_VERSION_MINOR, RTC_VERSION_PATCH,
                embree_native_widths().c_str());
    print_raw(kPrimaryVariants, g->primary_rays);
    print_raw(kShadowVariants, g->shadow_rays);
    print_consistency(m);
    const double raw_s = primary_s + shadow_s, render_s = m.at("render/aovs_all");
    std::printf("raw embree: %s + %s = %.1f ms, %.2f Mrays/s\n", best_primary.c_str(), best_shadow.c_str(), raw_s * 1e3,
                rays / raw_s / 1e6);
    // The same packets the renderer makes: what is left of the gap is the
    // renderer's own work (ray generation, shading, accumulation).
    if (m.count("raw_primary/intersect16") && m.count("raw_shadow/occluded16_renderer_packets"))
        std::printf("renderer vs its own packets traced raw: %.3f\n",
                    (m.at("raw_primary/intersect16") + m.at("raw_shadow/occluded16_renderer_packets")) / render_s);
    if (m.count("render/aovs_none"))
        std::printf("render (no AOVs) vs raw embree: %.3f\n", raw_s / m.at("render/aovs_none"));
    std::printf("blas_build_ms=%.1f (first, fresh process)", st.blas_build_ms);
    if (m.count("blas_build")) std::printf(" %.1f (median of rebuilds)", m.at("blas_build") * 1e3);
    std::printf("\nrecommit: top_commit_ms median=%.4f over %zu commits, update() median=%.4f ms\n",
                median(g->recommit_ms), g->recommit_ms.size(), median(g->update_ms));
    std::printf("peak rss: %.0f MB after the scene, %.0f MB after one render, %.0f MB at the end (raw ray buffers)\n",
                g->rss_scene_mb, g->rss_render_mb, peak_rss_mb());
    double load[3] = {0, 0, 0};
    if (getloadavg(load, 3) == 3) std::printf("load average at the end: %.2f %.2f %.2f\n", load[0], load[1], load[2]);
    std::printf("render: vs_raw_embree=%.3f mrays_per_s=%.2f recommit_ms=%.4f\n", raw_s / render_s,
                rays / render_s / 1e6, median(g->recommit_ms));
    return true;
}

}  // namespace

int main(int argc, char** argv) {
    benchmark::Initialize(&argc, argv);
    if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
    Fixture fixture;
    g = &fixture;
    const auto start = Clock::now();
    setup();
    if (!same_rays_as_renderer()) return 1;
    std::fprintf(stderr, "render bench setup: %.1f s (%zu triangles, %llu primary rays, %llu hits, %llu shadow rays)\n",
                 seconds_since(start), g->first_stats.triangles, static_cast<unsigned long long>(g->primary_rays),
                 static_cast<unsigned long long>(g->primary_hits), static_cast<unsigned long long>(g->shadow_rays));
    register_benchmarks();
    peabody::bench::SummaryReporter reporter;
    benchmark::RunSpecifiedBenchmarks(&reporter);
    benchmark::Shutdown();
    return print_summary(reporter.median_s) ? 0 : 1;
}
