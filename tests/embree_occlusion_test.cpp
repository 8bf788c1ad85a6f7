// Embree's coherent 16-wide occlusion bug (docs/rendering.md "Embree's
// coherent occlusion bug"): Debian 12's Embree 3.13.5 keeps the mask of
// active rays of its coherent 16-wide occlusion kernel for instanced scenes
// in an 8-byte stack slot of which it writes 2 bytes, so stale stack bytes
// can keep its loop going for ever. The stack is filled with 0xff before each
// call here, the state that triggers it.
//
// Each call runs in a child process with an alarm: a call that returns
// takes microseconds, so the alarm (10 s) only tells "returns" from "never
// returns", whatever the machine's speed.
#include <embree3/rtcore.h>
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>
#include <cstring>
#include <functional>

#include "core/psurf.h"
#include "render/embree_device.h"
#include "render/render_mesh.h"

namespace {

using namespace peabody;

__attribute__((noinline)) void fill_stack_below(int byte) {
    volatile unsigned char buf[256 * 1024];
    std::memset(const_cast<unsigned char*>(buf), byte, sizeof buf);
    asm volatile("" ::"r"(buf) : "memory");
}

enum class Outcome { Returned, Hung, Failed };

// Runs `call` in a child process after poisoning the stack below it.
Outcome in_child(const std::function<bool()>& call) {
    const pid_t pid = fork();
    if (pid == 0) {
        alarm(10);
        fill_stack_below(0xff);
        _exit(call() ? 0 : 1);
    }
    int status = 0;
    waitpid(pid, &status, 0);
    if (WIFSIGNALED(status) && WTERMSIG(status) == SIGALRM) return Outcome::Hung;
    return WIFEXITED(status) && WEXITSTATUS(status) == 0 ? Outcome::Returned : Outcome::Failed;
}

// One triangle at z = 5 cm in front of the origin, as one instance.
RenderMesh triangle_mesh() {
    Psurf p;
    p.nodes = {{-1, -1, 5}, {1, -1, 5}, {0, 1, 5}};
    p.face_vertices = {0, 1, 2};
    p.face_start = {0, 3};
    p.face_attribute = {0};
    p.face_smooth = {0};
    return build_render_mesh(p);
}

// 16 well-formed rays from the origin towards and around the triangle.
void aim(RayPacket& rays, LaneMask& valid) {
    for (int l = 0; l < kPacketWidth; ++l) {
        valid[l] = -1;
        rays.org_x[l] = rays.org_y[l] = rays.org_z[l] = 0;
        rays.dir_x[l] = (l % 4 - 1.5f) * 0.3f;
        rays.dir_y[l] = (l / 4 - 1.5f) * 0.3f;
        rays.dir_z[l] = 1;
        rays.tnear[l] = 0;
        rays.tfar[l] = 100;
        rays.time[l] = 0;
        rays.mask[l] = ~0u;
        rays.id[l] = static_cast<uint32_t>(l);
        rays.flags[l] = 0;
        rays.geom[l] = rays.inst[l] = kNoHit;
    }
}

struct Scene {
    RenderMesh mesh = triangle_mesh();
    EmbreeDevice device;
    Scene() {
        device.add_meshes({&mesh, 1});
        device.add_instance(0, {0});
        device.move_instance(0, Imath::M44d());
        device.commit_scenes();
    }
};

// The rays through the triangle's middle: lanes 5, 6, 9, 10 of the 4x4 fan
// reach it (|dx|, |dy| <= 0.15 at z = 5 lands within the triangle).
int lanes_blocked(const RayPacket& rays) {
    int n = 0;
    for (int l = 0; l < kPacketWidth; ++l) n += rays.tfar[l] < 0;
    return n;
}

// Runs query(scene, rays, valid) in a child process, the packet aimed at
// the triangle and the stack below poisoned first; what it returns is
// whether the query found what it should.
template <class Query>
Outcome query_on_poisoned_stack(Query query) {
    return in_child([&] {
        Scene s;
        RayPacket rays;
        LaneMask valid;
        aim(rays, valid);
        fill_stack_below(0xff);
        return query(s, rays, valid);
    });
}

TEST(EmbreeOcclusion, PeabodysShadowQueriesReturnWhateverTheStackHolds) {
    const Outcome o = query_on_poisoned_stack([](Scene& s, RayPacket& rays, const LaneMask& valid) {
        s.device.occluded(valid, 0, rays);
        return lanes_blocked(rays) > 0;
    });
    EXPECT_EQ(o, Outcome::Returned) << (o == Outcome::Hung ? "EmbreeDevice::occluded never returned"
                                                           : "EmbreeDevice::occluded found nothing in the way");
}

TEST(EmbreeOcclusion, PeabodysCameraQueriesReturnWhateverTheStackHolds) {
    const Outcome o = query_on_poisoned_stack([](Scene& s, RayPacket& rays, const LaneMask& valid) {
        s.device.intersect(valid, rays);
        int hits = 0;
        for (int l = 0; l < kPacketWidth; ++l) hits += rays.inst[l] != kNoHit;
        return hits > 0;
    });
    EXPECT_EQ(o, Outcome::Returned);
}

// What the documentation says of this Embree: with its AVX-512 kernels, the
// coherent query never returns on this stack. When an update of Embree
// fixes it, this test fails, to have docs/rendering.md and the benchmark's
// list of variants revisited.
TEST(EmbreeOcclusion, TheDocumentedBugIsStillThere) {
    const EmbreeBuild build = embree_build();
    if (build.isa != "AVX512") GTEST_SKIP() << "Embree uses its " << build.isa << " kernels here, which are not affected";
    if (build.version != "3.13.5") GTEST_SKIP() << "Embree " << build.version << " is not the version the bug was found in";
    const Outcome o = query_on_poisoned_stack([](Scene& s, RayPacket& rays, const LaneMask& valid) {
        RTCIntersectContext ctx;
        rtcInitIntersectContext(&ctx);
        ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
        rtcOccluded16(valid.lane, s.device.raw_scene(0), &ctx, reinterpret_cast<RTCRay16*>(&rays));
        return true;
    });
    EXPECT_EQ(o, Outcome::Hung) << "coherent rtcOccluded16 returned: this Embree no longer has the bug";
}

}  // namespace
