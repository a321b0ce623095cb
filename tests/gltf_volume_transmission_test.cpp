// glTF transmission into a volume (KHR_materials_transmission with KHR_materials_volume) as
// GltfBSDF's own refracting lobe: transmission 1 is the rough dielectric (DielectricBSDF) it
// was before, transmission below 1 mixes it with the opaque base as the extension's
// fresnel_mix says, sampling follows pdf() (chi²) with weights eval / pdf, a clearcoat on
// volume glass returns no more than it receives, and the path integrator's medium stack still
// sees the surface bound a medium.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "renderer/embree/embree_intersector.h"
#include "renderer/random.h"
#include "renderer/sampling.h"
#include "renderer/threading.h"
#include "shading/bsdfs.h"
#include "shading/material_bsdf.h"
#include "shading/path_integrator.h"
#include "tests/bsdf_cells.h"
#include "tests/chi2.h"

namespace durer {
namespace {

const Frame kFrame = Frame::from_normal(normalize(Vec3(0.3f, -0.5f, 0.8f)));
// The frame a viewer inside the volume shades with: the front normal turned to its side.
const Frame kInsideFrame = Frame::from_normal(-kFrame.n);

Vec3 spherical(float cos_theta, float phi) {
  const float sin_theta = std::sqrt(std::max(0.0f, 1.0f - cos_theta * cos_theta));
  return {sin_theta * std::cos(phi), sin_theta * std::sin(phi), cos_theta};
}

// A glTF surface on kFrame's front seen from outside (cos_o > 0 in kFrame) or inside.
GltfBSDF volume_gltf(bool inside, const Rgb& base, float metallic, float roughness, float transmission,
                     const GltfLayers::Factors& layers = GltfLayers::Factors{},
                     Transport transport = Transport::Radiance, float eta = 1.5f) {
  return GltfBSDF(inside ? kInsideFrame : kFrame, base, metallic, roughness, 1.5f, transmission, layers,
                  GltfVolume{kFrame, eta, inside, transport});
}

std::vector<std::pair<Vec3, Vec3>> direction_pairs(bool wo_inside) {
  std::vector<std::pair<Vec3, Vec3>> pairs;
  Pcg32 rng(77, 3);
  while (pairs.size() < 400) {
    const float a = 0.02f + 0.98f * rng.next_float(), b = 2 * rng.next_float() - 1;
    if (std::fabs(b) < 0.02f) continue;
    pairs.push_back({kFrame.to_world(spherical(wo_inside ? -a : a, 2 * kPi * rng.next_float())),
                     kFrame.to_world(spherical(b, 2 * kPi * rng.next_float()))});
  }
  return pairs;
}

void expect_near_rgb(const Rgb& a, const Rgb& b, float rel, const std::string& what) {
  const float tol = rel * std::max(max_abs_component(a), max_abs_component(b)) + 1e-7f;
  EXPECT_NEAR(a.x, b.x, tol) << what;
  EXPECT_NEAR(a.y, b.y, tol) << what;
  EXPECT_NEAR(a.z, b.z, tol) << what;
}

TEST(GltfVolumeTransmission, transmission_one_is_the_rough_dielectric_tinted_by_base_color) {
  const Rgb base(0.9f, 0.7f, 0.4f);
  for (float roughness : {0.3f, 0.7f})
    for (bool inside : {false, true}) {
      const GltfBSDF gltf = volume_gltf(inside, base, 0.0f, roughness, 1.0f);
      const DielectricBSDF glass(kFrame, 1.5f, roughness * roughness, base);
      int nonzero = 0;
      for (const auto& [wo, wi] : direction_pairs(inside)) {
        expect_near_rgb(gltf.eval(wo, wi), glass.eval(wo, wi), 1e-4f, "eval");
        nonzero += glass.eval(wo, wi).y > 0;
      }
      EXPECT_GT(nonzero, 100);
      EXPECT_EQ(gltf.lobes() & (kLobeTransmission | kLobeGlossy), kLobeTransmission | kLobeGlossy);
    }
  // Smooth: the same delta lobes, the same weights.
  const GltfBSDF smooth = volume_gltf(false, base, 0.0f, 0.0f, 1.0f);
  const DielectricBSDF smooth_glass(kFrame, 1.5f, 0.0f, base);
  const Vec3 wo = kFrame.to_world(spherical(0.6f, 0.3f));
  double gltf_t = 0, glass_t = 0, gltf_r = 0, glass_r = 0;
  for (int i = 0; i < 1000; ++i) {
    const float uc = (i + 0.5f) / 1000;
    const auto a = smooth.sample(wo, uc, 0.5f, 0.5f), b = smooth_glass.sample(wo, uc, 0.5f, 0.5f);
    ASSERT_TRUE(a && b);
    ASSERT_TRUE(a->is_specular());
    ((a->lobe & kLobeTransmission) ? gltf_t : gltf_r) += a->weight.y / 1000;
    ((b->lobe & kLobeTransmission) ? glass_t : glass_r) += b->weight.y / 1000;
  }
  EXPECT_NEAR(gltf_t + gltf_r, glass_t + glass_r, 2e-3);
  EXPECT_NEAR(gltf_r, glass_r, 2e-3);
}

// fresnel_mix(mix(diffuse, btdf, t), specular) = (1 − t) · the opaque base + t · the interface.
TEST(GltfVolumeTransmission, transmission_below_one_mixes_the_opaque_base_with_the_interface) {
  const Rgb base(0.6f, 0.5f, 0.3f);
  for (float metallic : {0.0f, 0.4f})
    for (bool inside : {false, true}) {
      const float t = 0.5f, roughness = 0.5f;
      const GltfBSDF mixed = volume_gltf(inside, base, metallic, roughness, t);
      const GltfBSDF opaque(inside ? kInsideFrame : kFrame, base, metallic, roughness, 1.5f, 0.0f);
      const GltfBSDF metal(inside ? kInsideFrame : kFrame, base, 1.0f, roughness, 1.5f, 0.0f);
      const DielectricBSDF glass(kFrame, 1.5f, roughness * roughness, base);
      for (const auto& [wo, wi] : direction_pairs(inside)) {
        // metallic m: (1 − t) opaque(m) + t ((1 − m) glass + m metal).
        const Rgb expected = opaque.eval(wo, wi) * (1 - t) + (glass.eval(wo, wi) * (1 - metallic) + metal.eval(wo, wi) * metallic) * t;
        expect_near_rgb(mixed.eval(wo, wi), expected, 1e-5f, "mix");
      }
    }
}

// ---------------------------------------------------------------------------------------------
// Sampling: chi² of directions against pdf() over the sphere, weights eval / pdf.

constexpr int kTheta = 24, kPhi = 48, kSamples = 200000;

double pdf_over_bin(const BSDF& bsdf, const Vec3& wo, int a, int b) {
  const auto pdf = [&](double x, double y, double z) { return bsdf.pdf(wo, kFrame.to_world(Vec3(float(x), float(y), float(z)))); };
  return durer::testing::pdf_over_sphere_cell(pdf, a, b, kTheta, kPhi);
}

struct SamplingCase {
  const char* name;
  bool inside;
  Rgb base;
  float metallic, roughness, transmission;
  float clearcoat, coat_roughness;
};

TEST(GltfVolumeTransmission, combined_bsdf_samples_directions_as_its_pdf_says) {
  const std::vector<SamplingCase> cases = {
      {"half_glass_outside", false, Rgb(0.7f, 0.6f, 0.5f), 0.0f, 0.5f, 0.5f, 0.0f, 0.0f},
      {"half_glass_inside", true, Rgb(0.7f, 0.6f, 0.5f), 0.0f, 0.5f, 0.5f, 0.0f, 0.0f},
      {"metallic_glass_coated_outside", false, Rgb(0.9f, 0.8f, 0.7f), 0.3f, 0.4f, 0.8f, 1.0f, 0.3f},
      {"coated_glass_inside", true, Rgb(0.9f), 0.0f, 0.3f, 1.0f, 1.0f, 0.3f},
      {"glass_smooth_coat_outside", false, Rgb(1.0f), 0.0f, 0.35f, 0.7f, 0.6f, 0.0f}};
  const double significance = 1.0 - std::pow(1.0 - 0.01, 1.0 / (2.0 * cases.size()));
  for (const SamplingCase& c : cases)
    for (float cos_o : {0.85f, 0.25f}) {
      GltfLayers::Factors layers;
      layers.clearcoat = c.clearcoat;
      layers.clearcoat_roughness = c.coat_roughness;
      const GltfBSDF bsdf = volume_gltf(c.inside, c.base, c.metallic, c.roughness, c.transmission, layers);
      const Vec3 wo = kFrame.to_world(spherical(c.inside ? -cos_o : cos_o, 0.3f));
      testing::SampledCells cells = testing::sample_into_cells(bsdf, kFrame, wo, kSamples, Pcg32(4321 + uint64_t(cos_o * 100), 9), kTheta, kPhi);
      std::vector<double>& observed = cells.observed;
      std::vector<double> expected(kTheta * kPhi + 1, 0.0);
      const auto& inconsistent = cells.inconsistent;
      const auto& transmitted = cells.transmitted;
      double covered = 0;
      for (int a = 0; a < kTheta; ++a)
        for (int b = 0; b < kPhi; ++b) {
          const double mass = pdf_over_bin(bsdf, wo, a, b);
          expected[size_t(a * kPhi + b)] = mass * kSamples;
          covered += mass;
        }
      expected.back() = std::max(0.0, (1.0 - covered) * kSamples);
      const testing::Chi2 chi2 = testing::pooled_chi2(observed, expected);
      EXPECT_EQ(inconsistent, 0) << c.name;
      // The refracting lobe is sampled (from inside at cos 0.25, past the critical angle, not).
      if (!c.inside || cos_o > 0.8f) EXPECT_GT(transmitted, kSamples / 50) << c.name << " cos_o " << cos_o;
      EXPECT_GT(chi2.p_value, significance) << c.name << " cos_o " << cos_o << " chi2 " << chi2.statistic << " dof " << chi2.dof;
      std::printf("[ measured ] %s cos_o %.2f: chi2 %.0f dof %d p %.3f\n", c.name, cos_o, chi2.statistic, chi2.dof,
                  chi2.p_value);
    }
}

// ---------------------------------------------------------------------------------------------
// White furnace (energy, Transport::Importance): clear glass (transmission 1) under a
// clearcoat returns at most what it receives, from either side, smooth or rough. (Below
// transmission 1 the opaque share is Appendix B's white dielectric, which returns more than it
// receives at grazing angles whatever lies on it: tests/gltf_layers_test.cpp.)

struct Albedo {
  double mean, standard_error;
};
Albedo albedo(const BSDF& bsdf, const Vec3& wo, int n, uint64_t seed) {
  Pcg32 rng(seed, 3);
  double sum = 0, sum2 = 0;
  for (int i = 0; i < n; ++i) {
    const float uc = rng.next_float(), u1 = rng.next_float(), u2 = rng.next_float();
    const auto s = bsdf.sample(wo, uc, u1, u2);
    const double w = s ? s->weight.y : 0.0;
    sum += w;
    sum2 += w * w;
  }
  const double mean = sum / n;
  return {mean, std::sqrt(std::max(0.0, sum2 / n - mean * mean) / n)};
}

TEST(GltfVolumeTransmission, clearcoat_on_volume_glass_never_returns_more_than_it_receives) {
  double worst = 0;
  for (float roughness : {0.0f, 0.3f, 0.8f})
    for (float coat_roughness : {0.0f, 0.4f})
      for (bool inside : {false, true})
        for (float cos_o : {1.0f, 0.6f, 0.2f, 0.05f}) {
            GltfLayers::Factors layers;
            layers.clearcoat = 1.0f;
            layers.clearcoat_roughness = coat_roughness;
            const GltfBSDF bsdf = volume_gltf(inside, Rgb(1.0f), 0.0f, roughness, 1.0f, layers, Transport::Importance);
            const Albedo a = albedo(bsdf, kFrame.to_world(spherical(inside ? -cos_o : cos_o, 0.4f)), 40000,
                                    uint64_t(1000 * cos_o + 10 * roughness));
            worst = std::max(worst, a.mean);
            EXPECT_LE(a.mean, 1.0 + 4 * a.standard_error + 1e-4)
                << "roughness " << roughness << " coat " << coat_roughness << " inside " << inside
                << " cos " << cos_o;
            // Smooth clear glass under a smooth coat loses nothing.
            if (roughness == 0 && coat_roughness == 0)
              EXPECT_NEAR(a.mean, 1.0, 4 * a.standard_error + 1e-4) << inside << " " << cos_o;
          }
  std::printf("[ measured ] clearcoat on volume glass: largest albedo %.4f\n", worst);
}

// ---------------------------------------------------------------------------------------------
// Through make_bsdf and the path integrator

Material gltf_volume_material(float transmission, float roughness) {
  Material m;
  m.model = MaterialModel::Gltf;
  m.from_pbr = true;
  m.pbr.base_color = Rgb(1.0f);
  m.pbr.metallic = 0.0f;
  m.pbr.roughness = roughness;
  m.pbr.transmission = transmission;
  pbr_to_phong(m.pbr, m);
  m.ior = 1.5f;
  m.thin_walled = false;
  m.layers.factors.clearcoat = 1.0f;
  return m;
}

TEST(GltfVolumeTransmission, make_bsdf_gives_volume_glass_below_transmission_one_its_mixed_lobes) {
  const Material m = gltf_volume_material(0.5f, 0.4f);
  ASSERT_TRUE(m.bounds_a_medium());
  Hit hit;
  hit.geometric_normal = hit.shading_normal = Vec3(0, 0, 1);
  BSDFStorage storage;
  const BSDF& outside = make_bsdf(m, hit, normalize(Vec3(0.2f, 0, 1)), 1.5f, storage);
  // Diffuse and glossy base, glossy refraction, and the smooth coat's mirror.
  EXPECT_EQ(outside.lobes(), kLobeReflection | kLobeTransmission | kLobeDiffuse | kLobeGlossy | kLobeSpecular);
  // The refracted direction bends towards the normal (Snell), not straight through as a thin wall.
  Pcg32 rng(5, 5);
  int refracted = 0;
  for (int i = 0; i < 2000; ++i) {
    const auto s = outside.sample(normalize(Vec3(0.6f, 0, 0.8f)), rng.next_float(), rng.next_float(), rng.next_float());
    if (s && (s->lobe & kLobeTransmission)) {
      ++refracted;
      EXPECT_LT(s->wi.z, 0);
    }
  }
  EXPECT_GT(refracted, 300);
}

// A closed sphere of smooth glTF volume glass (transmission 1, no layers) in a uniform
// environment returns it, as DielectricBSDF's does (tests/path_integrator_test.cpp).
TEST(GltfVolumeTransmission, volume_glass_sphere_in_a_uniform_environment_returns_it) {
  Scene scene;
  Material m = gltf_volume_material(1.0f, 0.0f);
  m.layers.factors.clearcoat = 0;
  scene.materials.push_back(m);
  scene.spheres.push_back({{0, 0, 0}, 1.0f, 0, false});
  scene.background = Rgb(0.5f, 1.0f, 2.0f);
  scene.finalize();
  TracingThreads threads(1);
  const auto intersector = make_embree_intersector(scene);
  PathOptions options;
  options.max_depth = 200;
  const PathIntegrator path(scene, *intersector, options);
  for (const Vec3& origin : {Vec3(0.2f, 0.1f, 5), Vec3(0.9f, 0, 5)}) {
    Rgb sum(0.0f);
    constexpr int kN = 4000;
    for (int i = 0; i < kN; ++i) {
      SampleContext context;
      context.rng = Pcg32(0x5eed, uint64_t(i));
      Ray ray;
      ray.origin = origin;
      ray.direction = {0, 0, -1};
      sum += path.radiance(ray, context);
    }
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(sum[c] / kN, scene.background[c], 0.01f * scene.background[c]) << c;
  }
}

}  // namespace
}  // namespace durer
