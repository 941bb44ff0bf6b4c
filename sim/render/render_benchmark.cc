#include "sim/render/render_benchmark.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/partitioner.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <opencv2/core.hpp>

#include "sim/render/camera_rays.h"
#include "sim/render/embree_scene.h"
#include "sim/render/stereo_renderer.h"
#include "slam/io/error.h"

namespace loopbench::sim {
namespace {

using Clock = std::chrono::steady_clock;

double MillisecondsSince(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

// CPU time of the whole process (all threads), ms.
double ProcessCpuMs() {
  timespec now{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &now);
  return static_cast<double>(now.tv_sec) * 1e3 + static_cast<double>(now.tv_nsec) * 1e-6;
}

double Median(std::vector<double> values) {
  std::sort(values.begin(), values.end());
  const std::size_t n = values.size();
  return n % 2 == 1 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}

// The renderer's tiling and order (each tile in every view of the pair before the next tile), but
// each tile only traces and stores tfar.
void TraceViews(const StereoRenderer& renderer, const CameraRays* views, int num_views, bool packets, cv::Mat* tfar) {
  const geometry::PinholeCamera& camera = renderer.rig().camera;
  const int width = camera.width_px;
  const int height = camera.height_px;
  const int tile = renderer.options().tile_size_px;
  const int tiles_x = (width + tile - 1) / tile;
  const int tiles_y = (height + tile - 1) / tile;
  RTCScene scene = renderer.embree_scene().handle();
  auto trace_tile = [&](const CameraRays& rays, int tile_index) {
    const int tx0 = (tile_index % tiles_x) * tile;
    const int ty0 = (tile_index / tiles_x) * tile;
    const int x_end = std::min(tx0 + tile, width);
    const int y_end = std::min(ty0 + tile, height);
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    if (packets) {
      context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
      RTCRayHit16 packet;
      alignas(64) int valid[kPacketSize];
      for (int by = ty0; by < y_end; by += kPacketSide) {
        for (int bx = tx0; bx < x_end; bx += kPacketSide) {
          rays.FillPacket(bx, by, 0, 0, &packet, valid);
          rtcIntersect16(valid, scene, &context, &packet);
          for (int i = 0; i < kPacketSize; ++i) {
            if (valid[i] != 0) tfar->ptr<float>(by + i / kPacketSide)[bx + i % kPacketSide] = packet.ray.tfar[i];
          }
        }
      }
    } else {
      RTCRayHit ray_hit;
      for (int y = ty0; y < y_end; ++y) {
        float* row = tfar->ptr<float>(y);
        for (int x = tx0; x < x_end; ++x) {
          rays.FillRay(x, y, &ray_hit);
          rtcIntersect1(scene, &context, &ray_hit);
          row[x] = ray_hit.ray.tfar;
        }
      }
    }
  };
  renderer.RunInArena([&] {
    tbb::parallel_for(
        tbb::blocked_range<int>(0, tiles_x * tiles_y, 1),
        [&](const tbb::blocked_range<int>& range) {
          for (int t = range.begin(); t != range.end(); ++t) {
            for (int v = 0; v < num_views; ++v) trace_tile(views[v], t);
          }
        },
        tbb::simple_partitioner());
  });
}

}  // namespace

RenderBenchmarkResult RunRenderBenchmark(const Scene& scene, const geometry::StereoRig& rig,
                                         const std::vector<geometry::Rigid3d>& world_from_left_cam,
                                         const RenderOptions& options, int repetitions) {
  LB_CHECK(!world_from_left_cam.empty(), "the benchmark needs at least one pose");
  LB_CHECK(repetitions >= 1, "the benchmark needs at least one repetition");
  RenderBenchmarkResult result;
  result.options = options;
  result.width_px = rig.camera.width_px;
  result.height_px = rig.camera.height_px;
  result.num_poses = static_cast<int>(world_from_left_cam.size());
  result.repetitions = repetitions;

  const Clock::time_point build_start = Clock::now();
  const StereoRenderer renderer(scene, rig, options);
  result.build_ms = MillisecondsSince(build_start);
  result.num_triangles = renderer.embree_scene().num_triangles();
  result.grey_radiance = renderer.grey_radiance();

  const geometry::Rigid3d left_from_right = rig.RightFromLeft().Inverse();
  std::vector<CameraRays> views;
  for (const geometry::Rigid3d& pose : world_from_left_cam) {
    views.emplace_back(rig.camera, pose);
    views.emplace_back(rig.camera, pose * left_from_right);
  }
  cv::Mat tfar(rig.camera.height_px, rig.camera.width_px, CV_32FC1);

  // The single rays first, on their own: they take several times longer and are not part of
  // the ratio.
  for (int rep = -1; rep < repetitions; ++rep) {  // rep -1 warms caches and the thread pool
    const Clock::time_point start = Clock::now();
    for (std::size_t v = 0; v < views.size(); v += 2) TraceViews(renderer, &views[v], 2, false, &tfar);
    if (rep >= 0) result.single_trace_ms += MillisecondsSince(start) / result.num_poses / repetitions;
  }
  // (a) and (c) alternate within each repetition and the ratio is taken per repetition, so that
  // a change in the machine's speed (other load on a shared machine, clock changes) over the
  // run moves both sides of a ratio alike. Besides wall time, the process CPU time is recorded.
  std::vector<double> trace_ms, trace_cpu_ms, render_ms, render_cpu_ms, ratios;
  // Reused across frames like the trace's output buffer, so both pay the same for memory.
  StereoRenderer::StereoViews stereo;
  for (int rep = -1; rep < repetitions; ++rep) {
    Clock::time_point start = Clock::now();
    double cpu_start = ProcessCpuMs();
    for (std::size_t v = 0; v < views.size(); v += 2) TraceViews(renderer, &views[v], 2, true, &tfar);
    const double trace = MillisecondsSince(start) / result.num_poses;
    const double trace_cpu = (ProcessCpuMs() - cpu_start) / result.num_poses;
    start = Clock::now();
    cpu_start = ProcessCpuMs();
    for (const geometry::Rigid3d& pose : world_from_left_cam) renderer.RenderStereo(pose, &stereo);
    const double render = MillisecondsSince(start) / result.num_poses;
    const double render_cpu = (ProcessCpuMs() - cpu_start) / result.num_poses;
    if (rep < 0) continue;
    trace_ms.push_back(trace);
    trace_cpu_ms.push_back(trace_cpu);
    render_ms.push_back(render);
    render_cpu_ms.push_back(render_cpu);
    ratios.push_back(render / trace);
  }
  result.packet_trace_ms = Median(trace_ms);
  result.packet_trace_cpu_ms = Median(trace_cpu_ms);
  result.render_ms = Median(render_ms);
  result.render_cpu_ms = Median(render_cpu_ms);
  result.render_over_packet = Median(ratios);
  // Hit fraction of the last traced view (the right view of the last pose) as a sanity figure.
  result.hit_fraction = static_cast<double>(cv::countNonZero(tfar < std::numeric_limits<float>::infinity())) /
                        static_cast<double>(tfar.total());
  renderer.embree_scene().device().ThrowIfError("the render benchmark");
  return result;
}

std::string FormatRenderBenchmark(const RenderBenchmarkResult& r) {
  char text[1024];
  std::snprintf(text, sizeof(text),
                "render benchmark: %dx%d stereo, %d triangles, %d poses x %d repetitions, threads=%d (0 = all), "
                "build %.1f ms, primary hit fraction %.2f\n"
                "  raw packet trace (rtcIntersect16, tfar only): %9.3f ms per stereo pair\n"
                "  single rays (rtcIntersect1, tfar only):       %9.3f ms per stereo pair\n"
                "  full render (spp=%d, shadows=%s, mipmapping=%s, radiance=%s): %9.3f ms per stereo pair\n"
                "  render / packet trace = %.2f (median of the repetitions' ratios), single-ray / packet = %.2f\n"
                "  cpu time: packet trace %.3f ms, render %.3f ms per stereo pair, render / packet trace = %.2f\n",
                r.width_px, r.height_px, r.num_triangles, r.num_poses, r.repetitions, r.options.threads, r.build_ms,
                r.hit_fraction, r.packet_trace_ms, r.single_trace_ms, r.options.samples_per_pixel,
                r.options.shadows ? "on" : "off", r.options.mipmapping ? "on" : "off", r.grey_radiance ? "grey" : "rgb", r.render_ms,
                r.RenderOverPacket(), r.SingleOverPacket(), r.packet_trace_cpu_ms, r.render_cpu_ms,
                r.render_cpu_ms / r.packet_trace_cpu_ms);
  return text;
}

}  // namespace loopbench::sim
