#include "shading/environment_light.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "renderer/sampling.h"

namespace durer {

EnvironmentLight::EnvironmentLight(const Environment& environment) : environment_(environment) {
  if (!environment.has_image()) return;
  const int w = environment.width, h = environment.height;
  std::vector<float> weights(size_t(w) * size_t(h));
  for (int y = 0; y < h; ++y) {
    // The row's solid angle per unit of v goes as sin(theta): without it the poles, which the
    // image stretches over a whole row, would be drawn as often as the horizon.
    const float sin_theta = std::sin(kPi * (float(y) + 0.5f) / float(h));
    for (int x = 0; x < w; ++x)
      weights[size_t(y) * size_t(w) + size_t(x)] = std::max(0.0f, luminance(environment.texel(x, y))) * sin_theta;
  }
  distribution_ = PiecewiseConstant2D(weights, w, h);
}

std::optional<LightLiSample> EnvironmentLight::sample_li(const Vec3& p, float u1, float u2) const {
  LightLiSample s;
  s.distance = INFINITY;
  if (!environment_.has_image()) {
    if (!(max_component(environment_.constant * environment_.intensity) > 0)) return std::nullopt;
    s.wi = sample_uniform_cone(u1, u2, -1.0f);
    s.pdf = 1.0f / (4.0f * kPi);
  } else {
    if (!(distribution_.integral() > 0)) return std::nullopt;
    float u, v, pdf_uv;
    distribution_.sample(u1, u2, u, v, pdf_uv);
    const float sin_theta = std::sin(kPi * v);
    if (!(pdf_uv > 0) || !(sin_theta > 0)) return std::nullopt;
    s.wi = normalize(environment_.to_world.vector(environment_uv_to_direction(u, v)));
    s.pdf = pdf_uv / (2.0f * kPi * kPi * sin_theta);
  }
  s.L = escaped(s.wi);
  s.point = p + s.wi;
  return s;
}

float EnvironmentLight::pdf_li(const Vec3& p, const Vec3& on_light, const Vec3&) const {
  const Vec3 d = on_light - p;
  const float l = length(d);
  return l > 0 ? pdf_escaped(d / l) : 0.0f;
}

float EnvironmentLight::pdf_escaped(const Vec3& w) const {
  if (!environment_.has_image()) {
    return max_component(environment_.constant * environment_.intensity) > 0 ? 1.0f / (4.0f * kPi) : 0.0f;
  }
  float u, v;
  const Vec3 local = environment_local(environment_, w);
  environment_direction_to_uv(local, u, v);
  const float sin_theta = std::sqrt(std::max(0.0f, 1.0f - local.y * local.y));
  if (!(sin_theta > 0)) return 0.0f;
  int x, y;
  environment_.texel_at(u, v, x, y);
  return distribution_.pdf(x, y) / (2.0f * kPi * kPi * sin_theta);
}

}  // namespace durer
