#include "shading/microfacet_albedo.h"

#include <algorithm>
#include <cmath>

namespace durer {
namespace microfacet_albedo {

namespace {

float clamp01(float x) { return std::isfinite(x) ? std::min(1.0f, std::max(0.0f, x)) : 0.0f; }

// A grid coordinate in [0, n − 1] split into its cell and the weight of the cell's far end.
struct Cell {
  int i;
  float w;
};
Cell cell(float x, int n) {
  x = std::min(float(n - 1), std::max(0.0f, x));
  const int i = std::min(n - 2, int(x));
  return {i, x - float(i)};
}

// The inverses of mu_at, alpha_at and eta_at, as fractional grid indices.
Cell mu_cell(float cos_o) { return cell(std::pow(clamp01(cos_o), 1.0f / 1.5f) * float(kMu - 1), kMu); }
Cell alpha_cell(float alpha) { return cell(std::pow(clamp01(alpha), 1.0f / 1.5f) * float(kAlpha - 1), kAlpha); }
Cell eta_cell(float eta) {
  return cell((1.0f / eta - 1.0f / kMinEta) / (1.0f / kMaxEta - 1.0f / kMinEta) * float(kEta - 1), kEta);
}

// Catmull–Rom through p0..p3 at t in [0, 1] between p1 and p2.
float catmull_rom(float p0, float p1, float p2, float p3, float t) {
  const float t2 = t * t, t3 = t2 * t;
  return 0.5f * ((-t3 + 2 * t2 - t) * p0 + (3 * t3 - 5 * t2 + 2) * p1 + (-3 * t3 + 4 * t2 + t) * p2 + (t3 - t2) * p3);
}

// A cubic along a grid axis of n points: f(i) for the cell's four neighbours, the end points
// extended linearly.
template <class F>
float cubic(const Cell& c, int n, const F& f) {
  const float p1 = f(c.i), p2 = f(c.i + 1);
  const float p0 = c.i > 0 ? f(c.i - 1) : 2 * p1 - p2;
  const float p3 = c.i + 2 < n ? f(c.i + 2) : 2 * p2 - p1;
  return catmull_rom(p0, p1, p2, p3, c.w);
}

// Cubic in cos theta_o, linear in alpha. E bends sharply with cos theta_o near grazing, and
// seen from the denser side of a dielectric around the critical angle, more than linear
// interpolation on these grids follows (measured: up to 0.9% off at eta 1.33, cos 0.12).
float interpolate(const float (&t)[kAlpha][kMu], const Cell& a, const Cell& m) {
  const float lo = cubic(m, kMu, [&](int i) { return t[a.i][i]; });
  const float hi = cubic(m, kMu, [&](int i) { return t[a.i + 1][i]; });
  return lo * (1 - a.w) + hi * a.w;
}

}  // namespace

float mu_at(int i) { return std::max(kMinMu, std::pow(float(i) / float(kMu - 1), 1.5f)); }
float alpha_at(int j) { return std::max(kMinAlpha, std::pow(float(j) / float(kAlpha - 1), 1.5f)); }
float eta_at(int k) { return 1.0f / (1.0f / kMinEta + (1.0f / kMaxEta - 1.0f / kMinEta) * float(k) / float(kEta - 1)); }

float conductor(float cos_o, float alpha) { return interpolate(kConductor, alpha_cell(alpha), mu_cell(cos_o)); }

float dielectric(float cos_o, float alpha, float eta) {
  if (!(eta > 0) || !std::isfinite(eta)) return 1.0f;
  const bool enter = eta >= 1.0f;
  const auto& table = enter ? kDielectricEnter : kDielectricExit;
  const Cell e = eta_cell(enter ? eta : 1.0f / eta), a = alpha_cell(alpha), m = mu_cell(cos_o);
  // Cubic in eta too: seen from the denser side, E bends strongly with eta as the critical
  // angle moves (linear interpolation on a grid even in eta was 1.5% off at eta 1.5, alpha
  // 0.85, measured).
  return cubic(e, kEta, [&](int k) { return interpolate(table[k], a, m); });
}

}  // namespace microfacet_albedo
}  // namespace durer
