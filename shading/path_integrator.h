// Unidirectional path tracing: a Monte Carlo estimate of the rendering equation (Kajiya,
// "The Rendering Equation", SIGGRAPH 1986), with next-event estimation at every non-delta
// vertex and multiple importance sampling of light and BSDF samples by the power heuristic
// (Veach and Guibas, "Optimally Combining Sampling Techniques", SIGGRAPH 1995), Russian
// roulette after a few bounces, and Beer–Lambert absorption inside dielectrics. It follows
// pbrt-v4's PathIntegrator (§13.4) and Mitsuba 3's `path`.
//
// Quad, disk and sphere lights are surfaces here, seen by camera and indirect rays (and
// opaque: a path ends on them), so that MIS can weigh the two ways of reaching them; emissive
// triangles are scene geometry as in every integrator. `max_depth` counts scattering events:
// 0 shows only what emits, 1 is direct lighting, as pbrt-v4's maxdepth (Mitsuba 3's
// max_depth is one more: it counts the camera ray).
//
// One source serves RGB and sampled wavelengths (the template parameter, as for Whitted): at
// a dispersive surface the path can follow one wavelength only, and the hero's companions
// are terminated there (pbrt-v4's SampledWavelengths::TerminateSecondary), so that a prism
// throws a rainbow: the caustic that Whitted's rays cannot carry.
#pragma once

#include <memory>
#include <vector>

#include "renderer/integrator.h"
#include "renderer/intersector.h"
#include "renderer/ray_offset.h"
#include "renderer/ray_tree.h"
#include "renderer/render_settings.h"
#include "renderer/scene.h"
#include "shading/lights.h"
#include "shading/wavelength_lanes.h"

namespace durer {

struct PathOptions {
  int max_depth = 8;
  int rr_depth = 5;  // bounces before Russian roulette may end a path (Mitsuba 3's rr_depth)
  RayOffsetPolicy ray_offset;

  static PathOptions from(const RenderSettings& settings) {
    PathOptions o;
    o.max_depth = settings.max_depth;
    return o;
  }
};

template <typename Lanes>
class BasicPathIntegrator final : public Integrator {
 public:
  using Spectrum = typename Lanes::Spectrum;
  BasicPathIntegrator(const Scene& scene, const Intersector& intersector, const PathOptions& options);
  Rgb radiance(const Ray& camera_ray, SampleContext& context) const override;
  Rgb radiance_from_first_hit(const Ray& camera_ray, const Hit* hit, SampleContext& context) const override;
  // radiance(), recording the path into `tree`: the camera ray, then the chain of scattered
  // rays, each vertex's next-event shadow ray as a child, and why the path ended. The same
  // random numbers are drawn, so the value is radiance()'s.
  Rgb radiance_with_tree(const Ray& camera_ray, SampleContext& context, RayTreeNode& tree) const override;

  // Where a ray meets a quad, disk or sphere light before t_max (ray parameter), if it does.
  struct LightHit {
    int light = -1;  // index into lights_
    float t = 0;
    Vec3 point, normal;
  };
  bool intersect_light_shapes(const Ray& ray, float t_max, LightHit& found) const;

 private:
  // kRecord: the path is written into `tree` as it is traced; the render's instance, without
  // it, compiles the recording away, so radiance() pays nothing for `durer trace`.
  template <bool kRecord>
  Spectrum trace_path(const Ray& camera_ray, const Hit* first_hit, bool first_known, Lanes& lanes,
                      SampleContext& context, RayTreeNode* tree) const;
  // Whether the segment of a shadow ray is blocked (surfaces with holes let it through).
  bool occluded(const Ray& shadow, SampleContext& context) const;
  // The probability of choosing light `i` for next-event estimation.
  float light_choice_pdf(int) const { return lights_.empty() ? 0.0f : 1.0f / float(lights_.size()); }

  const Scene& scene_;
  const Intersector& intersector_;
  PathOptions options_;
  std::vector<std::unique_ptr<Light>> lights_;  // make_lights' order: point lights, then area lights
  // The quad, disk and sphere lights as ray targets, with what their intersection needs
  // computed once: the plane's unit normal, and for quads the edge-coordinate vectors scaled
  // so that u = dot(p − corner, to_u) (every indirect ray tests every one of them).
  struct ShapeLight {
    int light;  // index into lights_
    AreaLight::Shape shape;
    Vec3 center, normal, to_u, to_v;
    float radius2;
  };
  std::vector<ShapeLight> shape_lights_;
  std::vector<int> light_of_material_;  // emissive-triangle light of each material, or -1
  int environment_ = -1;                // the environment light in lights_, if the scene has one
  bool has_holes_ = false;
};

using PathIntegrator = BasicPathIntegrator<RgbLanes>;
using SpectralPathIntegrator = BasicPathIntegrator<SpectralLanes>;
extern template class BasicPathIntegrator<RgbLanes>;
extern template class BasicPathIntegrator<SpectralLanes>;

}  // namespace durer
