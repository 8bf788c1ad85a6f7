find_package(GTest REQUIRED)
include(GoogleTest)

# Test data (scenes and inputs) are found through this definition, never
# through anything outside the project: everything a test reads lives here.
set(PEABODY_TEST_DATA ${PROJECT_SOURCE_DIR}/tests/data)
set(PEABODY_SCENES ${PROJECT_SOURCE_DIR}/scenes)
set(PEABODY_GOLDEN ${PROJECT_SOURCE_DIR}/golden)

# The helpers every test shares, compiled once rather than once per test.
add_library(peabody_test_support STATIC ${CMAKE_CURRENT_SOURCE_DIR}/support/test_support.cpp)
target_include_directories(peabody_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(peabody_test_support PUBLIC
  PEABODY_TEST_DATA="${PEABODY_TEST_DATA}"
  PEABODY_SCENES="${PEABODY_SCENES}"
  PEABODY_GOLDEN="${PEABODY_GOLDEN}"
  PEABODY_EXE="$<TARGET_FILE:peabody>")
target_link_libraries(peabody_test_support PUBLIC peabody_core GTest::gtest PRIVATE peabody_warnings)

# One executable per tests/*_test.cpp; each test case becomes a ctest entry.
file(GLOB PEABODY_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
# GoogleTest's headers are parsed once for all of them: the first test owns
# the precompiled header, the others reuse it (same flags, CI time).
set(PEABODY_TEST_PCH_OWNER "")
foreach(source ${PEABODY_TEST_SOURCES})
  get_filename_component(name ${source} NAME_WE)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE peabody_test_support peabody_core peabody_motion peabody_render OpenImageIO::OpenImageIO TBB::tbb GTest::gtest GTest::gtest_main GTest::gmock peabody_warnings)
  if(PEABODY_TEST_PCH_OWNER STREQUAL "")
    target_precompile_headers(${name} PRIVATE <gtest/gtest.h> <fmt/format.h> <filesystem> <string> <vector>)
    set(PEABODY_TEST_PCH_OWNER ${name})
  else()
    target_precompile_headers(${name} REUSE_FROM ${PEABODY_TEST_PCH_OWNER})
  endif()
  # The one test of Embree itself (its coherent occlusion bug) calls it directly.
  if(name STREQUAL "embree_occlusion_test")
    target_link_libraries(${name} PRIVATE embree)
  endif()
  add_dependencies(${name} peabody)
  gtest_discover_tests(${name} TEST_PREFIX "${name}." DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 120)
endforeach()

# A single-node Slurm cluster on localhost renders the demo shot through
# scripts/slurm/render-array.sbatch and must match a local render
# (tests/slurm/slurm_cluster_test.sh). Exit 77 = skipped: Slurm is not
# installed, or this machine cannot run the cluster (not root, a daemon exits
# at start); the reason on its output line "SKIPPED: ..." (scripts/list-skips).
# Serial: it starts daemons and its tasks use every core.
add_test(NAME slurm.render_array
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm/slurm_cluster_test.sh $<TARGET_FILE:peabody> ${PROJECT_SOURCE_DIR})
set_tests_properties(slurm.render_array PROPERTIES
  SKIP_RETURN_CODE 77
  TIMEOUT 600
  RUN_SERIAL TRUE
  LABELS slurm)

# The man page docs/man/peabody.1 describes every subcommand and every flag
# that `peabody SUB --help` shows (with the default the help shows), no flag
# the help does not show, and formats without a groff warning
# (tests/man/man_page_test.sh names each one missing). Exit 77 = skipped:
# groff is not installed (the flags were still checked).
add_test(NAME man.every_flag
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/man/man_page_test.sh $<TARGET_FILE:peabody> ${PROJECT_SOURCE_DIR}/docs/man/peabody.1)
set_tests_properties(man.every_flag PROPERTIES
  SKIP_RETURN_CODE 77
  TIMEOUT 60
  LABELS man)

# The project's docs explain every convention and decision in its own words
# (docs/conventions.md): no file of the source tree may name the private
# specification notes instead. git grep over the tracked files, or grep -r
# outside .git and build folders when the tree is not a git checkout.
add_test(NAME docs.no_private_spec_names
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/no_private_spec_names.sh ${PROJECT_SOURCE_DIR})
set_tests_properties(docs.no_private_spec_names PROPERTIES TIMEOUT 60 LABELS docs)

# `cmake --install` into a temporary prefix, then the installed peabody used
# outside the source tree: check and render a scene, the language commands
# loading no image library, the man page and bash completion installed, and
# a clear error when the image module is missing (tests/install/install_test.sh).
add_test(NAME install.outside_the_source_tree
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install/install_test.sh ${CMAKE_COMMAND} ${PROJECT_BINARY_DIR} ${PEABODY_TEST_DATA}/install)
set_tests_properties(install.outside_the_source_tree PROPERTIES TIMEOUT 120 LABELS install)

# AddressSanitizer builds only: the executable, which dlopens its image
# module, must keep the sanitizer runtime from guessing dynamic TLS ranges,
# which crashed LeakSanitizer's tracer at exit (tests/sanitizer/dynamic_tls_test.sh).
if(PEABODY_SANITIZE)
  add_test(NAME sanitizer.dynamic_tls_of_the_module
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/sanitizer/dynamic_tls_test.sh $<TARGET_FILE:peabody> ${PROJECT_SOURCE_DIR}/golden/shadow)
  set_tests_properties(sanitizer.dynamic_tls_of_the_module PROPERTIES TIMEOUT 300 LABELS sanitizer)
endif()
