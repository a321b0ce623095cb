// The parallel sample loop: tiles of pixels traced on TBB's workers, each pixel's samples
// seeded from (seed, pixel, sample), so the image is the same for any thread count, tile
// size or tile order.
#pragma once

#include <functional>
#include <string>

#include "renderer/camera.h"
#include "renderer/film.h"
#include "renderer/integrator.h"
#include "renderer/render_settings.h"
#include "renderer/sampler.h"
#include "renderer/sampling.h"

namespace durer {

class Intersector;
class Scene;

struct RenderStats {
  double seconds = 0;
  // CPU time of the whole process while the image rendered (all threads): on cores that other
  // processes share it moves far less than `seconds`, and it leaves out the process's start-up.
  double cpu_seconds = 0;
  RayCounters rays;
  int threads = 0;
  uint64_t camera_samples = 0;  // adaptive sampling takes a different number per pixel
  uint64_t pixels_sampled = 0;  // the image, or the crop window and the filter's margin around it
};

// Where one camera sample looks: film position, lens position and time in the shutter.
struct CameraSample {
  float film_x, film_y;
  float lens_u = 0.5f, lens_v = 0.5f;
  float time = 0.0f;
  float wavelength = -1.0f;  // the hero wavelength's sample, or negative (SampleContext::wavelength_u)
};

// The camera sample of the pixel sample the sampler has started: film position, then lens,
// then (when the scene moves) shutter time, drawn in that order, and the hero wavelength. Inline, with the sampler's
// concrete type where the caller has it: it runs once per camera sample, and a call returning
// the struct through memory stalled the loop on the store-to-load forward of its result.
template <typename S>
inline CameraSample camera_sample(S& sampler, int x, int y, bool moving) {
  CameraSample c;
  float dx, dy;
  sampler.get_pixel_2d(dx, dy);
  c.film_x = float(x) + dx;
  c.film_y = float(y) + dy;
  sampler.get_2d(c.lens_u, c.lens_v);
  if (moving) c.time = sampler.get_1d();
  c.wavelength = sampler.get_wavelength();
  return c;
}

// Called from a reporting thread a few times a second while the render runs.
using ProgressCallback = std::function<void(double fraction_done, uint64_t rays_so_far, double elapsed_seconds)>;


// With `sample_variance`, also the per-pixel, per-channel variance of ONE sample (unbiased, as
// Mitsuba 3's moment images): what `durer diff --noise-aware --test-spp N` reads, and what
// an allocation of samples by noise would go by. Needs a box filter and unit-weight samples
// (uniform or adaptive-variance sampling): sample_variance_error says why not.
Film render_image(const Scene& scene, const Intersector& intersector, const Integrator& integrator, const RenderSettings& settings, RenderStats& stats,
                  const ProgressCallback& progress = {}, Film* sample_variance = nullptr);

// "" when a sample-variance image can be made with these settings, else why not.
std::string sample_variance_error(const RenderSettings& settings);

// How unevenly the noise of an image is spread, from its sample-variance image: per pixel,
// the variance of one sample averaged over the channels (s_p^2). Drawing each pixel's samples
// in proportion to s_p (Neyman allocation) reaches uniform sampling's mean squared error with
// (mean s_p)^2 / mean(s_p^2) of its samples, at best: the bound on what any adaptive
// per-pixel allocation can save, before the cost of finding s_p and of the samples' own
// costs (Neyman 1934; the allocation pbrt and Mitsuba's adaptive samplers approximate).
//
// From a finite number of samples the ratio is biased low where a pixel's samples are heavy-
// tailed (caustics, rare bright paths): most such pixels have not yet drawn the path that makes
// their variance, so their s_p is too small and the noise looks more uneven than it is. On the
// path-traced Cornell box it reads 0.021, 0.045, 0.106 and 0.152 at 4, 64, 1,024 and 4,096 spp.
// The same ratio over each pixel's variance averaged with its 3 x 3 neighbours' is an upper
// bound for exact variances (the average spreads the noise: Jensen's inequality) and converges
// much sooner (0.204 and 0.222 at 1,024 and 4,096 spp there); the bound lies between the two.
struct NoiseSpread {
  double mean_variance = 0;      // mean over pixels of s_p^2
  double mean_deviation = 0;     // mean over pixels of s_p
  double neyman_sample_ratio = 1;  // (mean s_p)^2 / mean(s_p^2), in (0, 1]
  double neyman_sample_ratio_pooled = 1;  // the same over 3 x 3 neighbourhood means of s_p^2
};
NoiseSpread noise_spread(const Film& sample_variance);

}  // namespace durer
