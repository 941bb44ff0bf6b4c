#include "sim/scene/scene_loader.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <fstream>
#include <functional>
#include <set>

#include "slam/io/error.h"
#include "tests/testing/paths.h"

namespace loopbench::sim {
namespace {

namespace fs = std::filesystem;

size_t CountTriangles(const Scene& scene) {
  size_t n = 0;
  for (const TriangleMesh& mesh : scene.meshes) n += mesh.triangles.size();
  return n;
}

void WriteText(const fs::path& file, const std::string& text) {
  std::ofstream out(file);
  out << text;
}

// A minimal scene around one object; `extra_material` is appended to the material list.
std::string SceneWith(const std::string& object, const std::string& extra_material = "") {
  return R"({"materials": [{"name": "grey", "color": [0.5, 0.5, 0.5]})" + (extra_material.empty() ? "" : ", " + extra_material) +
         R"(], "objects": [)" + object + R"(], "lights": [{"position": [0, 0, 2], "intensity": 1.0}]})";
}

// Whether the segment from `origin` along `direction` (length `length_m`) crosses a triangle.
bool SegmentHitsScene(const Scene& scene, const Eigen::Vector3f& origin, const Eigen::Vector3f& direction, float length_m) {
  for (const TriangleMesh& mesh : scene.meshes) {
    for (const Eigen::Vector3i& t : mesh.triangles) {
      const Eigen::Vector3f& a = mesh.positions_in_world_m[t[0]];
      const Eigen::Vector3f e1 = mesh.positions_in_world_m[t[1]] - a, e2 = mesh.positions_in_world_m[t[2]] - a;
      const Eigen::Vector3f p = direction.cross(e2);
      const float det = e1.dot(p);
      if (std::fabs(det) < 1e-9f) continue;
      const Eigen::Vector3f s = origin - a;
      const float u = s.dot(p) / det;
      const Eigen::Vector3f q = s.cross(e1);
      const float v = direction.dot(q) / det, dist = e2.dot(q) / det;
      if (u >= 0 && v >= 0 && u + v <= 1 && dist >= 0 && dist <= length_m) return true;
    }
  }
  return false;
}

void ExpectThrowsNaming(const std::function<void()>& load, const std::string& file, const std::string& text) {
  try {
    load();
    FAIL() << "expected InputError naming " << file;
  } catch (const InputError& error) {
    EXPECT_NE(std::string(error.what()).find(file), std::string::npos) << error.what();
    EXPECT_NE(std::string(error.what()).find(text), std::string::npos) << error.what();
  }
}

TEST(SceneLoader, EveryBuiltInSceneLoadsAndIsConsistent) {
  const fs::path folder = loopbench::testing::SourceDir() / "scenes";
  for (const char* name : {"test_box", "office", "corridor", "lobby", "twin_corridors"}) {
    SCOPED_TRACE(name);
    const Scene scene = LoadScene(folder / (std::string(name) + ".json"));
    EXPECT_EQ(scene.name, name);
    EXPECT_GT(CountTriangles(scene), 0u);
    EXPECT_FALSE(scene.lights.empty());
    for (const Material& material : scene.materials) {
      ASSERT_NE(material.albedo, nullptr);
      EXPECT_GT(material.texture_size_m, 0);
    }
    for (const TriangleMesh& mesh : scene.meshes) {
      ASSERT_GE(mesh.material, 0);
      ASSERT_LT(mesh.material, static_cast<int>(scene.materials.size()));
      ASSERT_EQ(mesh.uvs.size(), mesh.positions_in_world_m.size()) << mesh.name;
      for (const Eigen::Vector3i& t : mesh.triangles) {
        for (int k = 0; k < 3; ++k) {
          ASSERT_GE(t[k], 0);
          ASSERT_LT(t[k], static_cast<int>(mesh.positions_in_world_m.size())) << mesh.name;
        }
      }
    }
  }
}

TEST(SceneLoader, OfficeLoopIsFreeAndDoorIsOpen) {
  const Scene scene = LoadScene(loopbench::testing::SourceDir() / "scenes" / "office.json");
  // The robot's loop at camera height: nothing between consecutive corners.
  const std::vector<Eigen::Vector3f> loop = {{2.5f, 2, 1.2f}, {5.5f, 2, 1.2f}, {5.5f, 4, 1.2f}, {2.5f, 4, 1.2f}};
  for (size_t i = 0; i < loop.size(); ++i) {
    const Eigen::Vector3f d = loop[(i + 1) % loop.size()] - loop[i];
    EXPECT_FALSE(SegmentHitsScene(scene, loop[i], d.normalized(), d.norm())) << "leg " << i;
  }
  // Through the door (x = 8, y = 3) into the exit room and back is free at 1.2 m.
  EXPECT_FALSE(SegmentHitsScene(scene, {6.0f, 3.0f, 1.2f}, {1, 0, 0}, 4.0f));
  // Beside the door the wall is closed.
  EXPECT_TRUE(SegmentHitsScene(scene, {6.0f, 2.0f, 1.2f}, {1, 0, 0}, 4.0f));
}

TEST(SceneLoader, RoomDoorLeavesAHole) {
  loopbench::testing::ScratchDir dir;
  const fs::path file = dir.path() / "room.json";
  WriteText(file, SceneWith(R"({"type": "room", "min": [0, 0, 0], "max": [4, 3, 2.5], "walls": "grey", "floor": "grey",
      "ceiling": "grey", "doors": [{"wall": "+x", "center_m": 1.5, "width_m": 1.0, "height_m": 2.0},
                                   {"wall": "-y", "center_m": 2.5, "width_m": 0.8, "height_m": 1.0, "sill_m": 0.9}]})"));
  const Scene scene = LoadScene(file);
  // Rays from the centre through the door centres leave the room; beside the doors they do not.
  const Eigen::Vector3f centre(2, 1.5f, 1.0f);
  EXPECT_FALSE(SegmentHitsScene(scene, centre, {1, 0, 0}, 10));
  EXPECT_TRUE(SegmentHitsScene(scene, {2, 0.6f, 1.0f}, {1, 0, 0}, 10));
  EXPECT_TRUE(SegmentHitsScene(scene, {2, 1.5f, 2.2f}, {1, 0, 0}, 10));  // above the door
  EXPECT_FALSE(SegmentHitsScene(scene, {2.5f, 1.5f, 1.4f}, {0, -1, 0}, 10));  // window
  EXPECT_TRUE(SegmentHitsScene(scene, {2.5f, 1.5f, 0.5f}, {0, -1, 0}, 10));   // below its sill
  EXPECT_TRUE(SegmentHitsScene(scene, centre, {-1, 0, 0}, 10));
  EXPECT_TRUE(SegmentHitsScene(scene, centre, {0, 0, 1}, 10));
  EXPECT_TRUE(SegmentHitsScene(scene, centre, {0, 0, -1}, 10));
}

TEST(SceneLoader, RoomFacesPointInwardsAndUvsAreMetric) {
  loopbench::testing::ScratchDir dir;
  const fs::path file = dir.path() / "room.json";
  WriteText(file, R"({"materials": [{"name": "m", "color": [0.5, 0.5, 0.5], "texture_size_m": 2.0}],
                      "objects": [{"type": "room", "min": [0, 0, 0], "max": [4, 3, 2.5], "walls": "m", "floor": "m", "ceiling": "m"}]})");
  const Scene scene = LoadScene(file);
  const Eigen::Vector3f centre(2, 1.5f, 1.25f);
  for (const TriangleMesh& mesh : scene.meshes) {
    for (const Eigen::Vector3i& t : mesh.triangles) {
      const Eigen::Vector3f& a = mesh.positions_in_world_m[t[0]];
      const Eigen::Vector3f& b = mesh.positions_in_world_m[t[1]];
      const Eigen::Vector3f& c = mesh.positions_in_world_m[t[2]];
      const Eigen::Vector3f normal = (b - a).cross(c - a);
      EXPECT_GT(normal.dot(centre - a), 0) << mesh.name;
      // One texture repeat per 2 m: UV distances are metres / 2.
      const Eigen::Vector2f uv_ab = mesh.uvs[t[1]] - mesh.uvs[t[0]];
      EXPECT_NEAR(uv_ab.norm(), (b - a).norm() / 2.0f, 1e-5f) << mesh.name;
    }
  }
}

TEST(SceneLoader, ErrorsNameTheFileAndThePlace) {
  loopbench::testing::ScratchDir dir;
  auto expect = [&](const std::string& name, const std::string& text, const std::string& message) {
    const fs::path file = dir.path() / name;
    WriteText(file, text);
    SCOPED_TRACE(name);
    ExpectThrowsNaming([&] { LoadScene(file); }, file.string(), message);
  };
  const std::string box = R"({"type": "box", "min": [0, 0, 0], "max": [1, 1, 1], "material": "grey"})";
  expect("malformed.json", R"({"materials": [}")", "");
  expect("unknown_key.json", SceneWith(R"({"type": "box", "min": [0, 0, 0], "max": [1, 1, 1], "material": "grey", "colour": 1})"),
         "objects[0].colour");
  expect("unknown_top_key.json", SceneWith(box).insert(1, R"("ambiant": 0.2, )"), "ambiant");
  expect("unknown_material.json", SceneWith(R"({"type": "box", "min": [0, 0, 0], "max": [1, 1, 1], "material": "gold"})"), "gold");
  expect("unknown_type.json", SceneWith(R"({"type": "sofa"})"), "sofa");
  expect("min_above_max.json", SceneWith(R"({"type": "box", "min": [0, 0, 2], "max": [1, 1, 1], "material": "grey"})"), "objects[0].max");
  expect("negative_size.json", SceneWith(R"({"type": "poster", "center": [0, 0, 1], "facing": "+x", "width_m": -1, "height_m": 1, "material": "grey"})"),
         "width_m");
  expect("nan.json", SceneWith(box, R"({"name": "t", "color": [0.5, 0.5, 0.5], "texture_size_m": NaN})"), "");
  expect("missing_texture.json", SceneWith(box, R"({"name": "photo", "image": "textures/nowhere.png"})"), "nowhere.png");
  expect("missing_mesh.json", SceneWith(R"({"type": "mesh", "file": "meshes/nowhere.obj", "material": "grey"})"), "nowhere.obj");
  expect("bad_family_key.json", SceneWith(box, R"({"name": "w", "procedural": {"type": "plaster", "rows": 3}})"),
         "materials[1].procedural.rows");
  expect("unknown_family.json", SceneWith(box, R"({"name": "w", "procedural": {"type": "marble"}})"), "marble");
  expect("door_outside.json",
         SceneWith(R"({"type": "room", "min": [0, 0, 0], "max": [4, 3, 2.5], "walls": "grey", "floor": "grey", "ceiling": "grey",
                      "doors": [{"wall": "+x", "center_m": 2.9, "width_m": 1.0}]})"),
         "doors[0].center_m");
}

TEST(SceneLoader, ImageTexturesAreDecodedAsSrgb) {
  loopbench::testing::ScratchDir dir;
  fs::create_directories(dir.path() / "textures");
  // A 2x1 binary PPM: white then mid-grey (sRGB 128 -> linear ~0.216).
  {
    std::ofstream out(dir.path() / "textures" / "two.ppm", std::ios::binary);
    out << "P6\n2 1\n255\n";
    const unsigned char pixels[6] = {255, 255, 255, 128, 128, 128};
    out.write(reinterpret_cast<const char*>(pixels), 6);
  }
  const fs::path file = dir.path() / "image.json";
  WriteText(file, SceneWith(R"({"type": "box", "min": [0, 0, 0], "max": [1, 1, 1], "material": "photo"})",
                            R"({"name": "photo", "image": "textures/two.ppm", "texture_size_m": 0.5})"));
  const Scene scene = LoadScene(file);
  const Texture& texture = *scene.materials.at(1).albedo;
  EXPECT_EQ(texture.width_px(), 2);
  EXPECT_EQ(texture.Sample(0.25f, 0.5f, 0).r, 1.0f);
  // sRGB 128 is linear 0.2158605, stored as the code of its square root: 0.4646 * 255 -> 118.
  EXPECT_EQ(texture.Sample(0.75f, 0.5f, 0).g, Texture::Decode(118));
  EXPECT_NEAR(texture.Sample(0.75f, 0.5f, 0).g, 0.2158605f, Texture::QuantisationBound(0.2158605f));
}

TEST(SceneLoader, SeedFromDatasetChangesProceduralTexturesOnlyWhenAsked) {
  loopbench::testing::ScratchDir dir;
  const std::string box = R"({"type": "box", "min": [0, 0, 0], "max": [1, 1, 1], "material": "n"})";
  const std::string noise = R"({"name": "n", "procedural": {"type": "noise", "seed": 4, "size_px": 16}})";
  const fs::path fixed = dir.path() / "fixed.json", varied = dir.path() / "varied.json";
  WriteText(fixed, SceneWith(box, noise));
  WriteText(varied, SceneWith(box, noise).insert(1, R"("seed_from_dataset": true, )"));
  auto texel = [](const Scene& s) { return s.materials.at(1).albedo->Sample(0.3f, 0.3f, 0).r; };
  EXPECT_EQ(texel(LoadScene(fixed, 1)), texel(LoadScene(fixed, 2)));
  EXPECT_NE(texel(LoadScene(varied, 1)), texel(LoadScene(varied, 2)));
  EXPECT_EQ(texel(LoadScene(varied, 1)), texel(LoadScene(varied, 1)));
}

}  // namespace
}  // namespace loopbench::sim
