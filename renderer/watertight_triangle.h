// The watertight ray/triangle test, shared by the Embree backend's watertight mode
// (EmbreeOptions::watertight_triangles) and the stability study.
#pragma once

#include <algorithm>
#include <utility>

#include "renderer/vector.h"

namespace durer {

// The watertight ray/triangle test of Woop, Benthin and Wald, "Watertight Ray/Triangle
// Intersection", JCGT 2(1), 2013, without back-face culling: the vertices are translated to
// the ray origin and sheared so that the ray runs along +z; the 2D edge functions U, V, W of
// the projected vertices then decide inside/outside, and where one is exactly zero it is
// recomputed in double. Each projected vertex is computed once per triangle from the
// vertex alone, so triangles that share an edge or a vertex evaluate it identically: no
// ray passes between them.
// Reports t and the barycentrics (u, v) of p1 and p2, Embree's convention.
inline bool intersect_triangle_watertight(const Vec3& origin, const Vec3& direction, const Vec3& p0, const Vec3& p1,
                                          const Vec3& p2, float t_min, float t_max, float& t, float& bu, float& bv) {
  // The ray's dominant axis becomes z; swapping x and y when it points down keeps the winding.
  const Vec3 ad = abs(direction);
  const int kz = ad.x > ad.y ? (ad.x > ad.z ? 0 : 2) : (ad.y > ad.z ? 1 : 2);
  int kx = (kz + 1) % 3, ky = (kx + 1) % 3;
  if (direction[kz] < 0) std::swap(kx, ky);
  const float sx = direction[kx] / direction[kz], sy = direction[ky] / direction[kz], sz = 1.0f / direction[kz];
  const Vec3 a = p0 - origin, b = p1 - origin, c = p2 - origin;
  const float ax = a[kx] - sx * a[kz], ay = a[ky] - sy * a[kz];
  const float bx = b[kx] - sx * b[kz], by = b[ky] - sy * b[kz];
  const float cx = c[kx] - sx * c[kz], cy = c[ky] - sy * c[kz];
  float u = cx * by - cy * bx, v = ax * cy - ay * cx, w = bx * ay - by * ax;
  if (u == 0 || v == 0 || w == 0) {
    u = float(double(cx) * double(by) - double(cy) * double(bx));
    v = float(double(ax) * double(cy) - double(ay) * double(cx));
    w = float(double(bx) * double(ay) - double(by) * double(ax));
  }
  if ((u < 0 || v < 0 || w < 0) && (u > 0 || v > 0 || w > 0)) return false;
  const float det = u + v + w;
  if (det == 0) return false;
  const float tt = (u * (sz * a[kz]) + v * (sz * b[kz]) + w * (sz * c[kz])) / det;
  if (!(tt > t_min && tt < t_max)) return false;
  t = tt;
  bu = v / det;
  bv = w / det;
  return true;
}

inline bool intersect_triangle_watertight(const Vec3& origin, const Vec3& direction, const Vec3& p0, const Vec3& p1,
                                          const Vec3& p2, float t_min, float t_max, float& t) {
  float u, v;
  return intersect_triangle_watertight(origin, direction, p0, p1, p2, t_min, t_max, t, u, v);
}

}  // namespace durer
