// An Intersector that records the rays it is asked to trace, for replaying them later
// (the benchmark's bare-Embree limit): it passes every call on to the backend it wraps and
// keeps a copy of the rays in a buffer per thread, sorted by the kind of query.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <vector>

#include "renderer/intersector.h"

namespace durer {

// A group of coherent camera rays, as the sample loop handed it to intersect_packet().
struct RecordedPacket {
  std::array<Ray, Intersector::kPacketSize> rays;
  uint8_t count = 0;        // rays[0..count) are valid
  uint16_t found_mask = 0;  // bit i: rays[i] hit something
};

// Every ray of a render by kind, each thread's rays in the order that thread traced them.
struct RecordedRays {
  std::vector<Ray> closest;             // intersect(): reflected, refracted, unpacketed camera rays
  std::vector<uint8_t> closest_found;   // 1 where the backend found a hit
  std::vector<Ray> shadow;              // occluded()
  std::vector<uint8_t> shadow_blocked;  // 1 where the backend found the ray occluded
  std::vector<RecordedPacket> packets;  // intersect_packet(): camera rays in their 4x4 groups
  // occluded_packet(): the shadow rays of such a group towards one light; found_mask holds
  // which were occluded.
  std::vector<RecordedPacket> shadow_packets;

  uint64_t packet_ray_count() const;
  uint64_t shadow_packet_ray_count() const;
  uint64_t shadow_ray_count() const { return shadow.size() + shadow_packet_ray_count(); }
  uint64_t total() const { return closest.size() + shadow_ray_count() + packet_ray_count(); }
  void append(RecordedRays&& other);
};

class RecordingIntersector final : public Intersector {
 public:
  explicit RecordingIntersector(const Intersector& backend);
  ~RecordingIntersector() override;

  bool intersect(const Ray& ray, Hit& hit) const override;
  bool occluded(const Ray& ray) const override;
  void intersect_packet(const Ray* rays, int count, Hit* hits, bool* found) const override;
  void occluded_packet(const Ray* rays, int count, bool* blocked) const override;
  std::string name() const override;

  // The rays recorded so far, every thread's buffer one after another; the buffers are
  // emptied. Call it while no thread is tracing.
  RecordedRays take_recording();

 private:
  struct PerThread;
  const Intersector& backend_;
  std::unique_ptr<PerThread> buffers_;
};

}  // namespace durer
