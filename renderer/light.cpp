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

bool EmissiveTriangles::add(const Vec3& a, const Vec3& b, const Vec3& c, float mean_scale) {
  const float area = 0.5f * length(cross(b - a, c - a));
  if (!(area > 0) || !std::isfinite(area)) return false;
  const float power = area * mean_scale;
  if (!(power > 0) || !std::isfinite(power)) return false;
  vertices.insert(vertices.end(), {a, b, c});
  areas.push_back(area);
  total_area += area;
  // Stored unnormalised while building; sampling divides by the total.
  total_power += power;
  cdf.push_back(total_power);
  return true;
}

Rgb EmissiveTriangles::scale_at(size_t i, float b1, float b2) const {
  if (!varies()) return Rgb(1.0f);
  const SurfaceAttributes a = SurfaceAttributes::blend(&corners[3 * i], b1, b2);
  Rgb scale = texture ? texture->lookup(a).rgb : Rgb(1.0f);
  if (vertex_colored && a.has_color) scale = scale * a.color;
  return scale;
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
