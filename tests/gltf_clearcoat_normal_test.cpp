// KHR_materials_clearcoat's own normal: the coat reflects about its normal map
// (clearcoatNormalTexture) where it has one, and about the normal before the base's map where
// it has none, while the base keeps its own; a coat map of constant tilt against the closed
// form of the plane tilted by it (mirror direction and Schlick's Fresnel of index 1.5), the
// base under it against Lambert's, sampling that follows pdf() (chi²) with distinct coat and
// base frames, white furnaces for them, and the reader.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "io/gltf_reader.h"
#include "io/scene_error.h"
#include "renderer/embree/embree_intersector.h"
#include "renderer/random.h"
#include "shading/bsdfs.h"
#include "shading/material_bsdf.h"
#include "tests/base64.h"
#include "tests/bsdf_cells.h"
#include "tests/chi2.h"
#include "tests/test_support.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace durer {
namespace {

// ---------------------------------------------------------------------------------------------
// A normal-mapped, coated quad read from glTF

// A binary PPM of 2 × 2 texels all `texel`.
void write_constant_ppm(const fs::path& path, const unsigned char texel[3]) {
  std::ofstream out(path, std::ios::binary);
  out << "P6\n2 2\n255\n";
  for (int i = 0; i < 4; ++i) out.write(reinterpret_cast<const char*>(texel), 3);
}

// The unit square in z = 0 facing +z (vertex normals +z, texture s along +x and t down the
// image along −y), its tangents left to MikkTSpace; material 0 is `material`, texture k reads
// image k (nearest texel).
std::string quad_file(const fs::path& dir, const json& material, const std::vector<std::string>& images) {
  const std::vector<float> positions = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0};
  const std::vector<float> normals = {0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1};
  const std::vector<float> uvs = {0, 1, 1, 1, 1, 0, 0, 0};
  const std::vector<uint32_t> indices = {0, 1, 2, 0, 2, 3};
  std::string buffer;
  json views = json::array(), accessors = json::array();
  const auto add = [&](const void* data, size_t bytes, int component, const char* type, size_t count) {
    views.push_back({{"buffer", 0}, {"byteOffset", buffer.size()}, {"byteLength", bytes}});
    buffer.append(static_cast<const char*>(data), bytes);
    accessors.push_back({{"bufferView", views.size() - 1}, {"componentType", component}, {"type", type}, {"count", count}});
    return int(accessors.size() - 1);
  };
  const int p = add(positions.data(), positions.size() * 4, 5126, "VEC3", 4);
  const int n = add(normals.data(), normals.size() * 4, 5126, "VEC3", 4);
  const int t = add(uvs.data(), uvs.size() * 4, 5126, "VEC2", 4);
  const int i = add(indices.data(), indices.size() * 4, 5125, "SCALAR", 6);
  json doc = {{"asset", {{"version", "2.0"}}}, {"bufferViews", views}, {"accessors", accessors}};
  doc["buffers"] = {{{"byteLength", buffer.size()}, {"uri", "data:application/octet-stream;base64," + testing::base64(buffer)}}};
  doc["meshes"] = {{{"primitives", {{{"attributes", {{"POSITION", p}, {"NORMAL", n}, {"TEXCOORD_0", t}}}, {"indices", i}, {"material", 0}}}}}};
  doc["materials"] = {material};
  doc["samplers"] = {{{"magFilter", 9728}}};
  doc["images"] = json::array();
  doc["textures"] = json::array();
  for (const std::string& image : images) {
    doc["images"].push_back({{"uri", image}});
    doc["textures"].push_back({{"source", doc["images"].size() - 1}, {"sampler", 0}});
  }
  doc["extensionsUsed"] = {"KHR_materials_clearcoat", "KHR_materials_specular"};
  doc["nodes"] = {{{"mesh", 0}}};
  doc["scenes"] = {{{"nodes", {0}}}};
  const fs::path path = dir / "quad.gltf";
  std::ofstream(path) << doc.dump();
  return path.string();
}

// A smooth coat (factor 1) over a diffuse base of grey `base` with no specular reflection
// (KHR_materials_specular factor 0), so that the coat's mirror is the only delta lobe and the
// base's only lobe is Lambert's. coat_map: the coat's normal map (texture 0, `scale`);
// base_map: the base's (texture 1).
json coated_material(float base, bool coat_map, bool base_map, float scale = 1.0f, bool coat = true) {
  json m = {{"pbrMetallicRoughness", {{"baseColorFactor", {base, base, base, 1.0}}, {"metallicFactor", 0.0}, {"roughnessFactor", 1.0}}},
            {"doubleSided", true}};
  json clearcoat = {{"clearcoatFactor", 1.0}, {"clearcoatRoughnessFactor", 0.0}};
  if (coat_map) clearcoat["clearcoatNormalTexture"] = {{"index", 0}, {"scale", scale}};
  m["extensions"] = {{"KHR_materials_specular", {{"specularFactor", 0.0}}}};
  if (coat) m["extensions"]["KHR_materials_clearcoat"] = clearcoat;
  if (base_map) m["normalTexture"] = {{"index", 1}};
  return m;
}

Vec3 decoded(const unsigned char texel[3], float scale = 1.0f) {
  return normalize(Vec3((2 * texel[0] / 255.0f - 1) * scale, (2 * texel[1] / 255.0f - 1) * scale, 2 * texel[2] / 255.0f - 1));
}

// About 20.6° of tilt towards +x: the coat's map; about 29° towards +y: the base's.
const unsigned char kCoatTexel[3] = {166, 128, 230};
const unsigned char kBaseTexel[3] = {128, 190, 240};

// The viewer, along wo from the hit point (0.4, 0.6, 0): 36.9° off the vertical, on the side
// away from the coat's tilt, where the coat's and the plane's Fresnel differ.
const Vec3 kWo = normalize(Vec3(-0.6f, 0.0f, 0.8f));
const Vec3 kPoint(0.4f, 0.6f, 0.0f);

struct Shaded {
  Hit hit;
  Scene scene;
};

Shaded shade(const std::string& path) {
  Shaded s{Hit{}, read_gltf_file(path)};
  const auto intersector = make_embree_intersector(s.scene);
  Ray ray;
  ray.origin = kPoint + kWo * 2.0f;
  ray.direction = -kWo;
  EXPECT_TRUE(intersector->intersect(ray, s.hit));
  return s;
}

// glTF's coat Fresnel: Schlick's with F0 = ((1.5 − 1) / (1.5 + 1))² = 0.04.
float coat_fresnel(float cos_theta) { return 0.04f + 0.96f * std::pow(1.0f - cos_theta, 5.0f); }

Vec3 mirror(const Vec3& wo, const Vec3& n) { return n * (2 * dot(wo, n)) - wo; }

// The coat's delta sample: its direction and reflectance (weight times the probability it was
// drawn with), from the first value of uc that draws a delta lobe with a non-zero weight.
struct Delta {
  Vec3 wi;
  float reflectance = 0;
};
std::optional<Delta> coat_delta(const BSDF& bsdf, const Vec3& wo) {
  for (int k = 0; k < 1000; ++k) {
    const auto s = bsdf.sample(wo, (k + 0.5f) / 1000, 0.3f, 0.6f);
    if (s && s->is_specular() && s->weight != Rgb(0.0f)) return Delta{s->wi, s->weight.y * s->pdf};
  }
  return std::nullopt;
}
// The coat's delta lobe at a shaded hit, seen from kWo.
std::optional<Delta> coat_delta(const Shaded& shaded) {
  MaterialScratch scratch;
  BSDFStorage storage;
  const Material& m = material_at_hit(shaded.scene.materials[0], shaded.hit, scratch);
  return coat_delta(make_bsdf(m, shaded.hit, kWo, 1.0f, storage), kWo);
}

void expect_near(const Vec3& a, const Vec3& b, float tolerance, const char* what) {
  EXPECT_NEAR(a.x, b.x, tolerance) << what;
  EXPECT_NEAR(a.y, b.y, tolerance) << what;
  EXPECT_NEAR(a.z, b.z, tolerance) << what;
}

TEST(ClearcoatNormal, a_coat_map_reflects_as_the_plane_tilted_to_its_normal_and_leaves_the_base_flat) {
  const fs::path dir = testing::temporary_folder("clearcoat-normal-map");
  write_constant_ppm(dir / "coat.ppm", kCoatTexel);
  for (const float scale : {1.0f, 0.5f}) {
    SCOPED_TRACE("scale " + std::to_string(scale));
    const Vec3 nc = decoded(kCoatTexel, scale);
    // A black base first: the coat's mirror is all the surface reflects.
    Shaded black = shade(quad_file(dir, coated_material(0.0f, true, false, scale), {"coat.ppm"}));
    ASSERT_FALSE(black.scene.meshes.at(0).tangents.empty()) << "the coat's map alone asks for tangents";
    expect_near(black.hit.shading_normal, Vec3(0, 0, 1), 1e-6f, "the base's normal stays the plane's");
    expect_near(black.hit.coat_normal, nc, 1e-5f, "the coat's normal is its map's");
    const std::optional<Delta> d = coat_delta(black);
    ASSERT_TRUE(d.has_value());
    // The plane tilted to nc: the mirror about nc, with Fresnel at wo·nc.
    expect_near(d->wi, mirror(kWo, nc), 1e-5f, "mirror direction");
    EXPECT_NEAR(d->reflectance, coat_fresnel(dot(kWo, nc)), 1e-5f);
    // The same surface with its vertex normals tilted to nc and no map: the same reflection.
    Shaded tilted = shade(quad_file(dir, coated_material(0.0f, false, false), {"coat.ppm"}));
    for (Vec3& v : tilted.scene.meshes[0].normals) v = nc;
    {
      const auto intersector = make_embree_intersector(tilted.scene);
      Ray ray;
      ray.origin = kPoint + kWo * 2.0f;
      ray.direction = -kWo;
      ASSERT_TRUE(intersector->intersect(ray, tilted.hit));
    }
    const std::optional<Delta> t = coat_delta(tilted);
    ASSERT_TRUE(t.has_value());
    expect_near(d->wi, t->wi, 1e-5f, "as the tilted plane");
    EXPECT_NEAR(d->reflectance, t->reflectance, 1e-5f);

    // A grey diffuse base under it: Lambert's on the flat plane, under what the coat leaves,
    // 1 − F_c(wo·nc) (not the plane's 1 − F_c(wo·z)).
    Shaded grey = shade(quad_file(dir, coated_material(0.5f, true, false, scale), {"coat.ppm"}));
    MaterialScratch scratch3;
    BSDFStorage storage3;
    const Material& m3 = material_at_hit(grey.scene.materials[0], grey.hit, scratch3);
    const BSDF& bsdf = make_bsdf(m3, grey.hit, kWo, 1.0f, storage3);
    for (const Vec3& wi : {normalize(Vec3(0.3f, 0.2f, 0.9f)), normalize(Vec3(-0.5f, 0.6f, 0.3f)), normalize(Vec3(0.8f, -0.1f, 0.15f))}) {
      const float expected = (1 - coat_fresnel(dot(kWo, nc))) * 0.5f / kPi * wi.z;
      EXPECT_NEAR(bsdf.eval(kWo, wi).y, expected, 1e-6f) << "wi " << wi.x << " " << wi.y << " " << wi.z;
    }
  }
}

TEST(ClearcoatNormal, a_base_map_without_a_coat_map_leaves_the_coat_on_the_unmapped_normal) {
  const fs::path dir = testing::temporary_folder("clearcoat-base-map");
  write_constant_ppm(dir / "coat.ppm", kCoatTexel);
  write_constant_ppm(dir / "base.ppm", kBaseTexel);
  const Vec3 nb = decoded(kBaseTexel);
  Shaded s = shade(quad_file(dir, coated_material(0.5f, false, true), {"coat.ppm", "base.ppm"}));
  expect_near(s.hit.shading_normal, nb, 1e-5f, "the base's normal is its map's");
  expect_near(s.hit.coat_normal, Vec3(0, 0, 1), 1e-6f, "the coat keeps the interpolated normal");
  MaterialScratch scratch;
  BSDFStorage storage;
  const Material& m = material_at_hit(s.scene.materials[0], s.hit, scratch);
  const BSDF& bsdf = make_bsdf(m, s.hit, kWo, 1.0f, storage);
  const std::optional<Delta> d = coat_delta(bsdf, kWo);
  ASSERT_TRUE(d.has_value());
  expect_near(d->wi, mirror(kWo, Vec3(0, 0, 1)), 1e-5f, "the coat mirrors about the plane");
  EXPECT_NEAR(d->reflectance, coat_fresnel(kWo.z), 1e-5f);
  // The base's Lambert is on its mapped normal, under 1 − F_c of the plane's cosine.
  const Vec3 wi = normalize(Vec3(0.3f, -0.4f, 0.7f));
  EXPECT_NEAR(bsdf.eval(kWo, wi).y, (1 - coat_fresnel(kWo.z)) * 0.5f / kPi * dot(wi, nb), 1e-6f);
  // Without a coat the hit carries no coat normal (and nothing is looked up for one).
  Shaded plain = shade(quad_file(dir, coated_material(0.5f, false, true, 1.0f, false), {"coat.ppm", "base.ppm"}));
  expect_near(plain.hit.shading_normal, nb, 1e-5f, "the base's map, as before");
  EXPECT_EQ(plain.hit.coat_normal, Vec3(0.0f));
}

TEST(ClearcoatNormal, both_maps_each_tilt_their_own_layer) {
  const fs::path dir = testing::temporary_folder("clearcoat-both-maps");
  write_constant_ppm(dir / "coat.ppm", kCoatTexel);
  write_constant_ppm(dir / "base.ppm", kBaseTexel);
  const Vec3 nc = decoded(kCoatTexel), nb = decoded(kBaseTexel);
  Shaded s = shade(quad_file(dir, coated_material(0.0f, true, true), {"coat.ppm", "base.ppm"}));
  expect_near(s.hit.shading_normal, nb, 1e-5f, "base");
  expect_near(s.hit.coat_normal, nc, 1e-5f, "coat");
  const std::optional<Delta> d = coat_delta(s);
  ASSERT_TRUE(d.has_value());
  expect_near(d->wi, mirror(kWo, nc), 1e-5f, "mirror direction");
  EXPECT_NEAR(d->reflectance, coat_fresnel(dot(kWo, nc)), 1e-5f);
}

TEST(ClearcoatNormalReader, reads_the_map_with_its_scale_and_names_a_bad_scale) {
  const fs::path dir = testing::temporary_folder("clearcoat-normal-reader");
  write_constant_ppm(dir / "coat.ppm", kCoatTexel);
  json m = coated_material(0.5f, true, false, 0.25f);
  m["name"] = "lacquer";
  m["extensions"]["KHR_materials_clearcoat"]["clearcoatNormalTexture"]["extensions"] = {
      {"KHR_texture_transform", {{"scale", {2.0, 2.0}}}}};
  const Scene scene = read_gltf_file(quad_file(dir, m, {"coat.ppm"}));
  const GltfLayers& l = scene.materials[0].layers;
  ASSERT_TRUE(l.clearcoat_normal_texture != nullptr);
  EXPECT_FLOAT_EQ(l.clearcoat_normal_scale, 0.25f);
  EXPECT_FALSE(scene.materials[0].textured()) << "the coat's map is no per-hit factor";
  m["extensions"]["KHR_materials_clearcoat"]["clearcoatNormalTexture"]["scale"] = "steep";
  const std::string path = quad_file(dir, m, {"coat.ppm"});
  try {
    read_gltf_file(path);
    FAIL() << "no error";
  } catch (const SceneError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(path), std::string::npos) << what;
    EXPECT_NE(what.find("KHR_materials_clearcoat.clearcoatNormalTexture.scale"), std::string::npos) << what;
    EXPECT_NE(what.find("lacquer"), std::string::npos) << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
  }
}

// ---------------------------------------------------------------------------------------------
// The BSDF with distinct coat and base frames

const Frame kFrame = Frame::from_normal(normalize(Vec3(0.3f, -0.5f, 0.8f)));

Vec3 spherical(float cos_theta, float phi) {
  const float sin_theta = std::sqrt(std::max(0.0f, 1.0f - cos_theta * cos_theta));
  return {sin_theta * std::cos(phi), sin_theta * std::sin(phi), cos_theta};
}

// The coat's frame: kFrame's normal tilted by `degrees` towards azimuth `phi` (of kFrame).
Frame coat_frame(float degrees, float phi) {
  const float a = degrees * kPi / 180;
  return Frame::from_normal(normalize(kFrame.to_world(spherical(std::cos(a), phi))));
}

GltfLayers::Factors coat(float weight, float roughness) {
  GltfLayers::Factors f;
  f.clearcoat = weight;
  f.clearcoat_roughness = roughness;
  return f;
}

struct Case {
  std::string name;
  Rgb base;
  float metallic, roughness, transmission;
  GltfLayers::Factors layers;
  Frame coat;
};

std::vector<Case> cases() {
  GltfLayers::Factors all = coat(1.0f, 0.3f);
  all.sheen_color = Rgb(0.6f, 0.3f, 0.8f);
  all.sheen_roughness = 0.6f;
  all.iridescence = 0.7f;
  all.iridescence_thickness = 420.0f;
  all.iridescence_ior = 1.4f;
  return {{"rough_coat_on_rough_plastic", Rgb(0.2f, 0.5f, 0.8f), 0.0f, 0.6f, 0.0f, coat(1.0f, 0.3f), coat_frame(25, 0.3f + kPi)},
          {"rough_coat_on_metal", Rgb(0.9f, 0.5f, 0.2f), 1.0f, 0.7f, 0.0f, coat(0.8f, 0.25f), coat_frame(20, 1.5f)},
          {"smooth_coat_on_rough_plastic", Rgb(0.2f, 0.5f, 0.8f), 0.0f, 0.6f, 0.0f, coat(0.8f, 0.0f), coat_frame(25, 0.3f)},
          {"rough_coat_on_thin_transmission", Rgb(0.7f, 0.8f, 0.9f), 0.0f, 0.5f, 0.4f, coat(1.0f, 0.35f), coat_frame(30, 0.3f + kPi)},
          {"all_layers", Rgb(0.6f, 0.5f, 0.4f), 0.3f, 0.5f, 0.0f, all, coat_frame(20, 2.5f)}};
}

constexpr int kTheta = 24, kPhi = 48, kSamples = 200000;

TEST(ClearcoatFrameSampling, directions_follow_pdf_and_mean_weight_is_the_integral_of_eval) {
  const std::vector<Case> all = cases();
  const double significance = 1.0 - std::pow(1.0 - 0.01, 1.0 / (2.0 * all.size()));
  for (const Case& c : all)
    for (float cos_o : {0.85f, 0.3f}) {
      const GltfBSDF bsdf(kFrame, c.base, c.metallic, c.roughness, 1.5f, c.transmission, c.layers, std::nullopt, c.coat);
      const Vec3 wo = kFrame.to_world(spherical(cos_o, 0.3f));
      testing::SampledCells cells = testing::sample_into_cells(bsdf, kFrame, wo, kSamples, Pcg32(4321 + uint64_t(cos_o * 100), 9), kTheta, kPhi);
      std::vector<double>& observed = cells.observed;
      std::vector<double> expected(kTheta * kPhi + 1, 0.0);
      const auto& inconsistent = cells.inconsistent;
      const auto& weight_sum = cells.weight_sum;
      const auto& delta_sum = cells.delta_sum;
      // 30 × 30 sub-cells: at cos_o 0.3 the all_layers coat sees wo 85° off its normal, and its
      // grazing lobe (alpha 0.09) is too narrow for the 6 × 6 rule of the other tests (their
      // expected counts are then a few % off in its cells, and chi² fails on a correct BSDF).
      double covered = 0;
      const auto pdf = [&](double x, double y, double z) { return bsdf.pdf(wo, kFrame.to_world(Vec3(float(x), float(y), float(z)))); };
      for (int a = 0; a < kTheta; ++a)
        for (int b = 0; b < kPhi; ++b) {
          const double mass = testing::pdf_over_sphere_cell(pdf, a, b, kTheta, kPhi, 30);
          expected[size_t(a * kPhi + b)] = mass * kSamples;
          covered += mass;
        }
      const Rgb integral = testing::eval_over_sphere(bsdf, kFrame, wo, 500);
      expected.back() = std::max(0.0, (1.0 - covered) * kSamples);
      const testing::Chi2 chi2 = testing::pooled_chi2(observed, expected);
      EXPECT_EQ(inconsistent, 0) << c.name;
      EXPECT_GT(chi2.p_value, significance) << c.name << " cos_o " << cos_o << " chi2 " << chi2.statistic << " dof " << chi2.dof;
      const Rgb mean = weight_sum / float(kSamples);
      for (int k = 0; k < 3; ++k)
        EXPECT_NEAR(mean[k], integral[k], 0.01f * integral[k] + 2e-3f) << c.name << " cos_o " << cos_o << " channel " << k;
      // The smooth coat's own delta lobe: its mean weight is what it reflects, c F_c(wo·n_c).
      if (c.layers.clearcoat_roughness == 0) {
        const float cc = dot(wo, c.coat.n);
        const float expected_delta = cc > 0 ? c.layers.clearcoat * coat_fresnel(cc) : 0.0f;
        EXPECT_NEAR(delta_sum.y / kSamples, expected_delta, 0.02f * expected_delta + 1e-4f) << c.name << " cos_o " << cos_o;
      }
      std::printf("[ measured ] %s cos_o %.2f: chi2 %.0f dof %d p %.3f; mean weight %.4f vs integral %.4f (+ delta %.4f)\n",
                  c.name.c_str(), cos_o, chi2.statistic, chi2.dof, chi2.p_value, mean.y, integral.y, delta_sum.y / kSamples);
    }
}

// White furnace: the directional albedo by the BSDF's own sampling never exceeds 1, with the
// coat tilted towards and away from the viewer, over bases that reflect nearly everything.
TEST(ClearcoatFrameFurnace, a_coat_on_its_own_normal_never_returns_more_than_it_receives) {
  struct Base {
    const char* name;
    Rgb color;
    float metallic, roughness;
  };
  const Base bases[] = {{"white_metal", Rgb(1.0f), 1.0f, 0.0f},
                        {"white_metal_rough", Rgb(1.0f), 1.0f, 0.6f},
                        {"black_dielectric", Rgb(0.0f), 0.0f, 0.0f}};
  double worst = 0, worst_z = -1e9;
  for (const Base& b : bases)
    for (float r : {0.0f, 0.1f, 0.4f, 1.0f})
      for (float tilt_phi : {0.4f, 0.4f + kPi, 2.0f}) {
        const GltfBSDF bsdf(kFrame, b.color, b.metallic, b.roughness, 1.5f, 0.0f, coat(1.0f, r), std::nullopt,
                            coat_frame(30, tilt_phi));
        for (float c : {1.0f, 0.8f, 0.5f, 0.25f, 0.1f}) {
          const Vec3 wo = kFrame.to_world(spherical(c, 0.4f));
          Pcg32 rng(17 + uint64_t(c * 1000), 3);
          constexpr int kN = 40000;
          Rgb sum(0.0f), sum2(0.0f);
          for (int i = 0; i < kN; ++i) {
            const float uc = rng.next_float(), u1 = rng.next_float(), u2 = rng.next_float();
            const auto s = bsdf.sample(wo, uc, u1, u2);
            if (!s) continue;
            sum += s->weight;
            sum2 += s->weight * s->weight;
          }
          const float mean = sum.y / kN;
          const float se = std::sqrt(std::max(0.0f, sum2.y / kN - mean * mean) / kN);
          worst = std::max(worst, double(mean));
          if (se > 0) worst_z = std::max(worst_z, double((mean - 1) / se));
          EXPECT_LE(mean, 1.0f + 4.0f * se + 1e-4f) << b.name << " coat roughness " << r << " tilt azimuth " << tilt_phi
                                                    << " cos_o " << c << " albedo " << mean << " se " << se;
        }
      }
  std::printf("[ measured ] coat on its own normal: largest directional albedo %.4f, largest (albedo - 1) / se %.2f\n",
              worst, worst_z);
}

TEST(ClearcoatFrame, a_coat_frame_equal_to_the_bases_evaluates_as_the_shared_one) {
  // A rough coat in a frame of its own that is the base's: eval and pdf as without one.
  const Vec3 wo = kFrame.to_world(spherical(0.6f, 0.3f));
  const GltfBSDF shared(kFrame, Rgb(0.3f, 0.6f, 0.2f), 0.2f, 0.5f, 1.5f, 0.0f, coat(0.9f, 0.3f));
  const GltfBSDF own(kFrame, Rgb(0.3f, 0.6f, 0.2f), 0.2f, 0.5f, 1.5f, 0.0f, coat(0.9f, 0.3f), std::nullopt, kFrame);
  for (const Vec3& l : {spherical(0.7f, 2.0f), spherical(0.2f, 4.0f), spherical(0.95f, 0.1f)}) {
    const Vec3 wi = kFrame.to_world(l);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(own.eval(wo, wi)[k], shared.eval(wo, wi)[k], 1e-5f * shared.eval(wo, wi)[k] + 1e-7f);
    EXPECT_NEAR(own.pdf(wo, wi), shared.pdf(wo, wi), 1e-5f * shared.pdf(wo, wi));
  }
}

TEST(ClearcoatFrame, spectral_weights_tell_the_coats_mirror_from_the_bases) {
  // A smooth coat on its own normal over a smooth metal under a thin film: two delta lobes in
  // two directions. Per wavelength, the coat's weight is its grey c F_c over its probability;
  // the base's is the film's, which varies with wavelength.
  GltfLayers::Factors f = coat(1.0f, 0.0f);
  f.iridescence = 1.0f;
  f.iridescence_thickness = 350.0f;
  f.iridescence_ior = 1.6f;
  const Frame nc = coat_frame(20, 2.0f);
  const GltfBSDF bsdf(kFrame, Rgb(0.9f, 0.6f, 0.3f), 1.0f, 0.0f, 1.5f, 0.0f, f, std::nullopt, nc);
  const Vec3 wo = kFrame.to_world(spherical(0.7f, 0.3f));
  const float lambda[4] = {420, 510, 590, 680};
  int coat_samples = 0, base_samples = 0;
  for (int k = 0; k < 100; ++k) {
    const auto s = bsdf.sample(wo, (k + 0.5f) / 100, 0.5f, 0.5f);
    ASSERT_TRUE(s && s->is_specular());
    float out[4];
    ASSERT_TRUE(bsdf.sample_weight_spectral(wo, *s, lambda, 4, out));
    const Vec3 coat_mirror = normalize(nc.n * (2 * dot(wo, nc.n)) - wo);
    if (max_abs_component(s->wi - coat_mirror) < 1e-5f) {
      ++coat_samples;
      for (float w : out) EXPECT_NEAR(w * s->pdf, coat_fresnel(dot(wo, nc.n)), 1e-5f);
    } else {
      ++base_samples;
      const Vec3 base_mirror = normalize(kFrame.n * (2 * dot(wo, kFrame.n)) - wo);
      EXPECT_LT(max_abs_component(s->wi - base_mirror), 1e-5f);
      EXPECT_GT(std::fabs(out[0] - out[3]), 1e-3f) << "the film colours the base's mirror";
    }
  }
  EXPECT_GT(coat_samples, 0);
  EXPECT_GT(base_samples, 0);
}

}  // namespace
}  // namespace durer
