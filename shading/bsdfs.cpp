#include "shading/bsdfs.h"

#include <algorithm>
#include <cmath>

#include "renderer/sampling.h"
#include "shading/microfacet_albedo.h"
#include "shading/optics.h"
#include "shading/spectrum.h"

namespace durer {

namespace {

const Vec3 kLocalNormal(0, 0, 1);

float clamp01(float x) { return std::isfinite(x) ? std::min(1.0f, std::max(0.0f, x)) : 0.0f; }

// Whether eval(..., which) includes a lobe of this kind on this side (see bsdfs.h).
bool includes(uint8_t which, uint8_t kind, uint8_t side) {
  const uint8_t kinds = which & (kLobeDiffuse | kLobeGlossy | kLobeSpecular);
  const uint8_t sides = which & (kLobeReflection | kLobeTransmission);
  return (kinds == 0 || (kinds & kind) != 0) && (sides == 0 || (sides & side) != 0);
}

// (1 − cos)^5, the angular factor of Schlick's approximation.
float schlick_weight(float cos_theta) {
  const float m = clamp01(1.0f - cos_theta);
  const float m2 = m * m;
  return m2 * m2 * m;
}

// Fresnel reflectance at a dielectric interface of relative index eta (inside / outside) for
// a direction whose cosine with the front normal (of the surface or of a microfacet) is
// cos_front: from outside when positive, from inside when negative.
float fresnel_across(float cos_front, float eta) {
  return cos_front >= 0 ? fresnel_dielectric(cos_front, 1.0f, eta) : fresnel_dielectric(-cos_front, eta, 1.0f);
}

Vec3 mirror_local(const Vec3& w) { return {-w.x, -w.y, w.z}; }

// A sample is returned only when everything in it is finite and its pdf positive.
std::optional<BSDFSample> checked(const BSDFSample& s) {
  if (!(s.pdf > 0) || !std::isfinite(s.pdf) || !is_finite(s.weight) || !is_finite(s.wi)) return std::nullopt;
  return s;
}

// A delta lobe drawn with the given probability; weight is its reflectance or transmittance
// over that probability.
std::optional<BSDFSample> delta_sample(const Vec3& wi, float probability, const Rgb& weight, uint8_t lobe) {
  BSDFSample s;
  s.wi = normalize(wi);
  s.pdf = probability;
  s.weight = weight;
  s.lobe = lobe | kLobeSpecular;
  return checked(s);
}

// A sample of a non-delta lobe in direction wi (local): its pdf and weight as pdf() and eval()
// compute them for the world direction returned, so that MIS sees one value.
template <class Pdf, class Eval>
std::optional<BSDFSample> non_delta_sample(const Frame& frame, const Vec3& wi_local, uint8_t lobe, const Pdf& pdf,
                                           const Eval& eval) {
  BSDFSample s;
  s.wi = normalize(frame.to_world(wi_local));
  const Vec3 wi = frame.to_local(s.wi);
  s.pdf = pdf(wi);
  if (!(s.pdf > 0)) return std::nullopt;
  s.weight = eval(wi) / s.pdf;
  s.lobe = lobe;
  return checked(s);
}

Vec3 cosine_hemisphere(float u1, float u2) {
  float x, y;
  concentric_disk(u1, u2, x, y);
  return {x, y, std::sqrt(std::max(0.0f, 1.0f - x * x - y * y))};
}

}  // namespace

float fresnel_conductor(float cos_i, float eta, float k) {
  cos_i = clamp01(cos_i);
  if (eta * eta + k * k == 0) return 1.0f;
  // The exact reflectance of unpolarised light at a conductor of complex index eta + i k,
  // seen from a medium of index 1 (Born & Wolf §14.2), in real arithmetic: with
  // a² + b² = sqrt((eta² − k² − sin²)² + 4 eta² k²) and a = sqrt((a² + b² + eta² − k² − sin²) / 2),
  // Rs = (a² + b² − 2a cos + cos²) / (a² + b² + 2a cos + cos²) and
  // Rp = Rs (cos² (a² + b²) − 2a cos sin² + sin⁴) / (cos² (a² + b²) + 2a cos sin² + sin⁴).
  // (std::complex's division, through libgcc's __divsc3, cost 5% of a render of metals.)
  const float cos2 = cos_i * cos_i, sin2 = 1.0f - cos2;
  const float t0 = eta * eta - k * k - sin2;
  const float a2b2 = std::sqrt(std::max(0.0f, t0 * t0 + 4.0f * eta * eta * k * k));
  const float a = std::sqrt(std::max(0.0f, 0.5f * (a2b2 + t0)));
  const float t1 = a2b2 + cos2, t2 = 2.0f * a * cos_i;
  const float rs = (t1 - t2) / (t1 + t2);
  const float t3 = cos2 * a2b2 + sin2 * sin2, t4 = t2 * sin2;
  const float rp = rs * (t3 - t4) / (t3 + t4);
  const float r = 0.5f * (rs + rp);
  return std::isfinite(r) ? clamp01(r) : 1.0f;
}

Rgb ConductorFresnel::operator()(float cos_theta) const {
  if (schlick_) return a_ + (Rgb(1.0f) - a_) * schlick_weight(cos_theta);
  return {fresnel_conductor(cos_theta, a_.x, b_.x), fresnel_conductor(cos_theta, a_.y, b_.y),
          fresnel_conductor(cos_theta, a_.z, b_.z)};
}

// ---- Lambert ----

Rgb LambertBSDF::eval(const Vec3& wo, const Vec3& wi, uint8_t which) const {
  if (!includes(which, kLobeDiffuse, kLobeReflection)) return Rgb(0.0f);
  const float cos_o = dot(wo, frame_.n), cos_i = dot(wi, frame_.n);
  if (!(cos_o > 0) || !(cos_i > 0)) return Rgb(0.0f);
  return rho_ * (cos_i / kPi);
}

float LambertBSDF::pdf(const Vec3& wo, const Vec3& wi) const {
  const float cos_o = dot(wo, frame_.n), cos_i = dot(wi, frame_.n);
  if (!(cos_o > 0) || !(cos_i > 0)) return 0.0f;
  return cos_i / kPi;
}

std::optional<BSDFSample> LambertBSDF::sample(const Vec3& wo, float, float u1, float u2) const {
  if (!(dot(wo, frame_.n) > 0)) return std::nullopt;
  const Vec3 local = cosine_hemisphere(u1, u2);
  if (!(local.z > 0)) return std::nullopt;
  BSDFSample s;
  s.wi = normalize(frame_.to_world(local));
  s.pdf = pdf(wo, s.wi);  // as pdf() computes it for the world direction returned
  s.weight = rho_;        // (rho / pi) cos / (cos / pi)
  s.lobe = kLobeReflection | kLobeDiffuse;
  return checked(s);
}

// ---- Conductor ----

ConductorBSDF::ConductorBSDF(const Frame& frame, float alpha_x, float alpha_y, const ConductorFresnel& fresnel,
                             bool energy_compensation)
    : frame_(frame),
      distribution_(alpha_x, alpha_y),
      fresnel_(fresnel),
      compensate_(energy_compensation && !distribution_.effectively_smooth()),
      f0_(compensate_ ? fresnel(1.0f) : Rgb(1.0f)) {}

Rgb ConductorBSDF::compensation(float cos_o) const {
  if (!compensate_) return Rgb(1.0f);
  const float alpha = std::sqrt(distribution_.alpha_x() * distribution_.alpha_y());
  const float e = microfacet_albedo::conductor(cos_o, alpha);
  if (!(e > 0)) return Rgb(1.0f);
  return Rgb(1.0f) + f0_ * ((1.0f - e) / e);
}

uint8_t ConductorBSDF::lobes() const {
  return kLobeReflection | (distribution_.effectively_smooth() ? kLobeSpecular : kLobeGlossy);
}

Rgb ConductorBSDF::eval(const Vec3& wo_world, const Vec3& wi_world, uint8_t which) const {
  if (distribution_.effectively_smooth() || !includes(which, kLobeGlossy, kLobeReflection)) return Rgb(0.0f);
  const Vec3 wo = frame_.to_local(wo_world), wi = frame_.to_local(wi_world);
  if (!(wo.z > 0) || !(wi.z > 0)) return Rgb(0.0f);
  const Vec3 h = wo + wi;
  const float len = length(h);
  if (!(len > 0)) return Rgb(0.0f);
  const Vec3 wm = h / len;
  // D G2 F / (4 cos_o cos_i), times cos_i.
  const float value = distribution_.D(wm) * distribution_.G2(wo, wi) / (4.0f * wo.z);
  const Rgb f = fresnel_(dot(wo, wm)) * compensation(wo.z) * value;
  return is_finite(f) ? f : Rgb(0.0f);
}

float ConductorBSDF::pdf(const Vec3& wo_world, const Vec3& wi_world) const {
  if (distribution_.effectively_smooth()) return 0.0f;
  const Vec3 wo = frame_.to_local(wo_world), wi = frame_.to_local(wi_world);
  if (!(wo.z > 0) || !(wi.z > 0)) return 0.0f;
  const Vec3 h = wo + wi;
  const float len = length(h);
  if (!(len > 0)) return 0.0f;
  const Vec3 wm = h / len;
  const float c = dot(wo, wm);
  if (!(c > 0)) return 0.0f;
  // The Jacobian of reflection, dwm / dwi = 1 / (4 wo·wm) (Walter et al. 2007, eq. 14).
  const float p = distribution_.D_visible(wo, wm) / (4.0f * c);
  return std::isfinite(p) ? p : 0.0f;
}

std::optional<BSDFSample> ConductorBSDF::sample(const Vec3& wo_world, float, float u1, float u2) const {
  const Vec3 wo = frame_.to_local(wo_world);
  if (!(wo.z > 0)) return std::nullopt;
  if (distribution_.effectively_smooth())
    return delta_sample(frame_.to_world(mirror_local(wo)), 1.0f, fresnel_(wo.z), kLobeReflection);
  BSDFSample s;
  const Vec3 wm = distribution_.sample_visible(wo, u1, u2);
  const float c = dot(wo, wm);
  if (!(c > 0)) return std::nullopt;
  const Vec3 wi = wm * (2.0f * c) - wo;
  if (!(wi.z > 0)) return std::nullopt;
  s.wi = normalize(frame_.to_world(wi));
  // The pdf as pdf() computes it for the world direction returned, so that MIS sees one value.
  s.pdf = pdf(wo_world, s.wi);
  // eval / pdf = F G2 / G1(wo) = F (1 + Lambda_o) / (1 + Lambda_o + Lambda_i), with D and the
  // Jacobian cancelled (Heitz 2018, §4).
  const float lo = distribution_.lambda(wo), li = distribution_.lambda(frame_.to_local(s.wi));
  s.weight = fresnel_(c) * compensation(wo.z) * ((1.0f + lo) / (1.0f + lo + li));
  s.lobe = kLobeReflection | kLobeGlossy;
  return checked(s);
}

// ---- Dielectric ----

DielectricBSDF::DielectricBSDF(const Frame& frame, float eta, float alpha, const Rgb& transmission_tint, bool thin,
                               Transport transport, bool energy_compensation)
    : frame_(frame),
      eta_(std::isfinite(eta) && eta > 0 ? eta : 1.0f),
      distribution_(alpha, alpha),
      tint_(transmission_tint),
      thin_(thin),
      transport_(transport),
      compensate_(energy_compensation) {}

float DielectricBSDF::compensation(const Vec3& wo) const {
  if (!compensate_ || is_delta()) return 1.0f;
  const float e = microfacet_albedo::dielectric(std::fabs(wo.z), distribution_.alpha_x(), wo.z > 0 ? eta_ : 1.0f / eta_);
  return e > 0 ? 1.0f / e : 1.0f;
}

uint8_t DielectricBSDF::lobes() const {
  if (is_delta()) {
    if (!thin_ && eta_ == 1.0f) return kLobeTransmission | kLobeSpecular;  // index-matched: no interface
    return kLobeReflection | kLobeTransmission | kLobeSpecular;
  }
  return kLobeReflection | kLobeTransmission | kLobeGlossy;
}

std::optional<BSDFSample> DielectricBSDF::sample_smooth(const Vec3& wo, float uc) const {
  const float R = fresnel_across(wo.z, eta_), T = 1.0f - R;
  // Reflection with probability R, refraction with T: each weight is then 1 (times the tint
  // and the radiance scaling for refraction).
  if (uc < R) return delta_sample(frame_.to_world(mirror_local(wo)), R, Rgb(1.0f), kLobeReflection);
  const bool outside = wo.z > 0;
  const Vec3 n = outside ? kLocalNormal : -kLocalNormal;
  Vec3 wi;
  if (!refract(-wo, n, outside ? 1.0f / eta_ : eta_, wi)) return std::nullopt;  // R = 1 then: not reached
  const float eta_p = outside ? eta_ : 1.0f / eta_;  // index on wi's side / on wo's side
  return delta_sample(frame_.to_world(wi), T, transport_ == Transport::Radiance ? tint_ / (eta_p * eta_p) : tint_,
                      kLobeTransmission);
}

std::optional<BSDFSample> DielectricBSDF::sample_thin(const Vec3& wo, float uc) const {
  float R = fresnel_dielectric(std::fabs(wo.z), 1.0f, eta_), T = 1.0f - R;
  // The light reflected back and forth inside the slab: a geometric series in R² (the two
  // faces see the same angle and index, so have the same R).
  if (R < 1.0f) {
    R += T * T * R / (1.0f - R * R);
    T = 1.0f - R;
  }
  if (uc < R) return delta_sample(frame_.to_world(mirror_local(wo)), R, Rgb(1.0f), kLobeReflection);
  // Out into the medium it came from: no change of index to scale by.
  return delta_sample(-frame_.to_world(wo), T, tint_, kLobeTransmission);
}

bool DielectricBSDF::half_vector(const Vec3& wo, const Vec3& wi, Vec3& wm, float& eta_p) const {
  if (wo.z == 0 || wi.z == 0) return false;
  const bool reflection = wo.z * wi.z > 0;
  eta_p = reflection ? 1.0f : (wo.z > 0 ? eta_ : 1.0f / eta_);
  // The generalized half vector, proportional to eta_i wi + eta_o wo (Walter et al. 2007,
  // eq. 16), turned to the front side.
  const Vec3 h = wi * eta_p + wo;
  const float len = length(h);
  if (!(len > 1e-6f)) return false;
  wm = h / len;
  if (wm.z < 0) wm = -wm;
  // A microfacet seen from behind by either direction contributes nothing (Walter et al. 2007,
  // eq. 21's chi+ factors).
  if (dot(wm, wi) * wi.z <= 0 || dot(wm, wo) * wo.z <= 0) return false;
  return wm.z > 0;
}

Rgb DielectricBSDF::eval_local(const Vec3& wo, const Vec3& wi, uint8_t which) const {
  Vec3 wm;
  float eta_p;
  if (!half_vector(wo, wi, wm, eta_p)) return Rgb(0.0f);
  const float F = fresnel_across(dot(wo, wm), eta_);
  const float D = distribution_.D(wm), G = distribution_.G2(wo, wi);
  float value;
  if (wo.z * wi.z > 0) {
    if (!includes(which, kLobeGlossy, kLobeReflection)) return Rgb(0.0f);
    value = D * G * F / (4.0f * std::fabs(wo.z)) * compensation(wo);  // Walter et al. 2007, eq. 20, times |cos_i|
    return std::isfinite(value) ? Rgb(value) : Rgb(0.0f);
  }
  if (!includes(which, kLobeGlossy, kLobeTransmission)) return Rgb(0.0f);
  // Walter et al. 2007, eq. 21: |wi·wm| |wo·wm| eta_i² (1 − F) G D / (|cos_i| |cos_o|
  // (eta_i wi·wm + eta_o wo·wm)²), here divided through by eta_o² and times |cos_i|.
  const float a = dot(wi, wm), b = dot(wo, wm);
  const float denom = (a + b / eta_p) * (a + b / eta_p);
  value = D * G * (1.0f - F) * std::fabs(a * b) / (std::fabs(wo.z) * denom);
  if (transport_ == Transport::Radiance) value /= eta_p * eta_p;
  const Rgb f = tint_ * (value * compensation(wo));
  return is_finite(f) ? f : Rgb(0.0f);
}

float DielectricBSDF::pdf_local(const Vec3& wo, const Vec3& wi) const {
  Vec3 wm;
  float eta_p;
  if (!half_vector(wo, wi, wm, eta_p)) return 0.0f;
  const float R = fresnel_across(dot(wo, wm), eta_);
  const float dv = distribution_.D_visible(wo, wm);
  float p;
  if (wo.z * wi.z > 0) {
    p = dv / (4.0f * std::fabs(dot(wo, wm))) * R;
  } else {
    // The Jacobian of refraction, dwm / dwi = eta_i² |wi·wm| / (eta_i wi·wm + eta_o wo·wm)²
    // (Walter et al. 2007, eq. 17), in units of eta_o.
    const float a = dot(wi, wm), b = dot(wo, wm);
    const float denom = (a + b / eta_p) * (a + b / eta_p);
    p = dv * std::fabs(a) / denom * (1.0f - R);
  }
  return std::isfinite(p) ? p : 0.0f;
}

Rgb DielectricBSDF::eval(const Vec3& wo, const Vec3& wi, uint8_t which) const {
  if (is_delta()) return Rgb(0.0f);
  return eval_local(frame_.to_local(wo), frame_.to_local(wi), which);
}

float DielectricBSDF::pdf(const Vec3& wo, const Vec3& wi) const {
  if (is_delta()) return 0.0f;
  return pdf_local(frame_.to_local(wo), frame_.to_local(wi));
}

std::optional<BSDFSample> DielectricBSDF::sample(const Vec3& wo_world, float uc, float u1, float u2) const {
  const Vec3 wo = frame_.to_local(wo_world);
  if (wo.z == 0 || !is_finite(wo)) return std::nullopt;
  if (thin_) return sample_thin(wo, uc);
  if (is_delta()) return sample_smooth(wo, uc);
  // A microfacet visible from wo, then reflection or refraction through it chosen by its
  // Fresnel reflectance (Walter et al. 2007, §5.3, with Heitz 2018's visible normals).
  const Vec3 wm = distribution_.sample_visible(wo, u1, u2);
  const float c = dot(wo, wm);
  if (c == 0) return std::nullopt;
  const float R = fresnel_across(c, eta_);
  Vec3 wi;
  uint8_t lobe;
  if (uc < R) {
    wi = wm * (2.0f * c) - wo;
    if (!(wi.z * wo.z > 0)) return std::nullopt;
    lobe = kLobeReflection | kLobeGlossy;
  } else {
    const bool outside = c > 0;
    if (!refract(-wo, outside ? wm : -wm, outside ? 1.0f / eta_ : eta_, wi)) return std::nullopt;
    wi = normalize(wi);
    if (!(wi.z * wo.z < 0)) return std::nullopt;
    lobe = kLobeTransmission | kLobeGlossy;
  }
  return non_delta_sample(
      frame_, wi, lobe, [&](const Vec3& w) { return pdf_local(wo, w); },
      [&](const Vec3& w) { return eval_local(wo, w, kLobeAll); });
}

// ---- glTF 2.0 metallic-roughness ----

GltfBSDF::GltfBSDF(const Frame& frame, const Rgb& base_color, float metallic, float roughness, float ior,
                   float transmission, const GltfLayers::Factors& layers, const std::optional<GltfVolume>& volume,
                   const std::optional<Frame>& coat_frame)
    : frame_(frame),
      base_(clamp01(base_color.x), clamp01(base_color.y), clamp01(base_color.z)),
      metallic_(clamp01(metallic)),
      transmission_(clamp01(transmission)),
      f0_(0.04f),
      distribution_(clamp01(roughness) * clamp01(roughness)) {
  // KHR_materials_ior: F0 = ((ior − 1) / (ior + 1))²; ior 1.5 gives glTF's 0.04.
  if (std::isfinite(ior) && ior >= 1.0f) {
    const float r = (ior - 1.0f) / (ior + 1.0f);
    f0_ = r * r;
  } else {
    ior = 1.5f;
  }
  specular_f0_ = Rgb(f0_);
  unlit_ = layers.unlit;
  if (layers.has_specular()) {
    layered_specular_ = true;
    specular_weight_ = clamp01(layers.specular);
    const Rgb c = layers.specular_color;
    specular_f0_ = Rgb(std::min(1.0f, f0_ * std::max(0.0f, c.x)), std::min(1.0f, f0_ * std::max(0.0f, c.y)),
                       std::min(1.0f, f0_ * std::max(0.0f, c.z)));
    if (!is_finite(specular_f0_)) specular_f0_ = Rgb(f0_);
  }
  if (layers.has_iridescence() && std::isfinite(layers.iridescence_thickness)) {
    film_ = true;
    iridescence_ = clamp01(layers.iridescence);
    film_ior_ = std::isfinite(layers.iridescence_ior) ? std::max(1.0f, layers.iridescence_ior) : 1.3f;
    film_thickness_ = std::max(0.0f, layers.iridescence_thickness);
    const ThinFilmQuadrature& q = ThinFilmQuadrature::instance();
    const RgbToSpectrum* up = metallic_ > 0 ? &RgbToSpectrum::instance() : nullptr;
    const Vec3 coefficients = up ? up->coefficients(base_) : Vec3(0.0f);
    for (int k = 0; k < ThinFilmQuadrature::kSamples; ++k) {
      dielectric_substrate_[k] = ior;
      if (up) {
        // The metal's F0 at this wavelength: its base colour as a smooth spectrum.
        const float l = q.lambda[k];
        const float f0 = coefficients.x * up->band(0, l) + coefficients.y * up->band(1, l) + coefficients.z * up->band(2, l);
        metal_substrate_[k] = ior_from_f0(f0);
      }
    }
  }
  if (film_) {
    const RgbToSpectrum& up = RgbToSpectrum::instance();
    base_coefficients_ = up.coefficients(base_);
    f0_coefficients_ = up.coefficients(specular_f0_);
    sheen_coefficients_ = up.coefficients(Rgb(clamp01(layers.sheen_color.x), clamp01(layers.sheen_color.y),
                                              clamp01(layers.sheen_color.z)));
  }
  if (layers.has_sheen()) {
    sheen_ = true;
    sheen_color_ = Rgb(clamp01(layers.sheen_color.x), clamp01(layers.sheen_color.y), clamp01(layers.sheen_color.z));
    sheen_max_ = max_component(sheen_color_);
    sheen_lobe_ = CharlieSheen(layers.sheen_roughness);
    sheen_ = sheen_max_ > 0;
  }
  if (layers.has_clearcoat()) {
    coat_ = true;
    coat_weight_ = clamp01(layers.clearcoat);
    const float r = clamp01(layers.clearcoat_roughness);
    coat_distribution_ = TrowbridgeReitz(r * r);
    coat_ = coat_weight_ > 0;
    if (coat_frame) {
      own_coat_frame_ = true;
      coat_frame_ = *coat_frame;
    }
  }
  if (volume && transmission_ > 0 && metallic_ < 1 && !unlit_) {
    volume_ = true;
    volume_params_ = *volume;
    interface_ = DielectricBSDF(volume->front, volume->eta, distribution_.alpha_x(), Rgb(1.0f), false, volume->transport);
    interface_delta_ = (interface_.lobes() & kLobeSpecular) != 0;
    // The layers lie over the outside of the surface: from inside, only the base is seen.
    if (volume->viewed_from_inside) sheen_ = coat_ = false;
  }
}

float GltfBSDF::interface_reflectance(const Vec3& wo) const {
  return fresnel_across(dot(frame_.to_world(wo), volume_params_.front.n), volume_params_.eta);
}

float GltfBSDF::interface_transmittance(const Vec3& wo) const {
  const float cos_front = dot(frame_.to_world(wo), volume_params_.front.n);
  const float T = 1.0f - fresnel_across(cos_front, volume_params_.eta);
  if (volume_params_.transport == Transport::Importance) return T;
  const float eta_p = cos_front > 0 ? volume_params_.eta : 1.0f / volume_params_.eta;  // index on wi's side / wo's
  return T / (eta_p * eta_p);
}

Rgb GltfBSDF::dielectric_fresnel(float cos_theta) const {
  const float fw = schlick_weight(cos_theta);
  Rgb f = specular_f0_ + (Rgb(1.0f) - specular_f0_) * fw;
  if (film_ && iridescence_ > 0) {
    const Rgb film = thin_film_rgb(cos_theta, film_ior_, dielectric_substrate_, film_thickness_);
    f = f + (film - f) * iridescence_;
  }
  return f;
}

Rgb GltfBSDF::metal_fresnel(float cos_theta) const {
  Rgb f = base_ + (Rgb(1.0f) - base_) * schlick_weight(cos_theta);
  if (film_ && iridescence_ > 0) {
    const Rgb film = thin_film_rgb(cos_theta, film_ior_, metal_substrate_, film_thickness_);
    f = f + (film - f) * iridescence_;
  }
  return f;
}

float GltfBSDF::coat_fresnel(float cos_o) const { return 0.04f + 0.96f * schlick_weight(cos_o); }

float GltfBSDF::base_scale(float cos_o, float cos_i, float coat_cos_o) const {
  float s = 1.0f;
  if (sheen_)
    s = std::min(1.0f - sheen_max_ * std::min(1.0f, sheen_lobe_.albedo(cos_o)),
                 1.0f - sheen_max_ * std::min(1.0f, sheen_lobe_.albedo(cos_i)));
  if (coat_) s *= 1.0f - coat_reflectance(coat_cos_o);
  return std::max(0.0f, s);
}

float GltfBSDF::coat_lobe(const Vec3& wo, const Vec3& wi) const {
  if (!(wo.z > 0) || !(wi.z > 0)) return 0.0f;
  // coat_brdf = D V with V = G2 / (4 |N_c·L| |N_c·V|), times |N_c·L|.
  const Vec3 h = normalize(wo + wi);
  const float coat = coat_distribution_.D(h) * coat_distribution_.G2(wo, wi) / (4.0f * wo.z);
  return coat_reflectance(wo.z) * coat;
}

float GltfBSDF::coat_pdf(const Vec3& wo, const Vec3& wi, float weight) const {
  if (!(wo.z > 0) || !(wi.z > 0)) return 0.0f;
  const Vec3 h = normalize(wo + wi);
  const float c = dot(wo, h);
  return c > 0 ? weight * coat_distribution_.D_visible(wo, h) / (4.0f * c) : 0.0f;
}

Vec3 GltfBSDF::coat_mirror(const Vec3& wo) const {
  return normalize(coat_frame_.to_world(mirror_local(to_coat(wo))));
}

float GltfBSDF::mirror_probability(const LobeWeights& w, const Vec3& wo) const {
  return (smooth() ? w.specular : 0.0f) + (coat_ && coat_smooth() && !own_coat_frame_ ? w.coat : 0.0f) +
         (volume_ && interface_delta_ ? w.transmission * interface_reflectance(wo) : 0.0f);
}

Rgb GltfBSDF::mirror_reflectance(const Vec3& wo) const {
  // H = N, so V·H = cos theta_o, and the mirror's L makes the same angle as V.
  Rgb r(0.0f);
  const float coat_cos_o = coat_ ? coat_cos(wo) : wo.z;
  if (smooth()) {
    const float fw = schlick_weight(wo.z);
    Rgb fd_rgb(f0_ + (1.0f - f0_) * fw);
    if ((layered_specular_ || film_) && metallic_ < 1) fd_rgb = dielectric_fresnel(wo.z) * specular_weight_;
    const Rgb fm = film_ && metallic_ > 0 ? metal_fresnel(wo.z) : base_ + (Rgb(1.0f) - base_) * fw;
    r = (fd_rgb * ((1.0f - metallic_) * opaque_share()) + fm * metallic_) * base_scale(wo.z, wo.z, coat_cos_o);
  }
  if (volume_ && interface_delta_)
    r += Rgb((1.0f - metallic_) * transmission_ * interface_reflectance(wo) * base_scale(wo.z, wo.z, coat_cos_o));
  if (coat_ && coat_smooth() && !own_coat_frame_) r += Rgb(coat_reflectance(wo.z));
  return r;
}

// ---- glTF at one wavelength (the spectral path integrator; only for a thin film) ----

GltfBSDF::Lane GltfBSDF::lane(float lambda) const {
  // The RGB parameters as the smooth spectra that the integrator's RGB upsampling gives them
  // (shading/spectrum.h), at this wavelength.
  const RgbToSpectrum& up = RgbToSpectrum::instance();
  const float b0 = up.band(0, lambda), b1 = up.band(1, lambda), b2 = up.band(2, lambda);
  const auto at = [&](const Vec3& c) { return c.x * b0 + c.y * b1 + c.z * b2; };
  Lane l;
  l.lambda = lambda;
  l.base = clamp01(at(base_coefficients_));
  l.f0 = clamp01(at(f0_coefficients_));
  l.sheen = clamp01(at(sheen_coefficients_));
  l.metal_ior = ior_from_f0(l.base);
  return l;
}

float GltfBSDF::dielectric_fresnel_lane(float cos_theta, const Lane& l) const {
  float f = l.f0 + (1.0f - l.f0) * schlick_weight(cos_theta);
  f += (thin_film_reflectance(cos_theta, film_ior_, dielectric_substrate_[0], film_thickness_, l.lambda) - f) * iridescence_;
  return f * specular_weight_;
}

float GltfBSDF::metal_fresnel_lane(float cos_theta, const Lane& l) const {
  float f = l.base + (1.0f - l.base) * schlick_weight(cos_theta);
  return f + (thin_film_reflectance(cos_theta, film_ior_, l.metal_ior, film_thickness_, l.lambda) - f) * iridescence_;
}

float GltfBSDF::eval_lane(const Vec3& wo, const Vec3& wi, const Lane& l) const {
  // eval_local with every colour at this wavelength; the dielectric's diffuse is weighed by
  // 1 − F at the wavelength (RGB takes max(F) over the channels).
  if (unlit_ || !(wo.z > 0) || wi.z == 0 || !is_finite(wi)) return 0.0f;
  const float coat_cos_o = coat_ ? coat_cos(wo) : wo.z;
  // The base and sheen (and a coat that shares their frame).
  const auto base = [&]() -> float {
    if (wi.z > 0) {
      const Vec3 h = normalize(wo + wi);
      const float c = std::fabs(dot(wo, h));
      const float fd = metallic_ < 1 ? dielectric_fresnel_lane(c, l) : 0.0f;
      float f = l.base * ((1.0f - metallic_) * (1.0f - transmission_) * (1.0f - fd) / kPi);
      if (!smooth()) {
        const float spec = distribution_.D(h) * distribution_.G2(wo, wi) / (4.0f * wo.z * wi.z);
        const float fm = metallic_ > 0 ? metal_fresnel_lane(c, l) : 0.0f;
        f += (fd * (1.0f - metallic_) * opaque_share() + fm * metallic_) * spec;
      }
      f *= wi.z;
      if (volume_) f += (1.0f - metallic_) * transmission_ * interface_eval(wo, wi, kLobeReflection).y;
      if (sheen_ || coat_) {
        f *= base_scale(wo.z, wi.z, coat_cos_o);
        const float coat_left = 1.0f - coat_reflectance(coat_cos_o);
        if (sheen_) {
          const float norm = std::max(1.0f, std::max(sheen_lobe_.albedo(wo.z), sheen_lobe_.albedo(wi.z)));
          f += l.sheen * coat_left * sheen_lobe_.eval(wo, wi) / norm;
        }
        if (coat_ && !coat_smooth() && !own_coat_frame_)
          f += coat_reflectance(wo.z) * coat_distribution_.D(h) * coat_distribution_.G2(wo, wi) / (4.0f * wo.z);
      }
      return f;
    }
    if (volume_) {
      float f = l.base * (1.0f - metallic_) * transmission_ * interface_eval(wo, wi, kLobeTransmission).y;
      if (sheen_ || coat_) f *= base_scale(wo.z, -wi.z, coat_cos_o);
      return f;
    }
    if (smooth() || transmission_ <= 0 || metallic_ >= 1) return 0.0f;
    const Vec3 lt(wi.x, wi.y, -wi.z);
    const Vec3 h = normalize(wo + lt);
    const float fd = dielectric_fresnel_lane(std::fabs(dot(wo, h)), l);
    const float btdf = distribution_.D(h) * distribution_.G2(wo, lt) / (4.0f * wo.z * lt.z);
    float f = l.base * (1.0f - metallic_) * (1.0f - fd) * transmission_ * btdf * lt.z;
    if (sheen_ || coat_) f *= base_scale(wo.z, lt.z, coat_cos_o);
    return f;
  };
  float f = base();
  if (coat_ && !coat_smooth() && own_coat_frame_) f += coat_lobe(to_coat(wo), to_coat(wi));
  return std::isfinite(f) ? f : 0.0f;
}

bool GltfBSDF::eval_spectral(const Vec3& wo, const Vec3& wi, const float* lambda, int n, float* out) const {
  if (!film_) return false;
  const Vec3 o = frame_.to_local(wo), i = frame_.to_local(wi);
  for (int k = 0; k < n; ++k) out[k] = eval_lane(o, i, lane(lambda[k]));
  return true;
}

bool GltfBSDF::sample_weight_spectral(const Vec3& wo_world, const BSDFSample& s, const float* lambda, int n,
                                      float* out) const {
  if (!film_) return false;
  const Vec3 wo = frame_.to_local(wo_world);
  if (!s.is_specular()) {
    const Vec3 wi = frame_.to_local(s.wi);
    for (int k = 0; k < n; ++k) out[k] = eval_lane(wo, wi, lane(lambda[k])) / s.pdf;
    return true;
  }
  const float coat_cos_o = coat_ ? coat_cos(wo) : wo.z;
  if (own_coat_frame_ && coat_ && coat_smooth() && !(s.lobe & kLobeTransmission) && s.wi == coat_mirror(wo)) {
    // The coat's own mirror, which sample() returns in exactly this direction: c F_c, the
    // same at every wavelength.
    for (int k = 0; k < n; ++k) out[k] = coat_reflectance(coat_cos_o) / s.pdf;
    return true;
  }
  // The delta lobes of sample(): the mirror or straight through the sheet.
  const float scale = base_scale(wo.z, wo.z, coat_cos_o);
  for (int k = 0; k < n; ++k) {
    const Lane l = lane(lambda[k]);
    const float fd = metallic_ < 1 ? dielectric_fresnel_lane(wo.z, l) : 0.0f;
    float r;
    if (s.lobe & kLobeTransmission) {
      r = l.base * (1.0f - metallic_) * transmission_ * scale * (volume_ ? interface_transmittance(wo) : 1.0f - fd);
    } else {
      r = 0;
      if (smooth())
        r = (fd * (1.0f - metallic_) * opaque_share() + (metallic_ > 0 ? metal_fresnel_lane(wo.z, l) : 0.0f) * metallic_) *
            scale;
      if (volume_ && interface_delta_) r += (1.0f - metallic_) * transmission_ * interface_reflectance(wo) * scale;
      if (coat_ && coat_smooth() && !own_coat_frame_) r += coat_reflectance(wo.z);
    }
    out[k] = r / s.pdf;
  }
  return true;
}

uint8_t GltfBSDF::lobes() const {
  if (unlit_) return 0;
  const uint8_t kind = smooth() ? kLobeSpecular : kLobeGlossy;
  uint8_t l = kLobeReflection | kind;
  if (metallic_ < 1 && transmission_ < 1 && luminance(base_) > 0) l |= kLobeDiffuse;
  if (volume_) {
    l |= interface_.lobes();
  } else if (metallic_ < 1 && transmission_ > 0 && luminance(base_) > 0) {
    l |= kLobeTransmission | kind;
  }
  if (sheen_) l |= kLobeReflection | kLobeGlossy;
  if (coat_) l |= kLobeReflection | (coat_smooth() ? kLobeSpecular : kLobeGlossy);
  return l;
}

GltfBSDF::LobeWeights GltfBSDF::lobe_weights(const Vec3& wo) const {
  // Each lobe's albedo estimated with Schlick's F at the macro normal; a lobe that exists keeps
  // at least 1% so that every direction eval() reaches has a positive pdf.
  LobeWeights w;
  if (unlit_) return w;
  // The layers' estimates cost a film evaluation or two: kept for the last N·V (and N_c·V)
  // asked (an integrator asks for one wo, through sample() and pdf(), many times).
  const bool layered = film_ || sheen_ || coat_;
  const float coat_cos_o = coat_ ? coat_cos(wo) : wo.z;
  if (layered && wo.z == cached_cos_ && (!own_coat_frame_ || coat_cos_o == cached_coat_cos_)) return cached_weights_;
  const float fw = schlick_weight(wo.z);
  float fd = f0_ + (1.0f - f0_) * fw;
  float fd_max = fd;
  if ((layered_specular_ || film_) && metallic_ < 1) {
    const Rgb f = dielectric_fresnel(wo.z);
    fd = specular_weight_ * luminance(f);
    fd_max = specular_weight_ * max_component(f);
  }
  const float fm = luminance(film_ && metallic_ > 0 ? metal_fresnel(wo.z) : base_ + (Rgb(1.0f) - base_) * fw);
  const float base = luminance(base_);
  // With a volume and transmission 1 the opaque share has no specular lobe (the interface
  // reflects instead): it gets no samples, so that such glass samples as DielectricBSDF does.
  const bool specular_lobe = !volume_ || metallic_ > 0 || opaque_share() > 0;
  w.specular = specular_lobe ? std::max(0.01f, (1.0f - metallic_) * fd * opaque_share() + metallic_ * fm) : 0.0f;
  if (metallic_ < 1 && transmission_ < 1 && base > 0)
    w.diffuse = std::max(0.01f, (1.0f - metallic_) * (1.0f - fd_max) * (1.0f - transmission_) * base);
  if (volume_) {
    // The interface reflects F and refracts the rest, tinted by the base colour.
    w.transmission = std::max(0.01f, (1.0f - metallic_) * transmission_ * (fd + (1.0f - fd) * std::max(0.05f, base)));
  } else if (metallic_ < 1 && transmission_ > 0 && base > 0) {
    w.transmission = std::max(0.01f, (1.0f - metallic_) * (1.0f - fd_max) * transmission_ * base);
  }
  if (sheen_ || coat_) {
    // The base's share is what the layers above leave of it at N·V.
    const float scale = base_scale(wo.z, wo.z, coat_cos_o);
    w.specular *= scale;
    w.diffuse *= scale;
    w.transmission *= scale;
    const float coat_left = 1.0f - coat_reflectance(coat_cos_o);
    if (sheen_)
      w.sheen = std::max(0.01f, coat_left * luminance(sheen_color_) * std::min(1.0f, sheen_lobe_.albedo(wo.z)));
    // A viewer at or below the coat's own normal sees no coat: it gets no samples.
    if (coat_ && coat_cos_o > 0) w.coat = std::max(0.01f, coat_reflectance(coat_cos_o));
  }
  const float total = w.diffuse + w.specular + w.transmission + w.sheen + w.coat;
  w.diffuse /= total;
  w.specular /= total;
  w.transmission /= total;
  w.sheen /= total;
  w.coat /= total;
  if (layered) {
    cached_cos_ = wo.z;
    cached_coat_cos_ = coat_cos_o;
    cached_weights_ = w;
  }
  return w;
}

Rgb GltfBSDF::eval_local(const Vec3& wo, const Vec3& wi, uint8_t which) const {
  if (unlit_ || !(wo.z > 0) || wi.z == 0 || !is_finite(wi)) return Rgb(0.0f);
  const bool extended = layered_specular_ || film_;
  const float coat_cos_o = coat_ ? coat_cos(wo) : wo.z;
  // The base and sheen (and a rough coat that shares their frame), before the final check.
  const auto base = [&]() -> Rgb {
    if (wi.z > 0) {
      const Vec3 h = normalize(wo + wi);
      const float c = std::fabs(dot(wo, h));
      const float fw = schlick_weight(c);
      float fd = f0_ + (1.0f - f0_) * fw;
      Rgb fd_rgb(fd);
      if (extended && metallic_ < 1) {
        fd_rgb = dielectric_fresnel(c) * specular_weight_;
        fd = max_component(fd_rgb);
      }
      Rgb f(0.0f);
      if (includes(which, kLobeDiffuse, kLobeReflection))
        f += base_ * ((1.0f - metallic_) * (1.0f - transmission_) * (1.0f - fd) / kPi);
      if (!smooth() && includes(which, kLobeGlossy, kLobeReflection)) {
        // specular_brdf = V D with V = G2 / (4 |N·L| |N·V|).
        const float spec = distribution_.D(h) * distribution_.G2(wo, wi) / (4.0f * wo.z * wi.z);
        const Rgb fm = film_ && metallic_ > 0 ? metal_fresnel(c) : base_ + (Rgb(1.0f) - base_) * fw;
        f += (fd_rgb * ((1.0f - metallic_) * opaque_share()) + fm * metallic_) * spec;
      }
      f = f * wi.z;
      if (volume_) f += interface_eval(wo, wi, which) * ((1.0f - metallic_) * transmission_);
      if (sheen_ || coat_) {
        f = f * base_scale(wo.z, wi.z, coat_cos_o);
        if (includes(which, kLobeGlossy, kLobeReflection)) {
          const float coat_left = 1.0f - coat_reflectance(coat_cos_o);
          if (sheen_) {
            // The lobe kept to an albedo of at most 1 (CharlieSheen::albedo), symmetrically.
            const float norm = std::max(1.0f, std::max(sheen_lobe_.albedo(wo.z), sheen_lobe_.albedo(wi.z)));
            f += sheen_color_ * (coat_left * sheen_lobe_.eval(wo, wi) / norm);
          }
          if (coat_ && !coat_smooth() && !own_coat_frame_) f += Rgb(coat_lobe(wo, wi));
        }
      }
      return f;
    }
    if (volume_) {
      // Refracted into (or out of) the volume, tinted by the base colour.
      Rgb f = base_ * interface_eval(wo, wi, which) * ((1.0f - metallic_) * transmission_);
      if (sheen_ || coat_) f = f * base_scale(wo.z, -wi.z, coat_cos_o);
      return f;
    }
    if (smooth() || transmission_ <= 0 || metallic_ >= 1 || !includes(which, kLobeGlossy, kLobeTransmission))
      return Rgb(0.0f);
    // KHR_materials_transmission, thin-walled: the specular BRDF of L mirrored to V's side.
    const Vec3 l(wi.x, wi.y, -wi.z);
    const Vec3 h = normalize(wo + l);
    const float c = std::fabs(dot(wo, h));
    const float fd = extended ? specular_weight_ * max_component(dielectric_fresnel(c)) : f0_ + (1.0f - f0_) * schlick_weight(c);
    const float btdf = distribution_.D(h) * distribution_.G2(wo, l) / (4.0f * wo.z * l.z);
    Rgb f = base_ * ((1.0f - metallic_) * (1.0f - fd) * transmission_ * btdf * l.z);
    if (sheen_ || coat_) f = f * base_scale(wo.z, l.z, coat_cos_o);
    return f;
  };
  Rgb f = base();
  // A coat on its own normal reflects over its own hemisphere, whichever side of the base's
  // wi lies on.
  if (coat_ && !coat_smooth() && own_coat_frame_ && includes(which, kLobeGlossy, kLobeReflection))
    f += Rgb(coat_lobe(to_coat(wo), to_coat(wi)));
  return is_finite(f) ? f : Rgb(0.0f);
}

float GltfBSDF::pdf_local(const Vec3& wo, const Vec3& wi) const {
  if (unlit_ || !(wo.z > 0) || wi.z == 0 || !is_finite(wi)) return 0.0f;
  const LobeWeights w = lobe_weights(wo);
  float p = 0;
  if (wi.z > 0) {
    p = (w.diffuse + w.sheen) * wi.z / kPi;
    const Vec3 h = normalize(wo + wi);
    const float c = dot(wo, h);
    if (!smooth() && c > 0) p += w.specular * distribution_.D_visible(wo, h) / (4.0f * c);
    if (coat_ && !coat_smooth() && !own_coat_frame_) p += coat_pdf(wo, wi, w.coat);
    if (volume_) p += w.transmission * interface_.pdf(frame_.to_world(wo), frame_.to_world(wi));
  } else if (volume_) {
    p = w.transmission * interface_.pdf(frame_.to_world(wo), frame_.to_world(wi));
  } else if (!smooth() && w.transmission > 0) {
    const Vec3 l(wi.x, wi.y, -wi.z);
    const Vec3 h = normalize(wo + l);
    const float c = dot(wo, h);
    if (c > 0) p = w.transmission * distribution_.D_visible(wo, h) / (4.0f * c);
  }
  if (coat_ && !coat_smooth() && own_coat_frame_) p += coat_pdf(to_coat(wo), to_coat(wi), w.coat);
  return std::isfinite(p) ? p : 0.0f;
}

Rgb GltfBSDF::eval(const Vec3& wo, const Vec3& wi, uint8_t which) const {
  return eval_local(frame_.to_local(wo), frame_.to_local(wi), which);
}

float GltfBSDF::pdf(const Vec3& wo, const Vec3& wi) const {
  return pdf_local(frame_.to_local(wo), frame_.to_local(wi));
}

std::optional<BSDFSample> GltfBSDF::sample(const Vec3& wo_world, float uc, float u1, float u2) const {
  if (unlit_) return std::nullopt;
  const Vec3 wo = frame_.to_local(wo_world);
  if (!(wo.z > 0)) return std::nullopt;
  const LobeWeights w = lobe_weights(wo);
  Vec3 wi;
  uint8_t lobe;
  // The lobes in the order diffuse, sheen, coat, specular, transmission along uc.
  const bool diffuse = uc < w.diffuse;
  const bool sheen = !diffuse && uc < w.diffuse + w.sheen;
  const bool coat = !diffuse && !sheen && uc < w.diffuse + w.sheen + w.coat;
  const bool specular = !diffuse && !sheen && !coat &&
                        (uc < w.diffuse + w.sheen + w.coat + w.specular || w.transmission <= 0);
  if (diffuse || sheen) {
    wi = cosine_hemisphere(u1, u2);
    lobe = kLobeReflection | (diffuse ? kLobeDiffuse : kLobeGlossy);
  } else if (coat && coat_smooth() && own_coat_frame_) {
    // The smooth coat's mirror about its own normal: a delta lobe of its own.
    return delta_sample(coat_mirror(wo), w.coat, Rgb(coat_reflectance(coat_cos(wo))) / w.coat, kLobeReflection);
  } else if ((coat && coat_smooth()) || (specular && smooth())) {
    // The mirror: the smooth coat's, the smooth base's, or both, which share its direction
    // and so are one delta lobe, chosen with the probability of either.
    return delta_sample(frame_.to_world(mirror_local(wo)), mirror_probability(w, wo),
                        mirror_reflectance(wo) / mirror_probability(w, wo), kLobeReflection);
  } else if (volume_ && !coat && !specular) {
    // The interface, with uc rescaled to the transmission lobe's share of [0, 1).
    const float start = w.diffuse + w.sheen + w.coat + w.specular;
    const float u = std::min(0.99999994f, std::max(0.0f, (uc - start) / w.transmission));
    const std::optional<BSDFSample> s = interface_.sample(wo_world, u, u1, u2);
    if (!s) return std::nullopt;
    if (s->is_specular()) {
      if (s->lobe & kLobeReflection)  // the mirror, shared with the smooth base and coat
        return delta_sample(frame_.to_world(mirror_local(wo)), mirror_probability(w, wo),
                            mirror_reflectance(wo) / mirror_probability(w, wo), kLobeReflection);
      const Rgb transmittance = base_ * ((1.0f - metallic_) * transmission_ * interface_transmittance(wo) *
                                         base_scale(wo.z, wo.z, coat_ ? coat_cos(wo) : wo.z));
      const float probability = w.transmission * s->pdf;
      return delta_sample(s->wi, probability, transmittance / probability, kLobeTransmission);
    }
    wi = frame_.to_local(s->wi);
    lobe = s->lobe;
  } else if (coat) {
    // The coat's visible normals, in its own frame.
    const Vec3 o = to_coat(wo);
    const Vec3 wm = coat_distribution_.sample_visible(o, u1, u2);
    const float c = dot(o, wm);
    if (!(c > 0)) return std::nullopt;
    const Vec3 r = wm * (2.0f * c) - o;
    if (!(r.z > 0)) return std::nullopt;
    wi = from_coat(r);
    lobe = kLobeReflection | kLobeGlossy;
  } else if (smooth()) {
    // Straight through the sheet, under what the layers above leave of it.
    const float fw = schlick_weight(wo.z);
    Rgb fd_rgb(f0_ + (1.0f - f0_) * fw);
    if ((layered_specular_ || film_) && metallic_ < 1) fd_rgb = dielectric_fresnel(wo.z) * specular_weight_;
    const Rgb transmittance = base_ * ((1.0f - metallic_) * (1.0f - max_component(fd_rgb)) * transmission_ *
                                       base_scale(wo.z, wo.z, coat_ ? coat_cos(wo) : wo.z));
    return delta_sample(-wo_world, w.transmission, transmittance / w.transmission, kLobeTransmission);
  } else {
    const Vec3 wm = distribution_.sample_visible(wo, u1, u2);
    const float c = dot(wo, wm);
    if (!(c > 0)) return std::nullopt;
    wi = wm * (2.0f * c) - wo;
    if (!(wi.z > 0)) return std::nullopt;
    if (specular) {
      lobe = kLobeReflection | kLobeGlossy;
    } else {
      wi.z = -wi.z;  // thin-walled: the reflected direction mirrored through the sheet
      lobe = kLobeTransmission | kLobeGlossy;
    }
  }
  if (wi.z == 0) return std::nullopt;
  // One sample of the mixture: the whole eval over the whole pdf, whichever lobe drew wi.
  return non_delta_sample(
      frame_, wi, lobe, [&](const Vec3& v) { return pdf_local(wo, v); },
      [&](const Vec3& v) { return eval_local(wo, v, kLobeAll); });
}

}  // namespace durer
