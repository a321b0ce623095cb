// The BSDF interface: how a surface scatters light arriving from wi towards wo, in the form
// Monte Carlo integrators need it (pbrt-v4 §9.1, Mitsuba 3's BSDF): evaluate, sample with the
// pdf and the lobe that was sampled, and the pdf of a direction, so that an integrator can
// weigh light sampling against BSDF sampling (multiple importance sampling).
//
// Conventions (Mitsuba 3's): directions are unit world-space vectors pointing away from the
// surface; eval() returns f(wo, wi) |cos theta_i|, the BSDF times the foreshortening, and
// sample() returns the weight eval / pdf of the direction it drew. Delta lobes (mirrors,
// smooth glass) are not seen by eval() or pdf(): only sample() reaches them.
#pragma once

#include <cstdint>
#include <optional>

#include "renderer/material.h"
#include "renderer/vector.h"

namespace durer {

enum BSDFLobe : uint8_t {
  kLobeReflection = 1 << 0,
  kLobeTransmission = 1 << 1,
  kLobeDiffuse = 1 << 2,
  kLobeGlossy = 1 << 3,
  kLobeSpecular = 1 << 4,  // a delta distribution: one direction
  kLobeAll = 0x1f,
};

struct BSDFSample {
  Vec3 wi;
  Rgb weight;       // eval(wo, wi) / pdf; for a delta lobe, its reflectance or transmittance
  float pdf = 0;    // per steradian, of the whole mixture; for a delta lobe, its probability
  uint8_t lobe = 0; // the lobe drawn: one of reflection/transmission with its kind
  bool is_specular() const { return (lobe & kLobeSpecular) != 0; }
};

class BSDF {
 public:
  virtual ~BSDF() = default;
  // Which lobes this BSDF has (a union of BSDFLobe bits).
  virtual uint8_t lobes() const = 0;
  // f(wo, wi) |cos theta_i| summed over the non-delta lobes in `which`.
  virtual Rgb eval(const Vec3& wo, const Vec3& wi, uint8_t which = kLobeAll) const = 0;
  // A direction drawn with (uc, u1, u2) in [0,1)^3: uc picks the lobe, (u1, u2) the direction
  // within it. Nothing when the lobe drawn sends no light (a direction below the surface).
  virtual std::optional<BSDFSample> sample(const Vec3& wo, float uc, float u1, float u2) const = 0;
  // The pdf per steradian with which sample() draws wi (its non-delta lobes).
  virtual float pdf(const Vec3& wo, const Vec3& wi) const = 0;

  // Spectral rendering: eval() at each of the n wavelengths lambda (nm) into out, for a BSDF
  // whose dependence on wavelength its RGB value does not carry (a thin film's interference).
  // False, writing nothing, for the others: the integrator then upsamples the RGB value.
  virtual bool eval_spectral(const Vec3&, const Vec3&, const float*, int, float*) const { return false; }
  // The same for the weight of a sample that sample() returned for wo.
  virtual bool sample_weight_spectral(const Vec3&, const BSDFSample&, const float*, int, float*) const {
    return false;
  }
};

// NFF's material (Haines, SPD 3.9) and Whitted's shading as a BSDF, with their meaning kept:
// the diffuse term is Kd times the colour times cos theta_i with no 1/pi, and the highlight
// Phong's Ks cos^Shine of the angle between wi's mirror direction and wo (Phong 1975), so that
// a light of strength E reflects eval() E, as Whitted (1980) shades it. It does not conserve
// energy, by design: it is the SPD's model, not a physical one. The delta lobes are the
// mirror (Ks, tinted by the specular colour, when the material is not glossy) and the smooth
// dielectric's Fresnel-weighted reflection and refraction; the glossy lobe spreads the mirror
// over cos^n (Cook et al. 1984). The medium beyond a dielectric is given as an index ratio.
class PhongBSDF final : public BSDF {
 public:
  // `n`: the unit shading normal on the side wo lies on. `eta`: the index ratio eta_t / eta_i
  // across a dielectric surface (1 for other materials).
  PhongBSDF(const Material& m, const Vec3& n, float eta = 1.0f) : m_(m), n_(n), eta_(eta) {}
  uint8_t lobes() const override;
  Rgb eval(const Vec3& wo, const Vec3& wi, uint8_t which = kLobeAll) const override;
  std::optional<BSDFSample> sample(const Vec3& wo, float uc, float u1, float u2) const override;
  float pdf(const Vec3& wo, const Vec3& wi) const override;

 private:
  // How often sample() picks each lobe: in proportion to the brightness of its weight.
  struct LobeChoice {
    float diffuse = 0, highlight = 0, glossy = 0, mirror = 0, transmit = 0, total = 0;
    float fresnel = 0;
    Vec3 refracted;
    bool can_refract = false;
  };
  LobeChoice choice(const Vec3& wo) const;
  float highlight_exponent() const { return m_.shininess; }

  const Material& m_;
  Vec3 n_;
  float eta_;
};

}  // namespace durer
