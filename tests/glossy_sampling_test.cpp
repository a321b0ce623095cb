// The Phong cos^n lobe that glossy reflection draws its rays from: a chi-square
// goodness-of-fit test of the sampling against its density (as pbrt-v4's bsdfs_test and
// Mitsuba's chi2 tests do), and a furnace test of the weighting.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "renderer/embree/embree_intersector.h"
#include "renderer/intersector.h"
#include "renderer/threading.h"
#include "shading/whitted_integrator.h"

namespace durer {
namespace {

// Regularised upper incomplete gamma Q(a, x), by series or continued fraction (Numerical
// Recipes §6.2): the p-value of a chi-square statistic x2 with k degrees of freedom is
// Q(k/2, x2/2).
double upper_incomplete_gamma(double a, double x) {
  if (x <= 0) return 1.0;
  const double gln = std::lgamma(a);
  if (x < a + 1) {
    double sum = 1.0 / a, term = sum;
    for (int n = 1; n < 1000; ++n) {
      term *= x / (a + n);
      sum += term;
      if (std::fabs(term) < std::fabs(sum) * 1e-15) break;
    }
    return 1.0 - sum * std::exp(-x + a * std::log(x) - gln);
  }
  double b = x + 1 - a, c = 1e300, d = 1 / b, h = d;
  for (int i = 1; i < 1000; ++i) {
    const double an = -i * (i - a);
    b += 2;
    d = an * d + b;
    if (std::fabs(d) < 1e-300) d = 1e-300;
    c = b + an / c;
    if (std::fabs(c) < 1e-300) c = 1e-300;
    d = 1 / d;
    const double del = d * c;
    h *= del;
    if (std::fabs(del - 1) < 1e-15) break;
  }
  return std::exp(-x + a * std::log(x) - gln) * h;
}

// Chi-square test of sample_cosine_power against cos^n: bins equal in polar angle (not in
// the warped variable, so the test does not assume what it checks) and in azimuth; bins
// with fewer than 5 expected samples are pooled, as pbrt does.
double cosine_power_chi2_p_value(float n, int samples) {
  constexpr int kTheta = 16, kPhi = 8;
  // The lobe's mass lies within the angle where cos^(n+1) falls to 1e-4.
  const double theta_max = std::acos(std::pow(1e-4, 1.0 / (n + 1)));
  std::vector<double> observed(kTheta * kPhi + 1, 0.0), expected(kTheta * kPhi + 1, 0.0);
  Pcg32 rng(2024, uint64_t(n));
  for (int i = 0; i < samples; ++i) {
    const Vec3 w = sample_cosine_power(rng.next_float(), rng.next_float(), n);
    const double theta = std::acos(std::clamp(double(w.z), -1.0, 1.0));
    double phi = std::atan2(w.y, w.x);
    if (phi < 0) phi += 2 * M_PI;
    const int ti = int(theta / theta_max * kTheta), pi = std::min(kPhi - 1, int(phi / (2 * M_PI) * kPhi));
    observed[ti >= kTheta ? kTheta * kPhi : ti * kPhi + pi] += 1;
  }
  double inside = 0;
  for (int ti = 0; ti < kTheta; ++ti) {
    // The lobe's integral over [theta0, theta1]: cos^(n+1)(theta0) - cos^(n+1)(theta1).
    const double t0 = theta_max * ti / kTheta, t1 = theta_max * (ti + 1) / kTheta;
    const double mass = std::pow(std::cos(t0), n + 1) - std::pow(std::cos(t1), n + 1);
    for (int pi = 0; pi < kPhi; ++pi) expected[ti * kPhi + pi] = samples * mass / kPhi;
    inside += mass;
  }
  expected[kTheta * kPhi] = samples * (1 - inside);
  double chi2 = 0, pooled_obs = 0, pooled_exp = 0;
  int dof = -1;
  for (size_t i = 0; i < expected.size(); ++i) {
    if (expected[i] < 5) {
      pooled_obs += observed[i];
      pooled_exp += expected[i];
      continue;
    }
    chi2 += (observed[i] - expected[i]) * (observed[i] - expected[i]) / expected[i];
    ++dof;
  }
  if (pooled_exp > 0) {
    chi2 += (pooled_obs - pooled_exp) * (pooled_obs - pooled_exp) / pooled_exp;
    ++dof;
  }
  return upper_incomplete_gamma(dof / 2.0, chi2 / 2.0);
}

TEST(GlossySampling, phong_lobe_samples_pass_a_chi_square_test_against_cos_n) {
  // Four exponents tested: Sidak-corrected so that the family's false-alarm rate is 1%.
  const double alpha = 1 - std::pow(1 - 0.01, 1.0 / 4);
  for (float n : {1.0f, 10.0f, 100.0f, 1000.0f}) {
    const double p = cosine_power_chi2_p_value(n, 200000);
    EXPECT_GT(p, alpha) << "exponent " << n;
  }
}

TEST(GlossySampling, chi_square_test_rejects_a_lobe_of_the_wrong_exponent) {
  // The test has power: samples of cos^12 judged as cos^10 must fail.
  constexpr int kTheta = 16;
  const float n = 10;
  const double theta_max = std::acos(std::pow(1e-4, 1.0 / (n + 1)));
  std::vector<double> observed(kTheta + 1, 0.0);
  Pcg32 rng(5, 5);
  const int samples = 200000;
  for (int i = 0; i < samples; ++i) {
    const Vec3 w = sample_cosine_power(rng.next_float(), rng.next_float(), 12.0f);
    const int ti = int(std::acos(std::clamp(double(w.z), -1.0, 1.0)) / theta_max * kTheta);
    observed[std::min(ti, kTheta)] += 1;
  }
  double chi2 = 0;
  int dof = -1;
  for (int ti = 0; ti < kTheta; ++ti) {
    const double t0 = theta_max * ti / kTheta, t1 = theta_max * (ti + 1) / kTheta;
    const double e = samples * (std::pow(std::cos(t0), n + 1) - std::pow(std::cos(t1), n + 1));
    if (e < 5) continue;
    chi2 += (observed[ti] - e) * (observed[ti] - e) / e;
    ++dof;
  }
  EXPECT_LT(upper_incomplete_gamma(dof / 2.0, chi2 / 2.0), 1e-6);
}

TEST(GlossySampling, density_integrates_to_one_over_the_hemisphere) {
  for (float n : {1.0f, 20.0f, 500.0f}) {
    double sum = 0;
    const int steps = 20000;
    for (int i = 0; i < steps; ++i) {
      const double theta = (i + 0.5) / steps * (M_PI / 2);
      sum += cosine_power_pdf(float(std::cos(theta)), n) * 2 * M_PI * std::sin(theta) * (M_PI / 2) / steps;
    }
    EXPECT_NEAR(sum, 1.0, 2e-3) << n;
  }
}

// A glossy plane under a uniform white sky of radiance 1 reflects Ks times the part of the
// lobe above the surface; at normal incidence and a narrow lobe that is Ks.
TEST(GlossySampling, glossy_mirror_in_a_white_furnace_reflects_ks) {
  Scene scene;
  Material glossy;
  glossy.kd = 0;
  glossy.ks = 0.7f;
  glossy.glossy_exponent = 50;
  glossy.glossy_samples = 64;
  scene.materials.push_back(glossy);
  TriangleMesh plane;
  plane.positions = {{-10, -10, 0}, {10, -10, 0}, {10, 10, 0}, {-10, 10, 0}};
  plane.indices = {0, 1, 2, 0, 2, 3};
  scene.meshes.push_back(plane);
  scene.background = Rgb(1.0f);
  scene.finalize();
  TracingThreads threads(1);
  const auto intersector = make_embree_intersector(scene);
  WhittedIntegrator integrator(scene, *intersector, WhittedOptions{});
  SampleContext context;
  context.rng = Pcg32(1, 2);
  const Rgb v = integrator.radiance({{0, 0, 1}, {0, 0, -1}}, context);
  EXPECT_NEAR(v.x, 0.7f, 1e-5);  // every lobe ray above the surface sees the sky
  // Near grazing, part of the lobe dips under the surface and carries nothing.
  SampleContext grazing;
  grazing.rng = Pcg32(3, 4);
  const Rgb g = integrator.radiance({{0, 0, 0.05f}, normalize(Vec3(1, 0, -0.05f))}, grazing);
  EXPECT_LT(g.x, 0.7f);
  EXPECT_GT(g.x, 0.2f);
}

}  // namespace
}  // namespace durer
