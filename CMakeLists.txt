cmake_minimum_required(VERSION 3.25)
project(peabody VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(PEABODY_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(PEABODY_BUILD_TESTS "Build the tests" ON)
option(PEABODY_BUILD_BENCH "Build the benchmarks" ON)

# Dependencies: Debian 12 packages only (scripts/install-deps installs them).
find_package(Imath 3 REQUIRED CONFIG)
find_package(fmt REQUIRED CONFIG)
find_package(nlohmann_json 3 REQUIRED CONFIG)
find_package(CLI11 2 REQUIRED CONFIG)
# fast_float ships headers only, without a CMake package in Debian 12.
find_path(FAST_FLOAT_INCLUDE_DIR fast_float/fast_float.h REQUIRED)
add_library(fast_float INTERFACE)
target_include_directories(fast_float SYSTEM INTERFACE ${FAST_FLOAT_INCLUDE_DIR})

# Warnings and sanitizers as interface targets, linked by every project target.
add_library(peabody_warnings INTERFACE)
target_compile_options(peabody_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wno-unused-parameter
  # g++ 12 reports false -Wrestrict on std::string concatenation (GCC bug 105329).
  $<$<CXX_COMPILER_ID:GNU>:-Wno-restrict>)
add_library(peabody_sanitize INTERFACE)
if(PEABODY_SANITIZE)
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

add_executable(peabody ${PROJECT_SOURCE_DIR}/apps/peabody/main.cpp)
file(GLOB PEABODY_APP_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/apps/peabody/*.cpp)
target_sources(peabody PRIVATE ${PEABODY_APP_SOURCES})
target_link_libraries(peabody PRIVATE peabody_core CLI11::CLI11 peabody_warnings)

if(PEABODY_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(PEABODY_BUILD_BENCH)
  add_subdirectory(bench)
endif()
