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

// Why a path integrator's path ended at this ray (RayKind::Primary, Reflection or Refraction);
// None for every other ray and for Whitted's trees, whose branches are not paths.
enum class PathEnd {
  None,
  Escaped,   // it hit nothing: the environment or the background is all it sees
  Light,     // it hit a quad, disk or sphere light, which is opaque and does not reflect
  Absorbed,  // the BSDF sent no light on (no sample, a zero weight, or the wrong side)
  MaxDepth,  // its hit was the last scattering event max_depth allows
  Roulette,  // Russian roulette ended the path at its hit
};

inline const char* path_end_name(PathEnd end) {
  switch (end) {
    case PathEnd::None: return "none";
    case PathEnd::Escaped: return "escaped";
    case PathEnd::Light: return "light";
    case PathEnd::Absorbed: return "absorbed";
    case PathEnd::MaxDepth: return "max_depth";
    case PathEnd::Roulette: return "roulette";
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
  int light = -1;       // shadow rays: which light; path rays: the light whose emission they saw
  Rgb radiance{0, 0, 0};  // what the ray returned (for shadow rays: the light it let through)

  // Recorded by the path integrator only (negative or unset: not recorded).
  bool hit_light = false;  // the hit (t, point, normal) is on light `light`'s own surface
  // Path rays: the emitted radiance the ray picked up where it ended (an emitter, the
  // environment or the background), already times `mis_weight`, the power-heuristic weight
  // against light sampling. Shadow rays: the MIS weight of their light sample.
  Rgb emission{0, 0, 0};
  float mis_weight = -1.0f;
  // What that emission (path rays) or the light let through (shadow rays) added to the pixel:
  // weight × emission or weight × radiance, taken per wavelength before the conversion to RGB,
  // so that the contributions of a tree add up to its root's radiance at sampled wavelengths
  // too (a product of two RGB estimates of four lanes is not the RGB of their product).
  Rgb contribution{0, 0, 0};
  // Scattered rays: the pdf with which the BSDF drew the direction (per steradian; for a
  // delta lobe the probability of choosing it) and the lobe drawn.
  float pdf = -1.0f;
  const char* lobe = nullptr;
  PathEnd terminated = PathEnd::None;
  // Russian roulette was played at this ray's hit: the probability the path went on (the next
  // ray's weight is divided by it), or, where terminated is Roulette, had of going on.
  float survival_probability = -1.0f;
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
