#include "io/mikktspace.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <map>
#include <numeric>
#include <vector>

namespace durer {

namespace {

uint32_t bits(float f) {
  uint32_t u;
  std::memcpy(&u, &f, 4);
  return f == 0.0f ? 0u : u;  // −0 and +0 weld
}

// Union–find over the corners at one vertex.
struct Groups {
  std::vector<int> parent;
  explicit Groups(size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  int find(int i) {
    while (parent[size_t(i)] != i) i = parent[size_t(i)] = parent[size_t(parent[size_t(i)])];
    return i;
  }
  void join(int a, int b) { parent[size_t(find(a))] = find(b); }
};

// Above this many triangles at one vertex, connectivity is not checked pairwise (a fan of
// thousands would cost their square) and the vertex's triangles group by orientation alone.
constexpr size_t kMaxPairwiseValence = 64;

}  // namespace

void generate_mikktspace_tangents(TriangleMesh& mesh, int set) {
  const std::vector<float>& uvs = set == 0 ? mesh.uvs : mesh.extra_uv_sets.at(size_t(set - 1));
  const size_t vertices = mesh.positions.size();
  const size_t triangles = mesh.triangle_count();
  if (uvs.size() != 2 * vertices || triangles == 0) return;
  const bool smooth = mesh.normals.size() == vertices;

  // Weld: the same position, normal and coordinates are one vertex.
  std::vector<uint32_t> weld(vertices);
  {
    std::map<std::array<uint32_t, 8>, uint32_t> seen;
    for (size_t v = 0; v < vertices; ++v) {
      const Vec3& p = mesh.positions[v];
      const Vec3 n = smooth ? mesh.normals[v] : Vec3(0.0f);
      const std::array<uint32_t, 8> key = {bits(p.x), bits(p.y), bits(p.z), bits(n.x),
                                           bits(n.y), bits(n.z), bits(uvs[2 * v]), bits(uvs[2 * v + 1])};
      weld[v] = seen.emplace(key, uint32_t(v)).first->second;
    }
  }

  // Per triangle: the unit direction of ∂p/∂s, the orientation, and whether both exist.
  std::vector<Vec3> face_tangent(triangles, Vec3(0.0f)), face_normal(triangles, Vec3(0, 0, 1));
  std::vector<signed char> orientation(triangles, 1);
  std::vector<char> valid(triangles, 0);
  for (size_t f = 0; f < triangles; ++f) {
    const uint32_t* idx = &mesh.indices[3 * f];
    const Vec3 e1 = mesh.positions[idx[1]] - mesh.positions[idx[0]];
    const Vec3 e2 = mesh.positions[idx[2]] - mesh.positions[idx[0]];
    Vec3 ng = cross(e1, e2);
    const float ng_len = length(ng);
    ng = ng_len > 0 ? ng / ng_len : Vec3(0, 0, 1);
    if (smooth) {
      // The face normal on the side its vertex normals define as the front.
      const Vec3 ns = mesh.normals[idx[0]] + mesh.normals[idx[1]] + mesh.normals[idx[2]];
      if (dot(ns, ng) < 0) ng = -ng;
    }
    face_normal[f] = ng;
    // Coordinates with v = −t, so that v runs up the image as MikkTSpace's coordinates do.
    const float ds1 = uvs[2 * idx[1]] - uvs[2 * idx[0]], dv1 = -(uvs[2 * idx[1] + 1] - uvs[2 * idx[0] + 1]);
    const float ds2 = uvs[2 * idx[2]] - uvs[2 * idx[0]], dv2 = -(uvs[2 * idx[2] + 1] - uvs[2 * idx[0] + 1]);
    const float det = ds1 * dv2 - ds2 * dv1;
    if (!(std::fabs(det) > 0) || !(ng_len > 0)) continue;
    // ∂p/∂s and ∂p/∂v from the two edges (the inverse of the 2×2 coordinate matrix).
    const Vec3 dpds = (e1 * dv2 - e2 * dv1) / det;
    const Vec3 dpdv = (e2 * ds1 - e1 * ds2) / det;
    const float t_len = length(dpds);
    if (!(t_len > 0) || !std::isfinite(t_len)) continue;
    face_tangent[f] = dpds / t_len;
    orientation[f] = dot(cross(ng, dpds), dpdv) < 0 ? -1 : 1;
    valid[f] = 1;
  }

  // The corners at each welded vertex (compressed rows).
  std::vector<uint32_t> start(vertices + 1, 0), corners(3 * triangles);
  for (size_t c = 0; c < 3 * triangles; ++c) ++start[weld[mesh.indices[c]] + 1];
  for (size_t v = 0; v < vertices; ++v) start[v + 1] += start[v];
  {
    std::vector<uint32_t> fill(start.begin(), start.end() - 1);
    for (size_t c = 0; c < 3 * triangles; ++c) corners[fill[weld[mesh.indices[c]]]++] = uint32_t(c);
  }

  std::vector<uint32_t> corner_group(3 * triangles);  // a representative corner per group
  std::vector<Vec3> group_tangent(3 * triangles, Vec3(0.0f));
  for (size_t w = 0; w < vertices; ++w) {
    const uint32_t begin = start[w], end = start[w + 1];
    if (begin == end) continue;
    const size_t n = end - begin;
    Groups groups(n);
    const auto welded = [&](uint32_t corner, int k) { return weld[mesh.indices[3 * (corner / 3) + (corner % 3 + k) % 3]]; };
    for (size_t a = 0; a < n; ++a)
      for (size_t b = a + 1; b < n; ++b) {
        const uint32_t ca = corners[begin + a], cb = corners[begin + b];
        if (orientation[ca / 3] != orientation[cb / 3]) continue;
        bool joined = n > kMaxPairwiseValence;
        // An edge through w: the two triangles share one of their other welded vertices.
        for (int i = 1; i < 3 && !joined; ++i)
          for (int j = 1; j < 3 && !joined; ++j) joined = welded(ca, i) == welded(cb, j);
        if (joined) groups.join(int(a), int(b));
      }
    for (size_t a = 0; a < n; ++a) {
      const uint32_t c = corners[begin + a];
      const uint32_t rep = corners[begin + size_t(groups.find(int(a)))];
      corner_group[c] = rep;
      const size_t f = c / 3;
      if (!valid[f]) continue;
      const uint32_t* idx = &mesh.indices[3 * f];
      const int k = int(c % 3);
      const Vec3 nv = smooth ? mesh.normals[idx[k]] : face_normal[f];
      const auto in_plane = [&](const Vec3& d) {
        const Vec3 p = d - nv * dot(nv, d);
        const float len = length(p);
        return len > 0 ? p / len : Vec3(0.0f);
      };
      const Vec3 ea = in_plane(mesh.positions[idx[(k + 1) % 3]] - mesh.positions[idx[k]]);
      const Vec3 eb = in_plane(mesh.positions[idx[(k + 2) % 3]] - mesh.positions[idx[k]]);
      const float angle = std::acos(std::clamp(dot(ea, eb), -1.0f, 1.0f));
      group_tangent[rep] = group_tangent[rep] + in_plane(face_tangent[f]) * angle;
    }
  }

  // One vertex per (vertex, group): the first group keeps the vertex, others get copies.
  std::map<std::pair<uint32_t, uint32_t>, uint32_t> copy_of;
  std::vector<char> claimed(vertices, 0);
  std::vector<uint32_t> claimed_by(vertices, 0);
  mesh.tangents.assign(4 * vertices, 0.0f);
  const auto duplicate = [&](uint32_t v) {
    const uint32_t copy = uint32_t(mesh.positions.size());
    mesh.positions.push_back(mesh.positions[v]);
    if (!mesh.positions_end.empty()) mesh.positions_end.push_back(mesh.positions_end[v]);
    if (!mesh.normals.empty()) mesh.normals.push_back(mesh.normals[v]);
    const auto copy_floats = [&](std::vector<float>& values, size_t width) {
      if (values.empty()) return;
      for (size_t k = 0; k < width; ++k) values.push_back(values[width * v + k]);
    };
    copy_floats(mesh.uvs, 2);
    for (std::vector<float>& extra : mesh.extra_uv_sets) copy_floats(extra, 2);
    copy_floats(mesh.colors, 4);
    copy_floats(mesh.tangents, 4);
    return copy;
  };
  for (size_t c = 0; c < 3 * triangles; ++c) {
    const uint32_t v = mesh.indices[c];
    const uint32_t rep = corner_group[c];
    const size_t f = c / 3;
    Vec3 t = group_tangent[rep];
    const Vec3 nv = smooth ? mesh.normals[v] : face_normal[f];
    float len = length(t);
    if (!(len > 0) || !std::isfinite(len)) {
      // No valid triangle in the group: any tangent perpendicular to the normal.
      t = std::fabs(nv.x) < 0.9f ? cross(nv, Vec3(1, 0, 0)) : cross(nv, Vec3(0, 1, 0));
      len = length(t);
    }
    t = t / len;
    const float sign = float(orientation[rep / 3]);
    uint32_t target = v;
    if (!claimed[v]) {
      claimed[v] = 1;
      claimed_by[v] = rep;
    } else if (claimed_by[v] != rep) {
      const auto key = std::make_pair(v, rep);
      const auto found = copy_of.find(key);
      target = found != copy_of.end() ? found->second : copy_of.emplace(key, duplicate(v)).first->second;
      mesh.indices[c] = target;
    }
    float* out = &mesh.tangents[4 * size_t(target)];
    out[0] = t.x, out[1] = t.y, out[2] = t.z, out[3] = sign;
  }
}

}  // namespace durer
