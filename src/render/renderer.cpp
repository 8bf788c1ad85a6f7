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
#include "render/hit_kernels.h"
#include "render/render_kernels.h"
#include "render/sampling.h"
#include "render/tile_sums.h"

namespace peabody {

namespace {

// What a node-coloured lane's primary ray hit, in double: such hits take
// no light, are rare, and are worked out lane by lane (the others go
// through hit_kernels.h).
struct Hit {
    const RenderInstance* instance = nullptr;
    const RenderMesh* mesh = nullptr;
    uint32_t triangle = 0;
    double u = 0, v = 0;
    Imath::V3d geometric_normal;  // unit, world space
    Imath::V3d shading_normal;    // shade_normal()
    Imath::V3d position;          // place()
};

// One thread's working memory, reused from tile to tile.
struct Scratch {
    TileSums sums;
    std::array<PixelBlock, kBlocksPerTile> blocks;
    RayPacket packet{};       // primary rays
    RayPacket shadow_packet;  // shadow rays: what is the same for every one set once
    alignas(64) float offset2[kPacketWidth];
    alignas(64) uint32_t material[kPacketWidth] = {};  // each lane's entry of EmbreeScene::materials()
    HitBatch hits;             // the lit hits of one sample pass over the tile, by TileSums entry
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
        hits.count = kTilePixels;
        shadow.reserve(kTilePixels);
    }
};

// The instance each lane of a packet hit: the lanes of each, in the order
// first met (a packet of 16 neighbouring pixels mostly sees one), and
// whether they all have the same material.
struct LaneGroups {
    std::array<uint32_t, kPacketWidth> instance, lanes, material;
    std::array<bool, kPacketWidth> uniform;
    int count = 0;

    void add(uint32_t inst, int lane, uint32_t m) {
        for (int g = 0; g < count; ++g)
            if (instance[g] == inst) {
                lanes[g] |= 1u << lane;
                uniform[g] = uniform[g] && material[g] == m;
                return;
            }
        instance[count] = inst;
        lanes[count] = 1u << lane;
        material[count] = m;
        uniform[count++] = true;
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
        for (int c = 0; c < 3; ++c) {
            setup_.forward[c] = forward_[c];
            setup_.camera_origin[c] = camera_.origin()[c];
            setup_.ambient_sum[c] = ambient_sum_[c];
        }
        setup_.lights = !lights_.empty();
        setup_.aovs = settings.aovs;
        for (const RenderInstance& inst : scene_.instances()) {
            HitInstance h;
            for (int r = 0; r < 3; ++r)
                for (int c = 0; c < 3; ++c) h.normal_to_world[r][c] = inst.normal_to_world[r][c];
            for (int r = 0; r < 4; ++r)
                for (int c = 0; c < 4; ++c) h.object_to_world[r][c] = inst.object_to_world[r][c];
            h.affine = inst.affine;
            h.stretch = inst.stretch;
            h.inverse_stretch = inst.inverse_stretch;
            h.segment_id = static_cast<float>(inst.segment_id);
            h.figure_id = static_cast<float>(inst.figure + 1);
            instances_.push_back(h);
        }
        for (const ShadingMaterial& m : scene_.materials()) {
            materials_.insert(materials_.end(), m.ambient, m.ambient + 3);
            materials_.insert(materials_.end(), m.diffuse, m.diffuse + 3);
            materials_.insert(materials_.end(), m.specular, m.specular + 3);
            materials_.push_back(m.glossiness);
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
            }
            block_patterns(settings_.frame, block);
        }
        // Entries of blocks outside the image stay unlit.
        std::fill_n(sc.hits.lit.data(), kTilePixels, 0.0f);
        for (uint32_t s = 0; s < samples_.spp; ++s) {
            for (int b = 0; b < kBlocksPerTile; ++b) {
                const PixelBlock& block = sc.blocks[b];
                if (block.x0 >= acc.x0 + acc.w || block.y0 >= acc.y0 + acc.h) continue;
                trace_block(sc, block, static_cast<size_t>(b) * kPacketWidth, s, log, primary);
            }
            for (size_t l = 0; l < lights_.size(); ++l) shadow += light_hits(sc, l, log);
        }
    }

private:
    // Traces sample s of one block, whose pixels are the tile's entries
    // [first, first + 16), and adds what needs no light; the lit hits go
    // to sc.hits for the lights.
    void trace_block(Scratch& sc, const PixelBlock& block, size_t first, uint32_t s, RayLog::Tile* log,
                     uint64_t& primary) const {
        RayPacket& rays = sc.packet;
        camera_packet(basis_, samples_, block, s, rays, sc.offset2);
        if (log) log->primary.push_back({rays, block.valid});
        scene_.device().intersect(block.valid, rays);
        TileSums& acc = sc.sums;
        HitBatch& batch = sc.hits;
        std::fill_n(batch.lit.data() + first, kPacketWidth, 0.0f);
        // Which instance and material each lane hit; hit_kernels.h reads
        // the triangles.
        LaneGroups groups;
        uint32_t missed = 0;
        for (int lane = 0; lane < kPacketWidth; ++lane) {
            sc.material[lane] = 0;
            if (!block.valid[lane]) continue;
            ++primary;
            if (rays.inst[lane] == kNoHit) {
                missed |= 1u << lane;
                continue;
            }
            const RenderInstance& inst = scene_.instances()[rays.inst[lane]];
            const RenderMesh& mesh = scene_.meshes()[inst.mesh];
            if (mesh.node_colored()) {
                add_node_colored_hit(sc, rays, lane, first + static_cast<size_t>(lane));
                continue;
            }
            // The kernel reads these next: asked for now, their cache misses
            // overlap this loop's.
            const size_t t = rays.prim[lane];
            __builtin_prefetch(&mesh.triangle_normal[t]);
            __builtin_prefetch(&mesh.corner_normal[3 * t]);
            __builtin_prefetch(&mesh.indices[3 * t]);
            sc.material[lane] = inst.material(mesh.triangle_attribute[t]);
            groups.add(rays.inst[lane], lane, sc.material[lane]);
        }
        for (int g = 0; g < groups.count; ++g) {
            const RenderMesh& mesh = scene_.meshes()[scene_.instances()[groups.instance[g]].mesh];
            static_assert(sizeof(Imath::V3f) == 3 * sizeof(float));
            const HitMesh m{reinterpret_cast<const float*>(mesh.triangle_normal.data()),
                            reinterpret_cast<const float*>(mesh.corner_normal.data()), mesh.indices.data(),
                            mesh.positions.data(), mesh.triangle_count()};
            add_instance_hits(rays, sc.offset2, m, materials_.data(), sc.material, groups.uniform[g],
                              instances_[groups.instance[g]], setup_, groups.lanes[g], first, acc, batch);
        }
        if (missed && (settings_.aovs.z || settings_.aovs.ids)) add_misses(sc.offset2, missed, first, acc);
    }

    // A hit on a node-coloured mesh: its interpolated colour, no light.
    void add_node_colored_hit(Scratch& sc, const RayPacket& rays, int lane, size_t i) const {
        TileSums& acc = sc.sums;
        Hit h;
        find_hit(rays, lane, h);
        if (settings_.aovs.z || settings_.aovs.ids) {
            if (!(sc.offset2[lane] >= acc.nearest[i])) {
                acc.nearest[i] = sc.offset2[lane];
                acc.z[i] = static_cast<float>(depth(h, rays, lane));
                acc.segment_id[i] = static_cast<float>(h.instance->segment_id);
                acc.figure_id[i] = static_cast<float>(h.instance->figure + 1);
            }
        }
        acc.coverage[i] += 1;
        auto add3 = [i](std::vector<double>& layer, const Imath::V3d& c) {
            for (size_t k = 0; k < 3; ++k) layer[k * kTilePixels + i] += c[static_cast<int>(k)];
        };
        if (settings_.aovs.normal) {
            shade_normal(h);
            add3(acc.normal, h.shading_normal);
        }
        const Imath::V3d c = node_color(h);
        // Their own layer, not the ambient one: scaling the lights'
        // ambient colours then scales the ambient layer exactly.
        add3(acc.rgb, c);
        if (settings_.aovs.unlit) add3(acc.unlit, c);
        if (settings_.aovs.albedo) add3(acc.albedo, c);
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
        double* layer = settings_.aovs.lights ? acc.light.data() + 3 * l * kTilePixels : nullptr;
        // Occlusion queries write only tfar, so the packet's other fields
        // stay as Scratch set them.
        RayPacket& rays = sc.shadow_packet;
        for (size_t j0 = 0; j0 < st.count; j0 += kPacketWidth) {
            const size_t n = std::min<size_t>(kPacketWidth, st.count - j0);
            // The stream's arrays hold the packet's lanes side by side, with
            // room for a whole packet past the last; a last, partial packet
            // repeats its first ray in the idle lanes.
            auto copy = [&](float* to, const PaddedFloats& from) {
                std::memcpy(to, from.data() + j0, kPacketWidth * sizeof(float));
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
            // Occluded rays come back with tfar = -inf.
            for (size_t k = 0; k < n; ++k) st.visible.data()[st.hit[j0 + k]] = rays.tfar[k] < 0 ? 0.0f : 1.0f;
        }
        const double c[3] = {color.x, color.y, color.z};
        add_light(st, c, kTilePixels, kTilePixels, acc.rgb.data(), layer);
        return st.count;
    }

    // The unit vector along v: one division, not three.
    static Imath::V3d unit(const Imath::V3d& v) { return v * (1.0 / v.length()); }

    // Which triangle, where on it, and its unit normal in the world.
    void find_hit(const RayPacket& rays, int lane, Hit& h) const {
        h.instance = &scene_.instances()[rays.inst[lane]];
        h.mesh = &scene_.meshes()[h.instance->mesh];
        h.triangle = rays.prim[lane];
        h.u = rays.u[lane];
        h.v = rays.v[lane];
        const Imath::V3d n = Imath::V3d(h.mesh->triangle_normal[h.triangle]) * h.instance->normal_to_world;
        h.geometric_normal = unit(n);
    }

    void shade_normal(Hit& h) const {
        const Imath::V3f* cn = &h.mesh->corner_normal[3 * static_cast<size_t>(h.triangle)];
        const double w = 1 - h.u - h.v;
        const Imath::V3d ns = Imath::V3d(cn[0]) * w + Imath::V3d(cn[1]) * h.u + Imath::V3d(cn[2]) * h.v;
        h.shading_normal = ns.length2() > 0 ? unit(ns * h.instance->normal_to_world) : h.geometric_normal;
    }

    // The hit point from the triangle's corners and the hit's barycentric
    // coordinates, not as the camera's origin plus t times the ray's
    // direction: Embree's t is a float, so that point's error grows with
    // the distance from the camera (6e-5 cm at 6 m) and, seen from far
    // enough, passes the shadow ray's offset and lets surfaces shadow
    // themselves (acne). From the corners the error is a few ulps of the
    // triangle's own coordinates, wherever the camera is. (hit_kernels.cpp
    // does the same, and pushes shadow rays off by render/ray_offset.h.)
    void place(Hit& h) const {
        const uint32_t* idx = &h.mesh->indices[3 * static_cast<size_t>(h.triangle)];
        const float* pos = h.mesh->positions.data();
        auto corner = [&](int k) {
            const float* c = pos + 3 * static_cast<size_t>(idx[k]);
            return Imath::V3d(c[0], c[1], c[2]);
        };
        h.position = h.instance->to_world(corner(0) * (1 - h.u - h.v) + corner(1) * h.u + corner(2) * h.v);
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
    HitSetup setup_;
    std::vector<HitInstance> instances_;  // scene_.instances()' placements, as hit_kernels.h reads them
    std::vector<float> materials_;        // scene_.materials(), kMaterialFloats each
};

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
                store_tile(film, sc.sums, settings.spp);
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
