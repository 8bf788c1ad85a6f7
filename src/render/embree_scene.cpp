#include "render/embree_scene.h"

#include <algorithm>
#include <chrono>
#include <map>
#include <stdexcept>

#include <fmt/format.h>

namespace peabody {

namespace {

double ms_since(std::chrono::steady_clock::time_point start) {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

void on_embree_error(void* user, RTCError code, const char* message) {
    auto* error = static_cast<std::string*>(user);
    if (error->empty()) *error = fmt::format("Embree error {}: {}", static_cast<int>(code), message ? message : "");
}

Imath::M33d normal_matrix(const Imath::M44d& m) {
    Imath::M33d linear(m[0][0], m[0][1], m[0][2], m[1][0], m[1][1], m[1][2], m[2][0], m[2][1], m[2][2]);
    // Normals transform by the inverse transpose; a singular (zero-scale)
    // segment has no meaningful normals, and gets the identity.
    if (std::abs(linear.determinant()) < 1e-300) return Imath::M33d();
    return linear.inverse().transposed();
}

}  // namespace

EmbreeScene::EmbreeScene(const PosedScene& posed) : error_(std::make_unique<std::string>()) {
    // The default device picks the widest ISA this CPU has (embree_build.h) and runs
    // its builds in the TBB arena of the caller.
    device_ = rtcNewDevice(nullptr);
    if (!device_) throw std::runtime_error(fmt::format("cannot create an Embree device (error {})", static_cast<int>(rtcGetDeviceError(nullptr))));
    rtcSetDeviceErrorFunction(device_, on_embree_error, error_.get());
    native8_ = rtcGetDeviceProperty(device_, RTC_DEVICE_PROPERTY_NATIVE_RAY8_SUPPORTED) != 0;

    auto start = std::chrono::steady_clock::now();
    std::map<const Psurf*, uint32_t> mesh_of;
    for (size_t f = 0; f < posed.figures.size(); ++f) {
        const PosedFigure& fig = posed.figures[f];
        for (size_t s = 0; s < fig.segments.size(); ++s) {
            const PosedSegment& seg = fig.segments[s];
            if (!seg.psurf) continue;
            auto [it, added] = mesh_of.emplace(seg.psurf.get(), static_cast<uint32_t>(meshes_.size()));
            if (added) meshes_.push_back(build_render_mesh(*seg.psurf));
            if (meshes_[it->second].triangle_count() == 0) continue;
            RenderInstance inst;
            inst.figure = static_cast<uint32_t>(f);
            inst.segment = static_cast<uint32_t>(s);
            inst.mesh = it->second;
            inst.materials = seg.materials;
            instances_.push_back(std::move(inst));
        }
    }
    uint32_t next_id = 1;
    std::map<std::pair<uint32_t, uint32_t>, int> instance_of;
    for (size_t f = 0, i = 0; f < posed.figures.size(); ++f)
        for (size_t s = 0; s < posed.figures[f].segments.size(); ++s, ++next_id) {
            if (i < instances_.size() && instances_[i].figure == f && instances_[i].segment == s) {
                instances_[i].segment_id = next_id;
                instance_of[{static_cast<uint32_t>(f), static_cast<uint32_t>(s)}] = static_cast<int>(i);
                ++i;
            }
        }

    for (const RenderMesh& mesh : meshes_) {
        RTCScene blas = rtcNewScene(device_);
        // Robust traversal keeps rays from slipping through the shared edge
        // of two triangles of a fan; psurf meshes are closed and this matters
        // more than the few percent it costs.
        rtcSetSceneFlags(blas, RTC_SCENE_FLAG_ROBUST);
        rtcSetSceneBuildQuality(blas, RTC_BUILD_QUALITY_HIGH);
        if (mesh.triangle_count() > 0) {
            RTCGeometry geom = rtcNewGeometry(device_, RTC_GEOMETRY_TYPE_TRIANGLE);
            rtcSetSharedGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, mesh.positions.data(), 0,
                                       3 * sizeof(float), (mesh.positions.size() - 1) / 3);
            rtcSetSharedGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, mesh.indices.data(), 0,
                                       3 * sizeof(uint32_t), mesh.triangle_count());
            rtcSetGeometryBuildQuality(geom, RTC_BUILD_QUALITY_HIGH);
            rtcCommitGeometry(geom);
            rtcAttachGeometryByID(blas, geom, 0);
            rtcReleaseGeometry(geom);
            stats_.triangles += mesh.triangle_count();
        }
        rtcCommitScene(blas);
        blas_.push_back(blas);
    }
    stats_.blas_build_ms = ms_since(start);
    if (!error_->empty()) throw std::runtime_error(*error_);

    for (const PosedLight& l : posed.lights) {
        RenderLight light;
        // <figure>_<segment> can be the same for two lights (figure a, light
        // b_c and figure a_b, light c): the later one gets _2, _3, ... so
        // that every light keeps a layer of its own.
        light.name = l.figure + "_" + l.segment;
        const std::string base = light.name;
        for (int n = 2; std::any_of(lights_.begin(), lights_.end(), [&](const RenderLight& o) { return o.name == light.name; }); ++n)
            light.name = fmt::format("{}_{}", base, n);
        light.position = l.position;
        light.color = l.color;
        light.ambient = l.ambient;
        for (size_t f = 0; f < posed.figures.size(); ++f) {
            if (posed.figures[f].name != l.figure) continue;
            for (size_t s = 0; s < posed.figures[f].segments.size(); ++s)
                if (posed.figures[f].segments[s].name == l.segment) {
                    auto it = instance_of.find({static_cast<uint32_t>(f), static_cast<uint32_t>(s)});
                    if (it != instance_of.end()) light.instance = it->second;
                }
        }
        lights_.push_back(std::move(light));
    }

    top_ = rtcNewScene(device_);
    // Rebuilt every frame. Medium quality (the binned SAH builder), though
    // "low" sounds faster: with Embree 3.13.5 a medium build of an instance
    // level is 2.5 times faster than a low (Morton) one at 21, 102, 1,000 and
    // 10,000 instances, and gives the better tree (docs/benchmarks.md).
    rtcSetSceneFlags(top_, RTC_SCENE_FLAG_DYNAMIC);
    rtcSetSceneBuildQuality(top_, RTC_BUILD_QUALITY_MEDIUM);
    shadow_.assign(lights_.size(), nullptr);
    for (size_t l = 0; l < lights_.size(); ++l) {
        if (lights_[l].instance < 0) continue;
        shadow_[l] = rtcNewScene(device_);
        rtcSetSceneFlags(shadow_[l], RTC_SCENE_FLAG_DYNAMIC);
        rtcSetSceneBuildQuality(shadow_[l], RTC_BUILD_QUALITY_MEDIUM);
    }
    for (size_t i = 0; i < instances_.size(); ++i) {
        RTCGeometry inst = rtcNewGeometry(device_, RTC_GEOMETRY_TYPE_INSTANCE);
        rtcSetGeometryInstancedScene(inst, blas_[instances_[i].mesh]);
        instance_geoms_.push_back(inst);
        // The instance's id is its index, so hits map straight back to it.
        rtcAttachGeometryByID(top_, inst, static_cast<unsigned>(i));
        for (size_t l = 0; l < lights_.size(); ++l)
            if (shadow_[l] && lights_[l].instance != static_cast<int>(i))
                rtcAttachGeometryByID(shadow_[l], inst, static_cast<unsigned>(i));
        stats_.instanced_triangles += meshes_[instances_[i].mesh].triangle_count();
    }
    place_instances(posed);
    commit_top();
}

EmbreeScene::~EmbreeScene() {
    for (RTCScene s : shadow_)
        if (s) rtcReleaseScene(s);
    if (top_) rtcReleaseScene(top_);
    for (RTCGeometry g : instance_geoms_) rtcReleaseGeometry(g);
    for (RTCScene s : blas_) rtcReleaseScene(s);
    if (device_) rtcReleaseDevice(device_);
}

void EmbreeScene::place_instances(const PosedScene& posed) {
    for (size_t i = 0; i < instances_.size(); ++i) {
        RenderInstance& inst = instances_[i];
        if (inst.figure >= posed.figures.size() || inst.segment >= posed.figures[inst.figure].segments.size())
            throw std::runtime_error("the posed scene no longer has the segments the Embree scene was built for");
        inst.object_to_world = posed.figures[inst.figure].segments[inst.segment].global;
        inst.normal_to_world = normal_matrix(inst.object_to_world);
        // Imath's row-vector matrix, stored row by row, is exactly the
        // column-major layout of the column-vector matrix Embree expects.
        float xfm[16];
        for (int r = 0; r < 4; ++r)
            for (int c = 0; c < 4; ++c) xfm[r * 4 + c] = static_cast<float>(inst.object_to_world[r][c]);
        rtcSetGeometryTransform(instance_geoms_[i], 0, RTC_FORMAT_FLOAT4X4_COLUMN_MAJOR, xfm);
        rtcCommitGeometry(instance_geoms_[i]);
    }
    // Lights are the posed scene's, in its order (the same figures as at
    // construction, so the same lights).
    if (posed.lights.size() != lights_.size())
        throw std::runtime_error("the posed scene no longer has the lights the Embree scene was built for");
    for (size_t l = 0; l < lights_.size(); ++l) {
        lights_[l].position = posed.lights[l].position;
        lights_[l].color = posed.lights[l].color;
        lights_[l].ambient = posed.lights[l].ambient;
    }
}

void EmbreeScene::commit_top() {
    auto start = std::chrono::steady_clock::now();
    rtcCommitScene(top_);
    for (RTCScene s : shadow_)
        if (s) rtcCommitScene(s);
    stats_.top_commit_ms = ms_since(start);
    if (!error_->empty()) throw std::runtime_error(*error_);
}

void EmbreeScene::update(const PosedScene& posed) {
    place_instances(posed);
    commit_top();
}

Imath::Box3d EmbreeScene::world_bounds() const {
    Imath::Box3d box;
    for (const RenderInstance& inst : instances_) {
        const Imath::Box3d& b = meshes_[inst.mesh].bounds;
        if (b.isEmpty()) continue;
        for (int k = 0; k < 8; ++k) {
            Imath::V3d corner(k & 1 ? b.max.x : b.min.x, k & 2 ? b.max.y : b.min.y, k & 4 ? b.max.z : b.min.z);
            box.extendBy(corner * inst.object_to_world);
        }
    }
    return box;
}

}  // namespace peabody
