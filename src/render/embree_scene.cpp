#include "render/embree_scene.h"

#include <algorithm>
#include <chrono>
#include <limits>
#include <map>

#include <fmt/format.h>
#include <tbb/parallel_for.h>

#include "core/error.h"
#include "render/ray_offset.h"

namespace peabody {

namespace {

double ms_since(std::chrono::steady_clock::time_point start) {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

Imath::M33d normal_matrix(const Imath::M44d& m) {
    Imath::M33d linear(m[0][0], m[0][1], m[0][2], m[1][0], m[1][1], m[1][2], m[2][0], m[2][1], m[2][2]);
    // Normals transform by the inverse transpose; a singular (zero-scale)
    // segment has no meaningful normals, and gets the identity.
    if (std::abs(linear.determinant()) < 1e-300) return Imath::M33d();
    return linear.inverse().transposed();
}

}  // namespace

ShadingMaterial shading_material(const Material& m) {
    ShadingMaterial s;
    for (int c = 0; c < 3; ++c) {
        s.ambient[c] = static_cast<float>(m.ambient[c]);
        s.diffuse[c] = static_cast<float>(m.diffuse[c]);
        s.specular[c] = static_cast<float>(m.specular[c]);
    }
    // A glossiness beyond float's range gives the same mirror-sharp highlight
    // as the largest float.
    s.glossiness = static_cast<float>(std::min(m.glossiness, static_cast<double>(std::numeric_limits<float>::max())));
    return s;
}

EmbreeScene::EmbreeScene(const Scene& scene, const Pose& pose) : layout_(pose.layout) {
    if (!layout_.fits(scene)) throw Error("the pose the Embree scene is built with is not of its scene");
    // Each distinct psurf once, in the order first used; their meshes are
    // built several at once (triangulating a large psurf takes a while).
    std::map<const Psurf*, uint32_t> mesh_of;
    std::vector<const Psurf*> psurfs;
    for (const Figure& fig : scene.figures)
        for (const Segment& seg : fig.segments)
            if (seg.psurf && mesh_of.emplace(seg.psurf.get(), static_cast<uint32_t>(psurfs.size())).second)
                psurfs.push_back(seg.psurf.get());
    meshes_.resize(psurfs.size());
    tbb::parallel_for(size_t{0}, psurfs.size(), [&](size_t i) { meshes_[i] = build_render_mesh(*psurfs[i]); });

    // The instance of each segment id, if it has one.
    std::vector<int> instance_of(layout_.segment_count(), -1);
    materials_.push_back(shading_material(material_of(Attribute{})));
    for (size_t f = 0; f < scene.figures.size(); ++f) {
        const Figure& fig = scene.figures[f];
        for (size_t s = 0; s < fig.segments.size(); ++s) {
            const Segment& seg = fig.segments[s];
            if (!seg.psurf) continue;
            const auto it = mesh_of.find(seg.psurf.get());
            if (meshes_[it->second].triangle_count() == 0) continue;
            RenderInstance inst;
            inst.figure = static_cast<uint32_t>(f);
            inst.segment = static_cast<uint32_t>(s);
            inst.mesh = it->second;
            inst.segment_id = layout_.segment_id(f, s) + 1;
            inst.material_base = static_cast<uint32_t>(materials_.size());
            inst.material_count = static_cast<uint32_t>(seg.materials.size());
            for (const Material& m : seg.materials) materials_.push_back(shading_material(m));
            instance_of[inst.segment_id - 1] = static_cast<int>(instances_.size());
            instances_.push_back(std::move(inst));
        }
    }

    // The meshes are complete (and will not move) before Embree shares
    // their buffers.
    auto start = std::chrono::steady_clock::now();
    device_.add_meshes(meshes_);
    for (const RenderMesh& mesh : meshes_) stats_.triangles += mesh.triangle_count();
    stats_.blas_build_ms = ms_since(start);

    // Names once, here: a frame moves lights by id.
    for (const SegmentRef& at : layout_.lights()) {
        const Figure& fig = scene.figures[at.figure];
        RenderLight light;
        // <figure>_<segment> can be the same for two lights (figure a, light
        // b_c and figure a_b, light c): the later one gets _2, _3, ... so
        // that every light keeps a layer of its own.
        light.name = fig.name + "_" + fig.segments[at.segment].name;
        const std::string base = light.name;
        for (int n = 2; std::any_of(lights_.begin(), lights_.end(), [&](const RenderLight& o) { return o.name == light.name; }); ++n)
            light.name = fmt::format("{}_{}", base, n);
        light.instance = instance_of[layout_.segment_id(at.figure, at.segment)];
        lights_.push_back(std::move(light));
    }

    shadow_.assign(lights_.size(), 0);
    for (size_t l = 0; l < lights_.size(); ++l)
        if (lights_[l].instance >= 0) shadow_[l] = device_.add_scene();
    for (size_t i = 0; i < instances_.size(); ++i) {
        std::vector<uint32_t> scenes{0};
        for (size_t l = 0; l < lights_.size(); ++l)
            if (shadow_[l] != 0 && lights_[l].instance != static_cast<int>(i)) scenes.push_back(shadow_[l]);
        device_.add_instance(instances_[i].mesh, scenes);
        stats_.instanced_triangles += meshes_[instances_[i].mesh].triangle_count();
    }
    update(pose);
}

void EmbreeScene::place_instances(const Pose& pose) {
    if (pose.segments.size() != layout_.segment_count() || pose.lights.size() != lights_.size())
        throw Error("the pose is not of the scene the Embree scene was built for");
    for (size_t i = 0; i < instances_.size(); ++i) {
        RenderInstance& inst = instances_[i];
        inst.object_to_world = pose.segments[inst.segment_id - 1];
        const auto& m = inst.object_to_world.x;
        inst.affine = m[0][3] == 0 && m[1][3] == 0 && m[2][3] == 0 && m[3][3] == 1;
        inst.normal_to_world = normal_matrix(inst.object_to_world);
        inst.stretch = stretch_bound<double>(inst.object_to_world);
        inst.inverse_stretch = stretch_bound<double>(inst.normal_to_world);
        device_.move_instance(static_cast<uint32_t>(i), inst.object_to_world);
    }
    for (size_t l = 0; l < lights_.size(); ++l) {
        const LightPose& posed = pose.lights[l];
        lights_[l].position = posed.position;
        lights_[l].color = posed.color;
        lights_[l].ambient = posed.ambient;
    }
}

void EmbreeScene::update(const Pose& pose) {
    place_instances(pose);
    stats_.top_commit_ms = device_.commit_scenes();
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
