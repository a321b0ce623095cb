#include "renderer/recording_intersector.h"

#include <iterator>

#include <tbb/enumerable_thread_specific.h>

namespace durer {

namespace {
template <typename T>
void move_append(std::vector<T>& to, std::vector<T>& from) {
  if (to.empty()) {
    to = std::move(from);
  } else {
    to.insert(to.end(), std::make_move_iterator(from.begin()), std::make_move_iterator(from.end()));
  }
  from = {};
}
}  // namespace

uint64_t RecordedRays::packet_ray_count() const {
  uint64_t n = 0;
  for (const RecordedPacket& p : packets) n += p.count;
  return n;
}

uint64_t RecordedRays::shadow_packet_ray_count() const {
  uint64_t n = 0;
  for (const RecordedPacket& p : shadow_packets) n += p.count;
  return n;
}

void RecordedRays::append(RecordedRays&& other) {
  move_append(closest, other.closest);
  move_append(closest_found, other.closest_found);
  move_append(shadow, other.shadow);
  move_append(shadow_blocked, other.shadow_blocked);
  move_append(packets, other.packets);
  move_append(shadow_packets, other.shadow_packets);
}

struct RecordingIntersector::PerThread {
  tbb::enumerable_thread_specific<RecordedRays> rays;
};

RecordingIntersector::RecordingIntersector(const Intersector& backend)
    : backend_(backend), buffers_(std::make_unique<PerThread>()) {}

RecordingIntersector::~RecordingIntersector() = default;

bool RecordingIntersector::intersect(const Ray& ray, Hit& hit) const {
  const bool found = backend_.intersect(ray, hit);
  RecordedRays& mine = buffers_->rays.local();
  mine.closest.push_back(ray);
  mine.closest_found.push_back(found);
  return found;
}

bool RecordingIntersector::occluded(const Ray& ray) const {
  const bool blocked = backend_.occluded(ray);
  RecordedRays& mine = buffers_->rays.local();
  mine.shadow.push_back(ray);
  mine.shadow_blocked.push_back(blocked);
  return blocked;
}

namespace {
// A packet's rays with what the backend found for each (hit, or occluded).
RecordedPacket record_packet(const Ray* rays, int count, const bool* found) {
  RecordedPacket packet;
  packet.count = uint8_t(count);
  for (int i = 0; i < count; ++i) {
    packet.rays[size_t(i)] = rays[i];
    if (found[i]) packet.found_mask |= uint16_t(1u << i);
  }
  return packet;
}
}  // namespace

void RecordingIntersector::intersect_packet(const Ray* rays, int count, Hit* hits, bool* found) const {
  backend_.intersect_packet(rays, count, hits, found);
  buffers_->rays.local().packets.push_back(record_packet(rays, count, found));
}

void RecordingIntersector::occluded_packet(const Ray* rays, int count, bool* blocked) const {
  backend_.occluded_packet(rays, count, blocked);
  buffers_->rays.local().shadow_packets.push_back(record_packet(rays, count, blocked));
}

std::string RecordingIntersector::name() const { return backend_.name() + " (recording)"; }

RecordedRays RecordingIntersector::take_recording() {
  RecordedRays all;
  for (RecordedRays& mine : buffers_->rays) all.append(std::move(mine));
  buffers_->rays.clear();
  return all;
}

}  // namespace durer
