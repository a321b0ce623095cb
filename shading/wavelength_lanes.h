// What the Whitted integrator carries along a path besides its rays: RGB, or radiance at the
// sample's four wavelengths (hero wavelength sampling, Wilkie et al. 2014). One integrator
// source serves both (shading/whitted_integrator.h), with the spectrum type and its
// conversions a template parameter, as Mitsuba 3's variants compile one plugin source per
// colour representation.
#pragma once

#include <algorithm>
#include <cmath>

#include "renderer/integrator.h"
#include "renderer/material.h"
#include "renderer/vector.h"
#include "shading/bsdf.h"
#include "shading/spectrum.h"

namespace durer {

// RGB: each channel is a broad band, and a dielectric has one index of refraction (its index
// at the d line, 587.56 nm, for dispersive glass).
struct RgbLanes {
  using Spectrum = Rgb;
  static constexpr bool kSpectral = false;
  static constexpr int kIorLanes = 1;  // lanes that may refract differently
  bool hero_only = false;              // never set: RGB has no companions to terminate

  static RgbLanes for_sample(SampleContext&) { return {}; }
  static Spectrum uniform(float v) { return Rgb(v); }
  Spectrum reflectance(const Rgb& c) const { return c; }
  Spectrum illuminant(const Rgb& c) const { return c; }
  // A BSDF's value f = eval(wo, wi), and a sample's weight, as this representation carries them.
  Spectrum bsdf_value(const BSDF&, const Vec3&, const Vec3&, const Rgb& f) const { return f; }
  Spectrum bsdf_weight(const BSDF&, const Vec3&, const BSDFSample& s) const { return s.weight; }
  float ior(const Material& m, int) const { return m.ior; }
  Rgb to_rgb(const Spectrum& s) const { return s; }
  // The throughput as the colour it gives white light, for the ray tree.
  Rgb weight_to_rgb(const Spectrum& s) const { return s; }
  static float max_value(const Spectrum& s) { return max_component(s); }
  static float lane(const Spectrum& s, int) { return s.x; }
  // A value whose every lane is lanes[0] (RGB has one).
  static Spectrum from_lanes(const float* lanes) { return Rgb(lanes[0]); }
  template <typename F>
  static Spectrum map(const Spectrum& s, F&& f) {
    return Rgb(f(s.x), f(s.y), f(s.z));
  }
};

// Sampled wavelengths: four lanes, lane 0 the hero. At a dispersive interface the refracted
// ray can follow one wavelength only: the companions are terminated (hero_only) and the
// hero's weight multiplied by 4, which keeps the estimate unbiased (pbrt-v4,
// SampledWavelengths::TerminateSecondary).
struct SpectralLanes {
  using Spectrum = SampledSpectrum;
  static constexpr bool kSpectral = true;
  static constexpr int kIorLanes = kSpectrumLanes;
  SampledWavelengths wavelengths;
  float band[3][kSpectrumLanes];  // RgbToSpectrum's bands at each wavelength
  float white[kSpectrumLanes];    // its white illuminant
  bool hero_only = false;

  explicit SpectralLanes(const SampledWavelengths& wl) : wavelengths(wl) {
    const RgbToSpectrum& up = RgbToSpectrum::instance();
    for (int i = 0; i < kSpectrumLanes; ++i) {
      const float l = wl.lambda[size_t(i)];
      for (int j = 0; j < 3; ++j) band[j][i] = up.band(j, l);
      white[i] = up.white_illuminant(l);
    }
  }
  // The sample's wavelengths: from the sampler's value, stratified over the pixel's samples
  // where it gave one, else from the stream. The stream's first value is drawn either way, so
  // every later dimension is the same with and without strata.
  static SpectralLanes for_sample(SampleContext& context) {
    const float drawn = context.rng.next_float();
    return SpectralLanes(SampledWavelengths::sample(context.wavelength_u >= 0 ? context.wavelength_u : drawn));
  }
  static Spectrum uniform(float v) { return SampledSpectrum(v); }
  Spectrum reflectance(const Rgb& rgb) const {
    if (rgb.x == rgb.y && rgb.y == rgb.z) return SampledSpectrum(rgb.x);
    const Vec3 c = RgbToSpectrum::instance().coefficients(rgb);
    SampledSpectrum s;
    for (int i = 0; i < kSpectrumLanes; ++i) s[i] = c.x * band[0][i] + c.y * band[1][i] + c.z * band[2][i];
    return s;
  }
  // A BSDF's value f = eval(wo, wi) and a sample's weight at the sample's wavelengths: the
  // BSDF's own where it has them (BSDF::eval_spectral), else f upsampled.
  Spectrum bsdf_value(const BSDF& bsdf, const Vec3& wo, const Vec3& wi, const Rgb& f) const {
    SampledSpectrum s;
    if (bsdf.eval_spectral(wo, wi, wavelengths.lambda.data(), kSpectrumLanes, s.v.data())) return s;
    return reflectance(f);
  }
  Spectrum bsdf_weight(const BSDF& bsdf, const Vec3& wo, const BSDFSample& sample) const {
    SampledSpectrum s;
    if (bsdf.sample_weight_spectral(wo, sample, wavelengths.lambda.data(), kSpectrumLanes, s.v.data())) return s;
    return reflectance(sample.weight);
  }
  Spectrum illuminant(const Rgb& rgb) const {
    SampledSpectrum s = reflectance(rgb);
    for (int i = 0; i < kSpectrumLanes; ++i) s[i] *= white[i];
    return s;
  }
  float ior(const Material& m, int lane) const {
    return m.is_dispersive() ? float(m.dispersion.ior(wavelengths.lambda[size_t(lane)], m.ior)) : m.ior;
  }
  Rgb to_rgb(const Spectrum& s) const { return spectrum_to_rgb(s, wavelengths); }
  Rgb weight_to_rgb(const Spectrum& s) const {
    SampledSpectrum lit = s;
    for (int i = 0; i < kSpectrumLanes; ++i) lit[i] *= white[i];
    return spectrum_to_rgb(lit, wavelengths);
  }
  static float max_value(const Spectrum& s) { return s.max_value(); }
  static float lane(const Spectrum& s, int i) { return s[i]; }
  static Spectrum from_lanes(const float* lanes) {
    SampledSpectrum s;
    for (int i = 0; i < kSpectrumLanes; ++i) s[i] = lanes[i];
    return s;
  }
  template <typename F>
  static Spectrum map(const Spectrum& s, F&& f) {
    SampledSpectrum out;
    for (int i = 0; i < kSpectrumLanes; ++i) out[i] = f(s[i]);
    return out;
  }
};

}  // namespace durer
