#include "renderer/material.h"

#include <algorithm>

namespace durer {

namespace {

// Phong exponents at or above this are mirrors for every purpose (the lobe is narrower than
// a pixel at any distance a scene is seen from), so they are traced as one mirror ray.
constexpr float kMirrorExponent = 10000.0f;
// The smallest glossy exponent: a lobe of roughness 1, nearly uniform over the hemisphere.
constexpr float kRoughestExponent = 1e-3f;

}  // namespace

void pbr_to_phong(const MetallicRoughness& p, Material& m) {
  const float metallic = std::clamp(p.metallic, 0.0f, 1.0f);
  const float roughness = std::clamp(p.roughness, 0.0f, 1.0f);
  const float transmission = std::clamp(p.transmission, 0.0f, 1.0f);
  m.color = p.base_color;
  // The dielectric base splits into diffuse and transmitted parts; the metal is a mirror or
  // glossy lobe tinted by the base colour (glTF 2.0 spec, appendix B).
  m.kd = (1.0f - metallic) * (1.0f - transmission);
  m.ks = metallic;
  m.specular_color = metallic > 0 ? p.base_color : Rgb(1.0f);
  // Walter et al. 2007 (§5.2): a Beckmann/GGX width alpha matches a Phong exponent of
  // 2 / alpha^2 - 2; glTF's alpha is roughness^2.
  const float alpha = std::max(roughness * roughness, 1e-3f);
  m.shininess = std::min(2.0f / (alpha * alpha) - 2.0f, kMirrorExponent);
  // 0 means a mirror to the Phong code, so the roughest lobe (n = 2/α² − 2 = 0 at α = 1, a
  // cosine-free hemisphere) is kept just above it rather than turned into one.
  const float lobe = m.shininess < kMirrorExponent ? std::max(m.shininess, kRoughestExponent) : 0.0f;
  m.glossy_exponent = lobe;
  m.transmittance = transmission * (1.0f - metallic);
  if (m.transmittance > 0) {
    m.transmission_color = p.base_color;
    m.transmission_glossy_exponent = lobe;
  }
}

void unlit_phong(Material& m) {
  // KHR_materials_unlit: nothing of the Phong mapping scatters; the emission shows the colour.
  m.kd = m.ks = m.transmittance = 0.0f;
  m.glossy_exponent = m.transmission_glossy_exponent = 0.0f;
}

Material Material::at(const SurfaceAttributes& a) const {
  // Field by field, leaving out the name and the textures: this runs at every textured hit,
  // and copying strings and shared pointers there would cost more than the lookups.
  Material r;
  r.model = model;
  r.microfacet_alpha = microfacet_alpha;
  r.energy_compensation = energy_compensation;
  r.complex_ior = complex_ior;
  r.conductor_eta = conductor_eta;
  r.conductor_k = conductor_k;
  r.color = color;
  r.kd = kd;
  r.ks = ks;
  r.shininess = shininess;
  r.transmittance = transmittance;
  r.ior = ior;
  r.specular_color = specular_color;
  r.glossy_exponent = glossy_exponent;
  r.glossy_samples = glossy_samples;
  r.emission = emission;
  r.two_sided_emission = two_sided_emission;
  r.dispersion.kind = dispersion.kind;
  r.dispersion.abbe = dispersion.abbe;
  std::copy(dispersion.b, dispersion.b + 3, r.dispersion.b);
  std::copy(dispersion.c, dispersion.c + 3, r.dispersion.c);
  r.absorption = absorption;
  r.transmission_color = transmission_color;
  r.thin_walled = thin_walled;
  r.transmission_glossy_exponent = transmission_glossy_exponent;
  r.alpha_mode = alpha_mode;
  r.alpha = alpha;
  r.alpha_cutoff = alpha_cutoff;
  r.from_pbr = from_pbr;
  r.pbr = pbr;
  r.cull_back_faces = cull_back_faces;
  r.layers.factors = layers.factors;
  if (!textured()) return r;
  if (emission_texture) r.emission = emission * emission_texture->lookup(a).rgb;
  // glTF: COLOR_0 multiplies the base colour (and its alpha, in coverage()), and so an unlit
  // material's emission, which is its base colour.
  const Rgb vertex_color = uses_vertex_color && a.has_color ? a.color : Rgb(1.0f);
  if (layers.factors.unlit) r.emission = r.emission * vertex_color;
  if (from_pbr) {
    MetallicRoughness p = pbr;
    p.base_color = p.base_color * vertex_color;
    if (color_texture) p.base_color = p.base_color * color_texture->lookup(a).rgb;
    if (metallic_roughness_texture) {
      const Rgb mr = metallic_roughness_texture->lookup(a).rgb;
      p.roughness *= mr.y;
      p.metallic *= mr.z;
    }
    if (transmission_texture) p.transmission *= transmission_texture->lookup(a).rgb.x;
    pbr_to_phong(p, r);
    r.pbr = p;
    if (layers.textured()) r.layers.factors = layers.at(a);
    if (r.layers.factors.unlit) unlit_phong(r);
  } else {
    r.color = color * vertex_color;
    if (color_texture) r.color = r.color * color_texture->lookup(a).rgb;
  }
  return r;
}

GltfLayers::Factors GltfLayers::at(const SurfaceAttributes& a) const {
  // Each extension's factor times its texture's channel, as the extensions define them.
  Factors f = factors;
  if (clearcoat_texture) f.clearcoat *= clearcoat_texture->lookup(a).rgb.x;
  if (clearcoat_roughness_texture) f.clearcoat_roughness *= clearcoat_roughness_texture->lookup(a).rgb.y;
  if (sheen_color_texture) f.sheen_color = f.sheen_color * sheen_color_texture->lookup(a).rgb;
  if (sheen_roughness_texture) f.sheen_roughness *= sheen_roughness_texture->lookup(a).alpha;
  if (specular_texture) f.specular *= specular_texture->lookup(a).alpha;
  if (specular_color_texture) f.specular_color = f.specular_color * specular_color_texture->lookup(a).rgb;
  if (iridescence_texture) f.iridescence *= iridescence_texture->lookup(a).rgb.x;
  if (iridescence_thickness_texture) {
    const float g = iridescence_thickness_texture->lookup(a).rgb.y;
    f.iridescence_thickness = f.iridescence_thickness_min + (f.iridescence_thickness_max - f.iridescence_thickness_min) * g;
  }
  return f;
}

float Material::coverage(const SurfaceAttributes& at) const {
  if (alpha_mode == AlphaMode::Opaque) return 1.0f;
  float a = alpha * (color_texture ? color_texture->lookup(at).alpha : 1.0f);
  if (uses_vertex_color && at.has_color) a *= at.color_alpha;
  if (alpha_mode == AlphaMode::Mask) return a >= alpha_cutoff ? 1.0f : 0.0f;
  return std::clamp(a, 0.0f, 1.0f);
}

}  // namespace durer
