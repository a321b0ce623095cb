// Sampling the scene's area lights from a shading point: the shadow-ray side of the lights of
// renderer/light.h.
#pragma once

#include "renderer/light.h"
#include "renderer/sampling.h"
#include "renderer/vector.h"

namespace durer {

// One point sampled on a light for a shading point, as the shadow ray needs it.
struct LightSample {
  Vec3 point;      // on the light
  Vec3 direction;  // unit, from the shading point to `point`
  float distance;
  // Radiance times the Jacobian over the pdf: the estimator of ∫ L cos(theta_l)/r^2 dA is
  // weight * cos(theta_surface) (theta_surface at the shading point, applied by the caller).
  Rgb weight;
  Rgb radiance;  // the emitted radiance at `point` towards the shading point
  float pdf = 0;  // of `direction`, per steradian
  // Emissive triangles whose emission varies (texture, vertex colour): where the sampler was
  // asked to defer it, the scale at the sampled point is not yet in weight and radiance, and
  // these say where to look it up (AreaLightSampler::apply_deferred_scale).
  const EmissiveTriangles* deferred = nullptr;
  uint32_t deferred_triangle = 0;
  float deferred_b1 = 0, deferred_b2 = 0;
};

// Samples `light` as seen from `shading_point` with (u1, u2) in [0,1)^2. Returns false when
// the sample cannot contribute (the shading point behind a one-sided emitter, inside a
// sphere light). Quads, disks and triangles are sampled uniformly by area (a triangle chosen
// in proportion to its area, then a uniform point on it: Turk 1990, pbrt-v4 §6.5.4);
// spheres uniformly within the cone of directions they subtend (pbrt-v4 §12.2.2).
bool sample_area_light(const AreaLight& light, const Vec3& shading_point, float u1, float u2, LightSample& sample);

// Irradiance at p per unit of radiance from a planar polygon of `count` vertices (at most 4),
// clipped to the half-spaces above p for the normals n and also_above (the shading and the
// geometric normal): Lambert's formula, E = (1/2) sum_i Theta_i (n . Gamma_i), Theta_i the angle
// edge i subtends at p and Gamma_i the unit normal of the plane through p and that edge
// (Lambert 1760; Arvo, "Applications of Irradiance Tensors", SIGGRAPH 1995). The integral of
// cos(theta_surface) cos(theta_light) / r^2 over the polygon, as area sampling estimates it.
float polygon_irradiance(const Vec3* vertices, int count, const Vec3& p, const Vec3& n, const Vec3& also_above);

// The same sampling with what does not depend on the shading point (the emitter's unit
// normal, frame and area) computed once: integrators build one per light per render, since
// an area light of N samples is sampled N times at every shading point.
class AreaLightSampler {
 public:
  explicit AreaLightSampler(const AreaLight& light);
  bool sample(const Vec3& shading_point, float u1, float u2, LightSample& sample) const;
  // The same sample, with a varying emission's texture lookup left for later: a caller that
  // tests visibility first (Whitted's shadow rays) then looks up only the samples that count.
  // The random numbers used, the point and the pdf are those of sample().
  bool sample_deferring_scale(const Vec3& shading_point, float u1, float u2, LightSample& sample) const;
  // Multiplies in the scale a deferred sample left out; does nothing for any other sample.
  static void apply_deferred_scale(LightSample& sample);
  const AreaLight& light() const { return *light_; }

 private:
  const AreaLight* light_;
  Vec3 normal_;  // quad: unit normal of the parallelogram; disk: the light's normal
  Frame frame_;  // disk: a frame about the normal
  float area_ = 0;
};

}  // namespace durer
