#include "renderer/embree/embree_intersector.h"
#include "renderer/embree/embree_replay.h"

#include <embree3/rtcore.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <utility>
#include <stdexcept>
#include <vector>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "renderer/embree/embree_scene.h"
#include "renderer/scene.h"
#include "renderer/threading.h"

namespace durer {
namespace {

// Rays per task: enough to make TBB's scheduling negligible, few enough to balance.
constexpr size_t kGrain = 512;

void to_embree(const Ray& r, RTCRay& ray) {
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

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : v[v.size() / 2];
}

// A replayed packet's answers (lane k found a hit, or was occluded): counted as hits, and as
// disagreements where they differ from what the renderer's trace recorded.
template <typename Answer>
void tally_packet(const RecordedPacket& p, Answer answer, uint64_t& hits, uint64_t& disagree) {
  for (int k = 0; k < p.count; ++k) {
    const bool a = answer(k);
    hits += a;
    disagree += a != bool((p.found_mask >> k) & 1u);
  }
}

// Runs `trace(i, hits, disagreements)` for i in [0, n) on TBB's threads; returns the wall
// and CPU seconds it took.
template <typename Trace>
std::pair<double, double> timed_parallel_pass(size_t n, ReplayPass& pass, Trace trace) {
  std::atomic<uint64_t> hits{0}, disagreements{0};
  const double cpu_start = process_cpu_seconds();
  const auto start = std::chrono::steady_clock::now();
  tbb::parallel_for(tbb::blocked_range<size_t>(0, n, kGrain), [&](const tbb::blocked_range<size_t>& range) {
    enable_flush_denormals_on_this_thread();
    uint64_t my_hits = 0, my_disagreements = 0;
    for (size_t i = range.begin(); i != range.end(); ++i) trace(i, my_hits, my_disagreements);
    hits += my_hits;
    disagreements += my_disagreements;
  });
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const double cpu_seconds = process_cpu_seconds() - cpu_start;
  pass.hits = hits;
  pass.disagreements = disagreements;
  return {seconds, cpu_seconds};
}

// Wall and CPU times of the repeats of one pass.
struct PassTimes {
  std::vector<double> wall, cpu;
  void add(std::pair<double, double> t) {
    wall.push_back(t.first);
    cpu.push_back(t.second);
  }
  void store_medians(ReplayPass& pass) const {
    pass.seconds = median(wall);
    pass.cpu_seconds = median(cpu);
  }
};

}  // namespace

BareBuild bare_embree_triangle_build(const Scene& scene, const EmbreeOptions& options) {
  if (!scene.spheres.empty() || !scene.cones.empty() || !scene.instances.empty())
    throw std::invalid_argument("bare_embree_triangle_build: the scene must hold triangle meshes only");
  size_t triangles = 0;
  for (const TriangleMesh& m : scene.meshes) triangles += m.indices.size() / 3;
  const auto start = std::chrono::steady_clock::now();
  const double cpu_start = process_cpu_seconds();
  RTCDevice device = rtcNewDevice(nullptr);
  if (!device) throw std::runtime_error("Embree: cannot create a device");
  RTCScene handle = new_embree_scene(device, options, triangles);
  for (const TriangleMesh& m : scene.meshes) {
    RTCGeometry g = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
    // Embree reads 16 bytes at the last vertex: Scene::finalize reserves a spare one.
    rtcSetSharedGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, m.positions.data(), 0, sizeof(Vec3),
                               m.positions.size());
    rtcSetSharedGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, m.indices.data(), 0,
                               3 * sizeof(uint32_t), m.indices.size() / 3);
    rtcCommitGeometry(g);
    rtcAttachGeometry(handle, g);
    rtcReleaseGeometry(g);
  }
  rtcCommitScene(handle);
  BareBuild b;
  b.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  b.cpu_seconds = process_cpu_seconds() - cpu_start;
  rtcReleaseScene(handle);
  rtcReleaseDevice(device);
  return b;
}

BareEmbreeReplay replay_with_bare_embree(const Scene& scene, const RecordedRays& rays, const EmbreeOptions& options,
                                         int repeats) {
  RTCDevice device = rtcNewDevice(nullptr);
  if (!device) throw std::runtime_error("Embree: cannot create a device");
  BareEmbreeReplay result;
  const auto build_start = std::chrono::steady_clock::now();
  EmbreeGeometryStore store;
  RTCScene handle = build_embree_scene(device, scene, options, store);
  const bool watertight = any_watertight_mesh(scene, options.triangles);
  result.build_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - build_start).count();

  // The camera rays flattened, for the one-by-one pass, with what their packet found.
  std::vector<Ray> primary;
  std::vector<uint8_t> primary_found;
  for (const RecordedPacket& p : rays.packets)
    for (int i = 0; i < p.count; ++i) {
      primary.push_back(p.rays[size_t(i)]);
      primary_found.push_back((p.found_mask >> i) & 1u);
    }

  result.closest.rays = rays.closest.size();
  result.shadow.rays = rays.shadow.size();
  result.shadow_packets.rays = rays.shadow_packet_ray_count();
  result.primary_packets.rays = result.primary_single.rays = primary.size();
  PassTimes closest_s, shadow_s, shadow_packets_s, packets_s, single_s;
  for (int r = 0; r < std::max(repeats, 1); ++r) {
    closest_s.add(timed_parallel_pass(rays.closest.size(), result.closest, [&](size_t i, uint64_t& hits,
                                                                                   uint64_t& disagree) {
      ShearedContext context(watertight, rays.closest[i].direction);
      RTCRayHit rayhit;
      to_embree(rays.closest[i], rayhit.ray);
      rayhit.hit.geomID = RTC_INVALID_GEOMETRY_ID;
      rayhit.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
      rtcIntersect1(handle, &context.embree, &rayhit);
      const bool found = rayhit.hit.geomID != RTC_INVALID_GEOMETRY_ID;
      hits += found;
      disagree += found != bool(rays.closest_found[i]);
    }));
    shadow_s.add(timed_parallel_pass(rays.shadow.size(), result.shadow, [&](size_t i, uint64_t& hits,
                                                                                uint64_t& disagree) {
      ShearedContext context(watertight, rays.shadow[i].direction);
      RTCRay ray;
      to_embree(rays.shadow[i], ray);
      rtcOccluded1(handle, &context.embree, &ray);
      const bool blocked = ray.tfar < 0;
      hits += blocked;
      disagree += blocked != bool(rays.shadow_blocked[i]);
    }));
    shadow_packets_s.add(timed_parallel_pass(rays.shadow_packets.size(), result.shadow_packets, [&](size_t i,
                                                                                                  uint64_t& hits,
                                                                                                  uint64_t& disagree) {
      const RecordedPacket& p = rays.shadow_packets[i];
      alignas(64) int valid[16];
      alignas(64) RTCRay16 packet;
      fill_ray16(p.rays.data(), p.count, valid, packet);
      ShearedContext context(watertight, p.rays.data(), p.count, /*coherent=*/false);
      rtcOccluded16(valid, handle, &context.embree, &packet);
      tally_packet(p, [&](int k) { return packet.tfar[k] < 0; }, hits, disagree);
    }));
    packets_s.add(timed_parallel_pass(rays.packets.size(), result.primary_packets, [&](size_t i,
                                                                                           uint64_t& hits,
                                                                                           uint64_t& disagree) {
      const RecordedPacket& p = rays.packets[i];
      alignas(64) int valid[16];
      alignas(64) RTCRayHit16 packet;
      fill_rayhit16(p.rays.data(), p.count, valid, packet);
      ShearedContext context(watertight, p.rays.data(), p.count);
      rtcIntersect16(valid, handle, &context.embree, &packet);
      tally_packet(p, [&](int k) { return packet.hit.geomID[k] != RTC_INVALID_GEOMETRY_ID; }, hits, disagree);
    }));
    single_s.add(timed_parallel_pass(primary.size(), result.primary_single, [&](size_t i, uint64_t& hits,
                                                                                    uint64_t& disagree) {
      ShearedContext context(watertight, primary[i].direction);
      RTCRayHit rayhit;
      to_embree(primary[i], rayhit.ray);
      rayhit.hit.geomID = RTC_INVALID_GEOMETRY_ID;
      rayhit.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
      rtcIntersect1(handle, &context.embree, &rayhit);
      const bool found = rayhit.hit.geomID != RTC_INVALID_GEOMETRY_ID;
      hits += found;
      disagree += found != bool(primary_found[i]);
    }));
  }
  closest_s.store_medians(result.closest);
  shadow_s.store_medians(result.shadow);
  shadow_packets_s.store_medians(result.shadow_packets);
  packets_s.store_medians(result.primary_packets);
  single_s.store_medians(result.primary_single);
  rtcReleaseScene(handle);
  rtcReleaseDevice(device);
  return result;
}

std::string embree_version() { return RTC_VERSION_STRING; }

}  // namespace durer
