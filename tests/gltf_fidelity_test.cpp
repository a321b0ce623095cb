// glTF as artists make it (io/gltf_reader.cpp, io/mikktspace.cpp, io/draco_mesh.cpp): normal
// maps against the tilted plane they encode, MikkTSpace against the tangents a tool baked,
// KHR_texture_transform and texture-coordinate sets against the texel they must reach,
// COLOR_0, back-face culling, emissive textures as lights against Lambert's polygon formula,
// Draco against the mesh it compresses, and the messages about extensions durer lacks.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <draco/compression/encode.h>
#include <draco/mesh/mesh.h>
#include <nlohmann/json.hpp>

#include "io/gltf_reader.h"
#include "io/mikktspace.h"
#include "io/scene_error.h"
#include "renderer/embree/embree_intersector.h"
#include "renderer/naive/naive_intersector.h"
#include "renderer/sample_loop.h"
#include "renderer/threading.h"
#include "shading/light_sampling.h"
#include "shading/path_integrator.h"
#include "shading/whitted_integrator.h"
#include "tests/base64.h"
#include "tests/test_support.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

using durer::Rgb;
using durer::Scene;
using durer::Vec3;

// A glTF written piece by piece: one buffer (a data URI), accessors appended to it, and the
// rest of the document as JSON the test fills in.
struct GltfBuilder {
  std::string buffer;
  json doc = {{"asset", {{"version", "2.0"}}}, {"accessors", json::array()}, {"bufferViews", json::array()}};

  int add(const void* data, size_t bytes, int component_type, const char* type, size_t count, bool normalized = false) {
    while (buffer.size() % 4) buffer.push_back('\0');
    const size_t offset = buffer.size();
    buffer.append(static_cast<const char*>(data), bytes);
    doc["bufferViews"].push_back({{"buffer", 0}, {"byteOffset", offset}, {"byteLength", bytes}});
    json accessor = {{"bufferView", doc["bufferViews"].size() - 1},
                     {"componentType", component_type},
                     {"type", type},
                     {"count", count}};
    if (normalized) accessor["normalized"] = true;
    doc["accessors"].push_back(accessor);
    return int(doc["accessors"].size() - 1);
  }
  int floats(const std::vector<float>& v, const char* type, int components) {
    return add(v.data(), v.size() * 4, 5126, type, v.size() / size_t(components));
  }
  int indices(const std::vector<uint32_t>& v) { return add(v.data(), v.size() * 4, 5125, "SCALAR", v.size()); }
  std::string write(const fs::path& path) {
    doc["buffers"] = {{{"byteLength", buffer.size()}, {"uri", "data:application/octet-stream;base64," + durer::testing::base64(buffer)}}};
    std::ofstream(path) << doc.dump();
    return path.string();
  }
};

// A binary PPM of w × h texels, rows from the top.
void write_ppm(const fs::path& path, int w, int h, const std::vector<unsigned char>& rgb) {
  std::ofstream out(path, std::ios::binary);
  out << "P6\n" << w << " " << h << "\n255\n";
  out.write(reinterpret_cast<const char*>(rgb.data()), std::streamsize(rgb.size()));
}

// The unit square in the z = 0 plane facing +z, with texture coordinates whose t runs down the
// image along −y (s along +x: the image upright as seen from +z); `mirror_s` flips s.
struct Quad {
  std::vector<float> positions = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0};
  std::vector<float> normals = {0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1};
  std::vector<float> uvs = {0, 1, 1, 1, 1, 0, 0, 0};
  std::vector<uint32_t> indices = {0, 1, 2, 0, 2, 3};
};

durer::Hit hit_at(const Scene& scene, const Vec3& from, const Vec3& to) {
  const auto intersector = durer::make_embree_intersector(scene);
  durer::Ray ray;
  ray.origin = from;
  ray.direction = normalize(to - from);
  durer::Hit hit;
  EXPECT_TRUE(intersector->intersect(ray, hit));
  return hit;
}

// A quad with a constant normal map (every texel `texel`), optionally with the file's TANGENT
// and mirrored s coordinates.
std::string normal_mapped_quad(const fs::path& dir, const unsigned char texel[3], bool with_tangents, bool mirror_s,
                               float scale = 1.0f) {
  std::vector<unsigned char> rgb;
  for (int i = 0; i < 4; ++i) rgb.insert(rgb.end(), texel, texel + 3);
  write_ppm(dir / "normal.ppm", 2, 2, rgb);
  Quad q;
  if (mirror_s)
    for (size_t v = 0; v < 4; ++v) q.uvs[2 * v] = 1 - q.uvs[2 * v];
  GltfBuilder b;
  json attributes = {{"POSITION", b.floats(q.positions, "VEC3", 3)},
                     {"NORMAL", b.floats(q.normals, "VEC3", 3)},
                     {"TEXCOORD_0", b.floats(q.uvs, "VEC2", 2)}};
  if (with_tangents) {
    const float sx = mirror_s ? -1.0f : 1.0f;
    // ∂p/∂s is ±x; the bitangent cross(n, t) · w must point up the image, +y.
    std::vector<float> tangents;
    for (int v = 0; v < 4; ++v) tangents.insert(tangents.end(), {sx, 0, 0, mirror_s ? -1.0f : 1.0f});
    attributes["TANGENT"] = b.floats(tangents, "VEC4", 4);
  }
  b.doc["meshes"] = {{{"primitives", {{{"attributes", attributes}, {"indices", b.indices(q.indices)}, {"material", 0}}}}}};
  b.doc["materials"] = {{{"normalTexture", {{"index", 0}, {"scale", scale}}}, {"doubleSided", true}}};
  b.doc["textures"] = {{{"source", 0}, {"sampler", 0}}};
  b.doc["samplers"] = {{{"magFilter", 9728}}};
  b.doc["images"] = {{{"uri", "normal.ppm"}}};
  b.doc["nodes"] = {{{"mesh", 0}}};
  b.doc["scenes"] = {{{"nodes", {0}}}};
  return b.write(dir / "quad.gltf");
}

Vec3 decoded(const unsigned char texel[3], float scale = 1.0f) {
  const Vec3 n((2 * texel[0] / 255.0f - 1) * scale, (2 * texel[1] / 255.0f - 1) * scale, 2 * texel[2] / 255.0f - 1);
  return normalize(n);
}

TEST(GltfNormalMap, AConstantMapTiltsTheShadingNormalAsItEncodesWithGeneratedOrFileTangents) {
  const fs::path dir = durer::testing::temporary_folder("normal-map");
  const unsigned char texel[3] = {166, 102, 230};  // about (0.30, −0.20, 0.80), unnormalised
  const Vec3 expected = decoded(texel);
  for (const bool with_tangents : {false, true}) {
    SCOPED_TRACE(with_tangents ? "file tangents" : "MikkTSpace tangents");
    Scene scene = durer::read_gltf_file(normal_mapped_quad(dir, texel, with_tangents, false));
    ASSERT_FALSE(scene.meshes.at(0).tangents.empty());
    const durer::Hit hit = hit_at(scene, {0.4f, 0.6f, 2}, {0.4f, 0.6f, 0});
    EXPECT_NEAR(hit.shading_normal.x, expected.x, 1e-5);
    EXPECT_NEAR(hit.shading_normal.y, expected.y, 1e-5);
    EXPECT_NEAR(hit.shading_normal.z, expected.z, 1e-5);
    EXPECT_NEAR(hit.geometric_normal.z, 1.0f, 1e-6);  // the surface itself stays flat
  }
}

TEST(GltfNormalMap, MirroredCoordinatesMirrorTheTangentFrameAndScaleScalesXY) {
  const fs::path dir = durer::testing::temporary_folder("normal-map-mirror");
  const unsigned char texel[3] = {166, 102, 230};
  for (const bool with_tangents : {false, true}) {
    SCOPED_TRACE(with_tangents ? "file tangents" : "MikkTSpace tangents");
    Scene scene = durer::read_gltf_file(normal_mapped_quad(dir, texel, with_tangents, true, 0.5f));
    const Vec3 e = decoded(texel, 0.5f);
    // s runs along −x now: the map's +X is world −x, and its +Y still world +y.
    const durer::Hit hit = hit_at(scene, {0.4f, 0.6f, 2}, {0.4f, 0.6f, 0});
    EXPECT_NEAR(hit.shading_normal.x, -e.x, 1e-5);
    EXPECT_NEAR(hit.shading_normal.y, e.y, 1e-5);
    EXPECT_NEAR(hit.shading_normal.z, e.z, 1e-5);
  }
}

TEST(GltfNormalMap, ANormalMappedPlaneShadesLikeThePlaneTiltedToItsNormal) {
  // A diffuse plane under a directional light along −z: radiance (ρ/π) E cos θ with θ the angle
  // between the light and the shading normal, whether the normal comes from a map or from the
  // plane itself being tilted.
  const fs::path dir = durer::testing::temporary_folder("normal-map-shading");
  const unsigned char texel[3] = {166, 128, 230};
  const Vec3 n = decoded(texel);
  Scene mapped = durer::read_gltf_file(normal_mapped_quad(dir, texel, false, false));
  Scene tilted = durer::read_gltf_file(normal_mapped_quad(dir, texel, false, false));
  // The tilted plane: the same quad with its vertex normals set to n and no map.
  tilted.materials[0].normal_texture = nullptr;
  for (Vec3& v : tilted.meshes[0].normals) v = n;
  for (Scene* s : {&mapped, &tilted}) {
    s->point_lights.clear();
    durer::PointLight sun;
    sun.directional = true;
    sun.direction = {0, 0, -1};
    sun.intensity = Rgb(3.0f);
    s->point_lights.push_back(sun);
    s->camera.from = {0.5f, 0.5f, 3};
    s->camera.at = {0.5f, 0.5f, 0};
    s->camera.up = {0, 1, 0};
    s->camera.fov_degrees = 10;
    s->settings.width = s->settings.height = 8;
    s->background = Rgb(0.0f);  // no light but the sun
  }
  Scene flat = durer::read_gltf_file(normal_mapped_quad(dir, texel, false, false));
  flat.materials[0].normal_texture = nullptr;
  flat.point_lights = mapped.point_lights;
  flat.camera = mapped.camera;
  flat.settings = mapped.settings;
  // Lambert, so that the closed form is ρ E cos θ / π.
  flat.background = Rgb(0.0f);
  for (Scene* s : {&mapped, &tilted, &flat}) s->materials[0].model = durer::MaterialModel::Diffuse;
  const durer::Film a = durer::testing::render_with_embree(mapped, 1);
  const durer::Film b = durer::testing::render_with_embree(tilted, 1);
  const durer::Film c = durer::testing::render_with_embree(flat, 1);
  const float expected = 3.0f * n.z / float(M_PI);  // white, E = 3, cos θ = n.z
  EXPECT_NEAR(a.at(4, 4).x, expected, 1e-4 * expected);
  EXPECT_NEAR(b.at(4, 4).x, expected, 1e-4 * expected);
  EXPECT_NEAR(c.at(4, 4).x, 3.0f / float(M_PI), 1e-4);
}

TEST(GltfNormalMap, TheShadingNormalNeverReflectsTheViewerThroughTheSurface) {
  // A map tilted 80° and a grazing view: the mirror direction about the raw mapped normal
  // would go below the plane; the normal is bent until it clears it (Cycles' rule).
  const fs::path dir = durer::testing::temporary_folder("normal-map-leak");
  const unsigned char texel[3] = {253, 128, 150};
  Scene scene = durer::read_gltf_file(normal_mapped_quad(dir, texel, false, false));
  const Vec3 from{-2.0f, 0.5f, 0.3f}, to{0.5f, 0.5f, 0};
  const durer::Hit hit = hit_at(scene, from, to);
  const Vec3 wo = normalize(from - to);
  const Vec3 reflected = hit.shading_normal * (2 * dot(wo, hit.shading_normal)) - wo;
  EXPECT_GT(reflected.z, 0.0f);
  const Vec3 raw = decoded(texel);
  EXPECT_LT((raw * (2 * dot(wo, raw)) - wo).z, 0.0f) << "the case must need the correction";
}

TEST(GltfNormalMap, MikkTSpaceReproducesTheTangentsBakedIntoNormalTangentMirrorTest) {
  // The Khronos model carries the tangents of the tool that baked its normal map (MikkTSpace).
  const std::string path = std::string(DURER_SOURCE_DIR) + "/tests/data/gltf/NormalTangentMirrorTest/NormalTangentMirrorTest.glb";
  ASSERT_TRUE(fs::exists(path)) << path;
  Scene scene = durer::read_gltf_file(path);
  size_t corners = 0, close = 0, signs = 0;
  for (durer::TriangleMesh& mesh : scene.meshes) {
    ASSERT_FALSE(mesh.tangents.empty());
    std::vector<float> baked;  // per corner
    for (uint32_t v : mesh.indices) baked.insert(baked.end(), &mesh.tangents[4 * v], &mesh.tangents[4 * v] + 4);
    mesh.tangents.clear();
    durer::generate_mikktspace_tangents(mesh, 0);
    for (size_t c = 0; c < mesh.indices.size(); ++c) {
      const float* t = &mesh.tangents[4 * mesh.indices[c]];
      const Vec3 a(t[0], t[1], t[2]), b(baked[4 * c], baked[4 * c + 1], baked[4 * c + 2]);
      ++corners;
      close += dot(a, normalize(b)) > std::cos(2.0f * float(M_PI) / 180);
      signs += (t[3] < 0) == (baked[4 * c + 3] < 0);
    }
  }
  ASSERT_GT(corners, 1000u);
  EXPECT_EQ(signs, corners) << "every bitangent sign as baked";
  EXPECT_GE(double(close) / double(corners), 0.99) << close << " of " << corners << " corners within 2 degrees";
}

// A quad whose base colour is a 2 × 2 texture (red, green / blue, grey), through `info`.
Scene textured_quad(const fs::path& dir, const json& info, bool second_set) {
  write_ppm(dir / "texels.ppm", 2, 2, {255, 0, 0, 0, 255, 0, 0, 0, 255, 128, 128, 128});
  Quad q;
  GltfBuilder b;
  json attributes = {{"POSITION", b.floats(q.positions, "VEC3", 3)}, {"TEXCOORD_0", b.floats(q.uvs, "VEC2", 2)}};
  if (second_set) {
    // A second set: s and t swapped.
    std::vector<float> uv1;
    for (size_t v = 0; v < 4; ++v) uv1.insert(uv1.end(), {q.uvs[2 * v + 1], q.uvs[2 * v]});
    attributes["TEXCOORD_1"] = b.floats(uv1, "VEC2", 2);
  }
  b.doc["meshes"] = {{{"primitives", {{{"attributes", attributes}, {"indices", b.indices(q.indices)}, {"material", 0}}}}}};
  b.doc["materials"] = {{{"pbrMetallicRoughness", {{"baseColorTexture", info}}}}};
  b.doc["textures"] = {{{"source", 0}, {"sampler", 0}}};
  b.doc["samplers"] = {{{"magFilter", 9728}, {"minFilter", 9728}}};
  b.doc["images"] = {{{"uri", "texels.ppm"}}};
  b.doc["nodes"] = {{{"mesh", 0}}};
  b.doc["scenes"] = {{{"nodes", {0}}}};
  b.doc["extensionsUsed"] = {"KHR_texture_transform"};
  return durer::read_gltf_file(b.write(dir / "textured.gltf"));
}

Rgb base_colour_at(const Scene& scene, float s, float t, float s1 = 0, float t1 = 0) {
  durer::SurfaceAttributes a = durer::SurfaceAttributes::at(s, t);
  a.s[1] = s1;
  a.t[1] = t1;
  return scene.materials[0].at(a).pbr.base_color;
}

const Rgb kRed(1, 0, 0), kGreen(0, 1, 0), kBlue(0, 0, 1);

TEST(GltfTextureTransform, OffsetRotationScaleAndTexCoordMoveTheLookupAsTheExtensionDefines) {
  const fs::path dir = durer::testing::temporary_folder("texture-transform");
  using Ext = json;
  // No transform: texel (0.25, 0.25) is the top-left red.
  EXPECT_EQ(base_colour_at(textured_quad(dir, {{"index", 0}}, false), 0.25f, 0.25f), kRed);
  // Offset (0.5, 0): (0.25, 0.25) reads (0.75, 0.25), green.
  const Scene offset = textured_quad(
      dir, {{"index", 0}, {"extensions", {{"KHR_texture_transform", Ext{{"offset", {0.5, 0.0}}}}}}}, false);
  EXPECT_EQ(base_colour_at(offset, 0.25f, 0.25f), kGreen);
  // Rotation π/2: (s, t) → (t, −s); (0.25, 0.75) reads (0.75, −0.25) ≡ (0.75, 0.75), grey.
  const Scene rotated = textured_quad(
      dir, {{"index", 0}, {"extensions", {{"KHR_texture_transform", Ext{{"rotation", M_PI / 2}}}}}}, false);
  EXPECT_NEAR(base_colour_at(rotated, 0.25f, 0.75f).x, std::pow((128 / 255.0 + 0.055) / 1.055, 2.4), 1e-4);
  // (0.25, 0.45) → (0.45, −0.25) ≡ (0.45, 0.75), blue; half a texel's margin on each side.
  EXPECT_EQ(base_colour_at(rotated, 0.25f, 0.45f), kBlue);
  // Scale (2, 2): (0.3, 0.1) reads (0.6, 0.2), green; (0.2, 0.2) reads (0.4, 0.4), red.
  const Scene scaled = textured_quad(
      dir, {{"index", 0}, {"extensions", {{"KHR_texture_transform", Ext{{"scale", {2.0, 2.0}}}}}}}, false);
  EXPECT_EQ(base_colour_at(scaled, 0.3f, 0.1f), kGreen);
  EXPECT_EQ(base_colour_at(scaled, 0.2f, 0.2f), kRed);
  // The extension's texCoord overrides the textureInfo's: set 1 at (0.75, 0.25) is blue.
  const Scene set1 = textured_quad(
      dir, {{"index", 0}, {"texCoord", 0}, {"extensions", {{"KHR_texture_transform", Ext{{"texCoord", 1}}}}}}, true);
  EXPECT_EQ(base_colour_at(set1, 0.1f, 0.1f, 0.25f, 0.75f), kBlue);
}

TEST(GltfTextureTransform, TexCoordOneIsReadFromTheMeshAndInterpolatedAtHits) {
  const fs::path dir = durer::testing::temporary_folder("texcoord-1");
  const Scene scene = textured_quad(dir, {{"index", 0}, {"texCoord", 1}}, true);
  ASSERT_EQ(scene.meshes.at(0).extra_uv_sets.size(), 1u);
  // At world (0.25, 0.75): set 0 is (0.25, 0.25), set 1 the swap (0.25, 0.25) too; at world
  // (0.75, 0.75), set 0 (0.75, 0.25) green, set 1 (0.25, 0.75) blue.
  const durer::Hit hit = hit_at(scene, {0.75f, 0.75f, 1}, {0.75f, 0.75f, 0});
  EXPECT_NEAR(hit.attributes.s[1], 0.25f, 1e-5);
  EXPECT_NEAR(hit.attributes.t[1], 0.75f, 1e-5);
  EXPECT_EQ(scene.materials[0].at(hit.attributes).pbr.base_color, kBlue);
}

TEST(GltfTextureTransform, AMalformedTransformNamesItsKey) {
  const fs::path dir = durer::testing::temporary_folder("texture-transform-bad");
  try {
    textured_quad(dir, {{"index", 0}, {"extensions", {{"KHR_texture_transform", json{{"offset", {1.0}}}}}}}, false);
    FAIL() << "accepted";
  } catch (const durer::SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("baseColorTexture KHR_texture_transform offset"), std::string::npos) << e.what();
  }
}

TEST(GltfVertexColour, Color0MultipliesTheBaseColourAndAlphaInFloatAndNormalisedForms) {
  const fs::path dir = durer::testing::temporary_folder("vertex-colour");
  for (const bool normalised : {false, true}) {
    SCOPED_TRACE(normalised ? "normalised unsigned bytes, VEC4" : "floats, VEC3");
    Quad q;
    GltfBuilder b;
    json attributes = {{"POSITION", b.floats(q.positions, "VEC3", 3)}};
    if (normalised) {
      // Vertex 0 and 3 (x = 0) half red, opaque; vertices 1, 2 (x = 1) blue at alpha 0.2.
      std::vector<uint8_t> c = {128, 0, 0, 255, 0, 0, 255, 51, 0, 0, 255, 51, 128, 0, 0, 255};
      attributes["COLOR_0"] = b.add(c.data(), c.size(), 5121, "VEC4", 4, true);
    } else {
      std::vector<float> c = {0.5f, 0, 0, 0, 0, 1, 0, 0, 1, 0.5f, 0, 0};
      attributes["COLOR_0"] = b.floats(c, "VEC3", 3);
    }
    b.doc["meshes"] = {{{"primitives", {{{"attributes", attributes}, {"indices", b.indices(q.indices)}, {"material", 0}}}}}};
    b.doc["materials"] = {{{"pbrMetallicRoughness", {{"baseColorFactor", {0.5, 1.0, 1.0, 1.0}}}}, {"alphaMode", "BLEND"}}};
    b.doc["nodes"] = {{{"mesh", 0}}};
    b.doc["scenes"] = {{{"nodes", {0}}}};
    const Scene scene = durer::read_gltf_file(b.write(dir / "colours.gltf"));
    ASSERT_TRUE(scene.materials[0].uses_vertex_color);
    const durer::Hit hit = hit_at(scene, {0.25f, 0.5f, 1}, {0.25f, 0.5f, 0});
    // A quarter of the way from x = 0 to x = 1: 0.75 (half red) + 0.25 blue.
    const float red = normalised ? 128 / 255.0f : 0.5f;
    const Rgb colour = scene.materials[0].at(hit.attributes).pbr.base_color;
    EXPECT_NEAR(colour.x, 0.5f * 0.75f * red, 1e-5);
    EXPECT_NEAR(colour.y, 0.0f, 1e-6);
    EXPECT_NEAR(colour.z, 0.25f, 1e-5);
    const float alpha = normalised ? 0.75f + 0.25f * 0.2f : 1.0f;
    EXPECT_NEAR(scene.materials[0].coverage(hit.attributes), alpha, 1e-5);
  }
}

// Two emissive quads at z = 0 (green, facing the camera at +z) and z = 1 (red): the red one is
// single-sided and faces away, or double-sided.
Scene culling_scene(const fs::path& dir, bool double_sided) {
  GltfBuilder b;
  const std::vector<float> back = {-1, -1, 0, 1, -1, 0, 1, 1, 0, -1, 1, 0};
  const std::vector<float> front = {-1, -1, 1, -1, 1, 1, 1, 1, 1, 1, -1, 1};  // wound to face −z
  const std::vector<uint32_t> idx = {0, 1, 2, 0, 2, 3};
  b.doc["meshes"] = {
      {{"primitives", {{{"attributes", {{"POSITION", b.floats(back, "VEC3", 3)}}}, {"indices", b.indices(idx)}, {"material", 0}}}}},
      {{"primitives", {{{"attributes", {{"POSITION", b.floats(front, "VEC3", 3)}}}, {"indices", b.indices(idx)}, {"material", 1}}}}}};
  b.doc["materials"] = {
      {{"emissiveFactor", {0.0, 1.0, 0.0}}, {"pbrMetallicRoughness", {{"baseColorFactor", {0.0, 0.0, 0.0, 1.0}}}}},
      {{"emissiveFactor", {1.0, 0.0, 0.0}}, {"doubleSided", double_sided},
       {"pbrMetallicRoughness", {{"baseColorFactor", {0.0, 0.0, 0.0, 1.0}}}}}};
  b.doc["nodes"] = {{{"mesh", 0}}, {{"mesh", 1}}};
  b.doc["scenes"] = {{{"nodes", {0, 1}}}};
  Scene scene = durer::read_gltf_file(b.write(dir / "culling.gltf"));
  scene.camera.from = {0, 0, 4};
  scene.camera.at = {0, 0, 0};
  scene.camera.up = {0, 1, 0};
  scene.camera.fov_degrees = 10;
  scene.settings.width = scene.settings.height = 4;
  scene.point_lights.clear();
  return scene;
}

// The three triangle tests that cull: Embree's backend with durer's watertight triangles and
// with its own, and the naive backend.
std::vector<std::pair<std::string, std::unique_ptr<durer::Intersector>>> every_backend(const Scene& scene) {
  std::vector<std::pair<std::string, std::unique_ptr<durer::Intersector>>> backends;
  durer::EmbreeOptions watertight;
  watertight.triangles = durer::EmbreeOptions::Triangles::Watertight;
  backends.emplace_back("embree", durer::make_embree_intersector(scene, watertight));
  durer::EmbreeOptions native;
  native.triangles = durer::EmbreeOptions::Triangles::Embree;
  backends.emplace_back("embree (native triangles)", durer::make_embree_intersector(scene, native));
  backends.emplace_back("naive", durer::make_naive_intersector(scene));
  return backends;
}

TEST(GltfCulling, ASingleSidedFaceSeenFromBehindIsCulledForEveryIntegrator) {
  const fs::path dir = durer::testing::temporary_folder("culling");
  for (const bool double_sided : {false, true}) {
    SCOPED_TRACE(double_sided ? "double-sided" : "single-sided");
    const Scene scene = culling_scene(dir, double_sided);
    EXPECT_EQ(scene.materials[1].cull_back_faces, !double_sided);
    durer::TracingThreads threads(1);
    for (const auto& [name, intersector] : every_backend(scene)) {
      SCOPED_TRACE(name);
      durer::WhittedIntegrator whitted(scene, *intersector, durer::WhittedOptions::from(scene.settings));
      durer::PathIntegrator path(scene, *intersector, durer::PathOptions::from(scene.settings));
      for (const durer::Integrator* integrator : {static_cast<const durer::Integrator*>(&whitted),
                                                  static_cast<const durer::Integrator*>(&path)}) {
        durer::RenderStats stats;
        const durer::Film film = durer::render_image(scene, *intersector, *integrator, scene.settings, stats);
        // Culled: the green quad behind shows. Double-sided: the red quad's back, which emits
        // too (glTF: a double-sided emitter emits from both sides).
        // (A black glTF base still has its 4% specular layer, which reflects a little.)
        const Rgb p = film.at(2, 2), expected = double_sided ? Rgb(1, 0, 0) : Rgb(0, 1, 0);
        for (int k = 0; k < 3; ++k) EXPECT_NEAR(p[k], expected[k], 1e-3) << k;
      }
    }
  }
}

// Passes every query on to `backend`, counting the queries and the any-hit rays found blocked.
class CountingIntersector final : public durer::Intersector {
 public:
  explicit CountingIntersector(const durer::Intersector& backend) : backend_(backend) {}
  bool intersect(const durer::Ray& ray, durer::Hit& hit) const override {
    ++closest;
    return backend_.intersect(ray, hit);
  }
  bool occluded(const durer::Ray& ray) const override {
    ++any_hit;
    return backend_.occluded(ray);
  }
  void occluded_packet(const durer::Ray* rays, int count, bool* blocked) const override {
    backend_.occluded_packet(rays, count, blocked);
    for (int i = 0; i < count; ++i) packet_blocked += blocked[i];
    packet_rays += count;
  }
  std::string name() const override { return backend_.name(); }
  mutable int closest = 0, any_hit = 0, packet_rays = 0, packet_blocked = 0;

 private:
  const durer::Intersector& backend_;
};

// Culling is the intersector's business, so a single-sided opaque material has no holes and
// shadow rays past it are any-hit queries; alpha still cuts holes in a single-sided one.
TEST(GltfCulling, ASingleSidedOpaqueMaterialHasNoHolesAndShadowRaysAskForAnyHit) {
  const fs::path dir = durer::testing::temporary_folder("culling-holes");
  Scene scene = culling_scene(dir, false);
  ASSERT_TRUE(scene.materials[1].cull_back_faces);
  EXPECT_FALSE(scene.materials[1].has_holes());
  durer::Material masked = scene.materials[1];
  masked.alpha_mode = durer::AlphaMode::Mask;
  EXPECT_TRUE(masked.has_holes());
  // A point light on the camera's side: the red quad shadows the green one behind it from it,
  // though the camera sees through its back. Whitted traces the light's shadow rays in
  // packets, the path tracer one by one with occluded(): neither needs a closest hit.
  scene.point_lights.push_back({{0, 0, 3}, Rgb(1.0f)});
  scene.finalize();
  durer::TracingThreads threads(1);
  const auto embree = durer::make_embree_intersector(scene);
  {
    CountingIntersector counting(*embree);
    // The emissive quads are area lights too, whose shadow rays would also go as packets:
    // one by one here, so that the packets counted are the point light's.
    durer::WhittedOptions options = durer::WhittedOptions::from(scene.settings);
    options.packet_shadow_rays = false;
    durer::WhittedIntegrator whitted(scene, counting, options);
    durer::RenderStats stats;
    durer::render_image(scene, counting, whitted, scene.settings, stats);
    EXPECT_GT(counting.packet_rays, 0);
    EXPECT_EQ(counting.packet_blocked, counting.packet_rays) << "every shadow ray meets the red quad's front";
  }
  {
    CountingIntersector counting(*embree);
    durer::PathIntegrator path(scene, counting, durer::PathOptions::from(scene.settings));
    durer::RenderStats stats;
    durer::render_image(scene, counting, path, scene.settings, stats);
    EXPECT_GT(counting.any_hit, 0);
  }
}

// The emissive tests' light: a 2 × 1 quad at z = 1, x in [−1, 1], y in [−0.5, 0.5], wound to
// face −z, each half with its own four vertices (no coordinate shared across the edge), and a
// floor far beyond it.
const std::vector<float> kTwoHalves = {-1, -0.5f, 1, -1, 0.5f, 1, 0, 0.5f, 1, 0, -0.5f, 1,
                                       0,  -0.5f, 1, 0,  0.5f, 1, 1, 0.5f, 1, 1, -0.5f, 1};
const std::vector<uint32_t> kTwoHalvesIndices = {0, 1, 2, 0, 2, 3, 4, 5, 6, 4, 6, 7};
const std::vector<float> kFloor = {-20, -20, 0, 20, -20, 0, 20, 20, 0, -20, 20, 0};
const std::vector<uint32_t> kFloorIndices = {0, 1, 2, 0, 2, 3};

// The path-traced radiance (NEE and BSDF hits weighed by MIS, 40,000 samples) of the floor
// point under the light's centre, seen straight down by a narrow camera, with the floor made
// a Lambert surface of albedo 0.5 (glTF's base adds a 4% specular layer) and nothing else
// lighting it; and Lambert's polygon formula for the left half, per unit radiance, times 0.5/π.
struct UnderTheLight {
  Rgb radiance;
  float left_half_per_unit_radiance;
};
UnderTheLight render_under_the_light(Scene& scene, uint32_t floor_material) {
  scene.point_lights.clear();
  scene.background = Rgb(0.0f);
  scene.materials[floor_material].model = durer::MaterialModel::Diffuse;
  scene.materials[floor_material].from_pbr = false;
  scene.materials[floor_material].color = Rgb(0.5f);
  scene.camera.from = {0, 0, 0.5f};
  scene.camera.at = {0, 0, 0};
  scene.camera.up = {0, 1, 0};
  scene.camera.fov_degrees = 0.01f;
  scene.settings.width = scene.settings.height = 1;
  scene.settings.samples_per_pixel = 40000;
  scene.settings.max_depth = 1;
  durer::TracingThreads threads(0);
  const auto intersector = durer::make_embree_intersector(scene);
  durer::PathIntegrator path(scene, *intersector, durer::PathOptions::from(scene.settings));
  durer::RenderStats stats;
  const durer::Film film = durer::render_image(scene, *intersector, path, scene.settings, stats);
  const Vec3 left[4] = {{-1, -0.5f, 1}, {-1, 0.5f, 1}, {0, 0.5f, 1}, {0, -0.5f, 1}};
  return {film.at(0, 0), 0.5f / float(M_PI) * durer::polygon_irradiance(left, 4, {0, 0, 0}, {0, 0, 1}, {0, 0, 1})};
}

TEST(GltfEmissiveTexture, BlackTexelsAreNoLightAndTheLitPartMatchesLambertsFormula) {
  // The two-halves light under an emissive texture white on its left half, black on its
  // right, over a point of a diffuse floor. The light keeps only the left triangles, sampled
  // by power; the path tracer's irradiance at the floor point is Lambert's polygon formula for
  // the left half.
  const fs::path dir = durer::testing::temporary_folder("emissive-texture");
  write_ppm(dir / "emit.ppm", 2, 1, {255, 255, 255, 0, 0, 0});
  GltfBuilder b;
  const std::vector<float> light_uv = {0.02f, 0.5f, 0.02f, 0.5f, 0.48f, 0.5f, 0.48f, 0.5f,
                                       0.52f, 0.5f, 0.52f, 0.5f, 0.98f, 0.5f, 0.98f, 0.5f};
  b.doc["meshes"] = {
      {{"primitives", {{{"attributes", {{"POSITION", b.floats(kTwoHalves, "VEC3", 3)}, {"TEXCOORD_0", b.floats(light_uv, "VEC2", 2)}}},
                        {"indices", b.indices(kTwoHalvesIndices)}, {"material", 0}}}}},
      {{"primitives", {{{"attributes", {{"POSITION", b.floats(kFloor, "VEC3", 3)}}}, {"indices", b.indices(kFloorIndices)}, {"material", 1}}}}}};
  b.doc["materials"] = {
      {{"emissiveFactor", {2.0, 2.0, 2.0}}, {"emissiveTexture", {{"index", 0}}},
       {"pbrMetallicRoughness", {{"baseColorFactor", {0.0, 0.0, 0.0, 1.0}}}}},
      {{"pbrMetallicRoughness", {{"baseColorFactor", {0.5, 0.5, 0.5, 1.0}}, {"metallicFactor", 0.0}, {"roughnessFactor", 1.0}}}}};
  b.doc["textures"] = {{{"source", 0}, {"sampler", 0}}};
  b.doc["samplers"] = {{{"magFilter", 9728}, {"minFilter", 9728}}};
  b.doc["images"] = {{{"uri", "emit.ppm"}}};
  b.doc["nodes"] = {{{"mesh", 0}}, {{"mesh", 1}}};
  b.doc["scenes"] = {{{"nodes", {0, 1}}}};
  Scene scene = durer::read_gltf_file(b.write(dir / "emissive.gltf"));
  ASSERT_EQ(scene.area_lights.size(), 1u);
  const durer::EmissiveTriangles& tris = *scene.area_lights[0].triangles;
  EXPECT_EQ(tris.size(), 2u) << "the black half is no light";
  EXPECT_NEAR(tris.total_area, 1.0f, 1e-6);
  const UnderTheLight got = render_under_the_light(scene, 1);
  const float expected = 2.0f * got.left_half_per_unit_radiance;
  // The estimate's standard error at 40,000 samples is under 0.5% here; 4σ.
  EXPECT_NEAR(got.radiance.x, expected, 0.02f * expected);
}

TEST(GltfVertexColour, AnUnlitMaterialEmitsItsBaseColourTimesColor0AndItsLightCarriesIt) {
  // The two-halves light, unlit, with COLOR_0 (1, 0.5, 0.25) on the left half's vertices and
  // black on the right's: the light keeps the left triangles only, a camera ray sees base ×
  // COLOR_0, and the floor's path-traced irradiance (NEE carrying the vertex colour, BSDF hits
  // weighed by the same per-triangle pdf) is Lambert's polygon formula for the left half,
  // channel by channel.
  const fs::path dir = durer::testing::temporary_folder("unlit-colour");
  GltfBuilder b;
  std::vector<float> colours;
  for (int v = 0; v < 8; ++v) {
    const std::vector<float> c = v < 4 ? std::vector<float>{1.0f, 0.5f, 0.25f, 1.0f} : std::vector<float>{0, 0, 0, 1};
    colours.insert(colours.end(), c.begin(), c.end());
  }
  b.doc["meshes"] = {
      {{"primitives", {{{"attributes", {{"POSITION", b.floats(kTwoHalves, "VEC3", 3)}, {"COLOR_0", b.floats(colours, "VEC4", 4)}}},
                        {"indices", b.indices(kTwoHalvesIndices)}, {"material", 0}}}}},
      {{"primitives", {{{"attributes", {{"POSITION", b.floats(kFloor, "VEC3", 3)}}}, {"indices", b.indices(kFloorIndices)}, {"material", 1}}}}}};
  b.doc["materials"] = {
      {{"pbrMetallicRoughness", {{"baseColorFactor", {0.8, 0.8, 0.8, 1.0}}}}, {"extensions", {{"KHR_materials_unlit", json::object()}}}},
      {{"pbrMetallicRoughness", {{"baseColorFactor", {0.5, 0.5, 0.5, 1.0}}, {"metallicFactor", 0.0}, {"roughnessFactor", 1.0}}}}};
  b.doc["extensionsUsed"] = {"KHR_materials_unlit"};
  b.doc["nodes"] = {{{"mesh", 0}}, {{"mesh", 1}}};
  b.doc["scenes"] = {{{"nodes", {0, 1}}}};
  Scene scene = durer::read_gltf_file(b.write(dir / "unlit.gltf"));
  ASSERT_EQ(scene.area_lights.size(), 1u);
  const durer::EmissiveTriangles& tris = *scene.area_lights[0].triangles;
  EXPECT_EQ(tris.size(), 2u) << "the black half is no light";

  // Seen from below: the left half's emission is base × COLOR_0.
  const durer::Hit seen = hit_at(scene, {-0.5f, 0.1f, 0.5f}, {-0.5f, 0.1f, 2});
  const Rgb emission = scene.materials[0].at(seen.attributes).emission;
  EXPECT_NEAR(emission.x, 0.8f, 1e-5);
  EXPECT_NEAR(emission.y, 0.4f, 1e-5);
  EXPECT_NEAR(emission.z, 0.2f, 1e-5);

  const UnderTheLight got = render_under_the_light(scene, 1);
  const float channel[3] = {0.8f, 0.4f, 0.2f};
  for (int c = 0; c < 3; ++c) {
    const float expected = channel[c] * got.left_half_per_unit_radiance;
    // The standard error at 40,000 samples is under 0.5% (as in the emissive test); 4σ.
    EXPECT_NEAR(got.radiance[c], expected, 0.02f * expected) << "channel " << c;
  }
}

TEST(GltfDraco, ACompressedMeshDecodesToTheTrianglesItEncodes) {
  // A 4 × 4 grid encoded by Draco's own encoder without quantisation, then read back through
  // KHR_draco_mesh_compression (whose index accessor has no bufferView).
  draco::Mesh mesh;
  const int n = 5;
  mesh.set_num_points(uint32_t(n * n));
  draco::GeometryAttribute pos;
  pos.Init(draco::GeometryAttribute::POSITION, nullptr, 3, draco::DT_FLOAT32, false, 12, 0);
  const int attribute = mesh.AddAttribute(pos, true, uint32_t(n * n));
  std::vector<Vec3> points;
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) {
      const float p[3] = {float(x), float(y), 0.1f * float(x * y)};
      points.push_back({p[0], p[1], p[2]});
      mesh.attribute(attribute)->SetAttributeValue(draco::AttributeValueIndex(uint32_t(y * n + x)), p);
    }
  for (int y = 0; y + 1 < n; ++y)
    for (int x = 0; x + 1 < n; ++x) {
      const uint32_t a = uint32_t(y * n + x), b = a + 1, c = a + uint32_t(n), d = c + 1;
      mesh.AddFace({draco::PointIndex(a), draco::PointIndex(b), draco::PointIndex(d)});
      mesh.AddFace({draco::PointIndex(a), draco::PointIndex(d), draco::PointIndex(c)});
    }
  draco::Encoder encoder;
  encoder.SetSpeedOptions(5, 5);
  draco::EncoderBuffer encoded;
  ASSERT_TRUE(encoder.EncodeMeshToBuffer(mesh, &encoded).ok());
  const int unique_id = int(mesh.attribute(attribute)->unique_id());

  GltfBuilder b;
  while (b.buffer.size() % 4) b.buffer.push_back('\0');
  b.buffer.append(encoded.data(), encoded.size());
  b.doc["bufferViews"].push_back({{"buffer", 0}, {"byteOffset", 0}, {"byteLength", encoded.size()}});
  b.doc["accessors"] = {{{"componentType", 5126}, {"type", "VEC3"}, {"count", n * n}},
                        {{"componentType", 5125}, {"type", "SCALAR"}, {"count", 3 * 2 * (n - 1) * (n - 1)}}};
  b.doc["meshes"] = {{{"primitives",
                       {{{"attributes", {{"POSITION", 0}}},
                         {"indices", 1},
                         {"extensions", {{"KHR_draco_mesh_compression",
                                          {{"bufferView", 0}, {"attributes", {{"POSITION", unique_id}}}}}}}}}}}};
  b.doc["nodes"] = {{{"mesh", 0}}};
  b.doc["scenes"] = {{{"nodes", {0}}}};
  b.doc["extensionsUsed"] = {"KHR_draco_mesh_compression"};
  b.doc["extensionsRequired"] = {"KHR_draco_mesh_compression"};
  const fs::path dir = durer::testing::temporary_folder("draco");
  const Scene scene = durer::read_gltf_file(b.write(dir / "draco.gltf"));
  ASSERT_EQ(scene.meshes.size(), 1u);
  const durer::TriangleMesh& m = scene.meshes[0];
  ASSERT_EQ(m.triangle_count(), size_t(2 * (n - 1) * (n - 1)));
  // Draco may reorder points and faces: compare the triangles as sets of corner positions.
  double area = 0;
  for (size_t t = 0; t < m.triangle_count(); ++t) {
    const Vec3 a = m.positions[m.indices[3 * t]], b2 = m.positions[m.indices[3 * t + 1]], c = m.positions[m.indices[3 * t + 2]];
    for (const Vec3& p : {a, b2, c}) {
      bool found = false;
      for (const Vec3& q : points) found |= q == p;
      EXPECT_TRUE(found) << p.x << " " << p.y << " " << p.z;
    }
    area += 0.5 * double(length(cross(b2 - a, c - a)));
  }
  double expected_area = 0;
  for (int y = 0; y + 1 < n; ++y)
    for (int x = 0; x + 1 < n; ++x) {
      const Vec3 a = points[size_t(y * n + x)], b1 = points[size_t(y * n + x + 1)], c = points[size_t((y + 1) * n + x)],
                 d = points[size_t((y + 1) * n + x + 1)];
      expected_area += 0.5 * double(length(cross(b1 - a, d - a))) + 0.5 * double(length(cross(d - a, c - a)));
    }
  EXPECT_NEAR(area, expected_area, 1e-5 * expected_area);
}

TEST(GltfExtensions, AnUnsupportedRequiredExtensionNamesItselfAndIgnoreExtensionRendersWithout) {
  const fs::path dir = durer::testing::temporary_folder("basisu");
  Quad q;
  GltfBuilder b;
  b.doc["meshes"] = {{{"primitives", {{{"attributes", {{"POSITION", b.floats(q.positions, "VEC3", 3)}}}, {"indices", b.indices(q.indices)}}}}}};
  b.doc["nodes"] = {{{"mesh", 0}}};
  b.doc["scenes"] = {{{"nodes", {0}}}};
  b.doc["extensionsUsed"] = {"KHR_texture_basisu"};
  b.doc["extensionsRequired"] = {"KHR_texture_basisu"};
  const std::string path = b.write(dir / "basisu.gltf");
  const auto refused = durer::testing::run_durer("render " + path + " --width 8 --height 8 -o " + (dir / "x.png").string());
  EXPECT_EQ(refused.exit_code, 1);
  EXPECT_NE(refused.output.find("KHR_texture_basisu (KTX2"), std::string::npos) << refused.output;
  EXPECT_FALSE(fs::exists(dir / "x.png"));
  const auto accepted = durer::testing::run_durer("render " + path + " --ignore-extension KHR_texture_basisu --width 8 "
                                                "--height 8 -o " + (dir / "x.png").string());
  EXPECT_EQ(accepted.exit_code, 0) << accepted.output;
  EXPECT_NE(accepted.output.find("KHR_texture_basisu is ignored"), std::string::npos) << accepted.output;
  EXPECT_TRUE(fs::exists(dir / "x.png"));
}

}  // namespace
