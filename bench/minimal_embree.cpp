#include "minimal_embree.h"

#include <Imath/ImathMatrix.h>
#include <Imath/ImathVec.h>
#include <embree3/rtcore.h>
#include <fmt/format.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <memory>
#include <stdexcept>
#include <vector>

#include "core/diagnostics.h"
#include "core/loader.h"
#include "core/posing.h"
#include "motion/animation.h"

namespace peabody::bench {

namespace {

using Clock = std::chrono::steady_clock;
using Imath::M33f;
using Imath::V3f;

double seconds_since(Clock::time_point start) { return std::chrono::duration<double>(Clock::now() - start).count(); }

constexpr int kTile = 16;

// A material in float, as shading reads it.
struct Phong {
    V3f ka, kd, ks;
    float glossiness;
};

Phong phong_of(const Material& m) {
    return {V3f(m.ambient), V3f(m.diffuse), V3f(m.specular), static_cast<float>(m.glossiness)};
}

// One distinct psurf: its triangles in Embree's buffers (read back for
// shading), and what shading needs per triangle and per node.
struct Mesh {
    RTCScene blas = nullptr;
    const float* positions = nullptr;   // 3 per node, Embree's vertex buffer
    const uint32_t* indices = nullptr;  // 3 per triangle, Embree's index buffer
    std::vector<uint32_t> attribute;    // per triangle: the face's attribute index
    std::vector<uint8_t> smooth;        // per triangle: the face is [smooth]
    std::vector<V3f> node_normal;       // per node: mean unit normal of its smooth faces
    size_t triangles = 0;
};

struct Instance {
    uint32_t segment = 0;  // its segment id (core/pose.h)
    uint32_t mesh = 0;
    RTCGeometry geometry = nullptr;
    std::vector<Phong> materials;  // by attribute index
    M33f normal_to_world;          // this frame's
};

struct Light {
    V3f position, color;
};

// Newell's normal of face f (not normalized): right-handed, so it points to
// the side from which the corners run counter-clockwise.
Imath::V3d newell_normal(const Psurf& p, size_t f) {
    Imath::V3d n(0, 0, 0);
    const uint32_t begin = p.face_start[f], end = p.face_start[f + 1];
    for (uint32_t k = begin; k < end; ++k) {
        const Imath::V3d& a = p.nodes[p.face_vertices[k]];
        const Imath::V3d& b = p.nodes[p.face_vertices[k + 1 < end ? k + 1 : begin]];
        n += Imath::V3d((a.y - b.y) * (a.z + b.z), (a.z - b.z) * (a.x + b.x), (a.x - b.x) * (a.y + b.y));
    }
    return n;
}

// Fans every face of three or more corners from its first corner (the
// generated psurfs' faces are convex) into Embree's own buffers, and builds
// the mesh's bottom-level scene.
Mesh build_mesh(RTCDevice device, const Psurf& p) {
    Mesh m;
    for (size_t f = 0; f < p.face_count(); ++f)
        if (!p.face_degenerate(f)) m.triangles += p.face_size(f) - 2;
    m.blas = rtcNewScene(device);
    if (m.triangles == 0) {
        rtcCommitScene(m.blas);
        return m;
    }
    RTCGeometry geometry = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
    auto* positions = static_cast<float*>(rtcSetNewGeometryBuffer(
        geometry, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), p.nodes.size()));
    auto* indices = static_cast<uint32_t*>(rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                                   3 * sizeof(uint32_t), m.triangles));
    for (size_t i = 0; i < p.nodes.size(); ++i)
        for (int c = 0; c < 3; ++c) positions[3 * i + c] = static_cast<float>(p.nodes[i][c]);
    std::vector<Imath::V3d> normal_sum(p.nodes.size(), Imath::V3d(0, 0, 0));
    m.attribute.reserve(m.triangles);
    m.smooth.reserve(m.triangles);
    size_t t = 0;
    for (size_t f = 0; f < p.face_count(); ++f) {
        if (p.face_degenerate(f)) continue;
        const uint32_t begin = p.face_start[f], end = p.face_start[f + 1];
        if (p.face_smooth[f]) {
            const Imath::V3d n = newell_normal(p, f);
            if (n.length() > 0)
                for (uint32_t k = begin; k < end; ++k) normal_sum[p.face_vertices[k]] += n.normalized();
        }
        for (uint32_t k = begin + 1; k + 1 < end; ++k, ++t) {
            indices[3 * t] = p.face_vertices[begin];
            indices[3 * t + 1] = p.face_vertices[k];
            indices[3 * t + 2] = p.face_vertices[k + 1];
            m.attribute.push_back(p.face_attribute[f]);
            m.smooth.push_back(p.face_smooth[f]);
        }
    }
    m.node_normal.resize(p.nodes.size());
    for (size_t i = 0; i < p.nodes.size(); ++i)
        m.node_normal[i] = normal_sum[i].length() > 0 ? V3f(normal_sum[i].normalized()) : V3f(0, 0, 0);
    rtcCommitGeometry(geometry);
    rtcAttachGeometry(m.blas, geometry);
    rtcReleaseGeometry(geometry);  // the scene holds it, and so its buffers
    rtcCommitScene(m.blas);
    m.positions = positions;
    m.indices = indices;
    return m;
}

// Everything the run keeps: peabody's scene and animation (for the poses),
// and the Embree scene.
struct Minimal {
    SourceManager sources;
    Scene scene;
    std::unique_ptr<Animation> animation;
    SceneState state;  // this frame's, filled again for each
    Pose pose;
    RTCDevice device = nullptr;
    RTCScene top = nullptr;
    std::vector<Mesh> meshes;
    std::vector<Instance> instances;
    std::string embree_error;  // the first error Embree reported

    ~Minimal() {
        for (Instance& i : instances) rtcReleaseGeometry(i.geometry);
        if (top) rtcReleaseScene(top);
        for (Mesh& m : meshes) rtcReleaseScene(m.blas);
        if (device) rtcReleaseDevice(device);
    }
};

// Embree reports errors through this callback, from inside its own calls:
// kept here and thrown after the call by check_embree(), never through Embree.
void on_embree_error(void* user, RTCError code, const char* message) {
    auto* error = static_cast<std::string*>(user);
    if (error->empty()) *error = fmt::format("Embree error {}: {}", static_cast<int>(code), message ? message : "");
}
void check_embree(const std::string& error) {
    if (!error.empty()) throw std::runtime_error(error);
}

// Reads the scene, and builds one bottom-level scene per distinct psurf and
// an instance per segment that has one.
void load(Minimal& r, const MinimalOptions& o) {
    DiagnosticSink sink;
    r.scene = load_scene(o.scene, LoadOptions{}, r.sources, sink);
    if (sink.has_errors()) throw std::runtime_error(format_diagnostics(sink, r.sources) + o.scene + " does not load");
    r.animation = std::make_unique<Animation>(r.scene);
    r.pose = Pose(r.scene);
    r.device = rtcNewDevice(nullptr);
    if (!r.device) throw std::runtime_error("cannot create an Embree device");
    rtcSetDeviceErrorFunction(r.device, on_embree_error, &r.embree_error);
    r.top = rtcNewScene(r.device);
    std::map<const Psurf*, uint32_t> mesh_of;
    for (size_t f = 0; f < r.scene.figures.size(); ++f)
        for (size_t s = 0; s < r.scene.figures[f].segments.size(); ++s) {
            const Segment& seg = r.scene.figures[f].segments[s];
            if (!seg.psurf) continue;
            auto [it, added] = mesh_of.emplace(seg.psurf.get(), static_cast<uint32_t>(r.meshes.size()));
            if (added) r.meshes.push_back(build_mesh(r.device, *seg.psurf));
            if (r.meshes[it->second].triangles == 0) continue;
            Instance inst;
            inst.segment = r.pose.layout.segment_id(f, s);
            inst.mesh = it->second;
            for (const Material& m : seg.materials) inst.materials.push_back(phong_of(m));
            inst.geometry = rtcNewGeometry(r.device, RTC_GEOMETRY_TYPE_INSTANCE);
            rtcSetGeometryInstancedScene(inst.geometry, r.meshes[inst.mesh].blas);
            // The instance's id is its index, so a hit's instID names it.
            rtcAttachGeometryByID(r.top, inst.geometry, static_cast<unsigned>(r.instances.size()));
            r.instances.push_back(std::move(inst));
        }
    check_embree(r.embree_error);
}

// Moves every instance to its segment's pose and re-commits the top level.
void place(Minimal& r, const Pose& pose) {
    for (Instance& inst : r.instances) {
        const Imath::M44d& m = pose.segments[inst.segment];
        // A row-vector matrix stored row by row is the column-major layout of
        // the column-vector matrix Embree takes.
        float xfm[16];
        for (int i = 0; i < 4; ++i)
            for (int j = 0; j < 4; ++j) xfm[4 * i + j] = static_cast<float>(m[i][j]);
        rtcSetGeometryTransform(inst.geometry, 0, RTC_FORMAT_FLOAT4X4_COLUMN_MAJOR, xfm);
        rtcCommitGeometry(inst.geometry);
        const Imath::M33d linear(m[0][0], m[0][1], m[0][2], m[1][0], m[1][1], m[1][2], m[2][0], m[2][1], m[2][2]);
        inst.normal_to_world = M33f(linear.inverse().transposed());  // row vectors: n * M^-T
    }
    rtcCommitScene(r.top);
    check_embree(r.embree_error);
}

// A deterministic hash of (frame, pixel, sample): the jitter of a sample.
uint32_t hash(uint32_t a, uint32_t b, uint32_t c, uint32_t d) {
    uint32_t h = a * 0x9E3779B1u ^ b * 0x85EBCA77u ^ c * 0xC2B2AE3Du ^ d * 0x27D4EB2Fu;
    h ^= h >> 16;
    h *= 0x7FEB352Du;
    h ^= h >> 15;
    h *= 0x846CA68Bu;
    h ^= h >> 16;
    return h;
}
float unit(uint32_t h) { return static_cast<float>(h >> 8) * (1.0f / 16777216.0f); }

uint8_t srgb8(float linear) {
    const float c = std::clamp(linear, 0.0f, 1.0f);
    const float v = c <= 0.0031308f ? 12.92f * c : 1.055f * std::pow(c, 1 / 2.4f) - 0.055f;
    return static_cast<uint8_t>(std::lround(v * 255));
}

struct View {
    V3f origin, right, up, forward;  // forward: the direction through the image centre
    float tan_half = 0, aspect = 0;
};

// The first camera as posed: it looks down its local -z with +y up
// (docs/conventions.md "Camera").
View view_of(const Pose& pose, const MinimalOptions& o) {
    if (pose.cameras.empty()) throw std::runtime_error("the scene has no camera");
    const CameraPose& c = pose.cameras.front();
    const Imath::M44d& m = c.global;
    View v;
    v.origin = V3f(m[3][0], m[3][1], m[3][2]);
    v.right = V3f(m[0][0], m[0][1], m[0][2]);
    v.up = V3f(m[1][0], m[1][1], m[1][2]);
    v.forward = -V3f(m[2][0], m[2][1], m[2][2]);
    v.tan_half = static_cast<float>(std::tan(c.fov / 2));
    v.aspect = static_cast<float>(o.width) / o.height;
    return v;
}

struct FrameCounts {
    std::atomic<uint64_t> primary{0}, hits{0}, shadow{0};
};

// The colour of one primary hit: ambient from every light, and on the front
// of a face the direct term of each light on that side that nothing hides.
V3f shade(const Minimal& r, const RTCRayHit& rh, const V3f& dir, const std::vector<Light>& lights, const V3f& ambient,
          RTCIntersectContext& context, uint64_t& shadow_rays) {
    const Instance& inst = r.instances[rh.hit.instID[0]];
    const Mesh& mesh = r.meshes[inst.mesh];
    const uint32_t prim = rh.hit.primID;
    const uint32_t* tri = mesh.indices + 3 * prim;
    auto position = [&](uint32_t n) {
        return V3f(mesh.positions[3 * n], mesh.positions[3 * n + 1], mesh.positions[3 * n + 2]);
    };
    const V3f p0 = position(tri[0]);
    const V3f ng = ((position(tri[1]) - p0).cross(position(tri[2]) - p0) * inst.normal_to_world).normalized();
    const uint32_t a = mesh.attribute[prim];
    const Phong m = a < inst.materials.size() ? inst.materials[a] : phong_of(Material{});
    V3f colour = m.ka * ambient;
    if (ng.dot(dir) >= 0) return colour;  // a back face: ambient only
    V3f n = ng;
    if (mesh.smooth[prim]) {
        const float u = rh.hit.u, v = rh.hit.v;
        const V3f s =
            mesh.node_normal[tri[0]] * (1 - u - v) + mesh.node_normal[tri[1]] * u + mesh.node_normal[tri[2]] * v;
        if (s.length2() > 0) n = (s * inst.normal_to_world).normalized();
    }
    const V3f p = V3f(rh.ray.org_x, rh.ray.org_y, rh.ray.org_z) + dir * rh.ray.tfar;
    const float scale = std::max({1.0f, std::abs(p.x), std::abs(p.y), std::abs(p.z)});
    const V3f origin = p + ng * (1e-5f * scale);
    const V3f to_eye = -dir;
    for (const Light& l : lights) {
        const V3f to_light = l.position - origin;
        if (ng.dot(to_light) <= 0) continue;  // the light is behind the face
        RTCRay shadow;
        shadow.org_x = origin.x, shadow.org_y = origin.y, shadow.org_z = origin.z;
        shadow.dir_x = to_light.x, shadow.dir_y = to_light.y, shadow.dir_z = to_light.z;
        shadow.tnear = 0;
        shadow.tfar = 1 - 1e-4f;  // just short of the light
        shadow.mask = UINT32_MAX;
        shadow.flags = 0;
        shadow.time = 0;
        rtcOccluded1(r.top, &context, &shadow);
        ++shadow_rays;
        if (shadow.tfar < 0) continue;  // occluded: Embree set tfar to -inf
        const V3f L = to_light.normalized();
        const float n_dot_l = n.dot(L);
        if (n_dot_l <= 0) continue;
        V3f direct = m.kd * n_dot_l;
        const V3f reflected = n * (2 * n_dot_l) - L;
        const float r_dot_v = std::min(reflected.dot(to_eye), 1.0f);
        if (r_dot_v > 0) direct += m.ks * std::pow(r_dot_v, m.glossiness);
        colour += l.color * direct;
    }
    return colour;
}

// One tile of the image into `rgb` (8-bit sRGB, over black).
void render_tile(const Minimal& r, const MinimalOptions& o, int frame, const View& view,
                 const std::vector<Light>& lights, const V3f& ambient, int x0, int y0, std::vector<uint8_t>& rgb,
                 FrameCounts& counts) {
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    const int strata = static_cast<int>(std::ceil(std::sqrt(o.spp)));
    uint64_t hits = 0, shadow_rays = 0;
    for (int y = y0; y < std::min(y0 + kTile, o.height); ++y)
        for (int x = x0; x < std::min(x0 + kTile, o.width); ++x) {
            V3f sum(0, 0, 0);
            for (int s = 0; s < o.spp; ++s) {
                // Stratified on a strata x strata grid, jittered in each cell.
                const uint32_t h = hash(frame, x, y, s);
                const float fx = x + ((s % strata) + unit(h)) / strata;
                const float fy = y + ((s / strata % strata) + unit(hash(h, 1, 2, 3))) / strata;
                const float cx = (2 * fx / o.width - 1) * view.tan_half * view.aspect;
                const float cy = (1 - 2 * fy / o.height) * view.tan_half;
                const V3f dir = (view.forward + view.right * cx + view.up * cy).normalized();
                RTCRayHit rh;
                rh.ray.org_x = view.origin.x, rh.ray.org_y = view.origin.y, rh.ray.org_z = view.origin.z;
                rh.ray.dir_x = dir.x, rh.ray.dir_y = dir.y, rh.ray.dir_z = dir.z;
                rh.ray.tnear = 0;
                rh.ray.tfar = std::numeric_limits<float>::infinity();
                rh.ray.mask = UINT32_MAX;
                rh.ray.flags = 0;
                rh.ray.time = 0;
                rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
                rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
                rtcIntersect1(r.top, &context, &rh);
                if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) continue;
                ++hits;
                sum += shade(r, rh, dir, lights, ambient, context, shadow_rays);
            }
            sum /= static_cast<float>(o.spp);  // box filter
            uint8_t* out = &rgb[3 * (static_cast<size_t>(y) * o.width + x)];
            out[0] = srgb8(sum.x), out[1] = srgb8(sum.y), out[2] = srgb8(sum.z);
        }
    counts.primary += static_cast<uint64_t>(std::min(kTile, o.width - x0)) * std::min(kTile, o.height - y0) * o.spp;
    counts.hits += hits;
    counts.shadow += shadow_rays;
}

void write_ppm(const std::string& path, const std::vector<uint8_t>& rgb, int width, int height) {
    std::FILE* f = std::fopen(path.c_str(), "wb");
    if (!f) throw std::runtime_error("cannot write " + path);
    std::fprintf(f, "P6\n%d %d\n255\n", width, height);
    const bool ok = std::fwrite(rgb.data(), 1, rgb.size(), f) == rgb.size();
    if (std::fclose(f) != 0 || !ok) throw std::runtime_error("cannot write " + path);
}

}  // namespace

int run_minimal_embree(const MinimalOptions& o) {
    try {
        const auto start = Clock::now();
        Minimal r;
        load(r, o);
        const double load_s = seconds_since(start);
        double frames_s = 0, write_s = 0;
        uint64_t primary = 0, shadow = 0;
        std::vector<std::pair<int, double>> coverage;
        std::vector<uint8_t> rgb(3 * static_cast<size_t>(o.width) * o.height);
        const int tiles_x = (o.width + kTile - 1) / kTile, tiles = tiles_x * ((o.height + kTile - 1) / kTile);
        for (int frame = o.first_frame; frame <= o.last_frame; ++frame) {
            const auto frame_start = Clock::now();
            r.animation->state_at(frame / o.fps, r.state);
            pose_scene(r.scene, r.state, r.pose);
            place(r, r.pose);
            const View view = view_of(r.pose, o);
            std::vector<Light> lights;
            V3f ambient(0, 0, 0);
            for (const LightPose& l : r.pose.lights) {
                lights.push_back({V3f(l.position), V3f(l.color)});
                ambient += V3f(l.ambient);
            }
            FrameCounts counts;
            tbb::parallel_for(tbb::blocked_range<int>(0, tiles), [&](const tbb::blocked_range<int>& range) {
                for (int t = range.begin(); t < range.end(); ++t)
                    render_tile(r, o, frame, view, lights, ambient, t % tiles_x * kTile, t / tiles_x * kTile, rgb,
                                counts);
            });
            const auto write_start = Clock::now();
            write_ppm(fmt::format("{}/frame.{:04d}.ppm", o.out_dir, frame), rgb, o.width, o.height);
            write_s += seconds_since(write_start);
            frames_s += seconds_since(frame_start);
            primary += counts.primary;
            shadow += counts.shadow;
            coverage.emplace_back(frame, static_cast<double>(counts.hits) / counts.primary);
        }
        size_t triangles = 0;
        for (const Instance& i : r.instances) triangles += r.meshes[i.mesh].triangles;
        std::printf(
            "minimal: triangles=%zu instances=%zu load_s=%.3f frames_s=%.3f write_s=%.3f primary_rays=%llu "
            "shadow_rays=%llu\n",
            triangles, r.instances.size(), load_s, frames_s, write_s, static_cast<unsigned long long>(primary),
            static_cast<unsigned long long>(shadow));
        for (const auto& [frame, c] : coverage) std::printf("coverage %d %.6f\n", frame, c);
        return 0;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "minimal renderer: %s\n", e.what());
        return 1;
    }
}

}  // namespace peabody::bench
