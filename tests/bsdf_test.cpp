// Tests of the BSDF interface's first implementation, NFF's Phong material (shading/bsdf.h):
// its eval is Whitted's Phong term, its sample() draws directions as its pdf() says (a chi^2
// test at 1% significance, as pbrt-v4's bsdfs_test.cpp does), and its sample weights average
// to what eval integrates to.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "renderer/random.h"
#include "renderer/sampling.h"
#include "shading/bsdf.h"
#include "shading/optics.h"
#include "tests/chi2.h"

namespace durer {
namespace {

const Vec3 kUp(0, 0, 1);

Vec3 spherical(float cos_theta, float phi) {
  const float sin_theta = std::sqrt(std::max(0.0f, 1.0f - cos_theta * cos_theta));
  return {sin_theta * std::cos(phi), sin_theta * std::sin(phi), cos_theta};
}

Material phong(float kd, float ks, float shine) {
  Material m;
  m.color = {0.8f, 0.5f, 0.3f};
  m.kd = kd;
  m.ks = ks;
  m.shininess = shine;
  m.specular_color = {0.9f, 0.9f, 1.0f};
  return m;
}

TEST(PhongBSDF, eval_is_whitteds_phong_term_per_unit_light) {
  const Material m = phong(0.6f, 0.3f, 20.0f);
  const PhongBSDF bsdf(m, kUp);
  const Vec3 wo = normalize(Vec3(0.3f, -0.2f, 1.0f)), wi = normalize(Vec3(-0.4f, 0.1f, 1.0f));
  const float cos_l = dot(kUp, wi), cos_r = dot(reflect(-wi, kUp), wo);
  const Rgb expected = m.color * (m.kd * cos_l) + m.specular_color * (m.ks * std::pow(cos_r, m.shininess));
  const Rgb got = bsdf.eval(wo, wi);
  EXPECT_NEAR(got.x, expected.x, 1e-6f);
  EXPECT_NEAR(got.y, expected.y, 1e-6f);
  EXPECT_NEAR(got.z, expected.z, 1e-6f);
  EXPECT_EQ(bsdf.eval(wo, -wi), Rgb(0.0f));  // nothing from below
  const Rgb diffuse_only = bsdf.eval(wo, wi, kLobeDiffuse);
  EXPECT_NEAR(diffuse_only.x, m.color.x * m.kd * cos_l, 1e-6f);
}

TEST(PhongBSDF, lobes_name_what_the_material_has) {
  Material mirror = phong(0, 1, 0);
  EXPECT_EQ(PhongBSDF(mirror, kUp).lobes(), kLobeReflection | kLobeSpecular);
  Material glass = phong(0, 0, 0);
  glass.transmittance = 1;
  glass.ior = 1.5f;
  EXPECT_EQ(PhongBSDF(glass, kUp, 1.5f).lobes(), kLobeReflection | kLobeTransmission | kLobeSpecular);
  Material matte = phong(1, 0, 0);
  EXPECT_EQ(PhongBSDF(matte, kUp).lobes(), kLobeReflection | kLobeDiffuse);
}

TEST(PhongBSDF, a_sample_reports_the_pdf_and_weight_that_pdf_and_eval_give) {
  const Material m = phong(0.6f, 0.3f, 20.0f);
  Material glossy = m;
  glossy.glossy_exponent = 50;  // the mirror is then traced by Whitted's lobe, not a delta here
  const PhongBSDF bsdf(glossy, kUp);
  const Vec3 wo = normalize(Vec3(0.5f, 0.0f, 1.0f));
  Pcg32 rng = Pcg32::for_sample(1, 2, 3);
  for (int i = 0; i < 2000; ++i) {
    const auto s = bsdf.sample(wo, rng.next_float(), rng.next_float(), rng.next_float());
    if (!s) continue;
    ASSERT_FALSE(s->is_specular());
    EXPECT_NEAR(s->pdf, bsdf.pdf(wo, s->wi), 1e-4f * s->pdf);
    const Rgb expected = bsdf.eval(wo, s->wi) / s->pdf;
    EXPECT_NEAR(s->weight.x, expected.x, 1e-4f * std::max(1.0f, expected.x));
  }
}

// Pearson's chi^2 of sampled directions against the pdf over a (cos theta, phi) grid of the
// upper hemisphere; expected counts by midpoint quadrature of pdf() within each cell, cells
// with fewer than 5 expected merged into one. Fails with probability 1% for a correct sampler
// (at this fixed seed it passes or fails for good).
TEST(PhongBSDF, sampled_directions_follow_its_pdf_by_a_chi2_test_at_1_percent) {
  Material m = phong(0.5f, 0.4f, 12.0f);
  m.glossy_exponent = 50;
  const PhongBSDF bsdf(m, kUp);
  const Vec3 wo = normalize(Vec3(0.6f, 0.2f, 0.8f));
  constexpr int kTheta = 16, kPhi = 32, kSamples = 400000, kSub = 6;
  std::vector<double> observed(kTheta * kPhi, 0.0), expected(kTheta * kPhi, 0.0);
  Pcg32 rng = Pcg32::for_sample(7, 0, 0);
  int drawn = 0;
  for (int i = 0; i < kSamples; ++i) {
    const auto s = bsdf.sample(wo, rng.next_float(), rng.next_float(), rng.next_float());
    if (!s) continue;
    ++drawn;
    const float ct = std::clamp(s->wi.z, 0.0f, 0.9999999f);
    float phi = std::atan2(s->wi.y, s->wi.x);
    if (phi < 0) phi += 2 * kPi;
    const int a = std::min(kTheta - 1, int((1.0f - ct) * kTheta)), b = std::min(kPhi - 1, int(phi / (2 * kPi) * kPhi));
    observed[size_t(a) * kPhi + size_t(b)] += 1;
  }
  // dω = d(cos theta) dphi on the hemisphere: each cell has area (1/kTheta)(2 pi / kPhi).
  const double cell = (1.0 / kTheta) * (2 * kPi / kPhi) / (kSub * kSub);
  for (int a = 0; a < kTheta; ++a)
    for (int b = 0; b < kPhi; ++b) {
      double p = 0;
      for (int i = 0; i < kSub; ++i)
        for (int j = 0; j < kSub; ++j) {
          const float ct = 1.0f - (float(a) + (float(i) + 0.5f) / kSub) / kTheta;
          const float phi = (float(b) + (float(j) + 0.5f) / kSub) / kPhi * 2 * kPi;
          p += bsdf.pdf(wo, spherical(ct, phi)) * cell;
        }
      expected[size_t(a) * kPhi + size_t(b)] = p * kSamples;
    }
  // Highlight directions drawn below the surface are rejected (sample() returns nothing): one
  // more cell, whose expected count is the pdf's mass missing from the hemisphere.
  double hemisphere = 0;
  for (double e : expected) hemisphere += e;
  observed.push_back(double(kSamples - drawn));
  expected.push_back(std::max(0.0, double(kSamples) - hemisphere));
  const testing::Chi2 chi2 = testing::pooled_chi2(observed, expected);
  EXPECT_GT(chi2.p_value, 0.01) << "chi2 " << chi2.statistic << " df " << chi2.dof;
}

// E[weight] over sample() is the hemispherical reflectance: the delta lobes' reflectance plus
// the integral of eval over the hemisphere (here by quadrature).
TEST(PhongBSDF, mean_sample_weight_is_the_reflectance_eval_integrates_to) {
  Material m = phong(0.5f, 0.4f, 12.0f);
  const PhongBSDF bsdf(m, kUp);  // Ks is also a mirror here (no glossy exponent)
  const Vec3 wo = normalize(Vec3(0.3f, 0.0f, 0.9f));
  double integral = 0;
  constexpr int kN = 400;
  for (int a = 0; a < kN; ++a)
    for (int b = 0; b < kN; ++b) {
      const float ct = (float(a) + 0.5f) / kN, phi = (float(b) + 0.5f) / kN * 2 * kPi;
      integral += bsdf.eval(wo, spherical(ct, phi)).y * (1.0 / kN) * (2 * kPi / kN);
    }
  const double expected = integral + m.ks * m.specular_color.y;  // the mirror
  Pcg32 rng = Pcg32::for_sample(11, 0, 0);
  double sum = 0, sum2 = 0;
  constexpr int kSamples = 200000;
  for (int i = 0; i < kSamples; ++i) {
    const auto s = bsdf.sample(wo, rng.next_float(), rng.next_float(), rng.next_float());
    const double w = s ? s->weight.y : 0.0;
    sum += w;
    sum2 += w * w;
  }
  const double mean = sum / kSamples, sd = std::sqrt(std::max(0.0, sum2 / kSamples - mean * mean));
  EXPECT_NEAR(mean, expected, 5 * sd / std::sqrt(double(kSamples)) + 1e-3 * expected);
}

TEST(PhongBSDF, smooth_glass_splits_by_fresnel_and_refracts_by_snell) {
  Material glass = phong(0, 0, 0);
  glass.transmittance = 1;
  glass.ior = 1.5f;
  const PhongBSDF bsdf(glass, kUp, 1.5f);
  const Vec3 wo = normalize(Vec3(0.5f, 0.0f, 1.0f));
  const float F = fresnel_dielectric(dot(wo, kUp), 1.0f, 1.5f);
  int reflected = 0, transmitted = 0;
  Pcg32 rng = Pcg32::for_sample(5, 0, 0);
  for (int i = 0; i < 20000; ++i) {
    const auto s = bsdf.sample(wo, rng.next_float(), rng.next_float(), rng.next_float());
    ASSERT_TRUE(s);
    ASSERT_TRUE(s->is_specular());
    if (s->lobe & kLobeTransmission) {
      ++transmitted;
      // Snell: sin theta_t = sin theta_i / 1.5.
      const float sin_i = std::sqrt(1 - wo.z * wo.z), sin_t = std::sqrt(1 - s->wi.z * s->wi.z);
      EXPECT_NEAR(sin_t, sin_i / 1.5f, 1e-5f);
      EXPECT_LT(s->wi.z, 0);
    } else {
      ++reflected;
    }
    EXPECT_NEAR(s->weight.x, 1.0f, 1e-4f);  // each lobe drawn in proportion to its weight
  }
  EXPECT_NEAR(double(reflected) / 20000, F, 0.01);
  EXPECT_EQ(bsdf.pdf(wo, reflect(-wo, kUp)), 0.0f);  // delta lobes have no pdf per steradian
}

}  // namespace
}  // namespace durer
