#include "sim/scene/mesh_loader.h"

#include <gtest/gtest.h>

#include <fstream>

#include "sim/scene/scene_loader.h"
#include "tests/testing/paths.h"

namespace loopbench::sim {
namespace {

namespace fs = std::filesystem;

void WriteText(const fs::path& file, const std::string& text) {
  std::ofstream out(file);
  out << text;
}

// One unit quad in the z = 0 plane as two triangles, with UVs.
constexpr const char* kQuadObj = R"(v 0 0 0
v 1 0 0
v 1 1 0
v 0 1 0
vt 0 0
vt 1 0
vt 1 1
vt 0 1
f 1/1 2/2 3/3 4/4
)";

// A tetrahedron without UVs (PLY).
constexpr const char* kTetraPly = R"(ply
format ascii 1.0
element vertex 4
property float x
property float y
property float z
element face 4
property list uchar int vertex_indices
end_header
0 0 0
1 0 0
0 1 0
0 0 1
3 0 2 1
3 0 1 3
3 0 3 2
3 1 2 3
)";

Scene LoadWithMesh(const fs::path& folder, const std::string& mesh_object) {
  const fs::path file = folder / "scene.json";
  WriteText(file, R"({"materials": [{"name": "m", "color": [0.5, 0.5, 0.5], "texture_size_m": 0.5}], "objects": [)" + mesh_object + "]}");
  return LoadScene(file);
}

TEST(MeshLoader, ObjQuadIsTriangulatedAndTransformed) {
  loopbench::testing::ScratchDir dir;
  fs::create_directories(dir.path() / "meshes");
  WriteText(dir.path() / "meshes" / "quad.obj", kQuadObj);
  const Scene scene = LoadWithMesh(dir.path(), R"({"type": "mesh", "file": "meshes/quad.obj", "material": "m",
      "transform": {"translation": [1, 2, 3], "rotation_deg": [0, 0, 90], "scale": 2.0}})");
  ASSERT_EQ(scene.meshes.size(), 1u);
  const TriangleMesh& mesh = scene.meshes[0];
  EXPECT_EQ(mesh.material, 0);
  ASSERT_EQ(mesh.triangles.size(), 2u);
  // assimp may duplicate vertices per face; every vertex still lies on the transformed quad.
  ASSERT_GE(mesh.positions_in_world_m.size(), 4u);
  ASSERT_EQ(mesh.uvs.size(), mesh.positions_in_world_m.size());
  // (1, 0, 0) scaled by 2, turned 90 deg about z -> (0, 2, 0), moved by (1, 2, 3) -> (1, 4, 3).
  bool found_corner = false;
  for (size_t i = 0; i < mesh.positions_in_world_m.size(); ++i) {
    const Eigen::Vector3f& p = mesh.positions_in_world_m[i];
    EXPECT_NEAR(p.z(), 3.0f, 1e-5f);
    EXPECT_GE(p.x(), -1.0f - 1e-5f);
    EXPECT_LE(p.x(), 1.0f + 1e-5f);
    if ((p - Eigen::Vector3f(1, 4, 3)).norm() < 1e-5f) {
      found_corner = true;
      // File UV (1, 0) with v flipped to grow downwards.
      EXPECT_NEAR(mesh.uvs[i].x(), 1.0f, 1e-6f);
      EXPECT_NEAR(mesh.uvs[i].y(), 1.0f, 1e-6f);
    }
  }
  EXPECT_TRUE(found_corner);
}

TEST(MeshLoader, PlyWithoutUvsGetsBoxProjection) {
  loopbench::testing::ScratchDir dir;
  WriteText(dir.path() / "tetra.ply", kTetraPly);
  const Scene scene = LoadWithMesh(dir.path(), R"({"type": "mesh", "file": "tetra.ply", "material": "m",
      "transform": {"translation": [0, 0, 1]}})");
  size_t triangles = 0, vertices = 0;
  for (const TriangleMesh& mesh : scene.meshes) {
    triangles += mesh.triangles.size();
    vertices += mesh.positions_in_world_m.size();
    for (const Eigen::Vector3f& p : mesh.positions_in_world_m) EXPECT_GE(p.z(), 1.0f - 1e-6f);
  }
  EXPECT_EQ(triangles, 4u);
  EXPECT_EQ(vertices, 12u);  // box projection gives every triangle its own vertices
  // The face on z = 1 (file z = 0) projects along z: uv = (x, -y) / 0.5.
  const TriangleMesh& mesh = scene.meshes.at(0);
  for (size_t i = 0; i < mesh.positions_in_world_m.size(); ++i) {
    const Eigen::Vector3f& p = mesh.positions_in_world_m[i];
    if (i < 3) {
      EXPECT_NEAR(mesh.uvs[i].x(), p.x() / 0.5f, 1e-6f);
      EXPECT_NEAR(mesh.uvs[i].y(), -p.y() / 0.5f, 1e-6f);
    }
  }
}

TEST(MeshLoader, MaterialFromTheFileWhenTheSceneGivesNone) {
  loopbench::testing::ScratchDir dir;
  WriteText(dir.path() / "coloured.mtl", "newmtl paint\nKd 0.1 0.2 0.3\n");
  WriteText(dir.path() / "coloured.obj", std::string("mtllib coloured.mtl\nusemtl paint\n") + kQuadObj);
  const Scene scene = LoadWithMesh(dir.path(), R"({"type": "mesh", "file": "coloured.obj"})");
  ASSERT_EQ(scene.meshes.size(), 1u);
  const Material& material = scene.materials.at(static_cast<size_t>(scene.meshes[0].material));
  EXPECT_EQ(material.name, "coloured.obj:paint");
  // Kd 0.3 is stored as the 8-bit code of sqrt(0.3): 0.5477 * 255 -> 140.
  EXPECT_EQ(material.albedo->Sample(0.5f, 0.5f, 0).b, Texture::Decode(140));
  EXPECT_NEAR(material.albedo->Sample(0.5f, 0.5f, 0).b, 0.3f, Texture::QuantisationBound(0.3f));
}

TEST(MeshLoader, TransformAppliesScaleThenRotationThenTranslation) {
  MeshTransform transform;
  transform.translation = {1, 0, 0};
  transform.rotation_deg = {90, 0, 0};
  transform.scale = 3;
  const Eigen::Vector3d p = transform.WorldFromMesh() * Eigen::Vector3d(0, 1, 0);
  EXPECT_NEAR((p - Eigen::Vector3d(1, 0, 3)).norm(), 0, 1e-12);
}

}  // namespace
}  // namespace loopbench::sim
