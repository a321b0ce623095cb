// Batch rendering: `durer batch MANIFEST` and `durer render a.nff b.json ...`.
//
// A manifest is a JSON object: {"defaults": {...}, "jobs": [{...}, ...]}. Each job names a
// "scene" and an "output" (or a list of outputs), and may override "width", "height" (or
// "resolution": [w, h]), "spp", "seed", "max_depth", "camera" ({"from", "at", "up", "fov"}),
// and render a frame range: "frames": [first, last] with an output pattern such as
// "out_{frame:04d}.exr" ({scene} is the scene's stem, {job} the job's name), optionally
// turning the camera about its target with "orbit": {"degrees": 360}. "defaults" holds the
// same keys for every job. Paths are relative to the manifest's folder.
//
// Each scene is loaded and its BVH built once, for all of its jobs, frames and cameras. A
// job that fails is reported and the batch goes on; the exit code is 1 at the end if any
// failed, with a summary of what failed and why.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "io/scene_loader.h"
#include "renderer/intersector.h"
#include "renderer/render_settings.h"
#include "renderer/scene.h"

namespace CLI {
class App;
}

namespace durer {

// What the command line contributes to every job.
struct BatchHooks {
  // The command line's setting overrides (--spp, --threads, ...), applied after the scene's
  // and the manifest's own: the command line wins, as it does for `durer render`.
  std::function<void(RenderSettings&)> apply_overrides;
  std::function<std::unique_ptr<Intersector>(const Scene&)> make_intersector;
  // How each scene is loaded (--environment): its effect on an image is in the fingerprint.
  SceneLoadOptions load_options;
  // Those overrides as text, part of every job's hash (so --resume re-renders after a change).
  std::string overrides_fingerprint;
  std::string version;
  bool half_float = false;
};

struct BatchArguments {
  std::string manifest;
  bool resume = false;
  std::string log_path;  // JSON lines, one per job; appended to
  // "I/N": only the jobs whose index i has i % N == I (0 <= I < N). "auto" (Slurm's array task)
  // or "auto/N" (also Kubernetes' JOB_COMPLETION_INDEX): this task's share of a split of the
  // jobs into runs of about equal estimated cost (apps/scale_out.h).
  std::string shard;
  std::string shard_costs;  // a previous run's --log: each job's wall_s as its cost under --shard auto
};

// Adds the `batch` subcommand to `app`; the caller adds the setting overrides to it.
CLI::App* add_batch_command(CLI::App& app, BatchArguments& arguments);

int run_batch(const BatchArguments& arguments, const BatchHooks& hooks);

// `durer render` with several scenes: one job each, outputs named by the scene's stem
// ("{scene}.exr" and "{scene}.png" unless `outputs` give patterns with {scene}).
int render_scenes(const std::vector<std::string>& scenes, const std::vector<std::string>& outputs,
                  const BatchHooks& hooks);

}  // namespace durer
