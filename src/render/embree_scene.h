// The scene as the renderer sees it: meshes, instances, lights and one
// table of materials, with the Embree scenes built from them
// (render/embree_device.h, the only code that talks to Embree).
//
// Built once from the scene description (and a first pose): one mesh per
// distinct psurf, one instance per segment with geometry, one light per
// light segment, each knowing its segment or light id (core/pose.h). A new
// Pose moves the instances and lights by those ids and re-commits the top
// levels: no names are read after construction.
//
// Shadows: a light's own segment never shadows it (its bulb surrounds it).
// Instead of a filter callback on every shadow-ray hit, each such light gets
// its own top-level scene holding every instance but its own; those scenes
// share the instances and BLAS, cost a few hundred bytes each, and keep the
// shadow rays on Embree's fastest path.
#pragma once

#include <Imath/ImathBox.h>
#include <Imath/ImathMatrix.h>

#include <memory>
#include <string>
#include <vector>

#include "core/pose.h"
#include "core/scene.h"
#include "render/embree_device.h"
#include "render/render_mesh.h"

namespace peabody {

// A segment placed in the world.
struct RenderInstance {
    uint32_t figure = 0, segment = 0;  // indices into Scene::figures and its segments
    uint32_t mesh = 0;                 // index into EmbreeScene::meshes()
    // The segment's id (core/pose.h) + 1, as the EXR id layer shows it (0 is
    // no segment): its global transform is Pose::segments[segment_id - 1].
    uint32_t segment_id = 0;
    Imath::M44d object_to_world;
    // Whether object_to_world's last column is exactly (0, 0, 0, 1), as for
    // every transform peabody's functions make: then a point needs no
    // division by w (to_world).
    bool affine = true;
    Imath::M33d normal_to_world;  // inverse transpose of the linear part
    // Bounds on how much the linear part and its inverse lengthen a vector
    // (render/ray_offset.h): 1 and 1 for a rigid segment.
    double stretch = 1, inverse_stretch = 1;
    // The segment's materials are entries [material_base, material_base +
    // material_count) of EmbreeScene::materials(), by attribute index.
    uint32_t material_base = 0, material_count = 0;
    // Index into EmbreeScene::materials() of attribute `a` of this segment's
    // psurf: a face whose attribute index the segment lacks is drawn with the
    // default material, entry 0 (resolve warns about the mismatch).
    uint32_t material(uint32_t a) const { return a < material_count ? material_base + a : 0; }

    // A point of the segment's mesh in the world: what p * object_to_world
    // gives, bit for bit. For an affine transform and a finite point, w is
    // exactly 1 and dividing by it changes nothing, so the division (whose
    // latency a hit's shading waits on) is left out.
    Imath::V3d to_world(const Imath::V3d& p) const {
        if (!affine) return p * object_to_world;
        const auto& m = object_to_world.x;
        return Imath::V3d(p.x * m[0][0] + p.y * m[1][0] + p.z * m[2][0] + m[3][0],
                          p.x * m[0][1] + p.y * m[1][1] + p.z * m[2][1] + m[3][1],
                          p.x * m[0][2] + p.y * m[1][2] + p.z * m[2][2] + m[3][2]);
    }
};

// A material as shading reads it, in float: ambient, diffuse and specular
// colours and the glossiness exponent.
struct ShadingMaterial {
    float ambient[3], diffuse[3], specular[3], glossiness;
};
ShadingMaterial shading_material(const Material& m);

// Light l of lights() is light id l of a Pose.
struct RenderLight {
    std::string name;  // <figure>_<segment>, the name of its EXR layer
    Imath::V3d position;
    Imath::V3d color, ambient;
    int instance = -1;  // the light segment's own instance, if it has geometry
};

struct EmbreeStats {
    double blas_build_ms = 0;   // all bottom-level builds, once
    double top_commit_ms = 0;   // the latest top-level commit(s)
    size_t triangles = 0;       // distinct triangles built
    size_t instanced_triangles = 0;
};

class EmbreeScene {
public:
    // Builds the meshes and bottom-level scenes of every distinct psurf of
    // `scene`, then the top level with every instance where `pose` (a pose
    // of `scene`) puts it. Keeps nothing of `scene`. Throws an Error on
    // Embree errors, or when `pose` is not of `scene`.
    EmbreeScene(const Scene& scene, const Pose& pose);
    EmbreeScene(const EmbreeScene&) = delete;
    EmbreeScene& operator=(const EmbreeScene&) = delete;

    // Moves every instance and light to where `pose` (a pose of the scene
    // it was built from) puts its segment, by id, and re-commits the top
    // levels. Throws an Error when `pose` has not as many segments and
    // lights as that scene.
    void update(const Pose& pose);

    const EmbreeDevice& device() const { return device_; }
    // The device scene shadow rays towards light `l` of lights() are traced
    // in; the whole scene (0) for any other light (such as a default light).
    uint32_t shadow_scene(size_t l) const { return l < shadow_.size() ? shadow_[l] : 0; }

    const std::vector<RenderMesh>& meshes() const { return meshes_; }
    const std::vector<RenderInstance>& instances() const { return instances_; }
    const std::vector<RenderLight>& lights() const { return lights_; }
    // Entry 0 is the default material; then each instance's, in order.
    const std::vector<ShadingMaterial>& materials() const { return materials_; }
    // World-space bounds of all instanced geometry (empty when there is none).
    Imath::Box3d world_bounds() const;
    const EmbreeStats& stats() const { return stats_; }

private:
    void place_instances(const Pose& pose);

    // Declared before the device, so destroyed after it: the device's
    // bottom-level scenes share the meshes' buffers.
    std::vector<RenderMesh> meshes_;
    EmbreeDevice device_;
    std::vector<RenderInstance> instances_;
    std::vector<RenderLight> lights_;
    std::vector<ShadingMaterial> materials_;
    std::vector<uint32_t> shadow_;  // device scene per light; 0 when the whole scene serves
    PoseLayout layout_;             // of the scene it was built from
    EmbreeStats stats_;
};

}  // namespace peabody
