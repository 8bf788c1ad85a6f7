#include "render/embree_build.h"

#include <embree3/rtcore.h>
#include <fmt/format.h>

#include "core/error.h"

namespace peabody {

EmbreeBuild embree_build() {
    RTCDevice device = rtcNewDevice(nullptr);
    if (!device)
        throw Error(
            fmt::format("cannot create an Embree device (error {})", static_cast<int>(rtcGetDeviceError(nullptr))));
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

}  // namespace peabody
