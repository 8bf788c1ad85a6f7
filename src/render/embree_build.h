// Which Embree renders here, and with which of its kernels: with peabody's
// version, what decides whether two renders of the same scene and settings
// can be bit-identical (docs/golden.md "Exact or within thresholds").
// Embree carries kernels for several instruction sets and picks the widest
// the CPU has; the kernels for different sets round differently, as do
// glibc's maths functions, which pick FMA variants on the same CPUs.
#pragma once

#include <string>

namespace peabody {

struct EmbreeBuild {
    std::string version;  // "3.13.5": the library loaded, not the headers
    std::string isa;      // one of kEmbreeIsas
};

// Every value EmbreeBuild::isa takes, widest first.
inline constexpr const char* kEmbreeIsas[] = {"AVX512", "AVX2", "AVX", "SSE4.2", "SSE2"};

// Creates an Embree device to ask it. Throws an Error when no
// device can be created.
EmbreeBuild embree_build();

}  // namespace peabody
