#include "shading/environment_light.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "renderer/sampling.h"

namespace durer {

EnvironmentLight::EnvironmentLight(const Environment& environment) : environment_(environment) {
  if (!environment.has_image()) return;
  const int w = environment.width, h = environment.height;
  cell_rows_ = std::max(1, h - 1);
  std::vector<float> texel_luminance(size_t(w) * size_t(h));
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      texel_luminance[size_t(y) * size_t(w) + size_t(x)] = std::max(0.0f, luminance(environment.texel(x, y)));
  std::vector<float> weights(size_t(w) * size_t(cell_rows_));
  for (int y = 0; y < cell_rows_; ++y) {
    // The band's solid angle per unit of v goes as sin(theta): without it the poles, which
    // the image stretches over a whole row, would be drawn as often as the horizon. The mean
    // of sin over the band is positive even for the bands that touch a pole.
    const double theta0 = double(kPi) * double(y) / double(cell_rows_),
                 theta1 = double(kPi) * double(y + 1) / double(cell_rows_);
    const float mean_sin = float((std::cos(theta0) - std::cos(theta1)) / (theta1 - theta0));
    const int y0 = std::min(y, h - 1), y1 = std::min(y + 1, h - 1);
    for (int x = 0; x < w; ++x) {
      const int x1 = x + 1 == w ? 0 : x + 1;
      const float corners = texel_luminance[size_t(y0) * size_t(w) + size_t(x)] +
                            texel_luminance[size_t(y0) * size_t(w) + size_t(x1)] +
                            texel_luminance[size_t(y1) * size_t(w) + size_t(x)] +
                            texel_luminance[size_t(y1) * size_t(w) + size_t(x1)];
      weights[size_t(y) * size_t(w) + size_t(x)] = 0.25f * corners * mean_sin;
    }
  }
  distribution_ = PiecewiseConstant2D(weights, w, cell_rows_);
}

float EnvironmentLight::cell_s(float u) const {
  // The cells start half a texel in: at the first column's centre.
  float s = u - 0.5f / float(environment_.width);
  if (s < 0) s += 1.0f;
  return s < 1.0f ? s : 0.0f;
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
    float cs, v, pdf_uv;
    distribution_.sample(u1, u2, cs, v, pdf_uv);
    float u = cs + 0.5f / float(environment_.width);
    if (u >= 1.0f) u -= 1.0f;
    const float sin_theta = std::sin(kPi * v);
    if (!(pdf_uv > 0) || !(sin_theta > 0)) return std::nullopt;
    s.wi = normalize(environment_.to_world.vector(environment_uv_to_direction(u, v)));
    s.pdf = pdf_uv / (2.0f * kPi * kPi * sin_theta);
    // The radiance where the sample was drawn, without mapping the direction back to (u, v)
    // (an atan2 and an acos per sample; the round trip moves (u, v) by rounding only).
    s.L = environment_.lookup(u, v) * environment_.intensity;
    s.point = p + s.wi;
    return s;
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
  return pdf_at(u, v, local.y);
}

Rgb EnvironmentLight::escaped(const Vec3& w, float& pdf) const {
  if (!environment_.has_image()) {
    pdf = pdf_escaped(w);
    return environment_.radiance(w);
  }
  float u, v;
  const Vec3 local = environment_local(environment_, w);
  environment_direction_to_uv(local, u, v);
  pdf = pdf_at(u, v, local.y);
  return environment_.lookup(u, v) * environment_.intensity;
}

float EnvironmentLight::pdf_at(float u, float v, float y) const {
  const float sin_theta = std::sqrt(std::max(0.0f, 1.0f - y * y));
  if (!(sin_theta > 0)) return 0.0f;
  const int width = environment_.width;
  const int x = std::clamp(int(cell_s(u) * float(width)), 0, width - 1);
  const int row = std::clamp(int(v * float(cell_rows_)), 0, cell_rows_ - 1);
  return distribution_.pdf(x, row) / (2.0f * kPi * kPi * sin_theta);
}

}  // namespace durer
