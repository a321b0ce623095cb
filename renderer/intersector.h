// The one intersection interface. Shading and the sample loop see only this; each backend
// implements it and declares its own options and factory beside it
// (renderer/embree/embree_intersector.h, renderer/naive/naive_intersector.h).
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "renderer/ray.h"

namespace durer {


class Intersector {
 public:
  virtual ~Intersector() = default;
  // Closest hit in (ray.t_min, ray.t_max); false on a miss.
  virtual bool intersect(const Ray& ray, Hit& hit) const = 0;
  // Any hit in (ray.t_min, ray.t_max): for shadow rays, which need no closest hit.
  virtual bool occluded(const Ray& ray) const = 0;
  // Closest hits of up to kPacketSize coherent rays (neighbouring camera rays). A backend
  // may trace them as one packet; the default traces them one by one. found[i] says
  // whether hits[i] is valid.
  static constexpr int kPacketSize = 16;
  virtual void intersect_packet(const Ray* rays, int count, Hit* hits, bool* found) const {
    for (int i = 0; i < count; ++i) found[i] = intersect(rays[i], hits[i]);
  }
  // Whether each of up to kPacketSize coherent shadow rays is occluded (those of a packet of
  // camera hits towards one light). The default tests them one by one.
  virtual void occluded_packet(const Ray* rays, int count, bool* blocked) const {
    for (int i = 0; i < count; ++i) blocked[i] = occluded(rays[i]);
  }
  virtual std::string name() const = 0;
};

}  // namespace durer
