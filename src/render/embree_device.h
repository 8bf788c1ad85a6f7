// Every call peabody makes to Embree, behind batch functions: the one file
// pair that includes rtcore.h (Embree is linked privately to the renderer).
//
// What is built here: one bottom-level scene (BLAS) per distinct mesh, built
// once with high quality since it never changes; instances of them, moved
// every frame; and top-level scenes holding instances only, marked dynamic,
// so a new pose only re-commits the top levels (tens of microseconds for tens
// of instances). Scene 0 holds every instance; the others are the shadow
// scenes EmbreeScene asks for.
//
// Rays travel in packets of 16 laid out exactly as Embree's RTCRayHit16, so a
// packet goes to Embree without a copy. Where the CPU has no native 16-wide
// kernels (AVX2 and older), the same packet goes through Embree's stream
// interface, which splits it into the native width.
//
// The occlusion test never sets Embree's "coherent" flag: Debian's Embree
// 3.13.5 built with GCC 12 has a bug in its coherent 16-wide occlusion
// kernel for instanced scenes (docs/rendering.md "Embree's coherent
// occlusion bug"), which can make rtcOccluded16 and coherent stream
// occlusion never return. Primary rays, which are coherent, use the coherent
// intersection kernel, which is not affected.
#pragma once

#include <Imath/ImathMatrix.h>

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "render/render_mesh.h"

struct RTCSceneTy;  // Embree's scene handle, for benchmarks against raw Embree

namespace peabody {

inline constexpr int kPacketWidth = 16;
inline constexpr uint32_t kNoHit = 0xffffffffu;  // Embree's RTC_INVALID_GEOMETRY_ID

// Embree's RTCRayHit16, field for field (checked in embree_device.cpp).
struct alignas(64) RayPacket {
    float org_x[kPacketWidth], org_y[kPacketWidth], org_z[kPacketWidth], tnear[kPacketWidth];
    float dir_x[kPacketWidth], dir_y[kPacketWidth], dir_z[kPacketWidth], time[kPacketWidth];
    float tfar[kPacketWidth];  // in: the ray's end; out: the hit's distance, or -inf when occluded
    uint32_t mask[kPacketWidth], id[kPacketWidth], flags[kPacketWidth];
    float ng_x[kPacketWidth], ng_y[kPacketWidth], ng_z[kPacketWidth], u[kPacketWidth], v[kPacketWidth];
    uint32_t prim[kPacketWidth], geom[kPacketWidth], inst[kPacketWidth];  // inst: kNoHit where nothing was hit
};

// Which lanes of a packet take part: -1 for those that do, 0 for the others,
// as Embree's valid masks (aligned as Embree wants them).
struct alignas(64) LaneMask {
    int32_t lane[kPacketWidth];
    int32_t& operator[](size_t i) { return lane[i]; }
    int32_t operator[](size_t i) const { return lane[i]; }
};

struct EmbreeBuild {
    std::string version;  // "3.13.5": the library loaded, not the headers
    std::string isa;      // one of kEmbreeIsas
};

// Every value EmbreeBuild::isa takes, widest first.
inline constexpr const char* kEmbreeIsas[] = {"AVX512", "AVX2", "AVX", "SSE4.2", "SSE2"};

// Which Embree renders here, and with which of its kernels: with peabody's
// version, what decides whether two renders of the same scene and settings
// can be bit-identical (docs/golden.md "Exact or within thresholds"). Embree
// carries kernels for several instruction sets and picks the widest the CPU
// has; the kernels for different sets round differently. Throws
// an Error when no device can be created.
EmbreeBuild embree_build();

class EmbreeDevice {
public:
    // The default device picks the widest instruction set this CPU has and
    // runs its builds in the caller's oneTBB arena. Throws an Error
    // when it cannot be created.
    EmbreeDevice();
    ~EmbreeDevice();
    EmbreeDevice(const EmbreeDevice&) = delete;
    EmbreeDevice& operator=(const EmbreeDevice&) = delete;

    // Builds the bottom-level scene of each of `meshes`, several at once
    // (a build of a small mesh keeps few threads busy). The meshes must
    // stay alive and unmoved as long as the device (their buffers are
    // shared, not copied). Their indices follow on from the meshes added
    // before, in order; a mesh without triangles gets an empty scene.
    void add_meshes(std::span<const RenderMesh> meshes);
    // A new, empty top-level scene; returns its index (scene 0 is made with
    // the device).
    uint32_t add_scene();
    // Instance number `instance` of mesh `mesh`, attached to each of
    // `scenes` with the geometry id `instance`, so that a hit's inst names it.
    // Instances are numbered 0, 1, 2, ... in the order they are added.
    void add_instance(uint32_t mesh, const std::vector<uint32_t>& scenes);
    // Places an instance (row-vector object-to-world, as Imath's).
    void move_instance(uint32_t instance, const Imath::M44d& object_to_world);
    // Commits every top-level scene; returns its time in milliseconds.
    double commit_scenes();

    // The closest hit of every valid lane in scene 0. The rays are coherent
    // (a camera's rays through neighbouring pixels).
    void intersect(const LaneMask& valid, RayPacket& rays) const;
    // Whether anything in `scene` lies on each valid lane's ray between tnear
    // and tfar: tfar becomes -inf where something does.
    void occluded(const LaneMask& valid, uint32_t scene, RayPacket& rays) const;

    bool native_packets16() const { return native16_; }
    // The raw handle of a top-level scene, for benchmarks that trace the
    // same scene with Embree's own calls.
    RTCSceneTy* raw_scene(uint32_t scene) const;

private:
    struct Handles;
    // Throws an Error with Embree's message if it reported an error.
    void check(const char* what) const;

    std::unique_ptr<Handles> h_;
    bool native16_ = false;
};

}  // namespace peabody
