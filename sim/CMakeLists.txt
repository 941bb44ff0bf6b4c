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
if(LOOPBENCH_SIM_AVX2 AND LOOPBENCH_SIM_HAVE_AVX2)
  foreach(target loopbench_sim_render loopbench_sim_scene)
    if(TARGET ${target})
      get_target_property(type ${target} TYPE)
      if(NOT type STREQUAL "INTERFACE_LIBRARY")
        target_compile_options(${target} PRIVATE -mavx2 -mfma -ffp-contract=off)
      endif()
    endif()
  endforeach()
endif()
