// Spectral sampling for dispersion: four wavelengths per camera sample (a hero wavelength and
// three companions spaced evenly over the visible range, Wilkie et al., "Hero Wavelength
// Spectral Sampling", EGSR 2014), the CIE 1931 2° observer, and the conversions between the
// renderer's RGB colours and smooth spectra.
#pragma once

#include <array>
#include <cmath>

#include "renderer/vector.h"

namespace durer {

constexpr float kLambdaMin = 360.0f, kLambdaMax = 830.0f;
constexpr int kSpectrumLanes = 4;

// A spectral quantity at the sample's four wavelengths.
struct SampledSpectrum {
  std::array<float, kSpectrumLanes> v{};
  SampledSpectrum() = default;
  explicit SampledSpectrum(float c) { v.fill(c); }
  float& operator[](int i) { return v[size_t(i)]; }
  float operator[](int i) const { return v[size_t(i)]; }
  SampledSpectrum& operator*=(const SampledSpectrum& o) {
    for (int i = 0; i < kSpectrumLanes; ++i) v[size_t(i)] *= o.v[size_t(i)];
    return *this;
  }
  SampledSpectrum& operator*=(float s) {
    for (float& x : v) x *= s;
    return *this;
  }
  SampledSpectrum& operator+=(const SampledSpectrum& o) {
    for (int i = 0; i < kSpectrumLanes; ++i) v[size_t(i)] += o.v[size_t(i)];
    return *this;
  }
  float max_value() const { return std::max(std::max(v[0], v[1]), std::max(v[2], v[3])); }
  float average() const { return 0.25f * (v[0] + v[1] + v[2] + v[3]); }
};
inline SampledSpectrum operator*(SampledSpectrum a, const SampledSpectrum& b) { return a *= b; }
inline SampledSpectrum operator*(SampledSpectrum a, float s) { return a *= s; }
inline SampledSpectrum operator+(SampledSpectrum a, const SampledSpectrum& b) { return a += b; }
inline SampledSpectrum operator/(SampledSpectrum a, float s) {
  for (float& x : a.v) x /= s;
  return a;
}

// The sample's wavelengths, lane 0 the hero. Each lane alone is uniformly distributed over
// [kLambdaMin, kLambdaMax), so every lane's pdf is 1 / (range).
struct SampledWavelengths {
  std::array<float, kSpectrumLanes> lambda{};
  static SampledWavelengths sample(float u);  // u in [0, 1): the hero's position
  static float pdf() { return 1.0f / (kLambdaMax - kLambdaMin); }
};

// CIE 1931 2° colour matching functions, by the multi-lobe piecewise Gaussian fit of Wyman,
// Sloan and Shirley, "Simple Analytic Approximations to the CIE XYZ Color Matching Functions",
// JCGT 2(2), 2013.
Vec3 cie_xyz_bar(float lambda_nm);
// ∫ ȳ(λ) dλ over the visible range (nm), the normalisation that makes Y the luminance.
float cie_y_integral();

// XYZ → linear sRGB (D65), IEC 61966-2-1.
Rgb xyz_to_linear_srgb(const Vec3& xyz);

// The Monte Carlo estimate of a sample's colour: XYZ = (1/4) Σ L(λ_i) x̄(λ_i) / pdf, over ∫ȳ,
// then linear sRGB.
Rgb spectrum_to_rgb(const SampledSpectrum& radiance, const SampledWavelengths& wavelengths);

// RGB → spectrum (durer's own linear method; see spectrum.cpp): three smooth, non-negative
// bands b_blue, b_green, b_red that sum to 1 at every wavelength, and an illuminant W(λ) =
// Σ k_j b_j(λ) whose sRGB is exactly (1, 1, 1). A colour maps to s(λ) = Σ c_j b_j(λ) with
// c = A⁻¹ rgb, A the sRGB of the bands weighted by W. Reflectances (and σ) use s: white → 1
// at every wavelength. Emitted radiance uses s·W: its sRGB is rgb exactly, up to the numerical
// integration. Saturated colours can give slightly negative lobes (the round-trip test prints
// the minimum).
class RgbToSpectrum {
 public:
  static const RgbToSpectrum& instance();
  SampledSpectrum reflectance(const Rgb& rgb, const SampledWavelengths& wl) const;
  SampledSpectrum illuminant(const Rgb& rgb, const SampledWavelengths& wl) const;
  float reflectance_at(const Rgb& rgb, float lambda_nm) const;
  float white_illuminant(float lambda_nm) const;
  // The pieces, for a caller that evaluates the bands once per wavelength sample: s(λ) =
  // Σ_j coefficients(rgb)_j · band(j, λ), j = 0 red, 1 green, 2 blue.
  Vec3 coefficients(const Rgb& rgb) const;
  float band(int j, float lambda_nm) const;

 private:
  RgbToSpectrum();
  float inverse_[3][3];  // A⁻¹
  Vec3 white_;           // k: W(λ) = Σ k_j b_j(λ)
};

// The sRGB of a reflectance/illuminant spectrum by dense quadrature (1 nm steps), for tests.
Rgb integrate_to_rgb(float (*spectrum)(float lambda_nm, const void* data), const void* data);

}  // namespace durer
