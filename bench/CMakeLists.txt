# benchmarks are added by bench/*.cpp
