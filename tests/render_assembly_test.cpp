// Tests of the one place a render is assembled (apps/render_assembly.h): every command gives
// the same bits and the same metadata for the same scene and settings, a setting is judged
// by one rule whichever source gave it, and lights come from geometry for every reader.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>
#include <utility>

#include <nlohmann/json.hpp>

#include "apps/render_assembly.h"
#include "io/image_diff.h"
#include "io/image_metadata.h"
#include "io/json_scene_reader.h"
#include "io/scene_error.h"
#include "io/scene_loader.h"
#include "renderer/render_settings.h"
#include "renderer/threading.h"
#include "tests/test_support.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace durer {
namespace {

using testing::run_durer;

std::string quoted(const fs::path& p) { return "'" + p.string() + "'"; }
const fs::path kScenes = fs::path(DURER_SOURCE_DIR) / "assets" / "scenes";

// Both images decoded and compared exactly: every channel of every pixel equal.
bool same_pixels(const fs::path& a, const fs::path& b) {
  DiffOptions exact;
  exact.thresholds.fail = 0;
  exact.thresholds.fail_percent = 0;
  exact.thresholds.warn = 0;
  exact.thresholds.warn_percent = 0;
  const DiffResult r = compare_images(a.string(), b.string(), exact);
  return r.stats.max_abs_error == 0 && r.stats.pixels > 0;
}

std::set<std::string> keys_of(const std::map<std::string, std::string>& m) {
  std::set<std::string> keys;
  for (const auto& [k, v] : m) keys.insert(k);
  return keys;
}

class RenderAssembly : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = testing::temporary_folder("assembly"); }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path path(const std::string& name) const { return dir_ / name; }
  fs::path dir_;
};

// The prism disperses (it renders at sampled wavelengths) and the Cornell box does not: in one
// multi-scene render each must still be rendered as it is alone.
TEST_F(RenderAssembly, a_multi_scene_render_gives_each_scene_the_bits_of_its_single_render) {
  const std::string settings = " --width 48 --height 36 --spp 2 --seed 3";
  fs::create_directories(path("many"));
  for (const char* scene : {"prism_spectrum", "cornell_whitted"}) {
    const auto single = run_durer("render " + quoted(kScenes / (std::string(scene) + ".json")) + settings + " -o " +
                                  quoted(path(std::string(scene) + ".exr")));
    ASSERT_EQ(single.exit_code, 0) << single.output;
  }
  const auto many = run_durer("render " + quoted(kScenes / "prism_spectrum.json") + " " +
                              quoted(kScenes / "cornell_whitted.json") + settings + " -o " +
                              quoted(path("many") / "{scene}.exr"));
  ASSERT_EQ(many.exit_code, 0) << many.output;
  for (const char* scene : {"prism_spectrum", "cornell_whitted"}) {
    const fs::path single = path(std::string(scene) + ".exr"), batch = path("many") / (std::string(scene) + ".exr");
    EXPECT_TRUE(same_pixels(single, batch)) << scene;
    EXPECT_EQ(read_image_attribute(single.string(), "durer:spectral"), read_image_attribute(batch.string(), "durer:spectral"))
        << scene;
  }
  EXPECT_EQ(read_image_attribute(path("prism_spectrum.exr").string(), "durer:spectral"), std::string("on"));
}

TEST_F(RenderAssembly, batch_and_render_outputs_carry_the_same_metadata_keys) {
  const fs::path scene = kScenes / "cornell_whitted.json";
  const auto single = run_durer("render " + quoted(scene) + " --width 24 --height 18 -o " + quoted(path("single.exr")));
  ASSERT_EQ(single.exit_code, 0) << single.output;
  std::ofstream(path("jobs.json")) << json{{"jobs", {{{"name", "box"}, {"scene", scene.string()},
                                                      {"output", path("batch.exr").string()},
                                                      {"resolution", {24, 18}}}}}}.dump();
  const auto batch = run_durer("batch " + quoted(path("jobs.json")));
  ASSERT_EQ(batch.exit_code, 0) << batch.output;
  const auto render_meta = read_image_attributes(path("single.exr").string(), "durer:");
  auto batch_meta = read_image_attributes(path("batch.exr").string(), "durer:");
  ASSERT_FALSE(render_meta.empty());
  // A batch adds what names its job, and nothing else.
  for (const char* job_key : {"durer:job", "durer:job_hash"}) EXPECT_EQ(batch_meta.erase(job_key), 1u) << job_key;
  EXPECT_EQ(keys_of(render_meta), keys_of(batch_meta));
  EXPECT_TRUE(same_pixels(path("single.exr"), path("batch.exr")));
}

// The message after the source's own prefix (file, job or option) is the same, word for word.
TEST_F(RenderAssembly, an_invalid_setting_is_reported_identically_from_cli_json_and_manifest) {
  struct Case {
    const char* key;
    json value;
    std::string cli;
  };
  const Case cases[] = {{"max_depth", 300000, "--max-depth 300000"},
                        {"exact_lit_subgrids", true, "--exact-lit-subgrids"}};
  for (const Case& c : cases) {
    std::string expected;
    try {
      RenderSettings s;
      if (std::string(c.key) == "max_depth") s.max_depth = c.value.get<int>();
      else s.exact_lit_subgrids = true;
      validate_render_settings(s);
    } catch (const SettingError& e) {
      expected = e.message();
    }
    ASSERT_FALSE(expected.empty()) << c.key;

    const fs::path base = kScenes / "cornell_whitted.json";
    json scene = json::parse(std::ifstream(base));
    scene["render"][c.key] = c.value;
    std::ofstream(path("bad.json")) << scene.dump();
    const auto from_json = run_durer("render " + quoted(path("bad.json")) + " -o " + quoted(path("a.exr")));
    EXPECT_EQ(from_json.exit_code, 1);
    EXPECT_NE(from_json.output.find("render." + std::string(c.key) + ": " + expected), std::string::npos)
        << from_json.output;

    const auto from_cli = run_durer("render " + quoted(base) + " " + c.cli + " -o " + quoted(path("b.exr")));
    EXPECT_NE(from_cli.exit_code, 0);
    const std::string option = "--" + std::string(c.key);
    std::string dashed = option;
    for (char& ch : dashed)
      if (ch == '_') ch = '-';
    EXPECT_NE(from_cli.output.find(dashed + ": " + expected), std::string::npos) << from_cli.output;

    if (std::string(c.key) == "max_depth") {  // the manifest's job keys include max_depth
      std::ofstream(path("jobs.json")) << json{{"jobs", {{{"scene", base.string()},
                                                          {"output", path("c.exr").string()},
                                                          {c.key, c.value}}}}}.dump();
      const auto from_manifest = run_durer("batch " + quoted(path("jobs.json")));
      EXPECT_EQ(from_manifest.exit_code, 1);
      EXPECT_NE(from_manifest.output.find(std::string(c.key) + ": " + expected), std::string::npos)
          << from_manifest.output;
    }
    EXPECT_FALSE(fs::exists(path("a.exr")) || fs::exists(path("b.exr")) || fs::exists(path("c.exr")));
  }
}

// An emissive quad above a diffuse floor, with and without a small opaque square between them.
// The emissive quad is a JSON mesh, the case that used to cast no light at all: now it is an
// area light, and the square's shadow darkens the floor.
TEST_F(RenderAssembly, an_emissive_json_mesh_lights_the_scene_and_casts_shadows) {
  auto write = [&](const std::string& name, bool occluder) {
    std::ofstream(path(name)) << std::string(R"({
      "camera": {"from": [0, -4, 0.8], "at": [0, 0, 0.3], "up": [0, 0, 1], "fov": 50},
      "render": {"width": 32, "height": 32},
      "materials": {"lamp": {"kd": 0, "emission": [5, 5, 5]}, "floor": {"kd": 1}},
      "shapes": [
        {"type": "mesh", "material": "lamp", "positions": [-1,-1,2, 1,-1,2, 1,1,2, -1,1,2],
         "indices": [0,2,1, 0,3,2]},
        {"type": "mesh", "material": "floor", "positions": [-4,-4,0, 4,-4,0, 4,4,0, -4,4,0],
         "indices": [0,1,2, 0,2,3]})") +
        (occluder ? R"(,
        {"type": "mesh", "material": "floor", "positions": [-0.3,-0.3,1, 0.3,-0.3,1, 0.3,0.3,1, -0.3,0.3,1],
         "indices": [0,1,2, 0,2,3]})" : "") + "]}";
  };
  write("shadowed.json", true);
  write("open.json", false);
  const Scene shadowed = load_scene(path("shadowed.json").string()), open = load_scene(path("open.json").string());
  ASSERT_EQ(shadowed.area_lights.size(), 1u);
  EXPECT_EQ(shadowed.area_lights[0].shape, AreaLight::Shape::Triangles);
  EXPECT_FLOAT_EQ(shadowed.area_lights[0].area(), 4.0f);
  TracingThreads threads(1);
  const auto shadowed_backend = make_backend(shadowed, BackendChoice{});
  const auto open_backend = make_backend(open, BackendChoice{});
  const Render a = render_scene(shadowed, *shadowed_backend, RenderProvenance{});
  const Render b = render_scene(open, *open_backend, RenderProvenance{});
  EXPECT_GT(a.stats.rays.shadow, 0u);
  // Somewhere the floor sees less of the lamp behind the square: a penumbra or umbra.
  int darker = 0;
  for (size_t i = 0; i < a.image.pixels().size(); ++i)
    if (a.image.pixels()[i].x < 0.8f * b.image.pixels()[i].x) ++darker;
  EXPECT_GT(darker, 10);
  // And the open floor is lit: E = L * (its solid angle's projected area) is well above 0.
  EXPECT_GT(b.image.at(16, 28).x, 0.1f);
}

TEST_F(RenderAssembly, trace_prints_the_ray_tree_of_a_dispersive_scene_and_matches_its_render) {
  // Diamond (Sellmeier glass) on a sphereflake under point lights: shadow, reflected and
  // refracted rays at sampled wavelengths.
  const fs::path prism = kScenes / "diamond_sphereflake.json";
  const auto traced = testing::run_durer_stdout("trace " + quoted(prism) + " --pixel 10 18 --width 48 --height 36 --spp 1");
  ASSERT_EQ(traced.exit_code, 0) << traced.output;
  const json tree = json::parse(traced.output);
  EXPECT_EQ(tree.at("tree").at("type"), "primary");
  EXPECT_FALSE(tree.at("tree").at("children").empty());
  EXPECT_GT(tree.at("rays").at("shadow").get<int>(), 0);
  EXPECT_GT(tree.at("rays").at("secondary").get<int>(), 0);

  const auto rendered = run_durer("render " + quoted(prism) + " --width 48 --height 36 --spp 1 --crop 10,18,1,1 -o " +
                                  quoted(path("pixel.exr")));
  ASSERT_EQ(rendered.exit_code, 0) << rendered.output;
  // The tree's radiance is the pixel's one sample, at the same wavelengths.
  const Film pixel = read_film(path("pixel.exr").string());
  ASSERT_EQ(pixel.width(), 1);
  const json& radiance = tree.at("radiance");
  EXPECT_GT(std::abs(radiance[1].get<float>()), 0.01f);
  EXPECT_FLOAT_EQ(pixel.at(0, 0).x, radiance[0].get<float>());
  EXPECT_FLOAT_EQ(pixel.at(0, 0).y, radiance[1].get<float>());
  EXPECT_FLOAT_EQ(pixel.at(0, 0).z, radiance[2].get<float>());
}

// `durer trace --integrator path` records the path the render traces: on the Cornell box
// with its glass sphere, in RGB and at sampled wavelengths, the tree's radiance is the pixel
// of a one-sample render, and the path is a chain of scattered rays that ends with a reason.
TEST_F(RenderAssembly, path_trace_of_the_cornell_box_matches_its_one_sample_render) {
  const fs::path box = kScenes / "cornell_area.json";
  int bounced = 0;
  for (const std::string spectral : {"off", "on"}) {
    const std::string options =
        " --integrator path --pixel-sampling uniform --width 32 --height 32 --spp 1 --spectral " + spectral;
    // The back wall, the glass sphere, the floor's shadow.
    for (const auto& [x, y] : {std::pair{16, 6}, std::pair{21, 22}, std::pair{9, 27}}) {
      const std::string at = std::to_string(x) + " " + std::to_string(y);
      const auto traced = testing::run_durer_stdout("trace " + quoted(box) + " --pixel " + at + options);
      ASSERT_EQ(traced.exit_code, 0) << traced.output;
      const json out = json::parse(traced.output);
      const auto rendered = run_durer("render " + quoted(box) + options + " --crop " + std::to_string(x) + "," +
                                      std::to_string(y) + ",1,1 -o " + quoted(path("pixel.exr")));
      ASSERT_EQ(rendered.exit_code, 0) << rendered.output;
      const Film pixel = read_film(path("pixel.exr").string());
      const json& radiance = out.at("radiance");
      EXPECT_FLOAT_EQ(pixel.at(0, 0).x, radiance[0].get<float>()) << at << " spectral " << spectral;
      EXPECT_FLOAT_EQ(pixel.at(0, 0).y, radiance[1].get<float>()) << at << " spectral " << spectral;
      EXPECT_FLOAT_EQ(pixel.at(0, 0).z, radiance[2].get<float>()) << at << " spectral " << spectral;
      EXPECT_EQ(out.at("tree").at("radiance"), radiance);
      // Down the chain of scattered rays to the one that ended the path.
      const json* ray = &out.at("tree");
      int depth = 0;
      for (;;) {
        const json* next = nullptr;
        if (ray->contains("children"))
          for (const json& c : ray->at("children"))
            if (c.at("type") != "shadow") next = &c;
        if (!next) break;
        ray = next;
        EXPECT_EQ(ray->at("depth"), ++depth);
      }
      EXPECT_LE(depth, 8);  // the scene's max_depth
      EXPECT_EQ(out.at("rays").at("secondary"), depth);
      EXPECT_TRUE(ray->contains("terminated")) << ray->dump();
      bounced += depth > 0;
    }
  }
  EXPECT_GT(bounced, 2);
}

}  // namespace
}  // namespace durer

namespace durer {
namespace {

// A batch job's camera passes the same check as a scene file's: a degenerate one fails that
// job by name, and the next job still renders.
TEST_F(RenderAssembly, a_degenerate_job_camera_fails_its_job_naming_the_key) {
  const fs::path scene = kScenes / "cornell_whitted.json";
  std::ofstream(path("jobs.json")) << json{
      {"defaults", {{"resolution", {16, 12}}}},
      {"jobs",
       {{{"name", "pinched"}, {"scene", scene.string()}, {"output", path("bad.exr").string()},
         {"camera", {{"from", {1, 2, 3}}, {"at", {1, 2, 3}}}}},
        {{"name", "no up"}, {"scene", scene.string()}, {"output", path("bad2.exr").string()},
         {"camera", {{"up", {0, 0, 0}}}}},
        {{"name", "fine"}, {"scene", scene.string()}, {"output", path("good.exr").string()}}}}}.dump();
  const auto r = run_durer("batch " + quoted(path("jobs.json")));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("camera.at coincides with camera.from"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("camera.up is zero"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(path("bad.exr")) || fs::exists(path("bad2.exr")));
  EXPECT_TRUE(fs::exists(path("good.exr")));
}

TEST_F(RenderAssembly, a_mesh_beyond_float_range_is_refused_not_rendered_flat) {
  std::ofstream(path("huge.ply")) << "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                                     "property float z\nelement face 1\nproperty list uchar int vertex_indices\n"
                                     "end_header\n-1e20 -1e20 0\n1e20 -1e20 0\n0 3e38 0\n3 0 1 2\n";
  const auto r = run_durer("render " + quoted(path("huge.ply")) + " -o " + quoted(path("huge.exr")));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("huge.ply"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("beyond 1e17"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(path("huge.exr")));
}

}  // namespace
}  // namespace durer
