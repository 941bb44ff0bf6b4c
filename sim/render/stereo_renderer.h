// Renders the rectified stereo views of a Scene with Embree: ground-truth z-depth from the
// pixel-centre ray, Lambertian radiance with point lights, hard shadows and mip-mapped textures.
#pragma once

#include <functional>
#include <memory>
#include <opencv2/core.hpp>
#include <vector>

#include "sim/render/render_options.h"
#include "sim/scene/scene.h"
#include "slam/geometry/rigid3.h"
#include "slam/geometry/stereo_rig.h"

namespace loopbench::sim {

class EmbreeScene;

struct RenderedView {
  // Linear: CV_32FC3 in R, G, B order, or CV_32FC1 luminance when the renderer's
  // grey_radiance() is true.
  cv::Mat radiance;
  cv::Mat depth_m;   // CV_32FC1 z-depth of the pixel-centre ray, +inf where no surface; may be empty (see below)
};

// Every pixel is computed from its own rays only (packets are fixed 4x4 pixel blocks), so the
// output is bit-identical for any thread count.
class StereoRenderer {
 public:
  // Builds the BVH (the Scene may be destroyed afterwards). Throws InputError for bad options.
  StereoRenderer(const Scene& scene, const geometry::StereoRig& rig, RenderOptions options);
  ~StereoRenderer();
  StereoRenderer(const StereoRenderer&) = delete;

  // True when views carry grey radiance (CV_32FC1): options.grey_radiance was asked for and
  // the scene's lighting is grey (see RenderOptions::grey_radiance).
  bool grey_radiance() const;
  StereoRenderer& operator=(const StereoRenderer&) = delete;

  // One camera view; world_from_cam is that camera's pose (x right, y down, z forward).
  RenderedView RenderView(const geometry::Rigid3d& world_from_cam) const;

  // Left and right views of the rectified rig at world_from_left_cam. Only the left view has
  // depth: right.depth_m is empty.
  struct StereoViews {
    RenderedView left;
    RenderedView right;
  };
  StereoViews RenderStereo(const geometry::Rigid3d& world_from_left_cam) const;

  // The same, into caller-owned views whose buffers are reused when their size and type already
  // match: a caller that keeps one StereoViews across frames pays no allocation (and no page
  // faults) per frame. The buffers must not be shared with other cv::Mat headers.
  void RenderView(const geometry::Rigid3d& world_from_cam, RenderedView* view) const;
  void RenderStereo(const geometry::Rigid3d& world_from_left_cam, StereoViews* views) const;

  // Average of the radiance over several poses (motion blur, equal weights); depth from the first pose.
  RenderedView RenderViewBlurred(const std::vector<geometry::Rigid3d>& world_from_cam_samples) const;

  const geometry::StereoRig& rig() const { return rig_; }
  const RenderOptions& options() const { return options_; }
  const EmbreeScene& embree_scene() const;
  // Runs `work` inside this renderer's thread arena (options.threads workers), for tools that
  // trace with embree_scene() themselves (the benchmark) under the same threading.
  void RunInArena(const std::function<void()>& work) const;

 private:
  struct Impl;
  // One view to render: the radiance averaged over the pose samples (one pose unless motion
  // blur), depth from the first sample's pixel-centre rays when with_depth.
  struct ViewJob {
    std::vector<geometry::Rigid3d> world_from_cam_samples;
    bool with_depth = true;
    RenderedView* out = nullptr;
  };
  // All jobs in one pass over the tiles, each tile in every job before the next tile.
  void Render(const std::vector<ViewJob>& jobs) const;

  geometry::StereoRig rig_;
  RenderOptions options_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace loopbench::sim
