# Benchmarks (Google Benchmark): one executable per bench/*_bench.cpp, all
# built by the `bench` target. Run them through scripts/bench, which builds a
# Release tree and prints the ratios the targets are stated in.
find_package(benchmark REQUIRED)
# The reference loader the psurf text parser is measured against.
find_package(tinyobjloader REQUIRED)

add_custom_target(bench)
file(GLOB PEABODY_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cpp)
# The shot benchmark links less (below).
list(FILTER PEABODY_BENCH_SOURCES EXCLUDE REGEX "/shot_bench\\.cpp$")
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

# The shot benchmark (scripts/bench shot), with the scene it generates and the
# minimal Embree renderer it measures peabody against, which links Embree
# directly. That renderer runs as a process of this executable, so it links
# only what the renderer needs: the language and motion libraries for the
# scene and its poses, Embree and TBB; not peabody_render, whose OpenImageIO
# and OpenColorIO bring 260 shared libraries that take about half a second to
# load at every start. zlib (for reading peabody's PNGs back) comes with
# OpenEXR's development package. It runs the peabody executable, which loads
# the imaging module for `render`: both are built with it.
find_package(ZLIB REQUIRED)
add_executable(shot_bench ${CMAKE_CURRENT_SOURCE_DIR}/shot_bench.cpp ${CMAKE_CURRENT_SOURCE_DIR}/shot_scene.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/minimal_embree.cpp ${CMAKE_CURRENT_SOURCE_DIR}/png_read.cpp)
target_link_libraries(shot_bench PRIVATE peabody_core peabody_motion embree TBB::tbb ZLIB::ZLIB peabody_warnings)
target_compile_definitions(shot_bench PRIVATE PEABODY_EXE="$<TARGET_FILE:peabody>")
add_dependencies(shot_bench peabody peabody_imaging)
add_dependencies(bench shot_bench)
