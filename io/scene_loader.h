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
  // The environment of a scene that brings no light of its own (Scene::default_environment_up):
  // "studio" (renderer/studio_environment.h), "none", or the path of an equirectangular image.
  std::string default_environment = "studio";
};

// .nff, .json, .gltf/.glb, or a mesh (.ply, .obj) framed and lit by default; throws
// SceneError for unknown types and bad input. A glTF, PLY or OBJ file without lights (and a
// JSON scene that includes such a glTF file and names no lights, environment or background)
// is lit by the default rig of io/default_view.h and gets `options.default_environment` as
// its environment, its zenith along the file's up.
Scene load_scene(const std::string& path, const SceneLoadOptions& options = {});

// What load_scene does to such a scene: sets `scene.environment` from `choice` ("studio",
// "none" or an image's path). Does nothing to a scene with its own lights or environment.
void apply_default_environment(Scene& scene, const std::string& choice);

// What `durer render` renders without a scene: a sphereflake beside a glass and a mirror
// sphere on a floor, under three lights.
Scene default_scene();

}  // namespace durer
