// Self-intersection: the same scene rendered at scales 1e-4 … 1e6 and far from the origin,
// each ray-offset method against the unscaled render of durer's own (error-bound) offset.
// Acne shows as pixels darker than the reference (a surface shadowing or reflecting itself),
// leaks as brighter ones (a shadow or contact lost because the offset jumped past it).
#pragma once

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "renderer/embree/embree_intersector.h"
#include "renderer/intersector.h"
#include "renderer/ray_offset.h"
#include "renderer/sample_loop.h"
#include "shading/whitted_integrator.h"

namespace durer::stability {

struct OffsetMethod {
  std::string name;
  RayOffsetPolicy policy;
};

// The lecture's fixed epsilon at three values, no offset at all, and durer's default.
inline std::vector<OffsetMethod> offset_methods() {
  const auto fixed = [](float epsilon) {
    RayOffsetPolicy p;
    p.kind = RayOffsetPolicy::Kind::FixedEpsilon;
    p.epsilon = epsilon;
    return p;
  };
  RayOffsetPolicy none;
  none.kind = RayOffsetPolicy::Kind::None;
  return {{"fixed eps 1e-6", fixed(1e-6f)},
          {"fixed eps 1e-4", fixed(1e-4f)},
          {"fixed eps 1e-2", fixed(1e-2f)},
          {"none", none},
          {"durer error bound", RayOffsetPolicy{}}};
}

struct Placement {
  float scale;
  float offset;  // the scene is moved by (offset, -offset, offset) after scaling
};

// Scales 1e-4 … 1e6 at the origin, then moved up to 1e5 away. Far from the origin the scene
// is scaled up with the distance (1e3 at 1e5), so that float can still represent its
// smallest parts: the spacing of floats at 1e5 is 0.0078, at 1e2 it is 7.6e-6.
inline std::vector<Placement> placements(bool quick) {
  if (quick) return {{1e-4f, 0}, {1e-2f, 0}, {1.0f, 0}, {1e2f, 0}, {1e4f, 0}, {1e6f, 0}, {1e3f, 1e5f}};
  return {{1e-4f, 0}, {1e-3f, 0}, {1e-2f, 0}, {1e-1f, 0}, {1.0f, 0},   {1e1f, 0},   {1e2f, 0},
          {1e3f, 0},  {1e4f, 0},  {1e5f, 0},  {1e6f, 0},  {1.0f, 1e1f}, {1e1f, 1e3f}, {1e3f, 1e5f}};
}

struct PixelFaults {
  int acne = 0;   // darker than the reference
  int leaks = 0;  // brighter than the reference
  int total() const { return acne + leaks; }
};

// Pixels that differ from the reference by more than `tolerance` (any RGB channel) where
// the reference is locally smooth (no channel varies by more than `tolerance` over its 5x5
// neighbourhood). Edges, reflected ones and the edges of grazing shadows included, may move
// by a pixel or two with the rounding of the geometry itself (a camera ray traced alone or
// in a packet can already land on either side); acne and leaks show inside smooth regions,
// which is what this counts.
inline PixelFaults count_pixel_faults(const Film& reference, const Film& test, float tolerance = 0.02f) {
  PixelFaults faults;
  const int r = 2;
  for (int y = r; y + r < reference.height(); ++y) {
    for (int x = r; x + r < reference.width(); ++x) {
      Vec3 lo(INFINITY), hi(-INFINITY);
      for (int dy = -r; dy <= r; ++dy)
        for (int dx = -r; dx <= r; ++dx) {
          lo = min(lo, reference.at(x + dx, y + dy));
          hi = max(hi, reference.at(x + dx, y + dy));
        }
      if (max_component(hi - lo) > tolerance) continue;
      const Rgb& r = reference.at(x, y);
      const Rgb& t = test.at(x, y);
      // A non-finite pixel is a fault however it compares.
      if (!is_finite(t) || max_abs_component(r - t) > tolerance) {
        if (is_finite(t) && luminance(t) > luminance(r))
          ++faults.leaks;
        else
          ++faults.acne;
      }
    }
  }
  return faults;
}

// Renders with the Embree backend (durer's default, robust) and the Whitted integrator,
// secondary rays leaving surfaces by `policy`. The caller sets up TracingThreads.
inline Film render_with_offset(const Scene& scene, const RayOffsetPolicy& policy, RenderStats* stats_out = nullptr) {
  const auto intersector = make_embree_intersector(scene);
  WhittedOptions options;
  options.max_depth = scene.settings.max_depth;
  options.min_contribution = scene.settings.min_contribution;
  options.ray_offset = policy;
  WhittedIntegrator integrator(scene, *intersector, options);
  RenderStats stats;
  Film film = render_image(scene, *intersector, integrator, scene.settings, stats);
  if (stats_out) *stats_out = stats;
  return film;
}

}  // namespace durer::stability
