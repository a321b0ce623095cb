#include "renderer/embree/embree_intersector.h"
#include "tests/test_support.h"

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <random>

#include "renderer/intersector.h"
#include "renderer/sample_loop.h"
#include "renderer/threading.h"
#include "shading/whitted_integrator.h"

namespace fs = std::filesystem;

namespace durer::testing {

std::string shared_dir() {
  if (const char* env = std::getenv("DURER_SHARED_DIR"); env && *env) return env;
  for (fs::path dir = fs::path(DURER_SOURCE_DIR); !dir.empty() && dir != dir.root_path(); dir = dir.parent_path()) {
    if (fs::is_directory(dir / "shared" / "spd")) return (dir / "shared").string();
    if (fs::is_directory(dir.parent_path() / "shared" / "spd")) return (dir.parent_path() / "shared").string();
  }
  return "";
}

std::string spd_scene(const std::string& name) {
  const std::string dir = shared_dir();
  if (dir.empty()) return "";
  const fs::path p = fs::path(dir) / "spd" / name;
  return fs::exists(p) ? p.string() : "";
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

std::string temporary_folder(const std::string& tag) {
  std::random_device rd;
  const fs::path dir = fs::temp_directory_path() / ("durer-test-" + tag + "-" + std::to_string(rd()));
  fs::create_directories(dir);
  return dir.string();
}

}  // namespace durer::testing
