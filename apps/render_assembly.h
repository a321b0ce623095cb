// The one place a render is assembled: a loaded scene and the options of a command become the
// intersection backend, the integrator, the sample loop's film and the image's metadata
// (as pbrt-v4's RenderCPU does). `durer render` (one scene or many), `trace`, `batch`,
// `durer-bench` and `durer-mesh-bench` all go through it, so that the same scene and
// settings give the same bits, and the same metadata, whichever command renders them.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "io/image_output.h"
#include "renderer/embree/embree_intersector.h"
#include "renderer/film.h"
#include "renderer/integrator.h"
#include "renderer/intersector.h"
#include "renderer/ray_tree.h"
#include "renderer/sample_loop.h"
#include "renderer/scene.h"

namespace durer {

inline constexpr const char* kDurerVersion = "0.1.0";

// Which intersection backend traces the rays. Not a render setting: the image is the same up
// to the backends' float rounding, so it is not part of a job's hash.
struct BackendChoice {
  std::string backend = "embree";  // embree | naive
  std::string sphere_method;       // the naive backend's ray/sphere test; empty: its default
  std::string bvh_compact = "auto", bvh_quality = "auto";  // Embree's, chosen by size on auto
  // Embree's triangles: "auto" (watertight where a mesh bounds a medium), "watertight" (durer's
  // watertight test as user geometry) or "embree" (Embree's own robust triangles).
  std::string triangles = "auto";
  EmbreeBuildStats* build_stats = nullptr;  // filled in by an Embree build when set
};

// Builds the backend over the scene; the scene must outlive it and stay unchanged.
std::unique_ptr<Intersector> make_backend(const Scene& scene, const BackendChoice& choice);

// FNV-1a of a scene file's bytes, as the images record it (durer:scene_hash); for the
// embedded default scene (empty path), of its name and durer's version.
std::string scene_file_hash(const std::string& path);

// The files a scene was read from (Scene::input_files) with the FNV-1a hash of each one's
// contents, as one JSON object {"path": "hash", ...}: what durer:inputs records, so that a
// batch's --resume can tell that an included mesh or texture changed without loading the scene.
std::string input_files_record(const std::vector<std::string>& files);
// Whether every file of such a record still has the contents it had (false for a malformed
// record or a file that is gone).
bool input_files_unchanged(const std::string& record);

// What a render records about itself beside the settings: where its scene came from, and the
// batch's job, if any.
struct RenderProvenance {
  std::string scene;       // the scene's path as given ("<default scene>" for the embedded one)
  std::string scene_hash;  // scene_file_hash
  std::string job, job_hash;
  std::string frame;
  std::string inputs;      // input_files_record of the scene's files; empty: not recorded
  int threads = 0;         // the worker threads in use
};

// One render of `scene` as its settings and camera stand, on `backend`.
struct Render {
  Film image;
  Film sample_variance;  // only when asked for
  RenderStats stats;
  ImageMetadata metadata;
  bool spectral = false;
};

// Assembles the integrator the settings name (spectral where the scene needs it), runs the
// sample loop and fills in the metadata every output carries. The settings are the scene's
// own, or given (durer-bench renders one loaded scene at several sizes).
Render render_scene(const Scene& scene, const RenderSettings& settings, const Intersector& backend,
                    const RenderProvenance& provenance, const ProgressCallback& progress = {},
                    bool with_sample_variance = false);
inline Render render_scene(const Scene& scene, const Intersector& backend, const RenderProvenance& provenance,
                           const ProgressCallback& progress = {}, bool with_sample_variance = false) {
  return render_scene(scene, scene.settings, backend, provenance, progress, with_sample_variance);
}

// The metadata of a render (the keys every command writes): the settings, the backend, the
// integrator, timings and provenance.
ImageMetadata render_metadata(const RenderSettings& settings, const Intersector& backend, const RenderStats& stats,
                              const RenderProvenance& provenance, bool spectral);

// `durer trace`: the sample `sample` of pixel (x, y), exactly as render_scene traces it, with
// every ray it spawns recorded in `tree`. Returns its radiance; throws std::invalid_argument
// for a pixel or sample outside the image's, or a pixel the camera does not cover.
struct TracedSample {
  Rgb radiance;
  float film_x = 0, film_y = 0;
  RayCounters rays;
};
TracedSample trace_pixel_sample(const Scene& scene, const Intersector& backend, int x, int y, int sample,
                                RayTreeNode& tree);

}  // namespace durer
