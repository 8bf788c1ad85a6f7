// Re-committing an instance-only top level, as every frame of a sequence does
// (src/render/embree_scene.cpp): which Embree build quality rebuilds it
// fastest. One small bottom-level scene instanced N times; each iteration
// moves every instance and re-commits the scene.
//
// The baseline is RTC_BUILD_QUALITY_LOW (the Morton builder, the one that
// sounds fast); the summary line is its time over MEDIUM's (the binned SAH
// builder, which peabody uses), at 102 instances:
//   top_level: low_over_medium=R
// R > 1: medium is faster.
#include <embree3/rtcore.h>

#include <cstdio>
#include <string>
#include <vector>

#include "summary_reporter.h"

namespace {

struct Device {
    RTCDevice device = rtcNewDevice(nullptr);
    RTCScene blas = nullptr;
    Device() {
        blas = rtcNewScene(device);
        RTCGeometry tri = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
        auto* v = static_cast<float*>(
            rtcSetNewGeometryBuffer(tri, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), 3));
        const float corners[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
        std::copy(corners, corners + 9, v);
        auto* idx = static_cast<unsigned*>(
            rtcSetNewGeometryBuffer(tri, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), 1));
        idx[0] = 0, idx[1] = 1, idx[2] = 2;
        rtcCommitGeometry(tri);
        rtcAttachGeometry(blas, tri);
        rtcReleaseGeometry(tri);
        rtcCommitScene(blas);
    }
    ~Device() {
        rtcReleaseScene(blas);
        rtcReleaseDevice(device);
    }
};

void place(RTCGeometry g, int i, int frame) {
    const float m[12] = {1, 0, 0, 0, 1, 0, 0, 0, 1, static_cast<float>(i), static_cast<float>(frame % 7), 0};
    rtcSetGeometryTransform(g, 0, RTC_FORMAT_FLOAT3X4_COLUMN_MAJOR, m);
    rtcCommitGeometry(g);
}

void bench_recommit(benchmark::State& state, RTCBuildQuality quality) {
    static Device d;
    const int n = static_cast<int>(state.range(0));
    RTCScene top = rtcNewScene(d.device);
    rtcSetSceneFlags(top, RTC_SCENE_FLAG_DYNAMIC);
    rtcSetSceneBuildQuality(top, quality);
    std::vector<RTCGeometry> instances;
    for (int i = 0; i < n; ++i) {
        RTCGeometry g = rtcNewGeometry(d.device, RTC_GEOMETRY_TYPE_INSTANCE);
        rtcSetGeometryInstancedScene(g, d.blas);
        place(g, i, 0);
        rtcAttachGeometry(top, g);
        instances.push_back(g);
    }
    rtcCommitScene(top);
    int frame = 0;
    for (auto _ : state) {
        ++frame;
        for (int i = 0; i < n; ++i) place(instances[static_cast<size_t>(i)], i, frame);
        rtcCommitScene(top);
    }
    for (RTCGeometry g : instances) rtcReleaseGeometry(g);
    rtcReleaseScene(top);
}

// The shared reporter keys medians by function name; these benchmarks differ
// by argument too.
class Reporter : public peabody::bench::SummaryReporter {
public:
    void ReportRuns(const std::vector<Run>& runs) override {
        for (const Run& run : runs)
            if (run.aggregate_name == "median" && !run.error_occurred)
                median_by_arg[run.run_name.function_name + "/" + run.run_name.args] =
                    run.GetAdjustedRealTime() / benchmark::GetTimeUnitMultiplier(run.time_unit);
        SummaryReporter::ReportRuns(runs);
    }
    std::map<std::string, double> median_by_arg;  // "bench_recommit/low/102" -> seconds
};

}  // namespace

BENCHMARK_CAPTURE(bench_recommit, low, RTC_BUILD_QUALITY_LOW)
    ->Arg(21)->Arg(102)->Arg(1000)->Arg(10000)->Unit(benchmark::kMicrosecond)->Repetitions(5)->ReportAggregatesOnly(true);
BENCHMARK_CAPTURE(bench_recommit, medium, RTC_BUILD_QUALITY_MEDIUM)
    ->Arg(21)->Arg(102)->Arg(1000)->Arg(10000)->Unit(benchmark::kMicrosecond)->Repetitions(5)->ReportAggregatesOnly(true);

int main(int argc, char** argv) {
    benchmark::Initialize(&argc, argv);
    Reporter reporter;
    benchmark::RunSpecifiedBenchmarks(&reporter);
    benchmark::Shutdown();
    double ratio = 0;
    for (int n : {21, 102, 1000, 10000}) {
        const auto low = reporter.median_by_arg.find("bench_recommit/low/" + std::to_string(n));
        const auto medium = reporter.median_by_arg.find("bench_recommit/medium/" + std::to_string(n));
        if (low == reporter.median_by_arg.end() || medium == reporter.median_by_arg.end()) continue;
        std::printf("%5d instances: low %.1f us, medium %.1f us, low/medium %.2f\n", n, low->second * 1e6,
                    medium->second * 1e6, low->second / medium->second);
        if (n == 102) ratio = low->second / medium->second;
    }
    std::printf("top_level: low_over_medium=%.2f\n", ratio);
    return ratio > 0 ? 0 : 1;
}
