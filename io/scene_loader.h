// Loads a scene by its file type, and the embedded default scene.
#pragma once

#include <string>
#include <vector>

#include "renderer/scene.h"

namespace durer {

struct SceneLoadOptions {
  // glTF extensions in extensionsRequired that the user accepts losing (`--ignore-extension`):
  // the file loads without them, with a warning, where it would otherwise be refused.
  std::vector<std::string> ignored_extensions;
};

// .nff, .json, .gltf/.glb, or a mesh (.ply, .obj) framed and lit by default; throws
// SceneError for unknown types and bad input.
Scene load_scene(const std::string& path, const SceneLoadOptions& options = {});

// What `durer render` renders without a scene: a sphereflake beside a glass and a mirror
// sphere on a floor, under three lights.
Scene default_scene();

}  // namespace durer
