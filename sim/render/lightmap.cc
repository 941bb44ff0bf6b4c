#include "sim/render/lightmap.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <Eigen/Geometry>
#include <cmath>
#include <limits>

#include "slam/io/error.h"

namespace loopbench::sim {
namespace {

// Closest point of triangle (a, b, c) to p (Ericson, Real-Time Collision Detection, 5.1.5).
Eigen::Vector3d ClosestPointOnTriangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                       const Eigen::Vector3d& c) {
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + d1 / (d1 - d3) * ab;
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + d2 / (d2 - d6) * ac;
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) return b + (d4 - d3) / ((d4 - d3) + (d5 - d6)) * (c - b);
  const double denominator = va + vb + vc;
  if (!(denominator > 0)) return a;  // degenerate triangle
  return a + ab * (vb / denominator) + ac * (vc / denominator);
}

struct TriangleJob {
  Eigen::Vector3d p0, edge_u, edge_v, normal;  // normal: unit, (p1 - p0) x (p2 - p0); zero if degenerate
  std::size_t front_offset = 0, back_offset = 0;
  bool has_front = false, has_back = false;
  int nu = 2, nv = 2;
};

int SamplesAlong(double edge_m, double spacing_m) {
  const double intervals = std::ceil(edge_m / spacing_m);
  if (!(intervals < Lightmaps::kMaxSamplesPerAxis - 1)) return Lightmaps::kMaxSamplesPerAxis;
  return std::max(2, static_cast<int>(intervals) + 1);
}

}  // namespace

Lightmaps::Lightmaps(const Scene& scene, double spacing_m) {
  LB_CHECK(spacing_m > 0, "the lightmap spacing must be positive");
  ambient_ = {scene.ambient.r, scene.ambient.g, scene.ambient.b, 0};
  triangles_.resize(scene.meshes.size());

  // Pass 1 (serial, cheap): grid size and which sides any light reaches; fixes the layout.
  std::vector<TriangleJob> jobs;
  std::size_t total = 0;
  for (const TriangleMesh& mesh : scene.meshes) {
    for (const Eigen::Vector3i& triangle : mesh.triangles) {
      TriangleJob job;
      job.p0 = mesh.positions_in_world_m[triangle[0]].cast<double>();
      const Eigen::Vector3d p1 = mesh.positions_in_world_m[triangle[1]].cast<double>();
      const Eigen::Vector3d p2 = mesh.positions_in_world_m[triangle[2]].cast<double>();
      job.edge_u = p1 - job.p0;
      job.edge_v = p2 - job.p0;
      const Eigen::Vector3d cross = job.edge_u.cross(job.edge_v);
      if (cross.norm() > 0) job.normal = cross.normalized();
      else job.normal.setZero();
      double nearest_m = std::numeric_limits<double>::infinity();
      for (const PointLight& light : scene.lights) {
        const double side = job.normal.dot(light.position_in_world_m - job.p0);  // constant over the plane
        if (side > 0) job.has_front = true;
        if (side < 0) job.has_back = true;
        if (side != 0) {
          nearest_m = std::min(nearest_m, (light.position_in_world_m -
                                           ClosestPointOnTriangle(light.position_in_world_m, job.p0, p1, p2)).norm());
        }
      }
      const double spacing = std::min(spacing_m, kRelativeSpacing * nearest_m);
      job.nu = SamplesAlong(job.edge_u.norm(), spacing);
      job.nv = SamplesAlong(job.edge_v.norm(), spacing);
      const std::size_t count = static_cast<std::size_t>(job.nu) * static_cast<std::size_t>(job.nv);
      if (job.has_front) {
        job.front_offset = total;
        total += count;
      }
      if (job.has_back) {
        job.back_offset = total;
        total += count;
      }
      jobs.push_back(job);
    }
  }
  // Float indices of the texels (4 per texel) must fit the 32-bit lanes of a SIMD gather.
  LB_CHECK(total < (std::size_t{1} << 29), "the lightmaps need more than 2^29 samples");
  texels_.resize(total);

  // Pass 2 (parallel over triangles, each sample on its own): the irradiance.
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, jobs.size()), [&](const tbb::blocked_range<std::size_t>& range) {
    for (std::size_t k = range.begin(); k != range.end(); ++k) {
      const TriangleJob& job = jobs[k];
      for (int side = 0; side < 2; ++side) {
        if (!(side == 0 ? job.has_front : job.has_back)) continue;
        const Eigen::Vector3d normal = side == 0 ? job.normal : Eigen::Vector3d(-job.normal);
        LightmapTexel* grid = texels_.data() + (side == 0 ? job.front_offset : job.back_offset);
        for (int j = 0; j < job.nv; ++j) {
          for (int i = 0; i < job.nu; ++i) {
            const Eigen::Vector3d point = job.p0 + (static_cast<double>(i) / (job.nu - 1)) * job.edge_u +
                                          (static_cast<double>(j) / (job.nv - 1)) * job.edge_v;
            double rgb[3] = {scene.ambient.r, scene.ambient.g, scene.ambient.b};
            for (const PointLight& light : scene.lights) {
              const Eigen::Vector3d to_light = light.position_in_world_m - point;
              const double cos_times_distance = normal.dot(to_light);
              if (!(cos_times_distance > 0)) continue;
              const double distance2 = to_light.squaredNorm();
              const double weight = cos_times_distance / (distance2 * std::sqrt(distance2));
              rgb[0] += light.intensity.r * weight;
              rgb[1] += light.intensity.g * weight;
              rgb[2] += light.intensity.b * weight;
            }
            grid[static_cast<std::size_t>(j) * job.nu + i] =
                LightmapTexel{static_cast<float>(rgb[0]), static_cast<float>(rgb[1]), static_cast<float>(rgb[2]), 0};
          }
        }
      }
    }
  });

  red_.assign(kRedPaddingFront + texels_.size() + kRedPaddingBack, 0.0f);
  for (std::size_t t = 0; t < texels_.size(); ++t) red_[kRedPaddingFront + t] = texels_[t].r;

  // Pass 3: pointers into the finished texel array.
  std::size_t k = 0;
  for (std::size_t mesh_index = 0; mesh_index < scene.meshes.size(); ++mesh_index) {
    std::vector<TriangleLightmap>& maps = triangles_[mesh_index];
    maps.resize(scene.meshes[mesh_index].triangles.size());
    for (TriangleLightmap& map : maps) {
      const TriangleJob& job = jobs[k++];
      map.front = job.has_front ? texels_.data() + job.front_offset : nullptr;
      map.back = job.has_back ? texels_.data() + job.back_offset : nullptr;
      map.front_index = job.has_front ? static_cast<int>(job.front_offset) : -1;
      map.back_index = job.has_back ? static_cast<int>(job.back_offset) : -1;
      map.nu = job.nu;
      map.nv = job.nv;
      map.max_i = static_cast<float>(job.nu - 1);
      map.max_j = static_cast<float>(job.nv - 1);
    }
  }
}

}  // namespace loopbench::sim
