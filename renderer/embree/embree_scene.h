// Embree's scene over durer's Scene, for the files of the Embree backend only (this header
// includes Embree): the intersector and the bare replay of recorded rays build the same BVH.
#pragma once

#include <embree3/rtcore.h>

#include <atomic>
#include <cstdint>
#include <deque>
#include <vector>

#include "renderer/embree/embree_intersector.h"
#include "renderer/intersector.h"
#include "renderer/watertight_triangle.h"

namespace durer {

struct TriangleMesh;

// Watertight mode's user primitives: a mesh's triangles in Morton order of their
// centroids, cut into groups of four neighbours. Each group is one Embree user primitive,
// so that the BVH has leaves of four triangles, as Embree's own triangle leaves do, and one
// callback tests the four together (intersect_triangles_watertight4) from a copy of their
// vertices laid out axis by axis. Moving meshes keep only the triangle ids and interpolate
// their vertices per ray.
struct alignas(16) TriangleGroup4 {
  float vertex[3][3][4];  // [corner][axis][triangle]; unused triangles are NaN (never hit)
  uint32_t triangle[4];   // the mesh's triangle ids; unused ones repeat the last
  uint32_t count;
  uint32_t cull_back;     // bit l: triangle l is culled from behind (Material::cull_back_faces)
};

struct WatertightGroups {
  const TriangleMesh* mesh = nullptr;
  std::vector<TriangleGroup4> groups;
};

// Native triangles' culling: which triangles of a mesh the filter functions cull from
// behind. Empty where every triangle is (one culled material), which spares the lookup.
struct CulledTriangles {
  std::vector<uint8_t> culled;  // per triangle
};

// What a built Embree scene refers to beside the Scene: the watertight groups and the native
// meshes' culled triangles. It must outlive the RTCScene; deques keep the addresses that
// Embree holds fixed as they grow.
struct EmbreeGeometryStore {
  std::deque<WatertightGroups> watertight;
  std::deque<CulledTriangles> culled;
};

// Bytes `store` holds (counted with Embree's in EmbreeBuildStats::bytes).
int64_t geometry_store_bytes(const EmbreeGeometryStore& store);

// Creates, fills and commits an Embree scene on `device`: one triangle geometry per mesh
// (buffers shared, not copied; or watertight user geometry over them, kept in `store`),
// user geometries for spheres and cones, with the flags and build quality that `options`
// asks for. Meshes with culled triangles (Material::cull_back_faces) reject hits on their
// backs inside the traversal: the watertight test skips them, native triangles get filter
// functions; the other meshes pay nothing. Throws std::runtime_error on an Embree error.
RTCScene build_embree_scene(RTCDevice device, const Scene& scene, const EmbreeOptions& options,
                            EmbreeGeometryStore& store);

// An empty scene with the flags (robust, compact) and build quality that `options` choose for
// `triangles` triangles: what build_embree_scene starts from, and the bare build too.
RTCScene new_embree_scene(RTCDevice device, const EmbreeOptions& options, size_t triangles);

// The intersect context of every trace of durer's: Embree's, followed by the watertight
// test's per-ray shear (ray_shear) of up to 16 rays, computed once per ray instead of once
// per candidate triangle. A callback uses lane i's shear only while the ray it is given
// still has the direction the shear was computed from; an instance's transform changes the
// direction, and the callback then computes the shear itself.
// Lanes [0, count) of a 16-wide packet from `rays`, the rest padded with the first ray and
// marked invalid, as rtcIntersect16 and rtcOccluded16 take them.
inline void fill_ray16(const Ray* rays, int count, int* valid, RTCRay16& packet) {
  for (int i = 0; i < 16; ++i) {
    valid[i] = i < count ? -1 : 0;
    const Ray& r = rays[i < count ? i : 0];
    packet.org_x[i] = r.origin.x;
    packet.org_y[i] = r.origin.y;
    packet.org_z[i] = r.origin.z;
    packet.dir_x[i] = r.direction.x;
    packet.dir_y[i] = r.direction.y;
    packet.dir_z[i] = r.direction.z;
    packet.tnear[i] = r.t_min;
    packet.tfar[i] = r.t_max;
    packet.time[i] = r.time;
    packet.mask[i] = 0xffffffffu;
    packet.id[i] = unsigned(i);
    packet.flags[i] = 0;
  }
}

// The same with no hit yet, for rtcIntersect16.
inline void fill_rayhit16(const Ray* rays, int count, int* valid, RTCRayHit16& packet) {
  fill_ray16(rays, count, valid, packet.ray);
  for (int i = 0; i < 16; ++i) {
    packet.hit.geomID[i] = RTC_INVALID_GEOMETRY_ID;
    packet.hit.instID[0][i] = RTC_INVALID_GEOMETRY_ID;
  }
}

struct ShearedContext {
  struct Lane {
    float dx, dy, dz;  // the direction the shear is for (no initialiser: nothing to zero per trace)
    RayShear shear;
  };
  RTCIntersectContext embree;  // first, so that Embree's pointer to it is a pointer to this
  unsigned count = 0;          // lanes [0, count) are set
  Lane lanes[16];

  ShearedContext() { rtcInitIntersectContext(&embree); }
  // One ray; its shear is computed only where watertight callbacks will read it.
  ShearedContext(bool watertight, const Vec3& direction) : ShearedContext() {
    if (watertight) set(0, direction);
  }
  // A packet of `count` rays, padded to 16 lanes with the first, as the packets are.
  // `coherent` (camera rays) lets Embree use its coherent traversal. Shadow rays converging on a
  // light must not: with the flag, rtcOccluded16 never returned on some of their packets
  // (Embree 3.13.5: a 10 M-triangle compact BVH, and an instanced glTF scene).
  ShearedContext(bool watertight, const Ray* rays, int count, bool coherent = true) : ShearedContext() {
    embree.flags = coherent ? RTC_INTERSECT_CONTEXT_FLAG_COHERENT : RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT;
    if (watertight)
      for (int i = 0; i < 16; ++i) set(unsigned(i), rays[i < count ? i : 0].direction);
  }
  // Lane `lane` is the ray with `direction`; lanes must be set in order from 0.
  void set(unsigned lane, const Vec3& direction) {
    lanes[lane] = {direction.x, direction.y, direction.z, ray_shear(direction)};
    count = lane + 1;
  }
};

// Bytes an Embree device holds, kept up to date by its memory-monitor callback.
struct EmbreeMemoryCounter {
  std::atomic<int64_t> bytes{0};
  std::atomic<int64_t> peak_bytes{0};
  // Installs the callback on `device`; the counter must outlive the device.
  void attach(RTCDevice device);
};

}  // namespace durer
