// Tests for durer's JSON scene format (io/json_scene_reader.h): what each block sets, NFF
// inclusion, and errors that name the line (syntax) or the JSON path (values).
#include "io/json_scene_reader.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "io/scene_error.h"
#include "tests/test_support.h"

namespace fs = std::filesystem;

namespace {

using durer::Cone;
using durer::read_json_scene;
using durer::Scene;
using durer::SceneError;
using durer::TriangleMesh;
using durer::Vec3;

void expect_vec_eq(const Vec3& actual, const Vec3& expected) {
  EXPECT_FLOAT_EQ(actual.x, expected.x);
  EXPECT_FLOAT_EQ(actual.y, expected.y);
  EXPECT_FLOAT_EQ(actual.z, expected.z);
}

// A position of the scene in the JSON's coordinates: the reader puts the scene in the
// camera's frame (Scene::file_origin).
Vec3 in_file(const Scene& scene, const Vec3& p) {
  const auto q = scene.to_file(p);
  return {float(q[0]), float(q[1]), float(q[2])};
}

const char* const kScene = R"({
  "camera": {"from": [0, -5, 1], "at": [0, 0, 0.5], "up": [0, 0, 1], "fov": 30, "hither": 0.1},
  "render": {"width": 40, "height": 30, "spp": 4, "max_depth": 3, "min_contribution": 0.01, "seed": 7},
  "background": [0.1, 0.2, 0.3],
  "materials": {
    "red": {"color": [1, 0, 0], "kd": 0.8, "ks": 0.2, "shininess": 10},
    "glass": {"kd": 0, "transmittance": 1, "ior": 1.5},
    "grey": {"color": 0.5, "specular_color": [0.9, 0.8, 0.7]}
  },
  "lights": [
    {"position": [1, 2, 3], "intensity": [2, 2, 2]},
    {"type": "point", "position": [0, 0, 5], "intensity": 0.5, "falloff": true}
  ],
  "shapes": [
    {"type": "sphere", "center": [0, 0, 1], "radius": 0.5, "material": "red"},
    {"type": "cone", "base": [1, 0, 0], "apex": [1, 0, 1], "base_radius": 0.4, "apex_radius": 0.1, "material": "glass"},
    {"type": "cylinder", "base": [-1, 0, 0], "apex": [-1, 0, 2], "radius": 0.25, "material": "grey"},
    {"type": "mesh", "name": "floor",
     "positions": [-2, -2, 0,  2, -2, 0,  2, 2, 0,  -2, 2, 0],
     "indices": [0, 1, 2,  0, 2, 3],
     "normals": [0, 0, 2,  0, 0, 1,  0, 0, 1,  0, 0, 1],
     "material": "grey"}
  ]
})";

uint32_t material_id(const Scene& scene, const std::string& name) {
  for (size_t i = 0; i < scene.materials.size(); ++i)
    if (scene.materials[i].name == name) return uint32_t(i);
  ADD_FAILURE() << "no material " << name;
  return 0;
}

// Reads `text`, which must fail, and returns the error.
SceneError read_error(const std::string& text) {
  try {
    read_json_scene(text, "bad.json");
  } catch (const SceneError& e) {
    return e;
  }
  ADD_FAILURE() << "no SceneError for:\n" << text;
  return SceneError("bad.json", -1, "none");
}

// The error names the file and the JSON path of the bad value.
void expect_error_at_path(const std::string& text, const std::string& path, const std::string& fragment) {
  const SceneError e = read_error(text);
  const std::string what = e.what();
  EXPECT_EQ(what.rfind("bad.json", 0), 0u) << what;
  EXPECT_NE(what.find(path + ": "), std::string::npos) << "expected path " << path << " in: " << what;
  EXPECT_NE(what.find(fragment), std::string::npos) << what;
}

// One shape in an otherwise valid scene.
std::string with_shape(const std::string& shape) {
  return R"({"materials": {"red": {}}, "shapes": [{"type": "sphere", "center": [0, 0, 0], "radius": 1}, )" + shape +
         "]}";
}

TEST(JsonSceneReader, camera_block_sets_the_view) {
  const Scene scene = read_json_scene(kScene, "scene.json");
  expect_vec_eq(in_file(scene, scene.camera.from), {0, -5, 1});
  expect_vec_eq(in_file(scene, scene.camera.at), {0, 0, 0.5f});
  expect_vec_eq(scene.camera.up, {0, 0, 1});
  EXPECT_FLOAT_EQ(scene.camera.fov_degrees, 30);
  EXPECT_FLOAT_EQ(scene.camera.hither, 0.1f);
  EXPECT_EQ(scene.source, "scene.json");
}

TEST(JsonSceneReader, render_block_sets_the_render_settings) {
  const Scene scene = read_json_scene(kScene, "scene.json");
  EXPECT_EQ(scene.settings.width, 40);
  EXPECT_EQ(scene.settings.height, 30);
  EXPECT_EQ(scene.settings.samples_per_pixel, 4);
  EXPECT_EQ(scene.settings.max_depth, 3);
  EXPECT_FLOAT_EQ(scene.settings.min_contribution, 0.01f);
  EXPECT_EQ(scene.settings.seed, 7u);
  expect_vec_eq(scene.background, {0.1f, 0.2f, 0.3f});
}

TEST(JsonSceneReader, materials_are_named_and_a_single_number_is_a_grey) {
  const Scene scene = read_json_scene(kScene, "scene.json");
  ASSERT_EQ(scene.materials.size(), 3u);
  const durer::Material& red = scene.materials[material_id(scene, "red")];
  expect_vec_eq(red.color, {1, 0, 0});
  EXPECT_FLOAT_EQ(red.kd, 0.8f);
  EXPECT_FLOAT_EQ(red.ks, 0.2f);
  EXPECT_FLOAT_EQ(red.shininess, 10);
  const durer::Material& glass = scene.materials[material_id(scene, "glass")];
  EXPECT_TRUE(glass.is_dielectric());
  EXPECT_FLOAT_EQ(glass.ior, 1.5f);
  const durer::Material& grey = scene.materials[material_id(scene, "grey")];
  expect_vec_eq(grey.color, {0.5f, 0.5f, 0.5f});
  expect_vec_eq(grey.specular_color, {0.9f, 0.8f, 0.7f});
}

TEST(JsonSceneReader, lights_are_point_lights_with_optional_falloff) {
  const Scene scene = read_json_scene(kScene, "scene.json");
  ASSERT_EQ(scene.point_lights.size(), 2u);
  expect_vec_eq(in_file(scene, scene.point_lights[0].position), {1, 2, 3});
  expect_vec_eq(scene.point_lights[0].intensity, {2, 2, 2});
  EXPECT_FALSE(scene.point_lights[0].falloff);
  expect_vec_eq(scene.point_lights[1].intensity, {0.5f, 0.5f, 0.5f});
  EXPECT_TRUE(scene.point_lights[1].falloff);
}

TEST(JsonSceneReader, sphere_cone_and_cylinder_carry_their_geometry_and_material) {
  const Scene scene = read_json_scene(kScene, "scene.json");
  ASSERT_EQ(scene.spheres.size(), 1u);
  expect_vec_eq(in_file(scene, scene.spheres[0].center), {0, 0, 1});
  EXPECT_FLOAT_EQ(scene.spheres[0].radius, 0.5f);
  EXPECT_EQ(scene.spheres[0].material, material_id(scene, "red"));
  ASSERT_EQ(scene.cones.size(), 2u);
  const Cone& cone = scene.cones[0];
  expect_vec_eq(in_file(scene, cone.base), {1, 0, 0});
  expect_vec_eq(in_file(scene, cone.apex), {1, 0, 1});
  EXPECT_FLOAT_EQ(cone.base_radius, 0.4f);
  EXPECT_FLOAT_EQ(cone.apex_radius, 0.1f);
  EXPECT_EQ(cone.material, material_id(scene, "glass"));
  const Cone& cylinder = scene.cones[1];
  EXPECT_FLOAT_EQ(cylinder.base_radius, 0.25f);
  EXPECT_FLOAT_EQ(cylinder.apex_radius, 0.25f);
  EXPECT_EQ(cylinder.material, material_id(scene, "grey"));
}

TEST(JsonSceneReader, inline_mesh_keeps_positions_indices_and_unit_normals) {
  const Scene scene = read_json_scene(kScene, "scene.json");
  ASSERT_EQ(scene.meshes.size(), 1u);
  const TriangleMesh& floor = scene.meshes[0];
  EXPECT_EQ(floor.name, "floor");
  EXPECT_EQ(floor.triangle_count(), 2u);
  ASSERT_EQ(floor.positions.size(), 4u);
  expect_vec_eq(in_file(scene, floor.positions[2]), {2, 2, 0});
  EXPECT_EQ(floor.indices, (std::vector<uint32_t>{0, 1, 2, 0, 2, 3}));
  ASSERT_EQ(floor.normals.size(), 4u);
  expect_vec_eq(floor.normals[0], {0, 0, 1});  // given as (0, 0, 2)
  EXPECT_EQ(floor.material, material_id(scene, "grey"));
  EXPECT_EQ(scene.primitive_count(), 1u + 2u + 2u);
}

TEST(JsonSceneReader, scene_without_materials_gets_a_default_one) {
  const Scene scene = read_json_scene(R"({"shapes": [{"type": "sphere", "center": [0, 0, 0], "radius": 1}]})", "s.json");
  ASSERT_EQ(scene.materials.size(), 1u);
  EXPECT_EQ(scene.spheres.at(0).material, 0u);
}

TEST(JsonSceneReader, include_nff_reads_its_geometry_and_the_json_adds_to_it_and_overrides_the_view) {
  const fs::path folder = durer::testing::temporary_folder("json-include");
  fs::create_directories(folder / "nff");
  {
    std::ofstream nff(folder / "nff" / "base.nff");
    nff << "v\nfrom 0 -10 0\nat 0 0 0\nup 0 0 1\nangle 40\nhither 0\nresolution 64 48\n"
           "l 0 0 10\n"
           "f 1 1 1 1 0 0 0 0\n"
           "s 0 0 0 1\ns 2 0 0 1\n"
           "p 3\n0 0 0\n1 0 0\n0 1 0\n";
  }
  {
    std::ofstream json(folder / "scene.json");
    json << R"({
      "include_nff": "nff/base.nff",
      "camera": {"from": [0, -20, 0]},
      "materials": {"blue": {"color": [0, 0, 1]}},
      "shapes": [{"type": "sphere", "center": [4, 0, 0], "radius": 0.5, "material": "blue"}]
    })";
  }
  const std::string path = (folder / "scene.json").string();
  const Scene scene = durer::read_json_scene_file(path);
  EXPECT_EQ(scene.source, path);
  ASSERT_EQ(scene.spheres.size(), 3u);
  EXPECT_EQ(scene.meshes.size(), 1u);
  EXPECT_EQ(scene.point_lights.size(), 1u);
  EXPECT_EQ(scene.settings.width, 64);  // the NFF's resolution, which the JSON does not override
  expect_vec_eq(in_file(scene, scene.camera.from), {0, -20, 0});
  expect_vec_eq(in_file(scene, scene.camera.at), {0, 0, 0});  // the NFF's
  // The frame is the NFF's viewpoint, and the JSON's positions join the NFF's in it.
  EXPECT_EQ(scene.file_origin, (std::array<double, 3>{0, -10, 0}));
  expect_vec_eq(scene.spheres[1].center, {2, 10, 0});
  expect_vec_eq(scene.spheres[2].center, {4, 10, 0});
  // The JSON's materials come after the NFF's, and its shapes refer to them by name.
  ASSERT_EQ(scene.materials.size(), 2u);
  EXPECT_EQ(scene.spheres[2].material, 1u);
  expect_vec_eq(scene.materials[1].color, {0, 0, 1});
  EXPECT_EQ(scene.spheres[0].material, 0u);
  fs::remove_all(folder);
}

// Far from the JSON's origin, positions are read in double less the camera's position, and
// a mesh file's vertices move into the same frame: detail finer than float's spacing at 1e5
// (0.0078) survives.
TEST(JsonSceneReader, positions_are_read_in_double_in_the_cameras_frame_with_mesh_files) {
  const fs::path folder = durer::testing::temporary_folder("json-camera-frame");
  std::ofstream(folder / "tri.ply") << "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n"
                                       "property float y\nproperty float z\nelement face 1\n"
                                       "property list uchar int vertex_indices\nend_header\n"
                                       "100000 0 0\n100001 0 0\n100000 1 0\n3 0 1 2\n";
  std::ofstream(folder / "scene.json") << R"({
    "camera": {"from": [100000.25, -5, 0.5], "at": [100000.25, 0, 0.5], "up": [0, 0, 1]},
    "lights": [{"position": [100000.5, -5, 5]}],
    "shapes": [{"type": "sphere", "center": [100000.2503, 0, 0.5], "radius": 0.001},
               {"type": "mesh", "positions": [100000.0001, 0, 0, 100000.0002, 0, 0, 100000.0001, 0.001, 0],
                "indices": [0, 1, 2]},
               {"type": "mesh", "file": "tri.ply"}]
  })";
  const Scene scene = durer::read_json_scene_file((folder / "scene.json").string());
  EXPECT_EQ(scene.file_origin, (std::array<double, 3>{100000.25, -5, 0.5}));
  expect_vec_eq(scene.camera.from, {0, 0, 0});
  expect_vec_eq(scene.camera.at, {0, 5, 0});
  expect_vec_eq(scene.point_lights[0].position, {0.25f, 0, 4.5f});
  EXPECT_EQ(scene.spheres[0].center.x, float(100000.2503 - 100000.25));
  ASSERT_EQ(scene.meshes.size(), 2u);
  EXPECT_NEAR(scene.meshes[0].positions[1].x - scene.meshes[0].positions[0].x, 1e-4f, 1e-8f);
  expect_vec_eq(scene.meshes[1].positions[1], {0.75f, 5, -0.5f});
  fs::remove_all(folder);
}

TEST(JsonSceneReader, a_camera_given_only_its_position_still_looks_at_the_files_origin) {
  const Scene scene = read_json_scene(R"({"camera": {"from": [0, 0, 4]}})", "scene.json");
  expect_vec_eq(scene.camera.from, {0, 0, 0});
  expect_vec_eq(in_file(scene, scene.camera.at), {0, 0, 0});
}

TEST(JsonSceneReader, error_in_an_included_nff_names_the_nff_file_and_line) {
  const fs::path folder = durer::testing::temporary_folder("json-include-bad");
  std::ofstream(folder / "bad.nff") << "v\nfrom 0 -10 0\nat 0 0 0\nup 0 0 1\nangle 40\nhither 0\nresolution 8 8\np 2\n";
  std::ofstream(folder / "scene.json") << R"({"include_nff": "bad.nff"})";
  try {
    durer::read_json_scene_file((folder / "scene.json").string());
    ADD_FAILURE() << "no error";
  } catch (const SceneError& e) {
    EXPECT_EQ(e.file(), (folder / "bad.nff").string());
    EXPECT_EQ(e.line(), 8);
    // The message names the JSON that includes it, and the key, first.
    EXPECT_EQ(std::string(e.what()).rfind((folder / "scene.json").string() + ": scene.include_nff: " +
                                              (folder / "bad.nff").string() + ":8: ", 0),
              0u)
        << e.what();
  }
  fs::remove_all(folder);
}

// ---------------------------------------------------------------------------------------------
// Errors

TEST(JsonSceneReader, syntax_error_reports_the_line) {
  const SceneError e = read_error("{\n  \"camera\": {\"fov\": 30},\n  \"background\": [0, 0,, 0]\n}\n");
  EXPECT_EQ(e.line(), 3) << e.what();
  EXPECT_EQ(std::string(e.what()).rfind("bad.json:3: JSON syntax error", 0), 0u) << e.what();
}

TEST(JsonSceneReader, unterminated_string_reports_the_line_it_is_on) {
  const SceneError e = read_error("{\n  \"background\": \"black\n}\n");
  EXPECT_EQ(e.line(), 2) << e.what();
}

TEST(JsonSceneReader, syntax_error_at_the_start_of_a_line_reports_that_line) {
  const SceneError e = read_error("{\n  \"render\": {\"width\": 8}\n  \"background\": 0\n}\n");
  EXPECT_EQ(e.line(), 3) << e.what();
}

TEST(JsonSceneReader, top_level_that_is_not_an_object_is_an_error) {
  const SceneError e = read_error("[1, 2, 3]");
  EXPECT_NE(std::string(e.what()).find("object"), std::string::npos) << e.what();
}

TEST(JsonSceneReader, unknown_material_is_an_error_naming_the_path) {
  expect_error_at_path(with_shape(R"({"type": "sphere", "center": [0, 0, 0], "radius": 1, "material": "gold"})"),
                       "scene.shapes[1].material", "unknown material 'gold'");
}

TEST(JsonSceneReader, unknown_shape_type_is_an_error_naming_the_path) {
  expect_error_at_path(with_shape(R"({"type": "torus", "center": [0, 0, 0]})"), "scene.shapes[1].type",
                       "unknown shape type 'torus'");
}

TEST(JsonSceneReader, negative_radius_is_an_error_naming_the_path) {
  expect_error_at_path(with_shape(R"({"type": "sphere", "center": [0, 0, 0], "radius": -1})"),
                       "scene.shapes[1].radius", "must be positive");
  expect_error_at_path(with_shape(R"({"type": "cylinder", "base": [0, 0, 0], "apex": [0, 0, 1], "radius": -1})"),
                       "scene.shapes[1]", "must not be negative");
}

TEST(JsonSceneReader, mesh_index_out_of_range_is_an_error_naming_the_path) {
  expect_error_at_path(with_shape(R"({"type": "mesh", "positions": [0, 0, 0, 1, 0, 0, 0, 1, 0], "indices": [0, 1, 3]})"),
                       "scene.shapes[1].indices", "index 3 is not a vertex");
  expect_error_at_path(with_shape(R"({"type": "mesh", "positions": [0, 0, 0, 1, 0, 0, 0, 1, 0], "indices": [0, 1, -1]})"),
                       "scene.shapes[1].indices", "index -1 is not a vertex");
}

TEST(JsonSceneReader, number_too_large_for_a_double_is_a_scene_error_naming_the_file_and_the_number) {
  // JSON has no NaN or infinity literals; nlohmann refuses a literal that overflows a double
  // while parsing, before any value has a path, so the error names the file and the literal.
  const std::pair<std::string, std::string> cases[] = {
      {with_shape(R"({"type": "sphere", "center": [0, 1e999, 0], "radius": 1})"), "1e999"},
      {R"({"camera": {"fov": -1e400}})", "-1e400"}};
  for (const auto& [text, literal] : cases) {
    const SceneError e = read_error(text);
    const std::string what = e.what();
    EXPECT_EQ(what.rfind("bad.json: ", 0), 0u) << what;
    EXPECT_NE(what.find("number overflow parsing '" + literal + "'"), std::string::npos) << what;
  }
}

TEST(JsonSceneReader, value_of_the_wrong_type_is_an_error_naming_the_path) {
  expect_error_at_path(R"({"render": {"width": "wide"}})", "scene.render.width", "expected an integer");
  expect_error_at_path(R"({"lights": [{"position": [0, 0]}]})", "scene.lights[0].position", "expected [x, y, z]");
  expect_error_at_path(R"({"lights": [{"intensity": 1}]})", "scene.lights[0].position", "missing");
  expect_error_at_path(R"({"lights": [{"position": [0, 0, 1], "falloff": "yes"}]})", "scene.lights[0].falloff",
                       "expected true or false");
}

TEST(JsonSceneReader, sampling_choices_are_read_and_sobol_is_for_pixels_only) {
  const Scene scene = read_json_scene(
      R"({"render": {"pixel_sampling": "adaptive-variance", "pixel_pattern": "sobol",
                     "variance_criterion": "relative", "variance_threshold": 0.05}})",
      "sampling.json");
  EXPECT_EQ(scene.settings.pixel_pattern, durer::SamplePattern::Sobol);
  EXPECT_EQ(scene.settings.variance_criterion, durer::VarianceCriterion::Relative);
  EXPECT_FLOAT_EQ(scene.settings.variance_threshold, 0.05f);
  expect_error_at_path(R"({"render": {"light_sampling": "sobol"}})", "scene.render.light_sampling", "pixel pattern");
  expect_error_at_path(R"({"render": {"variance_criterion": "strict"}})", "scene.render.variance_criterion",
                       "unknown value 'strict'");
  const Scene contrast = read_json_scene(
      R"({"render": {"pixel_sampling": "adaptive-contrast", "contrast_metric": "sum", "contrast_threshold": 0.3,
                     "contrast_gamma": 2.5, "adaptive_penumbra": true, "adaptive_penumbra_level": 2,
                     "exact_lit_subgrids": true}})",
      "contrast.json");
  EXPECT_EQ(contrast.settings.contrast_metric, durer::ContrastMetric::Sum);
  EXPECT_FLOAT_EQ(contrast.settings.contrast_gamma, 2.5f);
  EXPECT_EQ(contrast.settings.adaptive_penumbra_level, 2);
  EXPECT_TRUE(contrast.settings.exact_lit_subgrids);
  expect_error_at_path(R"({"render": {"exact_lit_subgrids": true}})", "scene.render.exact_lit_subgrids",
                       "needs adaptive_penumbra");
  expect_error_at_path(R"({"render": {"contrast_gamma": 0}})", "scene.render.contrast_gamma", "must be a positive number");
  expect_error_at_path(R"({"render": {"adaptive_penumbra_level": 6}})", "scene.render.adaptive_penumbra_level",
                       "must be in [0, 5]");
  expect_error_at_path(R"({"render": {"contrast_metric": "l2"}})", "scene.render.contrast_metric", "unknown value 'l2'");
  const Scene cropped = read_json_scene(R"({"render": {"width": 64, "height": 48, "crop": [8, 4, 16, 20]}})", "crop.json");
  EXPECT_EQ(cropped.settings.crop.x, 8);
  EXPECT_EQ(cropped.settings.crop.y, 4);
  EXPECT_EQ(cropped.settings.crop.width, 16);
  EXPECT_EQ(cropped.settings.crop.height, 20);
  expect_error_at_path(R"({"render": {"width": 64, "height": 48, "crop": [8, 40, 16, 20]}})", "scene.render.crop",
                       "does not fit the 64x48 image");
  expect_error_at_path(R"({"render": {"crop": [8, 4, 16]}})", "scene.render.crop", "must be [x, y, width, height]");
}

TEST(JsonSceneReader, non_positive_resolution_is_an_error_naming_the_path) {
  expect_error_at_path(R"({"render": {"width": -5, "height": 8}})", "scene.render.width", "must be in [1, 65536], got -5");
}

TEST(JsonSceneReader, integer_beyond_the_range_of_int_is_an_error_not_a_wrapped_value) {
  expect_error_at_path(R"({"render": {"width": 4294967304, "height": 8}})", "scene.render.width", "out of range");
  expect_error_at_path(R"({"render": {"spp": -4294967295}})", "scene.render.spp", "out of range");
}

TEST(JsonSceneReader, missing_file_is_an_error_naming_the_file) {
  const std::string path = ::testing::TempDir() + "no-such-scene.json";
  try {
    durer::read_json_scene_file(path);
    FAIL() << "no error";
  } catch (const SceneError& e) {
    EXPECT_EQ(e.file(), path);
  }
}


// One named material in an otherwise empty scene.
std::string with_material(const std::string& material) {
  return R"({"materials": {"m": )" + material + R"(}, "shapes": [{"type": "sphere", "center": [0, 0, 0], "radius": 1, "material": "m"}]})";
}

const durer::Material& only_material(const Scene& scene) { return scene.materials.at(0); }

TEST(JsonSceneReader, untyped_materials_are_phong_in_physical_units_and_nff_keeps_its_own) {
  const Scene scene = read_json_scene(with_material(R"({"color": 0.5, "kd": 0.8})"), "s.json");
  EXPECT_EQ(only_material(scene).model, durer::MaterialModel::Phong);
  EXPECT_TRUE(only_material(scene).physical());
  EXPECT_FALSE(durer::Material{}.physical());  // the NFF reader's: the SPD's meaning
  EXPECT_EQ(read_json_scene(with_material(R"({"type": "phong", "kd": 0.8})"), "s.json").materials[0].model,
            durer::MaterialModel::Phong);
}

TEST(JsonSceneReader, typed_materials_read_their_parameters) {
  {
    const durer::Material m = only_material(read_json_scene(with_material(R"({"type": "diffuse", "reflectance": [0.1, 0.2, 0.3]})"), "s.json"));
    EXPECT_EQ(m.model, durer::MaterialModel::Diffuse);
    expect_vec_eq(m.color, {0.1f, 0.2f, 0.3f});
  }
  {
    const durer::Material m = only_material(read_json_scene(
        with_material(R"({"type": "conductor", "alpha": 0.2, "eta": [0.2, 0.4, 1.4], "k": [3.6, 2.4, 1.8]})"), "s.json"));
    EXPECT_EQ(m.model, durer::MaterialModel::Conductor);
    EXPECT_FLOAT_EQ(m.microfacet_alpha, 0.2f);
    EXPECT_TRUE(m.complex_ior);
    // Whitted's mirror is tinted by the Fresnel reflectance at normal incidence.
    EXPECT_NEAR(m.specular_color.x, (0.64f + 3.6f * 3.6f) / (1.44f + 3.6f * 3.6f), 1e-6f);
  }
  {
    const durer::Material m = only_material(read_json_scene(with_material(R"({"type": "conductor", "roughness": 0.5, "f0": [0.9, 0.6, 0.3]})"), "s.json"));
    EXPECT_FLOAT_EQ(m.microfacet_alpha, 0.25f);  // alpha = roughness^2
    EXPECT_FALSE(m.complex_ior);
    expect_vec_eq(m.specular_color, {0.9f, 0.6f, 0.3f});
  }
  {
    // Multiple-scattering compensation: off unless asked for, on conductors and dielectrics.
    EXPECT_FALSE(only_material(read_json_scene(with_material(R"({"type": "conductor", "roughness": 0.5})"), "s.json"))
                     .energy_compensation);
    EXPECT_TRUE(only_material(read_json_scene(
                                  with_material(R"({"type": "conductor", "roughness": 0.5, "energy_compensation": true})"),
                                  "s.json"))
                    .energy_compensation);
    EXPECT_TRUE(only_material(read_json_scene(
                                  with_material(R"({"type": "dielectric", "alpha": 0.4, "energy_compensation": true})"),
                                  "s.json"))
                    .energy_compensation);
  }
  {
    const durer::Material m = only_material(read_json_scene(
        with_material(R"({"type": "dielectric", "ior": 1.33, "alpha": 0.1, "attenuation_color": 0.5, "attenuation_distance": 2})"), "s.json"));
    EXPECT_EQ(m.model, durer::MaterialModel::Dielectric);
    EXPECT_TRUE(m.is_dielectric());
    EXPECT_FLOAT_EQ(m.ior, 1.33f);
    EXPECT_NEAR(m.absorption.x, std::log(2.0f) / 2, 1e-6f);
  }
  {
    const durer::Material m = only_material(read_json_scene(
        with_material(R"({"type": "gltf", "base_color": [1, 0.5, 0.2], "metallic": 0.3, "roughness": 0.4, "ior": 1.4})"), "s.json"));
    EXPECT_EQ(m.model, durer::MaterialModel::Gltf);
    EXPECT_FLOAT_EQ(m.pbr.metallic, 0.3f);
    EXPECT_FLOAT_EQ(m.pbr.roughness, 0.4f);
    EXPECT_FLOAT_EQ(m.ior, 1.4f);
  }
}

TEST(JsonSceneReader, bad_material_parameters_name_the_key) {
  expect_error_at_path(with_material(R"({"type": "velvet"})"), "scene.materials.m.type", "unknown material type 'velvet'");
  expect_error_at_path(with_material(R"({"type": "conductor", "roughness": 1.5})"), "scene.materials.m.roughness", "[0, 1]");
  expect_error_at_path(with_material(R"({"type": "conductor", "alpha": -0.1})"), "scene.materials.m.alpha", "[0, 1]");
  expect_error_at_path(with_material(R"({"type": "conductor", "alpha": 0.1, "roughness": 0.1})"), "scene.materials.m.roughness", "not both");
  expect_error_at_path(with_material(R"({"type": "conductor", "eta": [0, 1, 1]})"), "scene.materials.m.eta", "positive");
  expect_error_at_path(with_material(R"({"type": "diffuse", "reflectance": [-0.1, 0.5, 0.5]})"), "scene.materials.m.reflectance", "negative");
  expect_error_at_path(with_material(R"({"type": "dielectric", "ior": 0})"), "scene.materials.m.ior", "positive");
  expect_error_at_path(with_material(R"({"type": "dielectric", "ior": -1.5})"), "scene.materials.m.ior", "positive");
  expect_error_at_path(with_material(R"({"type": "diffuse", "roughnes": 0.5})"), "scene.materials.m.roughnes", "unknown parameter");
  expect_error_at_path(with_material(R"({"type": "gltf", "metallic": 2})"), "scene.materials.m.metallic", "[0, 1]");
  expect_error_at_path(with_material(R"({"type": "diffuse", "reflectance": "red"})"), "scene.materials.m.reflectance", "expected");
  expect_error_at_path(with_material(R"({"type": "conductor", "energy_compensation": 1})"),
                       "scene.materials.m.energy_compensation", "expected true or false");
  expect_error_at_path(with_material(R"({"type": "diffuse", "energy_compensation": true})"),
                       "scene.materials.m.energy_compensation", "unknown parameter");
}

}  // namespace
