// The BSDF a material has at a shading point: the one place that maps a Material's model
// (renderer/material.h MaterialModel) onto an implementation of the BSDF interface, for every
// integrator. The BSDF is built in caller-owned storage, so that shading allocates nothing.
#pragma once

#include <optional>
#include <variant>

#include "renderer/material.h"
#include "renderer/random.h"
#include "renderer/ray.h"
#include "renderer/vector.h"
#include "shading/bsdf.h"
#include "shading/bsdfs.h"

namespace durer {

class BSDFStorage {
 public:
  const BSDF& get() const {
    return *std::visit([](const auto& b) -> const BSDF* {
      if constexpr (std::is_same_v<std::decay_t<decltype(b)>, std::monostate>) {
        return nullptr;
      } else {
        return &b;
      }
    }, bsdf_);
  }
  template <class B, class... Args>
  const BSDF& emplace(Args&&... args) {
    return bsdf_.template emplace<B>(std::forward<Args>(args)...);
  }

 private:
  std::variant<std::monostate, PhongBSDF, LambertBSDF, ConductorBSDF, DielectricBSDF, GltfBSDF> bsdf_;
};

// The BSDF of material `m` (textures already applied) at `hit`, seen from the unit direction
// `wo` (towards the viewer). `eta` is the index ratio across a dielectric surface, inside over
// outside (the media on both sides, as the integrator's medium stack knows them). Reflective
// models get the shading normal turned to the viewer's side; dielectrics the surface's front
// normal with `eta` as given.
const BSDF& make_bsdf(const Material& m, const Hit& hit, const Vec3& wo, float eta, BSDFStorage& storage);

// The shading normal on the side of the surface unit direction `wo` leaves from (the
// geometric normal stands in where the interpolated one faces away, near silhouettes).
Vec3 viewer_side_normal(const Hit& hit, const Vec3& wo);

// The material at a hit with its textures applied: `stored` itself when it has none, else
// evaluated into `scratch`.
inline const Material& material_at_hit(const Material& stored, const Hit& hit, std::optional<Material>& scratch) {
  if (!stored.textured()) return stored;
  scratch.emplace(stored.at(hit.attributes));
  return *scratch;
}

// A ray passes at most this many open surfaces (alpha-masked leaves, say); beyond, the next
// surface counts as solid, which bounds the recursion.
inline constexpr int kMaxHolePasses = 256;

// Whether a ray that hit a surface with holes goes on through it: always where an alpha mask
// is open, with probability 1 − alpha where the surface blends (so the estimate stays
// unbiased), never where it is opaque. Culled back faces are none of this: the intersector
// never reports them (Material::cull_back_faces).
inline bool passes_through_hole(const Material& m, const Hit& hit, Pcg32& rng) {
  if (!m.has_holes()) return false;
  const float c = m.coverage(hit.attributes);
  if (c >= 1.0f) return false;
  return c <= 0.0f || rng.next_float() >= c;
}

}  // namespace durer
