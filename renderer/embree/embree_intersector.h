// The Embree backend: Embree's BVH over the scene's triangles, with spheres and cones as user
// geometry. Its options live here with it; no other header names Embree.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>

#include "renderer/intersector.h"

namespace durer {

class Scene;

// What building Embree's BVH cost: the time of the build and the bytes Embree itself
// allocated, as its memory-monitor callback (rtcSetDeviceMemoryMonitorFunction) counts them.
// Buffers shared with the Scene (vertices, indices) are the Scene's and not counted here.
struct EmbreeBuildStats {
  double build_seconds = 0;
  double cpu_seconds = 0;  // CPU time of all the build's threads (steadier on shared cores)
  int64_t bytes = 0;       // held once the build is done: BVH and primitive data, with the
                           // watertight mode's triangle groups (40 bytes per triangle)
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
  // Triangles as Embree user geometry with durer's watertight test (Woop, Benthin and Wald
  // 2013, renderer/watertight_triangle.h) instead of Embree's own triangles. On by default:
  // Embree's robust triangles let about one ray in 3,000 aimed at a shared vertex pass
  // through the mesh, the watertight test none (docs/stability.md). Off
  // (`--triangles embree`) trades that for Embree's faster native triangle test.
  bool watertight_triangles = true;
  EmbreeBuildStats* build_stats = nullptr;  // when set, filled in by the build
};

// Auto's choices. Compact above 5 M triangles: the BVH shrinks from about 66 to 36 bytes per
// triangle (../shared/REFERENCE.md), which matters more there than the slower traversal.
// Quality: high (spatial splits) below 100 k triangles, where it costs little; medium up to
// 20 M; low beyond, where the build time dominates a preview.
bool choose_compact(EmbreeOptions::Compact choice, size_t triangles);
EmbreeOptions::BuildQuality choose_build_quality(EmbreeOptions::BuildQuality choice, size_t triangles);

// Builds Embree's BVH over the scene. The scene must outlive the intersector and stay
// unchanged: its mesh buffers are shared with Embree, not copied.
std::unique_ptr<Intersector> make_embree_intersector(const Scene& scene, const EmbreeOptions& options = {});

}  // namespace durer
