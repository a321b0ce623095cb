// The Trowbridge–Reitz (GGX) microfacet distribution with Smith masking, in the local shading
// frame (z = the macro-surface normal): the normal distribution D (Trowbridge & Reitz 1975;
// Walter et al. 2007, eq. 33), its anisotropic form and Smith's Lambda (Heitz, "Understanding
// the Masking-Shadowing Function in Microfacet-Based BRDFs", JCGT 3(2) 2014, §5.3), the
// height-correlated masking-shadowing G2 (Heitz 2014, eq. 99), and the distribution of normals
// visible from a direction with its sampling (Heitz, "Sampling the GGX Distribution of Visible
// Normals", JCGT 7(4) 2018).
#pragma once

#include <cmath>

#include "renderer/vector.h"

namespace durer {

class TrowbridgeReitz {
 public:
  // Roughness along the local x and y axes (alpha = 0 is a mirror; glTF's alpha is roughness²).
  // Negative or non-finite values are read as 0.
  TrowbridgeReitz(float alpha_x, float alpha_y);
  explicit TrowbridgeReitz(float alpha) : TrowbridgeReitz(alpha, alpha) {}

  float alpha_x() const { return alpha_x_; }
  float alpha_y() const { return alpha_y_; }

  // Below alpha 1e-3 the lobe is narrower than float precision lets us sample and evaluate
  // consistently: the BSDFs treat such a surface as a delta (mirror or smooth refraction).
  bool effectively_smooth() const { return alpha_x_ < 1e-3f && alpha_y_ < 1e-3f; }

  // D(wm) per steradian of microfacet normals, for a unit wm; 0 below the surface. Normalised
  // so that the integral of D(wm) cos(theta_m) over the hemisphere is 1.
  float D(const Vec3& wm) const;
  // Smith's Lambda(w) = (sqrt(1 + alpha(phi)² tan²(theta)) − 1) / 2; infinite on the horizon.
  // Even in w: a direction below the surface is masked as its mirror image above it.
  float lambda(const Vec3& w) const;
  // The fraction of microfacets visible from w: 1 / (1 + Lambda(w)).
  float G1(const Vec3& w) const { return 1.0f / (1.0f + lambda(w)); }
  // Height-correlated masking-shadowing of wo and wi: 1 / (1 + Lambda(wo) + Lambda(wi)).
  float G2(const Vec3& wo, const Vec3& wi) const { return 1.0f / (1.0f + lambda(wo) + lambda(wi)); }

  // The distribution of normals visible from w (Heitz 2018, eq. 1):
  // D_w(wm) = G1(w) max(0, w·wm) D(wm) / cos(theta), per steradian of wm; it integrates to 1.
  // For w below the surface it is that of -w, the direction the microsurface is seen from.
  float D_visible(const Vec3& w, const Vec3& wm) const;
  // A microfacet normal drawn with density D_visible(w, ·) from (u1, u2) in [0,1)² (Heitz
  // 2018, listing 1: stretch to the unit-roughness configuration, sample the projected
  // hemisphere there, unstretch). Always in the upper hemisphere.
  Vec3 sample_visible(const Vec3& w, float u1, float u2) const;

 private:
  float alpha_x_, alpha_y_;
};

}  // namespace durer

namespace durer {

// The "Charlie" sheen of Estevez & Kulla, "Production Friendly Microfacet Sheen BRDF"
// (Sony Pictures Imageworks, 2017), as KHR_materials_sheen uses it: the normal distribution
//   D(wm) = (2 + 1/alpha) sin(theta_m)^(1/alpha) / (2 pi),  alpha = roughness²,
// and its height-correlated visibility V = 1 / ((1 + Lambda(wo) + Lambda(wi)) 4 cos_o cos_i),
// with the paper's fit of Lambda (§3: L(x) = a / (1 + b x^c) + d x + e, its parameters for
// alpha 0 and 1 mixed by (1 − alpha)², Lambda = exp(L(cos)) below cos 0.5 and
// exp(2 L(0.5) − L(1 − cos)) above). Roughness is clamped to [0.07, 1]: below, the lobe is
// narrower than float precision follows at grazing angles.
class CharlieSheen {
 public:
  explicit CharlieSheen(float roughness);
  float roughness() const { return roughness_; }
  // D per steradian of microfacet normals, for the cosine of the normal with the surface's.
  float D(float cos_m) const;
  // Lambda of a direction with this cosine with the surface normal (|cos| is used).
  float lambda(float cos_theta) const;
  // D V |cos_i| for local directions on the upper side (0 otherwise): the sheen lobe of a
  // sheen colour of 1, times the foreshortening.
  float eval(const Vec3& wo, const Vec3& wi) const;
  // The lobe's directional albedo E(cos_o) = ∫ D V cos_i dwi, from a table over roughness and
  // sqrt(cos_o) computed by quadrature of eval() on first use and interpolated bilinearly (the
  // albedo scaling of KHR_materials_sheen). With the fitted Lambda it exceeds 1 at grazing
  // angles for low roughness (about 1.7 at cos_o 0.03, roughness 0.07): GltfBSDF divides the
  // lobe by max(1, E(cos_o), E(cos_i)).
  float albedo(float cos_o) const;

 private:
  float L(float x) const { return a_ / (1.0f + b_ * std::pow(x, c_)) + d_ * x + e_; }
  float roughness_, inv_alpha_;
  float a_, b_, c_, d_, e_;
};

}  // namespace durer
