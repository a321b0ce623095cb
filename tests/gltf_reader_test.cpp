// Tests for the glTF reader (io/gltf_reader.h) on files built here: index types, node
// transforms, instancing of shared meshes, cameras, lights and extensions; then every
// Khronos sample model in tests/data/gltf loads and renders without a non-finite sample.
#include "io/gltf_reader.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

#include "io/oiio_texture.h"
#include "io/scene_error.h"
#include "renderer/embree/embree_intersector.h"
#include "renderer/random.h"
#include "io/scene_loader.h"
#include "renderer/intersector.h"
#include "renderer/sample_loop.h"
#include "renderer/threading.h"
#include "shading/whitted_integrator.h"
#include "shading/bsdfs.h"
#include "tests/base64.h"
#include "tests/test_support.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

using durer::Scene;
using durer::Vec3;

template <typename T>
void append(std::string& buffer, T value) {
  buffer.append(reinterpret_cast<const char*>(&value), sizeof value);
}

// A unit quad in the xy plane facing +z (two triangles), indices of component type
// `index_type` (5121 u8, 5123 u16, 5125 u32), as a glTF document with one mesh and no nodes.
json quad_document(int index_type) {
  std::string buffer;
  const float positions[4][3] = {{-0.5f, -0.5f, 0}, {0.5f, -0.5f, 0}, {0.5f, 0.5f, 0}, {-0.5f, 0.5f, 0}};
  for (const auto& p : positions)
    for (float c : p) append(buffer, c);
  const int indices[6] = {0, 1, 2, 0, 2, 3};
  const size_t index_offset = buffer.size();
  for (int i : indices) {
    if (index_type == 5121) append(buffer, uint8_t(i));
    if (index_type == 5123) append(buffer, uint16_t(i));
    if (index_type == 5125) append(buffer, uint32_t(i));
  }
  const size_t index_bytes = buffer.size() - index_offset;
  while (buffer.size() % 4) buffer.push_back('\0');
  json doc;
  doc["asset"] = {{"version", "2.0"}};
  doc["buffers"] = json::array({{{"byteLength", buffer.size()},
                                 {"uri", "data:application/octet-stream;base64," + durer::testing::base64(buffer)}}});
  doc["bufferViews"] = json::array({{{"buffer", 0}, {"byteOffset", 0}, {"byteLength", 48}},
                                     {{"buffer", 0}, {"byteOffset", index_offset}, {"byteLength", index_bytes}}});
  doc["accessors"] = json::array(
      {{{"bufferView", 0}, {"componentType", 5126}, {"count", 4}, {"type", "VEC3"},
        {"min", {-0.5, -0.5, 0}}, {"max", {0.5, 0.5, 0}}},
       {{"bufferView", 1}, {"componentType", index_type}, {"count", 6}, {"type", "SCALAR"}}});
  doc["meshes"] = json::array({{{"name", "quad"}, {"primitives", json::array({{{"attributes", {{"POSITION", 0}}},
                                                                                {"indices", 1}}})}}});
  doc["nodes"] = json::array();
  doc["scenes"] = json::array({{{"nodes", json::array()}}});
  doc["scene"] = 0;
  return doc;
}

void add_node(json& doc, json node) {
  doc["scenes"][0]["nodes"].push_back(doc["nodes"].size());
  doc["nodes"].push_back(std::move(node));
}

std::string write_document(const json& doc, const std::string& tag) {
  const std::string dir = durer::testing::temporary_folder(tag);
  const std::string path = (fs::path(dir) / (tag + ".gltf")).string();
  std::ofstream(path) << doc.dump(2);
  return path;
}

TEST(GltfReader, EveryIndexTypeReadsTheSameTriangles) {
  for (int type : {5121, 5123, 5125}) {
    json doc = quad_document(type);
    add_node(doc, {{"mesh", 0}});
    const Scene scene = durer::read_gltf_file(write_document(doc, "index" + std::to_string(type)));
    ASSERT_EQ(scene.meshes.size(), 1u) << type;
    EXPECT_EQ(scene.meshes[0].indices, (std::vector<uint32_t>{0, 1, 2, 0, 2, 3})) << type;
    EXPECT_TRUE(scene.instances.empty());
  }
}

TEST(GltfReader, AMeshUsedOnceIsTransformedIntoWorldSpace) {
  json doc = quad_document(5123);
  // A parent that moves, a child that scales by 2: the world transform is their product.
  doc["nodes"].push_back({{"mesh", 0}, {"scale", {2, 2, 2}}});
  add_node(doc, {{"translation", {0, 0, -3}}, {"children", {0}}});
  const Scene scene = durer::read_gltf_file(write_document(doc, "flat"));
  ASSERT_EQ(scene.meshes.size(), 1u);
  EXPECT_TRUE(scene.instances.empty());
  EXPECT_EQ(scene.meshes[0].positions[2], Vec3(1, 1, -3));
}

TEST(GltfReader, TwoNodesSharingOneMeshBecomeTwoInstancesAndBothRender) {
  json doc = quad_document(5125);
  add_node(doc, {{"mesh", 0}, {"translation", {-1, 0, 0}}});
  // The second one turned a quarter about z and mirrored in x: a world normal still faces +z.
  add_node(doc, {{"mesh", 0}, {"translation", {1, 0, 0}}, {"rotation", {0, 0, std::sqrt(0.5), std::sqrt(0.5)}},
                 {"scale", {-1, 1, 1}}});
  Scene scene = durer::read_gltf_file(write_document(doc, "instances"));
  ASSERT_EQ(scene.meshes.size(), 1u);
  ASSERT_EQ(scene.instances.size(), 2u);
  EXPECT_TRUE(scene.is_instanced(0));
  EXPECT_EQ(scene.primitive_count(), 4u);
  const durer::Bounds3 b = scene.bounds();
  EXPECT_FLOAT_EQ(b.lower.x, -1.5f);
  EXPECT_FLOAT_EQ(b.upper.x, 1.5f);

  scene.settings.width = 96;
  scene.settings.height = 48;
  const durer::Film film = durer::testing::render_with_embree(scene, 1);
  const durer::PinholeCamera camera(scene.camera, 96, 48);
  for (float x : {-1.0f, 1.0f}) {
    float fx, fy;
    ASSERT_TRUE(camera.project(Vec3(x, 0, 0) - scene.camera.from, fx, fy));
    const durer::Rgb pixel = film.at(int(fx), int(fy));
    EXPECT_NE(pixel, scene.background) << "the instance at x = " << x << " is missing";
    EXPECT_GT(durer::luminance(pixel), 0.05f);
  }
  // Between them, the background.
  float fx, fy;
  ASSERT_TRUE(camera.project(Vec3(0, 0, 0) - scene.camera.from, fx, fy));
  EXPECT_EQ(film.at(int(fx), int(fy)), scene.background);

  // A hit on the mirrored instance reports a world-space point and a unit normal along z.
  const auto intersector = durer::make_embree_intersector(scene);
  durer::Ray ray;
  ray.origin = {1.2f, 0.1f, 5};
  ray.direction = {0, 0, -1};
  durer::Hit hit;
  ASSERT_TRUE(intersector->intersect(ray, hit));
  EXPECT_NEAR(hit.point.x, 1.2f, 1e-5f);
  EXPECT_NEAR(hit.point.z, 0.0f, 1e-5f);
  EXPECT_NEAR(std::fabs(hit.geometric_normal.z), 1.0f, 1e-5f);
  EXPECT_GT(hit.offset_scale, 0.0f);
}

TEST(GltfReader, PerspectiveCameraYfovBecomesTheFovAcrossTheShorterAxis) {
  for (double aspect : {2.0, 0.5}) {
    json doc = quad_document(5123);
    add_node(doc, {{"mesh", 0}});
    doc["cameras"] = json::array({{{"type", "perspective"},
                                   {"perspective", {{"yfov", 0.5}, {"znear", 0.01}, {"aspectRatio", aspect}}}}});
    add_node(doc, {{"camera", 0}, {"translation", {0, 0, 4}}});
    const Scene scene = durer::read_gltf_file(write_document(doc, "camera"));
    EXPECT_EQ(scene.settings.height, int(std::lround(512 / aspect)));
    const double expected = aspect >= 1 ? 0.5 : 2 * std::atan(std::tan(0.25) * aspect);
    EXPECT_NEAR(scene.camera.fov_degrees, expected * 180 / M_PI, 1e-4);
    EXPECT_EQ(scene.camera.from, Vec3(0, 0, 4));
    EXPECT_NEAR(scene.camera.at.z, 3.0f, 1e-6f);  // looking down -z
  }
}

TEST(GltfReader, PunctualPointLightsAndTheDefaultRig) {
  json doc = quad_document(5123);
  add_node(doc, {{"mesh", 0}});
  {
    const Scene scene = durer::read_gltf_file(write_document(doc, "rig"));
    EXPECT_EQ(scene.point_lights.size(), 3u);  // no lights: key, fill and back
  }
  doc["extensionsUsed"] = {"KHR_lights_punctual"};
  doc["extensions"] = {{"KHR_lights_punctual",
                        {{"lights", json::array({{{"type", "point"}, {"color", {1, 0.5, 0.25}}, {"intensity", 8}}})}}}};
  add_node(doc, {{"translation", {0, 2, 1}}, {"extensions", {{"KHR_lights_punctual", {{"light", 0}}}}}});
  const Scene scene = durer::read_gltf_file(write_document(doc, "light"));
  ASSERT_EQ(scene.point_lights.size(), 1u);
  EXPECT_EQ(scene.point_lights[0].position, Vec3(0, 2, 1));
  EXPECT_EQ(scene.point_lights[0].intensity, Vec3(8, 4, 2));
  EXPECT_TRUE(scene.point_lights[0].falloff);
}

TEST(GltfReader, ARequiredExtensionDurerLacksIsAClearError) {
  json doc = quad_document(5123);
  add_node(doc, {{"mesh", 0}});
  doc["extensionsUsed"] = {"EXT_meshopt_compression"};
  doc["extensionsRequired"] = {"EXT_meshopt_compression"};
  try {
    durer::read_gltf_file(write_document(doc, "required"));
    FAIL() << "no error";
  } catch (const durer::SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("EXT_meshopt_compression"), std::string::npos) << e.what();
  }
}

TEST(GltfReader, AccessorPastItsBufferIsAnError) {
  json doc = quad_document(5123);
  add_node(doc, {{"mesh", 0}});
  doc["accessors"][0]["count"] = 400;
  EXPECT_THROW(durer::read_gltf_file(write_document(doc, "overrun")), std::runtime_error);
}

TEST(GltfReader, JsonSceneIncludesGltfAndSubdividesItsMeshesByTheSceneLevelKey) {
  json doc = quad_document(5123);
  add_node(doc, {{"mesh", 0}});
  const std::string gltf = write_document(doc, "include");
  const std::string scene_path = (fs::path(gltf).parent_path() / "scene.json").string();
  std::ofstream(scene_path) << R"({"include_gltf": "include.gltf", "subdivision": {"scheme": "loop", "level": 2}})";
  const Scene scene = durer::load_scene(scene_path);
  ASSERT_EQ(scene.meshes.size(), 1u);
  EXPECT_EQ(scene.meshes[0].triangle_count(), 2u * 16u);
}

// A mesh of `positions` and `indices` (u32) with TEXCOORD_0 = `uvs` when given, one node
// using material 0, and the materials `materials`.
json mesh_document(const std::vector<Vec3>& positions, const std::vector<uint32_t>& indices,
                   const std::vector<float>& uvs, const json& materials) {
  std::string buffer;
  for (const Vec3& p : positions) append(buffer, p.x), append(buffer, p.y), append(buffer, p.z);
  const size_t index_offset = buffer.size();
  for (uint32_t i : indices) append(buffer, i);
  const size_t uv_offset = buffer.size();
  for (float u : uvs) append(buffer, u);
  json doc;
  doc["asset"] = {{"version", "2.0"}};
  doc["buffers"] = json::array({{{"byteLength", buffer.size()},
                                 {"uri", "data:application/octet-stream;base64," + durer::testing::base64(buffer)}}});
  doc["bufferViews"] = json::array({{{"buffer", 0}, {"byteOffset", 0}, {"byteLength", index_offset}},
                                     {{"buffer", 0}, {"byteOffset", index_offset}, {"byteLength", uv_offset - index_offset}}});
  doc["accessors"] = json::array({{{"bufferView", 0}, {"componentType", 5126}, {"count", positions.size()}, {"type", "VEC3"}},
                                   {{"bufferView", 1}, {"componentType", 5125}, {"count", indices.size()}, {"type", "SCALAR"}}});
  json attributes = {{"POSITION", 0}};
  if (!uvs.empty()) {
    doc["bufferViews"].push_back({{"buffer", 0}, {"byteOffset", uv_offset}, {"byteLength", buffer.size() - uv_offset}});
    doc["accessors"].push_back({{"bufferView", 2}, {"componentType", 5126}, {"count", uvs.size() / 2}, {"type", "VEC2"}});
    attributes["TEXCOORD_0"] = 2;
  }
  doc["meshes"] = json::array({{{"primitives", json::array({{{"attributes", attributes}, {"indices", 1}, {"material", 0}}})}}});
  doc["materials"] = materials;
  doc["nodes"] = json::array({{{"mesh", 0}}});
  doc["scenes"] = json::array({{{"nodes", {0}}}});
  doc["scene"] = 0;
  return doc;
}

// The unit cube [-0.5, 0.5]^3, its faces wound counter-clockwise seen from outside.
json cube_document(const json& materials) {
  std::vector<Vec3> p;
  for (int i = 0; i < 8; ++i) p.push_back(Vec3(i & 1 ? 0.5f : -0.5f, i & 2 ? 0.5f : -0.5f, i & 4 ? 0.5f : -0.5f));
  const std::vector<uint32_t> faces = {0, 2, 3, 0, 3, 1,  4, 5, 7, 4, 7, 6,  0, 1, 5, 0, 5, 4,
                                       2, 6, 7, 2, 7, 3,  0, 4, 6, 0, 6, 2,  1, 3, 7, 1, 7, 5};
  return mesh_document(p, faces, {}, materials);
}

// Radiance along one ray through the scene's Whitted integrator.
durer::Rgb radiance_along(const Scene& scene, Vec3 origin, Vec3 direction) {
  const auto intersector = durer::make_embree_intersector(scene);
  durer::WhittedOptions options = durer::WhittedOptions::from(scene.settings);
  options.max_depth = 16;
  const durer::WhittedIntegrator integrator(scene, *intersector, options);
  durer::SampleContext context{durer::Pcg32::for_sample(7, 0, 0)};
  durer::Ray ray;
  ray.origin = origin;
  ray.direction = direction;
  return integrator.radiance(ray, context);
}

// KHR_materials_volume is Beer–Lambert: through a cube of side 1 with attenuationColor c at
// attenuationDistance 1 and ior 1 (no Fresnel loss), the background arrives scaled by c^1,
// and by c^2 when the distance is halved.
TEST(GltfMaterials, VolumeAttenuationIsBeerLambertThroughTheCube) {
  for (double distance : {1.0, 0.5}) {
    const json material = {{"pbrMetallicRoughness", {{"baseColorFactor", {1, 1, 1, 1}}, {"metallicFactor", 0}, {"roughnessFactor", 0}}},
                           {"extensions",
                            {{"KHR_materials_transmission", {{"transmissionFactor", 1}}},
                             {"KHR_materials_ior", {{"ior", 1.0}}},
                             {"KHR_materials_volume",
                              {{"thicknessFactor", 1}, {"attenuationColor", {0.5, 0.25, 1.0}},
                               {"attenuationDistance", distance}}}}}};
    const Scene scene = durer::read_gltf_file(write_document(cube_document(json::array({material})), "volume"));
    ASSERT_EQ(scene.materials.size(), 2u);
    EXPECT_FALSE(scene.materials[0].thin_walled);
    const durer::Rgb l = radiance_along(scene, Vec3(0.1f, 0.05f, 5), Vec3(0, 0, -1));
    const double exponent = 1.0 / distance;
    EXPECT_NEAR(l.x, 0.5 * std::pow(0.5, exponent), 1e-5) << distance;
    EXPECT_NEAR(l.y, 0.5 * std::pow(0.25, exponent), 1e-5) << distance;
    EXPECT_NEAR(l.z, 0.5, 1e-5) << distance;
  }
}

// Transmission without a volume is a thin wall: at normal incidence on glass of ior 1.5
// the ray goes on undeviated carrying (1 − F) · baseColor, F = ((1.5 − 1)/(1.5 + 1))^2 = 0.04,
// and F of the background behind the camera comes back by reflection.
TEST(GltfMaterials, TransmissionWithoutVolumeIsAThinWallTintedByTheBaseColour) {
  const json material = {{"pbrMetallicRoughness", {{"baseColorFactor", {1.0, 0.5, 0.25, 1}}, {"metallicFactor", 0}, {"roughnessFactor", 0}}},
                         {"extensions", {{"KHR_materials_transmission", {{"transmissionFactor", 1}}}}}};
  const std::vector<Vec3> quad = {{-1, -1, 0}, {1, -1, 0}, {1, 1, 0}, {-1, 1, 0}};
  const Scene scene = durer::read_gltf_file(
      write_document(mesh_document(quad, {0, 1, 2, 0, 2, 3}, {}, json::array({material})), "thin"));
  EXPECT_TRUE(scene.materials[0].thin_walled);
  const durer::Rgb l = radiance_along(scene, Vec3(0.2f, 0.1f, 3), Vec3(0, 0, -1));
  const float bg = 0.5f, f = 0.04f;
  EXPECT_NEAR(l.x, f * bg + (1 - f) * 1.0f * bg, 1e-5);
  EXPECT_NEAR(l.y, f * bg + (1 - f) * 0.5f * bg, 1e-5);
  EXPECT_NEAR(l.z, f * bg + (1 - f) * 0.25f * bg, 1e-5);
}

// alphaMode MASK below the cutoff is a hole for camera and shadow rays alike: the opaque
// quad behind it renders as if the masked quad were not there.
// What a grey glTF surface facing +z (base colour 0.8, metallic 0, roughness 1: lit_floor's,
// and the masked test's back quad) reflects towards unit `wo` of light arriving along unit
// `wi`, per unit irradiance at normal incidence: glTF's BSDF times cos theta_i (physical
// units: its diffuse term has the 1/pi).
double floor_reflects(const Vec3& wo, const Vec3& wi) {
  const durer::GltfBSDF bsdf(durer::Frame::from_normal(Vec3(0, 0, 1)), durer::Rgb(0.8f), 0.0f, 1.0f, 1.5f);
  return bsdf.eval(wo, wi).x;
}

TEST(GltfMaterials, AMaskedSurfaceLetsCameraAndShadowRaysThrough) {
  const std::vector<Vec3> two_quads = {{-1, -1, 0}, {1, -1, 0}, {1, 1, 0}, {-1, 1, 0},
                                       {-3, -3, -1}, {3, -3, -1}, {3, 3, -1}, {-3, 3, -1}};
  auto scene_with = [&](const char* mode, double alpha) {
    const json masked = {{"alphaMode", mode}, {"alphaCutoff", 0.5},
                         {"pbrMetallicRoughness", {{"baseColorFactor", {1, 0, 0, alpha}}, {"metallicFactor", 0}}}};
    const json plain = {{"pbrMetallicRoughness", {{"baseColorFactor", {0.8, 0.8, 0.8, 1}}, {"metallicFactor", 0}}}};
    json doc = mesh_document(two_quads, {0, 1, 2, 0, 2, 3, 4, 5, 6, 4, 6, 7}, {}, json::array({masked, plain}));
    // The back quad in a primitive of its own with the plain material.
    doc["accessors"].push_back({{"bufferView", 1}, {"byteOffset", 24}, {"componentType", 5125}, {"count", 6}, {"type", "SCALAR"}});
    doc["accessors"][1]["count"] = 6;
    doc["meshes"][0]["primitives"].push_back({{"attributes", {{"POSITION", 0}}}, {"indices", 2}, {"material", 1}});
    doc["extensionsUsed"] = {"KHR_lights_punctual"};
    doc["extensions"] = {{"KHR_lights_punctual", {{"lights", json::array({{{"type", "point"}, {"intensity", 4}}})}}}};
    doc["nodes"].push_back({{"translation", {0, 0, 2}}, {"extensions", {{"KHR_lights_punctual", {{"light", 0}}}}}});
    doc["scenes"][0]["nodes"].push_back(1);
    return durer::read_gltf_file(write_document(doc, std::string("mask_") + mode));
  };
  const Scene open = scene_with("MASK", 0.2), solid = scene_with("MASK", 0.9);
  const Vec3 eye(0.3f, 0.2f, 4);
  const durer::Rgb through = radiance_along(open, eye, Vec3(0, 0, -1));
  const durer::Rgb red = radiance_along(solid, eye, Vec3(0, 0, -1));
  EXPECT_GT(red.x, 0.1f);
  // The red quad: red diffuse, and only the white specular of its dielectric base (F0 = 0.04)
  // in green.
  EXPECT_LT(red.y, 0.02f * red.x);
  // Through the hole: the grey quad at z = -1 lit by the light at z = 2, E = I cos / r^2.
  const Vec3 p(0.3f, 0.2f, -1), light(0, 0, 2);
  const float r2 = length_squared(light - p), cosine = 3.0f / std::sqrt(r2);
  (void)cosine;  // in the BSDF's eval
  EXPECT_NEAR(through.y, floor_reflects(Vec3(0, 0, 1), normalize(light - p)) * 4.0f / r2, 1e-4);
  EXPECT_NEAR(through.x, through.y, 1e-6);
}

// A grey diffuse floor quad lit by one KHR_lights_punctual light on a node at `translation`
// turned by `rotation` (glTF lights shine down their node's -z).
Scene lit_floor(const json& light, const json& translation, const json& rotation) {
  const json grey = {{"pbrMetallicRoughness", {{"baseColorFactor", {0.8, 0.8, 0.8, 1}}, {"metallicFactor", 0}}}};
  const std::vector<Vec3> quad = {{-10, -10, 0}, {10, -10, 0}, {10, 10, 0}, {-10, 10, 0}};
  json doc = mesh_document(quad, {0, 1, 2, 0, 2, 3}, {}, json::array({grey}));
  doc["extensionsUsed"] = {"KHR_lights_punctual"};
  doc["extensions"] = {{"KHR_lights_punctual", {{"lights", json::array({light})}}}};
  doc["nodes"].push_back({{"translation", translation}, {"rotation", rotation},
                          {"extensions", {{"KHR_lights_punctual", {{"light", 0}}}}}});
  doc["scenes"][0]["nodes"].push_back(1);
  return durer::read_gltf_file(write_document(doc, "punctual"));
}

// Spot lights follow KHR_lights_punctual's profile: full inside the inner cone, the squared
// linear ramp in cos between the cones, nothing outside; E = I cos / r^2 as for points
// (candela: the intensity is in W/sr).
TEST(GltfLights, SpotLightConeFollowsTheExtensionsProfile) {
  const double inner = 0.2, outer = 0.4, intensity = 10;
  const Scene scene = lit_floor({{"type", "spot"}, {"intensity", intensity},
                                 {"spot", {{"innerConeAngle", inner}, {"outerConeAngle", outer}}}},
                                {0, 0, 2}, {0, 0, 0, 1});
  ASSERT_EQ(scene.point_lights.size(), 1u);
  for (double angle : {0.1, 0.3, 0.5}) {
    const float x = float(2 * std::tan(angle));
    const durer::Rgb l = radiance_along(scene, Vec3(x, 0, 1), Vec3(0, 0, -1));
    const double r2 = 4 + double(x) * x, cosine = 2 / std::sqrt(r2);
    double profile = std::clamp((std::cos(angle) - std::cos(outer)) / (std::cos(inner) - std::cos(outer)), 0.0, 1.0);
    profile *= profile;
    (void)cosine;  // in the BSDF's eval
    const Vec3 to_light = normalize(Vec3(-x, 0, 2));
    EXPECT_NEAR(l.x, floor_reflects(Vec3(0, 0, 1), to_light) * intensity / r2 * profile, 1e-4) << angle;
  }
}

// A directional light gives E = I cos(theta) everywhere, however far the point (lux).
TEST(GltfLights, DirectionalLightHasNoFallOff) {
  // The node turned 45 degrees about +x: its -z, the light's direction, becomes
  // (0, sin 45, -cos 45), so cos(theta) on the floor is sqrt(1/2).
  const double h = std::sin(M_PI / 8), c = std::cos(M_PI / 8);
  const Scene scene = lit_floor({{"type", "directional"}, {"intensity", 3}}, {0, 0, 50}, {h, 0, 0, c});
  ASSERT_EQ(scene.point_lights.size(), 1u);
  EXPECT_TRUE(scene.point_lights[0].directional);
  for (float x : {0.0f, 7.0f}) {
    const durer::Rgb l = radiance_along(scene, Vec3(x, -2, 1), Vec3(0, 0, -1));
    EXPECT_NEAR(l.x, floor_reflects(Vec3(0, 0, 1), Vec3(0, -std::sqrt(0.5f), std::sqrt(0.5f))) * 3, 1e-4) << x;
  }
}

// Emissive materials become area lights over their triangles, in world space, with
// KHR_materials_emissive_strength scaling the radiance; camera rays see the emitter too.
TEST(GltfLights, EmissiveTrianglesAreSampledAsOneAreaLight) {
  const json glow = {{"emissiveFactor", {1, 0.5, 0.25}},
                     {"extensions", {{"KHR_materials_emissive_strength", {{"emissiveStrength", 4}}}}},
                     {"pbrMetallicRoughness", {{"baseColorFactor", {0, 0, 0, 1}}, {"metallicFactor", 0}}}};
  // Facing down (wound clockwise seen from above), 2 x 2, moved to z = 3 by its node.
  const std::vector<Vec3> quad = {{-1, -1, 0}, {-1, 1, 0}, {1, 1, 0}, {1, -1, 0}};
  json doc = mesh_document(quad, {0, 1, 2, 0, 2, 3}, {}, json::array({glow}));
  doc["nodes"][0]["translation"] = {0, 0, 3};
  doc["extensionsUsed"] = {"KHR_materials_emissive_strength"};
  const Scene scene = durer::read_gltf_file(write_document(doc, "emissive"));
  ASSERT_EQ(scene.area_lights.size(), 1u);
  const durer::AreaLight& light = scene.area_lights[0];
  EXPECT_EQ(light.shape, durer::AreaLight::Shape::Triangles);
  EXPECT_EQ(light.radiance, Vec3(4, 2, 1));
  EXPECT_FLOAT_EQ(light.area(), 4.0f);
  durer::LightSample sample;
  ASSERT_TRUE(durer::sample_area_light(light, Vec3(0, 0, 0), 0.3f, 0.6f, sample));
  EXPECT_NEAR(sample.point.z, 3.0f, 1e-6);
  EXPECT_FALSE(durer::sample_area_light(light, Vec3(0, 0, 5), 0.3f, 0.6f, sample));  // its back
  // Looking up at it from below: its radiance, plus the default rig's light in its black
  // base's dielectric specular (F0 = 0.04), under 0.1% of it.
  const durer::Rgb seen = radiance_along(scene, Vec3(0.2f, 0.1f, 0), Vec3(0, 0, 1));
  EXPECT_NEAR(seen.x, 4.0f, 0.01f);
  EXPECT_NEAR(seen.z, 1.0f, 0.01f);
  EXPECT_GE(seen.z, 1.0f);
}

// Every Khronos sample model in tests/data/gltf loads and renders at 64x64 with finite samples only.
TEST(GltfReader, EverySampleModelRendersWithoutNonFiniteSamples) {
  int models = 0;
  for (const auto& dir : fs::directory_iterator(fs::path(durer::testing::test_data_dir()) / "gltf")) {
    if (!dir.is_directory()) continue;
    for (const auto& file : fs::directory_iterator(dir.path())) {
      const std::string ext = file.path().extension().string();
      if (ext != ".glb" && ext != ".gltf") continue;
      SCOPED_TRACE(file.path().string());
      Scene scene;
      ASSERT_NO_THROW(scene = durer::load_scene(file.path().string()));
      EXPECT_GT(scene.primitive_count(), 0u);
      scene.settings.width = scene.settings.height = 64;
      durer::TracingThreads threads(0);
      const auto intersector = durer::make_embree_intersector(scene);
      durer::WhittedIntegrator integrator(scene, *intersector, durer::WhittedOptions::from(scene.settings));
      durer::RenderStats stats;
      const durer::Film film = durer::render_image(scene, *intersector, integrator, scene.settings, stats);
      EXPECT_EQ(stats.rays.nonfinite_samples, 0u);
      int not_background = 0;
      for (const durer::Rgb& p : film.pixels()) {
        ASSERT_TRUE(durer::is_finite(p));
        not_background += p != scene.background;
      }
      EXPECT_GT(not_background, 64 * 64 / 10) << "the model hardly shows";
      ++models;
    }
  }
  // Every folder of tests/data/gltf holds one model.
  int folders = 0;
  for (const auto& dir : fs::directory_iterator(fs::path(DURER_TEST_DATA_DIR) / "gltf")) folders += dir.is_directory();
  EXPECT_EQ(models, folders);
}

}  // namespace
