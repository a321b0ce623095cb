// Multiple-scattering energy compensation of the GGX conductor and dielectric (Turquin 2019;
// shading/microfacet_albedo.h): the albedo tables are what integrating durer's own
// single-scattering BSDFs gives, and with compensation a white conductor and a clear
// dielectric interface are white furnaces, returning all the light they receive within 0.5%
// at every roughness and incidence; without it they lose what single scattering loses.
//
// The tables are generated here: DURER_UPDATE_ALBEDO_TABLES=1 build/bin/microfacet_energy_test
// --gtest_filter=MicrofacetAlbedoTables.* rewrites shading/microfacet_albedo_tables.cpp (then
// rebuild). Each entry is the mean sample() weight of the uncompensated BSDF with Transport::
// Importance (the energy R + T), from 8 randomly shifted copies of an 8,192-point Halton set
// (bases 2, 3, 5 for uc, u1, u2); the spread of the 8 copies gives each entry's standard error.
#include <gtest/gtest.h>

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "renderer/random.h"
#include "renderer/sampling.h"
#include "shading/bsdfs.h"
#include "shading/microfacet_albedo.h"

namespace durer {
namespace {

namespace ma = microfacet_albedo;

const Frame kUp = Frame::from_normal({0, 0, 1});

Vec3 direction(float cos_theta) {
  const float sin_theta = std::sqrt(std::max(0.0f, 1.0f - cos_theta * cos_theta));
  return kUp.to_world({sin_theta * std::cos(0.7f), sin_theta * std::sin(0.7f), cos_theta});
}

ConductorBSDF white_conductor(float alpha, bool compensated) {
  return ConductorBSDF(kUp, alpha, alpha, ConductorFresnel::schlick(Rgb(1.0f)), compensated);
}
DielectricBSDF clear_dielectric(float eta, float alpha, bool compensated) {
  return DielectricBSDF(kUp, eta, alpha, Rgb(1.0f), false, Transport::Importance, compensated);
}

struct Estimate {
  double mean = 0, standard_error = 0;
};

// Plain Monte Carlo: the mean sample() weight (green channel) with its standard error.
Estimate albedo(const BSDF& bsdf, const Vec3& wo, int n, uint64_t seed) {
  Pcg32 rng(seed, 11);
  double sum = 0, sum2 = 0;
  for (int i = 0; i < n; ++i) {
    const float uc = rng.next_float(), u1 = rng.next_float(), u2 = rng.next_float();
    const auto s = bsdf.sample(wo, uc, u1, u2);
    const double w = s ? s->weight.y : 0.0;
    sum += w;
    sum2 += w * w;
  }
  const double mean = sum / n;
  return {mean, std::sqrt(std::max(0.0, sum2 / n - mean * mean) / (n - 1))};
}

// ---------------------------------------------------------------------------------------------
// The generator

double radical_inverse(uint32_t i, uint32_t base) {
  double inv = 1.0 / base, f = inv, r = 0;
  for (; i > 0; i /= base, f *= inv) r += f * double(i % base);
  return r;
}

// Randomised quasi-Monte Carlo: kShifts Cranley–Patterson rotations of a Halton set.
constexpr int kShifts = 8, kPoints = 8192;

Estimate qmc_albedo(const BSDF& bsdf, const Vec3& wo, uint64_t seed) {
  Pcg32 rng(seed, 5);
  double sum = 0, sum2 = 0;
  for (int k = 0; k < kShifts; ++k) {
    const double shift[3] = {rng.next_float(), rng.next_float(), rng.next_float()};
    double mean = 0;
    for (int i = 0; i < kPoints; ++i) {
      float u[3];
      const uint32_t bases[3] = {2, 3, 5};
      for (int d = 0; d < 3; ++d) {
        double x = radical_inverse(uint32_t(i), bases[d]) + shift[d];
        x -= std::floor(x);
        u[d] = std::min(float(x), 0.99999994f);
      }
      const auto s = bsdf.sample(wo, u[0], u[1], u[2]);
      mean += s ? s->weight.y : 0.0;
    }
    mean /= kPoints;
    sum += mean;
    sum2 += mean * mean;
  }
  const double mean = sum / kShifts;
  return {mean, std::sqrt(std::max(0.0, sum2 / kShifts - mean * mean) / (kShifts - 1))};
}

std::string format_table(const std::vector<float>& values, size_t offset, int rows) {
  std::ostringstream out;
  out << "{\n";
  for (int r = 0; r < rows; ++r) {
    out << "    {";
    for (int i = 0; i < ma::kMu; ++i) {
      char b[16];
      std::snprintf(b, sizeof b, "%.6ff", values[offset + size_t(r) * ma::kMu + size_t(i)]);
      out << (i ? ", " : "") << b;
    }
    out << "}" << (r + 1 < rows ? ",\n" : "\n");
  }
  out << "  }";
  return out.str();
}

// Disabled, so that ctest lists it as such rather than as skipped: it runs only when asked for
// (--gtest_also_run_disabled_tests) and with DURER_UPDATE_ALBEDO_TABLES=1.
TEST(MicrofacetAlbedoTables, DISABLED_generate_when_asked) {
  const char* update = std::getenv("DURER_UPDATE_ALBEDO_TABLES");
  if (!update || std::string(update) != "1") GTEST_SKIP() << "DURER_UPDATE_ALBEDO_TABLES=1 rewrites the tables";
  const size_t plane = size_t(ma::kAlpha) * ma::kMu;
  std::vector<float> conductor(plane), enter(ma::kEta * plane), exit(ma::kEta * plane);
  std::vector<double> error(plane + 2 * ma::kEta * plane);
  tbb::parallel_for(0, int(plane + 2 * ma::kEta * plane), [&](int n) {
    const int table = n < int(plane) ? 0 : 1 + (n - int(plane)) / int(ma::kEta * plane);
    const int rest = table == 0 ? n : (n - int(plane)) % int(ma::kEta * plane);
    const int k = rest / int(plane), j = (rest / ma::kMu) % ma::kAlpha, i = rest % ma::kMu;
    const float mu = ma::mu_at(i), alpha = ma::alpha_at(j);
    Estimate e;
    if (table == 0) {
      e = qmc_albedo(white_conductor(alpha, false), direction(mu), uint64_t(n));
      conductor[size_t(rest)] = float(e.mean);
    } else {
      // Seen from outside (wo above, eta > 1) or from inside (wo below: relative index 1 / eta).
      e = qmc_albedo(clear_dielectric(ma::eta_at(k), alpha, false), direction(table == 1 ? mu : -mu), uint64_t(n));
      (table == 1 ? enter : exit)[size_t(rest)] = float(e.mean);
    }
    error[size_t(n)] = e.standard_error;
  });
  const double worst = *std::max_element(error.begin(), error.end());
  std::ostringstream out;
  out << "// Generated by tests/microfacet_energy_test.cpp (DURER_UPDATE_ALBEDO_TABLES=1): the directional\n"
         "// albedo of durer's single-scattering GGX BSDFs on the grids of shading/microfacet_albedo.h, each\n"
         "// entry the mean sample() weight (Transport::Importance) over "
      << kShifts << " shifted copies of a " << kPoints
      << "-point\n// Halton set; the largest standard error of an entry is " << worst
      << ". Do not edit by hand.\n"
         "#include \"shading/microfacet_albedo.h\"\n\n"
         "namespace durer {\nnamespace microfacet_albedo {\n\n"
         "// A conductor with F = 1: [alpha][cos theta_o].\n"
         "const float kConductor[kAlpha][kMu] = "
      << format_table(conductor, 0, ma::kAlpha) << ";\n\n";
  for (int t = 0; t < 2; ++t) {
    out << (t == 0 ? "// A dielectric seen from the less dense side: [eta][alpha][cos theta_o].\n"
                     "const float kDielectricEnter[kEta][kAlpha][kMu] = {\n"
                   : "// The same interface seen from the denser side (relative index 1 / eta).\n"
                     "const float kDielectricExit[kEta][kAlpha][kMu] = {\n");
    for (int k = 0; k < ma::kEta; ++k)
      out << "  " << format_table(t == 0 ? enter : exit, size_t(k) * plane, ma::kAlpha) << (k + 1 < ma::kEta ? ",\n" : "\n");
    out << "};\n\n";
  }
  out << "}  // namespace microfacet_albedo\n}  // namespace durer\n";
  std::ofstream(std::string(DURER_SOURCE_DIR) + "/shading/microfacet_albedo_tables.cpp") << out.str();
  std::printf("[ measured ] albedo tables written; largest standard error %.2g\n", worst);
}

// ---------------------------------------------------------------------------------------------
// The tables against a fresh, independent integration

// A few entries, re-integrated by plain Monte Carlo with another sampler: the table agrees
// within 4 standard errors of the new estimate (the table's own error is 10× smaller).
TEST(MicrofacetAlbedoTables, entries_are_what_integrating_the_bsdf_gives) {
  constexpr int kN = 200000;
  struct Entry {
    int table, k, j, i;
  };
  int checked = 0;
  for (const Entry& e : {Entry{0, 0, 19, 15}, {0, 0, 9, 9}, {0, 0, 3, 4}, {0, 0, 15, 2}, {1, 3, 19, 15},
                         {1, 4, 10, 11}, {1, 10, 6, 6}, {1, 0, 15, 3}, {2, 3, 19, 15}, {2, 4, 10, 11},
                         {2, 10, 12, 13}, {2, 7, 5, 5}}) {
    const float mu = ma::mu_at(e.i), alpha = ma::alpha_at(e.j), eta = ma::eta_at(e.k);
    float table;
    Estimate fresh;
    const uint64_t seed = uint64_t(1000 + 97 * checked);
    if (e.table == 0) {
      table = ma::kConductor[e.j][e.i];
      fresh = albedo(white_conductor(alpha, false), direction(mu), kN, seed);
    } else {
      table = (e.table == 1 ? ma::kDielectricEnter : ma::kDielectricExit)[e.k][e.j][e.i];
      fresh = albedo(clear_dielectric(eta, alpha, false), direction(e.table == 1 ? mu : -mu), kN, seed);
    }
    EXPECT_NEAR(table, fresh.mean, 4 * fresh.standard_error)
        << "table " << e.table << " eta " << eta << " alpha " << alpha << " cos " << mu;
    // The lookup at a grid point is the entry itself.
    const float looked_up = e.table == 0 ? ma::conductor(mu, alpha)
                                         : ma::dielectric(mu, alpha, e.table == 1 ? eta : 1.0f / eta);
    EXPECT_NEAR(looked_up, table, 2e-5f * table);
    ++checked;
  }
}

TEST(MicrofacetAlbedoTables, albedos_are_physical) {
  for (int j = 0; j < ma::kAlpha; ++j)
    for (int i = 0; i < ma::kMu; ++i) {
      EXPECT_GT(ma::kConductor[j][i], 0.0f);
      EXPECT_LE(ma::kConductor[j][i], 1.0005f);
      for (int k = 0; k < ma::kEta; ++k) {
        EXPECT_GT(ma::kDielectricEnter[k][j][i], 0.0f);
        EXPECT_LE(ma::kDielectricEnter[k][j][i], 1.0005f);
        EXPECT_GT(ma::kDielectricExit[k][j][i], 0.0f);
        EXPECT_LE(ma::kDielectricExit[k][j][i], 1.0005f);
      }
    }
  // The closed form at normal incidence and alpha 1 (tests/microfacet_bsdf_test.cpp): 1 − ln 2.
  EXPECT_NEAR(ma::kConductor[ma::kAlpha - 1][ma::kMu - 1], 1 - std::log(2.0), 1e-3);
}

// ---------------------------------------------------------------------------------------------
// White furnaces

const std::vector<float> kAlphas = {0.05f, 0.1f, 0.25f, 0.4f, 0.55f, 0.7f, 0.85f, 1.0f};
const std::vector<float> kCosines = {1.0f, 0.8f, 0.55f, 0.3f, 0.12f};

// Randomised QMC estimates (8 shifted Halton sets, as the generator's, but at roughnesses and
// angles between the grid's points, with other shifts): each within 0.5% of 1, its standard
// error below 0.1%, so the margin is at least 5 of them.
TEST(EnergyCompensation, white_rough_conductor_reflects_all_light_at_every_roughness) {
  double worst = 0;
  for (float alpha : kAlphas)
    for (float cos_o : kCosines) {
      const Estimate on = qmc_albedo(white_conductor(alpha, true), direction(cos_o), 7 + uint64_t(alpha * 100));
      EXPECT_NEAR(on.mean, 1.0, 0.005) << "alpha " << alpha << " cos " << cos_o << " ± " << on.standard_error;
      EXPECT_LT(on.standard_error, 0.001);
      worst = std::max(worst, std::fabs(on.mean - 1.0));
    }
  std::printf("[ measured ] compensated conductor (F = 1): largest |albedo − 1| %.4f\n", worst);
}

TEST(EnergyCompensation, clear_rough_dielectric_reflects_and_transmits_all_energy_from_either_side) {
  double worst = 0;
  for (float eta : {1.5f, 1.33f, 2.4f})
    for (float alpha : kAlphas)
      for (float cos_o : kCosines)
        for (float side : {1.0f, -1.0f}) {
          const Estimate on = qmc_albedo(clear_dielectric(eta, alpha, true), direction(side * cos_o),
                                         9 + uint64_t(alpha * 100 + eta * 10));
          EXPECT_NEAR(on.mean, 1.0, 0.005)
              << "eta " << eta << " alpha " << alpha << " cos " << side * cos_o << " ± " << on.standard_error;
          EXPECT_LT(on.standard_error, 0.001);
          worst = std::max(worst, std::fabs(on.mean - 1.0));
        }
  std::printf("[ measured ] compensated dielectric (R + T): largest |albedo − 1| %.4f\n", worst);
}

// Without the flag the BSDFs are the single-scattering models (the peers' GGX): the loss is
// what it was, e.g. 1 − ln 2 kept of the light at normal incidence and alpha 1.
TEST(EnergyCompensation, off_by_default_leaves_the_single_scattering_loss) {
  const ConductorBSDF plain(kUp, 1.0f, 1.0f, ConductorFresnel::schlick(Rgb(1.0f)));
  const Estimate e = albedo(plain, direction(1.0f), 200000, 3);
  EXPECT_NEAR(e.mean, 1 - std::log(2.0), 4 * e.standard_error);
  const DielectricBSDF glass(kUp, 1.5f, 1.0f);
  const DielectricBSDF off(kUp, 1.5f, 1.0f, Rgb(1.0f), false, Transport::Radiance, false);
  Pcg32 rng(4, 4);
  for (int n = 0; n < 200; ++n) {
    const Vec3 wo = direction(2 * rng.next_float() - 1), wi = direction(2 * rng.next_float() - 1);
    EXPECT_EQ(glass.eval(wo, wi), off.eval(wo, wi));
  }
  // And with compensation the dielectric's lobes grow by 1 / E, no more.
  const DielectricBSDF on(kUp, 1.5f, 1.0f, Rgb(1.0f), false, Transport::Radiance, true);
  const Vec3 wo = direction(0.6f), wi = direction(-0.5f);
  EXPECT_NEAR(on.eval(wo, wi).y, off.eval(wo, wi).y / ma::dielectric(0.6f, 1.0f, 1.5f), 1e-5f);
}

// A tinted conductor under compensation gains F0 (1 − E) / E of its single-scattering lobe:
// a coloured metal gets more saturated, and never exceeds 1 for F0 ≤ 1 (Turquin 2019, §3.2).
TEST(EnergyCompensation, tinted_conductor_gains_at_most_the_missing_energy) {
  const Rgb f0(0.95f, 0.64f, 0.54f);
  for (float alpha : {0.3f, 1.0f}) {
    const ConductorBSDF off(kUp, alpha, alpha, ConductorFresnel::schlick(f0), false);
    const ConductorBSDF on(kUp, alpha, alpha, ConductorFresnel::schlick(f0), true);
    const Estimate a = albedo(off, direction(0.9f), 100000, 5), b = albedo(on, direction(0.9f), 100000, 5);
    EXPECT_GT(b.mean, a.mean);
    EXPECT_LT(b.mean, 1.0);
  }
}

}  // namespace
}  // namespace durer
