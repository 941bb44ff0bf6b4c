// How much the renderer costs over Embree's bare traversal of the same rays, timed in one process
// (std::chrono::steady_clock), for `loopbench-sim bench`.
#pragma once

#include <string>
#include <vector>

#include "sim/render/render_options.h"
#include "sim/scene/scene.h"
#include "slam/geometry/rigid3.h"
#include "slam/geometry/stereo_rig.h"

namespace loopbench::sim {

struct RenderBenchmarkResult {
  RenderOptions options;  // of the full render
  bool grey_radiance = false;  // the full render shaded one channel (StereoRenderer::grey_radiance())
  int width_px = 0, height_px = 0;
  int num_poses = 0;
  int repetitions = 0;
  int num_triangles = 0;
  double build_ms = 0;  // BVH build (once)
  // Median over repetitions of the time per stereo pair (both views):
  double packet_trace_ms = 0;  // (a) the pixel-centre primary rays through rtcIntersect16, storing tfar only
  double render_ms = 0;        // (c) RenderStereo with `options`
  double single_trace_ms = 0;  // (b) the rays of (a) one at a time through rtcIntersect1 (mean)
  // The same medians of (a) and (c) in process CPU time (all threads), less disturbed by other
  // load on the machine than wall time.
  double packet_trace_cpu_ms = 0;
  double render_cpu_ms = 0;
  double hit_fraction = 0;     // of the primary rays in (a), so a scene that misses everything shows
  // Median over repetitions of (c) / (a), each repetition timing (a) and then (c).
  double render_over_packet = 0;
  double RenderOverPacket() const { return render_over_packet; }
  double SingleOverPacket() const { return single_trace_ms / packet_trace_ms; }
};

// Renders every pose `repetitions` times per method (after one warm-up pass each).
// All three use the same tiles in the same order, threads (options.threads) and BVH.
RenderBenchmarkResult RunRenderBenchmark(const Scene& scene, const geometry::StereoRig& rig,
                                         const std::vector<geometry::Rigid3d>& world_from_left_cam,
                                         const RenderOptions& options, int repetitions);

// A few lines: ms per stereo pair for each method and the ratios render / packet trace and
// single-ray / packet trace.
std::string FormatRenderBenchmark(const RenderBenchmarkResult& result);

}  // namespace loopbench::sim
