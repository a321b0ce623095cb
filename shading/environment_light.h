// The environment as a light (pbrt-v4 §12.5 ImageInfiniteLight, Mitsuba 3's `envmap`): the
// radiance of renderer/environment.h arriving from infinitely far away, sampled where it is
// bright.
//
// A constant environment draws directions uniformly over the sphere (pdf 1 / 4 pi). An image is
// importance-sampled by luminance x sin(theta) with a piecewise-constant 2D distribution over
// (u, v) (pbrt-v4 §A.5, PiecewiseConstant2D: the marginal over rows, then the conditional within
// the row). A point (u, v) drawn with density p(u, v) becomes a direction with density
// p(u, v) / (2 pi^2 sin theta) per steradian, theta of the direction itself
// (dw = 2 pi^2 sin theta du dv): pdf_escaped is exact for what sample_li draws.
//
// The radiance is interpolated bilinearly between texels, as Mitsuba 3's envmap does
// (renderer/environment.h's grid), so the sky seen directly or in a mirror is smooth and the
// same as Mitsuba's pixel by pixel. The distribution's cells are the squares between four
// texels, each weighted by the exact integral of the interpolated luminance over it (the mean
// of its four corners) times the mean of sin(theta) over its band of rows: it is positive
// wherever the interpolated radiance is, so the estimate stays unbiased, and close to
// proportional to it, so the noise stays low. (Mitsuba samples the bilinear patch itself;
// a cell here is drawn in proportion to what it holds, uniformly within it.)
#pragma once

#include <optional>

#include "renderer/environment.h"
#include "shading/lights.h"
#include "shading/piecewise_constant.h"

namespace durer {

class EnvironmentLight final : public Light {
 public:
  // `environment` must outlive the light.
  explicit EnvironmentLight(const Environment& environment);

  bool is_delta() const override { return false; }
  bool is_infinite() const override { return true; }
  // A direction towards the environment, at distance infinity (s.point is p + wi, as for a
  // directional light); nothing where the environment is black in every direction.
  std::optional<LightLiSample> sample_li(const Vec3& p, float u1, float u2) const override;
  // pdf_escaped of the direction from p towards `on_light` (the environment has no surface).
  float pdf_li(const Vec3& p, const Vec3& on_light, const Vec3& light_normal) const override;
  Rgb emitted(const Vec3&, const Vec3&) const override { return Rgb(0.0f); }
  Rgb escaped(const Vec3& w) const override { return environment_.radiance(w); }
  float pdf_escaped(const Vec3& w) const override;
  // Both from one mapping of w to image coordinates (the same values as the two calls).
  Rgb escaped(const Vec3& w, float& pdf) const override;

 private:
  // pdf_escaped at image coordinates (u, v) of a direction whose environment-frame y is `y`.
  float pdf_at(float u, float v, float y) const;
  const Environment& environment_;
  // The distribution's (s, t) of image coordinates (u, v): cell (x, y) of the distribution is
  // the square between texel columns x, x + 1 and rows y, y + 1.
  float cell_s(float u) const;
  PiecewiseConstant2D distribution_;  // images only: luminance x sin(theta) per cell
  int cell_rows_ = 1;                 // rows of cells: height - 1 (1 for a one-row image)
};

}  // namespace durer
