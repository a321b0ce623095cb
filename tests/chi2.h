// Pearson's chi² goodness-of-fit test, as the BSDF sampling tests use it (pbrt-v4's
// bsdfs_test.cpp, Mitsuba's ChiSquareTest): observed against expected counts per cell, cells
// expecting fewer than 5 pooled into one so that the chi² approximation holds, and the p-value
// from the chi² distribution's upper tail.
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

namespace durer::testing {

// The regularised upper incomplete gamma function Q(a, x) = Gamma(a, x) / Gamma(a): the series
// of P(a, x) below x = a + 1, Legendre's continued fraction (evaluated by the modified Lentz
// method) above (Abramowitz & Stegun 6.5.29 and 6.5.31).
inline double gamma_q(double a, double x) {
  if (x <= 0) return 1.0;
  const double log_prefix = a * std::log(x) - x - std::lgamma(a);
  if (x < a + 1) {
    double term = 1.0 / a, sum = term;
    for (int n = 1; n < 10000 && std::fabs(term) > 1e-15 * std::fabs(sum); ++n) {
      term *= x / (a + n);
      sum += term;
    }
    return std::max(0.0, 1.0 - sum * std::exp(log_prefix));
  }
  constexpr double kTiny = 1e-300;
  double b = x + 1 - a, c = 1 / kTiny, d = 1 / b, h = d;
  for (int i = 1; i < 10000; ++i) {
    const double an = -i * (i - a);
    b += 2;
    d = an * d + b;
    if (std::fabs(d) < kTiny) d = kTiny;
    c = b + an / c;
    if (std::fabs(c) < kTiny) c = kTiny;
    d = 1 / d;
    const double delta = d * c;
    h *= delta;
    if (std::fabs(delta - 1) < 1e-15) break;
  }
  return std::exp(log_prefix) * h;
}

// P(X > chi2) for X chi²-distributed with dof degrees of freedom.
inline double chi2_p_value(double chi2, int dof) { return gamma_q(0.5 * dof, 0.5 * chi2); }

struct Chi2 {
  double statistic = 0;
  int dof = 0;
  double p_value = 1;  // 0 when something was observed where nothing can be
};

inline Chi2 pooled_chi2(const std::vector<double>& observed, const std::vector<double>& expected) {
  Chi2 r;
  double pooled_o = 0, pooled_e = 0;
  int cells = 0;
  for (size_t i = 0; i < observed.size(); ++i) {
    if (expected[i] < 5) {
      pooled_o += observed[i];
      pooled_e += expected[i];
      continue;
    }
    r.statistic += (observed[i] - expected[i]) * (observed[i] - expected[i]) / expected[i];
    ++cells;
  }
  if (pooled_e > 0) {
    r.statistic += (pooled_o - pooled_e) * (pooled_o - pooled_e) / pooled_e;
    ++cells;
  } else if (pooled_o > 0) {
    r.statistic = INFINITY;
  }
  r.dof = std::max(1, cells - 1);
  r.p_value = std::isfinite(r.statistic) ? chi2_p_value(r.statistic, r.dof) : 0.0;
  return r;
}

// The probability mass of cell (a, b) of the sphere binned in n_theta × n_phi cells of equal
// angles, by the midpoint rule on kSub × kSub sub-cells (6 unless told): the expected share of
// the samples that fall there. `pdf(x, y, z)` is the density per steradian of the unit
// direction (x, y, z), with theta measured from +z.
template <typename Pdf>
double pdf_over_sphere_cell(const Pdf& pdf, int a, int b, int n_theta, int n_phi, int kSub = 6) {
  const double dt = M_PI / n_theta, dp = 2 * M_PI / n_phi;
  double sum = 0;
  for (int i = 0; i < kSub; ++i)
    for (int j = 0; j < kSub; ++j) {
      const double theta = (a + (i + 0.5) / kSub) * dt, phi = (b + (j + 0.5) / kSub) * dp;
      sum += pdf(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta)) * std::sin(theta);
    }
  return sum * dt * dp / (kSub * kSub);
}

}  // namespace durer::testing
