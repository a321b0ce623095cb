// The Trowbridge–Reitz (GGX) microfacet distribution with Smith masking, in the local shading
// frame (z = the macro-surface normal): the normal distribution D (Trowbridge & Reitz 1975;
// Walter et al. 2007, eq. 33), its anisotropic form and Smith's Lambda (Heitz, "Understanding
// the Masking-Shadowing Function in Microfacet-Based BRDFs", JCGT 3(2) 2014, §5.3), the
// height-correlated masking-shadowing G2 (Heitz 2014, eq. 99), and the distribution of normals
// visible from a direction with its sampling (Heitz, "Sampling the GGX Distribution of Visible
// Normals", JCGT 7(4) 2018).
#pragma once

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
