// Light sources: point lights (Whitted) and area lights (distribution ray tracing).
#pragma once

#include <memory>
#include <vector>

#include "renderer/sampling.h"
#include "renderer/vector.h"

namespace durer {

// A point light without distance fall-off, as NFF's `l` (its intensity is unspecified there;
// the NFF reader gives each of N lights 1/sqrt(N), the SPD documentation's suggestion).
// `falloff` makes it a physical point light of intensity `intensity` (W/sr), E = I cos / r^2.
struct PointLight {
  Vec3 position;
  Rgb intensity{1, 1, 1};
  bool falloff = false;
  // A spot light (glTF KHR_lights_punctual) emits within a cone about the unit
  // `spot_direction`: fully inside cos_inner, fading to nothing at cos_outer by the
  // extension's smooth profile. cos_outer < -1 (the default) emits all round.
  Vec3 spot_direction{0, 0, -1};
  float cos_inner = -2, cos_outer = -2;
  // A directional light: parallel light travelling along the unit `direction`, E = I cos
  // everywhere (`position` and `falloff` unused); its shadow rays are unbounded.
  bool directional = false;
  Vec3 direction{0, 0, -1};

  bool is_spot() const { return cos_outer >= -1.0f; }
  // The spot profile for light leaving towards unit `to_point` (1 for lights that are not spots).
  float spot_factor(const Vec3& to_point) const;
};

// Emissive triangles (glTF emissive materials) as one light: the triangles in world space,
// three vertices each, and the cumulative distribution of their areas for choosing one.
struct EmissiveTriangles {
  std::vector<Vec3> vertices;  // 3 per triangle
  std::vector<float> cdf;      // cdf[i]: the summed area of triangles 0..i
  float total_area = 0;

  void add(const Vec3& a, const Vec3& b, const Vec3& c);  // skips triangles without area
  size_t size() const { return vertices.size() / 3; }
};

// An emitter of uniform radiance over a shape. It is sampled by shadow rays. Quads, disks and
// spheres are not themselves visible to camera rays (as POV-Ray's area lights); emissive
// triangles are scene geometry, seen by every ray, and sampled here too. Quads, disks and
// triangles emit from their front (the side `normal`, or the triangle's winding, points to)
// unless two_sided; spheres emit outwards.
struct AreaLight {
  enum class Shape { Quad, Disk, Sphere, Triangles };
  Shape shape = Shape::Quad;
  Vec3 center;        // disk and sphere centre; quad: the corner
  Vec3 edge_u, edge_v;  // quad: the two edges from the corner (a parallelogram)
  Vec3 normal{0, 0, -1};  // disk: facing direction (unit); quad: cross(edge_u, edge_v) direction
  float radius = 1;   // disk and sphere
  Rgb radiance{1, 1, 1};
  bool two_sided = false;
  int samples = 16;   // shadow rays per shading point (N)
  std::shared_ptr<const EmissiveTriangles> triangles;  // Shape::Triangles

  float area() const;
};

// One point sampled on a light for a shading point, as the shadow ray needs it.
struct LightSample {
  Vec3 point;      // on the light
  Vec3 direction;  // unit, from the shading point to `point`
  float distance;
  // Radiance times the Jacobian over the pdf: the estimator of ∫ L cos(theta_l)/r^2 dA is
  // weight * cos(theta_surface) (theta_surface at the shading point, applied by the caller).
  Rgb weight;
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
  const AreaLight& light() const { return *light_; }

 private:
  const AreaLight* light_;
  Vec3 normal_;  // quad: unit normal of the parallelogram; disk: the light's normal
  Frame frame_;  // disk: a frame about the normal
  float area_ = 0;
};

}  // namespace durer
