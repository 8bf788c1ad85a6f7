cmake_minimum_required(VERSION 3.25)
project(peabody VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# The libraries are linked into the executable and into the imaging module
# (a shared object), so they are compiled position-independent.
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
include(GNUInstallDirs)

option(PEABODY_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(PEABODY_BUILD_TESTS "Build the tests" ON)
option(PEABODY_BUILD_BENCH "Build the benchmarks" ON)
option(PEABODY_FUZZ "Build only the libraries and the libFuzzer targets in fuzz/ (clang; implies ASan+UBSan)" OFF)

# Dependencies: Debian 12 packages only (scripts/install-deps installs them).
find_package(Imath 3 REQUIRED CONFIG)
find_package(fmt REQUIRED CONFIG)
find_package(nlohmann_json 3 REQUIRED CONFIG)
find_package(CLI11 2 REQUIRED CONFIG)
# fast_float ships headers only, without a CMake package in Debian 12.
find_path(FAST_FLOAT_INCLUDE_DIR fast_float/fast_float.h REQUIRED)
add_library(fast_float INTERFACE)
target_include_directories(fast_float SYSTEM INTERFACE ${FAST_FLOAT_INCLUDE_DIR})
# The renderer's libraries (src/render only).
find_package(embree 3 REQUIRED CONFIG)
find_package(OpenImageIO 2.4 REQUIRED CONFIG)
# Debian 12 installs its package file straight into /usr/share/cmake.
find_package(OpenColorIO 2 REQUIRED CONFIG PATHS /usr/share/cmake)
find_package(TBB REQUIRED CONFIG)
# Google Highway: the renderer's SIMD kernels, compiled for several
# instruction sets and chosen at run time (src/render/render_kernels.h).
find_package(hwy 1 REQUIRED CONFIG)
# Two Debian 12 package files name include folders that do not exist:
# OpenImageIO's names /usr/include/opencv4 (its optional OpenCV support) and
# OpenColorIO's, installed outside its prefix, computes "/include". Drop such
# folders rather than install OpenCV for nothing.
function(peabody_drop_missing_includes target)
  get_target_property(_includes ${target} INTERFACE_INCLUDE_DIRECTORIES)
  set(_existing)
  foreach(_dir IN LISTS _includes)
    if(EXISTS "${_dir}")
      list(APPEND _existing "${_dir}")
    endif()
  endforeach()
  set_target_properties(${target} PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${_existing}")
endfunction()
peabody_drop_missing_includes(OpenImageIO::OpenImageIO)
peabody_drop_missing_includes(OpenColorIO::OpenColorIO)

# Warnings and sanitizers as interface targets, linked by every project target.
add_library(peabody_warnings INTERFACE)
target_compile_options(peabody_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wno-unused-parameter
  # g++ 12 reports false -Wrestrict on std::string concatenation (GCC bug 105329).
  $<$<CXX_COMPILER_ID:GNU>:-Wno-restrict>)
add_library(peabody_sanitize INTERFACE)
if(PEABODY_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "PEABODY_FUZZ needs clang for libFuzzer: configure with CXX=clang++ (scripts/fuzz does)")
  endif()
  # Coverage instrumentation for libFuzzer on every library; the fuzz targets
  # link the fuzzer runtime itself (fuzz/CMakeLists.txt).
  target_compile_options(peabody_sanitize INTERFACE -fsanitize=fuzzer-no-link,address,undefined
    -fno-sanitize-recover=all -fno-omit-frame-pointer -g -O1)
  target_link_options(peabody_sanitize INTERFACE -fsanitize=address,undefined)
elseif(PEABODY_SANITIZE)
  target_compile_options(peabody_sanitize INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  target_link_options(peabody_sanitize INTERFACE -fsanitize=address,undefined)
endif()

# The language core: text -> scene description -> posed scene. Links no
# renderer library.
file(GLOB PEABODY_CORE_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/core/*.cpp)
add_library(peabody_core STATIC ${PEABODY_CORE_SOURCES})
target_include_directories(peabody_core PUBLIC ${PROJECT_SOURCE_DIR}/src ${PROJECT_BINARY_DIR}/generated)
# The sanitizer flags are PUBLIC so that everything linking the core is
# instrumented alike.
target_link_libraries(peabody_core
  PUBLIC Imath::Imath fmt::fmt nlohmann_json::nlohmann_json peabody_sanitize
  PRIVATE fast_float peabody_warnings)
configure_file(${PROJECT_SOURCE_DIR}/src/core/version.h.in ${PROJECT_BINARY_DIR}/generated/core/version.h @ONLY)

# Motion evaluation: scene description + time -> posed scene. Links only the core.
file(GLOB PEABODY_MOTION_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/motion/*.cpp)
add_library(peabody_motion STATIC ${PEABODY_MOTION_SOURCES})
target_link_libraries(peabody_motion PUBLIC peabody_core PRIVATE peabody_warnings)

# The renderer: a shot (a scene, its animation and the render settings,
# shot_renderer.h) posed at each frame's time -> Embree scene -> pixels ->
# files. It reads the scene description and the motions (peabody_motion) to
# pose each frame, but no language text; the OpenColorIO config it falls back
# on is compiled in, so a binary works wherever it is copied.
file(GLOB PEABODY_RENDER_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/render/*.cpp)
add_library(peabody_render STATIC ${PEABODY_RENDER_SOURCES})
file(READ ${PROJECT_SOURCE_DIR}/src/render/ocio/config.ocio PEABODY_OCIO_CONFIG)
configure_file(${PROJECT_SOURCE_DIR}/src/render/builtin_ocio_config.h.in
  ${PROJECT_BINARY_DIR}/generated/render/builtin_ocio_config.h @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/render/ocio/config.ocio)
# Embree is private: src/render/embree_device.cpp alone includes it.
target_link_libraries(peabody_render
  PUBLIC peabody_core peabody_motion
  PRIVATE embree hwy::hwy hwy::hwy_contrib OpenImageIO::OpenImageIO OpenColorIO::OpenColorIO TBB::tbb peabody_warnings)

# The SIMD kernels keep every multiply and add apart, as the scalar code
# they are tested against does, so their results do not depend on whether
# the instruction set has fused multiply-add.
set_source_files_properties(${PROJECT_SOURCE_DIR}/src/render/render_kernels.cpp ${PROJECT_SOURCE_DIR}/src/render/hit_kernels.cpp
  PROPERTIES COMPILE_OPTIONS -ffp-contract=off)

# The fuzz tree (build-fuzz, scripts/fuzz) needs nothing beyond the three
# libraries above, all instrumented through peabody_core's peabody_sanitize:
# no app, tests or benchmarks.
if(PEABODY_FUZZ)
  add_subdirectory(fuzz)
  return()
endif()

# The command line, in two parts (apps/peabody/imaging_module.h): the
# `peabody` executable, which parses every command's options and runs those
# that need only the language (check, inspect, fmt, posture, bps, limits),
# and the imaging module it loads for those that read or write images
# (render, contact-sheet, golden, relight), which alone links Embree,
# OpenImageIO, OpenColorIO and TBB.
add_library(peabody_cli STATIC ${PROJECT_SOURCE_DIR}/apps/peabody/cli_common.cpp ${PROJECT_SOURCE_DIR}/apps/peabody/limit_options.cpp
  ${PROJECT_SOURCE_DIR}/apps/peabody/shot_scene.cpp)
# A quote-only include folder, so that apps/peabody/limit_options.h and the
# like never stand in for a system header included with <>.
target_compile_options(peabody_cli PUBLIC "-iquote${PROJECT_SOURCE_DIR}/apps/peabody")
target_link_libraries(peabody_cli PUBLIC peabody_core peabody_motion CLI11::CLI11 PRIVATE peabody_warnings)

file(GLOB PEABODY_IMAGING_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/apps/peabody/imaging/*.cpp)
add_library(peabody_imaging MODULE ${PEABODY_IMAGING_SOURCES})
set_target_properties(peabody_imaging PROPERTIES PREFIX "" OUTPUT_NAME peabody-imaging)
target_link_libraries(peabody_imaging PRIVATE peabody_cli peabody_motion peabody_render TBB::tbb peabody_warnings)
# The module exports its entry point only (--exclude-libs hides what the
# static libraries define), and every symbol it needs must resolve when it is
# linked, not when a user first runs render.
target_link_options(peabody_imaging PRIVATE -Wl,--exclude-libs,ALL $<$<NOT:$<BOOL:${PEABODY_SANITIZE}>>:-Wl,--no-undefined>)
target_precompile_headers(peabody_imaging PRIVATE <CLI/CLI.hpp> <nlohmann/json.hpp> <fmt/format.h> <filesystem> <string> <vector>)

file(GLOB PEABODY_APP_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/apps/peabody/*.cpp)
list(REMOVE_ITEM PEABODY_APP_SOURCES ${PROJECT_SOURCE_DIR}/apps/peabody/cli_common.cpp ${PROJECT_SOURCE_DIR}/apps/peabody/limit_options.cpp
  ${PROJECT_SOURCE_DIR}/apps/peabody/shot_scene.cpp)
add_executable(peabody ${PEABODY_APP_SOURCES})
target_link_libraries(peabody PRIVATE peabody_cli peabody_motion ${CMAKE_DL_LIBS} peabody_warnings)
# Where the installed executable finds the installed module, relative to
# its own folder (beside it in the build tree).
file(RELATIVE_PATH PEABODY_MODULE_DIR "${CMAKE_INSTALL_FULL_BINDIR}" "${CMAKE_INSTALL_FULL_LIBDIR}/peabody")
target_compile_definitions(peabody PRIVATE PEABODY_MODULE_DIR="${PEABODY_MODULE_DIR}")
# Building peabody builds the module it loads.
add_dependencies(peabody peabody_imaging)
if(PEABODY_SANITIZE)
  # AddressSanitizer's built-in options for an executable that dlopens a
  # module (why in the file).
  target_sources(peabody PRIVATE ${PROJECT_SOURCE_DIR}/apps/peabody/sanitizer/asan_default_options.cpp)
endif()
# CLI11 and nlohmann-json are header-only and dominate the command line's
# compile time: parsed once for the target, not once per file (CI time).
target_precompile_headers(peabody PRIVATE <CLI/CLI.hpp> <nlohmann/json.hpp> <fmt/format.h> <filesystem> <string> <vector>)

# Installing (`cmake --install build --prefix DIR`) and packaging (`cpack -G
# DEB` in the build tree, scripts/package): the executable, its imaging
# module, the man page, bash completion, the docs and the shipped scenes.
# Nothing installed reads the source tree: the OpenColorIO config and the
# contact sheets' font are compiled in.
install(TARGETS peabody RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS peabody_imaging LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/peabody)
# The man page gzipped as Debian installs man pages; the completion script
# written by the executable itself, from its own option definitions.
add_custom_command(OUTPUT ${PROJECT_BINARY_DIR}/share/peabody.1.gz
  COMMAND ${CMAKE_COMMAND} -DOUTPUT=${PROJECT_BINARY_DIR}/share/peabody.1.gz
          "-DCOMMAND=gzip;-9n;-c;${PROJECT_SOURCE_DIR}/docs/man/peabody.1" -P ${PROJECT_SOURCE_DIR}/cmake/run_to_file.cmake
  DEPENDS ${PROJECT_SOURCE_DIR}/docs/man/peabody.1 VERBATIM)
add_custom_command(OUTPUT ${PROJECT_BINARY_DIR}/share/completions/peabody
  COMMAND ${CMAKE_COMMAND} -DOUTPUT=${PROJECT_BINARY_DIR}/share/completions/peabody
          "-DCOMMAND=$<TARGET_FILE:peabody>;completion;bash" -P ${PROJECT_SOURCE_DIR}/cmake/run_to_file.cmake
  DEPENDS peabody VERBATIM)
add_custom_target(peabody_share ALL DEPENDS ${PROJECT_BINARY_DIR}/share/peabody.1.gz ${PROJECT_BINARY_DIR}/share/completions/peabody)
install(FILES ${PROJECT_BINARY_DIR}/share/peabody.1.gz DESTINATION ${CMAKE_INSTALL_MANDIR}/man1)
install(FILES ${PROJECT_BINARY_DIR}/share/completions/peabody DESTINATION ${CMAKE_INSTALL_DATADIR}/bash-completion/completions)
install(FILES ${PROJECT_SOURCE_DIR}/README.md DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR} FILES_MATCHING PATTERN "*.md" PATTERN man EXCLUDE)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/scenes/ DESTINATION ${CMAKE_INSTALL_DATADIR}/peabody/scenes)

# The Debian package. Its dependencies are computed from the installed
# binaries by dpkg-shlibdeps (package dpkg-dev), never listed by hand.
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME peabody)
set(CPACK_PACKAGE_CONTACT "peabody developers <peabody@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "renderer for the Peabody articulated-figure language of Jack")
# The long description, without the summary (CPack puts that on the
# Description line) and without leading spaces (CPack indents each line).
set(CPACK_DEBIAN_PACKAGE_DESCRIPTION "peabody reads Peabody environments, figures, psurfs, postures and motion
groups, reports every problem like a compiler, poses every figure through
its joints, evaluates the motions at each frame's time and ray-traces the
frames through Embree into OpenEXR and PNG sequences.")
set(CPACK_DEBIAN_PACKAGE_SECTION graphics)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
# contact-sheet --mp4 runs ffmpeg when it is installed.
set(CPACK_DEBIAN_PACKAGE_SUGGESTS ffmpeg)
include(CPack)

if(PEABODY_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(PEABODY_BUILD_BENCH)
  add_subdirectory(bench)
endif()
