#include "render/renderer.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>

#include <fmt/format.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "render/ray_offset.h"
#include "render/sampling.h"

namespace peabody {

namespace {

constexpr int kTile = 16;  // pixels; a multiple of the 4x2 packet block
constexpr int kBlockW = 4, kBlockH = 2, kLanes = kBlockW * kBlockH;

// What one lane of a primary packet hit, ready for shading.
struct Hit {
    bool valid = false;
    const RenderInstance* instance = nullptr;
    const RenderMesh* mesh = nullptr;
    uint32_t triangle = 0;
    Imath::V3d position, geometric_normal, shading_normal, to_eye;
    Imath::V3d local_position;  // in the instance's (segment's) own frame
    double depth = 0;  // camera-space, along the view axis
    bool front = false;
    double shadow_offset = 0;  // cm along geometric_normal: where shadow rays start (render/ray_offset.h)
};

// Per-pixel sums of one tile, accumulated in double in sample order.
struct TileAccumulator {
    int x0 = 0, y0 = 0, w = 0, h = 0;
    size_t lights = 0;
    std::vector<double> rgb, coverage, normal, albedo, ambient, unlit, light;
    std::vector<double> nearest;  // squared distance of the data sample from the pixel centre
    std::vector<float> z, segment_id, figure_id;

    TileAccumulator(int x, int y, int tw, int th, size_t light_count)
        : x0(x), y0(y), w(tw), h(th), lights(light_count) {
        const size_t n = static_cast<size_t>(tw) * th;
        rgb.assign(3 * n, 0);
        coverage.assign(n, 0);
        normal.assign(3 * n, 0);
        albedo.assign(3 * n, 0);
        ambient.assign(3 * n, 0);
        unlit.assign(3 * n, 0);
        light.assign(3 * n * lights, 0);
        nearest.assign(n, std::numeric_limits<double>::infinity());
        z.assign(n, std::numeric_limits<float>::infinity());
        segment_id.assign(n, 0);
        figure_id.assign(n, 0);
    }
};

void add3(std::vector<double>& v, size_t i, const Imath::V3d& c) {
    v[3 * i] += c.x;
    v[3 * i + 1] += c.y;
    v[3 * i + 2] += c.z;
}

class TileRenderer {
public:
    TileRenderer(const EmbreeScene& scene, const std::vector<RenderLight>& lights, const RenderCamera& camera,
                 const RenderSettings& settings, const PixelFilter& filter)
        : scene_(scene), lights_(lights), camera_(camera), rays_(camera), settings_(settings), filter_(filter) {
        camera_.camera_to_world.multDirMatrix(Imath::V3d(0, 0, -1), forward_);
        forward_.normalize();
        ambient_sum_ = Imath::V3d(0, 0, 0);
        for (const RenderLight& l : lights_) ambient_sum_ += l.ambient;
    }

    void render(TileAccumulator& acc, uint64_t& primary, uint64_t& shadow) const {
        for (int by = 0; by < acc.h; by += kBlockH)
            for (int bx = 0; bx < acc.w; bx += kBlockW)
                for (int s = 0; s < settings_.spp; ++s) trace_block(acc, bx, by, static_cast<uint32_t>(s), primary, shadow);
    }

private:
    void trace_block(TileAccumulator& acc, int bx, int by, uint32_t s, uint64_t& primary, uint64_t& shadow) const {
        alignas(32) int valid[kLanes];
        alignas(32) RTCRayHit8 rh;
        std::array<size_t, kLanes> local{};
        std::array<double, kLanes> offset2{};
        const Imath::V3d org = camera_.origin();
        for (int lane = 0; lane < kLanes; ++lane) {
            const int lx = bx + lane % kBlockW, ly = by + lane / kBlockW;
            valid[lane] = lx < acc.w && ly < acc.h ? -1 : 0;
            rh.ray.org_x[lane] = static_cast<float>(org.x);
            rh.ray.org_y[lane] = static_cast<float>(org.y);
            rh.ray.org_z[lane] = static_cast<float>(org.z);
            rh.ray.tnear[lane] = 0;
            rh.ray.tfar[lane] = std::numeric_limits<float>::infinity();
            rh.ray.time[lane] = 0;
            rh.ray.mask[lane] = 0xffffffffu;
            rh.ray.id[lane] = static_cast<unsigned>(lane);
            rh.ray.flags[lane] = 0;
            rh.hit.geomID[lane] = RTC_INVALID_GEOMETRY_ID;
            rh.hit.instID[0][lane] = RTC_INVALID_GEOMETRY_ID;
            if (!valid[lane]) {
                rh.ray.dir_x[lane] = 0;
                rh.ray.dir_y[lane] = 0;
                rh.ray.dir_z[lane] = -1;
                continue;
            }
            const int px = acc.x0 + lx, py = acc.y0 + ly;
            local[lane] = static_cast<size_t>(ly) * acc.w + lx;
            const uint32_t pattern = pixel_pattern(settings_.frame, static_cast<uint32_t>(px), static_cast<uint32_t>(py));
            const Imath::V2d off = filter_.offset(cmj_sample(s, static_cast<uint32_t>(settings_.spp), pattern));
            offset2[lane] = off.length2();
            const Imath::V3d d = rays_.direction(px + 0.5 + off.x, py + 0.5 + off.y);
            rh.ray.dir_x[lane] = static_cast<float>(d.x);
            rh.ray.dir_y[lane] = static_cast<float>(d.y);
            rh.ray.dir_z[lane] = static_cast<float>(d.z);
            ++primary;
        }
        RTCIntersectContext ctx;
        rtcInitIntersectContext(&ctx);
        ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
        rtcIntersect8(valid, scene_.scene(), &ctx, &rh);

        std::array<Hit, kLanes> hits;
        for (int lane = 0; lane < kLanes; ++lane) {
            if (!valid[lane] || rh.hit.instID[0][lane] == RTC_INVALID_GEOMETRY_ID) continue;
            hits[lane] = make_hit(rh, lane);
            const Hit& h = hits[lane];
            const size_t i = local[lane];
            acc.coverage[i] += 1;
            if (offset2[lane] < acc.nearest[i]) {
                acc.nearest[i] = offset2[lane];
                acc.z[i] = static_cast<float>(h.depth);
                acc.segment_id[i] = static_cast<float>(h.instance->segment_id);
                acc.figure_id[i] = static_cast<float>(h.instance->figure + 1);
            }
            add3(acc.normal, i, h.shading_normal);
        }
        // Lanes missing everything still count for the data AOVs' nearest sample.
        for (int lane = 0; lane < kLanes; ++lane)
            if (valid[lane] && !hits[lane].valid && offset2[lane] < acc.nearest[local[lane]]) {
                acc.nearest[local[lane]] = offset2[lane];
                acc.z[local[lane]] = std::numeric_limits<float>::infinity();
                acc.segment_id[local[lane]] = 0;
                acc.figure_id[local[lane]] = 0;
            }

        // Unlit and ambient terms, and which lanes need which shadow rays.
        std::array<const Material*, kLanes> material{};
        static const Material kDefaultMaterial = material_of(Attribute{});
        for (int lane = 0; lane < kLanes; ++lane) {
            const Hit& h = hits[lane];
            if (!h.valid) continue;
            const size_t i = local[lane];
            if (h.mesh->node_colored()) {
                const Imath::V3d c = node_color(h, rh, lane);
                // Their own layer, not the ambient one: scaling the lights'
                // ambient colours then scales the ambient layer exactly.
                add3(acc.rgb, i, c);
                add3(acc.unlit, i, c);
                add3(acc.albedo, i, c);
                continue;
            }
            const uint32_t attr = h.mesh->triangle_attribute[h.triangle];
            // A face whose attribute index the segment lacks is drawn with the
            // default material (resolve warns about the mismatch).
            material[lane] = attr < h.instance->materials.size() ? &h.instance->materials[attr] : &kDefaultMaterial;
            const Imath::V3d amb = mul(material[lane]->ambient, ambient_sum_);
            add3(acc.rgb, i, amb);
            add3(acc.ambient, i, amb);
            add3(acc.albedo, i, material[lane]->diffuse);
        }

        for (size_t l = 0; l < lights_.size(); ++l) {
            const RenderLight& light = lights_[l];
            alignas(32) int shadow_valid[kLanes];
            alignas(32) RTCRay8 ray;
            std::array<Imath::V3d, kLanes> to_light;
            std::array<double, kLanes> distance{};
            bool any = false;
            for (int lane = 0; lane < kLanes; ++lane) {
                shadow_valid[lane] = 0;
                ray.org_x[lane] = ray.org_y[lane] = ray.org_z[lane] = 0;
                ray.dir_x[lane] = ray.dir_y[lane] = 0;
                ray.dir_z[lane] = 1;
                ray.tnear[lane] = 0;
                ray.tfar[lane] = 0;
                ray.time[lane] = 0;
                ray.mask[lane] = 0xffffffffu;
                ray.id[lane] = static_cast<unsigned>(lane);
                ray.flags[lane] = 0;
                const Hit& h = hits[lane];
                if (!material[lane] || !h.front) continue;
                const Imath::V3d v = light.position - h.position;
                const double dist = v.length();
                if (dist <= 0) continue;
                const Imath::V3d dir = v / dist;
                // The light must be on the front side of the face itself.
                if (h.geometric_normal.dot(dir) <= 0) continue;
                // Shadow ray origin: the hit point pushed off the surface along
                // the geometric normal, on the light's side, by a bound on
                // how far Embree, in float, may find the ray's own triangle in
                // front of it (make_hit, render/ray_offset.h): no acne, and no
                // thin wall skipped. It grows neither with the distance to the
                // light, so a distant "sun" shadows as well as a near lamp,
                // nor with the camera's. The ray stops just short of the
                // light; the light's own segment is not in its shadow scene.
                const double eps = h.shadow_offset;
                const Imath::V3d o = h.position + h.geometric_normal * eps;
                const Imath::V3d ov = light.position - o;
                const double od = ov.length();
                to_light[lane] = dir;
                distance[lane] = dist;
                ray.org_x[lane] = static_cast<float>(o.x);
                ray.org_y[lane] = static_cast<float>(o.y);
                ray.org_z[lane] = static_cast<float>(o.z);
                ray.dir_x[lane] = static_cast<float>(ov.x / od);
                ray.dir_y[lane] = static_cast<float>(ov.y / od);
                ray.dir_z[lane] = static_cast<float>(ov.z / od);
                ray.tfar[lane] = static_cast<float>(od * (1 - 1e-6));
                shadow_valid[lane] = -1;
                any = true;
                ++shadow;
            }
            if (!any) continue;
            RTCIntersectContext sctx;
            rtcInitIntersectContext(&sctx);
            rtcOccluded8(shadow_valid, scene_.shadow_scene(l), &sctx, &ray);
            for (int lane = 0; lane < kLanes; ++lane) {
                if (!shadow_valid[lane] || ray.tfar[lane] < 0) continue;  // occluded: tfar is -inf
                const Hit& h = hits[lane];
                const Imath::V3d c = phong_direct(*material[lane], h.shading_normal, to_light[lane], h.to_eye, light.color) *
                                     falloff_scale(settings_.falloff, distance[lane]);
                add3(acc.rgb, local[lane], c);
                add3(acc.light, local[lane] * acc.lights + l, c);
            }
        }
    }

    Hit make_hit(const RTCRayHit8& rh, int lane) const {
        Hit h;
        h.valid = true;
        h.instance = &scene_.instances()[rh.hit.instID[0][lane]];
        h.mesh = &scene_.meshes()[h.instance->mesh];
        h.triangle = rh.hit.primID[lane];
        const Imath::V3d dir(rh.ray.dir_x[lane], rh.ray.dir_y[lane], rh.ray.dir_z[lane]);
        const double t = rh.ray.tfar[lane];
        const double u = rh.hit.u[lane], v = rh.hit.v[lane];
        // The hit point from the triangle's corners and the hit's barycentric
        // coordinates, not as the camera's origin plus t times the ray's
        // direction: Embree's t is a float, so that point's error grows with
        // the distance from the camera (6e-5 cm at 6 m) and, seen from far
        // enough, passes the shadow ray's offset and lets surfaces shadow
        // themselves (acne). From the corners, in double, it lies on the
        // triangle's plane but for double's rounding, wherever the camera
        // is: the float barycentrics only move it along the triangle.
        const uint32_t* idx = &h.mesh->indices[3 * static_cast<size_t>(h.triangle)];
        const float* pos = h.mesh->positions.data();
        auto corner = [&](int k) {
            const float* c = pos + 3 * static_cast<size_t>(idx[k]);
            return Imath::V3d(c[0], c[1], c[2]);
        };
        const Imath::V3d c[3] = {corner(0), corner(1), corner(2)};
        h.local_position = c[0] * (1 - u - v) + c[1] * u + c[2] * v;
        h.position = h.local_position * h.instance->object_to_world;
        // Embree's t is a float quotient whose numerator is a product of
        // three coordinates: for large triangles far out (1e14 cm across,
        // seen from 3e14 cm) it overflows and a real hit comes back at
        // t = +inf. The depth is then measured to the hit point instead.
        h.depth = std::isfinite(t) ? t * dir.dot(forward_) : (h.position - camera_.origin()).dot(forward_);
        h.to_eye = -dir.normalized();
        const Imath::M33d& nm = h.instance->normal_to_world;
        h.geometric_normal = (Imath::V3d(h.mesh->triangle_normal[h.triangle]) * nm).normalized();
        h.front = h.geometric_normal.dot(h.to_eye) > 0;
        h.shadow_offset = shadow_ray_offset(shadow_ray_offset_input<double>(
            c[0], c[1], c[2], h.local_position, h.position, h.instance->object_to_world, nm));
        const Imath::V3f* cn = &h.mesh->corner_normal[3 * static_cast<size_t>(h.triangle)];
        const Imath::V3d ns = Imath::V3d(cn[0]) * (1 - u - v) + Imath::V3d(cn[1]) * u + Imath::V3d(cn[2]) * v;
        h.shading_normal = ns.length() > 0 ? (ns * nm).normalized() : h.geometric_normal;
        return h;
    }

    Imath::V3d node_color(const Hit& h, const RTCRayHit8& rh, int lane) const {
        const double u = rh.hit.u[lane], v = rh.hit.v[lane];
        const uint32_t* idx = &h.mesh->indices[3 * static_cast<size_t>(h.triangle)];
        return Imath::V3d(h.mesh->node_color[idx[0]]) * (1 - u - v) + Imath::V3d(h.mesh->node_color[idx[1]]) * u +
               Imath::V3d(h.mesh->node_color[idx[2]]) * v;
    }

    const EmbreeScene& scene_;
    const std::vector<RenderLight>& lights_;
    const RenderCamera& camera_;
    const CameraRays rays_;
    const RenderSettings& settings_;
    const PixelFilter& filter_;
    Imath::V3d forward_, ambient_sum_;
};

void store(Film& film, const TileAccumulator& acc, int spp) {
    const double inv = 1.0 / spp;
    const size_t lights = film.light_names.size();
    for (int y = 0; y < acc.h; ++y)
        for (int x = 0; x < acc.w; ++x) {
            const size_t i = static_cast<size_t>(y) * acc.w + x;
            const size_t p = static_cast<size_t>(acc.y0 + y) * film.width + acc.x0 + x;
            for (int c = 0; c < 3; ++c) film.rgba[4 * p + c] = static_cast<float>(acc.rgb[3 * i + c] * inv);
            film.rgba[4 * p + 3] = static_cast<float>(acc.coverage[i] * inv);
            if (film.aovs.z) film.z[p] = acc.z[i];
            if (film.aovs.ids) {
                film.segment_id[p] = acc.segment_id[i];
                film.figure_id[p] = acc.figure_id[i];
            }
            for (int c = 0; c < 3; ++c) {
                if (film.aovs.normal) film.normal[3 * p + c] = static_cast<float>(acc.normal[3 * i + c] * inv);
                if (film.aovs.albedo) film.albedo[3 * p + c] = static_cast<float>(acc.albedo[3 * i + c] * inv);
                if (film.aovs.ambient) film.ambient[3 * p + c] = static_cast<float>(acc.ambient[3 * i + c] * inv);
                if (film.aovs.unlit) film.unlit[3 * p + c] = static_cast<float>(acc.unlit[3 * i + c] * inv);
                if (film.aovs.lights)
                    for (size_t l = 0; l < lights; ++l)
                        film.lights[3 * (p * lights + l) + c] = static_cast<float>(acc.light[3 * (i * lights + l) + c] * inv);
            }
        }
}

}  // namespace

std::string check_render_extent(const EmbreeScene& scene, const std::vector<RenderLight>& lights,
                                const RenderCamera& camera) {
    auto outside = [](const Imath::V3d& p) {
        return !(std::abs(p.x) <= kMaxCoordinate && std::abs(p.y) <= kMaxCoordinate && std::abs(p.z) <= kMaxCoordinate);
    };
    auto where = [](const Imath::V3d& p) { return fmt::format("({:g}, {:g}, {:g}) cm", p.x, p.y, p.z); };
    const Imath::Box3d bounds = scene.world_bounds();
    if (!bounds.isEmpty() && (outside(bounds.min) || outside(bounds.max)))
        return fmt::format("the scene's geometry reaches from {} to {}, beyond the +-{:g} cm that can be ray-traced",
                           where(bounds.min), where(bounds.max), kMaxCoordinate);
    for (const RenderLight& l : lights)
        if (outside(l.position))
            return fmt::format("light '{}' is at {}, beyond the +-{:g} cm that can be ray-traced", l.name, where(l.position),
                               kMaxCoordinate);
    if (outside(camera.origin()))
        return fmt::format("the camera is at {}, beyond the +-{:g} cm that can be ray-traced", where(camera.origin()),
                           kMaxCoordinate);
    return {};
}

RenderLight default_light(const RenderCamera& camera) {
    RenderLight l;
    l.name = "default";
    l.position = camera.origin();
    l.color = Imath::V3d(0.8, 0.8, 0.8);
    l.ambient = Imath::V3d(0.5, 0.5, 0.5);
    return l;
}

Film render_image(const EmbreeScene& scene, const std::vector<RenderLight>& lights, const RenderCamera& camera,
                  const RenderSettings& settings, RenderStats* stats) {
    auto start = std::chrono::steady_clock::now();
    std::vector<std::string> names;
    for (const RenderLight& l : lights) names.push_back(l.name);
    Film film(camera.width, camera.height, settings.aovs, names);
    const PixelFilter filter;
    const TileRenderer tiles(scene, lights, camera, settings, filter);
    const int tiles_x = (camera.width + kTile - 1) / kTile, tiles_y = (camera.height + kTile - 1) / kTile;
    std::atomic<uint64_t> primary{0}, shadow{0};
    tbb::parallel_for(
        tbb::blocked_range<int>(0, tiles_x * tiles_y, 1),
        [&](const tbb::blocked_range<int>& range) {
            uint64_t p = 0, s = 0;
            for (int t = range.begin(); t != range.end(); ++t) {
                if (settings.cancel && settings.cancel->load(std::memory_order_relaxed)) break;
                const int x0 = (t % tiles_x) * kTile, y0 = (t / tiles_x) * kTile;
                TileAccumulator acc(x0, y0, std::min(kTile, camera.width - x0), std::min(kTile, camera.height - y0),
                                    lights.size());
                tiles.render(acc, p, s);
                store(film, acc, settings.spp);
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
    return film;
}

}  // namespace peabody
