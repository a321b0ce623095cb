// The Embree 3 backend. Only the files in renderer/embree/ include Embree.
#include <embree3/rtcore.h>

#include <algorithm>
#include <chrono>
#include <limits>
#include <stdexcept>
#include <string>

#include <fmt/format.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>

#include "renderer/embree/embree_intersector.h"
#include "renderer/embree/embree_scene.h"
#include "renderer/intersector.h"
#include "renderer/scene.h"
#include "renderer/shapes.h"
#include "renderer/threading.h"
#include "renderer/watertight_triangle.h"

namespace durer {
namespace {

void throw_on_embree_error(RTCDevice device, const char* what) {
  const RTCError error = rtcGetDeviceError(device);
  if (error != RTC_ERROR_NONE) throw std::runtime_error(fmt::format("Embree: {} failed (error {})", what, int(error)));
}

Vec3 ray_origin(const RTCRayN* ray, unsigned n, unsigned i) {
  return {RTCRayN_org_x(const_cast<RTCRayN*>(ray), n, i), RTCRayN_org_y(const_cast<RTCRayN*>(ray), n, i),
          RTCRayN_org_z(const_cast<RTCRayN*>(ray), n, i)};
}
Vec3 ray_direction(const RTCRayN* ray, unsigned n, unsigned i) {
  return {RTCRayN_dir_x(const_cast<RTCRayN*>(ray), n, i), RTCRayN_dir_y(const_cast<RTCRayN*>(ray), n, i),
          RTCRayN_dir_z(const_cast<RTCRayN*>(ray), n, i)};
}

// User geometry callbacks: `Shape` is Sphere or Cone; durer's own routines do the maths.
template <typename Shape>
struct ShapeTraits;

template <>
struct ShapeTraits<Sphere> {
  // Moving spheres have two time steps; Embree interpolates the bounds between them.
  static Bounds3 bounds(const Sphere& s, unsigned time_step) {
    const float r = std::fabs(s.radius);
    const Vec3 c = s.center_at(float(time_step));
    return {c - Vec3(r), c + Vec3(r)};
  }
  static bool intersect(const Vec3& o, const Vec3& d, const Sphere& s, float t0, float t1, float time, float& t) {
    if (!s.moves()) return intersect_sphere(o, d, s, t0, t1, t);
    Sphere at_time = s;
    at_time.center = s.center_at(time);
    return intersect_sphere(o, d, at_time, t0, t1, t);
  }
  static Vec3 normal(const Sphere& s, const Vec3& p, float time) { return p - s.center_at(time); }
  static bool moves(const std::vector<Sphere>& shapes) {
    for (const Sphere& s : shapes)
      if (s.moves()) return true;
    return false;
  }
};

template <>
struct ShapeTraits<Cone> {
  static bool moves(const std::vector<Cone>&) { return false; }
  static Bounds3 bounds(const Cone& c, unsigned) {
    const float r = std::max(std::fabs(c.base_radius), std::fabs(c.apex_radius));
    return {min(c.base, c.apex) - Vec3(r), max(c.base, c.apex) + Vec3(r)};
  }
  static bool intersect(const Vec3& o, const Vec3& d, const Cone& c, float t0, float t1, float, float& t) {
    return intersect_cone(o, d, c, t0, t1, t);
  }
  static Vec3 normal(const Cone& c, const Vec3& p, float) { return cone_normal(c, p); }
};

template <typename Shape>
void shape_bounds(const RTCBoundsFunctionArguments* args) {
  const Shape* shapes = static_cast<const Shape*>(args->geometryUserPtr);
  const Bounds3 b = ShapeTraits<Shape>::bounds(shapes[args->primID], args->timeStep);
  args->bounds_o->lower_x = b.lower.x;
  args->bounds_o->lower_y = b.lower.y;
  args->bounds_o->lower_z = b.lower.z;
  args->bounds_o->upper_x = b.upper.x;
  args->bounds_o->upper_y = b.upper.y;
  args->bounds_o->upper_z = b.upper.z;
}

template <typename Shape>
void shape_intersect(const RTCIntersectFunctionNArguments* args) {
  const Shape& shape = static_cast<const Shape*>(args->geometryUserPtr)[args->primID];
  RTCRayHitN* rayhit = args->rayhit;
  RTCRayN* ray = RTCRayHitN_RayN(rayhit, args->N);
  RTCHitN* hit = RTCRayHitN_HitN(rayhit, args->N);
  for (unsigned i = 0; i < args->N; ++i) {
    if (args->valid[i] != -1) continue;
    const Vec3 o = ray_origin(ray, args->N, i), d = ray_direction(ray, args->N, i);
    float t;
    const float time = RTCRayN_time(ray, args->N, i);
    if (!ShapeTraits<Shape>::intersect(o, d, shape, RTCRayN_tnear(ray, args->N, i), RTCRayN_tfar(ray, args->N, i),
                                       time, t))
      continue;
    const Vec3 n = ShapeTraits<Shape>::normal(shape, o + d * t, time);
    RTCRayN_tfar(ray, args->N, i) = t;
    RTCHitN_Ng_x(hit, args->N, i) = n.x;
    RTCHitN_Ng_y(hit, args->N, i) = n.y;
    RTCHitN_Ng_z(hit, args->N, i) = n.z;
    RTCHitN_u(hit, args->N, i) = 0;
    RTCHitN_v(hit, args->N, i) = 0;
    RTCHitN_primID(hit, args->N, i) = args->primID;
    RTCHitN_geomID(hit, args->N, i) = args->geomID;
    RTCHitN_instID(hit, args->N, i, 0) = args->context->instID[0];
  }
}

template <typename Shape>
void shape_occluded(const RTCOccludedFunctionNArguments* args) {
  const Shape& shape = static_cast<const Shape*>(args->geometryUserPtr)[args->primID];
  RTCRayN* ray = args->ray;
  for (unsigned i = 0; i < args->N; ++i) {
    if (args->valid[i] != -1) continue;
    float t;
    if (ShapeTraits<Shape>::intersect(ray_origin(ray, args->N, i), ray_direction(ray, args->N, i), shape,
                                      RTCRayN_tnear(ray, args->N, i), RTCRayN_tfar(ray, args->N, i),
                                      RTCRayN_time(ray, args->N, i), t))
      RTCRayN_tfar(ray, args->N, i) = -INFINITY;  // Embree's mark for "occluded"
  }
}

template <typename Shape>
void attach_user_geometry(RTCDevice device, RTCScene scene, const std::vector<Shape>& shapes, unsigned geom_id) {
  RTCGeometry geom = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_USER);
  rtcSetGeometryUserPrimitiveCount(geom, unsigned(shapes.size()));
  if (ShapeTraits<Shape>::moves(shapes)) rtcSetGeometryTimeStepCount(geom, 2);
  rtcSetGeometryUserData(geom, const_cast<Shape*>(shapes.data()));
  rtcSetGeometryBoundsFunction(geom, shape_bounds<Shape>, nullptr);
  rtcSetGeometryIntersectFunction(geom, shape_intersect<Shape>);
  rtcSetGeometryOccludedFunction(geom, shape_occluded<Shape>);
  rtcCommitGeometry(geom);
  rtcAttachGeometryByID(scene, geom, geom_id);
  rtcReleaseGeometry(geom);
  throw_on_embree_error(device, "attaching user geometry");
}

void init_ray(const Ray& r, RTCRay& ray) {
  ray.org_x = r.origin.x;
  ray.org_y = r.origin.y;
  ray.org_z = r.origin.z;
  ray.dir_x = r.direction.x;
  ray.dir_y = r.direction.y;
  ray.dir_z = r.direction.z;
  ray.tnear = r.t_min;
  ray.tfar = r.t_max;
  ray.time = r.time;
  ray.mask = 0xffffffffu;
  ray.id = 0;
  ray.flags = 0;
}

// Which of a mesh's triangles are culled from behind (Material::cull_back_faces): `flags`
// per triangle where the mesh mixes materials, empty where one material decides for all.
struct MeshCulling {
  std::vector<uint8_t> flags;
  bool any = false, all = false;
  bool culled(size_t triangle) const { return flags.empty() ? all : flags[triangle] != 0; }
};

MeshCulling mesh_culling(const TriangleMesh& mesh, const std::vector<Material>& materials) {
  const auto culls = [&](uint32_t m) { return m < materials.size() && materials[m].cull_back_faces; };
  MeshCulling c;
  if (mesh.triangle_materials.empty()) {
    c.any = c.all = culls(mesh.material);
    return c;
  }
  const size_t n = mesh.triangle_count();
  c.flags.resize(n);
  c.all = n > 0;
  for (size_t t = 0; t < n; ++t) {
    c.flags[t] = culls(mesh.material_of(t));
    c.any |= c.flags[t] != 0;
    c.all &= c.flags[t] != 0;
  }
  if (c.all) c.flags.clear();
  return c;
}

// Native triangles' filter, for closest and any hits alike: rejects a hit on the back of a
// culled triangle, where the ray runs along Embree's geometry normal (Ng points out of the
// counter-clockwise front, as durer's winding normal cross(p1 − p0, p2 − p0) does). Inside an
// instance Embree hands the filter the ray and Ng in the mesh's own space, where the
// winding defines the front however the instance mirrors it, as glTF's reversed winding
// under a negative determinant asks. Traversal then goes on to the hits behind.
void cull_back_filter(const RTCFilterFunctionNArguments* args) {
  const CulledTriangles& culled = *static_cast<const CulledTriangles*>(args->geometryUserPtr);
  RTCHitN* hit = args->hit;
  const unsigned n = args->N;
  for (unsigned i = 0; i < n; ++i) {
    if (args->valid[i] != -1) continue;
    if (!culled.culled.empty() && !culled.culled[RTCHitN_primID(hit, n, i)]) continue;
    const Vec3 d = ray_direction(args->ray, n, i);
    const Vec3 ng(RTCHitN_Ng_x(hit, n, i), RTCHitN_Ng_y(hit, n, i), RTCHitN_Ng_z(hit, n, i));
    if (dot(d, ng) > 0) args->valid[i] = 0;
  }
}

void attach_triangle_mesh(RTCDevice device, RTCScene scene, const TriangleMesh& mesh, const MeshCulling& culling,
                          unsigned geom_id, EmbreeGeometryStore& store) {
  RTCGeometry geom = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
  // Shared, not copied: Embree reads durer's own buffers.
  rtcSetSharedGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, mesh.positions.data(), 0,
                             sizeof(Vec3), mesh.positions.size());
  rtcSetSharedGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, mesh.indices.data(), 0,
                             3 * sizeof(uint32_t), mesh.triangle_count());
  if (!mesh.positions_end.empty()) {
    // Motion blur: a second time step, the positions at the shutter's close.
    rtcSetGeometryTimeStepCount(geom, 2);
    rtcSetSharedGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 1, RTC_FORMAT_FLOAT3, mesh.positions_end.data(), 0,
                               sizeof(Vec3), mesh.positions_end.size());
  }
  // Only meshes with culled triangles get the filters: Embree calls none on the others.
  if (culling.any) {
    if (!rtcGetDeviceProperty(device, RTC_DEVICE_PROPERTY_FILTER_FUNCTION_SUPPORTED))
      throw std::runtime_error(
          "Embree: this Embree has no filter functions, which back-face culling with native triangles needs "
          "(durer's own watertight triangles cull without them)");
    CulledTriangles& culled = store.culled.emplace_back();
    culled.culled = culling.flags;
    rtcSetGeometryUserData(geom, &culled);
    rtcSetGeometryIntersectFilterFunction(geom, cull_back_filter);
    rtcSetGeometryOccludedFilterFunction(geom, cull_back_filter);
  }
  rtcCommitGeometry(geom);
  rtcAttachGeometryByID(scene, geom, geom_id);
  rtcReleaseGeometry(geom);
  throw_on_embree_error(device, "attaching a triangle mesh");
}

// Watertight mode (durer's default): groups of four neighbouring triangles are Embree user
// primitives (WatertightGroups, embree_scene.h) whose callbacks run durer's watertight test,
// four-wide on the groups' copied vertices; moving meshes interpolate their two time steps
// from the shared buffers, triangle by triangle.
void triangle_vertices(const TriangleMesh& mesh, unsigned prim, float time, Vec3 (&out)[3]) {
  const uint32_t* idx = &mesh.indices[3 * size_t(prim)];
  for (int k = 0; k < 3; ++k) {
    out[k] = mesh.positions[idx[k]];
    if (!mesh.positions_end.empty()) out[k] = out[k] * (1 - time) + mesh.positions_end[idx[k]] * time;
  }
}

// Lane i's shear from the context when it was computed for this direction, else computed.
const RayShear& lane_shear(const RTCIntersectContext* context, unsigned i, const Vec3& direction,
                           RayShear& scratch) {
  const ShearedContext& sheared = *reinterpret_cast<const ShearedContext*>(context);
  if (i < sheared.count) {
    const ShearedContext::Lane& lane = sheared.lanes[i];
    if (lane.dx == direction.x && lane.dy == direction.y && lane.dz == direction.z) return lane.shear;
  }
  scratch = ray_shear(direction);
  return scratch;
}

// Spreads the low 10 bits of x to every third bit (for a 30-bit Morton code).
uint32_t spread_bits_3d(uint32_t x) {
  x &= 0x3ffu;
  x = (x | (x << 16)) & 0x030000ffu;
  x = (x | (x << 8)) & 0x0300f00fu;
  x = (x | (x << 4)) & 0x030c30c3u;
  x = (x | (x << 2)) & 0x09249249u;
  return x;
}

// The mesh's triangles sorted by the Morton code of their centroids (at the shutter's
// open), so that consecutive triangles, and so each group of four, lie close together.
WatertightGroups group_triangles(const TriangleMesh& mesh, const MeshCulling& culling) {
  WatertightGroups result;
  result.mesh = &mesh;
  const size_t n = mesh.triangle_count();
  Bounds3 bounds;
  for (const Vec3& p : mesh.positions) bounds.extend(p);
  // Cubic cells: scaling each axis to its own extent would stretch the cells of a flat mesh
  // (a height field) across it and make its groups long and thin.
  const Vec3 lower = bounds.lower;
  const float extent = max_component(bounds.diagonal());
  const Vec3 scale(extent > 0 ? 1023.0f / extent : 0.0f);
  std::vector<uint64_t> keys(n);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, n, 1 << 14), [&](const tbb::blocked_range<size_t>& range) {
    for (size_t t = range.begin(); t != range.end(); ++t) {
      const uint32_t* idx = &mesh.indices[3 * t];
      const Vec3 c = (mesh.positions[idx[0]] + mesh.positions[idx[1]] + mesh.positions[idx[2]]) * (1.0f / 3.0f);
      // NaN centroids land in cell 0; the order stays total.
      const auto cell = [](float v) { return v > 0 ? uint32_t(std::min(v, 1023.0f)) : 0u; };
      const uint32_t code = spread_bits_3d(cell((c.x - lower.x) * scale.x)) |
                            spread_bits_3d(cell((c.y - lower.y) * scale.y)) << 1 |
                            spread_bits_3d(cell((c.z - lower.z) * scale.z)) << 2;
      keys[t] = uint64_t(code) << 32 | t;
    }
  });
  tbb::parallel_sort(keys.begin(), keys.end());
  result.groups.resize((n + 3) / 4);
  const bool moving = !mesh.positions_end.empty();
  tbb::parallel_for(tbb::blocked_range<size_t>(0, result.groups.size(), 1 << 12),
                    [&](const tbb::blocked_range<size_t>& range) {
                      for (size_t g = range.begin(); g != range.end(); ++g) {
                        TriangleGroup4& group = result.groups[g];
                        group.count = uint32_t(std::min<size_t>(4, n - 4 * g));
                        group.cull_back = 0;
                        for (uint32_t l = 0; l < 4; ++l) {
                          const uint32_t tri = uint32_t(keys[4 * g + std::min(l, group.count - 1)] & 0xffffffffu);
                          group.triangle[l] = tri;
                          if (l < group.count && culling.culled(tri)) group.cull_back |= 1u << l;
                          const uint32_t* idx = &mesh.indices[3 * size_t(tri)];
                          for (int c = 0; c < 3; ++c) {
                            const Vec3& p = mesh.positions[idx[c]];
                            const bool used = l < group.count && !moving;
                            for (int axis = 0; axis < 3; ++axis) group.vertex[c][axis][l] = used ? p[axis] : NAN;
                          }
                        }
                      }
                    });
  return result;
}

void watertight_bounds(const RTCBoundsFunctionArguments* args) {
  const WatertightGroups& groups = *static_cast<const WatertightGroups*>(args->geometryUserPtr);
  const TriangleGroup4& group = groups.groups[args->primID];
  Vec3 lo0(INFINITY), hi0(-INFINITY);
  for (uint32_t l = 0; l < group.count; ++l) {
    Vec3 p[3];
    triangle_vertices(*groups.mesh, group.triangle[l], float(args->timeStep), p);
    lo0 = min(lo0, min(p[0], min(p[1], p[2])));
    hi0 = max(hi0, max(p[0], max(p[1], p[2])));
  }
  // Padded by a few ulps of the coordinates: a ray through a vertex or an edge on the box's
  // face must not be culled by the traversal's rounding before the exact test sees it.
  const float pad = 4.0f * std::numeric_limits<float>::epsilon() * std::max(max_abs_component(lo0), max_abs_component(hi0)) +
                    std::numeric_limits<float>::min();
  const Vec3 lo = lo0 - Vec3(pad), hi = hi0 + Vec3(pad);
  args->bounds_o->lower_x = lo.x;
  args->bounds_o->lower_y = lo.y;
  args->bounds_o->lower_z = lo.z;
  args->bounds_o->upper_x = hi.x;
  args->bounds_o->upper_y = hi.y;
  args->bounds_o->upper_z = hi.z;
}

// The closest hit among a group's triangles for one ray: the four-wide test on a static
// mesh's copied vertices, or triangle by triangle at the ray's time on a moving mesh. With
// `Cull`, the group's culled triangles are not hit from behind. Inside an instance the ray
// is in the mesh's own space, where the winding defines the front however the instance
// mirrors it (glTF's reversed winding under a negative determinant).
template <bool Moving, bool Cull>
int closest_in_group(const WatertightGroups& groups, const TriangleGroup4& group, const Vec3& origin,
                     const RayShear& shear, float time, float t_min, float t_max, float& t, float& u, float& v,
                     Vec3 (&p)[3]) {
  if (!Moving) {
    const int cull_back = Cull ? int(group.cull_back) : 0;
    const int lane = intersect_triangles_watertight4(origin, shear, group.vertex, t_min, t_max, t, u, v, cull_back);
    if (lane >= 0)
      for (int c = 0; c < 3; ++c)
        p[c] = Vec3(group.vertex[c][0][lane], group.vertex[c][1][lane], group.vertex[c][2][lane]);
    return lane;
  }
  int best = -1;
  for (uint32_t l = 0; l < group.count; ++l) {
    Vec3 q[3];
    triangle_vertices(*groups.mesh, group.triangle[l], time, q);
    if (!intersect_triangle_watertight(origin, shear, q[0], q[1], q[2], t_min, t_max, t, u, v,
                                       Cull && (group.cull_back >> l & 1u)))
      continue;
    t_max = t;
    best = int(l);
    p[0] = q[0], p[1] = q[1], p[2] = q[2];
  }
  return best;
}

// Embree calls these once per group that a ray's traversal reaches.
template <bool Moving, bool Cull>
void watertight_intersect(const RTCIntersectFunctionNArguments* args) {
  const WatertightGroups& groups = *static_cast<const WatertightGroups*>(args->geometryUserPtr);
  const TriangleGroup4& group = groups.groups[args->primID];
  RTCRayHitN* rayhit = args->rayhit;
  RTCRayN* ray = RTCRayHitN_RayN(rayhit, args->N);
  RTCHitN* hit = RTCRayHitN_HitN(rayhit, args->N);
  for (unsigned i = 0; i < args->N; ++i) {
    if (args->valid[i] != -1) continue;
    RayShear scratch;
    const Vec3 direction = ray_direction(ray, args->N, i);
    const RayShear& shear = lane_shear(args->context, i, direction, scratch);
    float t, u, v;
    Vec3 p[3];
    const int lane = closest_in_group<Moving, Cull>(groups, group, ray_origin(ray, args->N, i), shear,
                                              Moving ? RTCRayN_time(ray, args->N, i) : 0.0f,
                                              RTCRayN_tnear(ray, args->N, i), RTCRayN_tfar(ray, args->N, i), t, u, v, p);
    if (lane < 0) continue;
    const Vec3 n = cross(p[1] - p[0], p[2] - p[0]);
    RTCRayN_tfar(ray, args->N, i) = t;
    RTCHitN_Ng_x(hit, args->N, i) = n.x;
    RTCHitN_Ng_y(hit, args->N, i) = n.y;
    RTCHitN_Ng_z(hit, args->N, i) = n.z;
    RTCHitN_u(hit, args->N, i) = u;
    RTCHitN_v(hit, args->N, i) = v;
    RTCHitN_primID(hit, args->N, i) = group.triangle[lane];  // the mesh's triangle, not the group
    RTCHitN_geomID(hit, args->N, i) = args->geomID;
    RTCHitN_instID(hit, args->N, i, 0) = args->context->instID[0];
  }
}

template <bool Moving, bool Cull>
void watertight_occluded(const RTCOccludedFunctionNArguments* args) {
  const WatertightGroups& groups = *static_cast<const WatertightGroups*>(args->geometryUserPtr);
  const TriangleGroup4& group = groups.groups[args->primID];
  RTCRayN* ray = args->ray;
  for (unsigned i = 0; i < args->N; ++i) {
    if (args->valid[i] != -1) continue;
    RayShear scratch;
    const Vec3 direction = ray_direction(ray, args->N, i);
    const RayShear& shear = lane_shear(args->context, i, direction, scratch);
    float t, u, v;
    Vec3 p[3];
    if (closest_in_group<Moving, Cull>(groups, group, ray_origin(ray, args->N, i), shear,
                                 Moving ? RTCRayN_time(ray, args->N, i) : 0.0f, RTCRayN_tnear(ray, args->N, i),
                                 RTCRayN_tfar(ray, args->N, i), t, u, v, p) >= 0)
      RTCRayN_tfar(ray, args->N, i) = -INFINITY;
  }
}

void attach_watertight_mesh(RTCDevice device, RTCScene scene, const TriangleMesh& mesh, const MeshCulling& culling,
                            unsigned geom_id, EmbreeGeometryStore& store) {
  WatertightGroups& groups = store.watertight.emplace_back(group_triangles(mesh, culling));
  RTCGeometry geom = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_USER);
  rtcSetGeometryUserPrimitiveCount(geom, unsigned(groups.groups.size()));
  const bool moving = !mesh.positions_end.empty();
  if (moving) rtcSetGeometryTimeStepCount(geom, 2);
  rtcSetGeometryUserData(geom, &groups);
  rtcSetGeometryBoundsFunction(geom, watertight_bounds, nullptr);
  // Meshes without culled triangles keep the callbacks that test for none.
  if (culling.any) {
    rtcSetGeometryIntersectFunction(geom, moving ? watertight_intersect<true, true> : watertight_intersect<false, true>);
    rtcSetGeometryOccludedFunction(geom, moving ? watertight_occluded<true, true> : watertight_occluded<false, true>);
  } else {
    rtcSetGeometryIntersectFunction(geom,
                                    moving ? watertight_intersect<true, false> : watertight_intersect<false, false>);
    rtcSetGeometryOccludedFunction(geom, moving ? watertight_occluded<true, false> : watertight_occluded<false, false>);
  }
  rtcCommitGeometry(geom);
  rtcAttachGeometryByID(scene, geom, geom_id);
  rtcReleaseGeometry(geom);
  throw_on_embree_error(device, "attaching a watertight triangle mesh");
}

void attach_mesh(RTCDevice device, RTCScene scene, const TriangleMesh& mesh, const std::vector<Material>& materials,
                 unsigned geom_id, const EmbreeOptions& options, EmbreeGeometryStore& store) {
  const MeshCulling culling = mesh_culling(mesh, materials);
  if (uses_watertight_test(mesh, materials, options.triangles))
    attach_watertight_mesh(device, scene, mesh, culling, geom_id, store);
  else
    attach_triangle_mesh(device, scene, mesh, culling, geom_id, store);
}


// An instanced mesh's own scene, which every instance of it refers to: its BVH is built
// once, however many times the mesh is placed. The mesh is geometry 0 there.
RTCScene build_prototype_scene(RTCDevice device, const TriangleMesh& mesh, const std::vector<Material>& materials,
                               const EmbreeOptions& options, size_t scene_triangles, EmbreeGeometryStore& store) {
  RTCScene handle = new_embree_scene(device, options, scene_triangles);
  attach_mesh(device, handle, mesh, materials, 0, options, store);
  rtcCommitScene(handle);
  throw_on_embree_error(device, "building an instanced mesh's BVH");
  return handle;
}

}  // namespace

bool any_watertight_mesh(const Scene& scene, EmbreeOptions::Triangles choice) {
  for (const TriangleMesh& mesh : scene.meshes)
    if (uses_watertight_test(mesh, scene.materials, choice)) return true;
  return false;
}

bool uses_watertight_test(const TriangleMesh& mesh, const std::vector<Material>& materials,
                          EmbreeOptions::Triangles choice) {
  if (choice != EmbreeOptions::Triangles::Auto) return choice == EmbreeOptions::Triangles::Watertight;
  const auto bounds_a_medium = [&](uint32_t m) {
    return m < materials.size() && materials[m].bounds_a_medium();
  };
  if (mesh.triangle_materials.empty()) return bounds_a_medium(mesh.material);
  for (size_t t = 0; t < mesh.triangle_count(); ++t)
    if (bounds_a_medium(mesh.material_of(t))) return true;
  return false;
}

bool choose_compact(EmbreeOptions::Compact choice, size_t triangles) {
  if (choice == EmbreeOptions::Compact::Auto) return triangles > 5'000'000;
  return choice == EmbreeOptions::Compact::On;
}

EmbreeOptions::BuildQuality choose_build_quality(EmbreeOptions::BuildQuality choice, size_t triangles) {
  if (choice != EmbreeOptions::BuildQuality::Auto) return choice;
  if (triangles < 100'000) return EmbreeOptions::BuildQuality::High;
  if (triangles <= 20'000'000) return EmbreeOptions::BuildQuality::Medium;
  return EmbreeOptions::BuildQuality::Low;
}

int64_t geometry_store_bytes(const EmbreeGeometryStore& store) {
  int64_t bytes = 0;
  for (const WatertightGroups& g : store.watertight) bytes += int64_t(g.groups.capacity() * sizeof(TriangleGroup4));
  for (const CulledTriangles& c : store.culled) bytes += int64_t(c.culled.capacity());
  return bytes;
}

RTCScene new_embree_scene(RTCDevice device, const EmbreeOptions& options, size_t triangles) {
  RTCScene handle = rtcNewScene(device);
  int flags = RTC_SCENE_FLAG_NONE;
  if (options.robust) flags |= RTC_SCENE_FLAG_ROBUST;
  if (choose_compact(options.compact, triangles)) flags |= RTC_SCENE_FLAG_COMPACT;
  rtcSetSceneFlags(handle, RTCSceneFlags(flags));
  switch (choose_build_quality(options.build_quality, triangles)) {
    case EmbreeOptions::BuildQuality::Low:
      rtcSetSceneBuildQuality(handle, RTC_BUILD_QUALITY_LOW);
      break;
    case EmbreeOptions::BuildQuality::High:
      rtcSetSceneBuildQuality(handle, RTC_BUILD_QUALITY_HIGH);
      break;
    default:
      rtcSetSceneBuildQuality(handle, RTC_BUILD_QUALITY_MEDIUM);
      break;
  }
  return handle;
}

RTCScene build_embree_scene(RTCDevice device, const Scene& scene, const EmbreeOptions& options,
                            EmbreeGeometryStore& store) {
  const size_t triangles = scene.primitive_count();
  RTCScene handle = new_embree_scene(device, options, triangles);

  std::vector<RTCScene> prototypes(scene.meshes.size(), nullptr);
  const auto& table = scene.geometry_table();
  for (unsigned id = 0; id < table.size(); ++id) {
    switch (table[id].kind) {
      case GeometryKind::Triangles:
        attach_mesh(device, handle, scene.meshes[table[id].index], scene.materials, id, options, store);
        break;
      case GeometryKind::Spheres:
        attach_user_geometry(device, handle, scene.spheres, id);
        break;
      case GeometryKind::Cones:
        attach_user_geometry(device, handle, scene.cones, id);
        break;
      case GeometryKind::Instance: {
        const MeshInstance& instance = scene.instances[table[id].index];
        RTCScene& prototype = prototypes[instance.mesh];
        if (!prototype)
          prototype =
              build_prototype_scene(device, scene.meshes[instance.mesh], scene.materials, options, triangles, store);
        RTCGeometry geom = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_INSTANCE);
        rtcSetGeometryInstancedScene(geom, prototype);
        rtcSetGeometryTimeStepCount(geom, 1);
        rtcSetGeometryTransform(geom, 0, RTC_FORMAT_FLOAT3X4_ROW_MAJOR, &instance.object_to_world.m[0][0]);
        rtcCommitGeometry(geom);
        rtcAttachGeometryByID(handle, geom, id);
        rtcReleaseGeometry(geom);
        throw_on_embree_error(device, "attaching a mesh instance");
        break;
      }
    }
  }
  rtcCommitScene(handle);
  // The instances hold their own references to the prototype scenes.
  for (RTCScene prototype : prototypes)
    if (prototype) rtcReleaseScene(prototype);
  throw_on_embree_error(device, "building the BVH");
  return handle;
}

namespace {

// Embree calls this before it allocates (bytes > 0) and after it frees (bytes < 0).
bool count_embree_bytes(void* user, ssize_t bytes, bool /*post*/) {
  auto& counter = *static_cast<EmbreeMemoryCounter*>(user);
  const int64_t now = counter.bytes.fetch_add(bytes) + bytes;
  int64_t peak = counter.peak_bytes.load();
  while (now > peak && !counter.peak_bytes.compare_exchange_weak(peak, now)) {
  }
  return true;  // never refuse an allocation
}

}  // namespace

void EmbreeMemoryCounter::attach(RTCDevice device) {
  rtcSetDeviceMemoryMonitorFunction(device, count_embree_bytes, this);
}

namespace {

class EmbreeIntersector final : public Intersector {
 public:
  EmbreeIntersector(const Scene& scene, const EmbreeOptions& options)
      : scene_(scene), watertight_(any_watertight_mesh(scene, options.triangles)) {
    device_ = rtcNewDevice(nullptr);
    if (!device_) throw std::runtime_error("Embree: cannot create a device");
    if (options.build_stats) memory_.attach(device_);
    const auto start = std::chrono::steady_clock::now();
    const double cpu_start = process_cpu_seconds();
    scene_handle_ = build_embree_scene(device_, scene, options, store_);
    if (options.build_stats) {
      options.build_stats->build_seconds =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      options.build_stats->cpu_seconds = process_cpu_seconds() - cpu_start;
      options.build_stats->bytes = memory_.bytes.load() + geometry_store_bytes(store_);
      options.build_stats->peak_bytes = memory_.peak_bytes.load();
    }
  }

  ~EmbreeIntersector() override {
    rtcReleaseScene(scene_handle_);
    rtcReleaseDevice(device_);
  }

  bool intersect(const Ray& r, Hit& hit) const override {
    ShearedContext context(watertight_, r.direction);
    RTCRayHit rayhit;
    init_ray(r, rayhit.ray);
    rayhit.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rayhit.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(scene_handle_, &context.embree, &rayhit);
    if (rayhit.hit.geomID == RTC_INVALID_GEOMETRY_ID) return false;
    RawHit raw;
    raw.t = rayhit.ray.tfar;
    raw.u = rayhit.hit.u;
    raw.v = rayhit.hit.v;
    // A hit inside an instance names the instance (its id in the top-level scene).
    const unsigned instance = rayhit.hit.instID[0];
    raw.primitive = {instance != RTC_INVALID_GEOMETRY_ID ? instance : rayhit.hit.geomID, rayhit.hit.primID};
    hit = scene_.surface_at(r, raw);
    return true;
  }

  bool occluded(const Ray& r) const override {
    ShearedContext context(watertight_, r.direction);
    RTCRay ray;
    init_ray(r, ray);
    rtcOccluded1(scene_handle_, &context.embree, &ray);
    return ray.tfar < 0;
  }

  // rtcIntersect16 over a 4x4 block of camera rays: Embree traverses the BVH once for the
  // packet, which pays where the rays are coherent.
  void intersect_packet(const Ray* rays, int count, Hit* hits, bool* found) const override {
    alignas(64) int valid[16];
    alignas(64) RTCRayHit16 packet;
    fill_rayhit16(rays, count, valid, packet);
    ShearedContext context(watertight_, rays, count);
    rtcIntersect16(valid, scene_handle_, &context.embree, &packet);
    for (int i = 0; i < count; ++i) {
      found[i] = packet.hit.geomID[i] != RTC_INVALID_GEOMETRY_ID;
      if (!found[i]) continue;
      RawHit raw;
      raw.t = packet.ray.tfar[i];
      raw.u = packet.hit.u[i];
      raw.v = packet.hit.v[i];
      const unsigned instance = packet.hit.instID[0][i];
      raw.primitive = {instance != RTC_INVALID_GEOMETRY_ID ? instance : packet.hit.geomID[i], packet.hit.primID[i]};
      hits[i] = scene_.surface_at(rays[i], raw);
    }
  }

  // rtcOccluded16 over the shadow rays of a packet of camera hits towards one light.
  void occluded_packet(const Ray* rays, int count, bool* blocked) const override {
    alignas(64) int valid[16];
    alignas(64) RTCRay16 packet;
    fill_ray16(rays, count, valid, packet);
    ShearedContext context(watertight_, rays, count, /*coherent=*/false);
    rtcOccluded16(valid, scene_handle_, &context.embree, &packet);
    for (int i = 0; i < count; ++i) blocked[i] = packet.tfar[i] < 0;
  }

  std::string name() const override { return watertight_ ? "embree" : "embree (native triangles)"; }

 private:
  const Scene& scene_;
  bool watertight_;
  EmbreeMemoryCounter memory_;  // declared before the device, so it outlives it
  RTCDevice device_ = nullptr;
  RTCScene scene_handle_ = nullptr;
  EmbreeGeometryStore store_;  // declared after the scene handle: released in the destructor first
};

}  // namespace

std::unique_ptr<Intersector> make_embree_intersector(const Scene& scene, const EmbreeOptions& options) {
  return std::make_unique<EmbreeIntersector>(scene, options);
}

}  // namespace durer
