#include "sim/render/stereo_renderer.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>
#include <utility>

#include "sim/render/lightmap.h"
#include "tests/sim/render/render_test_scenes.h"

namespace loopbench::sim {
namespace {

using testing::BoxRoom;
using testing::LookAt;
using testing::Quad;
using testing::TestRig;

RenderOptions Options(int samples_per_pixel, bool shadows, bool mipmapping, int threads = 0,
                      bool exact_lighting = false) {
  RenderOptions options;
  options.exact_lighting = exact_lighting;
  options.samples_per_pixel = samples_per_pixel;
  options.shadows = shadows;
  options.mipmapping = mipmapping;
  options.threads = threads;
  return options;
}

bool BitIdentical(const cv::Mat& a, const cv::Mat& b) {
  if (a.size() != b.size() || a.type() != b.type() || !a.isContinuous() || !b.isContinuous()) return false;
  return std::memcmp(a.data, b.data, a.total() * a.elemSize()) == 0;
}

float Luminance(const cv::Vec3f& rgb) { return (rgb[0] + rgb[1] + rgb[2]) / 3.0f; }

// Bilinear lookup of a CV_32FC3 image at (x, y); false outside the pixel-centre rectangle.
bool Bilinear(const cv::Mat& image, double x, double y, cv::Vec3f* value) {
  if (x < 0 || y < 0 || x > image.cols - 1 || y > image.rows - 1) return false;
  const int x0 = std::min(static_cast<int>(x), image.cols - 2);
  const int y0 = std::min(static_cast<int>(y), image.rows - 2);
  const float tx = static_cast<float>(x - x0), ty = static_cast<float>(y - y0);
  const cv::Vec3f top = image.at<cv::Vec3f>(y0, x0) * (1 - tx) + image.at<cv::Vec3f>(y0, x0 + 1) * tx;
  const cv::Vec3f bottom = image.at<cv::Vec3f>(y0 + 1, x0) * (1 - tx) + image.at<cv::Vec3f>(y0 + 1, x0 + 1) * tx;
  *value = top * (1 - ty) + bottom * ty;
  return true;
}

// The camera frame is the world frame here: a quad through (0, 0, 3) tilted 30 deg about x.
struct TiltedPlane {
  Eigen::Vector3d point{0, 0, 3};
  Eigen::Vector3d edge_u{1, 0, 0};
  Eigen::Vector3d edge_v{0, std::cos(M_PI / 6), std::sin(M_PI / 6)};
  double half_u_m = 1.5;  // the quad covers part of the image only, so misses are tested too
  double half_v_m = 4.0;
  Eigen::Vector3d Normal() const { return edge_u.cross(edge_v); }
};

Scene TiltedPlaneScene(const TiltedPlane& plane) {
  Scene scene;
  scene.materials.push_back({"noise", testing::NoiseTexture(64, 3), 1.0});
  const Eigen::Vector3d corner = plane.point - plane.half_u_m * plane.edge_u - plane.half_v_m * plane.edge_v;
  scene.meshes.push_back(Quad(corner.cast<float>(), (2 * plane.half_u_m * plane.edge_u).cast<float>(),
                              (2 * plane.half_v_m * plane.edge_v).cast<float>(), 2, 4, 0));
  scene.ambient = {1, 1, 1};  // radiance = albedo: view-independent, as the stereo test needs
  scene.background = {0, 0, 0};
  return scene;
}

TEST(StereoRenderer, DepthOfTiltedPlaneIsAnalyticZDepth) {
  const TiltedPlane plane;
  const geometry::StereoRig rig = TestRig(160, 120);
  const StereoRenderer renderer(TiltedPlaneScene(plane), rig, Options(1, true, true));
  const RenderedView view = renderer.RenderView(geometry::Rigid3d::Identity());
  ASSERT_EQ(view.depth_m.type(), CV_32FC1);
  ASSERT_EQ(view.radiance.type(), CV_32FC3);
  int hits = 0, misses = 0;
  for (int y = 0; y < rig.camera.height_px; ++y) {
    for (int x = 0; x < rig.camera.width_px; ++x) {
      const Eigen::Vector3d direction = rig.camera.RayDirection(Eigen::Vector2d(x, y));
      const double t = plane.Normal().dot(plane.point) / plane.Normal().dot(direction);
      const Eigen::Vector3d offset = t * direction - plane.point;
      const double s = std::abs(offset.dot(plane.edge_u)) / plane.half_u_m;
      const double r = std::abs(offset.dot(plane.edge_v)) / plane.half_v_m;
      const float depth = view.depth_m.at<float>(y, x);
      if (t > 0 && s < 0.99 && r < 0.99) {
        ASSERT_NEAR(depth, t, 1e-4) << "pixel " << x << ", " << y;  // t is the z-depth: direction z = 1
        ++hits;
      } else if (t <= 0 || s > 1.01 || r > 1.01) {
        ASSERT_EQ(depth, std::numeric_limits<float>::infinity()) << "pixel " << x << ", " << y;
        ASSERT_EQ(view.radiance.at<cv::Vec3f>(y, x), cv::Vec3f(0, 0, 0));  // the background
        ++misses;
      }
    }
  }
  EXPECT_GT(hits, 2000);
  EXPECT_GT(misses, 2000);
}

TEST(StereoRenderer, RightViewMatchesLeftAtTrueDisparity) {
  const TiltedPlane plane;
  const geometry::StereoRig rig = TestRig(200, 150, 70, 0.2);
  const StereoRenderer renderer(TiltedPlaneScene(plane), rig, Options(1, false, true));
  const StereoRenderer::StereoViews views = renderer.RenderStereo(geometry::Rigid3d::Identity());
  EXPECT_TRUE(views.right.depth_m.empty());
  double error_true = 0, error_zero = 0;
  int count = 0;
  for (int y = 0; y < rig.camera.height_px; ++y) {
    for (int x = 0; x < rig.camera.width_px; ++x) {
      const float depth = views.left.depth_m.at<float>(y, x);
      if (!std::isfinite(depth)) continue;
      const double x_right = x - rig.DisparityPx(depth);
      cv::Vec3f right, right_zero;
      if (!Bilinear(views.right.radiance, x_right, y, &right)) continue;
      if (!std::isfinite(views.right.radiance.at<cv::Vec3f>(y, static_cast<int>(x_right)).val[0])) continue;
      // Skip the quad's border, where the bilinear lookup mixes in background.
      const cv::Vec3f left = views.left.radiance.at<cv::Vec3f>(y, x);
      Bilinear(views.right.radiance, x, y, &right_zero);
      bool near_edge = false;
      for (int dx = -2; dx <= 2 && !near_edge; ++dx) {
        const int xs = static_cast<int>(x_right) + dx;
        if (xs < 0 || xs >= rig.camera.width_px) continue;
        near_edge = views.right.radiance.at<cv::Vec3f>(y, xs) == cv::Vec3f(0, 0, 0);
      }
      if (near_edge) continue;
      error_true += std::abs(Luminance(left) - Luminance(right));
      error_zero += std::abs(Luminance(left) - Luminance(right_zero));
      ++count;
    }
  }
  ASSERT_GT(count, 5000);
  error_true /= count;
  error_zero /= count;
  RecordProperty("error_true_disparity", std::to_string(error_true));
  RecordProperty("error_zero_disparity", std::to_string(error_zero));
  EXPECT_LT(error_true, 0.02) << "mean |left - right at x - fx B / Z|";
  EXPECT_GT(error_zero, 5 * error_true) << "zero disparity must be clearly worse";
}

TEST(StereoRenderer, BitIdenticalAtOneAndTwoThreads) {
  const Scene scene = BoxRoom();
  const geometry::StereoRig rig = TestRig(100, 76);  // not a multiple of the tile or packet size
  const geometry::Rigid3d pose = LookAt({-2.5, -1.5, 1.6}, {1, 0.3, 0.5});
  const StereoRenderer one(scene, rig, Options(4, true, true, 1));
  const StereoRenderer two(scene, rig, Options(4, true, true, 2));
  const StereoRenderer::StereoViews a = one.RenderStereo(pose);
  const StereoRenderer::StereoViews b = two.RenderStereo(pose);
  EXPECT_TRUE(BitIdentical(a.left.radiance, b.left.radiance));
  EXPECT_TRUE(BitIdentical(a.left.depth_m, b.left.depth_m));
  EXPECT_TRUE(BitIdentical(a.right.radiance, b.right.radiance));
  // Inside a closed room every pixel hits a wall.
  EXPECT_EQ(cv::countNonZero(a.left.depth_m == std::numeric_limits<float>::infinity()), 0);
}

// A floor (z = 0) under a light at (0, 0, 3) with a floating box between them: the floor point
// (0, 0, 0) is in the box's shadow, (0, 2, 0) is lit.
Scene ShadowScene(float albedo, float ambient) {
  Scene scene;
  scene.materials.push_back({"grey", testing::ConstantTexture(albedo), 1.0});
  scene.meshes.push_back(Quad({-5, -5, 0}, {10, 0, 0}, {0, 10, 0}, 1, 1, 0));
  scene.meshes.push_back(testing::Box({-0.5f, -0.5f, 1}, {0.5f, 0.5f, 1.5f}, 1, 0));
  scene.lights.push_back({{0, 0, 3}, {1, 1, 1}});
  scene.ambient = {ambient, ambient, ambient};
  return scene;
}

TEST(StereoRenderer, PointInShadowGetsOnlyAmbient) {
  // About 0.8, a value the 8-bit texel storage holds exactly (228^2 / 255^2), so that the
  // expected radiance is exact.
  const float albedo = Texture::Decode(228), ambient = 0.2f;
  ASSERT_EQ(Texture::Decode(Texture::Encode(albedo)), albedo);
  const geometry::StereoRig rig = TestRig(120, 90);
  const geometry::Rigid3d world_from_cam = LookAt({3, 0, 1}, {0, 1, 0});
  const geometry::Rigid3d cam_from_world = world_from_cam.Inverse();
  const StereoRenderer with_shadows(ShadowScene(albedo, ambient), rig, Options(1, true, true));
  const StereoRenderer without_shadows(ShadowScene(albedo, ambient), rig, Options(1, false, true, 0, true));
  const StereoRenderer baked(ShadowScene(albedo, ambient), rig, Options(1, false, true));
  const RenderedView shadowed = with_shadows.RenderView(world_from_cam);
  const RenderedView unshadowed = without_shadows.RenderView(world_from_cam);
  const RenderedView baked_view = baked.RenderView(world_from_cam);

  auto pixel_of = [&](const Eigen::Vector3d& point_in_world) {
    const std::optional<Eigen::Vector2d> pixel = rig.camera.Project(cam_from_world * point_in_world);
    EXPECT_TRUE(pixel && rig.camera.Contains(*pixel));
    return cv::Point(static_cast<int>(std::lround(pixel->x())), static_cast<int>(std::lround(pixel->y())));
  };
  // Exact Lambert at the surface point the pixel-centre ray hit.
  auto lambert = [&](cv::Point pixel, const RenderedView& view) {
    const Eigen::Vector3d point = world_from_cam * rig.camera.Backproject(Eigen::Vector2d(pixel.x, pixel.y),
                                                                          view.depth_m.at<float>(pixel));
    EXPECT_NEAR(point.z(), 0, 1e-4);
    const Eigen::Vector3d to_light = Eigen::Vector3d(0, 0, 3) - point;
    return albedo * (ambient + to_light.z() / to_light.norm() / to_light.squaredNorm());
  };

  const cv::Point in_shadow = pixel_of({0, 0, 0});
  for (int c = 0; c < 3; ++c) {
    EXPECT_NEAR(shadowed.radiance.at<cv::Vec3f>(in_shadow)[c], albedo * ambient, 1e-6);
    EXPECT_NEAR(unshadowed.radiance.at<cv::Vec3f>(in_shadow)[c], lambert(in_shadow, unshadowed), 1e-5);
    // Baked lighting (the default without shadows) within its documented bound.
    EXPECT_NEAR(baked_view.radiance.at<cv::Vec3f>(in_shadow)[c], lambert(in_shadow, unshadowed),
                Lightmaps::kRelativeErrorBound * lambert(in_shadow, unshadowed));
  }
  const cv::Point lit = pixel_of({0, 2, 0});
  for (int c = 0; c < 3; ++c) {
    EXPECT_NEAR(shadowed.radiance.at<cv::Vec3f>(lit)[c], lambert(lit, shadowed), 1e-5);
  }
  EXPECT_GT(lambert(in_shadow, unshadowed), albedo * ambient + 0.05);
}

TEST(StereoRenderer, BakedLightingMatchesExactWithinOnePercent) {
  const Scene scene = BoxRoom();
  const geometry::StereoRig rig = TestRig(160, 120);
  for (const geometry::Rigid3d& pose : {LookAt({-2.5, -1.5, 1.6}, {1, 0.3, 0.5}), LookAt({2, 1.5, 0.5}, {0, 0, 2.9})}) {
    const RenderedView exact = StereoRenderer(scene, rig, Options(1, false, true, 0, true)).RenderView(pose);
    const RenderedView baked = StereoRenderer(scene, rig, Options(1, false, true)).RenderView(pose);
    EXPECT_TRUE(BitIdentical(exact.depth_m, baked.depth_m));
    double worst = 0;
    for (int y = 0; y < rig.camera.height_px; ++y) {
      for (int x = 0; x < rig.camera.width_px; ++x) {
        for (int c = 0; c < 3; ++c) {
          const float e = exact.radiance.at<cv::Vec3f>(y, x)[c], b = baked.radiance.at<cv::Vec3f>(y, x)[c];
          if (e > 1e-4f) worst = std::max(worst, std::abs(double(b) - e) / e);  // albedo ~0 texels: no signal
        }
      }
    }
    RecordProperty("worst_relative_difference", std::to_string(worst));
    EXPECT_LT(worst, 0.01);
    EXPECT_GT(worst, 0) << "the two paths must really differ (baked is interpolated)";
  }
}

TEST(StereoRenderer, BakedLightingIsBitIdenticalAtOneAndTwoThreads) {
  const Scene scene = BoxRoom();
  const geometry::StereoRig rig = TestRig(100, 76);
  const geometry::Rigid3d pose = LookAt({-2.5, -1.5, 1.6}, {1, 0.3, 0.5});
  const StereoRenderer::StereoViews a = StereoRenderer(scene, rig, Options(1, false, true, 1)).RenderStereo(pose);
  const StereoRenderer::StereoViews b = StereoRenderer(scene, rig, Options(1, false, true, 2)).RenderStereo(pose);
  EXPECT_TRUE(BitIdentical(a.left.radiance, b.left.radiance));
  EXPECT_TRUE(BitIdentical(a.right.radiance, b.right.radiance));
  EXPECT_TRUE(BitIdentical(a.left.depth_m, b.left.depth_m));
}

double Rec709Luminance(const cv::Vec3f& rgb) { return 0.2126 * rgb[0] + 0.7152 * rgb[1] + 0.0722 * rgb[2]; }

// BoxRoom with grey lights (its second light is coloured) and a coloured background.
Scene GreyLitBoxRoom(bool grey_textures) {
  Scene scene = BoxRoom();
  scene.lights[1].intensity = {0.8f, 0.8f, 0.8f};
  scene.background = {0.2f, 0.5f, 0.1f};
  if (grey_textures) scene.materials[0].albedo = testing::ConstantTexture(0.6f);
  return scene;
}

// With grey textures the grey copy holds the same codes, so grey radiance is the colour
// render's luminance to float round-off: on the baked path, with shadow rays and at 4 spp.
TEST(StereoRenderer, GreyRadianceOfGreyTexturesIsTheLuminanceOfTheColourRender) {
  const Scene scene = GreyLitBoxRoom(true);
  const geometry::StereoRig rig = TestRig(96, 72);
  // Inside the room, and outside it so that rays miss it too.
  for (const geometry::Rigid3d& pose : {LookAt({-2.5, -1.5, 1.6}, {1, 0.3, 0.5}), LookAt({-9, -2, 1.5}, {0, 0, 1.5})})
  for (const RenderOptions& colour : {Options(1, false, true), Options(1, true, true), Options(4, true, true)}) {
    RenderOptions grey = colour;
    grey.grey_radiance = true;
    const StereoRenderer grey_renderer(scene, rig, grey);
    ASSERT_TRUE(grey_renderer.grey_radiance());
    const StereoRenderer::StereoViews a = StereoRenderer(scene, rig, colour).RenderStereo(pose);
    const StereoRenderer::StereoViews b = grey_renderer.RenderStereo(pose);
    ASSERT_EQ(b.left.radiance.type(), CV_32FC1);
    ASSERT_EQ(b.right.radiance.type(), CV_32FC1);
    EXPECT_TRUE(BitIdentical(a.left.depth_m, b.left.depth_m));
    int background = 0;
    for (const auto& [rgb, lum] : {std::pair{&a.left.radiance, &b.left.radiance}, std::pair{&a.right.radiance, &b.right.radiance}}) {
      for (int y = 0; y < rig.camera.height_px; ++y) {
        for (int x = 0; x < rig.camera.width_px; ++x) {
          const double expected = Rec709Luminance(rgb->at<cv::Vec3f>(y, x));
          ASSERT_NEAR(lum->at<float>(y, x), expected, 2e-6 * std::max(1.0, expected))
              << "pixel " << x << ", " << y << ", spp " << colour.samples_per_pixel << ", shadows " << colour.shadows;
          background += std::abs(expected - 0.2126 * 0.2 - 0.7152 * 0.5 - 0.0722 * 0.1) < 1e-6;
        }
      }
    }
    if (pose.translation.x() < -3) EXPECT_GT(background, 0) << "rays from outside miss the room";
  }
}

// With colour textures the grey copy rounds the luminance once instead of each channel: within
// two codes' rounding of the albedo, times the irradiance.
TEST(StereoRenderer, GreyRadianceIsTheLuminanceOfTheColourRenderWithinTheCodesRounding) {
  const Scene scene = GreyLitBoxRoom(false);
  const geometry::StereoRig rig = TestRig(96, 72);
  const geometry::Rigid3d pose = LookAt({-2.5, -1.5, 1.6}, {1, 0.3, 0.5});
  RenderOptions grey = Options(1, false, true);
  grey.grey_radiance = true;
  const RenderedView a = StereoRenderer(scene, rig, Options(1, false, true)).RenderView(pose);
  const RenderedView b = StereoRenderer(scene, rig, grey).RenderView(pose);
  // The irradiance is at most the ambient term plus every light at its nearest wall (0.2 m).
  float irradiance_bound = scene.ambient.r;
  for (const PointLight& light : scene.lights) irradiance_bound += light.intensity.r / (0.2f * 0.2f);
  double sum_error = 0, sum_luminance = 0;
  for (int y = 0; y < rig.camera.height_px; ++y) {
    for (int x = 0; x < rig.camera.width_px; ++x) {
      const double expected = Rec709Luminance(a.radiance.at<cv::Vec3f>(y, x));
      const double error = std::abs(b.radiance.at<float>(y, x) - expected);
      ASSERT_LE(error, 2 * Texture::QuantisationBound(1.0f) * irradiance_bound) << "pixel " << x << ", " << y;
      sum_error += error;
      sum_luminance += expected;
    }
  }
  EXPECT_LT(sum_error / sum_luminance, 0.005);
  EXPECT_GT(sum_error, 0) << "the colour textures' codes do differ from the grey ones";
}

TEST(StereoRenderer, GreyRadianceIsBitIdenticalAtOneAndTwoThreads) {
  const Scene scene = GreyLitBoxRoom(false);
  const geometry::StereoRig rig = TestRig(100, 76);
  const geometry::Rigid3d pose = LookAt({-2.5, -1.5, 1.6}, {1, 0.3, 0.5});
  for (bool shadows : {false, true}) {
    RenderOptions one = Options(1, shadows, true, 1), two = Options(1, shadows, true, 2);
    one.grey_radiance = two.grey_radiance = true;
    const StereoRenderer::StereoViews a = StereoRenderer(scene, rig, one).RenderStereo(pose);
    const StereoRenderer::StereoViews b = StereoRenderer(scene, rig, two).RenderStereo(pose);
    EXPECT_TRUE(BitIdentical(a.left.radiance, b.left.radiance));
    EXPECT_TRUE(BitIdentical(a.right.radiance, b.right.radiance));
  }
}

// Each tile stages its rows of 4x4 blocks and writes them to the image a row at a time
// (non-temporal stores where a row covers whole cache lines), and traces a batch of packets
// before shading them: neither may change a pixel. Tiles of 4, 12 and 64 pixels against 16, on an image
// whose rows are whole cache lines (128 floats) and on one whose width is no multiple of 4.
TEST(StereoRenderer, ImageDoesNotDependOnTheTileSize) {
  const Scene scene = GreyLitBoxRoom(false);
  const geometry::Rigid3d pose = LookAt({-2.5, -1.5, 1.6}, {1, 0.3, 0.5});
  for (const geometry::StereoRig& rig : {TestRig(128, 40), TestRig(98, 42)}) {
    for (RenderOptions options : {Options(1, false, true), Options(1, true, true), Options(4, false, true)}) {
      for (bool grey : {true, false}) {
        options.grey_radiance = grey;
        options.tile_size_px = 16;
        const StereoRenderer::StereoViews reference = StereoRenderer(scene, rig, options).RenderStereo(pose);
        EXPECT_EQ(cv::countNonZero(reference.left.depth_m > 0), rig.camera.width_px * rig.camera.height_px);
        if (rig.camera.width_px == 128) {  // 16-pixel tiles then cover whole lines: the non-temporal path runs
          EXPECT_EQ(reinterpret_cast<std::uintptr_t>(reference.left.radiance.data) % 64, 0u);
        }
        for (int tile : {4, 12, 64}) {
          options.tile_size_px = tile;
          const StereoRenderer::StereoViews views = StereoRenderer(scene, rig, options).RenderStereo(pose);
          const std::string where = "width " + std::to_string(rig.camera.width_px) + ", tile " + std::to_string(tile) +
                                    ", spp " + std::to_string(options.samples_per_pixel) + ", shadows " +
                                    std::to_string(options.shadows) + ", grey " + std::to_string(grey);
          EXPECT_TRUE(BitIdentical(reference.left.radiance, views.left.radiance)) << where;
          EXPECT_TRUE(BitIdentical(reference.right.radiance, views.right.radiance)) << where;
          EXPECT_TRUE(BitIdentical(reference.left.depth_m, views.left.depth_m)) << where;
        }
      }
    }
  }
}

// Coloured light: luminance(albedo * E) is not luminance(albedo) * luminance(E), so the
// renderer keeps colour and leaves the luminance to the sensor model.
TEST(StereoRenderer, ColouredLightKeepsColourRadianceWhenGreyIsAskedFor) {
  const Scene scene = BoxRoom();  // its second light is (1, 0.8, 0.6)
  RenderOptions grey = Options(1, false, true);
  grey.grey_radiance = true;
  const StereoRenderer renderer(scene, TestRig(32, 24), grey);
  EXPECT_FALSE(renderer.grey_radiance());
  EXPECT_EQ(renderer.RenderView(LookAt({-2.5, -1.5, 1.6}, {1, 0.3, 0.5})).radiance.type(), CV_32FC3);
}

// Mean and standard deviation of the grey level over pixels farther than `min_depth_m`.
void FarStatistics(const RenderedView& view, float min_depth_m, double* mean, double* stddev, int* count) {
  double sum = 0, sum2 = 0;
  *count = 0;
  for (int y = 0; y < view.depth_m.rows; ++y) {
    for (int x = 0; x < view.depth_m.cols; ++x) {
      const float depth = view.depth_m.at<float>(y, x);
      if (!(depth > min_depth_m) || !std::isfinite(depth)) continue;
      const double value = Luminance(view.radiance.at<cv::Vec3f>(y, x));
      sum += value;
      sum2 += value * value;
      ++*count;
    }
  }
  *mean = sum / *count;
  *stddev = std::sqrt(std::max(0.0, sum2 / *count - *mean * *mean));
}

TEST(StereoRenderer, MipmappingRemovesAliasingOfFarChecker) {
  Scene scene;
  // 5 cm checker squares (a 2 x 2 square texture repeats every 10 cm) on a 400 m floor.
  scene.materials.push_back({"checker", testing::CheckerTexture(2, 4), 0.1});
  scene.meshes.push_back(Quad({-200, -200, 0}, {400, 0, 0}, {0, 400, 0}, 4000, 4000, 0));
  scene.ambient = {1, 1, 1};
  const geometry::StereoRig rig = TestRig(160, 120);
  const geometry::Rigid3d pose = LookAt({0, 0, 1}, {10, 0, 0.2});
  const RenderedView mip = StereoRenderer(scene, rig, Options(1, false, true)).RenderView(pose);
  const RenderedView no_mip = StereoRenderer(scene, rig, Options(1, false, false)).RenderView(pose);
  EXPECT_TRUE(BitIdentical(mip.depth_m, no_mip.depth_m));
  double mean_mip, std_mip, mean_no_mip, std_no_mip;
  int count_mip, count_no_mip;
  FarStatistics(mip, 10, &mean_mip, &std_mip, &count_mip);
  FarStatistics(no_mip, 10, &mean_no_mip, &std_no_mip, &count_no_mip);
  ASSERT_GT(count_mip, 1000);
  RecordProperty("far_std_mip", std::to_string(std_mip));
  RecordProperty("far_std_no_mip", std::to_string(std_no_mip));
  RecordProperty("far_mean_mip", std::to_string(mean_mip));
  EXPECT_NEAR(mean_mip, 0.5, 0.02);
  EXPECT_LT(std_mip, 0.05);
  EXPECT_GT(std_no_mip, 0.3) << "without mipmapping far texels alias to black and white";
}

TEST(StereoRenderer, SupersamplingLeavesDepthUnchanged) {
  const Scene scene = BoxRoom();
  const geometry::StereoRig rig = TestRig(96, 64);
  const geometry::Rigid3d pose = LookAt({-2.5, 1.5, 2}, {1, -0.2, 0.5});
  const RenderedView one = StereoRenderer(scene, rig, Options(1, true, true)).RenderView(pose);
  const RenderedView four = StereoRenderer(scene, rig, Options(4, true, true)).RenderView(pose);
  const RenderedView nine = StereoRenderer(scene, rig, Options(9, true, true)).RenderView(pose);
  EXPECT_TRUE(BitIdentical(one.depth_m, four.depth_m));
  EXPECT_TRUE(BitIdentical(one.depth_m, nine.depth_m));
  EXPECT_FALSE(BitIdentical(one.radiance, four.radiance)) << "4 spp must average other rays";
  // Supersampling is an average: the image mean barely moves.
  EXPECT_NEAR(cv::mean(one.radiance)[0], cv::mean(four.radiance)[0], 0.02);
}

TEST(StereoRenderer, BlurOverOnePoseRepeatedEqualsTheSharpView) {
  const Scene scene = BoxRoom();
  const geometry::StereoRig rig = TestRig(64, 48);
  const geometry::Rigid3d pose = LookAt({-2, 0, 1.5}, {1, 0, 0.5});
  const StereoRenderer renderer(scene, rig, Options(1, true, true));
  const RenderedView sharp = renderer.RenderView(pose);
  const RenderedView twice = renderer.RenderViewBlurred({pose, pose});
  EXPECT_TRUE(BitIdentical(sharp.radiance, twice.radiance));
  EXPECT_TRUE(BitIdentical(sharp.depth_m, twice.depth_m));

  const geometry::Rigid3d moved = LookAt({-1.8, 0.1, 1.5}, {1, 0, 0.5});
  const RenderedView blurred = renderer.RenderViewBlurred({pose, moved});
  EXPECT_TRUE(BitIdentical(sharp.depth_m, blurred.depth_m)) << "depth comes from the first pose";
  EXPECT_FALSE(BitIdentical(sharp.radiance, blurred.radiance));
}

}  // namespace
}  // namespace loopbench::sim
