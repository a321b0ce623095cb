#include "renderer/studio_environment.h"

#include <algorithm>
#include <cmath>

namespace durer {

Affine3 environment_rotation_for_up(const Vec3& up_in) {
  const Vec3 y(0, 1, 0), up = normalize(up_in);
  const float c = std::clamp(dot(y, up), -1.0f, 1.0f);
  Vec3 axis = cross(y, up);
  const float s = length(axis);
  if (!(s > 1e-6f)) {
    if (c > 0) return Affine3::identity();
    axis = Vec3(1, 0, 0);  // a half turn: any axis perpendicular to Y
  } else {
    axis = axis / s;
  }
  const float half = 0.5f * std::atan2(s, c);
  const float sh = std::sin(half);
  return Affine3::rotation(axis.x * sh, axis.y * sh, axis.z * sh, std::cos(half));
}

Environment studio_environment(const Vec3& up, float intensity, int width) {
  Environment e;
  e.width = std::max(2, width - width % 2);
  e.height = e.width / 2;
  e.intensity = intensity;
  e.to_world = environment_rotation_for_up(up);
  e.rgb.resize(size_t(e.width) * size_t(e.height) * 3);
  const Vec3 box = environment_uv_to_direction(0.375f, 0.25f);  // 45 degrees up
  for (int y = 0; y < e.height; ++y)
    for (int x = 0; x < e.width; ++x) {
      // Texel (x, y) sits at u = (x + 1/2) / width, v = y / (height - 1), as the lookup's
      // bilinear grid places texels (renderer/environment.cpp, Mitsuba 3's envmap).
      const Vec3 d = environment_uv_to_direction((float(x) + 0.5f) / float(e.width), float(y) / float(e.height - 1));
      // Elevation's sine: 1 at the zenith, 0 at the horizon, -1 at the nadir.
      const float h = d.y;
      float value = h >= 0 ? 0.6f + 0.4f * std::sqrt(h) : 0.6f - 0.45f * std::sqrt(-h);
      // The soft box: a bump falling linearly in cos to 0 at 25.8 degrees (cos 0.9).
      const float cos_box = dot(d, box);
      if (cos_box > 0.9f) value += 4.0f * (cos_box - 0.9f) / 0.1f;
      float* p = &e.rgb[(size_t(y) * size_t(e.width) + size_t(x)) * 3];
      p[0] = value, p[1] = value, p[2] = value * 1.02f;  // a touch cool, as daylight-balanced lamps
    }
  return e;
}

}  // namespace durer
