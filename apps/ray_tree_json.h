// The ray tree of `durer trace` as JSON.
#pragma once

#include <nlohmann/json.hpp>

#include "renderer/scene.h"
#include "renderer/ray_tree.h"

namespace durer {

nlohmann::json ray_tree_to_json(const RayTreeNode& node, const Scene& scene);

}  // namespace durer
