// The Embree backend: Embree's BVH over the scene's triangles, with spheres and cones as user
// geometry. Its options live here with it; no other header names Embree.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include "renderer/intersector.h"

namespace durer {

class Scene;
struct TriangleMesh;
struct Material;

// What building Embree's BVH cost: the time of the build and the bytes Embree itself
// allocated, as its memory-monitor callback (rtcSetDeviceMemoryMonitorFunction) counts them.
// Buffers shared with the Scene (vertices, indices) are the Scene's and not counted here.
struct EmbreeBuildStats {
  double build_seconds = 0;
  double cpu_seconds = 0;  // CPU time of all the build's threads (steadier on shared cores)
  int64_t bytes = 0;       // held once the build is done: BVH and primitive data, with the
                           // watertight mode's triangle groups (44 bytes per triangle: 176 per group of four)
  int64_t peak_bytes = 0;  // most held at any moment during the build
};

struct EmbreeOptions {
  bool robust = true;    // RTC_SCENE_FLAG_ROBUST: no traversal short-cuts that lose hits
  // RTC_SCENE_FLAG_COMPACT (smaller BVH, slower traversal) and the BVH build quality. Auto
  // chooses by the scene's triangle count (choose_compact, choose_build_quality).
  enum class Compact : uint8_t { Auto, On, Off };
  enum class BuildQuality : uint8_t { Auto, Low, Medium, High };
  Compact compact = Compact::Auto;
  BuildQuality build_quality = BuildQuality::Auto;
  // Which triangle test a mesh gets.
  // - Watertight: durer's test (Woop, Benthin and Wald 2013, renderer/watertight_triangle.h)
  //   as Embree user geometry; no ray passes between triangles, even exactly at a shared
  //   vertex.
  // - Embree: Embree's own robust triangles, about 2x faster per ray, which let about one ray
  //   in 3,000 aimed exactly at a shared vertex through the mesh (docs/stability.md).
  // - Auto (the default): the watertight test for meshes that bound a medium (a dielectric
  //   that is not thin-walled), where a ray slipping through the surface would carry the wrong
  //   medium, index and absorption for the rest of its path; Embree's triangles elsewhere,
  //   where such a ray shows at most as one sample seeing what lies behind the surface, as
  //   Cycles and Mitsuba 3 accept.
  enum class Triangles : uint8_t { Auto, Watertight, Embree };
  Triangles triangles = Triangles::Auto;
  EmbreeBuildStats* build_stats = nullptr;  // when set, filled in by the build
};

// Auto's choices. Compact above 5 M triangles: the BVH shrinks from about 66 to 36 bytes per
// triangle (../shared/REFERENCE.md), which matters more there than the slower traversal.
// Quality: high (spatial splits) below 100 k triangles, where it costs little; medium up to
// 20 M; low beyond, where the build time dominates a preview.
bool choose_compact(EmbreeOptions::Compact choice, size_t triangles);
EmbreeOptions::BuildQuality choose_build_quality(EmbreeOptions::BuildQuality choice, size_t triangles);

// Whether `mesh` gets durer's watertight triangle test under `choice` (see Triangles).
bool uses_watertight_test(const TriangleMesh& mesh, const std::vector<Material>& materials,
                          EmbreeOptions::Triangles choice);

// Whether any of the scene's meshes (instanced ones included) gets the watertight test: rays
// then carry its per-ray shear.
bool any_watertight_mesh(const Scene& scene, EmbreeOptions::Triangles choice);

// Builds Embree's BVH over the scene. The scene must outlive the intersector and stay
// unchanged: its mesh buffers are shared with Embree, not copied.
std::unique_ptr<Intersector> make_embree_intersector(const Scene& scene, const EmbreeOptions& options = {});

}  // namespace durer
