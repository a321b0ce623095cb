// `durer validate SCENE...`: each scene read by durer's own readers, with every check a render
// makes before it traces (no BVH is built), and one line of verdict per file.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "io/scene_loader.h"
#include "renderer/scene.h"

namespace durer {

struct ValidateCommandArguments {
  std::vector<std::string> scenes;
  SceneLoadOptions load_options;
};

CLI::App* add_validate_command(CLI::App& app, ValidateCommandArguments& arguments);

// A line of counts for a scene that loaded ("3 spheres, 1 mesh of 12 triangles; 2 lights; 4 materials").
std::string scene_summary(const Scene& scene);

// Prints "FILE: ok: SUMMARY" or the reader's one-line error (which names the file and the key)
// for each scene, on standard output. `render_checks` throws what a render would refuse in a
// scene the readers took (the rules durer render applies to its settings and camera; the
// camera's own, camera_error, are checked here too). Returns 0
// when every scene is valid, 1 otherwise.
int run_validate_command(const ValidateCommandArguments& arguments,
                         const std::function<void(Scene&)>& render_checks);

}  // namespace durer
