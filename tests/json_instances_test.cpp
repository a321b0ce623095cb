// JSON "instances" (io/json_scene_reader.cpp): one mesh built once and placed many times as
// MeshInstances. Checked against the same meshes written out as copies: the same placements,
// the same hits in both backends, and the same image; and the errors naming their keys.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "io/json_scene_reader.h"
#include "io/scene_error.h"
#include "renderer/embree/embree_intersector.h"
#include "renderer/naive/naive_intersector.h"
#include "renderer/sample_loop.h"
#include "renderer/threading.h"
#include "shading/integrators.h"
#include "tests/test_support.h"

namespace fs = std::filesystem;

namespace {

using durer::Ray;
using durer::read_json_scene;
using durer::Scene;
using durer::SceneError;
using durer::Vec3;

// A unit square in z = 0 (two triangles), as an inline mesh shape.
const char* const kSquare =
    R"({"type": "mesh", "positions": [0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0], "indices": [0, 1, 2, 0, 2, 3]})";

std::string scene_with(const std::string& instances, const std::string& camera_from = "[0.5, 0.5, 10]") {
  return R"({"camera": {"from": )" + camera_from + R"(, "at": [0.5, 0.5, 0], "up": [0, 1, 0], "fov": 40},
             "lights": [{"type": "directional", "direction": [0, 0, -1]}],
             "instances": )" + instances + "}";
}

// The first hit along -z from (x, y, 5) in the file's coordinates.
bool hit_down(const Scene& scene, const durer::Intersector& in, double x, double y, durer::Hit& hit) {
  Ray ray;
  ray.origin = scene.from_file(x, y, 5.0);
  ray.direction = {0, 0, -1};
  return in.intersect(ray, hit);
}

TEST(JsonInstances, a_grid_places_one_mesh_at_every_point_of_the_lattice) {
  const Scene scene = read_json_scene(
      scene_with(std::string(R"([{"shape": )") + kSquare + R"(, "grid": {"count": [3, 2, 1], "spacing": [2, 3, 0], "origin": [10, 0, 0]}}])"),
      "grid.json");
  ASSERT_EQ(scene.meshes.size(), 1u) << "the mesh is built once";
  ASSERT_EQ(scene.instances.size(), 6u);
  EXPECT_TRUE(scene.is_instanced(0));
  // The mesh keeps the file's own coordinates: instances carry the placement.
  EXPECT_EQ(scene.meshes[0].positions[2], Vec3(1, 1, 0));
  const auto embree = durer::make_embree_intersector(scene);
  const auto naive = durer::make_naive_intersector(scene);
  for (const durer::Intersector* in : {embree.get(), naive.get()}) {
    for (int j = 0; j < 2; ++j)
      for (int i = 0; i < 3; ++i) {
        durer::Hit hit;
        const double x = 10 + 2 * i + 0.25, y = 3 * j + 0.75;
        ASSERT_TRUE(hit_down(scene, *in, x, y, hit)) << "instance (" << i << ", " << j << ")";
        const auto p = scene.to_file(hit.point);
        EXPECT_NEAR(p[0], x, 1e-4);
        EXPECT_NEAR(p[1], y, 1e-4);
        EXPECT_NEAR(p[2], 0.0, 1e-4);
        EXPECT_NEAR(hit.geometric_normal.z, 1.0f, 1e-5);
      }
    durer::Hit miss;
    EXPECT_FALSE(hit_down(scene, *in, 11.5, 0.5, miss)) << "between the squares";
  }
}

TEST(JsonInstances, translate_rotate_scale_and_the_same_matrix_place_alike) {
  // Scale 2, then 90° about +z, then translate (5, 0, 0): the square's corner (1, 0, 0) lands
  // at (5, 2, 0) and (1, 1, 0) at (3, 2, 0).
  const Scene trs = read_json_scene(
      scene_with(std::string(R"([{"shape": )") + kSquare +
                 R"(, "transforms": [{"translate": [5, 0, 0], "rotate": {"axis": [0, 0, 1], "angle": 90}, "scale": 2}]}])"),
      "trs.json");
  const Scene matrix = read_json_scene(
      scene_with(std::string(R"([{"shape": )") + kSquare +
                 R"(, "transforms": [{"matrix": [0, -2, 0, 5, 2, 0, 0, 0, 0, 0, 2, 0, 0, 0, 0, 1]}]}])"),
      "matrix.json");
  ASSERT_EQ(trs.instances.size(), 1u);
  ASSERT_EQ(matrix.instances.size(), 1u);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c)
      EXPECT_NEAR(trs.instances[0].object_to_world.m[r][c], matrix.instances[0].object_to_world.m[r][c], 1e-6)
          << r << ", " << c;
  const auto in = durer::make_embree_intersector(trs);
  durer::Hit hit;
  ASSERT_TRUE(hit_down(trs, *in, 4.0, 1.0, hit));  // inside the placed square [3, 5] × [0, 2]
  durer::Hit miss;
  EXPECT_FALSE(hit_down(trs, *in, 1.0, 1.0, miss)) << "the unplaced square is not drawn";
}

TEST(JsonInstances, far_from_the_origin_a_placement_is_moved_into_the_cameras_frame_in_double) {
  // Camera and copies 1e7 away, where float spacing is 1: placed in the camera's frame, the
  // squares' edges stay where the file puts them to within float precision near the camera.
  const Scene scene = read_json_scene(
      scene_with(std::string(R"([{"shape": )") + kSquare +
                     R"(, "transforms": [{"translate": [10000000.25, 0, 0]}, {"translate": [10000001.5, 0, 0]}]}])",
                 "[10000001, 0.5, 10]"),
      "far.json");
  ASSERT_EQ(scene.instances.size(), 2u);
  EXPECT_FLOAT_EQ(scene.instances[0].object_to_world.m[0][3], -0.75f);
  EXPECT_FLOAT_EQ(scene.instances[1].object_to_world.m[0][3], 0.5f);
  const auto in = durer::make_embree_intersector(scene);
  durer::Hit hit;
  ASSERT_TRUE(hit_down(scene, *in, 10000000.3, 0.5, hit));
  EXPECT_NEAR(scene.to_file(hit.point)[0], 10000000.3, 1e-4);
  durer::Hit gap;
  EXPECT_FALSE(hit_down(scene, *in, 10000001.375, 0.5, gap)) << "the 0.25 gap between the copies";
}

TEST(JsonInstances, an_instanced_scene_renders_the_image_of_its_copies) {
  // Three placed squares against the same three squares as inline meshes with the placed
  // positions: whitted and path, the same image to float rounding.
  const std::string copies = R"({"camera": {"from": [2, -3, 6], "at": [2, 1, 0], "up": [0, 0, 1], "fov": 50},
      "render": {"width": 40, "height": 30, "spp": 2},
      "lights": [{"position": [2, -1, 5], "intensity": 30}],
      "materials": {"grey": {"type": "diffuse", "reflectance": 0.6}},
      "shapes": [
        {"type": "mesh", "material": "grey", "positions": [0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0], "indices": [0, 1, 2, 0, 2, 3]},
        {"type": "mesh", "material": "grey", "positions": [2, 0, 0.5, 3, 0, 0.5, 3, 1, 0.5, 2, 1, 0.5], "indices": [0, 1, 2, 0, 2, 3]},
        {"type": "mesh", "material": "grey", "positions": [4, 0, 1, 5, 0, 1, 5, 1, 1, 4, 1, 1], "indices": [0, 1, 2, 0, 2, 3]}]})";
  const std::string placed = R"({"camera": {"from": [2, -3, 6], "at": [2, 1, 0], "up": [0, 0, 1], "fov": 50},
      "render": {"width": 40, "height": 30, "spp": 2},
      "lights": [{"position": [2, -1, 5], "intensity": 30}],
      "materials": {"grey": {"type": "diffuse", "reflectance": 0.6}},
      "instances": [{"shape": {"type": "mesh", "material": "grey", "positions": [0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0], "indices": [0, 1, 2, 0, 2, 3]},
                     "transforms": [{}, {"translate": [2, 0, 0.5]}, {"translate": [4, 0, 1]}]}]})";
  Scene a = read_json_scene(copies, "copies.json");
  Scene b = read_json_scene(placed, "placed.json");
  ASSERT_EQ(b.instances.size(), 3u);
  durer::TracingThreads threads(1);
  for (const durer::IntegratorKind kind : {durer::IntegratorKind::Whitted, durer::IntegratorKind::Path}) {
    a.settings.integrator = b.settings.integrator = kind;
    const auto ia = durer::make_embree_intersector(a), ib = durer::make_embree_intersector(b);
    const auto ga = durer::make_integrator(a, *ia, a.settings), gb = durer::make_integrator(b, *ib, b.settings);
    durer::RenderStats sa, sb;
    const durer::Film fa = durer::render_image(a, *ia, *ga, a.settings, sa);
    const durer::Film fb = durer::render_image(b, *ib, *gb, b.settings, sb);
    float worst = 0, sum = 0;
    for (int y = 0; y < 30; ++y)
      for (int x = 0; x < 40; ++x) {
        const durer::Rgb d = fa.at(x, y) - fb.at(x, y);
        worst = std::max({worst, std::fabs(d.x), std::fabs(d.y), std::fabs(d.z)});
        sum += fa.at(x, y).x;
      }
    EXPECT_GT(sum, 1.0f) << "the squares are lit and seen";
    EXPECT_LT(worst, 1e-4f) << (kind == durer::IntegratorKind::Path ? "path" : "whitted");
  }
}

TEST(JsonInstances, a_mesh_file_is_read_once_and_recorded_as_an_input) {
  const fs::path dir = durer::testing::temporary_folder("json-instances");
  std::ofstream(dir / "square.ply") << "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\n"
                                       "property float z\nelement face 2\nproperty list uchar int vertex_indices\n"
                                       "end_header\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n3 0 1 2\n3 0 2 3\n";
  const fs::path json = dir / "scene.json";
  std::ofstream(json) << scene_with(
      R"([{"shape": {"type": "mesh", "file": "square.ply"}, "grid": {"count": [10, 10, 1], "spacing": [1.5, 1.5, 0]}}])");
  const Scene scene = durer::read_json_scene_file(json.string());
  EXPECT_EQ(scene.meshes.size(), 1u);
  EXPECT_EQ(scene.instances.size(), 100u);
  EXPECT_NE(std::find(scene.input_files.begin(), scene.input_files.end(), (dir / "square.ply").lexically_normal().string()),
            scene.input_files.end());
}

void expect_error(const std::string& instances, const std::string& path, const std::string& fragment) {
  try {
    read_json_scene(scene_with(instances), "bad.json");
    ADD_FAILURE() << "no error for " << instances;
  } catch (const SceneError& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.rfind("bad.json", 0), 0u) << what;
    EXPECT_NE(what.find(path + ": "), std::string::npos) << "expected " << path << " in: " << what;
    EXPECT_NE(what.find(fragment), std::string::npos) << what;
  }
}

TEST(JsonInstances, bad_entries_name_their_key) {
  const std::string square = kSquare;
  expect_error(R"({"shape": 1})", "scene.instances", "expected an array");
  expect_error(R"([{"shape": {"type": "sphere", "center": [0, 0, 0], "radius": 1}, "transforms": [{}]}])",
               "scene.instances[0].shape.type", "mesh shapes");
  expect_error("[{\"shape\": " + square + ", \"transforms\": [{}], \"grid\": {\"count\": [1, 1, 1], \"spacing\": 1}}]",
               "scene.instances[0].transforms", "one of them");
  expect_error("[{\"shape\": " + square + "}]", "scene.instances[0].transforms", "one of them");
  expect_error("[{\"shape\": " + square + ", \"transforms\": []}]", "scene.instances[0].transforms", "non-empty");
  expect_error("[{\"shape\": " + square + ", \"transforms\": [{\"scale\": [1, 0, 1]}]}]",
               "scene.instances[0].transforms[0].scale", "zero");
  expect_error("[{\"shape\": " + square + ", \"transforms\": [{\"matrix\": [1, 0, 0, 0, 0, 1, 0, 0, 0, 2, 0, 0]}]}]",
               "scene.instances[0].transforms[0].matrix", "singular");
  expect_error("[{\"shape\": " + square + ", \"transforms\": [{\"translate\": [0, 0, 0], \"matrix\": [1]}]}]",
               "scene.instances[0].transforms[0].translate", "not both");
  expect_error("[{\"shape\": " + square + ", \"transforms\": [{\"shift\": [0, 0, 0]}]}]",
               "scene.instances[0].transforms[0].shift", "unknown key");
  expect_error("[{\"shape\": " + square + ", \"grid\": {\"count\": [1000, 1000, 2], \"spacing\": 1}}]",
               "scene.instances[0].grid.count", "more than 1000000");
  expect_error("[{\"shape\": " + square + ", \"grid\": {\"count\": [0, 1, 1], \"spacing\": 1}}]",
               "scene.instances[0].grid.count", "positive integers");
  expect_error("[{\"shape\": " + square + ", \"grid\": {\"count\": [1, 1, 1], \"spacing\": 1, \"translate\": [1, 1, 1]}}]",
               "scene.instances[0].grid.translate", "unknown key");
  expect_error(R"([{"shape": {"type": "mesh", "positions": [0, 0, 0], "indices": [0, 0, 5]}, "transforms": [{}]}])",
               "scene.instances[0].shape.indices", "not a vertex");
}

}  // namespace
