// Watertightness: rays aimed exactly at the shared edges and vertices of a closed mesh, from
// outside (in front of every triangle there) and from inside (behind them). In exact
// arithmetic each such ray hits the mesh at the point it is aimed at; a ray that finds no
// hit up to there has passed through a crack between triangles. Möller–Trumbore can let
// such rays through; the watertight test of Woop, Benthin and Wald (JCGT 2013) and Embree's
// RTC_SCENE_FLAG_ROBUST mode should not.
#pragma once

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <memory>
#include <string>
#include <unordered_map>
#include <vector>

#include "renderer/watertight_triangle.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "renderer/intersector.h"
#include "renderer/naive/naive_intersector.h"
#include "renderer/random.h"
#include "renderer/scene.h"

namespace durer::stability {

// The shared edges and vertices of a mesh that a ray can be aimed at: edges with exactly two
// non-degenerate triangles that traverse them in opposite directions (manifold, consistently
// oriented), and vertices all of whose edges are such edges.
struct MeshTopology {
  struct Edge {
    uint32_t a, b;
    uint32_t triangles[2];
  };
  std::vector<Edge> edges;
  std::vector<uint32_t> vertices;       // usable vertices
  std::vector<uint32_t> fan_offsets;    // vertices[i]'s triangles: fan[fan_offsets[i] .. fan_offsets[i+1])
  std::vector<uint32_t> fan;
  std::vector<uint32_t> incident_offsets;  // every vertex v's triangles: incident[incident_offsets[v] .. [v+1])
  std::vector<uint32_t> incident;
  std::vector<Vec3> face_normals;       // unit, per triangle
  size_t skipped_edges = 0;             // boundary, non-manifold or inconsistently oriented
  float extent = 1;                     // a quarter of the bounding box's diagonal
  float magnitude = 1;                  // largest coordinate
};

inline MeshTopology mesh_topology(const TriangleMesh& mesh) {
  MeshTopology topo;
  const Bounds3 bounds = mesh.bounds();
  topo.extent = 0.25f * length(bounds.diagonal());
  topo.magnitude = std::max(max_abs_component(bounds.lower), max_abs_component(bounds.upper));
  const size_t n = mesh.triangle_count();
  topo.face_normals.resize(n);
  std::vector<bool> degenerate(n);
  for (size_t t = 0; t < n; ++t) {
    const Vec3& p0 = mesh.positions[mesh.indices[3 * t]];
    const Vec3 c = cross(mesh.positions[mesh.indices[3 * t + 1]] - p0, mesh.positions[mesh.indices[3 * t + 2]] - p0);
    const float l = length(c);
    degenerate[t] = !(l > 0);
    topo.face_normals[t] = degenerate[t] ? Vec3(0.0f) : c / l;
  }
  // Directed edge (a -> b) to the triangles that traverse it that way.
  struct Uses {
    uint32_t forward = 0, backward = 0;  // a < b: traversed a->b, b->a
    uint32_t tri_forward = 0, tri_backward = 0;
    bool bad = false;
  };
  std::unordered_map<uint64_t, Uses> uses;
  uses.reserve(n * 2);
  for (size_t t = 0; t < n; ++t) {
    for (int k = 0; k < 3; ++k) {
      const uint32_t a = mesh.indices[3 * t + k], b = mesh.indices[3 * t + (k + 1) % 3];
      Uses& u = uses[(uint64_t(std::min(a, b)) << 32) | std::max(a, b)];
      if (degenerate[t] || a == b) u.bad = true;
      if (a < b) {
        ++u.forward;
        u.tri_forward = uint32_t(t);
      } else {
        ++u.backward;
        u.tri_backward = uint32_t(t);
      }
    }
  }
  std::vector<bool> vertex_ok(mesh.positions.size(), true);
  std::vector<uint32_t> incident(mesh.positions.size(), 0);
  for (const auto& [key, u] : uses) {
    const uint32_t a = uint32_t(key >> 32), b = uint32_t(key & 0xffffffffu);
    if (u.bad || u.forward != 1 || u.backward != 1) {
      ++topo.skipped_edges;
      vertex_ok[a] = vertex_ok[b] = false;
      continue;
    }
    topo.edges.push_back({a, b, {u.tri_forward, u.tri_backward}});
  }
  for (size_t t = 0; t < n; ++t)
    for (int k = 0; k < 3; ++k) ++incident[mesh.indices[3 * t + k]];
  std::vector<int64_t> slot(mesh.positions.size(), -1);
  topo.fan_offsets.push_back(0);
  for (uint32_t v = 0; v < mesh.positions.size(); ++v) {
    if (!vertex_ok[v] || incident[v] < 3) continue;
    slot[v] = int64_t(topo.vertices.size());
    topo.vertices.push_back(v);
    topo.fan_offsets.push_back(topo.fan_offsets.back() + incident[v]);
  }
  topo.fan.resize(topo.fan_offsets.back());
  std::vector<uint32_t> filled(topo.vertices.size(), 0);
  for (size_t t = 0; t < n; ++t)
    for (int k = 0; k < 3; ++k) {
      const int64_t s = slot[mesh.indices[3 * t + k]];
      if (s >= 0) topo.fan[topo.fan_offsets[size_t(s)] + filled[size_t(s)]++] = uint32_t(t);
    }
  topo.incident_offsets.assign(mesh.positions.size() + 1, 0);
  for (size_t v = 0; v < mesh.positions.size(); ++v)
    topo.incident_offsets[v + 1] = topo.incident_offsets[v] + incident[v];
  topo.incident.resize(topo.incident_offsets.back());
  std::vector<uint32_t> next(topo.incident_offsets.begin(), topo.incident_offsets.end() - 1);
  for (size_t t = 0; t < n; ++t)
    for (int k = 0; k < 3; ++k) topo.incident[next[mesh.indices[3 * t + k]]++] = uint32_t(t);
  // Keep the edges in a fixed order, whatever the hash map's.
  std::sort(topo.edges.begin(), topo.edges.end(), [](const MeshTopology::Edge& x, const MeshTopology::Edge& y) {
    return x.a != y.a ? x.a < y.a : x.b < y.b;
  });
  return topo;
}

enum class AimSide { Outside, Inside };
enum class AimTarget { Edge, Vertex };

inline const char* aim_name(AimSide side, AimTarget target) {
  if (side == AimSide::Outside) return target == AimTarget::Edge ? "outside, at edges" : "outside, at vertices";
  return target == AimTarget::Edge ? "inside, at edges" : "inside, at vertices";
}

// One ray aimed at a point of an edge or at a vertex, and the triangles that meet there.
struct AimedRay {
  Ray ray;
  int fan_size = 0;
  const uint32_t* fan() const { return vertex_fan ? vertex_fan : edge_triangles; }
  const uint32_t* vertex_fan = nullptr;  // into MeshTopology::fan, for a vertex
  uint32_t edge_triangles[2] = {0, 0};   // for an edge
};

// Ray number `index` of a category: a random edge (a random point along it, 5–95%) or
// vertex; an origin in front of every triangle there (outside) or behind every one
// (inside), at least ~3° off each plane, at a distance log-uniform between the local edge
// length and the mesh's extent; the direction is normalize(target - origin) in float, so
// the ray passes within rounding of the target. t_max ends just past the target (1e-3 of
// the distance plus 1e-5 of the coordinates, more than the rounding of a hit there), so a
// hit beyond a crack does not hide it. Other parts of the mesh in the way only add hits:
// a ray with no hit up to t_max has gone through the surface at its target.
inline bool aim_ray(const TriangleMesh& mesh, const MeshTopology& topo, AimSide side, AimTarget target_kind,
                    uint64_t seed, uint64_t index, AimedRay& out) {
  Pcg32 rng(seed ^ (uint64_t(side) << 1 | uint64_t(target_kind)), index);
  Vec3 target;
  float length_scale;
  if (target_kind == AimTarget::Edge) {
    if (topo.edges.empty()) return false;
    const MeshTopology::Edge& e = topo.edges[rng.next_u32() % topo.edges.size()];
    const Vec3 &a = mesh.positions[e.a], &b = mesh.positions[e.b];
    const float s = 0.05f + 0.9f * rng.next_float();
    target = a + (b - a) * s;
    length_scale = length(b - a);
    out.edge_triangles[0] = e.triangles[0];
    out.edge_triangles[1] = e.triangles[1];
    out.vertex_fan = nullptr;
    out.fan_size = 2;
  } else {
    if (topo.vertices.empty()) return false;
    const size_t i = rng.next_u32() % topo.vertices.size();
    target = mesh.positions[topo.vertices[i]];
    out.vertex_fan = &topo.fan[topo.fan_offsets[i]];
    out.fan_size = int(topo.fan_offsets[i + 1] - topo.fan_offsets[i]);
    float sum = 0;
    for (int k = 0; k < out.fan_size; ++k) {
      const uint32_t* idx = &mesh.indices[3 * size_t(out.fan()[k])];
      for (int j = 0; j < 3; ++j) sum += length(mesh.positions[idx[j]] - target);
    }
    length_scale = sum / float(2 * out.fan_size);  // two of each triangle's corners are away from the vertex
  }
  Vec3 mean_normal(0.0f);
  for (int k = 0; k < out.fan_size; ++k) mean_normal += topo.face_normals[out.fan()[k]];
  if (!(length(mean_normal) > 0)) return false;
  mean_normal = normalize(mean_normal);
  for (int attempt = 0; attempt < 16; ++attempt) {
    Vec3 jitter;
    do {
      jitter = Vec3(rng.next_float() * 2 - 1, rng.next_float() * 2 - 1, rng.next_float() * 2 - 1);
    } while (length_squared(jitter) > 1);
    const Vec3 away = normalize(mean_normal + jitter * 0.6f);
    bool clear = true;
    for (int k = 0; k < out.fan_size && clear; ++k) clear = dot(away, topo.face_normals[out.fan()[k]]) > 0.05f;
    if (!clear) continue;
    const float near = std::min(length_scale, topo.extent);
    const float h = near * std::pow(topo.extent / near, rng.next_float());
    const Vec3 origin = side == AimSide::Outside ? target + away * h : target - away * h;
    const Vec3 to_target = target - origin;
    const float distance = length(to_target);
    out.ray = Ray();
    out.ray.origin = origin;
    out.ray.direction = to_target / distance;
    out.ray.t_min = 0;
    out.ray.t_max = distance * (1.0f + 1e-3f) + 1e-5f * topo.magnitude;
    return true;
  }
  return false;
}

// The triangles around the target: every triangle that shares a vertex with one that meets
// there. Triangles farther away cannot catch a ray that passes within rounding of the
// target before it gets there (it starts in front of, or behind, all of them locally); the
// ring is needed because a sliver brings its third edge within rounding of the target too,
// and the ray may leave through that edge into the next triangle.
inline void triangles_around(const TriangleMesh& mesh, const MeshTopology& topo, const AimedRay& aimed,
                             std::vector<uint32_t>& out) {
  out.clear();
  for (int k = 0; k < aimed.fan_size; ++k)
    for (int j = 0; j < 3; ++j) {
      const uint32_t v = mesh.indices[3 * size_t(aimed.fan()[k]) + j];
      out.insert(out.end(), topo.incident.begin() + topo.incident_offsets[v],
                 topo.incident.begin() + topo.incident_offsets[v + 1]);
    }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
}

// Möller–Trumbore (durer's naive backend's test) on `triangles`, at a few dozen tests per ray
// where the naive backend would test the whole mesh.
inline bool moller_trumbore_hits(const TriangleMesh& mesh, const Ray& ray, const std::vector<uint32_t>& triangles) {
  for (uint32_t tri : triangles) {
    const uint32_t* idx = &mesh.indices[3 * size_t(tri)];
    float t, u, v;
    if (intersect_triangle_moller_trumbore(ray.origin, ray.direction, mesh.positions[idx[0]], mesh.positions[idx[1]],
                                           mesh.positions[idx[2]], ray.t_min, ray.t_max, t, u, v))
      return true;
  }
  return false;
}

// The same with the watertight test.
inline bool watertight_hits(const TriangleMesh& mesh, const Ray& ray, const std::vector<uint32_t>& triangles) {
  for (uint32_t tri : triangles) {
    const uint32_t* idx = &mesh.indices[3 * size_t(tri)];
    float t;
    if (intersect_triangle_watertight(ray.origin, ray.direction, mesh.positions[idx[0]], mesh.positions[idx[1]],
                                      mesh.positions[idx[2]], ray.t_min, ray.t_max, t))
      return true;
  }
  return false;
}

enum class WatertightMethod { MollerTrumbore, Watertight, EmbreeDefault, EmbreeRobust, EmbreeWatertight };

inline const char* watertight_method_name(WatertightMethod m) {
  switch (m) {
    case WatertightMethod::MollerTrumbore:
      return "naive Moller-Trumbore";
    case WatertightMethod::Watertight:
      return "Woop et al. watertight";
    case WatertightMethod::EmbreeDefault:
      return "Embree default";
    case WatertightMethod::EmbreeRobust:
      return "Embree robust (--triangles embree)";
    case WatertightMethod::EmbreeWatertight:
      return "Embree + watertight triangles (durer's default for meshes that bound a medium)";
  }
  return "?";
}

struct LeakCount {
  uint64_t rays = 0;
  uint64_t leaks = 0;
  double seconds = 0;
};

// A scene holding only `mesh`, for the Embree backends.
inline Scene mesh_scene(const TriangleMesh& mesh) {
  Scene scene;
  scene.materials.push_back(Material{});
  scene.meshes.push_back(mesh);
  scene.finalize();
  return scene;
}

// Traces `rays` rays of one category with `method` and counts those that pass through. The
// rays are a pure function of (seed, index), so every method sees the same ones. Runs on
// TBB's workers; the caller sets up TracingThreads. `intersector` is needed for Embree.
inline LeakCount count_leaks(const TriangleMesh& mesh, const MeshTopology& topo, WatertightMethod method,
                             const Intersector* intersector, AimSide side, AimTarget target, uint64_t rays,
                             uint64_t seed = 7) {
  std::atomic<uint64_t> traced{0}, leaks{0};
  const auto start = std::chrono::steady_clock::now();
  tbb::parallel_for(tbb::blocked_range<uint64_t>(0, rays, 4096), [&](const tbb::blocked_range<uint64_t>& range) {
    uint64_t local_traced = 0, local_leaks = 0;
    AimedRay aimed;
    Hit hit;
    std::vector<uint32_t> around;
    for (uint64_t i = range.begin(); i != range.end(); ++i) {
      if (!aim_ray(mesh, topo, side, target, seed, i, aimed)) continue;
      ++local_traced;
      bool caught;
      if (method == WatertightMethod::EmbreeDefault || method == WatertightMethod::EmbreeRobust ||
          method == WatertightMethod::EmbreeWatertight) {
        caught = intersector->intersect(aimed.ray, hit);
      } else {
        triangles_around(mesh, topo, aimed, around);
        caught = method == WatertightMethod::MollerTrumbore ? moller_trumbore_hits(mesh, aimed.ray, around)
                                                            : watertight_hits(mesh, aimed.ray, around);
      }
      if (!caught) ++local_leaks;
    }
    traced += local_traced;
    leaks += local_leaks;
  });
  LeakCount result;
  result.rays = traced;
  result.leaks = leaks;
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace durer::stability
