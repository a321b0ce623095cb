#include "apps/ray_tree_json.h"

#include <utility>
#include <vector>

namespace durer {
namespace {
nlohmann::json vec(const Vec3& v) { return {v.x, v.y, v.z}; }
// Positions are printed in the scene file's coordinates, which the user wrote.
nlohmann::json position(const Vec3& p, const Scene& scene) {
  const auto q = scene.to_file(p);
  return {q[0], q[1], q[2]};
}

// One node's own fields, without its children.
nlohmann::json node_fields(const RayTreeNode& node, const Scene& scene) {
  nlohmann::json j;
  j["type"] = ray_kind_name(node.kind);
  j["depth"] = node.depth;
  j["origin"] = position(node.origin, scene);
  j["direction"] = vec(node.direction);
  j["weight"] = vec(node.weight);
  if (node.kind == RayKind::Shadow) {
    j["light"] = node.light;
    j["occluded"] = node.hit;
    j["light_contribution"] = vec(node.radiance);
    if (node.mis_weight >= 0) {
      j["mis_weight"] = node.mis_weight;
      j["contribution"] = vec(node.contribution);
    }
  } else {
    j["radiance"] = vec(node.radiance);
    // The path integrator's fields: how the ray was drawn, what it saw emitted, how it ended.
    if (node.pdf >= 0) j["pdf"] = node.pdf;
    if (node.lobe) j["lobe"] = node.lobe;
    if (node.mis_weight >= 0) {
      j["emission"] = vec(node.emission);
      j["mis_weight"] = node.mis_weight;
      j["contribution"] = vec(node.contribution);
      j["light"] = node.light >= 0 ? nlohmann::json(node.light) : nlohmann::json(nullptr);
    }
    if (node.survival_probability >= 0) j["survival_probability"] = node.survival_probability;
    if (node.terminated != PathEnd::None) j["terminated"] = path_end_name(node.terminated);
    if (node.hit && node.hit_light) {
      j["hit"] = {{"t", node.t},
                  {"point", position(node.point, scene)},
                  {"normal", vec(node.normal)},
                  {"shape", "light"},
                  {"light", node.light}};
    } else if (node.hit) {
      const auto& kind = scene.geometry_table()[node.primitive.geometry].kind;
      j["hit"] = {{"t", node.t},
                  {"point", position(node.point, scene)},
                  {"normal", vec(node.normal)},
                  {"shape", kind == GeometryKind::Triangles || kind == GeometryKind::Instance ? "triangle"
                                                            : (kind == GeometryKind::Spheres ? "sphere" : "cone")},
                  {"geometry", node.primitive.geometry},
                  {"primitive", node.primitive.primitive},
                  {"material", scene.materials[node.material].name}};
    } else {
      j["hit"] = nullptr;
    }
  }
  return j;
}
}  // namespace

nlohmann::json ray_tree_to_json(const RayTreeNode& node, const Scene& scene) {
  nlohmann::json root = node_fields(node, scene);
  std::vector<std::pair<const RayTreeNode*, nlohmann::json*>> pending{{&node, &root}};
  while (!pending.empty()) {
    const auto [n, j] = pending.back();
    pending.pop_back();
    if (n->children.empty()) continue;
    nlohmann::json& children = (*j)["children"] = nlohmann::json::array();
    for (const auto& c : n->children) children.push_back(node_fields(*c, scene));
    // The array is complete, so pointers to its elements stay valid while they are filled.
    for (size_t i = 0; i < n->children.size(); ++i) pending.push_back({n->children[i].get(), &children[i]});
  }
  return root;
}

void write_ray_tree_json(std::ostream& out, const RayTreeNode& node, const Scene& scene) {
  struct Open {
    const RayTreeNode* node;
    size_t next_child;
  };
  std::vector<Open> open;
  auto begin = [&](const RayTreeNode& n) {
    std::string fields = node_fields(n, scene).dump();
    if (n.children.empty()) {
      out << fields;
      return;
    }
    fields.pop_back();  // the closing brace: the children follow
    out << fields << ",\"children\":[";
    open.push_back({&n, 0});
  };
  begin(node);
  while (!open.empty()) {
    Open& top = open.back();
    if (top.next_child < top.node->children.size()) {
      if (top.next_child > 0) out << ',';
      const RayTreeNode& child = *top.node->children[top.next_child++];
      begin(child);  // may grow `open`: `top` is not used after it
    } else {
      out << "]}";
      open.pop_back();
    }
  }
}

}  // namespace durer
