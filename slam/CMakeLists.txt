loopbench_library(NAME loopbench_slam_geometry ALIAS loopbench::slam_geometry DIR ${CMAKE_CURRENT_SOURCE_DIR}/geometry
                  DEPS Eigen3::Eigen)
loopbench_library(NAME loopbench_slam_io ALIAS loopbench::slam_io DIR ${CMAKE_CURRENT_SOURCE_DIR}/io
                  DEPS loopbench::slam_geometry opencv_core opencv_imgcodecs OpenEXR::OpenEXR nlohmann_json::nlohmann_json)
# The SLAM core, in link order features <- odometry <- loop <- closing <- pipeline (DESIGN.md).
loopbench_library(NAME loopbench_slam_features ALIAS loopbench::slam_features DIR ${CMAKE_CURRENT_SOURCE_DIR}/features
                  DEPS loopbench::slam_io opencv_imgproc opencv_video opencv_features2d)
loopbench_library(NAME loopbench_slam_odometry ALIAS loopbench::slam_odometry DIR ${CMAKE_CURRENT_SOURCE_DIR}/odometry
                  DEPS loopbench::slam_features opencv_calib3d Ceres::ceres)
loopbench_library(NAME loopbench_slam_loop ALIAS loopbench::slam_loop DIR ${CMAKE_CURRENT_SOURCE_DIR}/loop
                  DEPS loopbench::slam_odometry opencv_features2d opencv_calib3d TBB::tbb)
# The descriptor's gradient rows vectorise only when the compiler may evaluate both sides of a
# select and inline sqrt without errno. Neither flag changes a computed value (no reassociation,
# no contraction): the descriptors keep their bits, as the Table I outputs show.
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/loop/circle_descriptor.cc
                            PROPERTIES COMPILE_OPTIONS "-fno-trapping-math;-fno-math-errno")
loopbench_library(NAME loopbench_slam_closing ALIAS loopbench::slam_closing DIR ${CMAKE_CURRENT_SOURCE_DIR}/closing
                  DEPS loopbench::slam_loop Ceres::ceres)
loopbench_library(NAME loopbench_slam_pipeline ALIAS loopbench::slam_pipeline DIR ${CMAKE_CURRENT_SOURCE_DIR}/pipeline
                  DEPS loopbench::slam_closing TBB::tbb)

# loopbench-slam: every .cc in tools/ goes into the executable itself (not a static library), so
# that each subcommand's file registers itself (slam/tools/command_registry.h) without being dropped by the linker.
file(GLOB slam_tool_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tools/*.cc)
if(slam_tool_sources)
  add_executable(loopbench-slam ${slam_tool_sources})
  target_link_libraries(loopbench-slam PRIVATE loopbench::slam_pipeline CLI11::CLI11 loopbench_warnings)
endif()

if(LOOPBENCH_BUILD_BENCHMARKS)
  # appearance_benchmark: inverted-index queries at 1k/10k/100k images, vocabulary load,
  # Smith-Waterman on 2000 x 2000 (issue 7).
  add_executable(appearance_benchmark ${CMAKE_CURRENT_SOURCE_DIR}/loop/appearance_benchmark_main.cc)
  target_link_libraries(appearance_benchmark PRIVATE loopbench::slam_loop benchmark::benchmark loopbench_warnings)
  target_compile_definitions(appearance_benchmark PRIVATE LOOPBENCH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  # closing_benchmark: voting against 10k/100k landmarks, closing a ring by each method (issue 6).
  add_executable(closing_benchmark ${CMAKE_CURRENT_SOURCE_DIR}/closing/closing_benchmark_main.cc)
  target_link_libraries(closing_benchmark PRIVATE loopbench::slam_closing loopbench::slam_loop benchmark::benchmark
                        loopbench_warnings)
endif()
