#include "shading/microfacet.h"

#include <cmath>
#include <limits>

#include "renderer/sampling.h"

namespace durer {

namespace {
// A floor under alpha so that D and Lambda stay finite for one zero axis of an anisotropic
// surface; below effectively_smooth()'s 1e-3, so no rough lobe is ever evaluated with it.
constexpr float kMinAlpha = 1e-4f;

float sanitized_alpha(float a) { return std::isfinite(a) && a > kMinAlpha ? a : kMinAlpha; }
}  // namespace

TrowbridgeReitz::TrowbridgeReitz(float alpha_x, float alpha_y)
    : alpha_x_(sanitized_alpha(alpha_x)), alpha_y_(sanitized_alpha(alpha_y)) {}

float TrowbridgeReitz::D(const Vec3& wm) const {
  if (wm.z <= 0) return 0.0f;
  // 1 / (pi ax ay cos^4 (1 + tan² (cos²phi/ax² + sin²phi/ay²))²), written with the
  // components of wm so that it needs no angles: cos^2 (1 + tan² ...) = (x/ax)² + (y/ay)² + z².
  const float x = wm.x / alpha_x_, y = wm.y / alpha_y_;
  const float s = x * x + y * y + wm.z * wm.z;
  return 1.0f / (kPi * alpha_x_ * alpha_y_ * s * s);
}

float TrowbridgeReitz::lambda(const Vec3& w) const {
  const float z2 = w.z * w.z;
  const float a2_xy = alpha_x_ * alpha_x_ * w.x * w.x + alpha_y_ * alpha_y_ * w.y * w.y;
  if (z2 == 0) return a2_xy > 0 ? std::numeric_limits<float>::infinity() : 0.0f;
  const float a2_tan2 = a2_xy / z2;  // alpha(phi)² tan²(theta)
  if (!std::isfinite(a2_tan2)) return std::numeric_limits<float>::infinity();
  return 0.5f * (std::sqrt(1.0f + a2_tan2) - 1.0f);
}

float TrowbridgeReitz::D_visible(const Vec3& w, const Vec3& wm) const {
  const Vec3 v = w.z < 0 ? -w : w;
  if (v.z <= 0) return 0.0f;
  const float c = dot(v, wm);
  if (c <= 0) return 0.0f;
  return G1(v) * c * D(wm) / v.z;
}

Vec3 TrowbridgeReitz::sample_visible(const Vec3& w, float u1, float u2) const {
  const Vec3 v = w.z < 0 ? -w : w;
  // Stretch the view direction to the configuration of roughness 1 (Heitz 2018, §2).
  Vec3 vh(alpha_x_ * v.x, alpha_y_ * v.y, v.z);
  const float vh_len = length(vh);
  if (!(vh_len > 0)) return {0, 0, 1};
  vh = vh / vh_len;
  // An orthonormal basis around vh; the first axis horizontal, any one when vh is the normal.
  const float lensq = vh.x * vh.x + vh.y * vh.y;
  const Vec3 t1 = lensq > 0 ? Vec3(-vh.y, vh.x, 0) / std::sqrt(lensq) : Vec3(1, 0, 0);
  const Vec3 t2 = cross(vh, t1);
  // A uniform point on the disk, its second coordinate squeezed onto the part of the disk
  // that the projected visible hemisphere covers (the half disk warped by (1 + vh.z) / 2).
  const float r = std::sqrt(u1), phi = 2.0f * kPi * u2;
  const float p1 = r * std::cos(phi);
  float p2 = r * std::sin(phi);
  const float s = 0.5f * (1.0f + vh.z);
  p2 = (1.0f - s) * std::sqrt(std::max(0.0f, 1.0f - p1 * p1)) + s * p2;
  // Lift onto the hemisphere around vh and unstretch back to the surface's roughness.
  const Vec3 nh = t1 * p1 + t2 * p2 + vh * std::sqrt(std::max(0.0f, 1.0f - p1 * p1 - p2 * p2));
  const Vec3 ne(alpha_x_ * nh.x, alpha_y_ * nh.y, std::max(0.0f, nh.z));
  const float ne_len = length(ne);
  if (!(ne_len > 0)) return {0, 0, 1};
  return ne / ne_len;
}

}  // namespace durer
