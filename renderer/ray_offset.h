// Spawning secondary rays without self-intersection and without a fixed epsilon.
#pragma once

#include <algorithm>

#include "renderer/ray.h"

namespace durer {

// Relative size of the offset: a bound on the rounding error of a reconstructed hit point
// and of the backend's own intersection arithmetic, in units of the primitive's coordinate
// magnitude. pbrt-v4 (Pharr, Jakob, Humphreys, §6.8) bounds the barycentric reconstruction
// by gamma(7) ~ 7 ulps; Wächter & Binder (Ray Tracing Gems ch. 6) offset by 256 ulps. This
// sits between them: 2^-17, about 64 ulps of the magnitude.
inline constexpr float kRelativeOffset = 1.0f / 131072.0f;

// The origin for a ray leaving `hit` in `direction`: pushed off the surface along the
// geometric normal, to the side the ray leaves on, by the hit's error bound. The bound
// scales with the magnitude of the primitive's coordinates, so it holds at every scene
// scale and far from the origin, unlike a fixed epsilon.
inline Vec3 spawn_ray_origin(const Hit& hit, const Vec3& direction) {
  const float side = dot(direction, hit.geometric_normal) > 0 ? 1.0f : -1.0f;
  return hit.point + hit.geometric_normal * (side * hit.offset_scale);
}

// How secondary rays avoid re-hitting the surface they leave. durer's default is the error
// bound above; the others are the classic methods, kept so that the stability study can
// show where they fail.
struct RayOffsetPolicy {
  enum class Kind {
    ErrorBound,    // origin pushed off along the normal by the hit's error bound (default)
    FixedEpsilon,  // the lecture's fixed epsilon: origin on the surface, t_min = epsilon
    None,          // origin on the surface, t_min = 0: shows raw acne
  };
  Kind kind = Kind::ErrorBound;
  float epsilon = 1e-4f;  // world-space distance along the ray, for FixedEpsilon
};

// A secondary ray from `hit` along `direction`, written over `ray` itself, keeping its time:
// the next segment of a path, each field stored once, in place. (`ray = spawn_ray(...)` built
// the new ray in a temporary, in 8- and 4-byte stores, and copied it with 16-byte loads that
// cannot take their data from those stores: the stall was 16% of the path integrator's own
// time.)
inline void respawn_ray(Ray& ray, const Hit& hit, const Vec3& direction, const RayOffsetPolicy& policy = {}) {
  const Vec3 d = direction;  // before `ray` is written: `direction` may be ray.direction
  Vec3 origin = hit.point;
  float t_min = 0.0f;
  if (policy.kind == RayOffsetPolicy::Kind::ErrorBound) {
    origin = spawn_ray_origin(hit, d);
  } else if (policy.kind == RayOffsetPolicy::Kind::FixedEpsilon) {
    t_min = policy.epsilon / length(d);
  }
  ray.origin = origin;
  ray.direction = d;
  ray.t_min = t_min;
  ray.t_max = std::numeric_limits<float>::infinity();
}

inline Ray spawn_ray(const Hit& hit, const Vec3& direction, float time, const RayOffsetPolicy& policy = {}) {
  Ray ray;
  ray.time = time;
  respawn_ray(ray, hit, direction, policy);
  return ray;
}

// A shadow ray from `hit` to a point; it stops short of the point itself.
inline Ray spawn_ray_to(const Hit& hit, const Vec3& target, float time, const RayOffsetPolicy& policy = {}) {
  Ray ray;
  ray.time = time;
  if (policy.kind == RayOffsetPolicy::Kind::ErrorBound) {
    ray.origin = spawn_ray_origin(hit, target - hit.point);
    ray.direction = target - ray.origin;
    ray.t_max = 1.0f - 1e-4f;
  } else {
    ray.origin = hit.point;
    ray.direction = target - hit.point;
    const float eps = policy.kind == RayOffsetPolicy::Kind::FixedEpsilon ? policy.epsilon / length(ray.direction) : 0;
    ray.t_min = eps;
    ray.t_max = 1.0f - std::max(eps, 1e-4f);
  }
  return ray;
}

}  // namespace durer
