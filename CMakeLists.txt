cmake_minimum_required(VERSION 3.22)
# C is enabled because PCL's CMake config pulls VTK, which needs MPI's C target.
project(kinsim VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
  set(CMAKE_C_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
endif()

option(KINSIM_BUILD_TESTS "Build the GoogleTest suites" ON)
option(KINSIM_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(KINSIM_FUZZ "Build the libFuzzer targets (clang)" OFF)
if(KINSIM_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
if(KINSIM_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  # Eigen stops trusting malloc's 16-byte alignment under ASan and allocates with its own
  # offset scheme, which Debian's (uninstrumented) PCL does not: memory passed between them
  # would be freed the wrong way. ASan's malloc is 16-byte aligned on x86-64.
  add_compile_definitions(EIGEN_MALLOC_ALREADY_ALIGNED=1)
  add_link_options(-fsanitize=address,undefined)
endif()

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(KinsimHelpers)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(embree 3 REQUIRED)
find_package(TBB REQUIRED)
find_package(assimp REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs video calib3d ximgproc)
# PCL only in the algorithm .cc files that need it (its headers are slow to compile).
find_package(PCL 1.12 REQUIRED COMPONENTS common search kdtree sample_consensus segmentation filters features registration)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Ceres 2 REQUIRED)
# Optional: Open3D (Debian's libopen3d-dev), the fusion bench's reference (apps/open3d_reference.h).
find_package(Open3D QUIET)
find_package(PkgConfig REQUIRED)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)

# Where the binaries find the bundled scenarios unless KINSIM_SCENARIOS says otherwise.
set(KINSIM_SCENARIO_DIR "${CMAKE_CURRENT_SOURCE_DIR}/scenarios")

add_compile_options(-Wall -Wextra -Wno-unused-parameter)
# Same scenario + seed, same numbers from any x86-64 build: GCC would otherwise fuse a * b + c
# into one FMA where -march allows it (x86-64-v3) and not where it does not, and the last bit
# differs. Off, a vectorised loop gives the scalar loop's IEEE results whatever the ISA.
add_compile_options(-ffp-contract=off)
# Our copies of inline library code (Eigen's aligned_malloc, ...) stay ours. Exported, they
# interpose on PCL's own copies: under ASan, or with AVX, Eigen allocates differently from how
# Debian's PCL was built, and PCL freed our allocations (found by ASan in RANSAC).
add_compile_options(-fvisibility=hidden -fvisibility-inlines-hidden)

# Built for baseline x86-64 by default, so that every x86-64 machine that builds kinsim builds
# the same code and gets the same numbers: with -march=x86-64-v3, Eigen's AVX packets change
# the order of its reductions and its FMA intrinsics the rounding, and Scaling Series and ICP
# results move (pose.icp on triangle_planar). -DKINSIM_MARCH=x86-64-v3 (or auto: v3 where this
# machine runs it) is faster in the per-pixel noise loops, but its numbers are its own: the
# committed baseline and frame digests are the default build's.
set(KINSIM_MARCH "" CACHE STRING "-march for kinsim's own code: empty (baseline x86-64, the default), auto, or a value such as x86-64-v3")
if(KINSIM_MARCH STREQUAL "auto")
  include(CheckCXXSourceRuns)
  set(CMAKE_REQUIRED_FLAGS "-march=x86-64-v3")
  check_cxx_source_runs("#include <immintrin.h>
    int main() { __m256 a = _mm256_set1_ps(1.f); a = _mm256_fmadd_ps(a, a, a); return _mm256_cvtss_f32(a) == 2.f ? 0 : 1; }"
    KINSIM_HAS_X86_64_V3)
  unset(CMAKE_REQUIRED_FLAGS)
  set(KINSIM_MARCH_FLAG "")
  if(KINSIM_HAS_X86_64_V3)
    set(KINSIM_MARCH_FLAG "x86-64-v3")
  endif()
else()
  set(KINSIM_MARCH_FLAG "${KINSIM_MARCH}")
endif()
if(KINSIM_MARCH_FLAG)
  add_compile_options(-march=${KINSIM_MARCH_FLAG})
  # PCL's Debian libraries are built for baseline x86-64, where Eigen aligns to 16 bytes; AVX
  # would make it 32 and change the layout of every Eigen member shared with them (heap
  # corruption in PCL code). Keep Eigen's alignment at 16 while using AVX instructions.
  add_compile_definitions(EIGEN_MAX_ALIGN_BYTES=16 EIGEN_MAX_STATIC_ALIGN_BYTES=16)
endif()

add_subdirectory(core)
add_subdirectory(sim)
add_subdirectory(algorithms)
add_subdirectory(metrics)
add_subdirectory(reports)
add_subdirectory(apps)
if(KINSIM_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

if(KINSIM_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
