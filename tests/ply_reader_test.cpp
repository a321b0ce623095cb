// Tests for the PLY reader (io/ply_reader.h): ASCII and both binary byte orders, any index
// type, polygons, normals and uvs, the JSON scene's mesh files, and errors for bad files.
#include "io/ply_reader.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>

#include "io/json_scene_reader.h"
#include "io/scene_error.h"
#include "io/scene_loader.h"
#include "tests/test_support.h"

namespace fs = std::filesystem;

namespace {

using durer::PolygonMesh;
using durer::read_ply;
using durer::SceneError;
using durer::Vec3;

// A unit square as one quad and a triangle beside it, in the binary byte order asked for.
template <typename Index>
std::string binary_ply(bool big_endian, const char* index_type) {
  std::string header = std::string("ply\nformat ") + (big_endian ? "binary_big_endian" : "binary_little_endian") +
                       " 1.0\ncomment two faces\nelement vertex 5\nproperty float x\nproperty float y\n"
                       "property float z\nproperty uchar red\nelement face 2\nproperty list uchar " +
                       index_type + " vertex_indices\nend_header\n";
  std::string body;
  auto put = [&](const void* p, size_t n) {
    std::string bytes(static_cast<const char*>(p), n);
    if (big_endian) std::reverse(bytes.begin(), bytes.end());  // the host is little-endian
    body += bytes;
  };
  const float v[5][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {2, 0, 0}};
  for (const auto& p : v) {
    for (float c : p) put(&c, 4);
    const uint8_t red = 200;
    put(&red, 1);
  }
  auto face = [&](std::initializer_list<int> idx) {
    const uint8_t n = uint8_t(idx.size());
    put(&n, 1);
    for (int i : idx) {
      const Index x = Index(i);
      put(&x, sizeof(Index));
    }
  };
  face({0, 1, 2, 3});
  face({1, 4, 2});
  return header + body;
}

void expect_square_and_triangle(const PolygonMesh& mesh) {
  ASSERT_EQ(mesh.positions.size(), 5u);
  EXPECT_EQ(mesh.positions[2], Vec3(1, 1, 0));
  EXPECT_EQ(mesh.positions[4], Vec3(2, 0, 0));
  ASSERT_EQ(mesh.face_sizes, (std::vector<uint32_t>{4, 3}));
  EXPECT_EQ(mesh.face_indices, (std::vector<uint32_t>{0, 1, 2, 3, 1, 4, 2}));
}

TEST(PlyReader, ReadsAsciiWithNormalsUvsAndPolygons) {
  const std::string text =
      "ply\r\nformat ascii 1.0\r\nelement vertex 4\r\nproperty float x\r\nproperty float y\r\nproperty float z\r\n"
      "property float nx\r\nproperty float ny\r\nproperty float nz\r\nproperty float s\r\nproperty float t\r\n"
      "element face 1\r\nproperty list uchar int vertex_index\r\nend_header\r\n"
      "0 0 0 0 0 1 0 0\r\n1 0 0 0 0 1 1 0\r\n1 1 0 0 0 1 1 1\r\n0 1 0 0 0 +1 0 1e0\r\n4 0 1 2 3\r\n";
  const PolygonMesh mesh = read_ply(text, "square.ply");
  ASSERT_EQ(mesh.positions.size(), 4u);
  ASSERT_EQ(mesh.normals.size(), 4u);
  EXPECT_EQ(mesh.normals[3], Vec3(0, 0, 1));
  ASSERT_EQ(mesh.uvs.size(), 8u);
  EXPECT_FLOAT_EQ(mesh.uvs[7], 1.0f);
  EXPECT_EQ(mesh.face_sizes, (std::vector<uint32_t>{4}));
  const durer::TriangleMesh triangles = durer::triangulate(PolygonMesh(mesh), 0);
  EXPECT_EQ(triangles.triangle_count(), 2u);
}

TEST(PlyReader, AllTriangleMeshKeepsNoFaceSizes) {
  const std::string text =
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty double x\nproperty double y\nproperty double z\n"
      "element face 1\nproperty list uint8 uint32 vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
  const PolygonMesh mesh = read_ply(text, "t.ply");
  EXPECT_TRUE(mesh.all_triangles());
  EXPECT_EQ(mesh.face_indices, (std::vector<uint32_t>{0, 1, 2}));
}

TEST(PlyReader, ReadsBinaryLittleEndianWithEveryIndexType) {
  expect_square_and_triangle(read_ply(binary_ply<uint8_t>(false, "uchar"), "a.ply"));
  expect_square_and_triangle(read_ply(binary_ply<uint16_t>(false, "ushort"), "b.ply"));
  expect_square_and_triangle(read_ply(binary_ply<int32_t>(false, "int"), "c.ply"));
  expect_square_and_triangle(read_ply(binary_ply<uint32_t>(false, "uint32"), "d.ply"));
}

TEST(PlyReader, ReadsBinaryBigEndian) {
  expect_square_and_triangle(read_ply(binary_ply<int32_t>(true, "int"), "be.ply"));
  expect_square_and_triangle(read_ply(binary_ply<uint16_t>(true, "uint16"), "be16.ply"));
}

TEST(PlyReader, SkipsOtherElementsAndProperties) {
  const std::string text =
      "ply\nformat ascii 1.0\nobj_info scanner\nelement camera 1\nproperty float view_px\n"
      "element vertex 3\nproperty float confidence\nproperty float x\nproperty float y\nproperty float z\n"
      "element face 1\nproperty uchar flags\nproperty list uchar int vertex_indices\n"
      "property list uchar float texcoord\nelement edge 1\nproperty int vertex1\nproperty int vertex2\n"
      "end_header\n7.5\n0.9 0 0 0\n0.9 1 0 0\n0.9 0 1 0\n0 3 0 1 2 6 0 0 1 0 0 1\n0 1\n";
  const PolygonMesh mesh = read_ply(text, "extra.ply");
  ASSERT_EQ(mesh.positions.size(), 3u);
  EXPECT_EQ(mesh.positions[1], Vec3(1, 0, 0));
  EXPECT_EQ(mesh.face_indices, (std::vector<uint32_t>{0, 1, 2}));
}

TEST(PlyReader, ErrorsNameTheProblem) {
  auto message = [](const std::string& text) {
    try {
      read_ply(text, "bad.ply");
    } catch (const SceneError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message("solid cube\n").find("not a PLY file"), std::string::npos);
  EXPECT_NE(message("ply\nformat ascii 1.0\nelement vertex 1\n").find("end_header"), std::string::npos);
  EXPECT_NE(message("ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\n"
                    "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n3 0 1 2\n")
                .find("refers to vertex 2"),
            std::string::npos);
  EXPECT_NE(message("ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\nproperty float z\n"
                    "end_header\n0 0 0\n1 1\n")
                .find("truncated"),
            std::string::npos);
  EXPECT_NE(message("ply\nformat ascii 1.0\nelement vertex 1\nproperty quad x\nend_header\n").find("bad.ply:4"),
            std::string::npos);
  std::string binary = binary_ply<int32_t>(false, "int");
  binary.resize(binary.size() - 5);
  EXPECT_NE(message(binary).find("truncated"), std::string::npos);
  // A header that claims more vertices than the file could hold fails on the data, not on memory.
  EXPECT_NE(message("ply\nformat binary_little_endian 1.0\nelement vertex 4000000000\nproperty float x\n"
                    "property float y\nproperty float z\nend_header\n")
                .find("truncated"),
            std::string::npos);
}

TEST(PlyReader, SurvivesCorruptedFilesWithoutCrashing) {
  // A cheap stand-in for the fuzzer (tests/fuzz/fuzz_ply_reader.cpp) in every test run.
  const std::string good = binary_ply<int32_t>(false, "int");
  std::mt19937 rng(1);
  for (int trial = 0; trial < 3000; ++trial) {
    std::string bad = good;
    const int flips = 1 + int(rng() % 4);
    for (int k = 0; k < flips; ++k) bad[rng() % bad.size()] = char(rng());
    if (rng() % 4 == 0) bad.resize(rng() % bad.size());
    try {
      read_ply(bad, "corrupt.ply");
    } catch (const SceneError&) {
    }
  }
  SUCCEED();
}

TEST(PlyReader, JsonSceneReadsMeshFilesRelativeToTheScene) {
  const std::string dir = durer::testing::temporary_folder("ply-json");
  {
    std::ofstream out(fs::path(dir) / "square.ply", std::ios::binary);
    out << binary_ply<uint16_t>(false, "ushort");
  }
  const std::string scene_path = (fs::path(dir) / "scene.json").string();
  {
    std::ofstream out(scene_path);
    out << R"({"materials": {"red": {"color": [1, 0, 0]}},
               "shapes": [{"type": "mesh", "file": "square.ply", "material": "red"}]})";
  }
  const durer::Scene scene = durer::load_scene(scene_path);
  ASSERT_EQ(scene.meshes.size(), 1u);
  EXPECT_EQ(scene.meshes[0].triangle_count(), 3u);
  EXPECT_EQ(scene.materials[scene.meshes[0].material].name, "red");
  fs::remove_all(dir);
}

TEST(PlyReader, LoadSceneRendersAPlyFileDirectlyWithDefaultCameraAndLights) {
  const std::string dir = durer::testing::temporary_folder("ply-direct");
  const std::string path = (fs::path(dir) / "square.ply").string();
  {
    std::ofstream out(path, std::ios::binary);
    out << binary_ply<int32_t>(true, "int");
  }
  durer::Scene scene = durer::load_scene(path);
  EXPECT_EQ(scene.point_lights.size(), 3u);
  scene.settings.width = scene.settings.height = 32;
  const durer::Film film = durer::testing::render_with_embree(scene, 1);
  // The square faces the default camera (+z): the centre pixel sees it, lit.
  EXPECT_NE(film.at(16, 16), scene.background);
  fs::remove_all(dir);
}

// The real large mesh, where scripts/fetch-dragon has cached it ($DURER_DRAGON, else
// ~/.cache/durer/dragon/dragon_vrip.ply): its published counts. The model is a download, not
// part of the repository, so the test is opt-in (ctest lists it as disabled):
//   scripts/fetch-dragon && build/bin/ply_reader_test --gtest_also_run_disabled_tests --gtest_filter='*Dragon*'
TEST(PlyReader, DISABLED_ReadsTheStanfordDragon) {
  std::string path;
  if (const char* env = std::getenv("DURER_DRAGON"); env && *env) path = env;
  else if (const char* home = std::getenv("HOME")) path = std::string(home) + "/.cache/durer/dragon/dragon_vrip.ply";
  ASSERT_TRUE(!path.empty() && fs::exists(path)) << "no dragon at '" << path << "' (run scripts/fetch-dragon)";
  const PolygonMesh mesh = durer::read_ply_file(path);
  EXPECT_EQ(mesh.positions.size(), 437645u);
  EXPECT_TRUE(mesh.all_triangles());
  EXPECT_EQ(mesh.face_count(), 871414u);
}

}  // namespace
