#include "render/renderer.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>

#include <fmt/format.h>
#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include "core/error.h"
#include "render/ray_offset.h"
#include "render/render_kernels.h"
#include "render/sampling.h"

namespace peabody {

namespace {

constexpr int kTile = 16;  // pixels; a multiple of the 4x4 packet block
constexpr int kBlock = 4;
constexpr int kBlocksPerTile = (kTile / kBlock) * (kTile / kBlock);
constexpr int kTilePixels = kTile * kTile;

// Per-pixel sums of one tile, accumulated in double in sample order; only
// the selected layers are kept.
struct TileSums {
    int x0 = 0, y0 = 0, w = 0, h = 0;
    size_t lights = 0;
    std::vector<double> rgb, coverage, normal, albedo, ambient, unlit, light;
    // The data layers' sample: the one nearest the pixel centre (its squared
    // distance in `nearest`).
    std::vector<float> nearest, z, segment_id, figure_id;

    void reset(int x, int y, int tw, int th, size_t light_count, const AovSelection& aovs) {
        x0 = x;
        y0 = y;
        w = tw;
        h = th;
        lights = light_count;
        const size_t n = static_cast<size_t>(tw) * th;
        auto clear = [n](std::vector<double>& v, size_t per_pixel, bool used) { v.assign(used ? per_pixel * n : 0, 0.0); };
        clear(rgb, 3, true);
        clear(coverage, 1, true);
        clear(normal, 3, aovs.normal);
        clear(albedo, 3, aovs.albedo);
        clear(ambient, 3, aovs.ambient);
        clear(unlit, 3, aovs.unlit);
        clear(light, 3 * lights, aovs.lights);
        const bool data = aovs.z || aovs.ids;
        nearest.assign(data ? n : 0, std::numeric_limits<float>::infinity());
        z.assign(data ? n : 0, std::numeric_limits<float>::infinity());
        segment_id.assign(data ? n : 0, 0);
        figure_id.assign(data ? n : 0, 0);
    }
};

void add3(std::vector<double>& v, size_t i, const Imath::V3d& c) {
    v[3 * i] += c.x;
    v[3 * i + 1] += c.y;
    v[3 * i + 2] += c.z;
}

// What a lane's primary ray hit, in double.
struct Hit {
    const RenderInstance* instance = nullptr;
    const RenderMesh* mesh = nullptr;
    uint32_t triangle = 0;
    double u = 0, v = 0;
    Imath::V3d geometric_normal;  // unit, world space
    bool front = false;           // the camera sees the side the normal points to
    Imath::V3d shading_normal;    // shade_normal()
    Imath::V3d position, local_position;  // place()
    Imath::V3d to_eye;                    // unit, towards the camera
    double shadow_offset = 0;                     // place(): cm along geometric_normal
};

// One thread's working memory, reused from tile to tile.
struct Scratch {
    TileSums sums;
    std::array<PixelBlock, kBlocksPerTile> blocks;
    RayPacket packet;         // primary rays
    RayPacket shadow_packet;  // shadow rays: what is the same for every one set once
    alignas(64) float offset2[kPacketWidth];
    std::array<Hit, kPacketWidth> lane_hits;  // what each lane of the packet in hand hit
    HitBatch hits;                   // the lit hits of one sample pass over the tile
    std::vector<uint16_t> hit_pixel;  // each one's pixel in the tile
    ShadowStream shadow;
    LaneMask shadow_valid;

    Scratch() {
        for (int k = 0; k < kPacketWidth; ++k) {
            shadow_packet.tnear[k] = 0;
            shadow_packet.time[k] = 0;
            shadow_packet.mask[k] = 0xffffffffu;
            shadow_packet.id[k] = static_cast<uint32_t>(k);
            shadow_packet.flags[k] = 0;
        }
        hits.reserve(kTilePixels);
        hit_pixel.resize(kTilePixels);
        shadow.reserve(kTilePixels);
    }
};


class TileRenderer {
public:
    TileRenderer(const EmbreeScene& scene, const std::vector<RenderLight>& lights, const RenderCamera& camera,
                 const RenderSettings& settings, const PixelFilter& filter)
        : scene_(scene), lights_(lights), camera_(camera), settings_(settings), basis_(camera_basis(camera)) {
        samples_.spp = static_cast<uint32_t>(settings.spp);
        samples_.columns = std::max<uint32_t>(1, static_cast<uint32_t>(std::sqrt(static_cast<double>(settings.spp))));
        samples_.rows = (samples_.spp + samples_.columns - 1) / samples_.columns;
        samples_.filter_inverse = filter.inverse_table().data();
        forward_ = Imath::V3d(basis_.forward[0], basis_.forward[1], basis_.forward[2]);
        ambient_sum_ = Imath::V3d(0, 0, 0);
        for (const RenderLight& l : lights_) {
            ambient_sum_ += l.ambient;
            LightSample ls;
            for (int c = 0; c < 3; ++c) ls.position[c] = static_cast<float>(l.position[c]);
            ls.inverse_square = settings.falloff == Falloff::InverseSquare;
            light_samples_.push_back(ls);
        }
    }

    void render(Scratch& sc, RayLog::Tile* log, uint64_t& primary, uint64_t& shadow) const {
        TileSums& acc = sc.sums;
        for (int b = 0; b < kBlocksPerTile; ++b) {
            PixelBlock& block = sc.blocks[b];
            block.x0 = acc.x0 + (b % (kTile / kBlock)) * kBlock;
            block.y0 = acc.y0 + (b / (kTile / kBlock)) * kBlock;
            for (int lane = 0; lane < kPacketWidth; ++lane) {
                const int x = block.x0 + lane % kBlock, y = block.y0 + lane / kBlock;
                const bool inside = x < acc.x0 + acc.w && y < acc.y0 + acc.h;
                block.valid[lane] = inside ? -1 : 0;
                block.pattern[lane] =
                    inside ? pixel_pattern(settings_.frame, static_cast<uint32_t>(x), static_cast<uint32_t>(y)) : 0;
            }
        }
        for (uint32_t s = 0; s < samples_.spp; ++s) {
            sc.hits.count = 0;
            for (const PixelBlock& block : sc.blocks) {
                if (block.x0 >= acc.x0 + acc.w || block.y0 >= acc.y0 + acc.h) continue;
                trace_block(sc, block, s, log, primary);
            }
            for (size_t l = 0; l < lights_.size(); ++l) shadow += light_hits(sc, l, log);
        }
    }

private:
    // Traces sample s of one block and adds what needs no light; the lit
    // hits go to sc.hits for the lights.
    void trace_block(Scratch& sc, const PixelBlock& block, uint32_t s, RayLog::Tile* log, uint64_t& primary) const {
        RayPacket& rays = sc.packet;
        camera_packet(basis_, samples_, block, s, rays, sc.offset2);
        if (log) log->primary.push_back({rays, block.valid});
        scene_.device().intersect(block.valid, rays);
        TileSums& acc = sc.sums;
        const bool data = settings_.aovs.z || settings_.aovs.ids;
        // The hits' triangle data are scattered over the meshes: asking for
        // all of them first lets their cache misses overlap.
        for (int lane = 0; lane < kPacketWidth; ++lane) {
            if (!block.valid[lane] || rays.inst[lane] == kNoHit) continue;
            const RenderMesh& mesh = scene_.meshes()[scene_.instances()[rays.inst[lane]].mesh];
            const size_t t = rays.prim[lane];
            __builtin_prefetch(&mesh.triangle_normal[t]);
            __builtin_prefetch(&mesh.corner_normal[3 * t]);
            __builtin_prefetch(&mesh.triangle_attribute[t]);
            __builtin_prefetch(&mesh.indices[3 * t]);
        }
        // Lane by lane in passes, each short: the lanes' chains of square
        // roots and divisions are independent, and a short loop lets the
        // processor overlap them where one long one would wait on each.
        // Each lane is its own pixel, so the order of the passes changes no
        // sum.
        std::array<Hit, kPacketWidth>& hits = sc.lane_hits;
        std::array<size_t, kPacketWidth> pixel;
        std::array<bool, kPacketWidth> hit{}, lit{};
        for (int lane = 0; lane < kPacketWidth; ++lane) {
            if (!block.valid[lane]) continue;
            ++primary;
            pixel[lane] = static_cast<size_t>(block.y0 - acc.y0 + lane / kBlock) * acc.w +
                          static_cast<size_t>(block.x0 - acc.x0 + lane % kBlock);
            hit[lane] = rays.inst[lane] != kNoHit;
            if (hit[lane]) find_hit(rays, lane, hits[lane]);
        }
        if (data)
            for (int lane = 0; lane < kPacketWidth; ++lane) {
                if (!block.valid[lane]) continue;
                const size_t i = pixel[lane];
                if (sc.offset2[lane] >= acc.nearest[i]) continue;
                Hit& h = hits[lane];
                acc.nearest[i] = sc.offset2[lane];
                acc.z[i] = hit[lane] ? static_cast<float>(depth(h, rays, lane)) : std::numeric_limits<float>::infinity();
                acc.segment_id[i] = hit[lane] ? static_cast<float>(h.instance->segment_id) : 0;
                acc.figure_id[i] = hit[lane] ? static_cast<float>(h.instance->figure + 1) : 0;
            }
        for (int lane = 0; lane < kPacketWidth; ++lane) {
            if (!hit[lane]) continue;
            Hit& h = hits[lane];
            lit[lane] = h.front && !lights_.empty() && !h.mesh->node_colored();
            if (lit[lane] || settings_.aovs.normal) shade_normal(h);
        }
        for (int lane = 0; lane < kPacketWidth; ++lane)
            if (lit[lane]) place(hits[lane]);
        for (int lane = 0; lane < kPacketWidth; ++lane)
            if (lit[lane]) hits[lane].to_eye = -unit(Imath::V3d(rays.dir_x[lane], rays.dir_y[lane], rays.dir_z[lane]));
        for (int lane = 0; lane < kPacketWidth; ++lane) {
            if (!hit[lane]) continue;
            const Hit& h = hits[lane];
            const size_t i = pixel[lane];
            acc.coverage[i] += 1;
            if (settings_.aovs.normal) add3(acc.normal, i, h.shading_normal);
            if (h.mesh->node_colored()) {
                const Imath::V3d c = node_color(h);
                // Their own layer, not the ambient one: scaling the lights'
                // ambient colours then scales the ambient layer exactly.
                add3(acc.rgb, i, c);
                if (settings_.aovs.unlit) add3(acc.unlit, i, c);
                if (settings_.aovs.albedo) add3(acc.albedo, i, c);
                continue;
            }
            const ShadingMaterial& m =
                scene_.materials()[h.instance->material(h.mesh->triangle_attribute[h.triangle])];
            const Imath::V3d amb(m.ambient[0] * ambient_sum_.x, m.ambient[1] * ambient_sum_.y, m.ambient[2] * ambient_sum_.z);
            add3(acc.rgb, i, amb);
            if (settings_.aovs.ambient) add3(acc.ambient, i, amb);
            if (settings_.aovs.albedo) add3(acc.albedo, i, Imath::V3d(m.diffuse[0], m.diffuse[1], m.diffuse[2]));
            if (lit[lane]) add_lit_hit(sc, h, m, i);
        }
    }

    void add_lit_hit(Scratch& sc, const Hit& h, const ShadingMaterial& m, size_t pixel) const {
        HitBatch& b = sc.hits;
        const size_t k = b.count++;
        sc.hit_pixel[k] = static_cast<uint16_t>(pixel);
        auto put = [k](PaddedFloats& x, PaddedFloats& y, PaddedFloats& z, const Imath::V3d& v) {
            x.data()[k] = static_cast<float>(v.x);
            y.data()[k] = static_cast<float>(v.y);
            z.data()[k] = static_cast<float>(v.z);
        };
        put(b.px, b.py, b.pz, h.position);
        // Shadow rays start pushed off the surface, on the front side (the
        // only side lights reach): place().
        put(b.ox, b.oy, b.oz, h.position + h.geometric_normal * h.shadow_offset);
        put(b.gx, b.gy, b.gz, h.geometric_normal);
        put(b.nx, b.ny, b.nz, h.shading_normal);
        put(b.vx, b.vy, b.vz, h.to_eye);
        b.kd_r.data()[k] = m.diffuse[0];
        b.kd_g.data()[k] = m.diffuse[1];
        b.kd_b.data()[k] = m.diffuse[2];
        b.ks_r.data()[k] = m.specular[0];
        b.ks_g.data()[k] = m.specular[1];
        b.ks_b.data()[k] = m.specular[2];
        b.glossiness.data()[k] = m.glossiness;
        b.lit.data()[k] = 1;
    }

    // Shades light l at the pass's lit hits, traces their shadow rays in
    // full packets, and adds what each unshadowed hit receives. Returns the
    // shadow rays traced.
    uint64_t light_hits(Scratch& sc, size_t l, RayLog::Tile* log) const {
        ShadowStream& st = sc.shadow;
        st.count = 0;
        if (lights_[l].color == Imath::V3d(0, 0, 0)) return 0;  // a light switched off brightens nothing
        shade_light(sc.hits, light_samples_[l], st);
        TileSums& acc = sc.sums;
        const uint32_t scene = scene_.shadow_scene(l);
        const Imath::V3d& color = lights_[l].color;
        // Occlusion queries write only tfar, so the packet's other fields
        // stay as Scratch set them.
        RayPacket& rays = sc.shadow_packet;
        for (size_t j0 = 0; j0 < st.count; j0 += kPacketWidth) {
            const size_t n = std::min<size_t>(kPacketWidth, st.count - j0);
            // The stream's arrays hold the packet's lanes side by side; a
            // last, partial packet repeats its first ray in the idle lanes.
            auto copy = [&](float* to, const PaddedFloats& from) {
                std::memcpy(to, from.data() + j0, n * sizeof(float));
                std::fill(to + n, to + kPacketWidth, from.data()[j0]);
            };
            copy(rays.org_x, st.ox);
            copy(rays.org_y, st.oy);
            copy(rays.org_z, st.oz);
            copy(rays.dir_x, st.dx);
            copy(rays.dir_y, st.dy);
            copy(rays.dir_z, st.dz);
            copy(rays.tfar, st.tfar);
            for (size_t k = 0; k < static_cast<size_t>(kPacketWidth); ++k) sc.shadow_valid[k] = k < n ? -1 : 0;
            if (log) log->shadow.push_back({rays, sc.shadow_valid, scene});
            scene_.device().occluded(sc.shadow_valid, scene, rays);
            for (size_t k = 0; k < n; ++k) {
                if (rays.tfar[k] < 0) continue;  // occluded: tfar is -inf
                const size_t j = j0 + k;
                const size_t i = sc.hit_pixel[st.hit[j]];
                const Imath::V3d c(color.x * st.r.data()[j], color.y * st.g.data()[j], color.z * st.b.data()[j]);
                add3(acc.rgb, i, c);
                if (settings_.aovs.lights) add3(acc.light, i * acc.lights + l, c);
            }
        }
        return st.count;
    }

    // The unit vector along v: one division, not three.
    static Imath::V3d unit(const Imath::V3d& v) { return v * (1.0 / v.length()); }

    // What every hit needs: which triangle, where on it, and which side of
    // it the camera sees. The rest (hit point, shading normal, depth) only
    // where it is used.
    void find_hit(const RayPacket& rays, int lane, Hit& h) const {
        h.instance = &scene_.instances()[rays.inst[lane]];
        h.mesh = &scene_.meshes()[h.instance->mesh];
        h.triangle = rays.prim[lane];
        h.u = rays.u[lane];
        h.v = rays.v[lane];
        // The side is decided before the normal is made unit length, so the
        // branches on it need not wait for a square root and a division.
        const Imath::V3d n = Imath::V3d(h.mesh->triangle_normal[h.triangle]) * h.instance->normal_to_world;
        h.front = n.x * rays.dir_x[lane] + n.y * rays.dir_y[lane] + n.z * rays.dir_z[lane] < 0;
        h.geometric_normal = unit(n);
    }

    void shade_normal(Hit& h) const {
        const Imath::V3f* cn = &h.mesh->corner_normal[3 * static_cast<size_t>(h.triangle)];
        const double w = 1 - h.u - h.v;
        const Imath::V3d ns = Imath::V3d(cn[0]) * w + Imath::V3d(cn[1]) * h.u + Imath::V3d(cn[2]) * h.v;
        h.shading_normal = ns.length2() > 0 ? unit(ns * h.instance->normal_to_world) : h.geometric_normal;
    }

    // The hit point and where its shadow rays start.
    void place(Hit& h) const {
        // The hit point from the triangle's corners and the hit's barycentric
        // coordinates, not as the camera's origin plus t times the ray's
        // direction: Embree's t is a float, so that point's error grows with
        // the distance from the camera (6e-5 cm at 6 m) and, seen from far
        // enough, passes the shadow ray's offset and lets surfaces shadow
        // themselves (acne). From the corners the error is a few ulps of the
        // triangle's own coordinates, wherever the camera is.
        const uint32_t* idx = &h.mesh->indices[3 * static_cast<size_t>(h.triangle)];
        const float* pos = h.mesh->positions.data();
        auto corner = [&](int k) {
            const float* c = pos + 3 * static_cast<size_t>(idx[k]);
            return Imath::V3d(c[0], c[1], c[2]);
        };
        const Imath::V3d c[3] = {corner(0), corner(1), corner(2)};
        h.local_position = c[0] * (1 - h.u - h.v) + c[1] * h.u + c[2] * h.v;
        h.position = h.instance->to_world(h.local_position);
        // Where shadow rays start: pushed off the surface along the geometric
        // normal by a bound on how far Embree, in float, may find the ray's
        // own triangle in front of it (render/ray_offset.h): no acne, and no
        // thin wall skipped. It grows neither with the distance to the
        // light, so a distant "sun" shadows as well as a near lamp, nor with
        // the camera's.
        h.shadow_offset = shadow_ray_offset(shadow_ray_offset_input<double>(
            c[0], c[1], c[2], h.local_position, h.position, h.instance->stretch, h.instance->inverse_stretch));
    }

    // Camera-space depth along the view axis. Embree's t is a float quotient
    // whose numerator is a product of three coordinates: for large triangles
    // far out (1e14 cm across, seen from 3e14 cm) it overflows and a real
    // hit comes back at t = +inf. The depth is then measured to the hit
    // point instead.
    double depth(Hit& h, const RayPacket& rays, int lane) const {
        const double t = rays.tfar[lane];
        const Imath::V3d dir(rays.dir_x[lane], rays.dir_y[lane], rays.dir_z[lane]);
        if (std::isfinite(t)) return t * dir.dot(forward_);
        place(h);
        return (h.position - camera_.origin()).dot(forward_);
    }

    Imath::V3d node_color(const Hit& h) const {
        const uint32_t* idx = &h.mesh->indices[3 * static_cast<size_t>(h.triangle)];
        return Imath::V3d(h.mesh->node_color[idx[0]]) * (1 - h.u - h.v) + Imath::V3d(h.mesh->node_color[idx[1]]) * h.u +
               Imath::V3d(h.mesh->node_color[idx[2]]) * h.v;
    }

    const EmbreeScene& scene_;
    const std::vector<RenderLight>& lights_;
    const RenderCamera& camera_;
    const RenderSettings& settings_;
    const CameraBasis basis_;
    SampleSetup samples_;
    std::vector<LightSample> light_samples_;
    Imath::V3d forward_, ambient_sum_;
};

// Copies a tile's sums into the film, divided by the sample count.
void store(Film& film, const TileSums& acc, int spp) {
    const double inv = 1.0 / spp;
    const size_t lights = film.light_names.size();
    const AovSelection& a = film.aovs;
    for (int y = 0; y < acc.h; ++y)
        for (int x = 0; x < acc.w; ++x) {
            const size_t i = static_cast<size_t>(y) * acc.w + x;
            const size_t p = static_cast<size_t>(acc.y0 + y) * film.width + acc.x0 + x;
            for (int c = 0; c < 3; ++c) film.rgba[4 * p + c] = static_cast<float>(acc.rgb[3 * i + c] * inv);
            film.rgba[4 * p + 3] = static_cast<float>(acc.coverage[i] * inv);
            if (a.z) film.z[p] = acc.z[i];
            if (a.ids) {
                film.segment_id[p] = acc.segment_id[i];
                film.figure_id[p] = acc.figure_id[i];
            }
            auto copy3 = [&](bool on, std::vector<float>& out, const std::vector<double>& in) {
                if (!on) return;
                for (int c = 0; c < 3; ++c) out[3 * p + c] = static_cast<float>(in[3 * i + c] * inv);
            };
            copy3(a.normal, film.normal, acc.normal);
            copy3(a.albedo, film.albedo, acc.albedo);
            copy3(a.ambient, film.ambient, acc.ambient);
            copy3(a.unlit, film.unlit, acc.unlit);
            if (a.lights)
                for (size_t l = 0; l < lights; ++l)
                    for (int c = 0; c < 3; ++c)
                        film.lights[3 * (p * lights + l) + c] = static_cast<float>(acc.light[3 * (i * lights + l) + c] * inv);
        }
}

}  // namespace

void check_render_extent(const EmbreeScene& scene, const std::vector<RenderLight>& lights, const RenderCamera& camera) {
    auto outside = [](const Imath::V3d& p) {
        return !(std::abs(p.x) <= kMaxCoordinate && std::abs(p.y) <= kMaxCoordinate && std::abs(p.z) <= kMaxCoordinate);
    };
    auto where = [](const Imath::V3d& p) { return fmt::format("({:g}, {:g}, {:g}) cm", p.x, p.y, p.z); };
    const Imath::Box3d bounds = scene.world_bounds();
    if (!bounds.isEmpty() && (outside(bounds.min) || outside(bounds.max)))
        throw input_error(
            fmt::format("the scene's geometry reaches from {} to {}, beyond the +-{:g} cm that can be ray-traced",
                        where(bounds.min), where(bounds.max), kMaxCoordinate));
    for (const RenderLight& l : lights)
        if (outside(l.position))
            throw input_error(fmt::format("light '{}' is at {}, beyond the +-{:g} cm that can be ray-traced", l.name,
                                          where(l.position), kMaxCoordinate));
    if (outside(camera.origin()))
        throw input_error(fmt::format("the camera is at {}, beyond the +-{:g} cm that can be ray-traced",
                                      where(camera.origin()), kMaxCoordinate));
}

RenderLight default_light(const RenderCamera& camera) {
    RenderLight l;
    l.name = "default";
    l.position = camera.origin();
    l.color = Imath::V3d(0.8, 0.8, 0.8);
    l.ambient = Imath::V3d(0.5, 0.5, 0.5);
    return l;
}

struct RenderWorkspace::PerThread {
    tbb::enumerable_thread_specific<Scratch> scratch;
};

RenderWorkspace::RenderWorkspace() : per_thread_(std::make_unique<PerThread>()) {}

RenderWorkspace::~RenderWorkspace() = default;

void render_image(const EmbreeScene& scene, const std::vector<RenderLight>& lights, const RenderCamera& camera,
                  const RenderSettings& settings, Film& film, RenderStats* stats) {
    RenderWorkspace workspace;
    render_image(scene, lights, camera, settings, film, workspace, stats);
}

void render_image(const EmbreeScene& scene, const std::vector<RenderLight>& lights, const RenderCamera& camera,
                  const RenderSettings& settings, Film& film, RenderWorkspace& workspace, RenderStats* stats) {
    auto start = std::chrono::steady_clock::now();
    std::vector<std::string> names;
    for (const RenderLight& l : lights) names.push_back(l.name);
    film.reset(camera.width, camera.height, settings.aovs, std::move(names));
    const PixelFilter filter;
    const TileRenderer tiles(scene, lights, camera, settings, filter);
    const int tiles_x = (camera.width + kTile - 1) / kTile, tiles_y = (camera.height + kTile - 1) / kTile;
    if (settings.ray_log) settings.ray_log->tiles.assign(static_cast<size_t>(tiles_x) * tiles_y, {});
    std::atomic<uint64_t> primary{0}, shadow{0};
    tbb::enumerable_thread_specific<Scratch>& scratch = workspace.per_thread_->scratch;
    tbb::parallel_for(
        tbb::blocked_range<int>(0, tiles_x * tiles_y, 1),
        [&](const tbb::blocked_range<int>& range) {
            Scratch& sc = scratch.local();
            uint64_t p = 0, s = 0;
            for (int t = range.begin(); t != range.end(); ++t) {
                if (settings.cancel && settings.cancel->load(std::memory_order_relaxed)) break;
                const int x0 = (t % tiles_x) * kTile, y0 = (t / tiles_x) * kTile;
                sc.sums.reset(x0, y0, std::min(kTile, camera.width - x0), std::min(kTile, camera.height - y0),
                              lights.size(), settings.aovs);
                tiles.render(sc, settings.ray_log ? &settings.ray_log->tiles[t] : nullptr, p, s);
                store(film, sc.sums, settings.spp);
            }
            primary += p;
            shadow += s;
        },
        tbb::simple_partitioner());
    if (stats) {
        stats->primary_rays = primary;
        stats->shadow_rays = shadow;
        stats->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    }
}

Film render_image(const EmbreeScene& scene, const std::vector<RenderLight>& lights, const RenderCamera& camera,
                  const RenderSettings& settings, RenderStats* stats) {
    Film film;
    render_image(scene, lights, camera, settings, film, stats);
    return film;
}

}  // namespace peabody
