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

Environment::Cell Environment::cell_at(float u, float v) const {
  Cell c;
  // Columns: texel x at u = (x + 1/2) / width, so u * width - 1/2 counts texels from column 0;
  // below 0 it lies between the last column and the first.
  float s = u * float(width) - 0.5f;
  if (s >= -0.5f && s < float(width)) {
    // u in [0, 1], as directions give it: one wrap at most, and s >= 0 after it, so that the
    // integer part is a truncation (std::floor is a libm call on baseline x86-64, and this
    // runs for every ray that misses the scene).
    if (s < 0) s += float(width);
    if (!(s < float(width))) s = 0.0f;  // just below 0, rounded up to width: column 0
  } else {
    s -= float(width) * std::floor(s / float(width));
    if (!(s < float(width))) s = 0.0f;
  }
  const float xs = float(int(s));
  c.x0 = std::clamp(int(xs), 0, width - 1);
  c.x1 = c.x0 + 1 == width ? 0 : c.x0 + 1;
  c.fx = std::clamp(s - xs, 0.0f, 1.0f);
  if (height == 1) {
    c.y0 = c.y1 = 0;
    c.fy = 0;
    return c;
  }
  // Rows: texel y at v = y / (height - 1).
  const float t = std::clamp(v, 0.0f, 1.0f) * float(height - 1);
  c.y0 = std::min(int(t), height - 2);
  c.y1 = c.y0 + 1;
  c.fy = std::clamp(t - float(c.y0), 0.0f, 1.0f);
  return c;
}

Rgb Environment::lookup(float u, float v) const {
  const Cell c = cell_at(u, v);
  const Rgb top = texel(c.x0, c.y0) * (1 - c.fx) + texel(c.x1, c.y0) * c.fx;
  const Rgb bottom = texel(c.x0, c.y1) * (1 - c.fx) + texel(c.x1, c.y1) * c.fx;
  return top * (1 - c.fy) + bottom * c.fy;
}

Rgb Environment::radiance(const Vec3& w) const {
  if (!has_image()) return constant * intensity;
  float u, v;
  environment_direction_to_uv(environment_local(*this, w), u, v);
  return lookup(u, v) * intensity;
}

}  // namespace durer
