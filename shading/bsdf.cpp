#include "shading/bsdf.h"

#include <algorithm>
#include <cmath>

#include "renderer/sampling.h"
#include "shading/optics.h"

namespace durer {

uint8_t PhongBSDF::lobes() const {
  uint8_t l = 0;
  if (m_.kd > 0) l |= kLobeReflection | kLobeDiffuse;
  if (m_.ks > 0 && m_.shininess > 0) l |= kLobeReflection | kLobeGlossy;
  if ((m_.ks > 0 && m_.glossy_exponent <= 0) || m_.is_dielectric()) l |= kLobeReflection | kLobeSpecular;
  if (m_.is_dielectric()) l |= kLobeTransmission | kLobeSpecular;
  return l;
}

Rgb PhongBSDF::eval(const Vec3& wo, const Vec3& wi, uint8_t which) const {
  // Whitted's Phong term (Phong 1975), per unit of light strength.
  const float cos_l = dot(n_, wi);
  if (cos_l <= 0) return Rgb(0.0f);
  Rgb result(0.0f);
  const bool physical = m_.physical();
  if (which & kLobeDiffuse) result = m_.color * (m_.kd * cos_l * (physical ? kInvPi : 1.0f));
  if ((which & kLobeGlossy) && m_.ks > 0 && m_.shininess > 0) {
    const float cos_r = dot(reflect(-wi, n_), wo);
    if (cos_r > 0) {
      // NFF: Ks cos^n per unit of light strength. Physical: the normalised Phong BRDF
      // Ks (n + 2) / 2π cos^n (Lafortune and Willems 1994) times the foreshortening.
      const float lobe = std::pow(cos_r, m_.shininess);
      const float scale = physical ? (m_.shininess + 2.0f) * (0.5f * kInvPi) * cos_l : 1.0f;
      result += m_.specular_color * (m_.ks * lobe * scale);
    }
  }
  return result;
}

PhongBSDF::LobeChoice PhongBSDF::choice(const Vec3& wo) const {
  LobeChoice c;
  // Each lobe in proportion to the light it returns from uniform illumination: pi Kd for the
  // diffuse term (no 1/pi in NFF's), 2 pi Ks / (n + 1) for the highlight; in physical units
  // Kd and about Ks (the normalised lobe's albedo at normal incidence).
  const bool physical = m_.physical();
  if (m_.kd > 0) c.diffuse = (physical ? 1.0f : kPi) * m_.kd * luminance(m_.color);
  if (m_.ks > 0 && m_.shininess > 0)
    c.highlight = (physical ? 1.0f : 2.0f * kPi / (m_.shininess + 1)) * m_.ks * luminance(m_.specular_color);
  if (m_.ks > 0 && m_.glossy_exponent <= 0) c.mirror = m_.ks * luminance(m_.specular_color);
  if (m_.is_dielectric()) {
    const float cos_i = dot(wo, n_);
    c.fresnel = fresnel_dielectric(cos_i, 1.0f, eta_);
    c.can_refract = c.fresnel < 1.0f && refract(-wo, n_, 1.0f / eta_, c.refracted);
    if (!c.can_refract) c.fresnel = 1.0f;
    c.mirror += m_.transmittance * c.fresnel;
    if (c.can_refract) c.transmit = m_.transmittance * (1.0f - c.fresnel) * luminance(m_.transmission_color);
  }
  c.diffuse = std::max(0.0f, c.diffuse);
  c.highlight = std::max(0.0f, c.highlight);
  c.mirror = std::max(0.0f, c.mirror);
  c.transmit = std::max(0.0f, c.transmit);
  c.total = c.diffuse + c.highlight + c.mirror + c.transmit;
  return c;
}

float PhongBSDF::pdf(const Vec3& wo, const Vec3& wi) const {
  const LobeChoice c = choice(wo);
  if (!(c.total > 0)) return 0.0f;
  const float cos_i = dot(n_, wi);
  if (cos_i <= 0) return 0.0f;
  float p = c.diffuse * (cos_i / kPi);
  if (c.highlight > 0) p += c.highlight * cosine_power_pdf(dot(wi, reflect(-wo, n_)), m_.shininess);
  return p / c.total;
}

std::optional<BSDFSample> PhongBSDF::sample(const Vec3& wo, float uc, float u1, float u2) const {
  const LobeChoice c = choice(wo);
  if (!(c.total > 0)) return std::nullopt;
  float pick = uc * c.total;
  BSDFSample s;
  if (pick < c.diffuse + c.highlight) {
    // A non-delta lobe: the weight is the whole eval over the whole mixture's pdf, so that
    // either lobe may have drawn the direction (the one-sample MIS of a mixture).
    const Frame frame = Frame::from_normal(pick < c.diffuse ? n_ : reflect(-wo, n_));
    const Vec3 local = pick < c.diffuse ? sample_cosine_power(u1, u2, 1.0f) : sample_cosine_power(u1, u2, m_.shininess);
    s.wi = normalize(frame.to_world(local));
    s.pdf = pdf(wo, s.wi);
    if (!(s.pdf > 0)) return std::nullopt;
    s.weight = eval(wo, s.wi) / s.pdf;
    s.lobe = kLobeReflection | (pick < c.diffuse ? kLobeDiffuse : kLobeGlossy);
    return s;
  }
  pick -= c.diffuse + c.highlight;
  if (pick < c.mirror || c.transmit <= 0) {
    s.wi = reflect(-wo, n_);
    s.pdf = c.mirror / c.total;
    if (!(s.pdf > 0)) return std::nullopt;
    Rgb reflectance(m_.transmittance * c.fresnel);
    if (m_.ks > 0 && m_.glossy_exponent <= 0) reflectance = m_.specular_color * m_.ks + reflectance;
    s.weight = reflectance / s.pdf;
    s.lobe = kLobeReflection | kLobeSpecular;
    return s;
  }
  s.wi = normalize(c.refracted);
  s.pdf = c.transmit / c.total;
  s.weight = m_.transmission_color * (m_.transmittance * (1.0f - c.fresnel)) / s.pdf;
  s.lobe = kLobeTransmission | kLobeSpecular;
  return s;
}

}  // namespace durer
