#include "render/embree_device.h"

#include <embree3/rtcore.h>
#include <fmt/format.h>
#include <tbb/parallel_for.h>

#include <chrono>
#include <cstddef>
#include <limits>
#include <mutex>

#include "core/error.h"

namespace peabody {

// RayPacket is handed to Embree as its own packet type: same size, same
// field offsets.
static_assert(sizeof(RayPacket) == sizeof(RTCRayHit16));
static_assert(alignof(RTCRayHit16) <= alignof(RayPacket));
static_assert(RTC_MAX_INSTANCE_LEVEL_COUNT == 1, "RayPacket holds one instance level");
static_assert(offsetof(RayPacket, tfar) == offsetof(RTCRayHit16, ray.tfar));
static_assert(offsetof(RayPacket, flags) == offsetof(RTCRayHit16, ray.flags));
static_assert(offsetof(RayPacket, ng_x) == offsetof(RTCRayHit16, hit.Ng_x));
static_assert(offsetof(RayPacket, u) == offsetof(RTCRayHit16, hit.u));
static_assert(offsetof(RayPacket, prim) == offsetof(RTCRayHit16, hit.primID));
static_assert(offsetof(RayPacket, geom) == offsetof(RTCRayHit16, hit.geomID));
static_assert(offsetof(RayPacket, inst) == offsetof(RTCRayHit16, hit.instID));
static_assert(kNoHit == RTC_INVALID_GEOMETRY_ID);

namespace {

// What Embree's error callback records: the first error, from whichever
// thread (bottom-level builds run several at once).
struct ErrorRecord {
    std::mutex mutex;
    std::string first;
};

void on_embree_error(void* user, RTCError code, const char* message) {
    auto* error = static_cast<ErrorRecord*>(user);
    const std::lock_guard lock(error->mutex);
    if (error->first.empty())
        error->first = fmt::format("Embree error {}: {}", static_cast<int>(code), message ? message : "");
}

RTCDevice new_device() {
    RTCDevice device = rtcNewDevice(nullptr);
    if (!device)
        throw Error(
            fmt::format("cannot create an Embree device (error {})", static_cast<int>(rtcGetDeviceError(nullptr))));
    return device;
}

RTCScene new_top_level(RTCDevice device) {
    RTCScene s = rtcNewScene(device);
    // Rebuilt every frame. Medium quality (the binned SAH builder), though
    // "low" sounds faster: with Embree 3.13.5 a medium build of an instance
    // level is 2.5 times faster than a low (Morton) one at 21, 102, 1,000 and
    // 10,000 instances, and gives the better tree (docs/benchmarks.md).
    rtcSetSceneFlags(s, RTC_SCENE_FLAG_DYNAMIC);
    rtcSetSceneBuildQuality(s, RTC_BUILD_QUALITY_MEDIUM);
    return s;
}

// Pointers into one packet, for Embree's stream interface.
RTCRayHitNp stream_of(RayPacket& p) {
    RTCRayHitNp s;
    s.ray = RTCRayNp{p.org_x, p.org_y, p.org_z, p.tnear, p.dir_x, p.dir_y, p.dir_z, p.time, p.tfar, p.mask, p.id, p.flags};
    s.hit.Ng_x = p.ng_x;
    s.hit.Ng_y = p.ng_y;
    s.hit.Ng_z = p.ng_z;
    s.hit.u = p.u;
    s.hit.v = p.v;
    s.hit.primID = p.prim;
    s.hit.geomID = p.geom;
    s.hit.instID[0] = p.inst;
    return s;
}

}  // namespace

EmbreeBuild embree_build() {
    RTCDevice device = new_device();
    EmbreeBuild b;
    const long version = static_cast<long>(rtcGetDeviceProperty(device, RTC_DEVICE_PROPERTY_VERSION));
    b.version = fmt::format("{}.{}.{}", version / 10000, version / 100 % 100, version % 100);
    // Embree 3 does not name the kernels it chose, but its packet queries
    // tell them apart: 16-wide packets are native only with its AVX-512
    // kernels, 8-wide ones with its AVX and AVX2 kernels. AVX2 is the set
    // Embree takes when the CPU has AVX2 with FMA and BMI (its own test).
    const bool native16 = rtcGetDeviceProperty(device, RTC_DEVICE_PROPERTY_NATIVE_RAY16_SUPPORTED) != 0;
    const bool native8 = rtcGetDeviceProperty(device, RTC_DEVICE_PROPERTY_NATIVE_RAY8_SUPPORTED) != 0;
    rtcReleaseDevice(device);
    __builtin_cpu_init();
    if (native16)
        b.isa = "AVX512";
    else if (native8)
        b.isa = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma") && __builtin_cpu_supports("bmi") &&
                        __builtin_cpu_supports("bmi2")
                    ? "AVX2"
                    : "AVX";
    else
        b.isa = __builtin_cpu_supports("sse4.2") ? "SSE4.2" : "SSE2";
    return b;
}

struct EmbreeDevice::Handles {
    RTCDevice device = nullptr;
    std::vector<RTCScene> blas;
    std::vector<RTCGeometry> instances;
    std::vector<RTCScene> top;  // top[0]: every instance
    ErrorRecord error;          // written by Embree's error callback

    ~Handles() {
        for (RTCScene s : top) rtcReleaseScene(s);
        for (RTCGeometry g : instances) rtcReleaseGeometry(g);
        for (RTCScene s : blas)
            if (s) rtcReleaseScene(s);
        if (device) rtcReleaseDevice(device);
    }
};

EmbreeDevice::EmbreeDevice() : h_(std::make_unique<Handles>()) {
    h_->device = new_device();
    rtcSetDeviceErrorFunction(h_->device, on_embree_error, &h_->error);
    native16_ = rtcGetDeviceProperty(h_->device, RTC_DEVICE_PROPERTY_NATIVE_RAY16_SUPPORTED) != 0;
    h_->top.push_back(new_top_level(h_->device));
}

EmbreeDevice::~EmbreeDevice() = default;

void EmbreeDevice::check(const char* what) const {
    const std::lock_guard lock(h_->error.mutex);
    if (!h_->error.first.empty()) throw Error(fmt::format("{}: {}", what, h_->error.first));
}

namespace {

RTCScene build_mesh(RTCDevice device, const RenderMesh& mesh) {
    RTCScene blas = rtcNewScene(device);
    // Robust traversal keeps rays from slipping through the shared edge of
    // two triangles of a fan; psurf meshes are closed and this matters more
    // than the few percent it costs.
    rtcSetSceneFlags(blas, RTC_SCENE_FLAG_ROBUST);
    rtcSetSceneBuildQuality(blas, RTC_BUILD_QUALITY_HIGH);
    if (mesh.triangle_count() > 0) {
        RTCGeometry geom = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
        rtcSetSharedGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, mesh.positions.data(), 0,
                                   3 * sizeof(float), (mesh.positions.size() - 1) / 3);
        rtcSetSharedGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, mesh.indices.data(), 0,
                                   3 * sizeof(uint32_t), mesh.triangle_count());
        rtcSetGeometryBuildQuality(geom, RTC_BUILD_QUALITY_HIGH);
        rtcCommitGeometry(geom);
        rtcAttachGeometryByID(blas, geom, 0);
        rtcReleaseGeometry(geom);
    }
    rtcCommitScene(blas);
    return blas;
}

}  // namespace

void EmbreeDevice::add_meshes(std::span<const RenderMesh> meshes) {
    const size_t first = h_->blas.size();
    h_->blas.resize(first + meshes.size(), nullptr);
    // Each build runs its own parallel loops inside this one, in the same
    // oneTBB arena; a scene's tree does not depend on how many threads
    // built it.
    tbb::parallel_for(size_t{0}, meshes.size(),
                      [&](size_t i) { h_->blas[first + i] = build_mesh(h_->device, meshes[i]); });
    check("building a mesh");
}

uint32_t EmbreeDevice::add_scene() {
    h_->top.push_back(new_top_level(h_->device));
    return static_cast<uint32_t>(h_->top.size() - 1);
}

void EmbreeDevice::add_instance(uint32_t mesh, const std::vector<uint32_t>& scenes) {
    RTCGeometry inst = rtcNewGeometry(h_->device, RTC_GEOMETRY_TYPE_INSTANCE);
    rtcSetGeometryInstancedScene(inst, h_->blas.at(mesh));
    const auto id = static_cast<unsigned>(h_->instances.size());
    h_->instances.push_back(inst);
    for (uint32_t s : scenes) rtcAttachGeometryByID(h_->top.at(s), inst, id);
    check("adding an instance");
}

void EmbreeDevice::move_instance(uint32_t instance, const Imath::M44d& m) {
    // Imath's row-vector matrix, stored row by row, is exactly the
    // column-major layout of the column-vector matrix Embree expects.
    float xfm[16];
    for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c) xfm[r * 4 + c] = static_cast<float>(m[r][c]);
    RTCGeometry g = h_->instances.at(instance);
    rtcSetGeometryTransform(g, 0, RTC_FORMAT_FLOAT4X4_COLUMN_MAJOR, xfm);
    rtcCommitGeometry(g);
}

double EmbreeDevice::commit_scenes() {
    const auto start = std::chrono::steady_clock::now();
    for (RTCScene s : h_->top) rtcCommitScene(s);
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    check("committing the scene");
    return ms;
}

void EmbreeDevice::intersect(const LaneMask& valid, RayPacket& rays) const {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
    if (native16_) {
        rtcIntersect16(valid.lane, h_->top[0], &ctx, reinterpret_cast<RTCRayHit16*>(&rays));
        return;
    }
    // The stream interface has no valid mask: idle lanes get an empty ray.
    for (int i = 0; i < kPacketWidth; ++i)
        if (!valid[i]) rays.tfar[i] = -std::numeric_limits<float>::infinity();
    RTCRayHitNp s = stream_of(rays);
    rtcIntersectNp(h_->top[0], &ctx, &s, kPacketWidth);
}

void EmbreeDevice::occluded(const LaneMask& valid, uint32_t scene, RayPacket& rays) const {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);  // incoherent: see the header
    if (native16_) {
        rtcOccluded16(valid.lane, h_->top[scene], &ctx, reinterpret_cast<RTCRay16*>(&rays));
        return;
    }
    for (int i = 0; i < kPacketWidth; ++i)
        if (!valid[i]) rays.tfar[i] = -std::numeric_limits<float>::infinity();
    RTCRayHitNp s = stream_of(rays);
    rtcOccludedNp(h_->top[scene], &ctx, &s.ray, kPacketWidth);
}

RTCSceneTy* EmbreeDevice::raw_scene(uint32_t scene) const { return h_->top.at(scene); }

}  // namespace peabody
