// Tests of the GGX microfacet distribution (shading/microfacet.h) and the physically based
// BSDFs built on it (shading/bsdfs.h): sampling follows pdf() by a chi² test, pdf() and the
// sample weights agree with eval(), the distributions are normalised (the weak white furnace),
// energy is conserved where physics says it is and its single-scattering loss is measured
// where it is not, the BSDFs are reciprocal, and they match closed forms.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <memory>
#include <ostream>
#include <string>
#include <vector>

#include "renderer/random.h"
#include "renderer/sampling.h"
#include "shading/bsdfs.h"
#include "shading/microfacet.h"
#include "shading/optics.h"
#include "tests/chi2.h"

namespace durer {
namespace {

using testing::chi2_p_value;

// The BSDFs are built on a tilted frame, so that the tests also see the world <-> local
// mapping; directions are given and binned in that frame's local coordinates.
const Frame kFrame = Frame::from_normal(normalize(Vec3(0.3f, -0.5f, 0.8f)));

Vec3 spherical(float cos_theta, float phi) {
  const float sin_theta = std::sqrt(std::max(0.0f, 1.0f - cos_theta * cos_theta));
  return {sin_theta * std::cos(phi), sin_theta * std::sin(phi), cos_theta};
}

// A local direction of the given cos theta at azimuth 0.3 rad (off the tangent axes, so that
// an anisotropic lobe is seen obliquely).
Vec3 local_wo(float cos_theta) { return spherical(cos_theta, 0.3f); }

// ---------------------------------------------------------------------------------------------
// Statistics

TEST(Chi2Statistics, upper_tail_matches_tabulated_quantiles) {
  // Tabulated: P(chi²_10 > 23.209) = 0.01, P(chi²_1 > 6.635) = 0.01, P(chi²_100 > 135.807) = 0.01.
  EXPECT_NEAR(chi2_p_value(23.209, 10), 0.01, 1e-5);
  EXPECT_NEAR(chi2_p_value(6.635, 1), 0.01, 1e-5);
  EXPECT_NEAR(chi2_p_value(135.807, 100), 0.01, 1e-5);
  EXPECT_NEAR(chi2_p_value(2.0, 2), std::exp(-1.0), 1e-12);  // dof 2: exp(-x/2)
}

// Adaptive Simpson quadrature of f over [a, b] to absolute tolerance eps (Lyness 1969).
double simpson_step(const std::function<double(double)>& f, double a, double b, double fa, double fm, double fb,
                    double whole, double eps, int depth) {
  const double m = 0.5 * (a + b), lm = 0.5 * (a + m), rm = 0.5 * (m + b);
  const double flm = f(lm), frm = f(rm);
  const double left = (m - a) / 6 * (fa + 4 * flm + fm), right = (b - m) / 6 * (fm + 4 * frm + fb);
  const double delta = left + right - whole;
  if (depth <= 0 || std::fabs(delta) <= 15 * eps) return left + right + delta / 15;
  return simpson_step(f, a, m, fa, flm, fm, left, eps / 2, depth - 1) +
         simpson_step(f, m, b, fm, frm, fb, right, eps / 2, depth - 1);
}
double integrate(const std::function<double(double)>& f, double a, double b, double eps, int depth = 8) {
  const double fa = f(a), fb = f(b), fm = f(0.5 * (a + b));
  return simpson_step(f, a, b, fa, fm, fb, (b - a) / 6 * (fa + 4 * fm + fb), eps, depth);
}

// ---------------------------------------------------------------------------------------------
// The chi² test of sampling, in the manner of pbrt-v4's bsdfs_test.cpp and Mitsuba's
// ChiSquareTest: the sphere binned in (theta, phi) of the local frame, each bin's expected count
// the pdf integrated over it (adaptive Simpson), bins expecting fewer than 5 pooled into one,
// and one more bin for the samples that are delta lobes or none at all, expected to hold the
// mass that pdf() does not cover.

constexpr int kThetaBins = 32, kPhiBins = 64, kChi2Samples = 200000;

struct SamplingReport {
  double chi2 = 0, p_value = 1;
  int dof = 0;
  int inconsistent = 0;  // samples whose pdf or weight disagrees with pdf() and eval()
  int nonfinite = 0;
  std::string first_inconsistency;
};

SamplingReport test_sampling(const BSDF& bsdf, const Vec3& wo_local, uint64_t seed) {
  const Vec3 wo = kFrame.to_world(wo_local);
  std::vector<double> observed(kThetaBins * kPhiBins, 0.0);
  double not_in_pdf = 0;  // delta lobes and failed samples
  SamplingReport r;
  Pcg32 rng(seed, 1);
  for (int i = 0; i < kChi2Samples; ++i) {
    const float uc = rng.next_float(), u1 = rng.next_float(), u2 = rng.next_float();
    const auto s = bsdf.sample(wo, uc, u1, u2);
    if (!s || s->is_specular()) {
      not_in_pdf += 1;
      if (s && (!is_finite(s->weight) || !(s->pdf > 0))) ++r.nonfinite;
      continue;
    }
    if (!is_finite(s->wi) || !is_finite(s->weight) || !std::isfinite(s->pdf)) {
      ++r.nonfinite;
      continue;
    }
    const float p = bsdf.pdf(wo, s->wi);
    const Rgb expected_weight = bsdf.eval(wo, s->wi) / p;
    // Relative tolerances, with absolute floors far below what a render could notice.
    const bool pdf_ok = std::fabs(p - s->pdf) <= 1e-3f * s->pdf + 1e-6f;
    const bool weight_ok = max_abs_component(expected_weight - s->weight) <= 1e-3f * max_abs_component(s->weight) + 1e-5f;
    if (!pdf_ok || !weight_ok) {
      if (r.inconsistent++ == 0)
        r.first_inconsistency = "sample pdf " + std::to_string(s->pdf) + " pdf() " + std::to_string(p) +
                                " weight.y " + std::to_string(s->weight.y) + " eval/pdf " +
                                std::to_string(expected_weight.y);
    }
    const Vec3 w = kFrame.to_local(s->wi);
    const float theta = std::acos(std::clamp(w.z, -1.0f, 1.0f));
    float phi = std::atan2(w.y, w.x);
    if (phi < 0) phi += 2 * kPi;
    const int a = std::min(kThetaBins - 1, int(theta / kPi * kThetaBins));
    const int b = std::min(kPhiBins - 1, int(phi / (2 * kPi) * kPhiBins));
    observed[size_t(a) * kPhiBins + size_t(b)] += 1;
  }
  // Expected counts: N times the pdf integrated over each bin, dw = sin theta dtheta dphi.
  std::vector<double> expected(observed.size());
  const double dtheta = kPi / kThetaBins, dphi = 2 * kPi / kPhiBins;
  double covered = 0;
  for (int a = 0; a < kThetaBins; ++a)
    for (int b = 0; b < kPhiBins; ++b) {
      const double t0 = a * dtheta, p0 = b * dphi;
      const auto over_phi = [&](double theta) {
        const auto f = [&](double phi) {
          const Vec3 wi(float(std::sin(theta) * std::cos(phi)), float(std::sin(theta) * std::sin(phi)),
                        float(std::cos(theta)));
          return double(bsdf.pdf(wo, kFrame.to_world(wi))) * std::sin(theta);
        };
        return integrate(f, p0, p0 + dphi, 1e-6, 5);
      };
      const double mass = integrate(over_phi, t0, t0 + dtheta, 1e-6, 5);
      expected[size_t(a) * kPhiBins + size_t(b)] = mass * kChi2Samples;
      covered += mass;
    }
  observed.push_back(not_in_pdf);
  expected.push_back(std::max(0.0, (1.0 - covered) * kChi2Samples));
  const testing::Chi2 chi2 = testing::pooled_chi2(observed, expected);
  r.chi2 = chi2.statistic;
  r.dof = chi2.dof;
  r.p_value = chi2.p_value;
  return r;
}

struct SamplingCase {
  std::string name;
  std::function<std::unique_ptr<BSDF>()> make;
  float cos_theta_o;
};

// gtest prints a case by its name, not its bytes.
void PrintTo(const SamplingCase& c, std::ostream* os) { *os << c.name; }

std::string case_name(const std::string& bsdf, float cos_o) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "_cos_o_%s%03d", cos_o < 0 ? "minus_" : "", int(std::lround(std::fabs(cos_o) * 100)));
  std::string n = bsdf + buffer;
  for (char& c : n)
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  return n;
}

const ConductorFresnel kGold = ConductorFresnel::complex_index({0.143f, 0.374f, 1.442f}, {3.983f, 2.385f, 1.603f});

std::vector<SamplingCase> sampling_cases() {
  std::vector<SamplingCase> cases;
  const auto add = [&](const std::string& name, std::vector<float> cos_os, std::function<std::unique_ptr<BSDF>()> make) {
    for (float c : cos_os) cases.push_back({case_name(name, c), make, c});
  };
  add("lambert", {0.9f, 0.1f}, [] { return std::make_unique<LambertBSDF>(kFrame, Rgb(0.8f, 0.5f, 0.2f)); });
  const std::vector<float> reflect_wo = {0.95f, 0.5f, 0.1f, 0.02f};
  for (float alpha : {0.05f, 0.2f, 0.5f, 1.0f})
    add("conductor_gold_alpha_" + std::to_string(int(alpha * 100)), reflect_wo,
        [alpha] { return std::make_unique<ConductorBSDF>(kFrame, alpha, alpha, kGold); });
  add("conductor_schlick_anisotropic_5_40", reflect_wo, [] {
    return std::make_unique<ConductorBSDF>(kFrame, 0.05f, 0.4f, ConductorFresnel::schlick({0.9f, 0.6f, 0.3f}));
  });
  // Glass (eta 1.5) seen from outside and from inside, where past 41.8° most light is
  // internally reflected; and an air bubble in water (eta 1 / 1.33).
  const std::vector<float> dielectric_wo = {0.9f, 0.3f, 0.05f, -0.8f, -0.3f};
  for (float alpha : {0.05f, 0.2f, 0.5f, 1.0f})
    add("dielectric_alpha_" + std::to_string(int(alpha * 100)), dielectric_wo,
        [alpha] { return std::make_unique<DielectricBSDF>(kFrame, 1.5f, alpha); });
  // With multiple-scattering compensation: the same sampling, the weight scaled with eval.
  add("conductor_gold_compensated_alpha_70", reflect_wo,
      [] { return std::make_unique<ConductorBSDF>(kFrame, 0.7f, 0.7f, kGold, true); });
  add("dielectric_compensated_alpha_60", dielectric_wo, [] {
    return std::make_unique<DielectricBSDF>(kFrame, 1.5f, 0.6f, Rgb(1.0f), false, Transport::Radiance, true);
  });
  add("dielectric_bubble_alpha_30", {0.7f, -0.6f},
      [] { return std::make_unique<DielectricBSDF>(kFrame, 1.0f / 1.33f, 0.3f, Rgb(0.9f, 0.8f, 0.7f)); });
  const std::vector<float> gltf_wo = {0.8f, 0.1f};
  add("gltf_plastic_r50", gltf_wo, [] { return std::make_unique<GltfBSDF>(kFrame, Rgb(0.7f, 0.2f, 0.1f), 0.0f, 0.5f); });
  add("gltf_metal_r30", gltf_wo, [] { return std::make_unique<GltfBSDF>(kFrame, Rgb(0.9f, 0.7f, 0.3f), 1.0f, 0.3f); });
  add("gltf_mixed_r80_transmission_50", gltf_wo,
      [] { return std::make_unique<GltfBSDF>(kFrame, Rgb(0.5f, 0.6f, 0.7f), 0.5f, 0.8f, 1.45f, 0.5f); });
  add("gltf_glass_r20_transmission_100", gltf_wo,
      [] { return std::make_unique<GltfBSDF>(kFrame, Rgb(0.9f, 0.9f, 0.9f), 0.0f, 0.2f, 1.5f, 1.0f); });
  // Roughness 0: the diffuse lobe sampled beside a delta mirror and delta transmission.
  add("gltf_smooth_plastic_transmission_30", gltf_wo,
      [] { return std::make_unique<GltfBSDF>(kFrame, Rgb(0.6f, 0.6f, 0.2f), 0.0f, 0.0f, 1.5f, 0.3f); });
  return cases;
}

// Šidák's correction: with M tests each at significance 1 − (1 − 0.01)^(1/M), a correct
// implementation fails any of them with probability 1%. (At the fixed seeds it passes or fails
// for good.)
double per_test_significance() { return 1.0 - std::pow(1.0 - 0.01, 1.0 / double(sampling_cases().size())); }

// A seed per case that does not depend on the standard library (FNV-1a).
uint64_t fnv1a(const std::string& s) {
  uint64_t h = 14695981039346656037ull;
  for (unsigned char c : s) h = (h ^ c) * 1099511628211ull;
  return h;
}

class BSDFSampling : public ::testing::TestWithParam<SamplingCase> {};

TEST_P(BSDFSampling, sampled_directions_follow_pdf_and_weights_are_eval_over_pdf) {
  const SamplingCase& c = GetParam();
  const auto bsdf = c.make();
  const SamplingReport r = test_sampling(*bsdf, local_wo(c.cos_theta_o), fnv1a(c.name));
  EXPECT_EQ(r.nonfinite, 0);
  EXPECT_EQ(r.inconsistent, 0) << r.first_inconsistency;
  EXPECT_GT(r.p_value, per_test_significance()) << "chi2 " << r.chi2 << " dof " << r.dof;
}

INSTANTIATE_TEST_SUITE_P(AllBSDFs, BSDFSampling, ::testing::ValuesIn(sampling_cases()),
                         [](const ::testing::TestParamInfo<SamplingCase>& info) { return info.param.name; });

// The chi² test has power: a sampler of alpha 0.5 measured against the pdf of alpha 0.56 fails.
class MismatchedBSDF final : public BSDF {
 public:
  MismatchedBSDF(const BSDF& sampler, const BSDF& density) : sampler_(sampler), density_(density) {}
  uint8_t lobes() const override { return sampler_.lobes(); }
  Rgb eval(const Vec3& wo, const Vec3& wi, uint8_t which) const override { return density_.eval(wo, wi, which); }
  std::optional<BSDFSample> sample(const Vec3& wo, float uc, float u1, float u2) const override {
    auto s = sampler_.sample(wo, uc, u1, u2);
    if (s) s->pdf = density_.pdf(wo, s->wi), s->weight = density_.eval(wo, s->wi) / s->pdf;
    return s;
  }
  float pdf(const Vec3& wo, const Vec3& wi) const override { return density_.pdf(wo, wi); }

 private:
  const BSDF& sampler_;
  const BSDF& density_;
};

TEST(BSDFSamplingTest, chi2_rejects_a_sampler_of_slightly_different_roughness) {
  const ConductorBSDF drawn(kFrame, 0.5f, 0.5f, kGold), claimed(kFrame, 0.56f, 0.56f, kGold);
  const MismatchedBSDF wrong(drawn, claimed);
  const SamplingReport r = test_sampling(wrong, local_wo(0.7f), 99);
  EXPECT_LT(r.p_value, 1e-6) << "chi2 " << r.chi2 << " dof " << r.dof;
  std::printf("[ measured ] mismatched sampler: chi2 %.0f, dof %d, p %.3g\n", r.chi2, r.dof, r.p_value);
}

// ---------------------------------------------------------------------------------------------
// The GGX distribution

// The integral over the upper hemisphere of wm of f(wm), with theta_m = atan(a tan(v pi / 2)) for
// v in (0, 1), which puts the quadrature points where a lobe of roughness a is.
double hemisphere_integral(float a, const std::function<double(const Vec3&)>& f) {
  constexpr int kV = 300, kPhi = 300;
  double sum = 0;
  for (int i = 0; i < kV; ++i) {
    const double v = (i + 0.5) / kV, t = std::tan(v * kPi / 2);
    const double theta = std::atan(a * t);
    const double dtheta_dv = a * (kPi / 2) * (1 + t * t) / (1 + a * a * t * t);
    for (int j = 0; j < kPhi; ++j) {
      const double phi = (j + 0.5) / kPhi * 2 * kPi;
      const Vec3 wm(float(std::sin(theta) * std::cos(phi)), float(std::sin(theta) * std::sin(phi)), float(std::cos(theta)));
      sum += f(wm) * std::sin(theta) * dtheta_dv * (1.0 / kV) * (2 * kPi / kPhi);
    }
  }
  return sum;
}

struct Roughness {
  float ax, ay;
};
const std::vector<Roughness> kRoughnesses = {{0.05f, 0.05f}, {0.2f, 0.2f}, {0.5f, 0.5f}, {1.0f, 1.0f}, {0.05f, 0.4f}, {0.8f, 0.1f}};

TEST(TrowbridgeReitz, projected_microfacet_area_is_one) {
  for (const Roughness& r : kRoughnesses) {
    const TrowbridgeReitz ggx(r.ax, r.ay);
    const double area = hemisphere_integral(std::min(r.ax, r.ay), [&](const Vec3& wm) { return ggx.D(wm) * wm.z; });
    EXPECT_NEAR(area, 1.0, 0.005) << r.ax << " " << r.ay;
  }
}

// The weak white furnace (Heitz 2014, §6.1): the projected visible microfacet area
// G1(wo) ∫ D(wm) max(0, wo·wm) dwm equals the projected macro area cos theta_o, i.e. the
// visible normal distribution integrates to 1, for every roughness and direction.
TEST(TrowbridgeReitz, weak_white_furnace_visible_normals_integrate_to_one) {
  for (const Roughness& r : kRoughnesses)
    for (float cos_o : {1.0f, 0.7f, 0.3f, 0.05f}) {
      const TrowbridgeReitz ggx(r.ax, r.ay);
      const Vec3 wo = local_wo(cos_o);
      const double by_definition = hemisphere_integral(std::min(r.ax, r.ay), [&](const Vec3& wm) {
        return double(ggx.D(wm)) * ggx.G1(wo) * std::max(0.0f, dot(wo, wm)) / wo.z;
      });
      const double visible = hemisphere_integral(std::min(r.ax, r.ay), [&](const Vec3& wm) { return ggx.D_visible(wo, wm); });
      EXPECT_NEAR(by_definition, 1.0, 0.005) << r.ax << " " << r.ay << " cos " << cos_o;
      EXPECT_NEAR(visible, 1.0, 0.005) << r.ax << " " << r.ay << " cos " << cos_o;
    }
}

TEST(TrowbridgeReitz, smith_lambda_has_its_closed_form_and_masks_the_horizon) {
  const TrowbridgeReitz ggx(0.5f);
  // Isotropic: Lambda = (sqrt(1 + alpha² tan²) − 1) / 2.
  const Vec3 w = spherical(0.6f, 1.0f);
  const double tan2 = (1 - 0.36) / 0.36;
  EXPECT_NEAR(ggx.lambda(w), (std::sqrt(1 + 0.25 * tan2) - 1) / 2, 1e-6);
  EXPECT_EQ(ggx.lambda({0, 0, 1}), 0.0f);
  EXPECT_EQ(ggx.G1({1, 0, 0}), 0.0f);
  EXPECT_EQ(ggx.G2({1, 0, 0}, {0, 0, 1}), 0.0f);
  // Height-correlated G2 lies between the product of the G1 (uncorrelated) and their minimum.
  const Vec3 a = spherical(0.4f, 0.2f), b = spherical(0.7f, 2.5f);
  EXPECT_GE(ggx.G2(a, b), ggx.G1(a) * ggx.G1(b));
  EXPECT_LE(ggx.G2(a, b), std::min(ggx.G1(a), ggx.G1(b)));
  EXPECT_TRUE(TrowbridgeReitz(0.0f).effectively_smooth());
  EXPECT_TRUE(TrowbridgeReitz(9e-4f).effectively_smooth());
  EXPECT_FALSE(TrowbridgeReitz(0.01f).effectively_smooth());
}

// ---------------------------------------------------------------------------------------------
// Energy

// The Monte Carlo estimate of the albedo: the mean of sample() weights, with its standard error.
struct Estimate {
  double mean, standard_error;
};
Estimate albedo(const BSDF& bsdf, const Vec3& wo_local, int n, uint64_t seed) {
  Pcg32 rng(seed, 3);
  double sum = 0, sum2 = 0;
  for (int i = 0; i < n; ++i) {
    const float uc = rng.next_float(), u1 = rng.next_float(), u2 = rng.next_float();
    const auto s = bsdf.sample(kFrame.to_world(wo_local), uc, u1, u2);
    const double w = s ? s->weight.y : 0.0;
    sum += w;
    sum2 += w * w;
  }
  const double mean = sum / n;
  return {mean, std::sqrt(std::max(0.0, sum2 / n - mean * mean) / n)};
}

TEST(LambertBSDF, white_lambertian_reflects_all_light) {
  // ∫ eval dw by uniform hemisphere sampling (estimator 2 cos theta, variance 1/3): 400,000
  // samples give a standard error of 0.0009, so 0.5% is more than 5 of them.
  const LambertBSDF white(kFrame, Rgb(1.0f));
  const Vec3 wo = kFrame.to_world(local_wo(0.6f));
  Pcg32 rng(2024, 5);
  constexpr int kN = 400000;
  double sum = 0;
  for (int i = 0; i < kN; ++i) {
    const float z = rng.next_float(), phi = 2 * kPi * rng.next_float();
    sum += white.eval(wo, kFrame.to_world(spherical(z, phi))).y * 2 * kPi;
  }
  EXPECT_NEAR(sum / kN, 1.0, 0.005);
  EXPECT_EQ(white.eval(wo, kFrame.to_world(spherical(-0.5f, 1.0f))), Rgb(0.0f));  // nothing from below
  EXPECT_FALSE(white.sample(kFrame.to_world(spherical(-0.5f, 1.0f)), 0.5f, 0.5f, 0.5f));  // wo below
  EXPECT_NEAR(white.eval(wo, kFrame.n).x, 1.0f / kPi, 1e-6f);
}

TEST(ConductorBSDF, smooth_conductor_of_unit_reflectance_is_a_perfect_mirror) {
  const ConductorBSDF mirror(kFrame, 0.0f, 0.0f, ConductorFresnel::schlick(Rgb(1.0f)));
  EXPECT_EQ(mirror.lobes(), kLobeReflection | kLobeSpecular);
  for (float cos_o : {1.0f, 0.5f, 0.01f}) {
    const Vec3 wo = local_wo(cos_o);
    const auto s = mirror.sample(kFrame.to_world(wo), 0.3f, 0.6f, 0.9f);
    ASSERT_TRUE(s);
    EXPECT_TRUE(s->is_specular());
    EXPECT_NEAR(s->weight.x, 1.0f, 1e-6f);
    EXPECT_NEAR(s->weight.z, 1.0f, 1e-6f);
    const Vec3 wi = kFrame.to_local(s->wi);
    EXPECT_NEAR(wi.x, -wo.x, 1e-5f);
    EXPECT_NEAR(wi.y, -wo.y, 1e-5f);
    EXPECT_NEAR(wi.z, wo.z, 1e-5f);
    EXPECT_EQ(mirror.eval(kFrame.to_world(wo), s->wi), Rgb(0.0f));
    EXPECT_EQ(mirror.pdf(kFrame.to_world(wo), s->wi), 0.0f);
  }
}

// The fractions reflected and refracted from one smooth-dielectric sample: a delta lobe's
// weight times the probability it was drawn with.
struct Split {
  double R = 0, T = 0;
  Vec3 reflected, refracted;
};
Split smooth_split(const DielectricBSDF& bsdf, const Vec3& wo_local) {
  Split split;
  for (float uc : {0.0f, 0.99999994f}) {
    const auto s = bsdf.sample(kFrame.to_world(wo_local), uc, 0.5f, 0.5f);
    if (!s) continue;
    EXPECT_TRUE(s->is_specular());
    if (s->lobe & kLobeTransmission) {
      split.T = s->weight.y * s->pdf;
      split.refracted = kFrame.to_local(s->wi);
    } else {
      split.R = s->weight.y * s->pdf;
      split.reflected = kFrame.to_local(s->wi);
    }
  }
  return split;
}

TEST(DielectricBSDF, smooth_glass_reflects_and_refracts_all_light_without_radiance_scaling) {
  const DielectricBSDF glass(kFrame, 1.5f, 0.0f, Rgb(1.0f), false, Transport::Importance);
  EXPECT_EQ(glass.lobes(), kLobeReflection | kLobeTransmission | kLobeSpecular);
  for (float cos_o : {1.0f, 0.8f, 0.3f, 0.02f, -1.0f, -0.9f, -0.76f}) {
    const Vec3 wo = local_wo(cos_o);
    const Split s = smooth_split(glass, wo);
    EXPECT_NEAR(s.R + s.T, 1.0, 0.005) << cos_o;
    // Snell's law, n_o sin theta_o = n_i sin theta_i, with the refracted ray on the far side.
    const double n_o = cos_o > 0 ? 1.0 : 1.5, n_i = cos_o > 0 ? 1.5 : 1.0;
    const double sin_o = std::sqrt(1 - cos_o * cos_o), sin_i = std::sqrt(std::max(0.0f, 1 - s.refracted.z * s.refracted.z));
    EXPECT_NEAR(n_o * sin_o, n_i * sin_i, 1e-4) << cos_o;
    EXPECT_LT(s.refracted.z * cos_o, 0) << cos_o;
  }
  // Normal incidence: R = ((n − 1) / (n + 1))² = 0.04 from either side.
  EXPECT_NEAR(smooth_split(glass, {0, 0, 1}).R, 0.04, 1e-5);
  EXPECT_NEAR(smooth_split(glass, {0, 0, -1}).R, 0.04, 1e-5);
  // From inside past the critical angle, 41.81°: total internal reflection.
  const Split tir = smooth_split(glass, local_wo(-std::cos(45.0f * kPi / 180)));
  EXPECT_EQ(tir.R, 1.0);
  EXPECT_EQ(tir.T, 0.0);
}

TEST(DielectricBSDF, radiance_transport_scales_refraction_by_the_squared_index_ratio) {
  const DielectricBSDF radiance(kFrame, 1.5f, 0.0f), importance(kFrame, 1.5f, 0.0f, Rgb(1.0f), false, Transport::Importance);
  // Seen from outside, light arrives from inside (index 1.5): radiance / 1.5²; seen from inside, × 1.5².
  EXPECT_NEAR(smooth_split(radiance, local_wo(0.7f)).T, smooth_split(importance, local_wo(0.7f)).T / 2.25, 1e-6);
  EXPECT_NEAR(smooth_split(radiance, local_wo(-0.9f)).T, smooth_split(importance, local_wo(-0.9f)).T * 2.25, 1e-5);
  EXPECT_NEAR(smooth_split(radiance, local_wo(0.7f)).R, smooth_split(importance, local_wo(0.7f)).R, 1e-7);
}

TEST(DielectricBSDF, thin_sheet_passes_light_undeviated_and_conserves_energy) {
  const DielectricBSDF sheet(kFrame, 1.5f, 0.0f, Rgb(1.0f), true);
  for (float cos_o : {1.0f, 0.6f, 0.1f, -0.5f}) {
    const Vec3 wo = local_wo(cos_o);
    const Split s = smooth_split(sheet, wo);
    EXPECT_NEAR(s.R + s.T, 1.0, 1e-6) << cos_o;
    EXPECT_NEAR(s.refracted.x, -wo.x, 1e-5f);
    EXPECT_NEAR(s.refracted.z, -wo.z, 1e-5f);
    // The series R + T² R / (1 − R²) with T = 1 − R sums to 2R / (1 + R).
    const double R = fresnel_dielectric(std::fabs(cos_o), 1.0f, 1.5f);
    EXPECT_NEAR(s.R, 2 * R / (1 + R), 1e-6) << cos_o;
  }
  EXPECT_NEAR(smooth_split(sheet, {0, 0, 1}).R, 0.08 / 1.04, 1e-6);
}

// Single-scattering microfacet models lose the light that would scatter between microfacets
// more than once, more at higher roughness (Heitz et al. 2016; Kulla & Conty 2017). Measured
// here and printed; asserted only that the albedo never exceeds 1 and falls with roughness.
TEST(MicrofacetEnergy, single_scattering_albedo_falls_with_roughness_and_never_exceeds_one) {
  constexpr int kN = 100000;
  for (float cos_o : {1.0f, 0.5f}) {
    const Vec3 wo = local_wo(cos_o);
    Estimate last_conductor{2, 0}, last_dielectric{2, 0};
    for (float alpha : {0.05f, 0.2f, 0.5f, 1.0f}) {
      const ConductorBSDF metal(kFrame, alpha, alpha, ConductorFresnel::schlick(Rgb(1.0f)));
      const DielectricBSDF glass(kFrame, 1.5f, alpha, Rgb(1.0f), false, Transport::Importance);
      // The same random numbers for every roughness, so that the differences are not noise.
      const Estimate c = albedo(metal, wo, kN, 17), d = albedo(glass, wo, kN, 17);
      std::printf("[ measured ] cos_o %.2f alpha %.2f: conductor (F = 1) albedo %.4f ± %.4f (loss %.1f%%), "
                  "dielectric (eta 1.5, R + T) albedo %.4f ± %.4f (loss %.1f%%)\n",
                  cos_o, alpha, c.mean, c.standard_error, 100 * (1 - c.mean), d.mean, d.standard_error, 100 * (1 - d.mean));
      EXPECT_LE(c.mean, 1.0 + 5 * c.standard_error + 1e-6);
      EXPECT_LE(d.mean, 1.0 + 5 * d.standard_error + 1e-6);
      EXPECT_LE(c.mean, last_conductor.mean + 3 * c.standard_error) << alpha;
      EXPECT_LE(d.mean, last_dielectric.mean + 3 * d.standard_error) << alpha;
      last_conductor = c;
      last_dielectric = d;
    }
    // At normal incidence and alpha 1, D = 1 / pi and G2 = cos(2 theta_m) / cos²(theta_m) for
    // the mirror direction 2 theta_m, and microfacets past 45° reflect below the horizon:
    // E = 2 ∫_0^{pi/4} cos(2 t) tan(t) dt = 1 − ln 2 (worked out for this test).
    if (cos_o == 1.0f) {
      EXPECT_NEAR(last_conductor.mean, 1.0 - std::log(2.0), 5 * last_conductor.standard_error);
    }
    // A loose bound on the loss at alpha 1: some, not most, of the light.
    EXPECT_GT(last_conductor.mean, 0.2);
    EXPECT_LT(last_conductor.mean, 0.9);
    EXPECT_GT(last_dielectric.mean, 0.5);
    EXPECT_LT(last_dielectric.mean, 0.99);
  }
}

// ---------------------------------------------------------------------------------------------
// Reciprocity

std::vector<std::pair<Vec3, Vec3>> direction_pairs(bool both_sides) {
  std::vector<std::pair<Vec3, Vec3>> pairs;
  Pcg32 rng(31, 7);
  while (pairs.size() < 400) {
    const float a = both_sides ? 2 * rng.next_float() - 1 : rng.next_float();
    const float b = both_sides ? 2 * rng.next_float() - 1 : rng.next_float();
    if (std::fabs(a) < 0.02f || std::fabs(b) < 0.02f) continue;
    pairs.push_back({spherical(a, 2 * kPi * rng.next_float()), spherical(b, 2 * kPi * rng.next_float())});
  }
  return pairs;
}

// f(wo, wi) = eval(wo, wi) / |cos theta_i|.
Rgb bsdf_value(const BSDF& bsdf, const Vec3& wo, const Vec3& wi) {
  return bsdf.eval(kFrame.to_world(wo), kFrame.to_world(wi)) / std::fabs(wi.z);
}

void expect_near_rgb(const Rgb& a, const Rgb& b, float rel, const std::string& what) {
  const float tol = rel * std::max(max_abs_component(a), max_abs_component(b)) + 1e-7f;
  EXPECT_NEAR(a.x, b.x, tol) << what;
  EXPECT_NEAR(a.y, b.y, tol) << what;
  EXPECT_NEAR(a.z, b.z, tol) << what;
}

TEST(Reciprocity, lambert_and_rough_conductors_are_symmetric_in_wo_and_wi) {
  const LambertBSDF lambert(kFrame, Rgb(0.3f, 0.6f, 0.9f));
  const ConductorBSDF gold(kFrame, 0.3f, 0.3f, kGold), brushed(kFrame, 0.05f, 0.4f, kGold);
  int nonzero = 0;
  for (const auto& [wo, wi] : direction_pairs(false))
    for (const BSDF* b : std::initializer_list<const BSDF*>{&lambert, &gold, &brushed}) {
      const Rgb f = bsdf_value(*b, wo, wi), g = bsdf_value(*b, wi, wo);
      expect_near_rgb(f, g, 1e-4f, "reciprocity");
      nonzero += f.y > 0;
    }
  EXPECT_GT(nonzero, 1000);  // not reciprocal by being zero
}

// Walter et al. 2007, eq. 22: f(wo, wi) / eta_i² = f(wi, wo) / eta_o², eta the index on each
// direction's side, for the BSDF without radiance scaling; and the radiance-scaled BSDF is the
// adjoint of the unscaled one, f_radiance(wo, wi) = f(wi, wo) (Veach 1997, §5.2).
TEST(Reciprocity, rough_dielectric_obeys_walters_generalized_reciprocity) {
  for (float alpha : {0.1f, 0.5f}) {
    const DielectricBSDF importance(kFrame, 1.5f, alpha, Rgb(1.0f), false, Transport::Importance);
    const DielectricBSDF radiance(kFrame, 1.5f, alpha);
    int transmitted = 0;
    for (const auto& [wo, wi] : direction_pairs(true)) {
      const float eta_o = wo.z > 0 ? 1.0f : 1.5f, eta_i = wi.z > 0 ? 1.0f : 1.5f;
      const Rgb f = bsdf_value(importance, wo, wi), g = bsdf_value(importance, wi, wo);
      expect_near_rgb(f / (eta_i * eta_i), g / (eta_o * eta_o), 1e-3f, "generalized reciprocity");
      expect_near_rgb(bsdf_value(radiance, wo, wi), g, 1e-3f, "adjoint");
      transmitted += (wo.z * wi.z < 0) && f.y > 0;
    }
    EXPECT_GT(transmitted, 25);  // pairs with a refracting microfacet (a matter of geometry)
  }
}

// ---------------------------------------------------------------------------------------------
// Closed forms

TEST(ConductorFresnel, normal_incidence_is_the_complex_index_closed_form) {
  for (auto [n, k] : {std::pair{0.143f, 3.983f}, {1.5f, 0.0f}, {2.9f, 3.1f}, {0.2f, 1.0f}}) {
    const double expected = ((n - 1) * (n - 1) + k * k) / ((n + 1) * (n + 1) + k * k);
    EXPECT_NEAR(fresnel_conductor(1.0f, n, k), expected, 1e-6) << n << " " << k;
  }
  // k = 0 is a dielectric: the conductor formula gives the exact dielectric Fresnel.
  EXPECT_NEAR(fresnel_conductor(0.4f, 1.5f, 0.0f), fresnel_dielectric(0.4f, 1.0f, 1.5f), 1e-5);
  EXPECT_NEAR(fresnel_conductor(0.0f, 0.2f, 3.0f), 1.0f, 1e-6);  // grazing: all reflected
  // The smooth conductor reflects exactly that, per channel.
  const ConductorBSDF gold(kFrame, 0.0f, 0.0f, kGold);
  const auto s = gold.sample(kFrame.n, 0.5f, 0.5f, 0.5f);
  ASSERT_TRUE(s);
  EXPECT_NEAR(s->weight.x, fresnel_conductor(1.0f, 0.143f, 3.983f), 1e-6);
  EXPECT_NEAR(s->weight.z, fresnel_conductor(1.0f, 1.442f, 1.603f), 1e-6);
}

TEST(GltfBSDF, smooth_metal_is_a_schlick_mirror_tinted_by_base_color) {
  const Rgb base(0.9f, 0.6f, 0.2f);
  const GltfBSDF metal(kFrame, base, 1.0f, 0.0f);
  EXPECT_EQ(metal.lobes(), kLobeReflection | kLobeSpecular);
  for (float cos_o : {1.0f, 0.5f, 0.1f}) {
    const Vec3 wo = local_wo(cos_o);
    const auto s = metal.sample(kFrame.to_world(wo), 0.7f, 0.2f, 0.4f);
    ASSERT_TRUE(s);
    EXPECT_TRUE(s->is_specular());
    EXPECT_FLOAT_EQ(s->pdf, 1.0f);
    const double m = std::pow(1.0 - cos_o, 5);
    EXPECT_NEAR(s->weight.x, base.x + (1 - base.x) * m, 1e-5);
    EXPECT_NEAR(s->weight.z, base.z + (1 - base.z) * m, 1e-5);
    EXPECT_NEAR(kFrame.to_local(s->wi).z, cos_o, 1e-5);
    EXPECT_EQ(metal.eval(kFrame.to_world(wo), s->wi), Rgb(0.0f));
  }
}

// The glTF 2.0 specification's Appendix B written out by hand: D = alpha² / (pi (NH² (alpha² −
// 1) + 1)²), V = 0.5 / (NL sqrt(NV² (1 − alpha²) + alpha²) + NV sqrt(NL² (1 − alpha²) + alpha²)),
// F = F0 + (1 − F0)(1 − VH)^5, f = mix((1 − F_d) c / pi + F_d D V, F_m D V, metallic).
Rgb gltf_by_hand(const Rgb& c, float metallic, float roughness, const Vec3& v, const Vec3& l) {
  const double a2 = std::pow(double(roughness), 4);
  const Vec3 h = normalize(v + l);
  const double nh = h.z, nl = l.z, nv = v.z, vh = dot(v, h);
  const double d = a2 / (kPi * std::pow(nh * nh * (a2 - 1) + 1, 2));
  const double vis = 0.5 / (nl * std::sqrt(nv * nv * (1 - a2) + a2) + nv * std::sqrt(nl * nl * (1 - a2) + a2));
  const double fw = std::pow(1 - vh, 5), fd = 0.04 + 0.96 * fw;
  Rgb f;
  for (int i = 0; i < 3; ++i) {
    const double fm = c[i] + (1 - c[i]) * fw;
    const double dielectric = (1 - fd) * c[i] / kPi + fd * d * vis, metal = fm * d * vis;
    f[i] = float((1 - metallic) * dielectric + metallic * metal);
  }
  return f;
}

TEST(GltfBSDF, eval_is_the_specifications_metallic_roughness_brdf) {
  const Rgb c(0.8f, 0.4f, 0.1f);
  for (auto [metallic, roughness] : {std::pair{0.0f, 1.0f}, {0.0f, 0.5f}, {0.3f, 0.6f}, {1.0f, 0.4f}}) {
    const GltfBSDF bsdf(kFrame, c, metallic, roughness);
    for (const auto& [v, l] : direction_pairs(false)) {
      const Rgb expected = gltf_by_hand(c, metallic, roughness, v, l);
      expect_near_rgb(bsdf_value(bsdf, v, l), expected, 2e-3f, "gltf " + std::to_string(roughness));
    }
  }
  // metallic 0, roughness 1: the diffuse part alone is (1 − F) c / pi.
  const GltfBSDF rough(kFrame, c, 0.0f, 1.0f);
  const Vec3 v = local_wo(0.8f), l = spherical(0.5f, 2.0f);
  const double fd = 0.04 + 0.96 * std::pow(1 - dot(v, normalize(v + l)), 5);
  EXPECT_NEAR(rough.eval(kFrame.to_world(v), kFrame.to_world(l), kLobeDiffuse).x / l.z, (1 - fd) * c.x / kPi, 1e-6);
}

// KHR_materials_transmission, thin-walled: the transmitted lobe is the specular BRDF of the
// mirrored light direction, tinted by the base colour and weighted by (1 − F) transmission.
TEST(GltfBSDF, transmission_is_the_mirrored_specular_lobe_tinted_by_base_color) {
  const Rgb c(0.9f, 0.5f, 0.3f);
  const float roughness = 0.5f, transmission = 0.7f;
  const GltfBSDF bsdf(kFrame, c, 0.0f, roughness, 1.5f, transmission);
  const GltfBSDF opaque(kFrame, Rgb(1.0f), 1.0f, roughness);  // F_m = 1 + 0: the bare D V
  for (const auto& [v, l] : direction_pairs(false)) {
    const Vec3 below(l.x, l.y, -l.z);
    const double fd = 0.04 + 0.96 * std::pow(1 - dot(v, normalize(v + l)), 5);
    const Rgb dv = bsdf_value(opaque, v, l);
    const Rgb expected = c * dv * float((1 - fd) * transmission);
    expect_near_rgb(bsdf_value(bsdf, v, below), expected, 1e-4f, "transmission");
  }
}

TEST(BSDFLobes, eval_of_a_side_or_a_kind_is_that_part_of_the_whole) {
  const DielectricBSDF glass(kFrame, 1.5f, 0.3f);
  const GltfBSDF gltf(kFrame, Rgb(0.6f, 0.5f, 0.4f), 0.2f, 0.5f, 1.5f, 0.4f);
  for (const auto& [wo_l, wi_l] : direction_pairs(true)) {
    const Vec3 wo = kFrame.to_world(wo_l.z > 0 ? wo_l : -wo_l), wi = kFrame.to_world(wi_l);
    for (const BSDF* b : std::initializer_list<const BSDF*>{&glass, &gltf}) {
      const Rgb all = b->eval(wo, wi), r = b->eval(wo, wi, kLobeReflection), t = b->eval(wo, wi, kLobeTransmission);
      expect_near_rgb(r + t, all, 1e-6f, "reflection + transmission");
      EXPECT_TRUE(wi_l.z > 0 ? t == Rgb(0.0f) : r == Rgb(0.0f));
    }
    const Rgb d = gltf.eval(wo, wi, kLobeDiffuse), g = gltf.eval(wo, wi, kLobeGlossy);
    expect_near_rgb(d + g, gltf.eval(wo, wi), 1e-6f, "diffuse + glossy");
  }
  EXPECT_EQ(glass.lobes(), kLobeReflection | kLobeTransmission | kLobeGlossy);
  EXPECT_EQ(gltf.lobes(), kLobeReflection | kLobeTransmission | kLobeDiffuse | kLobeGlossy);
  EXPECT_EQ(GltfBSDF(kFrame, Rgb(0.5f), 1.0f, 0.5f).lobes(), kLobeReflection | kLobeGlossy);
  EXPECT_EQ(LambertBSDF(kFrame, Rgb(0.5f)).lobes(), kLobeReflection | kLobeDiffuse);
}

// ---------------------------------------------------------------------------------------------
// Degenerate inputs

TEST(BSDFRobustness, degenerate_directions_and_parameters_never_give_nan) {
  std::vector<std::unique_ptr<BSDF>> bsdfs;
  bsdfs.push_back(std::make_unique<LambertBSDF>(kFrame, Rgb(1.0f)));
  for (float a : {0.0f, 1e-4f, 1e-3f, 0.05f, 1.0f, -1.0f, NAN}) {
    bsdfs.push_back(std::make_unique<ConductorBSDF>(kFrame, a, 0.3f, kGold));
    bsdfs.push_back(std::make_unique<ConductorBSDF>(kFrame, a, a, ConductorFresnel::complex_index(Rgb(0.0f), Rgb(0.0f))));
    bsdfs.push_back(std::make_unique<DielectricBSDF>(kFrame, 1.5f, a));
    bsdfs.push_back(std::make_unique<DielectricBSDF>(kFrame, 1.0f, a));
    bsdfs.push_back(std::make_unique<DielectricBSDF>(kFrame, 0.0f, a, Rgb(1.0f), true));
    bsdfs.push_back(std::make_unique<GltfBSDF>(kFrame, Rgb(0.0f), 0.0f, a, 1.0f, 0.5f));
    bsdfs.push_back(std::make_unique<GltfBSDF>(kFrame, Rgb(1.0f), 0.5f, a, 1.5f, 1.0f));
  }
  const std::vector<Vec3> dirs = {{0, 0, 1}, {0, 0, -1}, {1, 0, 0}, {0, 1, 0}, spherical(1e-7f, 0.2f),
                                  spherical(-1e-7f, 0.2f), spherical(0.999999f, 1.0f), spherical(0.3f, 4.0f)};
  const std::vector<float> us = {0.0f, 0.5f, 0.99999994f};
  int samples = 0;
  for (const auto& b : bsdfs)
    for (const Vec3& wo_l : dirs) {
      const Vec3 wo = kFrame.to_world(wo_l);
      for (const Vec3& wi_l : dirs) {
        const Vec3 wi = kFrame.to_world(wi_l);
        ASSERT_TRUE(is_finite(b->eval(wo, wi)));
        ASSERT_TRUE(std::isfinite(b->pdf(wo, wi)));
        ASSERT_GE(b->pdf(wo, wi), 0.0f);
      }
      for (float uc : us)
        for (float u1 : us)
          for (float u2 : us)
            if (const auto s = b->sample(wo, uc, u1, u2)) {
              ++samples;
              ASSERT_TRUE(is_finite(s->wi) && is_finite(s->weight) && std::isfinite(s->pdf));
              ASSERT_GT(s->pdf, 0.0f);
              ASSERT_NEAR(length(s->wi), 1.0f, 1e-4f);
            }
    }
  EXPECT_GT(samples, 1000);
}

TEST(BSDFRobustness, a_direction_on_the_surface_scatters_nothing) {
  // The frame around +z, whose tangent (1, 0, 0) is exactly on the surface.
  const Frame frame = Frame::from_normal({0, 0, 1});
  const Vec3 on = frame.s, up = frame.n;
  ASSERT_EQ(dot(on, up), 0.0f);
  const LambertBSDF lambert(frame, Rgb(1.0f));
  const ConductorBSDF metal(frame, 0.3f, 0.3f, kGold);
  const GltfBSDF gltf(frame, Rgb(0.5f), 0.0f, 0.5f);
  const DielectricBSDF glass(frame, 1.5f, 0.3f);
  EXPECT_FALSE(glass.sample(on, 0.5f, 0.5f, 0.5f));
  EXPECT_EQ(glass.eval(on, -up), Rgb(0.0f));
  for (const BSDF* b : std::initializer_list<const BSDF*>{&lambert, &metal, &gltf}) {
    EXPECT_FALSE(b->sample(on, 0.5f, 0.5f, 0.5f));
    EXPECT_EQ(b->eval(on, up), Rgb(0.0f));
    EXPECT_EQ(b->eval(up, on), Rgb(0.0f));
  }
}

}  // namespace
}  // namespace durer
