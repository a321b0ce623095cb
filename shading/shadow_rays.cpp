#include "shading/shadow_rays.h"

#include <cmath>

#include "shading/material_bsdf.h"

namespace durer {

bool shadow_ray_blocked(const Intersector& intersector, const Scene& scene, bool has_holes, const Ray& ray,
                        Pcg32& rng, const RayOffsetPolicy& policy) {
  if (!has_holes) return intersector.occluded(ray);
  Ray shadow = ray;
  // Towards a point (t_max finite) or along a direction without end (directional lights).
  const bool bounded = std::isfinite(shadow.t_max);
  const Vec3 target = bounded ? shadow.origin + shadow.direction * shadow.t_max : Vec3(0.0f);
  for (int pass = 0; pass <= kMaxHolePasses; ++pass) {
    Hit blocker;
    if (!intersector.intersect(shadow, blocker)) return false;
    if (!passes_through_hole(scene.materials[blocker.material], blocker, rng)) return true;
    // On through the hole, to the same end.
    shadow = bounded ? spawn_ray_to(blocker, target, shadow.time, policy)
                     : spawn_ray(blocker, shadow.direction, shadow.time, policy);
  }
  return true;
}

}  // namespace durer
