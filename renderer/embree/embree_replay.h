// The bare-Embree limit: the rays a render traced (RecordingIntersector), traced again by
// Embree alone, with nothing of durer's around them (no hit record, no shading), on all the
// threads TBB allows. What the renderer reaches against this is the cost of everything that
// is not traversal.
#pragma once

#include <cstdint>
#include <string>

#include "renderer/embree/embree_intersector.h"
#include "renderer/intersector.h"
#include "renderer/recording_intersector.h"

namespace durer {

class Scene;

struct ReplayPass {
  double seconds = 0;          // wall-clock, median over the repeats
  double cpu_seconds = 0;      // CPU time of the process (all threads), median over the repeats
  uint64_t rays = 0;
  uint64_t hits = 0;           // hits (closest) or occluded rays (shadow) found by the replay
  uint64_t disagreements = 0;  // rays whose hit/miss differs from the recording
  double rays_per_second() const { return seconds > 0 ? double(rays) / seconds : 0; }
};

struct BareEmbreeReplay {
  double build_seconds = 0;
  ReplayPass closest;          // rtcIntersect1 over RecordedRays::closest
  ReplayPass shadow;           // rtcOccluded1 over RecordedRays::shadow
  ReplayPass shadow_packets;   // rtcOccluded16 over RecordedRays::shadow_packets, one call per packet
  ReplayPass primary_packets;  // rtcIntersect16 over RecordedRays::packets, one call per packet
  ReplayPass primary_single;   // rtcIntersect1 over the same camera rays one by one
  // The whole recording as the renderer traced it: closest + shadow + both kinds of packets.
  uint64_t rays() const { return closest.rays + shadow.rays + shadow_packets.rays + primary_packets.rays; }
  double seconds() const { return closest.seconds + shadow.seconds + shadow_packets.seconds + primary_packets.seconds; }
  double cpu_seconds() const {
    return closest.cpu_seconds + shadow.cpu_seconds + shadow_packets.cpu_seconds + primary_packets.cpu_seconds;
  }
};

// Builds Embree's BVH over `scene` exactly as make_embree_intersector() does and traces
// `rays` with it, `repeats` times; each pass's time is the median. CPU time is given beside
// wall-clock time because it hardly moves when other processes share the cores.
BareEmbreeReplay replay_with_bare_embree(const Scene& scene, const RecordedRays& rays, const EmbreeOptions& options,
                                         int repeats);

// The textbook Embree build of the scene's triangle meshes, for the bench to pair with
// durer's own: a fresh device, one RTC_GEOMETRY_TYPE_TRIANGLE per mesh on shared vertex and
// index buffers, and the scene flags and build quality that `options` choose (robust,
// compact, quality) as make_embree_intersector() would, then rtcCommitScene. Wall-clock and
// CPU seconds from the device's creation to the commit's return, as EmbreeBuildStats counts.
// Meshes only (spheres, cones and instances are durer's own geometry).
struct BareBuild {
  double seconds = 0, cpu_seconds = 0;
};
BareBuild bare_embree_triangle_build(const Scene& scene, const EmbreeOptions& options);

// "3.13.5": the Embree that durer is built against.
std::string embree_version();

}  // namespace durer
