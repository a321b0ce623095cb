#include "shading/material_bsdf.h"

namespace durer {

namespace {

// `normal` (the hit's shading normal or its coat's) turned to the viewer's side, the
// geometric normal standing in where it faces away.
Vec3 viewer_side(const Vec3& normal, const Hit& hit, const Vec3& wo) {
  const bool front = dot(wo, hit.geometric_normal) > 0;
  const Vec3 n = front ? normal : -normal;
  if (dot(n, wo) > 0) return n;
  return front ? hit.geometric_normal : -hit.geometric_normal;
}

}  // namespace

Vec3 viewer_side_normal(const Hit& hit, const Vec3& wo) { return viewer_side(hit.shading_normal, hit, wo); }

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
      // Transmission into a volume (KHR_materials_volume) refracts: GltfBSDF's transmission
      // share is then a rough dielectric interface of the base's roughness, tinted by the base
      // colour, with the media on both sides (`eta`); the integrator's medium stack sees the
      // same surface bound a medium (Material::bounds_a_medium). Without a volume, its own
      // thin-walled lobe of KHR_materials_transmission.
      std::optional<GltfVolume> volume;
      if (m.bounds_a_medium() && p.transmission > 0 && !layers.unlit)
        volume = GltfVolume{Frame::from_normal(front_normal(hit)), eta, dot(wo, hit.geometric_normal) < 0};
      // KHR_materials_clearcoat: the coat on its own normal where the hit has one, guarded
      // as the base's is; a frame of its own only where that differs from the base's.
      std::optional<Frame> coat_frame;
      if (layers.has_clearcoat() && hit.coat_normal != Vec3(0.0f)) {
        const Vec3 nc = viewer_side(hit.coat_normal, hit, wo);
        if (nc != n) coat_frame = Frame::from_normal(nc);
      }
      return storage.emplace<GltfBSDF>(Frame::from_normal(n), p.base_color, p.metallic, p.roughness, m.ior,
                                       p.transmission, layers, volume, coat_frame);
    }
  }
  return storage.emplace<PhongBSDF>(m, n, 1.0f);
}

}  // namespace durer
