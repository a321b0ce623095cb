// Physically based BSDFs for the path tracer, behind the BSDF interface of shading/bsdf.h:
// Lambertian diffuse, rough and smooth conductors, rough, smooth and thin dielectrics, and
// glTF 2.0's metallic-roughness material.
//
// Conventions (those of bsdf.h): wo and wi are unit world-space directions pointing away from
// the surface; eval() returns f(wo, wi) |cos theta_i| and pdf() the density per steradian of
// the non-delta lobes; sample() returns weight = eval / pdf for a non-delta lobe, and for a
// delta lobe (lobe has kLobeSpecular) its reflectance or transmittance divided by pdf, the
// probability with which sample() chose it. Each BSDF is built from a Frame: n is the shading
// normal, s and t the tangents an anisotropic roughness is measured along (alpha_x along s,
// alpha_y along t). Roughness is the GGX alpha (glTF's roughness² for GltfBSDF, which takes
// glTF's perceptual roughness). No output is ever NaN: degenerate inputs (a direction on the
// surface, zero roughness, zero-length half vectors) give 0 or no sample.
//
// `eval(wo, wi, which)`: a lobe is included when `which` names its kind (kLobeDiffuse or
// kLobeGlossy) or names no kind, and names its side (kLobeReflection or kLobeTransmission) or
// names no side: kLobeDiffuse is all diffuse light, kLobeTransmission all transmitted light.
#pragma once

#include "renderer/vector.h"
#include "shading/bsdf.h"
#include "shading/microfacet.h"
#include "shading/thin_film.h"

namespace durer {

// Fresnel reflectance of unpolarised light at the boundary from a dielectric of index 1 to a
// conductor of complex index eta + i k (Born & Wolf §14.2; the mean of the s- and
// p-polarised reflectances). cos_i is clamped to [0, 1]. At normal incidence it is
// ((eta − 1)² + k²) / ((eta + 1)² + k²).
float fresnel_conductor(float cos_i, float eta, float k);

// A conductor's reflectance as a function of the cosine between the viewing direction and
// the (micro)facet normal: either exact, from the complex index per RGB channel (relative to
// the medium outside, usually air), or Schlick's approximation tinted by the reflectance at
// normal incidence F0 (the "artist-friendly" form glTF uses for metals).
class ConductorFresnel {
 public:
  static ConductorFresnel complex_index(const Rgb& eta, const Rgb& k) { return {false, eta, k}; }
  static ConductorFresnel schlick(const Rgb& f0) { return {true, f0, Rgb(0.0f)}; }
  Rgb operator()(float cos_theta) const;

 private:
  ConductorFresnel(bool schlick, const Rgb& a, const Rgb& b) : schlick_(schlick), a_(a), b_(b) {}
  bool schlick_;
  Rgb a_, b_;  // eta and k, or F0 and nothing
};

// How the refracted weight of a dielectric is scaled. Radiance (the default, for paths traced
// from the camera) divides by eta'², eta' the index ratio (index on wi's side / index on wo's
// side), since radiance is compressed into a narrower cone on entering a denser medium (Veach
// 1997 §5.2; pbrt-v4's TransportMode::Radiance, Mitsuba 3 likewise). Importance leaves it out:
// the BSDF Walter et al. 2007 write, used for paths traced from lights and by tests of energy.
enum class Transport { Radiance, Importance };

// Lambertian reflection, f = rho / pi, sampled by the cosine (Malley's method). frame.n lies on
// wo's side (the integrator flips it); nothing for wo or wi on or below the surface.
class LambertBSDF final : public BSDF {
 public:
  LambertBSDF(const Frame& frame, const Rgb& reflectance) : frame_(frame), rho_(reflectance) {}
  uint8_t lobes() const override { return kLobeReflection | kLobeDiffuse; }
  Rgb eval(const Vec3& wo, const Vec3& wi, uint8_t which = kLobeAll) const override;
  std::optional<BSDFSample> sample(const Vec3& wo, float uc, float u1, float u2) const override;
  float pdf(const Vec3& wo, const Vec3& wi) const override;

 private:
  Frame frame_;
  Rgb rho_;
};

// A metal: Torrance–Sparrow microfacet reflection with GGX and height-correlated Smith
// masking, f = D(wm) G2(wo, wi) F(wo·wm) / (4 |cos theta_o| |cos theta_i|) (Walter et al. 2007,
// eq. 20; Heitz 2014), sampled by the visible normals (Heitz 2018). A mirror (one delta lobe of
// reflectance F(cos theta_o)) when the roughness is effectively smooth (alpha < 1e-3).
// frame.n lies on wo's side; nothing for wo or wi on or below the surface.
// With energy_compensation, the rough lobe is scaled by Turquin 2019's 1 + F0 (1 − E) / E,
// E = E(cos theta_o, alpha) the albedo of the lobe with F = 1 (shading/microfacet_albedo.h)
// and F0 = F(1), so that a conductor with F = 1 reflects all the light it receives at every
// roughness; an anisotropic surface reads E at alpha = sqrt(alpha_x alpha_y). Off, it is the
// single-scattering model of Mitsuba 3, pbrt-v4 and Blender's GGX.
class ConductorBSDF final : public BSDF {
 public:
  ConductorBSDF(const Frame& frame, float alpha_x, float alpha_y, const ConductorFresnel& fresnel,
                bool energy_compensation = false);
  uint8_t lobes() const override;
  Rgb eval(const Vec3& wo, const Vec3& wi, uint8_t which = kLobeAll) const override;
  std::optional<BSDFSample> sample(const Vec3& wo, float uc, float u1, float u2) const override;
  float pdf(const Vec3& wo, const Vec3& wi) const override;

 private:
  // The multiple-scattering scale at cos theta_o (1 without compensation).
  Rgb compensation(float cos_o) const;

  Frame frame_;
  TrowbridgeReitz distribution_;
  ConductorFresnel fresnel_;
  bool compensate_;
  Rgb f0_;
};

// An interface between two dielectrics (glass, water). frame.n is the surface's FRONT
// (outward) normal, not flipped towards wo: wo may lie on either side. `eta` is the index
// inside (behind frame.n) over the index outside, e.g. 1.5 for glass in air, 1/1.33 for air
// bubbles in water. `alpha` is the GGX roughness (isotropic).
// - Smooth (alpha < 1e-3, or eta = 1): delta reflection and refraction, chosen by the exact
//   Fresnel reflectance; total internal reflection past the critical angle.
// - Rough: Walter et al. 2007 (eqs. 20–21, with the generalized half vector of eq. 16), GGX
//   with height-correlated Smith masking; sampled by the visible normals of wo, reflection or
//   refraction through the sampled microfacet chosen by its Fresnel reflectance.
// - Thin (thin-walled, always smooth, alpha ignored): a slab of this index with parallel
//   faces; light passes through undeviated and the reflectance is the sum over internal
//   reflections, R' = R + T² R / (1 − R²), T' = 1 − R' (pbrt-v4's ThinDielectricBxDF).
// Transmitted light is multiplied by transmission_tint (each time it crosses the surface).
// With energy_compensation, the rough lobes (reflection and refraction alike) are divided by
// E(|cos theta_o|, alpha, eta_o), the total albedo R + T of this interface seen from wo's side
// (eta_o the index beyond over the index on wo's side; Turquin 2019, §3.3): an interface of
// non-absorbing glass then reflects and transmits all the energy it receives (Transport::
// Importance; with radiance scaling, all the radiance of a uniform environment) at every
// roughness. Off, it is the single-scattering model of Mitsuba 3, pbrt-v4 and Blender.
class DielectricBSDF final : public BSDF {
 public:
  DielectricBSDF(const Frame& frame, float eta, float alpha, const Rgb& transmission_tint = Rgb(1.0f),
                 bool thin = false, Transport transport = Transport::Radiance, bool energy_compensation = false);
  uint8_t lobes() const override;
  Rgb eval(const Vec3& wo, const Vec3& wi, uint8_t which = kLobeAll) const override;
  std::optional<BSDFSample> sample(const Vec3& wo, float uc, float u1, float u2) const override;
  float pdf(const Vec3& wo, const Vec3& wi) const override;

 private:
  bool is_delta() const { return thin_ || eta_ == 1.0f || distribution_.effectively_smooth(); }
  std::optional<BSDFSample> sample_smooth(const Vec3& wo, float uc) const;
  std::optional<BSDFSample> sample_thin(const Vec3& wo, float uc) const;
  // The generalized half vector of a rough pair (upper hemisphere), and eta' (index on wi's
  // side over index on wo's side, 1 for reflection); false when the pair has no valid
  // microfacet (on the horizon, or a back-facing microfacet).
  bool half_vector(const Vec3& wo, const Vec3& wi, Vec3& wm, float& eta_p) const;
  // eval and pdf of the rough lobes for local-frame directions.
  Rgb eval_local(const Vec3& wo, const Vec3& wi, uint8_t which) const;
  float pdf_local(const Vec3& wo, const Vec3& wi) const;
  // The multiple-scattering scale of the rough lobes for wo (1 without compensation).
  float compensation(const Vec3& wo) const;

  Frame frame_;
  float eta_;
  TrowbridgeReitz distribution_;
  Rgb tint_;
  bool thin_;
  Transport transport_;
  bool compensate_;
};

// glTF 2.0's metallic-roughness material as the specification's Appendix B defines it:
//   material       = mix(dielectric_brdf, metal_brdf, metallic)
//   metal_brdf     = specular_brdf(alpha) * (base_color + (1 − base_color) (1 − |V·H|)^5)
//   dielectric_brdf = fresnel_mix(ior, base = mix(diffuse_brdf, specular_btdf, transmission),
//                                 layer = specular_brdf(alpha))
// with alpha = roughness², specular_brdf = D V (GGX D, V = G2 / (4 |N·L| |N·V|), Smith
// height-correlated), diffuse_brdf = base_color / pi, fresnel_mix(base, layer) = (1 − F) base +
// F layer with Schlick's F = F0 + (1 − F0)(1 − |V·H|)^5 and F0 = ((ior − 1) / (ior + 1))²
// (KHR_materials_ior). specular_btdf is KHR_materials_transmission's thin-walled transmission:
// the specular BRDF with L mirrored through the surface plane (L' = L − 2 (N·L) N), tinted by
// base_color, with F evaluated at that mirrored pair's half vector. frame.n lies on wo's side.
// With roughness below sqrt(1e-3) (alpha < 1e-3) the specular reflection and transmission
// are delta lobes (a mirror, and straight-through transmission).
//
// The material extensions (GltfLayers::Factors), in the order the extensions stack them:
// - KHR_materials_specular: the dielectric's F0 becomes min(F0(ior) specular_color, 1) and
//   fresnel_mix becomes (1 − s max(F)) base + s F layer, s the specular weight.
// - KHR_materials_iridescence: a thin film (shading/thin_film.h) whose Airy reflectance at
//   |V·H| replaces Schlick's F by mix(F, F_film, iridescence) in both the dielectric (the
//   film over a substrate of index ior) and the metal (over the index that gives F0 =
//   base_color, per wavelength of its spectrum).
// - KHR_materials_sheen: sheen_brdf + base · min(1 − max(C) E(N·V), 1 − max(C) E(N·L)), with
//   the Charlie lobe C D V (CharlieSheen) and E its directional albedo. Where E exceeds 1
//   (grazing angles, low roughness) the lobe is divided by max(1, E(N·V), E(N·L)) and E
//   read as min(E, 1), so that the layer never returns more light than it receives.
// - KHR_materials_clearcoat: fresnel_coat = mix(base, coat_brdf, c F_c), coat_brdf the GGX
//   D V of the coat's roughness and F_c Schlick's of index 1.5 at N_c·V (the extension's
//   definition; it conserves energy, since the coat reflects at most c F_c and the base gets
//   1 − c F_c). N_c is the coat's own normal: `coat_frame.n` where one is given (the
//   extension's clearcoatNormalTexture, or the normal before the base's normal map), else
//   the base's. The coat's lobe, its F_c and the 1 − c F_c it leaves the base are all
//   measured in that frame; the base, sheen included, stays in `frame`. eval() then sums
//   c F_c(N_c·V) D V |N_c·L| over the coat's hemisphere and (1 − c F_c) f_base |N·L| over
//   the base's, each lobe with the cosine of its own normal, as shading normals do. With a
//   frame of its own a smooth coat's mirror is a delta lobe apart from the base's.
// - KHR_materials_unlit: no lobes at all (the material's emission shows its base colour).
//
// Transmission into a volume (KHR_materials_volume, a GltfVolume given): specular_btdf is the
// refraction of a rough dielectric interface instead of the thin-walled mirrored lobe. Since
// fresnel_mix is linear in its base,
//   fresnel_mix(mix(diffuse, btdf, t), specular) = (1 − t) fresnel_mix(diffuse, specular)
//                                                 + t ((1 − F) btdf + F specular),
// and the last bracket is the light an interface of index ior reflects and refracts: the
// transmission share t of the dielectric is DielectricBSDF itself (Walter et al. 2007, exact
// Fresnel, the base colour tinting the refracted light; KHR_materials_specular and the
// iridescence film modulate only the opaque share's F), under the metallic mix and the
// layers as above. Seen from inside the volume (the viewer behind the front normal), the
// layers, which lie on the outer side, show no lobes and leave the base whole.
//
// Sampling picks diffuse, specular reflection, transmission, sheen or coat in proportion to
// estimates of their albedos at N·V, then draws the lobe's direction (cosine for diffuse and
// sheen; visible normals for the GGX lobes); a sample's weight is the whole eval over the
// whole pdf, whichever lobe drew it.
// The interface a glTF surface with KHR_materials_volume refracts through: the surface's front
// (outward) normal, the index ratio inside over outside (the media on both sides, as for
// DielectricBSDF), whether the viewer is inside, and the transport the refraction is scaled for.
struct GltfVolume {
  Frame front;
  float eta = 1.5f;
  bool viewed_from_inside = false;
  Transport transport = Transport::Radiance;
};

class GltfBSDF final : public BSDF {
 public:
  // base_color in [0, 1] per channel (linear), metallic, roughness (perceptual: alpha =
  // roughness²) and transmission clamped to [0, 1]; an ior below 1 or not finite reads as 1.5.
  // frame.n lies on the viewer's side; with a volume, `volume.front` says where the outside is.
  // `coat_frame`, where given, is the clearcoat's own (its n on the viewer's side too; a
  // viewer at or below it sees no coat).
  GltfBSDF(const Frame& frame, const Rgb& base_color, float metallic, float roughness, float ior = 1.5f,
           float transmission = 0.0f, const GltfLayers::Factors& layers = GltfLayers::Factors{},
           const std::optional<GltfVolume>& volume = std::nullopt,
           const std::optional<Frame>& coat_frame = std::nullopt);
  uint8_t lobes() const override;
  Rgb eval(const Vec3& wo, const Vec3& wi, uint8_t which = kLobeAll) const override;
  std::optional<BSDFSample> sample(const Vec3& wo, float uc, float u1, float u2) const override;
  float pdf(const Vec3& wo, const Vec3& wi) const override;

  // The Fresnel reflectance of the dielectric and of the metal base at |V·H| = cos_theta
  // (Schlick's, modulated by the specular and iridescence extensions).
  Rgb dielectric_fresnel(float cos_theta) const;
  Rgb metal_fresnel(float cos_theta) const;

  // With a thin film, the value at each wavelength: the film's Airy reflectance exactly at
  // that wavelength, and every colour (base, F0, sheen) as the smooth spectrum the RGB
  // upsampling gives it. Without a film, false (the integrator upsamples the RGB value).
  bool eval_spectral(const Vec3& wo, const Vec3& wi, const float* lambda, int n, float* out) const override;
  bool sample_weight_spectral(const Vec3& wo, const BSDFSample& s, const float* lambda, int n,
                              float* out) const override;

 private:
  struct LobeWeights {
    // probabilities, summing to 1 (or all 0)
    float diffuse = 0, specular = 0, transmission = 0, sheen = 0, coat = 0;
  };
  LobeWeights lobe_weights(const Vec3& wo_local) const;
  Rgb eval_local(const Vec3& wo, const Vec3& wi, uint8_t which) const;
  float pdf_local(const Vec3& wo, const Vec3& wi) const;
  bool smooth() const { return distribution_.effectively_smooth(); }
  bool coat_smooth() const { return coat_distribution_.effectively_smooth(); }
  // What the layers above the base leave of it: the sheen's albedo scaling for cos_o and
  // cos_i (the base's), times the coat's 1 − c F_c(coat_cos_o).
  float base_scale(float cos_o, float cos_i, float coat_cos_o) const;
  float coat_fresnel(float cos_o) const;
  // c F_c at N_c·V = coat_cos_o: what the coat reflects, 0 for a viewer not above it.
  float coat_reflectance(float coat_cos_o) const {
    return coat_ && coat_cos_o > 0 ? coat_weight_ * coat_fresnel(coat_cos_o) : 0.0f;
  }
  // A direction local to frame_ in the coat's frame, and back; the identity without a frame
  // of its own. coat_cos is N_c·w.
  Vec3 to_coat(const Vec3& w) const { return own_coat_frame_ ? coat_frame_.to_local(frame_.to_world(w)) : w; }
  Vec3 from_coat(const Vec3& w) const { return own_coat_frame_ ? frame_.to_local(coat_frame_.to_world(w)) : w; }
  float coat_cos(const Vec3& w) const { return own_coat_frame_ ? dot(frame_.to_world(w), coat_frame_.n) : w.z; }
  // The rough coat's lobe c F_c D V |N_c·L| and its sampling density (times `weight`), for
  // directions in the coat's frame.
  float coat_lobe(const Vec3& wo_coat, const Vec3& wi_coat) const;
  float coat_pdf(const Vec3& wo_coat, const Vec3& wi_coat, float weight) const;
  // The smooth coat's mirror direction (world), where the coat has a frame of its own.
  Vec3 coat_mirror(const Vec3& wo_local) const;
  // The mirror delta lobe (the smooth base's, and the smooth coat's where it shares the
  // base's frame, in one direction): its probability in sample() and its reflectance.
  float mirror_probability(const LobeWeights& w, const Vec3& wo_local) const;
  Rgb mirror_reflectance(const Vec3& wo_local) const;
  // One wavelength of the film's spectral evaluation.
  struct Lane {
    float lambda = 550, base = 0, f0 = 0.04f, sheen = 0, metal_ior = 1;
  };
  Lane lane(float lambda) const;
  float dielectric_fresnel_lane(float cos_theta, const Lane& l) const;
  float metal_fresnel_lane(float cos_theta, const Lane& l) const;
  float eval_lane(const Vec3& wo, const Vec3& wi, const Lane& l) const;

  Frame frame_;
  Rgb base_;
  float metallic_, transmission_, f0_;
  TrowbridgeReitz distribution_;
  // The extensions (defaults: none).
  bool unlit_ = false, layered_specular_ = false, film_ = false, sheen_ = false, coat_ = false;
  float specular_weight_ = 1.0f;
  Rgb specular_f0_{0.04f, 0.04f, 0.04f};  // min(F0(ior) specular_color, 1)
  float iridescence_ = 0, film_ior_ = 1.3f, film_thickness_ = 0;
  // Read only with a film (set then): left uninitialised, since every hit builds a GltfBSDF.
  float dielectric_substrate_[ThinFilmQuadrature::kSamples];  // ior at each wavelength
  float metal_substrate_[ThinFilmQuadrature::kSamples];       // ior_from_f0(base colour spectrum)
  Vec3 base_coefficients_{0, 0, 0}, f0_coefficients_{0, 0, 0}, sheen_coefficients_{0, 0, 0};  // film only
  Rgb sheen_color_{0, 0, 0};
  float sheen_max_ = 0;
  CharlieSheen sheen_lobe_{1.0f};
  float coat_weight_ = 0;
  TrowbridgeReitz coat_distribution_{0.0f};
  bool own_coat_frame_ = false;  // coat_frame_ is the coat's; else it shares frame_
  Frame coat_frame_{};
  // KHR_materials_volume: the refracting interface (untinted: the base colour is applied here),
  // used where volume_ is set; its reflection is a delta lobe when interface_delta_.
  bool volume_ = false, interface_delta_ = false;
  GltfVolume volume_params_;
  DielectricBSDF interface_{Frame::from_normal({0, 0, 1}), 1.0f, 0.0f};
  // The smooth interface's reflectance and (radiance-scaled as the transport says)
  // transmittance for wo: the weights of its delta lobes.
  float interface_reflectance(const Vec3& wo_local) const;
  float interface_transmittance(const Vec3& wo_local) const;
  // The interface's eval for local directions (untinted).
  Rgb interface_eval(const Vec3& wo_local, const Vec3& wi_local, uint8_t which) const {
    return interface_.eval(frame_.to_world(wo_local), frame_.to_world(wi_local), which);
  }
  // The share of the dielectric the thin-walled or opaque lobes carry: 1 − transmission with a
  // volume (the interface carries the rest), 1 without.
  float opaque_share() const { return volume_ ? 1.0f - transmission_ : 1.0f; }
  mutable float cached_cos_ = -1.0f;  // lobe_weights' last N·V (a BSDF serves one thread)
  mutable float cached_coat_cos_ = -1.0f;  // and N_c·V, where the coat has its own frame
  mutable LobeWeights cached_weights_;
};

}  // namespace durer
