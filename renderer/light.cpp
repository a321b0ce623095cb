#include "renderer/light.h"

#include <algorithm>
#include <cmath>

#include "renderer/sampling.h"

namespace durer {

float PointLight::spot_factor(const Vec3& to_point) const {
  if (!is_spot()) return 1.0f;
  // KHR_lights_punctual's angular attenuation: a linear ramp in cos between the cones,
  // squared, with the ramp's width kept above 0.001.
  const float scale = 1.0f / std::max(0.001f, cos_inner - cos_outer);
  const float ramp = std::clamp((dot(spot_direction, to_point) - cos_outer) * scale, 0.0f, 1.0f);
  return ramp * ramp;
}

void EmissiveTriangles::add(const Vec3& a, const Vec3& b, const Vec3& c) {
  const float area = 0.5f * length(cross(b - a, c - a));
  if (!(area > 0) || !std::isfinite(area)) return;
  vertices.insert(vertices.end(), {a, b, c});
  // Stored unnormalised while building; sample_area_light divides by the total.
  total_area += area;
  cdf.push_back(total_area);
}

float AreaLight::area() const {
  switch (shape) {
    case Shape::Quad: return length(cross(edge_u, edge_v));
    case Shape::Disk: return kPi * radius * radius;
    case Shape::Sphere: return 4.0f * kPi * radius * radius;
    case Shape::Triangles: return triangles ? triangles->total_area : 0.0f;
  }
  return 0;
}

}  // namespace durer
