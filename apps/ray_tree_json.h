// The ray tree of `durer trace` as JSON.
#pragma once

#include <ostream>

#include <nlohmann/json.hpp>

#include "renderer/scene.h"
#include "renderer/ray_tree.h"

namespace durer {

// The tree as a JSON value, each node with its "children".
nlohmann::json ray_tree_to_json(const RayTreeNode& node, const Scene& scene);

// The same tree written compactly to `out`, node by node: the writer takes no C++ stack in
// proportion to the tree's depth (nlohmann's serializer recurses once per level).
void write_ray_tree_json(std::ostream& out, const RayTreeNode& node, const Scene& scene);

}  // namespace durer
