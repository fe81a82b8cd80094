# Vitreo: Enhanced ChainMail simulation of the vitreous humor, rendered off-screen.
cmake_minimum_required(VERSION 3.25)
project(Vitreo VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()
# RelWithDebInfo defaults to -O2; the ChainMail and image kernels want the vectoriser of -O3.
# -g1 (line tables, no variables): what profilers (perf annotate, cachegrind) and backtraces
# read, at a fraction of the compile time that full -g costs the OpenVDB translation units.
set(CMAKE_CXX_FLAGS_RELWITHDEBINFO "-O3 -g1 -DNDEBUG")

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

option(VITREO_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(VITREO_TESTS "Build the GoogleTest suites (needs libgtest-dev)" ON)
option(VITREO_BENCHMARKS "Build the Google Benchmark executables (needs libbenchmark-dev)" ON)
# Unity builds for the libraries and test suites whose units share most of their headers
# (OpenVDB, Eigen, OpenCV, nlohmann-json, GoogleTest), which dominate their compile time: one
# parse serves several files. Turn it off to rebuild single files while editing.
option(VITREO_FUZZ "Build the libFuzzer targets of tests/fuzz (needs Clang)" OFF)
option(VITREO_UNITY_BUILD "Compile the heavier libraries and test suites as unity builds" ON)
set(VITREO_UNITY_BATCH 6)
function(vitreo_unity target)
  if(VITREO_UNITY_BUILD)
    set_target_properties(${target} PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE ${VITREO_UNITY_BATCH})
  endif()
endfunction()

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_C_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

# --- Dependencies: all Debian 12 packages, found through CMake's config/find modules.
find_path(VITREO_OPENVDB_MODULE_DIR FindOpenVDB.cmake
  PATHS /usr/lib/x86_64-linux-gnu/cmake/OpenVDB /usr/lib/cmake/OpenVDB /usr/local/lib/cmake/OpenVDB
  REQUIRED)
list(APPEND CMAKE_MODULE_PATH ${VITREO_OPENVDB_MODULE_DIR})
find_package(OpenVDB REQUIRED)
find_package(TBB REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(assimp REQUIRED)
# OpenCV's codecs and video I/O are for the tests (independent decoders) and the video module:
# the program's own images go through libpng, libjpeg and OpenEXR (tools/imaging/codecs/).
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs videoio)
find_package(PNG REQUIRED)
find_package(JPEG REQUIRED)
find_package(OpenEXR 3 CONFIG REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(OSMesa REQUIRED IMPORTED_TARGET osmesa)
find_package(OpenGL REQUIRED COMPONENTS OpenGL EGL)
if(VITREO_TESTS)
  find_package(GTest REQUIRED)
endif()
if(VITREO_BENCHMARKS)
  find_package(benchmark REQUIRED)
endif()

# --- Shared compile settings.
add_library(vitreo_warnings INTERFACE)
target_compile_options(vitreo_warnings INTERFACE -Wall -Wextra -Wno-deprecated-declarations
  # GCC 12 reports false -Wrestrict overlaps in inlined std::string concatenation at -O3.
  $<$<CXX_COMPILER_ID:GNU>:-Wno-restrict>)
if(VITREO_SANITIZE)
  target_compile_options(vitreo_warnings INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer
                                                   -fno-sanitize-recover=undefined)
  target_link_options(vitreo_warnings INTERFACE -fsanitize=address,undefined)
endif()


add_subdirectory(core)
add_subdirectory(render)
add_subdirectory(tools)
if(VITREO_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(VITREO_FUZZ)
  enable_testing()
  add_subdirectory(tests/fuzz)
endif()
