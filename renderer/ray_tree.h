// The tree of rays one pixel sample spawns, recorded for `durer trace`.
#pragma once

#include <algorithm>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "renderer/ray.h"

namespace durer {

enum class RayKind { Primary, Shadow, Reflection, Refraction };

inline const char* ray_kind_name(RayKind kind) {
  switch (kind) {
    case RayKind::Primary: return "primary";
    case RayKind::Shadow: return "shadow";
    case RayKind::Reflection: return "reflection";
    case RayKind::Refraction: return "refraction";
  }
  return "?";
}

struct RayTreeNode {
  RayKind kind = RayKind::Primary;
  Vec3 origin, direction;
  int depth = 0;
  Rgb weight{1, 1, 1};  // the throughput this ray's radiance has in the pixel
  bool hit = false;     // for shadow rays: occluded
  float t = 0;
  Vec3 point, normal;
  PrimitiveRef primitive;
  uint32_t material = 0;
  int light = -1;       // shadow rays: which light
  Rgb radiance{0, 0, 0};  // what the ray returned (for shadow rays: the light it let through)
  std::vector<std::unique_ptr<RayTreeNode>> children;

  RayTreeNode() = default;
  RayTreeNode(const RayTreeNode&) = delete;
  RayTreeNode& operator=(const RayTreeNode&) = delete;
  // Frees the descendants from a list rather than by nested destructors, so that a path as
  // deep as the depth limit takes no C++ stack in proportion to its depth.
  ~RayTreeNode() {
    std::vector<std::unique_ptr<RayTreeNode>> pending = std::move(children);
    while (!pending.empty()) {
      std::unique_ptr<RayTreeNode> node = std::move(pending.back());
      pending.pop_back();
      for (auto& child : node->children) pending.push_back(std::move(child));
      node->children.clear();
    }
  }

  // The number of rays on the longest path from this node down (1: no children).
  int height() const {
    int deepest = 0;
    std::vector<std::pair<const RayTreeNode*, int>> pending{{this, 1}};
    while (!pending.empty()) {
      const auto [node, level] = pending.back();
      pending.pop_back();
      deepest = std::max(deepest, level);
      for (const auto& child : node->children) pending.push_back({child.get(), level + 1});
    }
    return deepest;
  }

  RayTreeNode* add_child(RayKind child_kind) {
    children.push_back(std::make_unique<RayTreeNode>());
    children.back()->kind = child_kind;
    children.back()->depth = depth + 1;
    return children.back().get();
  }
};

}  // namespace durer
