#include "shading/lights.h"

#include <cmath>

#include "renderer/sampling.h"
#include "shading/environment_light.h"

namespace durer {

std::optional<LightLiSample> PointLightSource::sample_li(const Vec3& p, float, float) const {
  LightLiSample s;
  s.pdf = 1.0f;
  if (light_.directional) {
    s.wi = -normalize(light_.direction);
    s.distance = INFINITY;
    s.point = p + s.wi;
    s.L = light_.intensity;
    return s;
  }
  const Vec3 to_light = light_.position - p;
  const float d2 = length_squared(to_light);
  if (!(d2 > 0)) return std::nullopt;
  s.distance = std::sqrt(d2);
  s.wi = to_light / s.distance;
  s.point = light_.position;
  const float spot = light_.spot_factor(-s.wi);
  if (!(spot > 0)) return std::nullopt;
  s.L = (light_.falloff ? light_.intensity / d2 : light_.intensity) * spot;
  return s;
}

std::optional<LightLiSample> AreaLightSource::sample_li(const Vec3& p, float u1, float u2) const {
  LightSample ls;
  if (!sampler_.sample(p, u1, u2, ls)) return std::nullopt;
  LightLiSample s;
  s.wi = ls.direction;
  s.distance = ls.distance;
  s.point = ls.point;
  s.L = ls.radiance;
  s.pdf = ls.pdf;
  if (!(s.pdf > 0) || !std::isfinite(s.pdf)) return std::nullopt;
  return s;
}

float AreaLightSource::pdf_li_primitive(const Vec3& p, const Vec3& on_light, const Vec3& light_normal,
                                        PrimitiveRef primitive) const {
  if (light_.shape != AreaLight::Shape::Triangles || !light_.triangles) return pdf_li(p, on_light, light_normal);
  const EmissiveTriangles& tris = *light_.triangles;
  const auto found = tris.index_of.find(EmissiveTriangles::key(primitive.geometry, primitive.primitive));
  if (found == tris.index_of.end()) return 0.0f;  // a triangle the light leaves out: never sampled
  const Vec3 d = on_light - p;
  const float r2 = length_squared(d);
  if (!(r2 > 0)) return 0.0f;
  float cos_l = -dot(d / std::sqrt(r2), light_normal);
  if (light_.two_sided) cos_l = std::fabs(cos_l);
  const float pdf_area = tris.pdf_area(found->second);
  if (cos_l <= 0 || !(pdf_area > 0)) return 0.0f;
  return r2 * pdf_area / cos_l;
}

float AreaLightSource::pdf_li(const Vec3& p, const Vec3& on_light, const Vec3& light_normal) const {
  const Vec3 d = on_light - p;
  const float r2 = length_squared(d);
  if (!(r2 > 0)) return 0.0f;
  if (light_.shape == AreaLight::Shape::Sphere) {
    // Uniform within the cone the sphere subtends from p (pbrt-v4 §12.2.2).
    const float c2 = length_squared(light_.center - p), rad2 = light_.radius * light_.radius;
    if (c2 <= rad2) return 0.0f;
    const float cos_max = std::sqrt(std::max(0.0f, 1.0f - rad2 / c2));
    return uniform_cone_pdf(cos_max);
  }
  // Uniform by area: pdf_A = 1 / A, per steradian r^2 / (|cos theta_l| A).
  const Vec3 wi = d / std::sqrt(r2);
  float cos_l = -dot(wi, light_normal);
  if (light_.two_sided) cos_l = std::fabs(cos_l);
  const float area = light_.area();
  if (cos_l <= 0 || !(area > 0)) return 0.0f;
  return r2 / (cos_l * area);
}

Rgb AreaLightSource::emitted(const Vec3& light_normal, const Vec3& w) const {
  if (light_.shape == AreaLight::Shape::Sphere || light_.two_sided || dot(light_normal, w) > 0) return light_.radiance;
  return Rgb(0.0f);
}

std::vector<std::unique_ptr<Light>> make_lights(const Scene& scene) {
  std::vector<std::unique_ptr<Light>> lights;
  for (const PointLight& l : scene.point_lights) lights.push_back(std::make_unique<PointLightSource>(l));
  for (const AreaLight& l : scene.area_lights) lights.push_back(std::make_unique<AreaLightSource>(l));
  if (scene.environment.present()) lights.push_back(std::make_unique<EnvironmentLight>(scene.environment));
  return lights;
}

}  // namespace durer
