# libFuzzer targets (docs/fuzzing.md), configured only with -DPEABODY_FUZZ=ON
# and clang: the libraries are then compiled with the fuzzer's coverage
# instrumentation, AddressSanitizer and UBSan (peabody_sanitize, top level),
# and each target here links the libFuzzer runtime, which provides main().
# Run them with scripts/fuzz TARGET SECONDS.

# The multi-file scene input the parser and render targets share.
add_library(fuzz_scene_input STATIC scene_input.cpp)
target_link_libraries(fuzz_scene_input PUBLIC peabody_core PRIVATE peabody_warnings)

foreach(target parser psurf_text bps render)
  add_executable(${target}_fuzzer ${target}_fuzzer.cpp)
  target_link_libraries(${target}_fuzzer PRIVATE peabody_core peabody_motion peabody_warnings)
  target_link_options(${target}_fuzzer PRIVATE -fsanitize=fuzzer,address,undefined)
  # build-fuzz/fuzz/parser, .../psurf_text, .../bps, .../render: named as scripts/fuzz names them.
  set_target_properties(${target}_fuzzer PROPERTIES OUTPUT_NAME ${target})
endforeach()
target_link_libraries(parser_fuzzer PRIVATE fuzz_scene_input)
# The renderer's own libraries (Embree, OpenImageIO, OpenColorIO, oneTBB)
# come with it uninstrumented; the fuzzer sets oneTBB's thread count.
target_sources(render_fuzzer PRIVATE render_checks.cpp)
target_link_libraries(render_fuzzer PRIVATE fuzz_scene_input peabody_render TBB::tbb)

# Turns scenes/ into seed inputs (scripts/fuzz); an ordinary program, so it
# links the sanitizers without the fuzzer runtime.
add_executable(seed_tool seed_tool.cpp)
target_link_libraries(seed_tool PRIVATE peabody_core peabody_warnings)
