# Benchmarks (Google Benchmark): one executable per bench/*_bench.cpp, all
# built by the `bench` target. Run them through scripts/bench, which builds a
# Release tree and prints the ratios the targets are stated in.
find_package(benchmark REQUIRED)
# The reference loader the psurf text parser is measured against.
find_package(tinyobjloader REQUIRED)

add_custom_target(bench)
file(GLOB PEABODY_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cpp)
foreach(source ${PEABODY_BENCH_SOURCES})
  get_filename_component(name ${source} NAME_WE)
  add_executable(${name} ${source})
  # Embree itself: the baselines trace with its own calls.
  target_link_libraries(${name} PRIVATE peabody_core peabody_motion peabody_render embree TBB::tbb benchmark::benchmark tinyobjloader::tinyobjloader peabody_warnings)
  # Shipped scenes a benchmark renders (the sequence benchmark's demo shot).
  target_compile_definitions(${name} PRIVATE PEABODY_SCENES="${PROJECT_SOURCE_DIR}/scenes")
  # The startup benchmark runs the peabody executable itself.
  target_compile_definitions(${name} PRIVATE PEABODY_EXE="$<TARGET_FILE:peabody>")
  add_dependencies(${name} peabody)
  add_dependencies(bench ${name})
endforeach()

# The shot benchmark (scripts/bench shot) also has the scene it generates and
# the minimal Embree renderer it is measured against, which links Embree
# directly, and reads peabody's PNGs back through OpenImageIO. It runs the
# peabody executable, which loads the imaging module for `render`: both are
# built with it.
target_sources(shot_bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/shot_scene.cpp ${CMAKE_CURRENT_SOURCE_DIR}/minimal_embree.cpp)
target_link_libraries(shot_bench PRIVATE embree OpenImageIO::OpenImageIO)
add_dependencies(shot_bench peabody peabody_imaging)
