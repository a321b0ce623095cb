// Thin-film interference (KHR_materials_iridescence; Belcour & Barla, "A Practical Extension
// to Microfacet Theory for the Modeling of Varying Iridescence", SIGGRAPH 2017): the reflectance
// of a dielectric film of index eta2 and thickness d between the outside medium (index 1) and a
// substrate of index eta3, from the Airy summation of the beams reflected back and forth in
// the film.
//
// Per wavelength it is exact for real indices (no absorption): with the Fresnel amplitude
// coefficients r12 (outside → film) and r23 (film → substrate) of one polarisation, and the
// phase difference delta = (4 pi / lambda) eta2 d cos theta2 between successive beams,
//   R = (r12² + r23² + 2 r12 r23 cos delta) / (1 + r12² r23² + 2 r12 r23 cos delta),
// averaged over the s and p polarisations (unpolarised light). eta2 >= 1 and eta3 >= 1 leave
// no total internal reflection, so every amplitude is real.
//
// In RGB, the film's colour is the spectral reflectance projected onto linear sRGB: a
// quadrature over 380–780 nm of R(lambda) weighted by the CIE 1931 observer times the
// renderer's white illuminant (shading/spectrum.h), normalised so that a reflectance of 1 at
// every wavelength gives (1, 1, 1), and clamped to [0, 1] per channel (the sRGB primaries make
// some weights negative). Its 41 midpoints are evenly spaced in wavenumber 1/lambda, hence in
// the film's phase, which lets cos delta advance by a rotation instead of a cosine per
// wavelength. This replaces Belcour & Barla's Fourier-space RGB evaluation by direct
// quadrature: the phase steps by 4 pi eta2 d cos theta2 (1/380 − 1/780) / 41 nm⁻¹, below
// pi / 2 for optical thicknesses eta2 d under about 1.2 µm; thicker films alias.
#pragma once

#include "renderer/vector.h"

namespace durer {

// Unpolarised reflectance of the film at one wavelength (nm), for light arriving from the
// outside (index 1) at cos theta1 in [0, 1]. d = 0 is the bare substrate's Fresnel reflectance.
float thin_film_reflectance(float cos_theta1, float eta2, float eta3, float thickness_nm, float lambda_nm);

// The wavelengths and linear sRGB weights of the RGB quadrature.
struct ThinFilmQuadrature {
  static constexpr int kSamples = 41;
  static constexpr float kLambdaFirst = 380.0f, kLambdaLast = 780.0f;  // nm
  float lambda[kSamples];  // descending: evenly spaced in 1/lambda
  Rgb weight[kSamples];    // each channel's weights sum to 1
  float first_wavenumber = 0, step = 0;  // 1/lambda[0] and the spacing, in nm⁻¹
  static const ThinFilmQuadrature& instance();
};

// The film's reflectance in linear sRGB over a substrate whose index may vary with wavelength:
// eta3[k] is its index at ThinFilmQuadrature's k-th wavelength.
Rgb thin_film_rgb(float cos_theta1, float eta2, const float* eta3, float thickness_nm);

// The index of a dielectric whose normal-incidence reflectance from air is f0:
// (1 + sqrt f0) / (1 − sqrt f0) (glTF's conversion for the base under a film), capped where
// f0 nears 1.
float ior_from_f0(float f0);

}  // namespace durer
