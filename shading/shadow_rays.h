// Shadow rays through surfaces with holes: the visibility test both integrators share.
#pragma once

#include "renderer/intersector.h"
#include "renderer/random.h"
#include "renderer/ray.h"
#include "renderer/ray_offset.h"
#include "renderer/scene.h"

namespace durer {

// Whether `ray` (towards a point, t_max finite, or without end) is stopped before its end.
// Surfaces with holes (alpha masks, blends) let it through where they are open, up to
// kMaxHolePasses of them; a scene without such materials (`has_holes` false) pays one
// occluded() call.
bool shadow_ray_blocked(const Intersector& intersector, const Scene& scene, bool has_holes, const Ray& ray,
                        Pcg32& rng, const RayOffsetPolicy& policy);

}  // namespace durer
