// Whitted's recursive ray tracer (Whitted, "An Improved Illumination Model for Shaded
// Display", CACM 1980): at each hit, Phong shading from every point light that a shadow ray
// reaches, plus mirror reflection and Snell refraction split by the exact Fresnel term, with
// the distribution effects of Cook et al. 1984 (area lights, glossy reflection, rough
// transmission). One source serves RGB and spectral rendering: the path's throughput is the
// template parameter's spectrum (shading/wavelength_lanes.h), and a spectral sample's value is
// turned into RGB through the CIE 1931 observer before the film.
#pragma once

#include <optional>
#include <vector>

#include "renderer/integrator.h"
#include "renderer/intersector.h"
#include "renderer/ray_offset.h"
#include "renderer/ray_tree.h"
#include "renderer/render_settings.h"
#include "renderer/sampling.h"
#include "renderer/scene.h"
#include "shading/light_sampling.h"
#include "shading/material_bsdf.h"
#include "shading/medium_stack.h"
#include "shading/wavelength_lanes.h"

namespace durer {

struct WhittedOptions {
  int max_depth = 8;               // primary rays have depth 0
  float min_contribution = 1e-3f;  // stop a branch whose weight in the pixel falls below
  RayOffsetPolicy ray_offset;      // how secondary rays leave surfaces (default: error bound)
  // Area lights: how their N shadow-ray samples cover the light, and adaptive penumbra
  // sampling: trace a few spread-out shadow rays first (the corner strata of the light) and
  // the rest only if they disagree; where they agree, the remaining samples take the same
  // visibility. A scene without area lights pays nothing for either.
  SamplePattern light_pattern = SamplePattern::Stratified;
  bool adaptive_penumbra = false;
  int adaptive_penumbra_level = 0;  // (2^level + 1)^2 rays first, as POV-Ray's "adaptive level"
  bool exact_lit_subgrids = false;  // quad lights: lit sub-grids by Lambert's formula, not samples
  int light_samples = 0;  // > 0: overrides every area light's own sample count
  // An area light's shadow rays from one shading point go as packets (off with --no-packets).
  bool packet_shadow_rays = true;

  // The Whitted integrator's own settings, read from the render's (validated there).
  static WhittedOptions from(const RenderSettings& settings) {
    WhittedOptions o;
    o.max_depth = settings.max_depth;
    o.min_contribution = settings.min_contribution;
    o.light_pattern = settings.light_pattern;
    o.adaptive_penumbra = settings.adaptive_penumbra;
    o.adaptive_penumbra_level = settings.adaptive_penumbra_level;
    o.exact_lit_subgrids = settings.exact_lit_subgrids;
    o.light_samples = settings.light_samples;
    o.packet_shadow_rays = settings.packet_primary_rays;
    return o;
  }
};

// The light a hit receives directly from the point and area lights, reflected towards the
// viewer by the Phong model, with the shadow rays it takes: the part of Whitted shading that
// is the same in RGB and at sampled wavelengths (the lights' colours are RGB, turned into a
// spectrum once per hit).
class WhittedDirectLighting {
 public:
  WhittedDirectLighting(const Scene& scene, const Intersector& intersector, const WhittedOptions& options);
  Rgb surface_lighting(const Hit& hit, const Material& m, const Vec3& n, const Vec3& to_viewer, float time,
                       SampleContext& context) const;
  // Whether a shadow ray is stopped before its end. Surfaces with holes (alpha masks) let
  // it through where they are open; a scene without them pays one occluded() call.
  bool shadow_blocked(const Ray& shadow, SampleContext& context) const;
  // The BSDF that direct light from the point and area lights is reflected by.
  static const BSDF& direct_light_bsdf(const Material& m, const Hit& hit, const Vec3& n, const Vec3& to_viewer,
                                       BSDFStorage& storage);

 protected:
  // Which point lights' shadow rays from a camera hit were traced already (in a packet with
  // the neighbouring hits' rays), and what they found: bit i for point light i.
  struct PointShadows {
    uint32_t traced = 0, blocked = 0;
  };
  static constexpr size_t kMaxPacketLights = 32;
  // The shadow rays from a packet of camera hits to each point light, traced as one packet
  // per light (Intersector::occluded_packet).
  void trace_point_shadow_packets(const Ray* camera_rays, const Hit* hits, const bool* found, const bool* active,
                                  int count, PointShadows* traced) const;
  // The shadow ray from a hit to point light `light`, with its spot factor; false where the
  // light cannot reach the side of the surface the viewer sees (no ray is needed).
  bool point_shadow_ray(const PointLight& light, const Hit& hit, const Vec3& n, const Vec3& viewer_side, float time,
                        Ray& shadow, float& spot) const;
  Rgb direct_lighting(const Hit& hit, const Material& m, const Vec3& n, const Vec3& to_viewer, float time,
                      SampleContext& context, RayTreeNode* node, const PointShadows* traced = nullptr) const;
  Rgb area_lighting(const Hit& hit, const Material& m, const Vec3& n, const Vec3& to_viewer, float time,
                    SampleContext& context, RayTreeNode* node) const;

  const Scene& scene_;
  const Intersector& intersector_;
  WhittedOptions options_;
  bool has_holes_ = false;  // some material has an alpha mask or blend
  std::vector<AreaLightSampler> light_samplers_;  // one per scene_.area_lights, in order
};

template <typename Lanes>
class BasicWhittedIntegrator final : public Integrator, public WhittedDirectLighting {
 public:
  using Spectrum = typename Lanes::Spectrum;
  BasicWhittedIntegrator(const Scene& scene, const Intersector& intersector, const WhittedOptions& options)
      : WhittedDirectLighting(scene, intersector, options) {}
  Rgb radiance(const Ray& camera_ray, SampleContext& context) const override;
  Rgb radiance_from_first_hit(const Ray& camera_ray, const Hit* hit, SampleContext& context) const override;
  // The shadow rays from the packet's hits to each point light go as packets
  // (Intersector::occluded_packet); the rest is shaded lane by lane, as radiance_from_first_hit.
  void radiance_from_first_hits(const Ray* camera_rays, const Hit* hits, const bool* found, const bool* active,
                                int count, SampleContext* contexts, Rgb* out) const override;
  // The same as radiance(), recording every ray spawned into `tree` (its root is the camera
  // ray); at sampled wavelengths each node holds its radiance's RGB estimate.
  Rgb radiance_with_tree(const Ray& camera_ray, SampleContext& context, RayTreeNode& tree) const override;
  // Spectral radiance along a ray at the given wavelengths (lane 0 the hero), for tests; only
  // for the spectral integrator.
  SampledSpectrum spectral_radiance(const Ray& camera_ray, const SampledWavelengths& wavelengths,
                                    SampleContext& context) const;

 private:
  // The rays of one camera sample still to be traced, and what they have added to the pixel.
  // The recursion of Whitted's model is linear: a sample's radiance is the sum, over every
  // ray of its tree, of the ray's weight in the pixel times the light its hit reflects
  // directly (or the background it sees). So the tree is walked with an explicit stack,
  // depth first in the order the recursive formulation takes (the random streams are drawn
  // in the same order), and no depth needs C++ stack.
  struct Walk;
  struct PendingRay;
  // The radiance of the camera ray, whose first hit is `first_hit` where `hit_known` (nullptr:
  // a miss), else found by intersecting it; `tree`, when given, records every ray.
  Spectrum estimate(const Ray& camera_ray, bool hit_known, const Hit* first_hit, const Lanes& lanes,
                    SampleContext& context, RayTreeNode* tree, const PointShadows* traced) const;
  // One ray of the walk at its hit (nullptr: a miss): adds its own light to the walk's sum and
  // pushes the rays it spawns.
  void shade(const PendingRay& ray, const Lanes& lanes, const Hit* hit, SampleContext& context, Walk& walk,
             const PointShadows* traced) const;
  // The rest of shade() once the hit's material `m` is known (textures applied): local
  // lighting, then the reflected and refracted branches. `weight` already includes the
  // segment's `attenuation`.
  void shade_surface(const PendingRay& ray, const Lanes& lanes, const Hit& hit, const Material& m,
                     const Spectrum& weight, const Spectrum& attenuation, int record, SampleContext& context,
                     Walk& walk, const PointShadows* traced) const;
};

using WhittedIntegrator = BasicWhittedIntegrator<RgbLanes>;
using SpectralWhittedIntegrator = BasicWhittedIntegrator<SpectralLanes>;
extern template class BasicWhittedIntegrator<RgbLanes>;
extern template class BasicWhittedIntegrator<SpectralLanes>;


// The shading normal on the side unit direction `d` arrives from. `entering`: the ray arrives
// on the front, the side the geometric normal points to. An interpolated normal may face away
// from the viewer near silhouettes; the geometric one, which by construction faces the
// viewer, stands in there.
inline Vec3 facing_normal(const Hit& hit, const Vec3& d, bool& entering) {
  entering = dot(d, hit.geometric_normal) < 0;
  const Vec3 n = entering ? hit.shading_normal : -hit.shading_normal;
  if (dot(n, d) < 0) return n;
  return entering ? hit.geometric_normal : -hit.geometric_normal;
}


}  // namespace durer
