// Tests for the default environment (io/scene_loader.h): a glTF, PLY or OBJ file without
// lights gets the studio environment beside its light rig, with its zenith along the file's
// up; a file with its own lights, a JSON scene's own environment and `--environment none`
// keep it out; `--environment FILE` puts an image there instead.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <OpenImageIO/imageio.h>
#include <nlohmann/json.hpp>

#include "io/gltf_reader.h"
#include "io/scene_loader.h"
#include "renderer/studio_environment.h"
#include "tests/base64.h"
#include "tests/test_support.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace durer {
namespace {

class DefaultEnvironment : public ::testing::Test {
 protected:
  void SetUp() override { folder_ = testing::temporary_folder("default-environment"); }
  void TearDown() override {
    std::error_code ignored;
    fs::remove_all(folder_, ignored);
  }

  fs::path write(const std::string& name, const std::string& text) const {
    const fs::path path = folder_ / name;
    std::ofstream(path, std::ios::binary) << text;
    return path;
  }

  // A unit quad in the xy plane facing +z on one node; with `light`, also a KHR_lights_punctual
  // point light above it.
  fs::path gltf(const std::string& name, bool light) const {
    std::string buffer;
    const float positions[12] = {-0.5f, -0.5f, 0, 0.5f, -0.5f, 0, 0.5f, 0.5f, 0, -0.5f, 0.5f, 0};
    const uint16_t indices[6] = {0, 1, 2, 0, 2, 3};
    buffer.append(reinterpret_cast<const char*>(positions), sizeof positions);
    buffer.append(reinterpret_cast<const char*>(indices), sizeof indices);
    json doc;
    doc["asset"] = {{"version", "2.0"}};
    doc["buffers"] = json::array({{{"byteLength", buffer.size()},
                                   {"uri", "data:application/octet-stream;base64," + testing::base64(buffer)}}});
    doc["bufferViews"] = json::array({{{"buffer", 0}, {"byteOffset", 0}, {"byteLength", 48}},
                                       {{"buffer", 0}, {"byteOffset", 48}, {"byteLength", 12}}});
    doc["accessors"] = json::array({{{"bufferView", 0}, {"componentType", 5126}, {"count", 4}, {"type", "VEC3"},
                                     {"min", {-0.5, -0.5, 0}}, {"max", {0.5, 0.5, 0}}},
                                    {{"bufferView", 1}, {"componentType", 5123}, {"count", 6}, {"type", "SCALAR"}}});
    doc["meshes"] = json::array({{{"primitives", json::array({{{"attributes", {{"POSITION", 0}}}, {"indices", 1}}})}}});
    doc["nodes"] = json::array({{{"mesh", 0}}});
    doc["scenes"] = json::array({{{"nodes", json::array({0})}}});
    doc["scene"] = 0;
    if (light) {
      doc["extensionsUsed"] = {"KHR_lights_punctual"};
      doc["extensions"] = {{"KHR_lights_punctual", {{"lights", json::array({{{"type", "point"}, {"intensity", 4}}})}}}};
      doc["nodes"].push_back({{"translation", {0, 0, 2}}, {"extensions", {{"KHR_lights_punctual", {{"light", 0}}}}}});
      doc["scenes"][0]["nodes"].push_back(1);
    }
    return write(name, doc.dump());
  }

  // An equirectangular float EXR, `width` x width/2 texels of `value`.
  fs::path exr(const std::string& name, int width, float value) const {
    const fs::path path = folder_ / name;
    const std::vector<float> pixels(size_t(width) * size_t(width / 2) * 3, value);
    auto out = OIIO::ImageOutput::create(path.string());
    EXPECT_TRUE(out) << OIIO::geterror();
    OIIO::ImageSpec spec(width, width / 2, 3, OIIO::TypeDesc::FLOAT);
    EXPECT_TRUE(out->open(path.string(), spec)) << out->geterror();
    EXPECT_TRUE(out->write_image(OIIO::TypeDesc::FLOAT, pixels.data())) << out->geterror();
    EXPECT_TRUE(out->close());
    return path;
  }

  fs::path folder_;
};

SceneLoadOptions environment_option(const std::string& choice) {
  SceneLoadOptions options;
  options.default_environment = choice;
  return options;
}

TEST_F(DefaultEnvironment, a_gltf_file_without_lights_gets_the_studio_beside_the_rig) {
  const Scene scene = load_scene(gltf("unlit.gltf", false).string());
  EXPECT_EQ(scene.point_lights.size(), 3u);  // the rig stays: Whitted lights diffuse surfaces by lights only
  ASSERT_TRUE(scene.environment.present());
  EXPECT_TRUE(scene.environment.has_image());
  const Environment studio = studio_environment(Vec3(0, 1, 0));
  for (const Vec3& w : {Vec3(0, 1, 0), Vec3(0, 0, 1), Vec3(0.3f, -0.9f, 0.2f)}) {
    const Rgb seen = scene.environment.radiance(normalize(w)), expected = studio.radiance(normalize(w));
    EXPECT_FLOAT_EQ(seen.x, expected.x);
    EXPECT_FLOAT_EQ(seen.z, expected.z);
  }
}

TEST_F(DefaultEnvironment, a_gltf_file_with_a_punctual_light_gets_none) {
  const Scene scene = load_scene(gltf("lit.gltf", true).string());
  EXPECT_EQ(scene.point_lights.size(), 1u);
  EXPECT_FALSE(scene.environment.present());
}

// Beside the studio the rig shines at half strength, so that `path` is not blown out; with
// none it has its whole strength, as the glTF reader gives it.
TEST_F(DefaultEnvironment, none_leaves_the_background_and_the_whole_rig) {
  const std::string path = gltf("unlit.gltf", false).string();
  const Scene none = load_scene(path, environment_option("none")), studio = load_scene(path);
  EXPECT_FALSE(none.environment.present());
  ASSERT_EQ(none.point_lights.size(), 3u);
  ASSERT_EQ(studio.point_lights.size(), 3u);
  const Scene read = read_gltf_file(path);
  for (size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(none.point_lights[i].intensity, read.point_lights[i].intensity);
    EXPECT_FLOAT_EQ(studio.point_lights[i].intensity.x, 0.5f * read.point_lights[i].intensity.x);
    EXPECT_EQ(studio.point_lights[i].position, read.point_lights[i].position);
  }
}

// glTF is +Y up: the studio's bright zenith is straight up along +Y, its dark floor along -Y,
// whatever the camera looks at.
TEST_F(DefaultEnvironment, the_bright_zenith_lies_along_the_files_up) {
  const Scene scene = load_scene(gltf("unlit.gltf", false).string());
  const Rgb up = scene.environment.radiance(Vec3(0, 1, 0)), down = scene.environment.radiance(Vec3(0, -1, 0));
  const Rgb horizon = scene.environment.radiance(Vec3(0, 0, 1));
  EXPECT_NEAR(up.x, 1.0f, 0.05f);
  EXPECT_NEAR(horizon.x, 0.6f, 0.05f);
  EXPECT_NEAR(down.x, 0.15f, 0.05f);
}

TEST_F(DefaultEnvironment, a_ply_file_gets_it_with_the_default_views_up) {
  const fs::path path = write("square.ply",
                              "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\n"
                              "property float z\nelement face 1\nproperty list uchar int vertex_indices\n"
                              "end_header\n-1 -1 0\n1 -1 0\n1 1 0\n-1 1 0\n4 0 1 2 3\n");
  const Scene scene = load_scene(path.string());
  EXPECT_EQ(scene.point_lights.size(), 3u);
  ASSERT_TRUE(scene.environment.present());
  EXPECT_GT(scene.environment.radiance(Vec3(0, 1, 0)).x, 0.9f);
  EXPECT_LT(scene.environment.radiance(Vec3(0, -1, 0)).x, 0.2f);
}

TEST_F(DefaultEnvironment, an_image_file_takes_the_studios_place) {
  const fs::path sky = exr("sky.exr", 16, 0.25f);
  const Scene scene = load_scene(gltf("unlit.gltf", false).string(), environment_option(sky.string()));
  ASSERT_TRUE(scene.environment.has_image());
  EXPECT_EQ(scene.environment.width, 16);
  EXPECT_FLOAT_EQ(scene.environment.radiance(Vec3(0, 1, 0)).x, 0.25f);
  // A batch's --resume re-renders when the image changes.
  EXPECT_NE(std::find(scene.input_files.begin(), scene.input_files.end(), sky.lexically_normal().string()),
            scene.input_files.end());
}

TEST_F(DefaultEnvironment, a_json_scene_that_includes_the_gltf_file_keeps_it_unless_it_says_otherwise) {
  gltf("unlit.gltf", false);
  EXPECT_TRUE(load_scene(write("plain.json", R"({"include_gltf": "unlit.gltf"})").string()).environment.present());
  const Scene own = load_scene(write("own.json", R"({"include_gltf": "unlit.gltf", "environment": [0, 0, 0.5]})").string());
  EXPECT_FALSE(own.environment.has_image());
  EXPECT_EQ(own.environment.constant, Rgb(0, 0, 0.5f));
  const Scene lit = load_scene(
      write("lit.json", R"({"include_gltf": "unlit.gltf", "lights": [{"position": [0, 0, 3]}]})").string());
  EXPECT_FALSE(lit.environment.present());
  const Scene grey =
      load_scene(write("grey.json", R"({"include_gltf": "unlit.gltf", "background": [0.2, 0.2, 0.2]})").string());
  EXPECT_FALSE(grey.environment.present());
}

TEST_F(DefaultEnvironment, a_json_lights_list_replaces_the_rig_of_an_included_gltf_but_not_its_own_lights) {
  gltf("unlit.gltf", false);
  const Scene rig = load_scene(write("rig.json", R"({"include_gltf": "unlit.gltf", "environment": [0.5, 0.5, 0.5]})").string());
  EXPECT_EQ(rig.point_lights.size(), 3u) << "a file without lights keeps the rig unless the JSON lights it";
  const Scene none = load_scene(
      write("none.json", R"({"include_gltf": "unlit.gltf", "lights": [], "environment": [0.5, 0.5, 0.5]})").string());
  EXPECT_TRUE(none.point_lights.empty());
  const Scene one =
      load_scene(write("one.json", R"({"include_gltf": "unlit.gltf", "lights": [{"position": [0, 0, 3]}]})").string());
  ASSERT_EQ(one.point_lights.size(), 1u);
  EXPECT_FLOAT_EQ(one.point_lights[0].position.z, 3.0f);
  gltf("lit.gltf", true);
  const Scene own =
      load_scene(write("own_lit.json", R"({"include_gltf": "lit.gltf", "lights": [{"position": [0, 0, 3]}]})").string());
  EXPECT_EQ(own.point_lights.size(), 2u) << "the file's own light stays beside the JSON's";
}

TEST_F(DefaultEnvironment, scenes_of_other_formats_get_none) {
  EXPECT_FALSE(load_scene(testing::spd_scene("balls.nff")).environment.present());
  EXPECT_FALSE(load_scene(write("box.json", R"({"shapes": [{"type": "sphere", "center": [0, 0, -3], "radius": 1}]})")
                              .string())
                   .environment.present());
}

// The command line: a ray that misses sees the studio by default and the background with none.
TEST_F(DefaultEnvironment, the_environment_option_turns_it_off) {
  const fs::path scene = gltf("unlit.gltf", false);
  auto corner = [&](const std::string& option, const std::string& image) {
    const fs::path out = folder_ / image;
    const auto result = testing::run_durer("render '" + scene.string() + "' --width 32 --height 8 --threads 1 " +
                                           option + " -o '" + out.string() + "'");
    EXPECT_EQ(result.exit_code, 0) << result.output;
    auto in = OIIO::ImageInput::open(out.string());
    std::vector<float> pixels(32 * 8 * 3);
    if (!in || !in->read_image(0, 0, 0, 3, OIIO::TypeDesc::FLOAT, pixels.data())) return Rgb(-1.0f);
    return Rgb(pixels[0], pixels[1], pixels[2]);  // the quad fills the middle: the left edge misses it
  };
  EXPECT_EQ(corner("--environment none", "none.exr"), Rgb(0.5f));  // the glTF background
  const Rgb studio = corner("", "studio.exr");
  EXPECT_NE(studio, Rgb(0.5f));
  EXPECT_EQ(corner("--environment studio", "named.exr"), studio);
  const auto bad = testing::run_durer("render '" + scene.string() + "' --environment nowhere.exr -o '" +
                                      (folder_ / "x.exr").string() + "'");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.output.find("nowhere.exr"), std::string::npos) << bad.output;
}

}  // namespace
}  // namespace durer
