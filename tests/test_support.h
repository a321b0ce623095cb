// Helpers shared by the test suites: where the data lives, tiny scenes, running the CLI.
#pragma once

#include <string>

#include "renderer/film.h"
#include "renderer/scene.h"

namespace durer::testing {

// tests/data in the source tree: the Khronos glTF models (gltf/) and the peer references.
std::string test_data_dir();
// The SPD scenes, unpacked from tests/data/spd.tar.gz into the build tree.
std::string spd_dir();
// The path of SPD scene `name` (e.g. "balls.nff"); throws std::runtime_error if it is not there.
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
// How the file system fails durer's writes in run_durer_on_a_full_disk, as a full disk does.
struct DiskFaults {
  // > 0: no file may grow past this many bytes (RLIMIT_FSIZE, which binds root too). SIGXFSZ
  // is ignored, so a write past the limit fails with EFBIG, as one on a full disk fails with
  // ENOSPC: part of the bytes go in, then write() fails.
  unsigned long max_file_bytes = 0;
  // Every write() succeeds and fsync() of a file fails with ENOSPC, as on a file system that
  // allocates blocks only at write-back (tests/fsync_failure_shim.cpp, through LD_PRELOAD).
  bool fsync_fails = false;
};
CommandResult run_durer_on_a_full_disk(const std::string& arguments, const DiskFaults& faults);

// A fresh empty folder under the system's temp folder.
std::string temporary_folder(const std::string& tag);

}  // namespace durer::testing
