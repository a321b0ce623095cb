// The Light interface: what an integrator asks of a light source to estimate the light
// arriving at a point (pbrt-v4 §12, Mitsuba 3's Emitter): a sampled incident direction with
// the radiance arriving along it and its pdf, the pdf of a direction that reached the light by
// other means (a BSDF-sampled ray hitting an emitter, for multiple importance sampling), and
// the radiance an emitting surface sends along a direction.
#pragma once

#include <memory>
#include <optional>
#include <vector>

#include "renderer/light.h"
#include "renderer/scene.h"
#include "shading/light_sampling.h"

namespace durer {

struct LightLiSample {
  Vec3 wi;         // unit, from the shading point towards the light
  Rgb L;           // what arrives along wi: radiance for area lights; for delta lights the
                   // strength E/cos (intensity / r^2 for a physical point light)
  float pdf = 0;   // per steradian; 1 for delta lights
  float distance;  // to the sampled point (infinite for directional lights)
  Vec3 point;      // on the light (unused for directional lights)
};

class Light {
 public:
  virtual ~Light() = default;
  // Point, spot and directional lights: one direction from each point, never hit by a ray.
  virtual bool is_delta() const = 0;
  // A point on the light drawn with (u1, u2) in [0,1)^2 as seen from `p`; nothing when the
  // light cannot reach p (its back faces p, p is inside it, outside a spot's cone).
  virtual std::optional<LightLiSample> sample_li(const Vec3& p, float u1, float u2) const = 0;
  // The pdf per steradian with which sample_li would draw the direction from p to the point
  // `on_light` of the light's surface, whose unit normal there is `light_normal` (0 for delta
  // lights and for points the light does not emit from towards p).
  virtual float pdf_li(const Vec3& p, const Vec3& on_light, const Vec3& light_normal) const = 0;
  // The same for a ray from p that hit `primitive` of the scene at `on_light`: lights made of
  // scene triangles sample each triangle by its own power.
  virtual float pdf_li_primitive(const Vec3& p, const Vec3& on_light, const Vec3& light_normal,
                                 PrimitiveRef /*primitive*/) const {
    return pdf_li(p, on_light, light_normal);
  }
  // The radiance the surface emits at a point with unit normal `light_normal` along the unit
  // direction `w` leaving it (0 for delta lights, and behind a one-sided emitter).
  virtual Rgb emitted(const Vec3& light_normal, const Vec3& w) const = 0;

  // Infinite lights (the environment) surround the scene: a ray that hits nothing reaches
  // them. Their samples lie at distance infinity, and pdf_li asks for pdf_escaped.
  virtual bool is_infinite() const { return false; }
  // The radiance arriving along a ray that leaves the scene in unit direction w.
  virtual Rgb escaped(const Vec3& w) const { return Rgb(0.0f); }
  // The pdf per steradian with which sample_li draws the unit direction w.
  virtual float pdf_escaped(const Vec3& w) const { return 0.0f; }
  // escaped(w) with pdf_escaped(w), for an escaping ray that MIS weighs: one light can find
  // both from one look-up of the direction.
  virtual Rgb escaped(const Vec3& w, float& pdf) const {
    pdf = pdf_escaped(w);
    return escaped(w);
  }
};

// A point, spot or directional light (renderer/light.h's PointLight).
class PointLightSource final : public Light {
 public:
  explicit PointLightSource(const PointLight& light) : light_(light) {}
  bool is_delta() const override { return true; }
  std::optional<LightLiSample> sample_li(const Vec3& p, float u1, float u2) const override;
  float pdf_li(const Vec3&, const Vec3&, const Vec3&) const override { return 0.0f; }
  Rgb emitted(const Vec3&, const Vec3&) const override { return Rgb(0.0f); }

 private:
  const PointLight& light_;
};

// A quad, disk, sphere or the emissive triangles of a material, sampled as AreaLightSampler
// samples them for Whitted's shadow rays: by area (quads, disks, triangles, a triangle chosen
// in proportion to its area) or by the cone of directions a sphere subtends.
class AreaLightSource final : public Light {
 public:
  explicit AreaLightSource(const AreaLight& light) : light_(light), sampler_(light) {}
  bool is_delta() const override { return false; }
  std::optional<LightLiSample> sample_li(const Vec3& p, float u1, float u2) const override;
  float pdf_li(const Vec3& p, const Vec3& on_light, const Vec3& light_normal) const override;
  float pdf_li_primitive(const Vec3& p, const Vec3& on_light, const Vec3& light_normal,
                         PrimitiveRef primitive) const override;
  Rgb emitted(const Vec3& light_normal, const Vec3& w) const override;

 private:
  const AreaLight& light_;
  AreaLightSampler sampler_;
};

// Every light of the scene, point lights first, then area lights, in the scene's order (the
// emissive triangles among them, gathered by Scene::finalize), then the environment when the
// scene has one (shading/environment_light.h). The scene must outlive them.
std::vector<std::unique_ptr<Light>> make_lights(const Scene& scene);

}  // namespace durer
