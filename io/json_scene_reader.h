// durer's own JSON scene format, for what NFF cannot say (docs/scene-formats.md).
#pragma once

#include <string>

#include "renderer/scene.h"

namespace durer {

// Throws SceneError: with the line for syntax errors, with the JSON path for bad values.
Scene read_json_scene(const std::string& text, const std::string& source_name);
Scene read_json_scene_file(const std::string& path);

}  // namespace durer
