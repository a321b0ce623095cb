#include "shading/material_bsdf.h"

namespace durer {

Vec3 viewer_side_normal(const Hit& hit, const Vec3& wo) {
  const bool front = dot(wo, hit.geometric_normal) > 0;
  const Vec3 n = front ? hit.shading_normal : -hit.shading_normal;
  if (dot(n, wo) > 0) return n;
  return front ? hit.geometric_normal : -hit.geometric_normal;
}

namespace {

// The shading normal on the front (the geometric normal's side), for BSDFs that see both.
Vec3 front_normal(const Hit& hit) {
  return dot(hit.shading_normal, hit.geometric_normal) > 0 ? hit.shading_normal : hit.geometric_normal;
}

}  // namespace

const BSDF& make_bsdf(const Material& m, const Hit& hit, const Vec3& wo, float eta, BSDFStorage& storage) {
  const Vec3 n = viewer_side_normal(hit, wo);
  switch (m.model) {
    case MaterialModel::NffPhong:
    case MaterialModel::Phong: {
      // PhongBSDF's eta is the ratio across the surface from wo's side.
      const bool front = dot(wo, hit.geometric_normal) > 0;
      return storage.emplace<PhongBSDF>(m, n, m.is_dielectric() ? (front ? eta : 1.0f / eta) : 1.0f);
    }
    case MaterialModel::Diffuse:
      return storage.emplace<LambertBSDF>(Frame::from_normal(n), m.color);
    case MaterialModel::Conductor: {
      const ConductorFresnel fresnel = m.complex_ior ? ConductorFresnel::complex_index(m.conductor_eta, m.conductor_k)
                                                     : ConductorFresnel::schlick(m.specular_color);
      return storage.emplace<ConductorBSDF>(Frame::from_normal(n), m.microfacet_alpha, m.microfacet_alpha, fresnel,
                                            m.energy_compensation);
    }
    case MaterialModel::Dielectric:
      return storage.emplace<DielectricBSDF>(Frame::from_normal(front_normal(hit)), eta, m.microfacet_alpha,
                                             m.transmission_color, m.thin_walled, Transport::Radiance,
                                             m.energy_compensation);
    case MaterialModel::Gltf: {
      const MetallicRoughness& p = m.pbr;
      const GltfLayers::Factors& layers = m.layers.factors;
      // Transmission into a volume (KHR_materials_volume) refracts: the rough dielectric of
      // the base's roughness, tinted by the base colour, with the medium behind it. The thin
      // walled transmission of KHR_materials_transmission alone is GltfBSDF's own lobe.
      // (Clearcoat, sheen and iridescence are not rendered on it; the reader warns.)
      if (p.transmission > 0 && !m.thin_walled && p.metallic < 1e-3f && !layers.unlit)
        return storage.emplace<DielectricBSDF>(Frame::from_normal(front_normal(hit)), eta,
                                               p.roughness * p.roughness, p.base_color, false);
      return storage.emplace<GltfBSDF>(Frame::from_normal(n), p.base_color, p.metallic, p.roughness, m.ior,
                                       p.transmission, layers);
    }
  }
  return storage.emplace<PhongBSDF>(m, n, 1.0f);
}

}  // namespace durer
