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

# The shot benchmark (scripts/bench shot), in two executables. The minimal
# Embree renderer it measures peabody against, `minimal_embree`, runs as a
# process of its own, so it links only what such a renderer needs: the
# language and motion libraries for the scene and its poses, Embree and TBB;
# not OpenImageIO and OpenColorIO, whose 260 shared libraries took about 1.1 s
# to load at every start here. Not a benchmark itself (no *_bench.cpp), it is
# built as shot_bench's dependency. shot_bench generates the scene, runs and
# times both renderers, and reads their frames back with OpenImageIO to
# check them. It runs the peabody executable, which loads the imaging module
# for `render`: both are built with it.
add_executable(minimal_embree ${CMAKE_CURRENT_SOURCE_DIR}/minimal_embree_main.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/minimal_embree.cpp)
target_link_libraries(minimal_embree PRIVATE peabody_core peabody_motion embree TBB::tbb peabody_warnings)
add_executable(shot_bench ${CMAKE_CURRENT_SOURCE_DIR}/shot_bench.cpp ${CMAKE_CURRENT_SOURCE_DIR}/shot_scene.cpp)
target_link_libraries(shot_bench PRIVATE fmt::fmt OpenImageIO::OpenImageIO TBB::tbb peabody_warnings)
# GNU time measures each renderer's peak RSS (shot_bench.cpp says why);
# without it shot_bench still builds and stops at once when run.
find_program(PEABODY_GNU_TIME time)
target_compile_definitions(shot_bench PRIVATE PEABODY_EXE="$<TARGET_FILE:peabody>"
  MINIMAL_EMBREE_EXE="$<TARGET_FILE:minimal_embree>" PEABODY_GNU_TIME="${PEABODY_GNU_TIME}")
add_dependencies(shot_bench minimal_embree peabody peabody_imaging)
add_dependencies(bench shot_bench)
