#include "renderer/environment.h"

#include <algorithm>
#include <cmath>

namespace durer {

void environment_direction_to_uv(const Vec3& local, float& u, float& v) {
  constexpr float kInvTwoPi = 0.15915494309189535f, kInvPi = 0.3183098861837907f;
  float phi = std::atan2(local.x, -local.z);
  if (phi < 0) phi += 2 * float(M_PI);
  u = phi * kInvTwoPi;
  v = std::acos(std::clamp(local.y, -1.0f, 1.0f)) * kInvPi;
  if (!(u < 1)) u = 0;  // phi rounded up to 2 pi is phi = 0
}

Vec3 environment_uv_to_direction(float u, float v) {
  const float phi = 2 * float(M_PI) * u, theta = float(M_PI) * v;
  const float sin_theta = std::sin(theta);
  return {sin_theta * std::sin(phi), std::cos(theta), -sin_theta * std::cos(phi)};
}

void Environment::texel_at(float u, float v, int& x, int& y) const {
  x = std::clamp(int(u * float(width)), 0, width - 1);
  y = std::clamp(int(v * float(height)), 0, height - 1);
}

Rgb Environment::radiance(const Vec3& w) const {
  if (!has_image()) return constant * intensity;
  float u, v;
  environment_direction_to_uv(environment_local(*this, w), u, v);
  int x, y;
  texel_at(u, v, x, y);
  return texel(x, y) * intensity;
}

}  // namespace durer
