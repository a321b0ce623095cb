// The Phong local illumination model (Phong 1975), as Whitted (1980) uses it for the light
// arriving directly from point sources.
#pragma once

#include <cmath>

#include "renderer/material.h"
#include "shading/optics.h"

namespace durer {

// Reflected radiance for irradiance-like light strength `light` arriving from unit direction
// `to_light`, seen from unit direction `to_viewer`, with unit normal `n` on the viewer's side.
inline Rgb phong_reflection(const Material& m, const Vec3& n, const Vec3& to_light, const Vec3& to_viewer,
                            const Rgb& light) {
  const float cos_l = dot(n, to_light);
  if (cos_l <= 0) return Rgb(0.0f);
  Rgb result = m.color * (m.kd * cos_l);
  if (m.ks > 0 && m.shininess > 0) {
    const float cos_r = dot(reflect(-to_light, n), to_viewer);
    if (cos_r > 0) result += m.specular_color * (m.ks * std::pow(cos_r, m.shininess));
  }
  return result * light;
}

}  // namespace durer
