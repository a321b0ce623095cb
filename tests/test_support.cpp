#include "renderer/embree/embree_intersector.h"
#include "tests/test_support.h"

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <random>
#include <stdexcept>
#include <string>

#include "renderer/intersector.h"
#include "renderer/sample_loop.h"
#include "renderer/threading.h"
#include "shading/whitted_integrator.h"

namespace fs = std::filesystem;

namespace durer::testing {

std::string test_data_dir() { return DURER_TEST_DATA_DIR; }

std::string spd_dir() { return DURER_TEST_SPD_DIR; }

std::string spd_scene(const std::string& name) {
  const fs::path p = fs::path(spd_dir()) / name;
  if (!fs::exists(p)) throw std::runtime_error(p.string() + " is missing: CMake unpacks it from tests/data/spd.tar.gz");
  return p.string();
}

Film render_with_embree(const Scene& scene, int threads) {
  TracingThreads tracing(threads);
  const auto intersector = make_embree_intersector(scene);
  WhittedIntegrator integrator(scene, *intersector, WhittedOptions::from(scene.settings));
  RenderStats stats;
  return render_image(scene, *intersector, integrator, scene.settings, stats);
}

namespace {
CommandResult run_command(const std::string& command) {
  CommandResult result{-1, ""};
  FILE* pipe = popen(command.c_str(), "r");
  if (!pipe) return result;
  std::array<char, 4096> buffer;
  size_t n;
  while ((n = fread(buffer.data(), 1, buffer.size(), pipe)) > 0) result.output.append(buffer.data(), n);
  const int status = pclose(pipe);
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return result;
}
}  // namespace

CommandResult run_durer(const std::string& arguments) {
  return run_command(std::string("'") + DURER_BINARY + "' " + arguments + " 2>&1");
}

CommandResult run_durer_in(const std::string& prefix, const std::string& arguments) {
  return run_command(prefix + "'" + DURER_BINARY + "' " + arguments + " 2>&1");
}

CommandResult run_durer_stdout(const std::string& arguments) {
  return run_command(std::string("'") + DURER_BINARY + "' " + arguments + " 2>/dev/null");
}

CommandResult run_durer_on_a_full_disk(const std::string& arguments, const DiskFaults& faults) {
  const std::string command = std::string("'") + DURER_BINARY + "' " + arguments;
  CommandResult result{-1, ""};
  int out[2];
  if (pipe(out) != 0) return result;
  const pid_t child = fork();
  if (child < 0) return result;
  if (child == 0) {
    std::signal(SIGXFSZ, SIG_IGN);  // inherited through exec
    dup2(out[1], STDOUT_FILENO);
    dup2(out[1], STDERR_FILENO);
    close(out[0]);
    close(out[1]);
    if (faults.fsync_fails) {
      setenv("LD_PRELOAD", DURER_FSYNC_FAILURE_SHIM, 1);
      setenv("DURER_FAIL_FSYNC", "1", 1);
      // A sanitizer build wants its runtime first among the preloaded libraries.
      const char* asan = std::getenv("ASAN_OPTIONS");
      setenv("ASAN_OPTIONS", (std::string(asan ? asan : "") + ":verify_asan_link_order=0").c_str(), 1);
    }
    const struct rlimit limit = {rlim_t(faults.max_file_bytes), rlim_t(faults.max_file_bytes)};
    if (faults.max_file_bytes > 0 && setrlimit(RLIMIT_FSIZE, &limit) != 0) _exit(127);
    execl("/bin/sh", "sh", "-c", command.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  close(out[1]);
  std::array<char, 4096> buffer;
  ssize_t n;
  while ((n = read(out[0], buffer.data(), buffer.size())) != 0) {
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) break;
    result.output.append(buffer.data(), size_t(n));
  }
  close(out[0]);
  int status = 0;
  waitpid(child, &status, 0);
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return result;
}

std::string temporary_folder(const std::string& tag) {
  std::random_device rd;
  const fs::path dir = fs::temp_directory_path() / ("durer-test-" + tag + "-" + std::to_string(rd()));
  fs::create_directories(dir);
  return dir.string();
}

}  // namespace durer::testing
