// The sampling half of a BSDF's chi² test (tests/chi2.h): directions drawn by sample() from
// one wo, binned on the sphere about a frame in n_theta × n_phi cells of equal angles, as the
// glTF BSDF tests bin them; the expected counts come from pdf_over_sphere_cell.
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

#include "renderer/random.h"
#include "renderer/vector.h"
#include "shading/bsdf.h"

namespace durer::testing {

struct SampledCells {
  // n_theta × n_phi cells (theta from the frame's normal, row by row), then one more for the
  // draws that were delta lobes or failed, which no cell of the sphere holds.
  std::vector<double> observed;
  Rgb weight_sum{0, 0, 0};  // the non-delta samples' weights
  Rgb delta_sum{0, 0, 0};   // the delta samples' weights
  int inconsistent = 0;     // samples whose pdf or weight disagree with pdf() and eval()
  int transmitted = 0;      // non-delta samples of a transmission lobe
};

inline SampledCells sample_into_cells(const BSDF& bsdf, const Frame& frame, const Vec3& wo, int samples, Pcg32 rng,
                                      int n_theta, int n_phi) {
  SampledCells r;
  r.observed.assign(size_t(n_theta * n_phi + 1), 0.0);
  constexpr float kPiF = 3.14159265358979323846f;
  for (int i = 0; i < samples; ++i) {
    const float uc = rng.next_float(), u1 = rng.next_float(), u2 = rng.next_float();
    const auto s = bsdf.sample(wo, uc, u1, u2);
    if (!s || s->is_specular()) {
      r.observed.back() += 1;
      if (s) r.delta_sum += s->weight;
      continue;
    }
    r.weight_sum += s->weight;
    const float p = bsdf.pdf(wo, s->wi);
    const Rgb w = bsdf.eval(wo, s->wi) / p;
    if (std::fabs(p - s->pdf) > 1e-3f * p + 1e-6f || max_abs_component(w - s->weight) > 1e-3f * max_abs_component(w) + 1e-5f)
      ++r.inconsistent;
    r.transmitted += (s->lobe & kLobeTransmission) != 0;
    const Vec3 l = frame.to_local(s->wi);
    const float theta = std::acos(std::clamp(l.z, -1.0f, 1.0f));
    float phi = std::atan2(l.y, l.x);
    if (phi < 0) phi += 2 * kPiF;
    const int a = std::min(n_theta - 1, int(theta / kPiF * n_theta)), b = std::min(n_phi - 1, int(phi / (2 * kPiF) * n_phi));
    r.observed[size_t(a * n_phi + b)] += 1;
  }
  return r;
}

// ∫ eval(wo, wi) dwi over the sphere by the midpoint rule on an n × n grid in (cos θ, φ)
// about `frame` (dw = d cos θ dφ): the mean weight a sampler's draws must average to.
inline Rgb eval_over_sphere(const BSDF& bsdf, const Frame& frame, const Vec3& wo, int n) {
  constexpr float kPiF = 3.14159265358979323846f;
  Rgb integral(0.0f);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const float z = -1.0f + 2.0f * (i + 0.5f) / n, phi = (j + 0.5f) / n * 2 * kPiF;
      const float sin_theta = std::sqrt(std::max(0.0f, 1.0f - z * z));
      const Vec3 local(sin_theta * std::cos(phi), sin_theta * std::sin(phi), z);
      integral += bsdf.eval(wo, frame.to_world(local)) * float(2.0 / n * 2 * kPiF / n);
    }
  return integral;
}

}  // namespace durer::testing
