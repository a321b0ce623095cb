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

namespace durer {

namespace {
constexpr float kMinSheenRoughness = 0.07f;

// The albedo table of CharlieSheen: kRows roughness values spaced evenly over
// [kMinSheenRoughness, 1] by kCols values of cos_o over [0, 1].
constexpr int kSheenRows = 24, kSheenCols = 32;

struct SheenAlbedoTable {
  float e[kSheenRows][kSheenCols];
  SheenAlbedoTable() {
    // Columns at cos_o = (c / (kCols − 1))², dense at grazing where E rises steeply from 0 and
    // peaks. Midpoint quadrature over cos_i = u² (dense at grazing too: dw = 2u du dphi) and
    // phi in [0, pi] (the lobe is symmetric about the plane of wo and the normal), doubled.
    constexpr int kU = 160, kPhi = 96;
    for (int r = 0; r < kSheenRows; ++r) {
      const float roughness = kMinSheenRoughness + (1.0f - kMinSheenRoughness) * float(r) / float(kSheenRows - 1);
      const CharlieSheen sheen(roughness);
      for (int c = 0; c < kSheenCols; ++c) {
        const float u_o = float(c) / float(kSheenCols - 1);
        const float cos_o = std::max(1e-4f, u_o * u_o);
        const Vec3 wo(std::sqrt(1.0f - cos_o * cos_o), 0.0f, cos_o);
        double sum = 0;
        for (int i = 0; i < kU; ++i) {
          const float u = (float(i) + 0.5f) / float(kU);
          const float cos_i = u * u;
          const float sin_i = std::sqrt(std::max(0.0f, 1.0f - cos_i * cos_i));
          double row = 0;
          for (int j = 0; j < kPhi; ++j) {
            const float phi = (float(j) + 0.5f) / float(kPhi) * kPi;
            row += sheen.eval(wo, Vec3(sin_i * std::cos(phi), sin_i * std::sin(phi), cos_i));
          }
          sum += row * 2.0 * u;
        }
        e[r][c] = float(sum * 2.0 * (1.0 / kU) * (kPi / kPhi));
      }
    }
  }
};

const SheenAlbedoTable& sheen_albedo_table() {
  static const SheenAlbedoTable table;
  return table;
}

float mix(float at_one, float at_zero, float t) { return at_one + (at_zero - at_one) * t; }
}  // namespace

CharlieSheen::CharlieSheen(float roughness)
    : roughness_(std::isfinite(roughness) ? std::min(1.0f, std::max(kMinSheenRoughness, roughness)) : 1.0f) {
  const float alpha = roughness_ * roughness_;
  inv_alpha_ = 1.0f / alpha;
  // Estevez & Kulla 2017, table 1: the fit of L at alpha 0 (second argument) and 1 (first),
  // interpolated by (1 − alpha)².
  const float t = (1.0f - alpha) * (1.0f - alpha);
  a_ = mix(21.5473f, 25.3245f, t);
  b_ = mix(3.82987f, 3.32435f, t);
  c_ = mix(0.19823f, 0.16801f, t);
  d_ = mix(-1.97760f, -1.27393f, t);
  e_ = mix(-4.32054f, -4.85967f, t);
}

float CharlieSheen::D(float cos_m) const {
  if (!(cos_m > 0)) return 0.0f;
  const float sin2 = std::max(0.0f, 1.0f - cos_m * cos_m);
  if (sin2 <= 0) return 0.0f;
  // sin^(1/alpha) as exp(log(sin²) / (2 alpha)).
  return (2.0f + inv_alpha_) * std::exp(0.5f * inv_alpha_ * std::log(sin2)) / (2.0f * kPi);
}

float CharlieSheen::lambda(float cos_theta) const {
  const float x = std::min(1.0f, std::fabs(cos_theta));
  return x < 0.5f ? std::exp(L(x)) : std::exp(2.0f * L(0.5f) - L(1.0f - x));
}

float CharlieSheen::eval(const Vec3& wo, const Vec3& wi) const {
  if (!(wo.z > 0) || !(wi.z > 0)) return 0.0f;
  const Vec3 h = wo + wi;
  const float len = length(h);
  if (!(len > 0)) return 0.0f;
  // D V cos_i = D / ((1 + Lambda_o + Lambda_i) 4 cos_o).
  const float value = D(h.z / len) / ((1.0f + lambda(wo.z) + lambda(wi.z)) * 4.0f * wo.z);
  return std::isfinite(value) ? value : 0.0f;
}

float CharlieSheen::albedo(float cos_o) const {
  const SheenAlbedoTable& t = sheen_albedo_table();
  const float fr = (roughness_ - kMinSheenRoughness) / (1.0f - kMinSheenRoughness) * float(kSheenRows - 1);
  const float fc = std::sqrt(std::min(1.0f, std::max(0.0f, cos_o))) * float(kSheenCols - 1);
  const int r0 = std::min(kSheenRows - 2, int(fr)), c0 = std::min(kSheenCols - 2, int(fc));
  const float wr = fr - float(r0), wc = fc - float(c0);
  const float top = t.e[r0][c0] * (1 - wc) + t.e[r0][c0 + 1] * wc;
  const float bottom = t.e[r0 + 1][c0] * (1 - wc) + t.e[r0 + 1][c0 + 1] * wc;
  return top * (1 - wr) + bottom * wr;
}

}  // namespace durer
