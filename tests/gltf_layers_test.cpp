// Tests of glTF's material extensions over the metallic-roughness base (GltfBSDF with
// GltfLayers): the thin film's reflectance per wavelength against an independent transfer-
// matrix evaluation, white furnaces for the clearcoat, sheen and iridescence layers, sampling
// that follows pdf() (chi²) with weights eval / pdf and a mean weight equal to the integral of
// eval, the reader's parsing and errors, unlit surfaces rendering their base colour exactly,
// and Beer–Lambert absorption kept on glass whose metallic comes from a texture.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "io/gltf_reader.h"
#include "io/scene_error.h"
#include "renderer/embree/embree_intersector.h"
#include "renderer/random.h"
#include "renderer/sampling.h"
#include "shading/bsdfs.h"
#include "shading/microfacet.h"
#include "shading/optics.h"
#include "shading/path_integrator.h"
#include "shading/spectrum.h"
#include "shading/thin_film.h"
#include "shading/whitted_integrator.h"
#include "tests/bsdf_cells.h"
#include "tests/chi2.h"
#include "tests/base64.h"
#include "tests/test_support.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace durer {
namespace {

const Frame kFrame = Frame::from_normal(normalize(Vec3(0.3f, -0.5f, 0.8f)));

Vec3 spherical(float cos_theta, float phi) {
  const float sin_theta = std::sqrt(std::max(0.0f, 1.0f - cos_theta * cos_theta));
  return {sin_theta * std::cos(phi), sin_theta * std::sin(phi), cos_theta};
}

// ---------------------------------------------------------------------------------------------
// The thin film per wavelength

// The film by the characteristic (transfer) matrix of a homogeneous layer (Born & Wolf,
// Principles of Optics, §1.6.2 and §1.6.4): M = [[cos b, −i sin b / q2], [−i q2 sin b, cos b]]
// with b = 2 pi eta2 d cos theta2 / lambda, q_j = eta_j cos theta_j for s and cos theta_j / eta_j
// for p, and r = ((m11 + m12 q3) q1 − (m21 + m22 q3)) / ((m11 + m12 q3) q1 + (m21 + m22 q3)).
// Complex arithmetic throughout, in double: no step of it is shared with shading/thin_film.cpp.
double transfer_matrix_reflectance(double cos1, double eta2, double eta3, double d, double lambda) {
  using C = std::complex<double>;
  const double sin1 = std::sqrt(1 - cos1 * cos1);
  const C cos2 = std::sqrt(C(1 - (sin1 / eta2) * (sin1 / eta2)));
  const C cos3 = std::sqrt(C(1 - (sin1 / eta3) * (sin1 / eta3)));
  const C b = 2 * kPi * eta2 * d * cos2 / lambda;
  const C i(0, 1);
  double r_sum = 0;
  for (int pol = 0; pol < 2; ++pol) {
    const C q1 = pol == 0 ? C(cos1) : C(cos1);  // eta1 = 1
    const C q2 = pol == 0 ? eta2 * cos2 : cos2 / eta2;
    const C q3 = pol == 0 ? eta3 * cos3 : cos3 / eta3;
    const C m11 = std::cos(b), m12 = -i * std::sin(b) / q2, m21 = -i * q2 * std::sin(b), m22 = std::cos(b);
    const C a = (m11 + m12 * q3) * q1, c = m21 + m22 * q3;
    r_sum += std::norm((a - c) / (a + c));
  }
  return 0.5 * r_sum;
}

TEST(ThinFilm, reflectance_per_wavelength_is_the_airy_formula) {
  double worst = 0;
  int cases = 0;
  for (double cos1 : {1.0, 0.9, 0.6, 0.3, 0.05})
    for (double eta2 : {1.0, 1.3, 1.8, 2.4})
      for (double eta3 : {1.0, 1.2, 1.5, 3.0})
        for (double d : {0.0, 50.0, 230.0, 400.0, 1200.0})
          for (double lambda = 360; lambda <= 830; lambda += 17.5) {
            const double expected = transfer_matrix_reflectance(cos1, eta2, eta3, d, lambda);
            const double got = thin_film_reflectance(float(cos1), float(eta2), float(eta3), float(d), float(lambda));
            worst = std::max(worst, std::fabs(got - expected));
            ++cases;
            ASSERT_NEAR(got, expected, 1e-4) << "cos " << cos1 << " eta2 " << eta2 << " eta3 " << eta3 << " d " << d
                                             << " lambda " << lambda;
          }
  std::printf("[ measured ] thin film vs transfer matrix: %d cases, largest difference %.2e\n", cases, worst);
}

TEST(ThinFilm, no_film_is_the_substrates_fresnel_and_a_quarter_wave_coating_cancels_reflection) {
  // d = 0: the dielectric Fresnel reflectance of the substrate.
  for (float c : {1.0f, 0.7f, 0.2f})
    EXPECT_NEAR(thin_film_reflectance(c, 1.38f, 1.5f, 0.0f, 550.0f), fresnel_dielectric(c, 1.0f, 1.5f), 1e-5f);
  // An anti-reflection coating of index sqrt(1.5) a quarter wavelength thick (lambda / (4 eta2))
  // reflects nothing at normal incidence at that wavelength.
  const float eta2 = std::sqrt(1.5f);
  EXPECT_NEAR(thin_film_reflectance(1.0f, eta2, 1.5f, 550.0f / (4.0f * eta2), 550.0f), 0.0f, 1e-6f);
  // The RGB quadrature's fast loop is the weighted sum of the exact per-wavelength values.
  {
    const ThinFilmQuadrature& q = ThinFilmQuadrature::instance();
    float eta3[ThinFilmQuadrature::kSamples];
    for (int k = 0; k < ThinFilmQuadrature::kSamples; ++k) eta3[k] = 1.2f + 0.01f * float(k % 7);
    for (float d : {90.0f, 400.0f, 900.0f})
      for (float c : {1.0f, 0.4f}) {
        Rgb sum(0.0f);
        for (int k = 0; k < ThinFilmQuadrature::kSamples; ++k)
          sum += q.weight[k] * thin_film_reflectance(c, 1.7f, eta3[k], d, q.lambda[k]);
        const Rgb fast = thin_film_rgb(c, 1.7f, eta3, d);
        for (int k = 0; k < 3; ++k) EXPECT_NEAR(fast[k], std::clamp(sum[k], 0.0f, 1.0f), 1e-5f) << d << " " << c;
      }
  }
  // Flat white through the RGB quadrature is white.
  float eta3[ThinFilmQuadrature::kSamples];
  for (float& e : eta3) e = 1.5f;
  const Rgb bare = thin_film_rgb(1.0f, 1.5f, eta3, 0.0f);  // film of the substrate's index: 0.04
  EXPECT_NEAR(bare.x, 0.04f, 1e-4f);
  EXPECT_NEAR(bare.y, 0.04f, 1e-4f);
  EXPECT_NEAR(bare.z, 0.04f, 1e-4f);
}

// ---------------------------------------------------------------------------------------------
// White furnace: the directional albedo, by the BSDF's own sampling (each sample's weight is
// eval / pdf, which the sampling tests below check), never exceeds 1.

struct Albedo {
  Rgb mean;
  Rgb standard_error;
};

Albedo directional_albedo(const BSDF& bsdf, const Vec3& wo_local, int n, uint64_t seed) {
  const Vec3 wo = kFrame.to_world(wo_local);
  Pcg32 rng(seed, 3);
  Rgb sum(0.0f), sum2(0.0f);
  for (int i = 0; i < n; ++i) {
    const float uc = rng.next_float(), u1 = rng.next_float(), u2 = rng.next_float();
    const auto s = bsdf.sample(wo, uc, u1, u2);
    if (!s) continue;
    sum += s->weight;
    sum2 += s->weight * s->weight;
  }
  Albedo a;
  a.mean = sum / float(n);
  const Rgb var = sum2 / float(n) - a.mean * a.mean;
  a.standard_error = Rgb(std::sqrt(std::max(0.0f, var.x) / n), std::sqrt(std::max(0.0f, var.y) / n),
                         std::sqrt(std::max(0.0f, var.z) / n));
  return a;
}

// One-sided: a mean above 1 + 4 standard errors (plus float slack) fails; a correct BSDF fails
// one case with probability below 3.2e-5.
// `worst` keeps the largest mean, `worst_z` the largest (mean − 1) / standard error.
double worst_z = -1e9;
void expect_furnace(const std::function<std::unique_ptr<BSDF>()>& make, const std::string& label, double& worst) {
  const auto bsdf = make();
  for (float c : {1.0f, 0.8f, 0.5f, 0.25f, 0.1f, 0.03f}) {
    const Albedo a = directional_albedo(*bsdf, spherical(c, 0.4f), 40000, 17 + uint64_t(c * 1000));
    for (int k = 0; k < 3; ++k) {
      worst = std::max(worst, double(a.mean[k]));
      if (a.standard_error[k] > 0) worst_z = std::max(worst_z, double((a.mean[k] - 1.0f) / a.standard_error[k]));
      EXPECT_LE(a.mean[k], 1.0f + 4.0f * a.standard_error[k] + 1e-4f)
          << label << " cos_o " << c << " channel " << k << " albedo " << a.mean[k] << " se " << a.standard_error[k];
    }
  }
}

GltfLayers::Factors coat(float weight, float roughness) {
  GltfLayers::Factors f;
  f.clearcoat = weight;
  f.clearcoat_roughness = roughness;
  return f;
}
GltfLayers::Factors sheen(const Rgb& color, float roughness) {
  GltfLayers::Factors f;
  f.sheen_color = color;
  f.sheen_roughness = roughness;
  return f;
}
GltfLayers::Factors film(float weight, float thickness, float ior) {
  GltfLayers::Factors f;
  f.iridescence = weight;
  f.iridescence_thickness = thickness;
  f.iridescence_ior = ior;
  return f;
}

// The bases under the layers: a white metal (albedo < 1: single-scattering GGX) and a black
// dielectric (only its Fresnel-weighted reflection), each smooth and rough. (A white
// dielectric's diffuse is Appendix B's (1 − F(V·H)) base / pi, which with its specular lobe
// returns more than 1 at grazing angles whatever lies on it: measured, and printed, below.)
struct Base {
  const char* name;
  Rgb color;
  float metallic, roughness;
};
const std::vector<Base> kBases = {{"white_metal", Rgb(1.0f), 1.0f, 0.0f},
                                  {"white_metal_rough", Rgb(1.0f), 1.0f, 0.6f},
                                  {"black_dielectric", Rgb(0.0f), 0.0f, 0.0f},
                                  {"black_dielectric_rough", Rgb(0.0f), 0.0f, 0.5f}};

TEST(WhiteFurnace, clearcoat_never_returns_more_than_it_receives) {
  double worst = 0;
  for (const Base& b : kBases)
    for (float w : {0.5f, 1.0f})
      for (float r : {0.0f, 0.1f, 0.4f, 1.0f})
        expect_furnace([&] { return std::make_unique<GltfBSDF>(kFrame, b.color, b.metallic, b.roughness, 1.5f, 0.0f, coat(w, r)); },
                       std::string("clearcoat over ") + b.name, worst);
  std::printf("[ measured ] clearcoat: largest directional albedo %.4f, largest (albedo - 1) / se %.2f\n", worst, worst_z);
  worst_z = -1e9;
}

TEST(WhiteFurnace, sheen_never_returns_more_than_it_receives) {
  double worst = 0;
  for (const Base& b : kBases)
    for (float r : {0.0f, 0.2f, 0.5f, 0.8f, 1.0f})
      expect_furnace([&] { return std::make_unique<GltfBSDF>(kFrame, b.color, b.metallic, b.roughness, 1.5f, 0.0f, sheen(Rgb(1.0f), r)); },
                     std::string("sheen over ") + b.name, worst);
  // The sheen lobe alone: E(cos_o) as tabulated is the albedo the lobe has (a finer quadrature
  // here, over cos_i = u² so that grazing directions are dense).
  double largest_e = 0;
  for (float r : {0.07f, 0.3f, 0.7f, 1.0f}) {
    const CharlieSheen lobe(r);
    for (float c : {0.95f, 0.5f, 0.1f, 0.03f}) {
      const Vec3 wo = spherical(c, 0.0f);
      double sum = 0;
      constexpr int kN = 500;
      for (int i = 0; i < kN; ++i)
        for (int j = 0; j < kN; ++j) {
          const float u = (i + 0.5f) / kN, phi = (j + 0.5f) / kN * 2 * kPi;
          sum += lobe.eval(wo, spherical(u * u, phi)) * 2 * u;
        }
      const double e = sum * (1.0 / kN) * (2 * kPi / kN);
      largest_e = std::max(largest_e, e);
      EXPECT_NEAR(lobe.albedo(c), e, 0.01 * e + 1e-3) << "roughness " << r << " cos_o " << c;
    }
  }
  std::printf("[ measured ] Charlie lobe before its normalisation: largest albedo %.3f\n", largest_e);
  std::printf("[ measured ] sheen: largest directional albedo %.4f, largest (albedo - 1) / se %.2f\n", worst, worst_z);
  worst_z = -1e9;
}

TEST(WhiteFurnace, iridescence_never_returns_more_than_it_receives) {
  double worst = 0;
  for (const Base& b : kBases)
    for (float d : {100.0f, 300.0f, 800.0f})
      for (float ior : {1.3f, 2.0f})
        expect_furnace([&] { return std::make_unique<GltfBSDF>(kFrame, b.color, b.metallic, b.roughness, 1.5f, 0.0f, film(1.0f, d, ior)); },
                       std::string("iridescence over ") + b.name, worst);
  std::printf("[ measured ] iridescence: largest directional albedo %.4f, largest (albedo - 1) / se %.2f\n", worst, worst_z);
  worst_z = -1e9;
}

TEST(WhiteFurnace, all_layers_together_never_return_more_than_they_receive) {
  double worst = 0;
  GltfLayers::Factors f = film(0.8f, 350.0f, 1.6f);
  f.sheen_color = Rgb(0.9f, 0.7f, 1.0f);
  f.sheen_roughness = 0.4f;
  f.clearcoat = 0.8f;
  f.clearcoat_roughness = 0.2f;
  f.specular = 0.7f;
  f.specular_color = Rgb(1.5f, 1.0f, 0.5f);
  for (const Base& b : kBases)
    expect_furnace([&] { return std::make_unique<GltfBSDF>(kFrame, b.color, b.metallic, b.roughness, 1.5f, 0.0f, f); },
                   std::string("all layers over ") + b.name, worst);
  std::printf("[ measured ] all layers: largest directional albedo %.4f, largest (albedo - 1) / se %.2f\n", worst, worst_z);
  worst_z = -1e9;
  // For the record, the base these layers do not fix: Appendix B's white dielectric.
  for (float r : {0.0f, 0.5f}) {
    const GltfBSDF white(kFrame, Rgb(1.0f), 0.0f, r);
    for (float c : {1.0f, 0.1f}) {
      const Albedo a = directional_albedo(white, spherical(c, 0.4f), 40000, 5);
      std::printf("[ measured ] Appendix B white dielectric, roughness %.1f, cos_o %.1f: albedo %.3f\n", r, c, a.mean.y);
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Sampling: directions follow pdf() (chi², the sphere binned in theta and phi), each weight is
// eval / pdf, and the mean weight is the integral of eval (deterministic quadrature).

constexpr int kTheta = 24, kPhi = 48, kSamples = 200000;

double pdf_over_bin(const BSDF& bsdf, const Vec3& wo, int a, int b) {
  const auto pdf = [&](double x, double y, double z) { return bsdf.pdf(wo, kFrame.to_world(Vec3(float(x), float(y), float(z)))); };
  return durer::testing::pdf_over_sphere_cell(pdf, a, b, kTheta, kPhi);
}

struct Case {
  std::string name;
  Rgb base;
  float metallic, roughness, transmission;
  GltfLayers::Factors layers;
};

std::vector<Case> cases() {
  GltfLayers::Factors spec;
  spec.specular = 0.5f;
  spec.specular_color = Rgb(2.0f, 1.0f, 0.3f);
  GltfLayers::Factors all = film(0.7f, 420.0f, 1.4f);
  all.sheen_color = Rgb(0.6f, 0.3f, 0.8f);
  all.sheen_roughness = 0.6f;
  all.clearcoat = 1.0f;
  all.clearcoat_roughness = 0.3f;
  return {{"sheen_on_diffuse", Rgb(0.5f, 0.4f, 0.3f), 0.0f, 0.6f, 0.0f, sheen(Rgb(0.8f, 0.8f, 1.0f), 0.5f)},
          {"clearcoat_rough_on_metal", Rgb(0.9f, 0.5f, 0.2f), 1.0f, 0.7f, 0.0f, coat(1.0f, 0.25f)},
          {"clearcoat_smooth_on_rough_plastic", Rgb(0.2f, 0.5f, 0.8f), 0.0f, 0.6f, 0.0f, coat(0.8f, 0.0f)},
          {"iridescent_metal", Rgb(0.9f, 0.9f, 0.9f), 1.0f, 0.35f, 0.0f, film(1.0f, 500.0f, 1.5f)},
          {"iridescent_plastic", Rgb(0.1f, 0.1f, 0.1f), 0.0f, 0.4f, 0.0f, film(0.6f, 250.0f, 1.8f)},
          {"specular_colour_transmission", Rgb(0.7f, 0.8f, 0.9f), 0.0f, 0.5f, 0.4f, spec},
          {"all_layers", Rgb(0.6f, 0.5f, 0.4f), 0.3f, 0.5f, 0.0f, all}};
}

TEST(GltfLayerSampling, directions_follow_pdf_and_mean_weight_is_the_integral_of_eval) {
  const std::vector<Case> all = cases();
  const double significance = 1.0 - std::pow(1.0 - 0.01, 1.0 / (2.0 * all.size()));
  for (const Case& c : all)
    for (float cos_o : {0.85f, 0.2f}) {
      const GltfBSDF bsdf(kFrame, c.base, c.metallic, c.roughness, 1.5f, c.transmission, c.layers);
      const Vec3 wo = kFrame.to_world(spherical(cos_o, 0.3f));
      testing::SampledCells cells = testing::sample_into_cells(bsdf, kFrame, wo, kSamples, Pcg32(1234 + uint64_t(cos_o * 100), 5), kTheta, kPhi);
      std::vector<double>& observed = cells.observed;
      std::vector<double> expected(kTheta * kPhi + 1, 0.0);
      const auto& inconsistent = cells.inconsistent;
      const auto& weight_sum = cells.weight_sum;
      const auto& delta_sum = cells.delta_sum;
      // Expected counts, and the integral of eval over the sphere by the same quadrature.
      double covered = 0;
      for (int a = 0; a < kTheta; ++a)
        for (int b = 0; b < kPhi; ++b) {
          const double mass = pdf_over_bin(bsdf, wo, a, b);
          expected[size_t(a * kPhi + b)] = mass * kSamples;
          covered += mass;
        }
      const Rgb integral = testing::eval_over_sphere(bsdf, kFrame, wo, 600);
      expected.back() = std::max(0.0, (1.0 - covered) * kSamples);
      const testing::Chi2 chi2 = testing::pooled_chi2(observed, expected);
      EXPECT_EQ(inconsistent, 0) << c.name;
      EXPECT_GT(chi2.p_value, significance) << c.name << " cos_o " << cos_o << " chi2 " << chi2.statistic << " dof " << chi2.dof;
      // The non-delta part of the mean weight against the quadrature of eval: within 1%
      // (the quadrature's own error on these lobes, alpha >= 0.0625, is below that).
      const Rgb mean = weight_sum / float(kSamples);
      for (int k = 0; k < 3; ++k)
        EXPECT_NEAR(mean[k], integral[k], 0.01f * integral[k] + 2e-3f) << c.name << " cos_o " << cos_o << " channel " << k;
      std::printf("[ measured ] %s cos_o %.2f: chi2 %.0f dof %d p %.3f; mean weight %.4f vs integral %.4f (+ delta %.4f)\n",
                  c.name.c_str(), cos_o, chi2.statistic, chi2.dof, chi2.p_value, mean.y, integral.y,
                  delta_sum.y / kSamples);
    }
}

TEST(GltfLayers, default_factors_leave_the_base_unchanged_and_extensions_modulate_its_fresnel) {
  const Rgb c(0.8f, 0.4f, 0.1f);
  const GltfBSDF plain(kFrame, c, 0.3f, 0.5f), layered(kFrame, c, 0.3f, 0.5f, 1.5f, 0.0f, GltfLayers::Factors{});
  const Vec3 wo = kFrame.to_world(spherical(0.7f, 0.3f)), wi = kFrame.to_world(spherical(0.5f, 2.5f));
  EXPECT_EQ(plain.eval(wo, wi), layered.eval(wo, wi));
  EXPECT_EQ(plain.pdf(wo, wi), layered.pdf(wo, wi));
  // KHR_materials_specular: F0 = min(0.04 colour, 1), F90 = 1, the diffuse under (1 − s max F).
  GltfLayers::Factors spec;
  spec.specular = 0.5f;
  spec.specular_color = Rgb(2.0f, 1.0f, 0.0f);
  const GltfBSDF specular(kFrame, c, 0.0f, 0.5f, 1.5f, 0.0f, spec);
  const float cos_h = 0.6f, w5 = std::pow(1 - cos_h, 5.0f);
  const Rgb f = specular.dielectric_fresnel(cos_h);
  EXPECT_NEAR(f.x, 0.08f + 0.92f * w5, 1e-6f);
  EXPECT_NEAR(f.y, 0.04f + 0.96f * w5, 1e-6f);
  EXPECT_NEAR(f.z, w5, 1e-6f);
  // Iridescence 0.5: halfway between Schlick's and the film's reflectance.
  const GltfBSDF iridescent(kFrame, c, 0.0f, 0.5f, 1.5f, 0.0f, film(0.5f, 300.0f, 1.3f));
  float eta3[ThinFilmQuadrature::kSamples];
  for (float& e : eta3) e = 1.5f;
  const Rgb expected = (Rgb(0.04f + 0.96f * w5) + thin_film_rgb(cos_h, 1.3f, eta3, 300.0f)) * 0.5f;
  const Rgb got = iridescent.dielectric_fresnel(cos_h);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(got[k], expected[k], 1e-6f);
  // Unlit: nothing at all.
  GltfLayers::Factors unlit;
  unlit.unlit = true;
  const GltfBSDF none(kFrame, c, 0.0f, 0.5f, 1.5f, 0.0f, unlit);
  EXPECT_EQ(none.lobes(), 0);
  EXPECT_EQ(none.eval(wo, wi), Rgb(0.0f));
  EXPECT_FALSE(none.sample(wo, 0.5f, 0.5f, 0.5f).has_value());
}

// ---------------------------------------------------------------------------------------------
// The reader and whole renders

template <typename T>
void append(std::string& buffer, T value) {
  buffer.append(reinterpret_cast<const char*>(&value), sizeof value);
}

// A mesh of `positions` and `indices` with material 0 of `materials`, in one node; `extra`
// merged into the document (images, textures, samplers).
json mesh_document(const std::vector<Vec3>& positions, const std::vector<uint32_t>& indices, const json& materials) {
  std::string buffer;
  for (const Vec3& p : positions) append(buffer, p.x), append(buffer, p.y), append(buffer, p.z);
  const size_t index_offset = buffer.size();
  for (uint32_t i : indices) append(buffer, i);
  json doc;
  doc["asset"] = {{"version", "2.0"}};
  doc["buffers"] = json::array({{{"byteLength", buffer.size()}, {"uri", "data:application/octet-stream;base64," + durer::testing::base64(buffer)}}});
  doc["bufferViews"] = json::array({{{"buffer", 0}, {"byteOffset", 0}, {"byteLength", index_offset}},
                                     {{"buffer", 0}, {"byteOffset", index_offset}, {"byteLength", buffer.size() - index_offset}}});
  doc["accessors"] = json::array({{{"bufferView", 0}, {"componentType", 5126}, {"count", positions.size()}, {"type", "VEC3"}},
                                   {{"bufferView", 1}, {"componentType", 5125}, {"count", indices.size()}, {"type", "SCALAR"}}});
  doc["meshes"] = json::array({{{"primitives", json::array({{{"attributes", {{"POSITION", 0}}}, {"indices", 1}, {"material", 0}}})}}});
  doc["materials"] = materials;
  doc["nodes"] = json::array({{{"mesh", 0}}});
  doc["scenes"] = json::array({{{"nodes", {0}}}});
  doc["scene"] = 0;
  return doc;
}

json cube_document(const json& materials) {
  std::vector<Vec3> p;
  for (int i = 0; i < 8; ++i) p.push_back(Vec3(i & 1 ? 0.5f : -0.5f, i & 2 ? 0.5f : -0.5f, i & 4 ? 0.5f : -0.5f));
  const std::vector<uint32_t> faces = {0, 2, 3, 0, 3, 1, 4, 5, 7, 4, 7, 6, 0, 1, 5, 0, 5, 4,
                                       2, 6, 7, 2, 7, 3, 0, 4, 6, 0, 6, 2, 1, 3, 7, 1, 7, 5};
  return mesh_document(p, faces, materials);
}

json quad_document(const json& materials) {
  return mesh_document({{-1, -1, 0}, {1, -1, 0}, {1, 1, 0}, {-1, 1, 0}}, {0, 1, 2, 0, 2, 3}, materials);
}

// A 1×1 PNG of (255, 0, 0): as a metallic-roughness texture, roughness 0 and metallic 0.
constexpr const char* kRedPixel =
    "data:image/png;base64,iVBORw0KGgoAAAANSUhEUgAAAAEAAAABCAIAAACQd1PeAAAADElEQVR4nGP4z8AAAAMBAQDJ/pLvAAAAAElFTkSuQmCC";
// A 1×1 white PNG.
constexpr const char* kWhitePixel =
    "data:image/png;base64,iVBORw0KGgoAAAANSUhEUgAAAAEAAAABCAIAAACQd1PeAAAADElEQVR4nGP4//8/AAX+Av4N70a4AAAAAElFTkSuQmCC";

void add_image(json& doc, const char* uri) {
  if (!doc.contains("images")) doc["images"] = json::array();
  doc["images"].push_back({{"uri", uri}});
  if (!doc.contains("textures")) doc["textures"] = json::array();
  doc["textures"].push_back({{"source", doc["images"].size() - 1}});
}

std::string write_document(const json& doc, const std::string& tag) {
  const std::string dir = testing::temporary_folder(tag);
  const std::string path = (fs::path(dir) / (tag + ".gltf")).string();
  std::ofstream(path) << doc.dump(2);
  return path;
}

Ray ray_from(Vec3 origin, Vec3 direction) {
  Ray ray;
  ray.origin = origin;
  ray.direction = direction;
  return ray;
}

Rgb whitted_radiance(const Scene& scene, const Ray& ray) {
  const auto intersector = make_embree_intersector(scene);
  WhittedOptions options = WhittedOptions::from(scene.settings);
  options.max_depth = 16;
  const WhittedIntegrator integrator(scene, *intersector, options);
  SampleContext context{Pcg32::for_sample(7, 0, 0), {}, 0.0f};
  return integrator.radiance(ray, context);
}

template <class Integrator>
Rgb path_radiance(const Scene& scene, const Ray& ray, int samples) {
  const auto intersector = make_embree_intersector(scene);
  PathOptions options = PathOptions::from(scene.settings);
  const Integrator integrator(scene, *intersector, options);
  Rgb sum(0.0f);
  for (int i = 0; i < samples; ++i) {
    SampleContext context{Pcg32::for_sample(11, uint32_t(i), 0), {}, 0.0f};
    sum += integrator.radiance(ray, context);
  }
  return sum / float(samples);
}

TEST(GltfLayersReader, every_extension_reads_into_the_materials_layers) {
  json doc = quad_document(json::array({{{"pbrMetallicRoughness", {{"metallicFactor", 0}}},
                                         {"extensions",
                                          {{"KHR_materials_clearcoat", {{"clearcoatFactor", 0.7}, {"clearcoatRoughnessFactor", 0.2}, {"clearcoatTexture", {{"index", 0}}}}},
                                           {"KHR_materials_sheen", {{"sheenColorFactor", {0.1, 0.2, 0.3}}, {"sheenRoughnessFactor", 0.4}}},
                                           {"KHR_materials_specular", {{"specularFactor", 0.5}, {"specularColorFactor", {1.5, 1, 0.5}}}},
                                           {"KHR_materials_iridescence",
                                            {{"iridescenceFactor", 0.9}, {"iridescenceIor", 1.6}, {"iridescenceThicknessMinimum", 120},
                                             {"iridescenceThicknessMaximum", 520}, {"iridescenceThicknessTexture", {{"index", 0}}}}}}}}}));
  add_image(doc, kWhitePixel);
  doc["extensionsUsed"] = {"KHR_materials_clearcoat", "KHR_materials_sheen", "KHR_materials_specular", "KHR_materials_iridescence"};
  doc["extensionsRequired"] = doc["extensionsUsed"];
  const Scene scene = read_gltf_file(write_document(doc, "layers"));
  const GltfLayers& l = scene.materials[0].layers;
  EXPECT_FLOAT_EQ(l.factors.clearcoat, 0.7f);
  EXPECT_FLOAT_EQ(l.factors.clearcoat_roughness, 0.2f);
  EXPECT_TRUE(l.clearcoat_texture != nullptr);
  EXPECT_EQ(l.factors.sheen_color, Rgb(0.1f, 0.2f, 0.3f));
  EXPECT_FLOAT_EQ(l.factors.sheen_roughness, 0.4f);
  EXPECT_FLOAT_EQ(l.factors.specular, 0.5f);
  EXPECT_EQ(l.factors.specular_color, Rgb(1.5f, 1.0f, 0.5f));
  EXPECT_FLOAT_EQ(l.factors.iridescence, 0.9f);
  EXPECT_FLOAT_EQ(l.factors.iridescence_ior, 1.6f);
  EXPECT_FLOAT_EQ(l.factors.iridescence_thickness_min, 120.0f);
  EXPECT_FLOAT_EQ(l.factors.iridescence_thickness_max, 520.0f);
  // At a hit, the white texture's G puts the thickness at the maximum, its R keeps the coat.
  const Material at = scene.materials[0].at(0.5f, 0.5f);
  EXPECT_FLOAT_EQ(at.layers.factors.iridescence_thickness, 520.0f);
  EXPECT_FLOAT_EQ(at.layers.factors.clearcoat, 0.7f);
}

TEST(GltfLayersReader, a_malformed_value_is_an_error_naming_the_file_and_the_key) {
  const json bad = quad_document(json::array({{{"name", "cloth"}, {"extensions", {{"KHR_materials_sheen", {{"sheenRoughnessFactor", "rough"}}}}}}}));
  const std::string path = write_document(bad, "bad_sheen");
  try {
    read_gltf_file(path);
    FAIL() << "no error";
  } catch (const SceneError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(path), std::string::npos) << what;
    EXPECT_NE(what.find("KHR_materials_sheen.sheenRoughnessFactor"), std::string::npos) << what;
    EXPECT_NE(what.find("cloth"), std::string::npos) << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
  }
  const json range = quad_document(json::array({{{"extensions", {{"KHR_materials_clearcoat", {{"clearcoatFactor", 1.5}}}}}}}));
  EXPECT_THROW(read_gltf_file(write_document(range, "bad_coat")), SceneError);
}

// KHR_materials_unlit: a camera ray sees the base colour (factor times texture) exactly, with
// either integrator, whatever lights the scene.
TEST(GltfUnlit, renders_its_base_colour_exactly) {
  json doc = quad_document(json::array({{{"pbrMetallicRoughness", {{"baseColorFactor", {0.2, 0.5, 0.8, 1.0}}, {"baseColorTexture", {{"index", 0}}}}},
                                         {"extensions", {{"KHR_materials_unlit", json::object()}}}}}));
  add_image(doc, kWhitePixel);
  doc["extensionsUsed"] = {"KHR_materials_unlit"};
  doc["extensionsRequired"] = {"KHR_materials_unlit"};
  const Scene scene = read_gltf_file(write_document(doc, "unlit"));
  const Ray ray = ray_from(Vec3(0.2f, 0.1f, 3), Vec3(0, 0, -1));
  for (const Rgb& l : {whitted_radiance(scene, ray), path_radiance<PathIntegrator>(scene, ray, 16)}) {
    EXPECT_FLOAT_EQ(l.x, 0.2f);
    EXPECT_FLOAT_EQ(l.y, 0.5f);
    EXPECT_FLOAT_EQ(l.z, 0.8f);
  }
}

// A glass cube (transmission + KHR_materials_volume) whose metallic comes from a texture:
// metallicFactor left at its default 1, the texture's blue 0 makes it glass at every texel,
// and Beer–Lambert through the cube must be as without the texture (ior 1: no Fresnel loss;
// the background 0.5 arrives times attenuationColor).
TEST(GltfVolume, absorption_is_kept_when_metallic_comes_from_a_texture) {
  for (bool textured : {false, true}) {
    json pbr = {{"baseColorFactor", {1, 1, 1, 1}}, {"roughnessFactor", 0}};
    if (textured)
      pbr["metallicRoughnessTexture"] = {{"index", 0}};
    else
      pbr["metallicFactor"] = 0;
    json doc = cube_document(json::array({{{"pbrMetallicRoughness", pbr},
                                           {"extensions",
                                            {{"KHR_materials_transmission", {{"transmissionFactor", 1}}},
                                             {"KHR_materials_ior", {{"ior", 1.0}}},
                                             {"KHR_materials_volume",
                                              {{"thicknessFactor", 1}, {"attenuationColor", {0.5, 0.25, 1.0}}, {"attenuationDistance", 1}}}}}}}));
    if (textured) add_image(doc, kRedPixel);
    const Scene scene = read_gltf_file(write_document(doc, textured ? "glass_textured" : "glass_plain"));
    EXPECT_FALSE(scene.materials[0].thin_walled) << textured;
    EXPECT_NEAR(scene.materials[0].absorption.x, std::log(2.0f), 1e-5f) << textured;
    const Ray ray = ray_from(Vec3(0.1f, 0.05f, 5), Vec3(0, 0, -1));
    const Rgb w = whitted_radiance(scene, ray);
    EXPECT_NEAR(w.x, 0.5 * 0.5, 1e-5) << textured;
    EXPECT_NEAR(w.y, 0.5 * 0.25, 1e-5) << textured;
    EXPECT_NEAR(w.z, 0.5, 1e-5) << textured;
    const Rgb p = path_radiance<PathIntegrator>(scene, ray, 8);
    EXPECT_NEAR(p.x, 0.5 * 0.5, 1e-4) << textured;
    EXPECT_NEAR(p.y, 0.5 * 0.25, 1e-4) << textured;
  }
}

}  // namespace
}  // namespace durer

namespace durer {
namespace {

// In the spectral path integrator an iridescent surface reflects the film's Airy reflectance
// at each sampled wavelength exactly: a smooth film over a black dielectric is a mirror of
// reflectance R(lambda, cos theta_o), and a rough one's eval is R(lambda, V·H) D G2 / (4 cos_o).
TEST(ThinFilmSpectral, each_wavelength_gets_the_airy_reflectance_of_the_film) {
  const GltfLayers::Factors f = film(1.0f, 380.0f, 1.35f);
  const GltfBSDF smooth(kFrame, Rgb(0.0f), 0.0f, 0.0f, 1.6f, 0.0f, f);
  const GltfBSDF rough(kFrame, Rgb(0.0f), 0.0f, 0.4f, 1.6f, 0.0f, f);
  const TrowbridgeReitz ggx(0.16f);
  double worst = 0;
  for (float u : {0.05f, 0.3f, 0.55f, 0.8f}) {
    const SpectralLanes lanes(SampledWavelengths::sample(u));
    for (float c : {1.0f, 0.6f, 0.2f}) {
      const Vec3 wo_l = spherical(c, 0.3f), wo = kFrame.to_world(wo_l);
      // The mirror, drawn by sample() (uc picks its only lobe).
      const auto s = smooth.sample(wo, 0.5f, 0.5f, 0.5f);
      ASSERT_TRUE(s && s->is_specular());
      const SampledSpectrum weight = lanes.bsdf_weight(smooth, wo, *s);
      // A rough pair.
      const Vec3 wi_l = spherical(0.7f, 2.9f), wi = kFrame.to_world(wi_l);
      const Vec3 h = normalize(wo_l + wi_l);
      const SampledSpectrum value = lanes.bsdf_value(rough, wo, wi, rough.eval(wo, wi));
      for (int k = 0; k < kSpectrumLanes; ++k) {
        const double l = lanes.wavelengths.lambda[size_t(k)];
        const double mirror = transfer_matrix_reflectance(c, 1.35, 1.6, 380, l);
        EXPECT_NEAR(weight[k] * s->pdf, mirror, 1e-4) << "lambda " << l << " cos " << c;
        const double expected = transfer_matrix_reflectance(dot(wo_l, h), 1.35, 1.6, 380, l) * ggx.D(h) *
                                ggx.G2(wo_l, wi_l) / (4 * wo_l.z);
        EXPECT_NEAR(value[k], expected, 1e-4 * expected + 1e-6) << "lambda " << l << " cos " << c;
        worst = std::max(worst, std::fabs(weight[k] * s->pdf - mirror));
      }
    }
  }
  std::printf("[ measured ] spectral mirror of a film vs transfer matrix: largest difference %.2e\n", worst);
  // Without a film the BSDF has no spectral values of its own.
  const GltfBSDF plain(kFrame, Rgb(0.5f), 0.0f, 0.4f);
  float out[kSpectrumLanes];
  const float lambda[kSpectrumLanes] = {400, 500, 600, 700};
  EXPECT_FALSE(plain.eval_spectral(kFrame.to_world(spherical(0.5f, 0)), kFrame.to_world(spherical(0.5f, 3)), lambda,
                                   kSpectrumLanes, out));
}

}  // namespace
}  // namespace durer

namespace durer {
namespace {

// End to end: a smooth iridescent quad over a black dielectric mirrors the uniform background.
// The RGB path integrator returns the film's RGB reflectance times it; the spectral one,
// which evaluates the film at each sampled wavelength, converges to the same colour (the RGB
// film is that spectrum's projection), to within its Monte Carlo error.
TEST(ThinFilmSpectral, rgb_and_spectral_path_tracing_agree_on_a_film_mirror) {
  json doc = quad_document(json::array({{{"pbrMetallicRoughness", {{"baseColorFactor", {0, 0, 0, 1}}, {"metallicFactor", 0}, {"roughnessFactor", 0}}},
                                         {"extensions",
                                          {{"KHR_materials_ior", {{"ior", 1.6}}},
                                           {"KHR_materials_iridescence",
                                            {{"iridescenceFactor", 1.0}, {"iridescenceIor", 1.35}, {"iridescenceThicknessMaximum", 380}}}}}}}));
  doc["extensionsUsed"] = {"KHR_materials_ior", "KHR_materials_iridescence"};
  const Scene scene = read_gltf_file(write_document(doc, "film_mirror"));
  const Ray ray = ray_from(Vec3(0, -2, 2), normalize(Vec3(0, 1, -1)));
  const Rgb rgb = path_radiance<PathIntegrator>(scene, ray, 4);
  // The background itself, along a ray that misses the quad.
  const Rgb background = path_radiance<PathIntegrator>(scene, ray_from(Vec3(0, -2, 2), Vec3(0, -1, 0)), 1);
  float eta3[ThinFilmQuadrature::kSamples];
  for (float& e : eta3) e = 1.6f;
  const Rgb film = thin_film_rgb(std::sqrt(0.5f), 1.35f, eta3, 380.0f);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(rgb[k], film[k] * background[k], 1e-5f) << k;
  constexpr int kN = 40000;
  const auto intersector = make_embree_intersector(scene);
  const SpectralPathIntegrator spectral(scene, *intersector, PathOptions::from(scene.settings));
  Rgb sum(0.0f), sum2(0.0f);
  for (int i = 0; i < kN; ++i) {
    SampleContext context{Pcg32::for_sample(3, uint32_t(i), 0), {}, 0.0f};
    const Rgb l = spectral.radiance(ray, context);
    sum += l;
    sum2 += l * l;
  }
  const Rgb mean = sum / float(kN);
  for (int k = 0; k < 3; ++k) {
    const float se = std::sqrt(std::max(0.0f, sum2[k] / kN - mean[k] * mean[k]) / kN);
    EXPECT_NEAR(mean[k], rgb[k], 4 * se + 2e-3f * rgb[k]) << "channel " << k << " se " << se;
    std::printf("[ measured ] film mirror channel %d: RGB %.5f, spectral %.5f ± %.5f\n", k, rgb[k], mean[k], se);
  }
}

}  // namespace
}  // namespace durer
