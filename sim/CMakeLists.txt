# sim links slam/geometry and slam/io; nothing in slam or eval links sim.
loopbench_library(NAME loopbench_sim_scene ALIAS loopbench::sim_scene DIR ${CMAKE_CURRENT_SOURCE_DIR}/scene
                  DEPS loopbench::slam_io assimp::assimp opencv_imgproc)
loopbench_library(NAME loopbench_sim_trajectory ALIAS loopbench::sim_trajectory DIR ${CMAKE_CURRENT_SOURCE_DIR}/trajectory
                  DEPS loopbench::slam_io)
loopbench_library(NAME loopbench_sim_sensor ALIAS loopbench::sim_sensor DIR ${CMAKE_CURRENT_SOURCE_DIR}/sensor
                  DEPS loopbench::slam_io opencv_core opencv_imgproc)
loopbench_library(NAME loopbench_sim_render ALIAS loopbench::sim_render DIR ${CMAKE_CURRENT_SOURCE_DIR}/render
                  DEPS loopbench::sim_scene embree TBB::tbb opencv_imgproc)
loopbench_library(NAME loopbench_sim_tools ALIAS loopbench::sim_tools DIR ${CMAKE_CURRENT_SOURCE_DIR}/tools
                  DEPS loopbench::sim_render loopbench::sim_sensor loopbench::sim_trajectory CLI11::CLI11)

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/tools/loopbench_sim_main.cc)
add_executable(loopbench-sim ${CMAKE_CURRENT_SOURCE_DIR}/tools/loopbench_sim_main.cc)
target_link_libraries(loopbench-sim PRIVATE loopbench::sim_tools loopbench_warnings)
endif()

# The renderer's inner loops (shading in sim/render, texture sampling in sim/scene) with AVX2
# when both the compiler and the build machine have it (CI builds and runs on the same machine
# type). -ffp-contract=off: no fused multiply-adds behind the code's back, so every expression
# rounds as written and these targets give the bits of the SSE2 build; inline header code
# compiled into other targets without these flags then agrees with them too.
include(CheckCXXSourceRuns)
include(CMakePushCheckState)
cmake_push_check_state(RESET)
set(CMAKE_REQUIRED_FLAGS "-mavx2 -mfma")
check_cxx_source_runs([=[
#include <immintrin.h>
int main() {
  if (!__builtin_cpu_supports("avx2") || !__builtin_cpu_supports("fma")) return 1;
  volatile int seed = 3;
  const __m256i x = _mm256_add_epi32(_mm256_set1_epi32(seed), _mm256_set1_epi32(1));
  return _mm256_extract_epi32(x, 5) == 4 ? 0 : 1;
}
]=] LOOPBENCH_SIM_HAVE_AVX2)
cmake_pop_check_state()
option(LOOPBENCH_SIM_AVX2 "compile the sim renderer with AVX2 where the build machine runs it" ON)
# On top of AVX2, the 16-lane shading, texture sampling and ray generation (one zmm register
# per Embree packet) where the build machine has AVX-512 F/BW/DQ/VL. Same operations lane by
# lane, so the same bits as the AVX2 and SSE2 builds.
cmake_push_check_state(RESET)
set(CMAKE_REQUIRED_FLAGS "-mavx2 -mfma -mavx512f -mavx512bw -mavx512dq -mavx512vl")
check_cxx_source_runs([=[
#include <immintrin.h>
int main() {
  if (!__builtin_cpu_supports("avx512f") || !__builtin_cpu_supports("avx512bw") ||
      !__builtin_cpu_supports("avx512dq") || !__builtin_cpu_supports("avx512vl")) return 1;
  volatile int seed = 3;
  const __m512i x = _mm512_add_epi32(_mm512_set1_epi32(seed), _mm512_set1_epi32(1));
  return _mm512_reduce_add_epi32(x) == 64 ? 0 : 1;
}
]=] LOOPBENCH_SIM_HAVE_AVX512)
cmake_pop_check_state()
option(LOOPBENCH_SIM_AVX512 "compile the sim renderer with AVX-512 where the build machine runs it" ON)
if(LOOPBENCH_SIM_AVX2 AND LOOPBENCH_SIM_HAVE_AVX2)
  set(loopbench_sim_simd_flags -mavx2 -mfma -ffp-contract=off)
  if(LOOPBENCH_SIM_AVX512 AND LOOPBENCH_SIM_HAVE_AVX512)
    list(APPEND loopbench_sim_simd_flags -mavx512f -mavx512bw -mavx512dq -mavx512vl)
  endif()
  foreach(target loopbench_sim_render loopbench_sim_scene)
    if(TARGET ${target})
      get_target_property(type ${target} TYPE)
      if(NOT type STREQUAL "INTERFACE_LIBRARY")
        target_compile_options(${target} PRIVATE ${loopbench_sim_simd_flags})
        # Eigen would raise the alignment of its fixed-size types (Quaterniond, Matrix4d...)
        # to the vector width here but not in the targets built without these flags, and
        # the objects cross between them (a Rigid3d in a caller's std::vector): keep SSE2's 16.
        target_compile_definitions(${target} PRIVATE EIGEN_MAX_STATIC_ALIGN_BYTES=16)
      endif()
    endif()
  endforeach()
endif()
