// The BSDF a material has at a shading point: the one place that maps a Material's model
// (renderer/material.h MaterialModel) onto an implementation of the BSDF interface, for every
// integrator. The BSDF is built in caller-owned storage, so that shading allocates nothing.
#pragma once

#include <algorithm>
#include <cstddef>
#include <new>
#include <optional>
#include <type_traits>

#include "renderer/material.h"
#include "renderer/random.h"
#include "renderer/ray.h"
#include "renderer/vector.h"
#include "shading/bsdf.h"
#include "shading/bsdfs.h"

namespace durer {

// Room for any one of the BSDFs make_bsdf builds. A raw buffer rather than a std::variant:
// GCC 12 zero-fills a variant's whole storage (the size of GltfBSDF, about 700 bytes) when it
// is constructed, and Whitted's direct lighting builds one per shading point, so that the
// fill alone took 3% of a render of balls.nff.
class BSDFStorage {
 public:
  BSDFStorage() = default;
  BSDFStorage(const BSDFStorage&) = delete;
  BSDFStorage& operator=(const BSDFStorage&) = delete;
  ~BSDFStorage() { reset(); }

  const BSDF& get() const { return *bsdf_; }
  template <class B, class... Args>
  const BSDF& emplace(Args&&... args) {
    static_assert(std::is_base_of_v<BSDF, B> && sizeof(B) <= kBytes && alignof(B) <= kAlign,
                  "BSDFStorage: enlarge kBytes for this BSDF");
    reset();
    B* b = new (bytes_) B(std::forward<Args>(args)...);
    bsdf_ = b;
    return *b;
  }

 private:
  static constexpr size_t kBytes =
      std::max({sizeof(PhongBSDF), sizeof(LambertBSDF), sizeof(ConductorBSDF), sizeof(DielectricBSDF), sizeof(GltfBSDF)});
  static constexpr size_t kAlign = std::max({alignof(PhongBSDF), alignof(LambertBSDF), alignof(ConductorBSDF),
                                             alignof(DielectricBSDF), alignof(GltfBSDF)});
  void reset() {
    if (bsdf_) bsdf_->~BSDF();
    bsdf_ = nullptr;
  }
  alignas(kAlign) unsigned char bytes_[kBytes];
  BSDF* bsdf_ = nullptr;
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

// Room for the material a textured hit evaluates. Not a std::optional<Material>: GCC 12
// zero-fills an optional's whole storage when it is constructed (Material is about 600 bytes),
// and the path integrator makes one per bounce, textured or not: 18% of its own time on
// rough_materials.json went into that memset.
class MaterialScratch {
 public:
  MaterialScratch() {}
  ~MaterialScratch() { reset(); }
  MaterialScratch(const MaterialScratch&) = delete;
  MaterialScratch& operator=(const MaterialScratch&) = delete;
  const Material& emplace(Material&& m) {
    reset();
    new (&slot_.value) Material(std::move(m));
    engaged_ = true;
    return slot_.value;
  }

 private:
  void reset() {
    if (engaged_) slot_.value.~Material();
    engaged_ = false;
  }
  union Slot {
    Slot() {}
    ~Slot() {}
    Material value;
  } slot_;
  bool engaged_ = false;
};

// The material at a hit with its textures applied: `stored` itself when it has none, else
// evaluated into `scratch`.
inline const Material& material_at_hit(const Material& stored, const Hit& hit, MaterialScratch& scratch) {
  if (!stored.textured()) return stored;
  return scratch.emplace(stored.at(hit.attributes));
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
