// The environment light (renderer/environment.h, shading/environment_light.h): its directions
// follow the documented equirectangular mapping (Mitsuba 3's envmap) and its rotation, its
// samples are distributed as pdf_escaped says (chi^2), that pdf is a density on the sphere, a
// constant environment gives the irradiance physics predicts, rays that miss see it, and the
// JSON scene format reads it with errors that name the file and key.
#include "shading/environment_light.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <OpenImageIO/imageio.h>

#include "io/json_scene_reader.h"
#include "io/scene_error.h"
#include "renderer/random.h"
#include "renderer/sampling.h"
#include "renderer/studio_environment.h"
#include "tests/test_support.h"

namespace fs = std::filesystem;

namespace durer {
namespace {

constexpr double kPiD = 3.14159265358979323846;

// Directions from (u, v) written out here, independently of the renderer's own functions, from
// the convention renderer/environment.h documents (Mitsuba 3's envmap: +Y up,
// u = atan2(x, -z) / 2 pi, v = acos(y) / pi).
Vec3 direction_of(double u, double v) {
  const double phi = 2 * kPiD * u, theta = kPiD * v;
  return Vec3(float(std::sin(theta) * std::sin(phi)), float(std::cos(theta)), float(-std::sin(theta) * std::cos(phi)));
}
void uv_of(const Vec3& d, double& u, double& v) {
  double phi = std::atan2(double(d.x), -double(d.z));
  if (phi < 0) phi += 2 * kPiD;
  u = phi / (2 * kPiD);
  v = std::acos(std::clamp(double(d.y), -1.0, 1.0)) / kPiD;
}

// A 32 x 16 sky: a gradient from a bright zenith to a dark nadir that also varies around the
// horizon, and one sun texel 2000 times brighter than the sky beside it.
Environment gradient_with_sun(int width = 32, int height = 16) {
  Environment e;
  e.width = width;
  e.height = height;
  e.rgb.resize(size_t(width) * size_t(height) * 3);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      float* p = &e.rgb[(size_t(y) * size_t(width) + size_t(x)) * 3];
      const float t = 1.0f - (float(y) + 0.5f) / float(height);
      p[0] = 0.05f + 0.4f * t;
      p[1] = 0.05f + 0.6f * t * (0.6f + 0.4f * std::cos(float(x)));
      p[2] = 0.1f + 0.9f * t;
    }
  float* sun = &e.rgb[(size_t(4) * size_t(width) + 7) * 3];
  sun[0] = 900.0f, sun[1] = 800.0f, sun[2] = 700.0f;
  return e;
}

// Each texel's colour names it: (x, y, 1).
Environment labelled(int width, int height) {
  Environment e;
  e.width = width;
  e.height = height;
  e.rgb.resize(size_t(width) * size_t(height) * 3);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      float* p = &e.rgb[(size_t(y) * size_t(width) + size_t(x)) * 3];
      p[0] = float(x), p[1] = float(y), p[2] = 1.0f;
    }
  return e;
}

// The chi^2 quantile at 1 - 0.01 by Wilson and Hilferty's approximation (z = 2.3263).
double chi2_critical_at_1_percent(double df) {
  const double k = 2.0 / (9.0 * df);
  return df * std::pow(1 - k + 2.3263 * std::sqrt(k), 3);
}

// Pearson's chi^2 of sample_li's directions against pdf_escaped, over a (u, v) grid of
// `bins_u` x `bins_v` cells computed from the direction by this file's own mapping. The density
// over (u, v), pdf_escaped x 2 pi^2 sin(theta) (dw = 2 pi^2 sin(theta) du dv), is constant over
// each of the light's cells, the squares between four texels (renderer/environment.h's grid:
// columns at (x + 1/2) / width, rows at y / (height - 1)); each bin's expected count is that
// density at the middle of each piece the cell edges cut the bin into, times the piece's area:
// exact. Cells with fewer than 5 expected are pooled.
void expect_samples_follow_pdf(const EnvironmentLight& light, const Environment& env, int bins_u, int bins_v,
                               int samples, uint64_t seed) {
  std::vector<double> observed(size_t(bins_u) * size_t(bins_v), 0.0), expected(observed.size(), 0.0);
  Pcg32 rng(seed, 1);
  int drawn = 0;
  for (int i = 0; i < samples; ++i) {
    const auto s = light.sample_li(Vec3(0.0f), rng.next_float(), rng.next_float());
    if (!s) continue;
    ++drawn;
    double u, v;
    uv_of(env.to_world.transposed_vector(s->wi), u, v);
    const int a = std::min(bins_u - 1, int(u * bins_u)), b = std::min(bins_v - 1, int(v * bins_v));
    observed[size_t(b) * size_t(bins_u) + size_t(a)] += 1;
  }
  EXPECT_EQ(drawn, samples) << "every sample of a non-black environment is a direction";
  // The edges of the light's cells, and of the bins, in u and in v.
  auto cuts = [](double lo, double hi, const std::vector<double>& edges) {
    std::vector<double> c{lo};
    for (const double e : edges)
      if (e > lo && e < hi) c.push_back(e);
    c.push_back(hi);
    return c;
  };
  std::vector<double> u_edges, v_edges;
  for (int x = 0; x < env.width; ++x) u_edges.push_back((x + 0.5) / env.width);
  for (int y = 0; y < env.height; ++y) v_edges.push_back(double(y) / (env.height - 1));
  for (int b = 0; b < bins_v; ++b)
    for (int a = 0; a < bins_u; ++a) {
      const std::vector<double> us = cuts(double(a) / bins_u, double(a + 1) / bins_u, u_edges),
                                vs = cuts(double(b) / bins_v, double(b + 1) / bins_v, v_edges);
      double p = 0;
      for (size_t j = 0; j + 1 < vs.size(); ++j)
        for (size_t i = 0; i + 1 < us.size(); ++i) {
          const double u = 0.5 * (us[i] + us[i + 1]), v = 0.5 * (vs[j] + vs[j + 1]);
          const Vec3 w = env.to_world.vector(direction_of(u, v));
          p += light.pdf_escaped(w) * 2 * kPiD * kPiD * std::sin(kPiD * v) * (us[i + 1] - us[i]) * (vs[j + 1] - vs[j]);
        }
      expected[size_t(b) * size_t(bins_u) + size_t(a)] = p * drawn;
    }
  double chi2 = 0, pooled_o = 0, pooled_e = 0;
  int cells = 0;
  for (size_t i = 0; i < observed.size(); ++i) {
    if (expected[i] < 5) {
      pooled_o += observed[i];
      pooled_e += expected[i];
      continue;
    }
    chi2 += (observed[i] - expected[i]) * (observed[i] - expected[i]) / expected[i];
    ++cells;
  }
  if (pooled_e > 0) {
    chi2 += (pooled_o - pooled_e) * (pooled_o - pooled_e) / pooled_e;
    ++cells;
  }
  const double df = cells - 1;
  EXPECT_LT(chi2, chi2_critical_at_1_percent(df)) << "chi2 " << chi2 << ", df " << df;
  ::testing::Test::RecordProperty("chi2", std::to_string(chi2));
  ::testing::Test::RecordProperty("df", std::to_string(df));
}

Affine3 rotation_about(const Vec3& axis, double degrees) {
  const Vec3 n = normalize(axis);
  const double half = degrees * kPiD / 360.0;
  const float s = float(std::sin(half));
  return Affine3::rotation(n.x * s, n.y * s, n.z * s, float(std::cos(half)));
}

void expect_rgb_near(const Rgb& actual, const Rgb& expected, float tolerance) {
  EXPECT_NEAR(actual.x, expected.x, tolerance);
  EXPECT_NEAR(actual.y, expected.y, tolerance);
  EXPECT_NEAR(actual.z, expected.z, tolerance);
}

// --- The mapping ---

// Where texel (x, y) of a width x height image sits, by renderer/environment.h's grid
// (Mitsuba 3's envmap): u = (x + 1/2) / width, v = y / (height - 1).
Vec3 texel_direction(int x, int y, int width, int height) {
  return direction_of((x + 0.5) / width, double(y) / (height - 1));
}

TEST(EnvironmentMapping, the_top_row_is_up_and_the_left_edge_looks_along_minus_z) {
  const Environment e = labelled(8, 4);
  // +Y: row 0. -Y: the last row.
  EXPECT_NEAR(e.radiance(Vec3(0, 1, 0)).y, 0.0f, 1e-5f);
  EXPECT_NEAR(e.radiance(Vec3(0, -1, 0)).y, 3.0f, 1e-5f);
  // Just above the horizon, Mitsuba's envmap order: u = 0 along -Z, 1/4 along +X, 1/2 along
  // +Z, 3/4 along -X. Column x sits at u = (x + 1/2) / 8, so u = 1/4 is between columns 1
  // and 2, and u = 0 between the last column and the first (the image wraps around).
  const float up = 1e-3f;
  EXPECT_NEAR(e.radiance(normalize(Vec3(0, up, -1))).x, 3.5f, 1e-3f);
  EXPECT_NEAR(e.radiance(normalize(Vec3(1, up, 0))).x, 1.5f, 1e-3f);
  EXPECT_NEAR(e.radiance(normalize(Vec3(0, up, 1))).x, 3.5f, 1e-3f);
  EXPECT_NEAR(e.radiance(normalize(Vec3(-1, up, 0))).x, 5.5f, 1e-3f);
  // Rows 1 and 2 sit at v = 1/3 and 2/3: the horizon is half-way.
  EXPECT_NEAR(e.radiance(Vec3(1, 0, 0)).y, 1.5f, 1e-3f);
  EXPECT_NEAR(e.radiance(texel_direction(2, 1, 8, 4)).y, 1.0f, 1e-3f);
  EXPECT_NEAR(e.radiance(texel_direction(2, 2, 8, 4)).y, 2.0f, 1e-3f);
}

TEST(EnvironmentMapping, every_texel_looks_up_its_own_value_and_the_mapping_inverts) {
  const Environment e = labelled(64, 32);
  // The pole rows are one direction each (every texel of row 0 sits at +Y): skipped.
  for (int y = 1; y + 1 < e.height; ++y)
    for (int x = 0; x < e.width; ++x) {
      const Vec3 w = texel_direction(x, y, e.width, e.height);
      const Rgb c = e.radiance(w);
      ASSERT_NEAR(c.x, float(x), 2e-3f) << "texel " << x << ", " << y;
      ASSERT_NEAR(c.y, float(y), 2e-3f) << "texel " << x << ", " << y;
      // The renderer's own inverse mapping agrees with this file's.
      float u, v;
      environment_direction_to_uv(w, u, v);
      ASSERT_NEAR(u, (x + 0.5) / e.width, 1e-5);
      ASSERT_NEAR(v, double(y) / (e.height - 1), 1e-5);
      const Vec3 back = environment_uv_to_direction(u, v);
      ASSERT_NEAR(length(back - w), 0.0f, 1e-5f);
    }
}

TEST(EnvironmentMapping, a_two_by_one_map_reads_the_mean_of_its_texels_at_their_boundary) {
  Environment e;
  e.width = 2;
  e.height = 1;
  e.rgb = {1.0f, 2.0f, 4.0f, 3.0f, 6.0f, 0.0f};
  const Rgb mean(2.0f, 4.0f, 2.0f);
  for (const double v : {0.1, 0.5, 0.9}) {
    // Texel centres at u = 1/4 and 3/4; boundaries at u = 1/2 and (wrapping) u = 0.
    expect_rgb_near(e.radiance(direction_of(0.25, v)), Rgb(1, 2, 4), 1e-4f);
    expect_rgb_near(e.radiance(direction_of(0.75, v)), Rgb(3, 6, 0), 1e-4f);
    expect_rgb_near(e.radiance(direction_of(0.5, v)), mean, 1e-4f);
    expect_rgb_near(e.radiance(direction_of(0.999999, v)), mean, 1e-4f);
    // A quarter of the way from one centre to the next: linear, not the nearest texel.
    expect_rgb_near(e.radiance(direction_of(0.375, v)), Rgb(1.5f, 3.0f, 3.0f), 1e-4f);
  }
}

TEST(EnvironmentMapping, the_rotation_turns_the_image_into_the_world) {
  Environment e = labelled(8, 4);
  e.intensity = 2;
  // +90 degrees about X: env +Y goes to world +Z (a Z-up scene), env -Z to world +Y.
  e.to_world = rotation_about(Vec3(1, 0, 0), 90);
  EXPECT_NEAR(e.radiance(Vec3(0, 0, 1)).y, 0.0f, 2e-3f);         // the top row is up
  EXPECT_NEAR(e.radiance(Vec3(0, 0, -1)).y, 2.0f * 3.0f, 2e-3f);  // the bottom row is down
  // Column 0 just left of world +Y (u = 1/16), column 2 just past world +X (u = 5/16).
  EXPECT_NEAR(e.radiance(e.to_world.vector(texel_direction(0, 1, 8, 4))).x, 0.0f, 1e-3f);
  EXPECT_NEAR(e.radiance(e.to_world.vector(texel_direction(2, 1, 8, 4))).x, 2.0f * 2.0f, 1e-3f);
  EXPECT_NEAR(e.radiance(normalize(Vec3(1, 0, 0))).x, 2.0f * 1.5f, 1e-3f);  // u = 1/4: columns 1 and 2
  EXPECT_NEAR(e.radiance(normalize(Vec3(0, -1, 0))).x, 2.0f * 3.5f, 1e-3f);  // u = 1/2: columns 3 and 4
}

TEST(EnvironmentLight, a_sample_carries_the_radiance_and_pdf_of_its_direction_at_infinity) {
  Environment e = gradient_with_sun();
  e.intensity = 1.5f;
  e.to_world = rotation_about(Vec3(1, 2, 3), 70);
  const EnvironmentLight light(e);
  EXPECT_TRUE(light.is_infinite());
  EXPECT_FALSE(light.is_delta());
  Pcg32 rng(5, 5);
  const Vec3 p(1, 2, 3);
  for (int i = 0; i < 1000; ++i) {
    const auto s = light.sample_li(p, rng.next_float(), rng.next_float());
    ASSERT_TRUE(s);
    EXPECT_TRUE(std::isinf(s->distance));
    EXPECT_NEAR(length(s->wi), 1.0f, 1e-5f);
    // The sample's radiance is looked up where it was drawn; escaped() maps the direction back
    // to (u, v), which rounding moves, most near the poles, where atan2 of a direction's small
    // x and z is ill-conditioned: on the sun's steep slope up to 1e-4 of L (the pdf's tolerance
    // below allows the same round trip).
    expect_rgb_near(s->L, light.escaped(s->wi), 1e-3f * std::max(1.0f, max_component(s->L)));
    float pdf = -1;
    expect_rgb_near(light.escaped(s->wi, pdf), light.escaped(s->wi), 0.0f);
    EXPECT_EQ(pdf, light.pdf_escaped(s->wi));
    EXPECT_NEAR(s->pdf, light.pdf_escaped(s->wi), 1e-3f * s->pdf);
    EXPECT_NEAR(s->pdf, light.pdf_li(p, s->point, Vec3(0.0f)), 1e-3f * s->pdf);
  }
}

TEST(EnvironmentLight, the_sun_texel_is_drawn_towards_where_the_rotation_puts_it) {
  Environment e = gradient_with_sun();
  e.to_world = rotation_about(Vec3(1, 0, 0), 90);
  const EnvironmentLight light(e);
  const Vec3 sun = e.to_world.vector(texel_direction(7, 4, 32, 16));
  Pcg32 rng(9, 9);
  int near_sun = 0, n = 20000;
  for (int i = 0; i < n; ++i) {
    const auto s = light.sample_li(Vec3(0.0f), rng.next_float(), rng.next_float());
    // The sun's interpolated light fills the four cells around its texel, one texel (11.25
    // degrees of longitude, 12 of latitude) each way: within 16 degrees of it.
    if (s && dot(s->wi, sun) > std::cos(16.0 * kPiD / 180)) ++near_sun;
  }
  // The sun carries most of the luminance x sin(theta) weight.
  EXPECT_GT(near_sun, n / 2);
}

// --- Sampling against its pdf ---

TEST(EnvironmentLight, sampled_directions_follow_pdf_escaped_by_a_chi2_test_at_1_percent) {
  const Environment e = gradient_with_sun();
  const EnvironmentLight light(e);
  // Bins twice as fine as the texels in u and v: a sample landing in the wrong half of its
  // texel shows up too.
  expect_samples_follow_pdf(light, e, 64, 32, 1'000'000, 11);
}

TEST(EnvironmentLight, a_rotated_and_oddly_sized_map_passes_the_chi2_test_too) {
  Environment e = gradient_with_sun(40, 20);
  e.to_world = rotation_about(Vec3(0.3f, -1, 0.5f), 123);
  const EnvironmentLight light(e);
  expect_samples_follow_pdf(light, e, 40, 20, 500'000, 12);
}

TEST(EnvironmentLight, the_chi2_test_rejects_a_sampler_that_ignores_sin_theta) {
  // A pdf that forgets the sin(theta) of the texel rows, checked against the right sampler:
  // the test must be able to fail.
  const Environment e = gradient_with_sun();
  const EnvironmentLight light(e);
  constexpr int kBinsU = 32, kBinsV = 16, kSamples = 200'000;
  std::vector<double> observed(kBinsU * kBinsV, 0.0);
  Pcg32 rng(3, 3);
  for (int i = 0; i < kSamples; ++i) {
    const auto s = light.sample_li(Vec3(0.0f), rng.next_float(), rng.next_float());
    double u, v;
    uv_of(s->wi, u, v);
    observed[size_t(std::min(kBinsV - 1, int(v * kBinsV))) * kBinsU + size_t(std::min(kBinsU - 1, int(u * kBinsU)))] += 1;
  }
  double total = 0;
  std::vector<double> expected(observed.size());
  for (int y = 0; y < kBinsV; ++y)
    for (int x = 0; x < kBinsU; ++x) total += expected[size_t(y) * kBinsU + x] = luminance(e.texel(x, y));
  double chi2 = 0;
  for (size_t i = 0; i < observed.size(); ++i) {
    const double ex = expected[i] / total * kSamples;
    chi2 += (observed[i] - ex) * (observed[i] - ex) / ex;
  }
  EXPECT_GT(chi2, chi2_critical_at_1_percent(observed.size() - 1));
}

TEST(EnvironmentLight, pdf_escaped_integrates_to_one_over_the_sphere) {
  for (const bool constant : {false, true}) {
    Environment e = constant ? Environment{} : gradient_with_sun();
    if (constant) e.constant = Rgb(0.3f, 0.4f, 0.5f);
    e.to_world = rotation_about(Vec3(1, 1, 0), 40);
    const EnvironmentLight light(e);
    // Midpoint rule over world (cos theta, phi): cells of equal solid angle.
    constexpr int kZ = 2048, kPhi = 4096;
    double sum = 0;
    for (int i = 0; i < kZ; ++i) {
      const double z = -1 + (i + 0.5) * 2.0 / kZ, r = std::sqrt(std::max(0.0, 1 - z * z));
      for (int j = 0; j < kPhi; ++j) {
        const double phi = (j + 0.5) * 2 * kPiD / kPhi;
        sum += light.pdf_escaped(Vec3(float(r * std::cos(phi)), float(r * std::sin(phi)), float(z)));
      }
    }
    const double integral = sum * (2.0 / kZ) * (2 * kPiD / kPhi);
    EXPECT_NEAR(integral, 1.0, 2e-3) << (constant ? "constant" : "image");
    ::testing::Test::RecordProperty(constant ? "constant_integral" : "image_integral", std::to_string(integral));
  }
}

// --- What physics predicts ---

// Irradiance on a plane facing up under a constant environment of radiance L: the integral of
// L cos(theta) over the hemisphere, pi L.
TEST(EnvironmentLight, a_constant_environment_gives_an_upward_plane_the_irradiance_pi_l) {
  Environment e;
  e.constant = Rgb(0.2f, 0.5f, 1.0f);
  e.intensity = 2;
  const EnvironmentLight light(e);
  const Vec3 n(0, 0, 1);
  constexpr int kSamples = 1'000'000;
  double sum[3] = {0, 0, 0};
  Pcg32 rng(17, 0);
  for (int i = 0; i < kSamples; ++i) {
    const auto s = light.sample_li(Vec3(0.0f), rng.next_float(), rng.next_float());
    ASSERT_TRUE(s);
    const float c = dot(s->wi, n);
    if (c <= 0) continue;  // below the plane: the plane itself occludes it
    sum[0] += s->L.x * c / s->pdf, sum[1] += s->L.y * c / s->pdf, sum[2] += s->L.z * c / s->pdf;
  }
  // Relative standard error sqrt(8/3 - 1) / sqrt(N) = 0.13%: 0.6% is 4.6 sigma.
  const double expected[3] = {kPiD * 0.4, kPiD * 1.0, kPiD * 2.0};
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(sum[c] / kSamples, expected[c], 6e-3 * expected[c]) << "channel " << c;
  ::testing::Test::RecordProperty("irradiance_over_pi_L", std::to_string(sum[2] / kSamples / expected[2]));
}

// The same estimate under the image, importance-sampled, against the exact integral of the
// interpolated radiance times cos (fine midpoint quadrature over (u, v)).
TEST(EnvironmentLight, importance_sampled_irradiance_under_an_image_matches_quadrature) {
  const Environment e = gradient_with_sun();
  const EnvironmentLight light(e);
  const Vec3 n = normalize(Vec3(0.3f, 1, -0.2f));  // env +Y is up
  double exact = 0;
  constexpr int kU = 2048, kV = 1024;
  for (int j = 0; j < kV; ++j)
    for (int i = 0; i < kU; ++i) {
      const double u = (i + 0.5) / kU, v = (j + 0.5) / kV;
      const double c = std::max(0.0f, dot(direction_of(u, v), n));
      exact += luminance(e.lookup(float(u), float(v))) * c * 2 * kPiD * kPiD * std::sin(kPiD * v) / (double(kU) * kV);
    }
  constexpr int kSamples = 400'000;
  double sum = 0, sum2 = 0;
  Pcg32 rng(23, 0);
  for (int i = 0; i < kSamples; ++i) {
    const auto s = light.sample_li(Vec3(0.0f), rng.next_float(), rng.next_float());
    ASSERT_TRUE(s);
    const double f = luminance(s->L) * std::max(0.0f, dot(s->wi, n)) / s->pdf;
    sum += f, sum2 += f * f;
  }
  const double mean = sum / kSamples, sigma = std::sqrt((sum2 / kSamples - mean * mean) / kSamples);
  EXPECT_NEAR(mean, exact, 4 * sigma + 1e-3 * exact) << "sigma " << sigma;
  ::testing::Test::RecordProperty("irradiance_relative_error", std::to_string((mean - exact) / exact));
}

// E[L / pdf] over the sphere, importance-sampled, against the exact integral of the bilinear
// map, in closed form: over u the interpolant of a row integrates to the mean R_j of its
// texels; between rows j and j + 1 (v_j = j / (H - 1), spacing dv) it is linear in v, so band j
// gives 2 pi^2 [R_j S0 + (R_j+1 - R_j) S1 / dv] with S0 = the integral of sin(pi v) over the
// band and S1 = that of (v - v_j) sin(pi v).
TEST(EnvironmentLight, the_mean_of_radiance_over_pdf_is_the_exact_integral_of_the_bilinear_map) {
  for (const bool sun : {true, false}) {
    Environment e = gradient_with_sun(24, 12);
    if (!sun)
      for (int c = 0; c < 3; ++c) e.rgb[(size_t(4) * 24 + 7) * 3 + size_t(c)] = 0.5f;
    const EnvironmentLight light(e);
    const int w = e.width, h = e.height;
    const double dv = 1.0 / (h - 1);
    double exact[3] = {0, 0, 0};
    for (int c = 0; c < 3; ++c)
      for (int j = 0; j + 1 < h; ++j) {
        double r0 = 0, r1 = 0;
        for (int x = 0; x < w; ++x) r0 += e.texel(x, j)[c] / w, r1 += e.texel(x, j + 1)[c] / w;
        const double v0 = j * dv, v1 = (j + 1) * dv;
        const double s0 = (std::cos(kPiD * v0) - std::cos(kPiD * v1)) / kPiD;
        const double s1 = -dv * std::cos(kPiD * v1) / kPiD + (std::sin(kPiD * v1) - std::sin(kPiD * v0)) / (kPiD * kPiD);
        exact[c] += 2 * kPiD * kPiD * (r0 * s0 + (r1 - r0) * s1 / dv);
      }
    constexpr int kSamples = 400'000;
    double sum[3] = {0, 0, 0}, sum2[3] = {0, 0, 0};
    Pcg32 rng(29, sun ? 1 : 2);
    for (int i = 0; i < kSamples; ++i) {
      const auto s = light.sample_li(Vec3(0.0f), rng.next_float(), rng.next_float());
      ASSERT_TRUE(s);
      for (int c = 0; c < 3; ++c) {
        const double f = s->L[c] / s->pdf;
        sum[c] += f, sum2[c] += f * f;
      }
    }
    for (int c = 0; c < 3; ++c) {
      const double mean = sum[c] / kSamples, sigma = std::sqrt((sum2[c] / kSamples - mean * mean) / kSamples);
      EXPECT_NEAR(mean, exact[c], 4 * sigma) << (sun ? "with" : "without") << " the sun, channel " << c;
      ::testing::Test::RecordProperty(std::string(sun ? "sun" : "sky") + "_z" + std::to_string(c),
                                      std::to_string((mean - exact[c]) / sigma));
    }
  }
}

// The sampling must reach every direction the interpolated radiance lights: one bright texel
// in a black map lights the four cells around it, up to the next texel each way, and the pdf
// must be positive over all of them, and zero beyond them (on their edges, where the radiance
// has fallen to 0, it may be either).
TEST(EnvironmentLight, the_pdf_is_positive_wherever_the_interpolated_radiance_is) {
  Environment e;
  e.width = 16;
  e.height = 9;
  e.rgb.assign(size_t(e.width) * size_t(e.height) * 3, 0.0f);
  for (int c = 0; c < 3; ++c) e.rgb[(size_t(3) * 16 + 5) * 3 + size_t(c)] = 1.0f;
  const EnvironmentLight light(e);
  int lit = 0;
  for (int j = 1; j < 400; ++j)
    for (int i = 0; i < 800; ++i) {
      const double u = (i + 0.5) / 800, v = j / 400.0;
      const Vec3 w = direction_of(u, v);
      const bool bright = max_component(e.radiance(w)) > 0;
      lit += bright;
      if (bright) ASSERT_GT(light.pdf_escaped(w), 0.0f) << "u " << u << ", v " << v;
      // Texel (5, 3) sits at u = 5.5/16, v = 3/8: its cells span a texel each way.
      const bool near = u >= 4.5 / 16 - 1e-6 && u <= 6.5 / 16 + 1e-6 && v >= 2 / 8.0 - 1e-6 && v <= 4 / 8.0 + 1e-6;
      if (!near) ASSERT_EQ(light.pdf_escaped(w), 0.0f) << "u " << u << ", v " << v;
    }
  EXPECT_GT(lit, 0);
}

TEST(EnvironmentLight, a_black_environment_draws_nothing) {
  Environment e = gradient_with_sun();
  std::fill(e.rgb.begin(), e.rgb.end(), 0.0f);
  const EnvironmentLight light(e);
  EXPECT_FALSE(light.sample_li(Vec3(0.0f), 0.5f, 0.5f));
  EXPECT_EQ(light.pdf_escaped(Vec3(0, 1, 0)), 0.0f);
}

// --- The procedural studio environment ---

TEST(StudioEnvironment, the_rotation_for_up_takes_plus_y_to_up) {
  for (const Vec3& up : {Vec3(0, 0, 1), Vec3(0, 1, 0), Vec3(0, -1, 0), Vec3(1, 0, 0), Vec3(0.3f, -0.5f, 2.0f)}) {
    const Affine3 r = environment_rotation_for_up(up);
    EXPECT_NEAR(length(r.vector(Vec3(0, 1, 0)) - normalize(up)), 0.0f, 1e-5f);
    EXPECT_NEAR(r.determinant(), 1.0f, 1e-5f);
  }
}

TEST(StudioEnvironment, is_bright_above_neutral_at_the_horizon_and_dark_below) {
  const Environment e = studio_environment(Vec3(0, 0, 1), 2.0f, 128);
  ASSERT_TRUE(e.present());
  EXPECT_EQ(e.width, 2 * e.height);
  EXPECT_NEAR(e.radiance(Vec3(0, 0, 1)).x, 2.0f * 1.0f, 0.05f);
  EXPECT_NEAR(e.radiance(normalize(Vec3(0, 1, 0.001f))).x, 2.0f * 0.6f, 0.15f);
  EXPECT_NEAR(e.radiance(Vec3(0, 0, -1)).x, 2.0f * 0.15f, 0.05f);
  // The soft box draws many of the light's samples.
  const EnvironmentLight light(e);
  const Vec3 box = e.to_world.vector(environment_uv_to_direction(0.375f, 0.25f));
  Pcg32 rng(1, 1);
  int towards_box = 0;
  for (int i = 0; i < 10000; ++i) {
    const auto s = light.sample_li(Vec3(0.0f), rng.next_float(), rng.next_float());
    ASSERT_TRUE(s);
    towards_box += dot(s->wi, box) > 0.9f;
  }
  // The box's cap is 5% of the sphere and holds about a fifth of the light (2,134 of these
  // 10,000 samples; uniform sampling would put 500 there).
  EXPECT_GT(towards_box, 1500) << towards_box;
  ::testing::Test::RecordProperty("towards_box", towards_box);
}

// --- The scene's lights and the Whitted integrator ---

TEST(EnvironmentLight, make_lights_puts_the_environment_last) {
  Scene scene;
  scene.point_lights.push_back(PointLight{});
  scene.environment.constant = Rgb(1.0f);
  const auto lights = make_lights(scene);
  ASSERT_EQ(lights.size(), 2u);
  EXPECT_FALSE(lights[0]->is_infinite());
  EXPECT_TRUE(lights[1]->is_infinite());
  EXPECT_EQ(lights[0]->escaped(Vec3(0, 0, 1)), Rgb(0.0f));
  EXPECT_EQ(lights[0]->pdf_escaped(Vec3(0, 0, 1)), 0.0f);
  scene.environment.constant = Rgb(0.0f);
  EXPECT_EQ(make_lights(scene).size(), 1u);
}

const char* const kMirrorScene = R"({
  "camera": {"from": [0, -4, 0], "at": [0, 0, 0], "up": [0, 0, 1], "fov": 60},
  "render": {"width": 32, "height": 32, "spp": 1},
  "background": [0.9, 0.0, 0.9],
  "environment": ENV,
  "materials": {"mirror": {"color": [1, 1, 1], "kd": 0, "ks": 1, "shininess": 0}},
  "shapes": [{"type": "sphere", "center": [0, 0, 0], "radius": 0.5, "material": "mirror"}]
})";

std::string mirror_scene(const std::string& environment) {
  std::string s = kMirrorScene;
  return s.replace(s.find("ENV"), 3, environment);
}

TEST(WhittedEnvironment, rays_that_miss_see_the_environment_instead_of_the_background) {
  const Scene scene = read_json_scene(mirror_scene(R"({"color": [0.25, 0.5, 0.75], "intensity": 2})"), "mirror.json");
  const Film film = testing::render_with_embree(scene, 1);
  expect_rgb_near(film.at(0, 0), Rgb(0.5f, 1.0f, 1.5f), 1e-5f);      // a corner: a camera ray that misses
  expect_rgb_near(film.at(16, 16), Rgb(0.5f, 1.0f, 1.5f), 1e-3f);    // the mirror's centre reflects it
}

TEST(WhittedEnvironment, a_mirror_reflects_the_sky_above_and_the_ground_below) {
  // Z up: the rotation puts the image's top at +Z. The image: white sky, black ground.
  Scene scene = read_json_scene(mirror_scene(R"({"color": [1, 1, 1], "rotation": {"axis": [1, 0, 0], "angle": 90}})"),
                                "mirror.json");
  Environment& e = scene.environment;
  e = labelled(8, 4);
  e.to_world = rotation_about(Vec3(1, 0, 0), 90);
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 8; ++x)
      for (int c = 0; c < 3; ++c) e.rgb[(size_t(y) * 8 + size_t(x)) * 3 + size_t(c)] = y < 2 ? 1.0f : 0.0f;
  const Film film = testing::render_with_embree(scene, 1);
  // Image rows from the top: the sphere's upper part reflects the sky, its lower part the ground.
  EXPECT_GT(film.at(16, 12).x, 0.5f);
  EXPECT_LT(film.at(16, 20).x, 0.5f);
  // Missed camera rays: the top of the frame looks up a little, the bottom down.
  EXPECT_GT(film.at(16, 0).x, 0.5f);
  EXPECT_LT(film.at(16, 31).x, 0.5f);
}

// --- The JSON scene format ---

class EnvironmentJson : public ::testing::Test {
 protected:
  void SetUp() override { folder_ = testing::temporary_folder("environment-json"); }
  void TearDown() override {
    std::error_code ignored;
    fs::remove_all(folder_, ignored);
  }
  fs::path write(const std::string& name, const std::string& text) const {
    const fs::path path = folder_ / name;
    fs::create_directories(path.parent_path());
    std::ofstream(path, std::ios::binary) << text;
    return path;
  }
  // An image through OpenImageIO: float EXR or 8-bit PNG (channels per pixel, rows from the top).
  void write_image(const std::string& name, int width, int height, int channels, const std::vector<float>& pixels) {
    const fs::path path = folder_ / name;
    fs::create_directories(path.parent_path());
    const bool png = path.extension() == ".png";
    auto out = OIIO::ImageOutput::create(path.string());
    ASSERT_TRUE(out) << OIIO::geterror();
    OIIO::ImageSpec spec(width, height, channels, png ? OIIO::TypeDesc::UINT8 : OIIO::TypeDesc::FLOAT);
    ASSERT_TRUE(out->open(path.string(), spec)) << out->geterror();
    ASSERT_TRUE(out->write_image(OIIO::TypeDesc::FLOAT, pixels.data())) << out->geterror();
    ASSERT_TRUE(out->close());
  }
  std::string scene_error(const std::string& environment, const std::string& name = "scene.json") {
    const fs::path scene = write(name, R"({"environment": )" + environment + "}");
    try {
      read_json_scene_file(scene.string());
    } catch (const SceneError& e) {
      return e.what();
    }
    ADD_FAILURE() << "no error for " << environment;
    return "";
  }
  fs::path folder_;
};

TEST_F(EnvironmentJson, a_color_an_intensity_and_a_bare_array_are_constant_environments) {
  const Scene a = read_json_scene(R"({"environment": {"color": [0.1, 0.2, 0.3], "intensity": 4}})", "a.json");
  EXPECT_TRUE(a.environment.present());
  EXPECT_FALSE(a.environment.has_image());
  EXPECT_EQ(a.environment.constant, Rgb(0.1f, 0.2f, 0.3f));
  EXPECT_EQ(a.environment.intensity, 4.0f);
  const Scene b = read_json_scene(R"({"environment": [0.5, 0.5, 1]})", "b.json");
  EXPECT_EQ(b.environment.constant, Rgb(0.5f, 0.5f, 1.0f));
  EXPECT_EQ(b.environment.intensity, 1.0f);
  const Scene none = read_json_scene(R"({"background": [1, 0, 0]})", "c.json");
  EXPECT_FALSE(none.environment.present());
}

TEST_F(EnvironmentJson, an_exr_is_read_relative_to_the_scene_with_its_rotation) {
  std::vector<float> pixels(8 * 4 * 3);
  for (size_t i = 0; i < pixels.size(); ++i) pixels[i] = float(i) * 0.5f;
  write_image("maps/sky.exr", 8, 4, 3, pixels);
  const fs::path scene = write("scene.json", R"({"environment": {"file": "maps/sky.exr", "intensity": 3,
      "rotation": [[1, 0, 0], [0, 0, -1], [0, 1, 0]]}})");
  const Scene s = read_json_scene_file(scene.string());
  ASSERT_TRUE(s.environment.has_image());
  EXPECT_EQ(s.environment.width, 8);
  EXPECT_EQ(s.environment.height, 4);
  EXPECT_EQ(s.environment.rgb, pixels);
  EXPECT_EQ(s.environment.intensity, 3.0f);
  // Rows world <- env: env +Y goes to world +Z.
  const Vec3 up = s.environment.to_world.vector(Vec3(0, 1, 0));
  EXPECT_NEAR(up.z, 1.0f, 1e-6f);
  EXPECT_NE(std::find(s.input_files.begin(), s.input_files.end(), (folder_ / "maps/sky.exr").lexically_normal().string()),
            s.input_files.end());
  // The same rotation by axis and angle.
  const Scene t = read_json_scene(R"({"environment": {"color": 1, "rotation": {"axis": [1, 0, 0], "angle": 90}}})", "t.json");
  const Vec3 up2 = t.environment.to_world.vector(Vec3(0, 1, 0));
  EXPECT_NEAR(up2.z, 1.0f, 1e-6f);
}

TEST_F(EnvironmentJson, a_radiance_hdr_file_is_read_as_linear_radiance) {
  std::vector<float> pixels(8 * 4 * 3);
  for (size_t i = 0; i < pixels.size(); ++i) pixels[i] = 0.25f * float(1 + i % 7);
  write_image("sky.hdr", 8, 4, 3, pixels);
  const Scene s = read_json_scene_file(write("scene.json", R"({"environment": {"file": "sky.hdr"}})").string());
  ASSERT_TRUE(s.environment.has_image());
  ASSERT_EQ(s.environment.rgb.size(), pixels.size());
  // RGBE keeps 8 bits of mantissa per channel.
  for (size_t i = 0; i < pixels.size(); ++i) EXPECT_NEAR(s.environment.rgb[i], pixels[i], 0.01f * pixels[i]) << i;
}

TEST_F(EnvironmentJson, an_8_bit_png_is_decoded_from_srgb_and_grey_becomes_rgb) {
  write_image("grey.png", 4, 2, 1, std::vector<float>(8, 128.0f / 255.0f));
  const Scene s = read_json_scene_file(write("scene.json", R"({"environment": {"file": "grey.png"}})").string());
  ASSERT_TRUE(s.environment.has_image());
  // sRGB 128/255 is linear 0.2158.
  expect_rgb_near(s.environment.texel(3, 1), Rgb(0.21586f), 1e-4f);
}

TEST_F(EnvironmentJson, a_missing_image_names_the_scene_the_key_and_the_file) {
  const std::string message = scene_error(R"({"file": "nowhere/sky.exr"})");
  EXPECT_NE(message.find("scene.json: scene.environment.file: "), std::string::npos) << message;
  EXPECT_NE(message.find("nowhere/sky.exr"), std::string::npos) << message;
  EXPECT_EQ(message.find('\n'), std::string::npos) << message;
}

TEST_F(EnvironmentJson, an_unreadable_or_square_image_is_refused) {
  write("broken.exr", "not an image at all");
  const std::string broken = scene_error(R"({"file": "broken.exr"})");
  EXPECT_NE(broken.find("scene.environment.file: "), std::string::npos) << broken;
  EXPECT_NE(broken.find("broken.exr"), std::string::npos) << broken;
  write_image("square.exr", 4, 4, 3, std::vector<float>(48, 1.0f));
  const std::string square = scene_error(R"({"file": "square.exr"})");
  EXPECT_NE(square.find("scene.environment.file: "), std::string::npos) << square;
  EXPECT_NE(square.find("2:1"), std::string::npos) << square;
}

TEST_F(EnvironmentJson, bad_values_name_their_key) {
  EXPECT_NE(scene_error(R"({"color": 1, "intensity": -1})").find("scene.environment.intensity: must not be negative"),
            std::string::npos);
  EXPECT_NE(scene_error(R"({"color": 1, "intensity": "bright"})").find("scene.environment.intensity: expected a number"),
            std::string::npos);
  EXPECT_NE(scene_error(R"({"color": [1, -1, 0]})").find("scene.environment.color: must not be negative"),
            std::string::npos);
  EXPECT_NE(scene_error(R"({"color": 1, "rotation": [[1, 0, 0], [0, 2, 0], [0, 0, 1]]})")
                .find("scene.environment.rotation: is not a rotation"),
            std::string::npos);
  EXPECT_NE(scene_error(R"({"color": 1, "rotation": [[1, 0, 0], [0, 1, 0], [0, 0, -1]]})")
                .find("scene.environment.rotation: is not a rotation"),
            std::string::npos);
  EXPECT_NE(scene_error(R"({"file": "a.exr", "color": 1})").find("scene.environment.color: "), std::string::npos);
  EXPECT_NE(scene_error(R"({"colour": 1})").find("scene.environment.colour: unknown key"), std::string::npos);
  EXPECT_NE(scene_error(R"({})").find("scene.environment: needs"), std::string::npos);
  EXPECT_NE(scene_error(R"("sky.exr")").find("scene.environment: expected"), std::string::npos);
}

TEST_F(EnvironmentJson, the_cli_reports_a_missing_image_on_one_line_and_exits_1) {
  const fs::path scene = write("scene.json", R"({"camera": {"from": [0, -5, 0], "at": [0, 0, 0], "up": [0, 0, 1]},
      "environment": {"file": "sky.exr"},
      "shapes": [{"type": "sphere", "center": [0, 0, 0], "radius": 1}]})");
  const fs::path out = folder_ / "out.png";
  const testing::CommandResult result =
      testing::run_durer("render '" + scene.string() + "' --width 8 --height 8 -o '" + out.string() + "'");
  EXPECT_EQ(result.exit_code, 1) << result.output;
  EXPECT_NE(result.output.find("scene.json: scene.environment.file: "), std::string::npos) << result.output;
  EXPECT_NE(result.output.find("sky.exr"), std::string::npos) << result.output;
  int lines = 0;
  for (char c : result.output) lines += c == '\n';
  EXPECT_LE(lines, 1) << result.output;
  EXPECT_FALSE(fs::exists(out));
}

}  // namespace
}  // namespace durer
