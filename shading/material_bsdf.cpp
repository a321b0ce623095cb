#include "shading/material_bsdf.h"

namespace durer {

Vec3 viewer_side_normal(const Hit& hit, const Vec3& wo) {
  const bool front = dot(wo, hit.geometric_normal) > 0;
  const Vec3 n = front ? hit.shading_normal : -hit.shading_normal;
  if (dot(n, wo) > 0) return n;
  return front ? hit.geometric_normal : -hit.geometric_normal;
}

const BSDF& make_bsdf(const Material& m, const Hit& hit, const Vec3& wo, float eta, BSDFStorage& storage) {
  const Vec3 n = viewer_side_normal(hit, wo);
  // PhongBSDF's eta is the ratio across the surface from wo's side.
  const bool front = dot(wo, hit.geometric_normal) > 0;
  return storage.emplace<PhongBSDF>(m, n, m.is_dielectric() ? (front ? eta : 1.0f / eta) : 1.0f);
}

}  // namespace durer
