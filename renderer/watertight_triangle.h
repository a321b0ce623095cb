// The watertight ray/triangle test, shared by the Embree backend's watertight mode
// (EmbreeOptions::watertight_triangles) and the stability study.
#pragma once

#include <algorithm>
#include <utility>

#include <emmintrin.h>  // SSE2, part of x86-64

#include "renderer/vector.h"

namespace durer {

// The per-ray part of the watertight test of Woop, Benthin and Wald, "Watertight
// Ray/Triangle Intersection", JCGT 2(1), 2013: the ray's dominant axis becomes z (swapping
// x and y when it points down keeps the winding), and the shear that makes the ray run
// along +z. It depends on the direction alone, so a ray computes it once for all the
// triangles it is tested against.
struct RayShear {
  int kx, ky, kz;
  float sx, sy, sz;
};

inline RayShear ray_shear(const Vec3& direction) {
  RayShear s;
  const Vec3 ad = abs(direction);
  s.kz = ad.x > ad.y ? (ad.x > ad.z ? 0 : 2) : (ad.y > ad.z ? 1 : 2);
  s.kx = (s.kz + 1) % 3;
  s.ky = (s.kx + 1) % 3;
  if (direction[s.kz] < 0) std::swap(s.kx, s.ky);
  s.sz = 1.0f / direction[s.kz];
  s.sx = direction[s.kx] * s.sz;
  s.sy = direction[s.ky] * s.sz;
  return s;
}

// The watertight test: the vertices are translated to the ray origin and sheared so that
// the ray runs along +z; the 2D edge functions U, V, W of the projected vertices then decide
// inside/outside, and where one is exactly zero it is recomputed in double. Each projected
// vertex is computed once per triangle from the vertex alone, so triangles that share an
// edge or a vertex evaluate it identically: no ray passes between them.
// Reports t and the barycentrics (u, v) of p1 and p2, Embree's convention. The determinant
// U + V + W is negative where the ray runs along the winding normal cross(p1 − p0, p2 − p0),
// that is where it meets the triangle's back (the shear keeps the winding); `cull_back`
// rejects those hits.
inline bool intersect_triangle_watertight(const Vec3& origin, const RayShear& s, const Vec3& p0, const Vec3& p1,
                                          const Vec3& p2, float t_min, float t_max, float& t, float& bu, float& bv,
                                          bool cull_back = false) {
  const int kx = s.kx, ky = s.ky, kz = s.kz;
  const float sx = s.sx, sy = s.sy, sz = s.sz;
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
  if (det == 0 || (cull_back && det < 0)) return false;
  const float tt = (u * (sz * a[kz]) + v * (sz * b[kz]) + w * (sz * c[kz])) / det;
  if (!(tt > t_min && tt < t_max)) return false;
  t = tt;
  bu = v / det;
  bv = w / det;
  return true;
}

inline bool intersect_triangle_watertight(const Vec3& origin, const Vec3& direction, const Vec3& p0, const Vec3& p1,
                                          const Vec3& p2, float t_min, float t_max, float& t, float& bu, float& bv) {
  return intersect_triangle_watertight(origin, ray_shear(direction), p0, p1, p2, t_min, t_max, t, bu, bv);
}

// The same test on four triangles at once, their vertices given axis by axis
// (vertex[corner][axis][triangle], 16-byte aligned), in SSE: every step is the scalar
// test's, in the same order and without fused multiply-adds, so each lane gives the scalar
// result bit for bit, and triangles that share an edge still evaluate it identically. A lane
// with an edge function exactly zero is redone in double, as the scalar test does. Returns
// the lane of the closest hit in (t_min, t_max), or -1; NaN lanes never hit. Lanes whose bit
// is set in `cull_back` do not hit from behind (the scalar test's `cull_back`), so that a
// culled lane's back leaves the closest hit to the group's other lanes.
inline int intersect_triangles_watertight4(const Vec3& origin, const RayShear& s, const float (&vertex)[3][3][4],
                                           float t_min, float t_max, float& t, float& bu, float& bv,
                                           int cull_back = 0) {
  const __m128 ox = _mm_set1_ps(origin[s.kx]), oy = _mm_set1_ps(origin[s.ky]), oz = _mm_set1_ps(origin[s.kz]);
  const __m128 sx = _mm_set1_ps(s.sx), sy = _mm_set1_ps(s.sy), sz = _mm_set1_ps(s.sz);
  __m128 px[3], py[3], pz[3];
  for (int c = 0; c < 3; ++c) {
    const __m128 ax = _mm_sub_ps(_mm_load_ps(vertex[c][s.kx]), ox);
    const __m128 ay = _mm_sub_ps(_mm_load_ps(vertex[c][s.ky]), oy);
    const __m128 az = _mm_sub_ps(_mm_load_ps(vertex[c][s.kz]), oz);
    px[c] = _mm_sub_ps(ax, _mm_mul_ps(sx, az));
    py[c] = _mm_sub_ps(ay, _mm_mul_ps(sy, az));
    pz[c] = az;
  }
  __m128 u = _mm_sub_ps(_mm_mul_ps(px[2], py[1]), _mm_mul_ps(py[2], px[1]));
  __m128 v = _mm_sub_ps(_mm_mul_ps(px[0], py[2]), _mm_mul_ps(py[0], px[2]));
  __m128 w = _mm_sub_ps(_mm_mul_ps(px[1], py[0]), _mm_mul_ps(py[1], px[0]));
  const __m128 zero = _mm_setzero_ps();
  const int on_edge = _mm_movemask_ps(
      _mm_or_ps(_mm_or_ps(_mm_cmpeq_ps(u, zero), _mm_cmpeq_ps(v, zero)), _mm_cmpeq_ps(w, zero)));
  if (on_edge) {
    alignas(16) float x[3][4], y[3][4], uu[4], vv[4], ww[4];
    for (int c = 0; c < 3; ++c) _mm_store_ps(x[c], px[c]), _mm_store_ps(y[c], py[c]);
    _mm_store_ps(uu, u), _mm_store_ps(vv, v), _mm_store_ps(ww, w);
    for (int l = 0; l < 4; ++l) {
      if (!(on_edge >> l & 1)) continue;
      uu[l] = float(double(x[2][l]) * double(y[1][l]) - double(y[2][l]) * double(x[1][l]));
      vv[l] = float(double(x[0][l]) * double(y[2][l]) - double(y[0][l]) * double(x[2][l]));
      ww[l] = float(double(x[1][l]) * double(y[0][l]) - double(y[1][l]) * double(x[0][l]));
    }
    u = _mm_load_ps(uu), v = _mm_load_ps(vv), w = _mm_load_ps(ww);
  }
  const __m128 all_ge = _mm_and_ps(_mm_and_ps(_mm_cmpge_ps(u, zero), _mm_cmpge_ps(v, zero)), _mm_cmpge_ps(w, zero));
  const __m128 all_le = _mm_and_ps(_mm_and_ps(_mm_cmple_ps(u, zero), _mm_cmple_ps(v, zero)), _mm_cmple_ps(w, zero));
  const __m128 det = _mm_add_ps(_mm_add_ps(u, v), w);
  const __m128 tt = _mm_div_ps(_mm_add_ps(_mm_add_ps(_mm_mul_ps(u, _mm_mul_ps(sz, pz[0])), _mm_mul_ps(v, _mm_mul_ps(sz, pz[1]))),
                                          _mm_mul_ps(w, _mm_mul_ps(sz, pz[2]))),
                               det);
  const __m128 hit = _mm_and_ps(_mm_and_ps(_mm_or_ps(all_ge, all_le), _mm_cmpneq_ps(det, zero)),
                                _mm_and_ps(_mm_cmpgt_ps(tt, _mm_set1_ps(t_min)), _mm_cmplt_ps(tt, _mm_set1_ps(t_max))));
  int mask = _mm_movemask_ps(hit);
  if (cull_back) mask &= ~(cull_back & _mm_movemask_ps(_mm_cmplt_ps(det, zero)));
  if (!mask) return -1;
  alignas(16) float ts[4], vs[4], ws[4], dets[4];
  _mm_store_ps(ts, tt), _mm_store_ps(vs, v), _mm_store_ps(ws, w), _mm_store_ps(dets, det);
  int best = -1;
  for (int l = 0; l < 4; ++l)
    if ((mask >> l & 1) && (best < 0 || ts[l] < ts[best])) best = l;
  t = ts[best];
  bu = vs[best] / dets[best];
  bv = ws[best] / dets[best];
  return best;
}

inline bool intersect_triangle_watertight(const Vec3& origin, const Vec3& direction, const Vec3& p0, const Vec3& p1,
                                          const Vec3& p2, float t_min, float t_max, float& t) {
  float u, v;
  return intersect_triangle_watertight(origin, direction, p0, p1, p2, t_min, t_max, t, u, v);
}

}  // namespace durer
