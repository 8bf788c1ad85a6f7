// The posed scene as Embree sees it: the only file that talks to Embree.
//
// One triangle geometry (a bottom-level scene, BLAS) per distinct psurf, built
// once with high quality since it never changes; one instance per segment
// with geometry, placed by the segment's global transform. The top level
// holds instances only and is marked dynamic, so a new pose only moves
// instances and re-commits the top level (tens of microseconds for tens of
// instances) instead of rebuilding anything.
//
// Shadows: a light's own segment never shadows it (its bulb surrounds it).
// Instead of a filter callback on every shadow-ray hit, each such light gets
// its own top-level scene holding every instance but its own; those scenes
// share the instances and BLAS, cost a few hundred bytes each, and keep the
// shadow rays on Embree's fastest path.
#pragma once

#include <embree3/rtcore.h>

#include <Imath/ImathBox.h>
#include <Imath/ImathMatrix.h>

#include <memory>
#include <string>
#include <vector>

#include "core/posing.h"
#include "render/render_mesh.h"

namespace peabody {

// A segment placed in the world.
struct RenderInstance {
    uint32_t figure = 0, segment = 0;  // indices into PosedScene::figures and its segments
    uint32_t mesh = 0;                 // index into EmbreeScene::meshes()
    uint32_t segment_id = 0;           // 1-based across the scene (0 is no segment)
    Imath::M44d object_to_world;
    Imath::M33d normal_to_world;  // inverse transpose of the linear part
    std::vector<Material> materials;
};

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
    // Builds the meshes and bottom-level scenes of every distinct psurf in
    // `posed`, then the top level. Throws std::runtime_error on Embree errors.
    explicit EmbreeScene(const PosedScene& posed);
    ~EmbreeScene();
    EmbreeScene(const EmbreeScene&) = delete;
    EmbreeScene& operator=(const EmbreeScene&) = delete;

    // Moves every instance to its segment's transform in `posed` (the same
    // figures and segments as at construction) and re-commits the top level.
    void update(const PosedScene& posed);

    RTCScene scene() const { return top_; }
    // The scene shadow rays towards light `l` of lights() are traced in; the
    // whole scene for any other light (such as a default light).
    RTCScene shadow_scene(size_t l) const { return l < shadow_.size() && shadow_[l] ? shadow_[l] : top_; }

    const std::vector<RenderMesh>& meshes() const { return meshes_; }
    const std::vector<RenderInstance>& instances() const { return instances_; }
    const std::vector<RenderLight>& lights() const { return lights_; }
    // World-space bounds of all instanced geometry (empty when there is none).
    Imath::Box3d world_bounds() const;
    const EmbreeStats& stats() const { return stats_; }
    bool native_packets8() const { return native8_; }

private:
    void place_instances(const PosedScene& posed);
    void commit_top();

    RTCDevice device_ = nullptr;
    std::vector<RenderMesh> meshes_;
    std::vector<RTCScene> blas_;
    std::vector<RTCGeometry> instance_geoms_;
    std::vector<RenderInstance> instances_;
    std::vector<RenderLight> lights_;
    RTCScene top_ = nullptr;
    std::vector<RTCScene> shadow_;  // per light; null when the top level serves
    EmbreeStats stats_;
    bool native8_ = false;
    std::unique_ptr<std::string> error_;  // written by Embree's error callback
};

}  // namespace peabody
