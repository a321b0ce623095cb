// Helpers shared by the test suites: where the data lives, tiny scenes, running the CLI.
#pragma once

#include <string>

#include "renderer/film.h"
#include "renderer/scene.h"

namespace durer::testing {

// ../shared next to the checkout (or $DURER_SHARED_DIR); empty if absent.
std::string shared_dir();
// A file under shared/spd, or empty if the shared data is absent.
std::string spd_scene(const std::string& name);

// Renders with the Embree backend and the Whitted integrator.
Film render_with_embree(const Scene& scene, int threads = 0);

struct CommandResult {
  int exit_code;
  std::string output;  // stdout and stderr together
};
// Runs the durer executable with `arguments` (a shell-quoted string).
CommandResult run_durer(const std::string& arguments);
// The same after the shell command `prefix` (e.g. "cd folder && ").
CommandResult run_durer_in(const std::string& prefix, const std::string& arguments);
// The same, with only its standard output in `output` (stderr discarded).
CommandResult run_durer_stdout(const std::string& arguments);

// A fresh empty folder under the system's temp folder.
std::string temporary_folder(const std::string& tag);

}  // namespace durer::testing
