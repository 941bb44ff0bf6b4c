// closing_benchmark: keyframe voting against a map of 100,000 landmarks (target < 1 ms per
// frame: only keyframes whose bounds reach the view frustum are projected), and closing a ring of
// keyframes that own 100,000 landmarks by each method (cycle, pose_graph, constrained).
// Verification time per candidate comes from a real run: run.json timings.mean_ms_per_verification.
#include <benchmark/benchmark.h>

#include <cmath>

#include "slam/closing/loop_closer.h"
#include "slam/loop/keyframe_voting.h"

namespace loopbench {
namespace {

geometry::PinholeCamera Camera() { return geometry::PinholeCamera::FromHorizontalFov(320, 240, 66); }

// `num_keyframes` keyframes on a circle of radius 10 m looking outward at a wall 4 m away, each
// owning landmarks_per_keyframe points spread over its view (a 63 m loop driven once).
odometry::GlobalMap CircleMap(int num_keyframes, int landmarks_per_keyframe) {
  odometry::GlobalMap map;
  std::int64_t id = 0;
  for (int k = 0; k < num_keyframes; ++k) {
    const double a = 2 * M_PI * k / num_keyframes;
    const Eigen::Vector3d z(std::cos(a), 0, std::sin(a)), y(0, 1, 0);
    Eigen::Matrix3d rotation;
    rotation << y.cross(z), y, z;
    odometry::Keyframe keyframe;
    keyframe.keyframe_index = k;
    keyframe.frame_index = 3 * k;
    keyframe.timestamp_ns = std::int64_t{300'000'000} * k;
    keyframe.world_from_cam = geometry::Rigid3d(rotation, 10 * z);
    std::vector<odometry::Landmark> landmarks;
    for (int i = 0; i < landmarks_per_keyframe; ++i) {
      odometry::Landmark landmark;
      landmark.id = id++;
      landmark.keyframe_index = k;
      const double u = -1.2 + 2.4 * ((i * 37) % landmarks_per_keyframe) / landmarks_per_keyframe;
      const double v = -0.9 + 1.8 * ((i * 53) % landmarks_per_keyframe) / landmarks_per_keyframe;
      landmark.point_in_world = keyframe.world_from_cam * Eigen::Vector3d(u, v, 4.0);
      keyframe.landmark_ids.push_back(landmark.id);
      keyframe.corners_px.emplace_back(0.f, 0.f);
      landmarks.push_back(landmark);
    }
    map.AddLandmarks(landmarks);
    map.AddKeyframe(std::move(keyframe));
  }
  return map;
}

void BM_Vote(benchmark::State& state) {
  const int landmarks = static_cast<int>(state.range(0));
  const int keyframes = 1000;
  const odometry::GlobalMap map = CircleMap(keyframes, landmarks / keyframes);
  loop::KeyframeVoter voter(loop::VoteOptions{}, Camera());
  int frame = 0;
  for (auto _ : state) {
    // Poses around the loop, between keyframes, so each call sees a different part of the map.
    const auto& keyframe = map.keyframes()[static_cast<size_t>((frame * 7) % keyframes)];
    geometry::Rigid3d pose = keyframe.world_from_cam;
    pose.translation += Eigen::Vector3d(0.03, 0.01, -0.02);
    benchmark::DoNotOptimize(voter.Vote(map, pose, keyframe.timestamp_ns + 60'000'000'000));
    ++frame;
  }
  state.counters["landmarks"] = static_cast<double>(map.landmarks().size());
}
BENCHMARK(BM_Vote)->Arg(10'000)->Arg(100'000)->Unit(benchmark::kMicrosecond);

void BM_CloseLoop(benchmark::State& state, const char* method) {
  const int keyframes = static_cast<int>(state.range(0));
  const odometry::GlobalMap original = CircleMap(keyframes, 100'000 / keyframes);
  closing::ClosingOptions options;
  options.method = method;
  const geometry::Rigid3d vo = original.keyframes().back().world_from_cam;
  geometry::Rigid3d loop = vo;
  loop.translation += Eigen::Vector3d(0.2, 0.0, -0.1);
  loop.rotation = loop.rotation * Eigen::Quaterniond(Eigen::AngleAxisd(0.02, Eigen::Vector3d::UnitY()));
  for (auto _ : state) {
    state.PauseTiming();
    odometry::GlobalMap map = original;
    state.ResumeTiming();
    benchmark::DoNotOptimize(closing::CloseLoop(&map, 0, vo, loop, options));
  }
}
BENCHMARK_CAPTURE(BM_CloseLoop, cycle, "cycle")->Arg(100)->Arg(500)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_CloseLoop, pose_graph, "pose_graph")->Arg(100)->Arg(500)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_CloseLoop, constrained, "constrained")->Arg(100)->Arg(500)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace loopbench

BENCHMARK_MAIN();
