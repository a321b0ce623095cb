// Surface materials, with the meaning of NFF's `f` record (Haines, SPD 3.9):
// colour, Kd (diffuse), Ks (specular highlight and mirror weight), Shine (Phong exponent),
// T (transmitted fraction) and ior.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "renderer/vector.h"
#include "renderer/dispersion.h"
#include "renderer/texture.h"

namespace durer {

// glTF's metallic-roughness parameters, kept on a material that came from them so that
// textures can re-derive the Phong parameters at each hit (pbr_to_phong).
struct MetallicRoughness {
  Rgb base_color{1, 1, 1};
  float metallic = 0.0f;
  float roughness = 1.0f;
  float transmission = 0.0f;  // KHR_materials_transmission's factor
};

// glTF's material extensions that layer over or modify the metallic-roughness base, as
// factors already multiplied by their textures at a hit (Factors) and the textures themselves
// (null where absent), read from KHR_materials_clearcoat, _sheen, _specular, _iridescence and
// _unlit. Defaults leave the base material unchanged.
struct GltfLayers {
  struct Factors {
    // KHR_materials_clearcoat: a GGX layer of index 1.5 over everything below it, on its own
    // normal (Hit::coat_normal: its normal map, else the normal before the base's map).
    float clearcoat = 0.0f, clearcoat_roughness = 0.0f;  // weight; perceptual roughness
    // KHR_materials_sheen: Charlie sheen (Estevez & Kulla 2017) with albedo scaling of the base.
    Rgb sheen_color{0, 0, 0};
    float sheen_roughness = 0.0f;  // perceptual: the distribution's alpha is its square
    // KHR_materials_specular: the strength and the F0 colour of the dielectric's reflection.
    float specular = 1.0f;
    Rgb specular_color{1, 1, 1};
    // KHR_materials_iridescence: a thin film of this index and thickness (nm) over the base.
    float iridescence = 0.0f, iridescence_ior = 1.3f;
    float iridescence_thickness_min = 100.0f, iridescence_thickness_max = 400.0f;
    float iridescence_thickness = 400.0f;  // the thickness at the hit (the maximum untextured)
    // KHR_materials_unlit: the surface shows its base colour and scatters nothing.
    bool unlit = false;

    bool has_clearcoat() const { return clearcoat > 0.0f; }
    bool has_sheen() const { return sheen_color != Rgb(0.0f); }
    bool has_specular() const { return specular != 1.0f || specular_color != Rgb(1.0f); }
    bool has_iridescence() const { return iridescence > 0.0f && iridescence_thickness > 0.0f; }
  };
  Factors factors;
  std::shared_ptr<const Texture> clearcoat_texture;            // R
  std::shared_ptr<const Texture> clearcoat_roughness_texture;  // G
  // The coat's tangent-space normal map (clearcoatNormalTexture), as Material::normal_texture
  // on the base's tangent frame, its X and Y scaled by clearcoat_normal_scale. Read where the
  // hit is built (Scene::surface_at), not by at(): it is not a factor.
  std::shared_ptr<const Texture> clearcoat_normal_texture;
  float clearcoat_normal_scale = 1.0f;
  std::shared_ptr<const Texture> sheen_color_texture;          // RGB (sRGB)
  std::shared_ptr<const Texture> sheen_roughness_texture;      // A
  std::shared_ptr<const Texture> specular_texture;             // A
  std::shared_ptr<const Texture> specular_color_texture;       // RGB (sRGB)
  std::shared_ptr<const Texture> iridescence_texture;          // R
  std::shared_ptr<const Texture> iridescence_thickness_texture;  // G: mix(min, max, G)

  bool textured() const {
    return clearcoat_texture || clearcoat_roughness_texture || sheen_color_texture || sheen_roughness_texture ||
           specular_texture || specular_color_texture || iridescence_texture || iridescence_thickness_texture;
  }
  // The factors with the textures looked up at (s, t) multiplied in.
  Factors at(const SurfaceAttributes& a) const;
};

// Which scattering model a material's parameters describe, and so which BSDF shades it.
//  - NffPhong: NFF's `f` record with the SPD's meaning (Haines 1987; Whitted 1980): the diffuse
//    term is Kd C cos θ with no 1/π, the highlight Ks cos^n. Not a physical model: NFF files
//    keep the pictures the SPD defines.
//  - Phong: the same parameters in physical units, as JSON and mesh-file materials use them:
//    Lambert Kd C / π and the energy-normalised Phong highlight Ks (n + 2) / 2π cos^n
//    (Lafortune and Willems 1994), so that radiance is radiance.
//  - Diffuse, Conductor, Dielectric, Gltf: the physically based BSDFs of shading/bsdfs.h:
//    Lambert, GGX conductor and dielectric (smooth below a tiny α), glTF 2.0 metallic-roughness.
enum class MaterialModel : uint8_t { NffPhong, Phong, Diffuse, Conductor, Dielectric, Gltf };

// How a surface's coverage (its alpha) is used (glTF alphaMode).
enum class AlphaMode { Opaque, Mask, Blend };

struct Material {
  std::string name;
  MaterialModel model = MaterialModel::NffPhong;
  Rgb color{1, 1, 1};       // diffuse reflectance colour
  float kd = 1.0f;          // diffuse weight
  float ks = 0.0f;          // Phong highlight and mirror-reflection weight
  float shininess = 0.0f;   // Phong exponent
  float transmittance = 0.0f;  // T: weight of the dielectric (Fresnel-split reflection + refraction)
  float ior = 1.0f;         // index of refraction inside the surface
  Rgb specular_color{1, 1, 1};  // tint of highlight and mirror reflection (metals)
  // Glossy reflection: > 0 turns the mirror term into a Phong cos^n lobe of this exponent
  // around the mirror direction, sampled by `glossy_samples` rays at the first hit (one ray
  // at deeper hits, as Cook et al. 1984 distribute them). 0: a perfect mirror.
  float glossy_exponent = 0.0f;
  int glossy_samples = 8;
  Rgb emission{0, 0, 0};  // radiance the surface emits itself (front side, or both if two_sided)
  bool two_sided_emission = false;

  // Dielectrics only: how the index varies with wavelength (`ior` is the index at the d
  // line, 587.56 nm, which RGB rendering uses), and the absorption coefficient σ per unit
  // length inside (Beer–Lambert, e^(−σ s) over the distance s travelled inside).
  Dispersion dispersion;
  Rgb absorption{0, 0, 0};
  // Dielectrics: tint of the light refracted through the surface at each crossing (glTF
  // tints transmission by the base colour), and thin walls (glTF transmission without
  // KHR_materials_volume): the refracted ray goes on undeviated and no medium is entered.
  Rgb transmission_color{1, 1, 1};
  bool thin_walled = false;
  // Rough transmission: > 0 spreads the refracted ray over a cos^n lobe around the
  // refracted direction, sampled like glossy reflection. 0: smooth glass.
  float transmission_glossy_exponent = 0.0f;

  // Coverage: Mask cuts holes where alpha < alpha_cutoff; Blend lets 1 − alpha of the rays
  // through (stochastically, so the estimate stays unbiased). Rays pass holes unbent.
  AlphaMode alpha_mode = AlphaMode::Opaque;
  float alpha = 1.0f;
  float alpha_cutoff = 0.5f;

  // Textures, looked up at the hit's texture coordinates (null where absent). With
  // `pbr`, they modulate its base colour (RGB and alpha), roughness (G) and metallic (B) and
  // transmission (R), and the Phong parameters are re-derived per hit.
  // The microfacet models (Conductor, Dielectric): the GGX (Trowbridge–Reitz) width α, as
  // Mitsuba 3's `alpha` (0: smooth). Conductors: the complex index eta + i k per channel
  // when `complex_ior`, else Schlick's approximation with F0 = specular_color.
  float microfacet_alpha = 0.0f;
  // Conductor, Dielectric: Turquin 2019's multiple-scattering energy compensation of the rough
  // lobes (shading/bsdfs.h). Off by default, as in Mitsuba 3, pbrt-v4 and Blender's GGX.
  bool energy_compensation = false;
  bool complex_ior = false;
  Rgb conductor_eta{0, 0, 0}, conductor_k{0, 0, 0};

  std::shared_ptr<const Texture> color_texture;
  std::shared_ptr<const Texture> metallic_roughness_texture;
  std::shared_ptr<const Texture> transmission_texture;
  std::shared_ptr<const Texture> emission_texture;  // multiplies `emission`
  // A tangent-space normal map (glTF normalTexture, linear RGB in [0, 1] encoding [−1, 1]):
  // its X and Y are scaled by `normal_scale`; the mesh supplies the tangents.
  std::shared_ptr<const Texture> normal_texture;
  float normal_scale = 1.0f;
  // glTF doubleSided: false culls the back faces (as the triangle's winding defines the
  // front) for every ray, camera, indirect and shadow alike. The intersector backends
  // reject those hits themselves, so culling alone opens no holes.
  bool cull_back_faces = false;
  // Whether vertex colours (glTF COLOR_0) multiply the base colour and alpha.
  bool uses_vertex_color = false;
  bool from_pbr = false;
  MetallicRoughness pbr;
  GltfLayers layers;  // glTF material extensions over the metallic-roughness base

  bool is_dielectric() const { return transmittance > 0.0f; }
  // Whether a ray that crosses this surface enters or leaves a medium (MediumStack): a
  // dielectric with an inside, not a thin wall with the same medium on both sides.
  bool bounds_a_medium() const { return is_dielectric() && !thin_walled; }
  // Whether the diffuse term carries Lambert's 1/π: every model but NFF's.
  bool physical() const { return model != MaterialModel::NffPhong; }
  bool is_dispersive() const { return is_dielectric() && dispersion.dispersive(); }
  // Whether the material's scattering depends on wavelength in a way RGB can only
  // approximate: dispersion, or a thin film (the RGB path integrates the film against the CIE
  // matching functions, the spectral one evaluates it exactly per wavelength).
  bool wavelength_dependent() const { return is_dispersive() || layers.factors.has_iridescence(); }
  bool absorbs() const { return absorption != Rgb(0.0f); }
  bool textured() const {
    return color_texture || metallic_roughness_texture || transmission_texture || emission_texture ||
           uses_vertex_color || layers.textured();
  }
  // Whether some rays go on through the surface where they hit it: holes cut by alpha.
  bool has_holes() const { return alpha_mode != AlphaMode::Opaque; }

  // The material at a surface point: textures and vertex colour applied, without name or
  // textures.
  Material at(const SurfaceAttributes& a) const;
  Material at(float s, float t) const { return at(SurfaceAttributes::at(s, t)); }
  // The fraction of rays this surface stops at a point (alpha only; culled backs are never
  // hit): 1 when opaque.
  float coverage(const SurfaceAttributes& a) const;
  float coverage(float s, float t) const { return coverage(SurfaceAttributes::at(s, t)); }
};

// The documented mapping of glTF's metallic-roughness model onto durer's Phong/Whitted one
// (docs/scene-formats.md, "glTF materials"); it sets colour, kd, ks, specular colour, shininess, the glossy
// exponents and the transmission weight and tint of `m` from `p`.
void pbr_to_phong(const MetallicRoughness& p, Material& m);
// What KHR_materials_unlit makes of the Phong parameters: no diffuse, highlight, mirror or
// transmission (the material's emission carries its base colour).
void unlit_phong(Material& m);

}  // namespace durer
