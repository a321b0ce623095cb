// Whitted ray tracing at sampled wavelengths, for scenes with dispersive glass: the same
// shading as WhittedIntegrator (it asks that one for the Phong light at each hit), with the
// path's throughput carried at four wavelengths (hero wavelength sampling, Wilkie et al. 2014)
// and each sample's spectrum turned into RGB through the CIE 1931 observer before the film.
// At a dispersive interface the refracted ray can follow one wavelength only: the companions
// are terminated and the hero's weight multiplied by 4, which keeps the estimate unbiased
// (pbrt-v4, SampledWavelengths::TerminateSecondary). The reflected ray keeps all four, each
// with its own Fresnel weight.
#pragma once

#include <memory>

#include "shading/medium_stack.h"
#include "shading/spectrum.h"
#include "shading/whitted_integrator.h"

namespace durer {

class SpectralWhittedIntegrator final : public Integrator {
 public:
  SpectralWhittedIntegrator(const Scene& scene, const Intersector& intersector, const WhittedOptions& options);
  Rgb radiance(const Ray& camera_ray, SampleContext& context) const override;
  Rgb radiance_from_first_hit(const Ray& camera_ray, const Hit* hit, SampleContext& context) const override;

  // Spectral radiance along a ray at the given wavelengths (lane 0 the hero), for tests.
  SampledSpectrum spectral_radiance(const Ray& camera_ray, const SampledWavelengths& wavelengths,
                                    SampleContext& context) const;

 private:
  struct Lanes;  // the wavelengths, their RGB→spectrum bands, and whether only the hero is left
  SampledSpectrum trace(const Ray& ray, int depth, const SampledSpectrum& weight, const Lanes& lanes,
                        const MediumStack& media, SampleContext& context, int holes = 0) const;
  SampledSpectrum shade(const Ray& ray, const Hit* hit, int depth, const SampledSpectrum& weight, const Lanes& lanes,
                        const MediumStack& media, SampleContext& context, int holes = 0) const;
  float ior(const Material& m, float lambda_nm) const;

  const Scene& scene_;
  const Intersector& intersector_;
  WhittedOptions options_;
  WhittedIntegrator rgb_;  // the Phong light at a hit
};

}  // namespace durer
