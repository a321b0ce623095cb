#include <algorithm>
#include <cmath>

#include "shading/light_sampling.h"

namespace durer {

namespace {
// Area sampling: the estimator of ∫ L cos(theta_l) / r^2 dA is L cos(theta_l) A / r^2.
bool finish_area_sample(const AreaLight& light, const Vec3& p, const Vec3& on_light, const Vec3& light_normal,
                        float area, LightSample& s) {
  const Vec3 d = on_light - p;
  const float r2 = length_squared(d);
  if (!(r2 > 0)) return false;
  s.distance = std::sqrt(r2);
  s.direction = d / s.distance;
  float cos_l = -dot(s.direction, light_normal);
  if (light.two_sided) cos_l = std::fabs(cos_l);
  if (cos_l <= 0) return false;
  s.point = on_light;
  s.radiance = light.radiance;
  s.weight = light.radiance * (cos_l * area / r2);
  s.pdf = r2 / (cos_l * area);
  return true;
}
}  // namespace

namespace {
// Sutherland–Hodgman: the part of the polygon on the side of the plane through p that `normal`
// points to. A convex polygon of k vertices keeps at most k + 1.
int clip_above(const Vec3* in, int count, const Vec3& p, const Vec3& normal, Vec3* out) {
  int kept = 0;
  for (int i = 0; i < count; ++i) {
    const Vec3& a = in[i];
    const Vec3& b = in[(i + 1) % count];
    const float da = dot(a - p, normal), db = dot(b - p, normal);
    if (da >= 0) out[kept++] = a;
    if ((da >= 0) != (db >= 0)) out[kept++] = a + (b - a) * (da / (da - db));
  }
  return kept;
}
}  // namespace

float polygon_irradiance(const Vec3* vertices, int count, const Vec3& p, const Vec3& n, const Vec3& also_above) {
  Vec3 once[5], twice[6];
  bool all_above = true;
  for (int i = 0; i < count; ++i)
    all_above = all_above && dot(vertices[i] - p, n) >= 0 && dot(vertices[i] - p, also_above) >= 0;
  const Vec3* polygon = vertices;
  int k = count;
  if (!all_above) {  // the common case needs no clipping
    const int k1 = clip_above(vertices, count, p, n, once);
    k = clip_above(once, k1, p, also_above, twice);
    polygon = twice;
  }
  if (k < 3) return 0.0f;
  float sum = 0;
  for (int i = 0; i < k; ++i) {
    const Vec3 a = polygon[i] - p, b = polygon[(i + 1) % k] - p;
    const Vec3 c = cross(a, b);
    const float sin_len = length(c);
    if (!(sin_len > 0)) continue;
    // Theta from atan2 rather than acos: exact for the small angles of a small, far cell.
    const float theta = std::atan2(sin_len, dot(a, b));
    sum += theta * dot(n, c) / sin_len;
  }
  return 0.5f * std::fabs(sum);
}

bool sample_area_light(const AreaLight& light, const Vec3& p, float u1, float u2, LightSample& s) {
  return AreaLightSampler(light).sample(p, u1, u2, s);
}

AreaLightSampler::AreaLightSampler(const AreaLight& light) : light_(&light), area_(light.area()) {
  if (light.shape == AreaLight::Shape::Quad) normal_ = normalize(cross(light.edge_u, light.edge_v));
  if (light.shape == AreaLight::Shape::Disk) {
    normal_ = light.normal;
    frame_ = Frame::from_normal(light.normal);
  }
}

bool AreaLightSampler::sample(const Vec3& p, float u1, float u2, LightSample& s) const {
  if (!sample_deferring_scale(p, u1, u2, s)) return false;
  apply_deferred_scale(s);
  return true;
}

void AreaLightSampler::apply_deferred_scale(LightSample& s) {
  if (!s.deferred) return;
  const Rgb scale = s.deferred->scale_at(s.deferred_triangle, s.deferred_b1, s.deferred_b2);
  s.radiance = s.radiance * scale;
  s.weight = s.weight * scale;
  s.deferred = nullptr;
}

bool AreaLightSampler::sample_deferring_scale(const Vec3& p, float u1, float u2, LightSample& s) const {
  s.deferred = nullptr;
  const AreaLight& light = *light_;
  switch (light.shape) {
    case AreaLight::Shape::Quad:
      return finish_area_sample(light, p, light.center + light.edge_u * u1 + light.edge_v * u2, normal_, area_, s);
    case AreaLight::Shape::Disk: {
      float x, y;
      concentric_disk(u1, u2, x, y);
      const Vec3 q = light.center + (frame_.s * x + frame_.t * y) * light.radius;
      return finish_area_sample(light, p, q, normal_, area_, s);
    }
    case AreaLight::Shape::Triangles: {
      if (!light.triangles || light.triangles->size() == 0) return false;
      const EmissiveTriangles& tris = *light.triangles;
      // Choose a triangle by power with u1, then reuse u1's position within the chosen
      // triangle's interval, so that stratified u1 stays stratified on it.
      const float target = u1 * tris.total_power;
      const size_t i = std::min(size_t(std::upper_bound(tris.cdf.begin(), tris.cdf.end(), target) - tris.cdf.begin()),
                                tris.size() - 1);
      const float lo = i == 0 ? 0.0f : tris.cdf[i - 1], width = tris.cdf[i] - lo;
      const float v1 = std::clamp(width > 0 ? (target - lo) / width : 0.5f, 0.0f, 0.99999994f);
      const Vec3 a = tris.vertices[3 * i], b = tris.vertices[3 * i + 1], c = tris.vertices[3 * i + 2];
      // Uniform on the triangle: b0 = 1 - sqrt(v1), b1 = v2 sqrt(v1).
      const float root = std::sqrt(v1);
      const float b1 = u2 * root, b2 = root * (1.0f - u2);
      const Vec3 q = a * (1.0f - root) + b * b1 + c * b2;
      // pdf_A = p_i / A_i; an area of 1 / pdf_A makes finish_area_sample's L cos A / r^2 right.
      const float pdf_area = tris.pdf_area(i);
      if (!(pdf_area > 0)) return false;
      if (!finish_area_sample(light, p, q, normalize(cross(b - a, c - a)), 1.0f / pdf_area, s)) return false;
      if (tris.varies()) {
        s.deferred = &tris;
        s.deferred_triangle = uint32_t(i);
        s.deferred_b1 = b1;
        s.deferred_b2 = b2;
      }
      return true;
    }
    case AreaLight::Shape::Sphere: {
      const Vec3 to_center = light.center - p;
      const float d2 = length_squared(to_center);
      const float r2 = light.radius * light.radius;
      if (d2 <= r2) return false;  // inside the emitter
      const float d = std::sqrt(d2);
      const float sin2_max = r2 / d2;
      const float cos_max = std::sqrt(std::max(0.0f, 1.0f - sin2_max));
      const Frame f = Frame::from_normal(to_center / d);
      const Vec3 w = f.to_world(sample_uniform_cone(u1, u2, cos_max));
      // Where the direction meets the sphere (the near root; clamp for rays at the rim).
      const float b = dot(w, to_center);
      const float disc = std::max(0.0f, r2 - (d2 - b * b));
      const float t = b - std::sqrt(disc);
      s.direction = w;
      s.distance = t;
      s.point = p + w * t;
      // Solid-angle sampling: the estimator of ∫ L dω is L / pdf.
      s.radiance = light.radiance;
      s.weight = light.radiance * (2.0f * kPi * (1.0f - cos_max));
      s.pdf = uniform_cone_pdf(cos_max);
      return true;
    }
  }
  return false;
}

}  // namespace durer
