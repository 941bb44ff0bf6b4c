#include "sim/render/stereo_renderer.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/partitioner.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstddef>
#include <cstring>
#include <limits>

#if defined(__SSE2__)
#include <xmmintrin.h>
#endif
#if defined(__AVX2__)
#include <immintrin.h>
#endif

#include "sim/render/camera_rays.h"
#include "sim/render/embree_scene.h"
#include "sim/render/lightmap.h"
#include "sim/render/packet_shading.h"
#include "slam/io/error.h"

namespace loopbench::sim {
namespace {

// Packets traced before any of them is shaded (see render_tile): a 16-pixel tile at 1 spp. Office
// render / trace 1.46 -> 1.42 against tracing one packet ahead of shading (1.59 -> 1.53 at 320 x 240).
constexpr int kBatch = 16;

// Where a 4x4 block's radiance and depth go: kPacketSide rows (row k starts at radiance + k *
// radiance_stride floats, pixel x at channels * x), and the same for depth (null: no depth).
struct BlockRows {
  float* radiance = nullptr;
  std::ptrdiff_t radiance_stride = 0;
  float* depth = nullptr;
  std::ptrdiff_t depth_stride = 0;
  float* Radiance(int row) const { return radiance + row * radiance_stride; }
  float* Depth(int row) const { return depth + row * depth_stride; }
};

// One row of a tile's strip into the image: non-temporal stores when the row covers whole cache
// lines of the image (a 16-pixel tile on a row aligned to 64 bytes: the usual case), so that
// the store does not first read lines it overwrites whole; else a plain copy. The caller fences
// (_mm_sfence) before the image is read.
void WriteStripRow(const float* strip_row, int num_floats, float* image_row) {
#if defined(__SSE2__)
  constexpr int kLineFloats = 16;
  if (reinterpret_cast<std::uintptr_t>(image_row) % 64 == 0 && num_floats % kLineFloats == 0) {
    for (int k = 0; k < num_floats; k += kLineFloats) {
#if defined(LOOPBENCH_SIM_AVX512)
      _mm512_stream_ps(image_row + k, _mm512_load_ps(strip_row + k));
#else
      for (int q = 0; q < kLineFloats; q += 4) _mm_stream_ps(image_row + k + q, _mm_load_ps(strip_row + k + q));
#endif
    }
    return;
  }
#endif
  std::memcpy(image_row, strip_row, sizeof(float) * static_cast<std::size_t>(num_floats));
}

#if defined(LOOPBENCH_SIM_AVX512)
// StoreBlock() of grey radiance (channel 0 of the sum): per row four floats and four depths
// (none when rows.depth is null).
void StoreGreyBlock(const float* sum, const float* depth, const int* valid, float inv_count, int bx,
                    const BlockRows& rows) {
  const __m512 grey = _mm512_mul_ps(_mm512_loadu_ps(sum), _mm512_set1_ps(inv_count));
  alignas(64) float scaled[kPacketSize];
  _mm512_store_ps(scaled, grey);
  const __mmask16 lane_valid = _mm512_test_epi32_mask(_mm512_loadu_si512(valid), _mm512_loadu_si512(valid));
  for (int row = 0; row < kPacketSide; ++row) {
    const __mmask8 row_valid = static_cast<__mmask8>((lane_valid >> (kPacketSide * row)) & 0xFu);
    if (row_valid == 0) continue;
    const int p = kPacketSide * row;
    _mm_mask_storeu_ps(rows.Radiance(row) + bx, row_valid, _mm_load_ps(scaled + p));
    if (rows.depth != nullptr) _mm_mask_storeu_ps(rows.Depth(row) + bx, row_valid, _mm_loadu_ps(depth + p));
  }
}

// The 4x4 block's radiance (sum times inv_count) and depth into `rows` (a tile's strip) at
// column bx: per row four pixels of interleaved R, G, B (12 floats) in one masked store, and
// four depths.
void StoreBlock(const float (*sum)[kPacketSize], const float* depth, const int* valid, float inv_count, int bx,
                const BlockRows& rows) {
  const __m512 scale = _mm512_set1_ps(inv_count);
  const __m512 r = _mm512_mul_ps(_mm512_loadu_ps(sum[0]), scale);
  const __m512 g = _mm512_mul_ps(_mm512_loadu_ps(sum[1]), scale);
  const __m512 b = _mm512_mul_ps(_mm512_loadu_ps(sum[2]), scale);
  const __mmask16 lane_valid = _mm512_test_epi32_mask(_mm512_loadu_si512(valid), _mm512_loadu_si512(valid));
  for (int row = 0; row < kPacketSide; ++row) {
    const unsigned row_valid = (lane_valid >> (kPacketSide * row)) & 0xFu;
    if (row_valid == 0) continue;
    // Element 3k + c of the row is channel c of pixel k: from r and g first (index < 16: r,
    // else g), then b (index >= 16) merged in.
    const int p = kPacketSide * row;
    const __m512i rg = _mm512_setr_epi32(p, p + 16, 0, p + 1, p + 17, 0, p + 2, p + 18, 0, p + 3, p + 19, 0, 0, 0, 0, 0);
    const __m512i with_b =
        _mm512_setr_epi32(0, 1, p + 16, 3, 4, p + 17, 6, 7, p + 18, 9, 10, p + 19, 12, 13, 14, 15);
    const __m512 pixels = _mm512_permutex2var_ps(_mm512_permutex2var_ps(r, rg, g), with_b, b);
    __mmask16 store = 0;
    for (int k = 0; k < kPacketSide; ++k) {
      if ((row_valid >> k) & 1u) store |= static_cast<__mmask16>(0x7u << (3 * k));
    }
    _mm512_mask_storeu_ps(rows.Radiance(row) + 3 * bx, store, pixels);
    if (rows.depth != nullptr) {
      _mm_mask_storeu_ps(rows.Depth(row) + bx, static_cast<__mmask8>(row_valid), _mm_loadu_ps(depth + p));
    }
  }
}
#endif

}  // namespace

struct StereoRenderer::Impl {
  explicit Impl(const Scene& scene, int threads)
      : embree(scene), arena(threads > 0 ? threads : tbb::task_arena::automatic) {}
  EmbreeScene embree;
  mutable tbb::task_arena arena;
  std::unique_ptr<Lightmaps> lightmaps;  // baked lighting, when used
  Shader shader;
};

StereoRenderer::StereoRenderer(const Scene& scene, const geometry::StereoRig& rig, RenderOptions options)
    : rig_(rig), options_(options) {
  options_.Check();
  LB_CHECK(rig_.camera.width_px > 0 && rig_.camera.height_px > 0 && rig_.camera.fx_px > 0 && rig_.camera.fy_px > 0,
           "the stereo rig needs a positive image size and focal length");
  impl_ = std::make_unique<Impl>(scene, options_.threads);
  Shader& shader = impl_->shader;
  if (!options_.shadows && !options_.exact_lighting) {
    impl_->arena.execute([&] { impl_->lightmaps = std::make_unique<Lightmaps>(scene, options_.lightmap_spacing_m); });
    shader.lightmaps = impl_->lightmaps.get();
  }
  shader.scene = impl_->embree.handle();
  shader.meshes = impl_->embree.meshes();
  for (const PointLight& light : scene.lights) {
    Light data;
    for (int c = 0; c < 3; ++c) data.position[c] = static_cast<float>(light.position_in_world_m[c]);
    data.intensity[0] = light.intensity.r;
    data.intensity[1] = light.intensity.g;
    data.intensity[2] = light.intensity.b;
    shader.lights.push_back(data);
  }
  shader.ambient[0] = scene.ambient.r;
  shader.ambient[1] = scene.ambient.g;
  shader.ambient[2] = scene.ambient.b;
  shader.background[0] = scene.background.r;
  shader.background[1] = scene.background.g;
  shader.background[2] = scene.background.b;
  shader.shadows = options_.shadows;
  shader.mipmapping = options_.mipmapping;
  // Grey radiance is the luminance of the colour render only when every light and the ambient
  // term are grey: then the irradiance is grey, and luminance(albedo * E) = luminance(albedo) E.
  auto is_grey = [](const Rgb& c) { return c.r == c.g && c.g == c.b; };
  bool grey_lighting = is_grey(scene.ambient);
  for (const PointLight& light : scene.lights) grey_lighting = grey_lighting && is_grey(light.intensity);
  shader.grey = options_.grey_radiance && grey_lighting;
  if (shader.grey) {
    shader.background[0] = Luminance(scene.background);
  }
}

bool StereoRenderer::grey_radiance() const { return impl_->shader.grey; }

StereoRenderer::~StereoRenderer() = default;

const EmbreeScene& StereoRenderer::embree_scene() const { return impl_->embree; }

void StereoRenderer::RunInArena(const std::function<void()>& work) const { impl_->arena.execute(work); }

RenderedView StereoRenderer::RenderView(const geometry::Rigid3d& world_from_cam) const {
  RenderedView view;
  Render({{{world_from_cam}, true, &view}});
  return view;
}

void StereoRenderer::RenderView(const geometry::Rigid3d& world_from_cam, RenderedView* view) const {
  Render({{{world_from_cam}, true, view}});
}

StereoRenderer::StereoViews StereoRenderer::RenderStereo(const geometry::Rigid3d& world_from_left_cam) const {
  StereoViews views;
  RenderStereo(world_from_left_cam, &views);
  return views;
}

void StereoRenderer::RenderStereo(const geometry::Rigid3d& world_from_left_cam, StereoViews* views) const {
  const geometry::Rigid3d world_from_right_cam = world_from_left_cam * rig_.RightFromLeft().Inverse();
  Render({{{world_from_left_cam}, true, &views->left}, {{world_from_right_cam}, false, &views->right}});
}

RenderedView StereoRenderer::RenderViewBlurred(const std::vector<geometry::Rigid3d>& world_from_cam_samples) const {
  LB_CHECK(!world_from_cam_samples.empty(), "motion blur needs at least one pose");
  RenderedView view;
  Render({{world_from_cam_samples, true, &view}});
  return view;
}

namespace {

// A thread's staging rows for one row of blocks of a tile (see render_tile): radiance and depth,
// each row starting on a 64-byte boundary.
struct TileStrip {
  std::vector<float> storage;
  BlockRows rows;  // into storage
  void Allocate(int tile_px, int channels) {
    auto round_up = [](std::ptrdiff_t n) { return (n + 15) / 16 * 16; };  // whole 64-byte lines
    rows.radiance_stride = round_up(static_cast<std::ptrdiff_t>(tile_px) * channels);
    rows.depth_stride = round_up(tile_px);
    storage.assign(static_cast<std::size_t>(kPacketSide * (rows.radiance_stride + rows.depth_stride) + 16), 0.0f);
    const std::uintptr_t start = reinterpret_cast<std::uintptr_t>(storage.data());
    rows.radiance = storage.data() + ((64 - start % 64) % 64) / sizeof(float);
    rows.depth = rows.radiance + kPacketSide * rows.radiance_stride;
  }
};

// One view of a Render() call, set up for its tiles.
struct ViewSetup {
  std::vector<CameraRays> cameras;  // one per pose sample (motion blur)
  bool with_depth = true;
  RenderedView* view = nullptr;
};

}  // namespace

void StereoRenderer::Render(const std::vector<ViewJob>& jobs) const {
  const geometry::PinholeCamera& camera = rig_.camera;
  const int width = camera.width_px;
  const int height = camera.height_px;
  std::vector<ViewSetup> setups(jobs.size());
  for (std::size_t k = 0; k < jobs.size(); ++k) {
    const ViewJob& job = jobs[k];
    LB_CHECK(!job.world_from_cam_samples.empty() && job.out != nullptr, "a view to render needs a pose and an output");
    ViewSetup& setup = setups[k];
    for (const geometry::Rigid3d& pose : job.world_from_cam_samples) setup.cameras.emplace_back(camera, pose);
    setup.with_depth = job.with_depth;
    setup.view = job.out;
    // A no-op when the buffer fits already.
    setup.view->radiance.create(height, width, impl_->shader.grey ? CV_32FC1 : CV_32FC3);
    if (job.with_depth) {
      setup.view->depth_m.create(height, width, CV_32FC1);
    } else {
      setup.view->depth_m.release();
    }
  }

  const int side = static_cast<int>(std::lround(std::sqrt(options_.samples_per_pixel)));
  // Depth must be the pixel-centre ray; an odd grid has a sample there, an even one does not.
  const bool centre_is_a_sample = side % 2 == 1;
  const float footprint_per_depth = static_cast<float>(1.0 / (camera.fx_px * side));
  float offsets[4];
  for (int s = 0; s < side; ++s) offsets[s] = (static_cast<float>(s) + 0.5f) / static_cast<float>(side) - 0.5f;

  const int tile = options_.tile_size_px;
  const int tiles_x = (width + tile - 1) / tile;
  const int tiles_y = (height + tile - 1) / tile;
  const Shader& shader = impl_->shader;
  std::vector<TileStrip> strips(static_cast<std::size_t>(impl_->arena.max_concurrency()));
  for (TileStrip& strip : strips) strip.Allocate(tile, shader.grey ? 1 : 3);

  auto render_tile = [&](const ViewSetup& setup, int tile_index) {
    const std::vector<CameraRays>& cameras = setup.cameras;
    const bool with_depth = setup.with_depth;
    RenderedView& view = *setup.view;
    const float inv_count = 1.0f / static_cast<float>(cameras.size() * side * side);
    const int tx0 = (tile_index % tiles_x) * tile;
    const int ty0 = (tile_index / tiles_x) * tile;
    const int x_end = std::min(tx0 + tile, width);
    const int y_end = std::min(ty0 + tile, height);
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;  // primary rays of a 4x4 block
    // Each row of blocks is stored into a strip of kPacketSide rows first and then written to
    // the image row by row (WriteStripRow): a block alone writes a quarter of a cache line per
    // row, which made the store read every line of the image first.
    const int channels = shader.grey ? 1 : 3;
    TileStrip& strip = strips[static_cast<std::size_t>(tbb::this_task_arena::current_thread_index())];
    BlockRows rows = strip.rows;
    if (!with_depth) rows.depth = nullptr;

    // The tile's blocks row by row, each traced `samples` times (pose, then subpixel row and
    // column), in batches of packets: a batch is traced, then shaded, so that the shading's
    // chains of dependent loads (hit, triangle, lightmap, texture) of consecutive packets overlap
    // instead of each waiting at the end of its own packet's trace. The order of the additions
    // into each block's sum is unchanged, so are the bits.
    const int blocks_x = (x_end - tx0 + kPacketSide - 1) / kPacketSide;
    const int blocks_y = (y_end - ty0 + kPacketSide - 1) / kPacketSide;
    const int samples = static_cast<int>(cameras.size()) * side * side;
    const int depth_sample = (side / 2) * side + side / 2;  // pose 0's centre ray, if a sample
    const int num_packets = blocks_x * blocks_y * samples;
    struct Block {
      alignas(64) float sum[3][kPacketSize];  // per channel, per lane
      alignas(64) float depth[kPacketSize];
      alignas(64) int valid[kPacketSize];
    };
    struct Traced {
      RTCRayHit16 packet;
      alignas(64) int valid[kPacketSize];
    };
    // A batch's packets belong to at most kBatch consecutive blocks (the first may have begun in
    // the batch before), and every earlier block is complete and stored: kBatch slots suffice.
    Traced traced[kBatch];  // packet n in traced[n % kBatch]
    Block blocks[kBatch];   // block b in blocks[b % kBatch]
    for (int n0 = 0; n0 < num_packets; n0 += kBatch) {
      const int n1 = std::min(n0 + kBatch, num_packets);
      for (int n = n0; n < n1; ++n) {
        const int b = n / samples, s = n % samples;
        const int bx = tx0 + kPacketSide * (b % blocks_x), by = ty0 + kPacketSide * (b / blocks_x);
        Block& block = blocks[b % kBatch];
        Traced& out = traced[n % kBatch];
        if (s == 0) {
          std::memset(block.sum, 0, sizeof(block.sum));
          if (with_depth && !centre_is_a_sample) {
            cameras[0].FillPacket(bx, by, 0, 0, &out.packet, out.valid);
            rtcIntersect16(out.valid, shader.scene, &context, &out.packet);
            std::memcpy(block.depth, out.packet.ray.tfar, sizeof(block.depth));
          }
        }
        const int pose = s / (side * side), sy = (s / side) % side, sx = s % side;
        cameras[static_cast<std::size_t>(pose)].FillPacket(bx, by, offsets[sx], offsets[sy], &out.packet, out.valid);
        rtcIntersect16(out.valid, shader.scene, &context, &out.packet);
        if (s == 0) std::memcpy(block.valid, out.valid, sizeof(block.valid));
        if (with_depth && centre_is_a_sample && s == depth_sample) {
          std::memcpy(block.depth, out.packet.ray.tfar, sizeof(block.depth));  // +inf on a miss
        }
      }
      for (int n = n0; n < n1; ++n) {
        const int b = n / samples;
        Block& block = blocks[b % kBatch];
        const Traced& in = traced[n % kBatch];
        ShadePacket(shader, in.packet, in.valid, footprint_per_depth, block.sum);
        if (n % samples != samples - 1) continue;
        // The block is complete: into the strip, and the strip into the image after a row's last.
        const int column = b % blocks_x;
        const int sx0 = kPacketSide * column;  // the block's first column in the strip
#if defined(LOOPBENCH_SIM_AVX512)
        if (shader.grey) {
          StoreGreyBlock(block.sum[0], block.depth, block.valid, inv_count, sx0, rows);
        } else {
          StoreBlock(block.sum, block.depth, block.valid, inv_count, sx0, rows);
        }
#else
        for (int i = 0; i < kPacketSize; ++i) {
          if (block.valid[i] == 0) continue;
          const int x = sx0 + i % kPacketSide;
          const int row = i / kPacketSide;
          float* pixel = rows.Radiance(row) + channels * x;
          for (int c = 0; c < channels; ++c) pixel[c] = block.sum[c][i] * inv_count;
          if (with_depth) rows.Depth(row)[x] = block.depth[i];
        }
#endif
        if (column != blocks_x - 1) continue;
        const int by = ty0 + kPacketSide * (b / blocks_x);
        const int tile_width = x_end - tx0;
        for (int row = 0; row < kPacketSide && by + row < y_end; ++row) {
          WriteStripRow(rows.Radiance(row), channels * tile_width, view.radiance.ptr<float>(by + row) + channels * tx0);
          if (with_depth) WriteStripRow(rows.Depth(row), tile_width, view.depth_m.ptr<float>(by + row) + tx0);
        }
      }
    }
#if defined(__SSE2__)
    _mm_sfence();  // the non-temporal stores of WriteStripRow() are visible before the tile ends
#endif
  };

  // One pass over the tiles for all views (a stereo pair: one parallel loop instead of two), each
  // tile in every view before the next. Measured on the office at 640x480 against a pass per view
  // and against prefetching the next packet's texels: no difference beyond the noise (the shading
  // is bound by arithmetic, not by cache misses).
  impl_->arena.execute([&] {
    tbb::parallel_for(
        tbb::blocked_range<int>(0, tiles_x * tiles_y, 1),
        [&](const tbb::blocked_range<int>& range) {
          for (int t = range.begin(); t != range.end(); ++t) {
            for (const ViewSetup& setup : setups) render_tile(setup, t);
          }
        },
        tbb::simple_partitioner());
  });
  impl_->embree.device().ThrowIfError("rendering");
}

}  // namespace loopbench::sim
