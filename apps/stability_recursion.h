// Deep recursion: two parallel mirrors and a depth limit of 10,000. With Ks < 1 the
// contribution threshold ends each path (0.9^n < 1e-3 after 66 bounces); with Ks = 1 nothing
// but the depth limit does, and the recursion must not overflow a thread's stack.
#pragma once

#include <chrono>

#include "apps/stability_scenes.h"
#include "renderer/embree/embree_intersector.h"
#include "renderer/intersector.h"
#include "renderer/sample_loop.h"
#include "shading/whitted_integrator.h"

namespace durer::stability {

struct MirrorRun {
  float ks = 0;
  int max_depth = 0;
  uint64_t paths = 0;
  double mean_depth = 0;   // reflected rays per camera ray: the depth each path reached
  double seconds = 0;
  uint64_t nonfinite = 0;
};

// Renders the mirrors at size x size (every camera ray bounces), tiles of 1 pixel so that
// every worker thread, not only the calling one, runs deep paths. The caller sets up
// TracingThreads.
inline MirrorRun run_parallel_mirrors(float ks, int max_depth, int size) {
  Scene scene = parallel_mirrors_scene(ks, max_depth, size);
  scene.settings.tile_size = 1;
  const auto intersector = make_embree_intersector(scene);
  WhittedOptions options;
  options.max_depth = max_depth;
  options.min_contribution = scene.settings.min_contribution;
  WhittedIntegrator integrator(scene, *intersector, options);
  RenderStats stats;
  render_image(scene, *intersector, integrator, scene.settings, stats);
  MirrorRun run;
  run.ks = ks;
  run.max_depth = max_depth;
  run.paths = stats.rays.primary;
  run.mean_depth = double(stats.rays.secondary) / double(stats.rays.primary);
  run.seconds = stats.seconds;
  run.nonfinite = stats.rays.nonfinite_samples;
  return run;
}

}  // namespace durer::stability
