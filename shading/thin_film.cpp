#include "shading/thin_film.h"

#include <algorithm>
#include <cmath>

#include "renderer/sampling.h"
#include "shading/spectrum.h"

namespace durer {

float thin_film_reflectance(float cos_theta1, float eta2, float eta3, float thickness_nm, float lambda_nm) {
  const double c1 = std::clamp(double(cos_theta1), 0.0, 1.0);
  const double n2 = std::max(1.0, double(eta2)), n3 = std::max(1.0, double(eta3));
  // Snell: sin theta_j = sin theta1 / eta_j (the outside has index 1).
  const double s2 = 1.0 - c1 * c1;
  const double c2 = std::sqrt(std::max(0.0, 1.0 - s2 / (n2 * n2)));
  const double c3 = std::sqrt(std::max(0.0, 1.0 - s2 / (n3 * n3)));
  // Fresnel amplitude coefficients (Born & Wolf §1.5.2), one sign convention for both faces.
  const double r12s = (c1 - n2 * c2) / (c1 + n2 * c2);
  const double r23s = (n2 * c2 - n3 * c3) / (n2 * c2 + n3 * c3);
  const double r12p = (n2 * c1 - c2) / (n2 * c1 + c2);
  const double r23p = (n3 * c2 - n2 * c3) / (n3 * c2 + n2 * c3);
  const double delta = 4.0 * kPi * n2 * std::max(0.0, double(thickness_nm)) * c2 / double(lambda_nm);
  const double cd = std::cos(delta);
  const auto airy = [cd](double a, double b) {
    const double num = a * a + b * b + 2.0 * a * b * cd;
    const double den = 1.0 + a * a * b * b + 2.0 * a * b * cd;
    return den > 0 ? num / den : 1.0;
  };
  const double r = 0.5 * (airy(r12s, r23s) + airy(r12p, r23p));
  return float(std::clamp(r, 0.0, 1.0));
}

const ThinFilmQuadrature& ThinFilmQuadrature::instance() {
  static const ThinFilmQuadrature q = [] {
    ThinFilmQuadrature t;
    const RgbToSpectrum& up = RgbToSpectrum::instance();
    Rgb sum(0.0f);
    // Midpoints evenly spaced in wavenumber 1/lambda: the film's phase is linear in it, so the
    // samples are evenly spaced in phase (and cos delta follows by rotation, below); dlambda =
    // lambda² d(1/lambda) weighs each.
    const double s0 = 1.0 / double(kLambdaLast), s1 = 1.0 / double(kLambdaFirst);
    t.step = float((s1 - s0) / kSamples);
    t.first_wavenumber = float(s0 + 0.5 * (s1 - s0) / kSamples);
    for (int k = 0; k < kSamples; ++k) {
      const double sigma = s0 + (k + 0.5) * (s1 - s0) / kSamples;
      t.lambda[k] = float(1.0 / sigma);
      const Vec3 xyz = cie_xyz_bar(t.lambda[k]) * (up.white_illuminant(t.lambda[k]) * t.lambda[k] * t.lambda[k]);
      t.weight[k] = xyz_to_linear_srgb(xyz);
      sum += t.weight[k];
    }
    for (int k = 0; k < kSamples; ++k) t.weight[k] = Rgb(t.weight[k].x / sum.x, t.weight[k].y / sum.y, t.weight[k].z / sum.z);
    return t;
  }();
  return q;
}

Rgb thin_film_rgb(float cos_theta1, float eta2, const float* eta3, float thickness_nm) {
  const ThinFilmQuadrature& q = ThinFilmQuadrature::instance();
  // thin_film_reflectance at each wavelength, with what does not depend on it hoisted: the
  // angles and amplitudes in the film (eta2 does not vary), and cos delta by rotating through
  // the evenly spaced phases. The substrate's amplitudes are recomputed where its index changes.
  const double c1 = std::clamp(double(cos_theta1), 0.0, 1.0);
  const double n2 = std::max(1.0, double(eta2));
  const double s2 = 1.0 - c1 * c1;
  const double c2 = std::sqrt(std::max(0.0, 1.0 - s2 / (n2 * n2)));
  const double r12s = (c1 - n2 * c2) / (c1 + n2 * c2), r12p = (n2 * c1 - c2) / (n2 * c1 + c2);
  const double phase = 4.0 * kPi * n2 * std::max(0.0, double(thickness_nm)) * c2;  // delta · lambda
  const double d0 = phase * q.first_wavenumber, dd = phase * q.step;
  double cd = std::cos(d0), sd = std::sin(d0);
  const double cr = std::cos(dd), sr = std::sin(dd);
  double n3_last = -1, r23s = 0, r23p = 0;
  Rgb c(0.0f);
  for (int k = 0; k < ThinFilmQuadrature::kSamples; ++k) {
    const double n3 = std::max(1.0, double(eta3[k]));
    if (n3 != n3_last) {
      const double c3 = std::sqrt(std::max(0.0, 1.0 - s2 / (n3 * n3)));
      r23s = (n2 * c2 - n3 * c3) / (n2 * c2 + n3 * c3);
      r23p = (n3 * c2 - n2 * c3) / (n3 * c2 + n2 * c3);
      n3_last = n3;
    }
    const double as = r12s * r23s, ap = r12p * r23p;
    const double rs = (r12s * r12s + r23s * r23s + 2.0 * as * cd) / (1.0 + as * as + 2.0 * as * cd);
    const double rp = (r12p * r12p + r23p * r23p + 2.0 * ap * cd) / (1.0 + ap * ap + 2.0 * ap * cd);
    c += q.weight[k] * float(0.5 * (rs + rp));
    const double next = cd * cr - sd * sr;
    sd = sd * cr + cd * sr;
    cd = next;
  }
  return {std::clamp(c.x, 0.0f, 1.0f), std::clamp(c.y, 0.0f, 1.0f), std::clamp(c.z, 0.0f, 1.0f)};
}

float ior_from_f0(float f0) {
  const float s = std::sqrt(std::clamp(f0, 0.0f, 0.9999f));
  return std::min((1.0f + s) / (1.0f - s), 1e4f);
}

}  // namespace durer
