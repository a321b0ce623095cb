// What the sample loop asks of shading: the radiance arriving along a camera ray.
#pragma once

#include <cstdint>
#include <stdexcept>

#include "renderer/random.h"
#include "renderer/ray.h"
#include "renderer/ray_tree.h"

namespace durer {

struct RayCounters {
  uint64_t primary = 0;
  uint64_t shadow = 0;
  uint64_t secondary = 0;  // reflected and refracted
  uint64_t nonfinite_samples = 0;
  uint64_t shadow_saved = 0;  // shadow rays adaptive penumbra sampling did not need to trace
  uint64_t total() const { return primary + shadow + secondary; }
  RayCounters& operator+=(const RayCounters& o) {
    primary += o.primary;
    shadow += o.shadow;
    secondary += o.secondary;
    nonfinite_samples += o.nonfinite_samples;
    shadow_saved += o.shadow_saved;
    return *this;
  }
};

// Per-sample state handed to the integrator: its random stream and ray counters.
struct SampleContext {
  Pcg32 rng;
  RayCounters counters;
  float time = 0;
  // The sample value in [0, 1) of the hero wavelength, stratified over the pixel's samples by
  // the sampler (Sampler::get_wavelength); negative: the integrator draws it from `rng`.
  float wavelength_u = -1.0f;
};

class Integrator {
 public:
  virtual ~Integrator() = default;
  // Radiance along a camera ray (already counted as a primary ray by the caller).
  virtual Rgb radiance(const Ray& camera_ray, SampleContext& context) const = 0;
  // The same, for a camera ray whose closest hit the caller has already found (traced in a
  // packet with its neighbours); `hit` is null for a miss.
  virtual Rgb radiance_from_first_hit(const Ray& camera_ray, const Hit* hit, SampleContext& context) const = 0;
  // The same for a packet of `count` camera rays (at most Intersector::kPacketSize) traced
  // together: found[i] says whether hits[i] is valid; lanes with active[i] false get 0. An
  // integrator may trace the rays the hits spawn as packets too; the default shades the
  // lanes one by one.
  virtual void radiance_from_first_hits(const Ray* camera_rays, const Hit* hits, const bool* found,
                                        const bool* active, int count, SampleContext* contexts, Rgb* out) const {
    for (int i = 0; i < count; ++i)
      out[i] = active[i] ? radiance_from_first_hit(camera_rays[i], found[i] ? &hits[i] : nullptr, contexts[i]) : Rgb(0.0f);
  }
  // radiance(), recording every ray the sample spawns into `tree` (its root the camera ray),
  // for `durer trace`. The same random stream is drawn, so the value is radiance()'s. Both of
  // durer's integrators record; one that does not keeps this default, and `trace` fails with
  // its one line.
  virtual Rgb radiance_with_tree(const Ray&, SampleContext&, RayTreeNode&) const {
    throw std::logic_error("durer trace: this integrator records no ray tree");
  }
};

}  // namespace durer
