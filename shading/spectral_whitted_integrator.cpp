#include "shading/spectral_whitted_integrator.h"

#include <algorithm>
#include <cmath>
#include <optional>

#include "renderer/ray_offset.h"
#include "shading/optics.h"

namespace durer {

struct SpectralWhittedIntegrator::Lanes {
  SampledWavelengths wavelengths;
  float band[3][kSpectrumLanes];   // RgbToSpectrum's bands at each wavelength
  float white[kSpectrumLanes];     // its white illuminant
  bool hero_only = false;          // the companions were terminated at a dispersive interface

  explicit Lanes(const SampledWavelengths& wl) : wavelengths(wl) {
    const RgbToSpectrum& up = RgbToSpectrum::instance();
    for (int i = 0; i < kSpectrumLanes; ++i) {
      const float l = wl.lambda[size_t(i)];
      for (int j = 0; j < 3; ++j) band[j][i] = up.band(j, l);
      white[i] = up.white_illuminant(l);
    }
  }
  SampledSpectrum reflectance(const Rgb& rgb) const {
    if (rgb.x == rgb.y && rgb.y == rgb.z) return SampledSpectrum(rgb.x);
    const Vec3 c = RgbToSpectrum::instance().coefficients(rgb);
    SampledSpectrum s;
    for (int i = 0; i < kSpectrumLanes; ++i) s[i] = c.x * band[0][i] + c.y * band[1][i] + c.z * band[2][i];
    return s;
  }
  SampledSpectrum illuminant(const Rgb& rgb) const {
    SampledSpectrum s = reflectance(rgb);
    for (int i = 0; i < kSpectrumLanes; ++i) s[i] *= white[i];
    return s;
  }
};

SpectralWhittedIntegrator::SpectralWhittedIntegrator(const Scene& scene, const Intersector& intersector,
                                                     const WhittedOptions& options)
    : scene_(scene), intersector_(intersector), options_(options), rgb_(scene, intersector, options) {}

float SpectralWhittedIntegrator::ior(const Material& m, float lambda_nm) const {
  return m.is_dispersive() ? float(m.dispersion.ior(lambda_nm, m.ior)) : m.ior;
}

SampledSpectrum SpectralWhittedIntegrator::spectral_radiance(const Ray& camera_ray, const SampledWavelengths& wl,
                                                             SampleContext& context) const {
  const Lanes lanes(wl);
  return trace(camera_ray, 0, SampledSpectrum(1.0f), lanes, MediumStack{}, context);
}

Rgb SpectralWhittedIntegrator::radiance(const Ray& camera_ray, SampleContext& context) const {
  const SampledWavelengths wl = SampledWavelengths::sample(context.rng.next_float());
  return spectrum_to_rgb(spectral_radiance(camera_ray, wl, context), wl);
}

Rgb SpectralWhittedIntegrator::radiance_from_first_hit(const Ray& camera_ray, const Hit* hit,
                                                       SampleContext& context) const {
  const SampledWavelengths wl = SampledWavelengths::sample(context.rng.next_float());
  const Lanes lanes(wl);
  return spectrum_to_rgb(shade(camera_ray, hit, 0, SampledSpectrum(1.0f), lanes, MediumStack{}, context), wl);
}

SampledSpectrum SpectralWhittedIntegrator::trace(const Ray& ray, int depth, const SampledSpectrum& weight,
                                                 const Lanes& lanes, const MediumStack& media,
                                                 SampleContext& context, int holes) const {
  Hit hit;
  const bool found = intersector_.intersect(ray, hit);
  return shade(ray, found ? &hit : nullptr, depth, weight, lanes, media, context, holes);
}

SampledSpectrum SpectralWhittedIntegrator::shade(const Ray& ray, const Hit* found, int depth,
                                                 const SampledSpectrum& weight_in, const Lanes& lanes,
                                                 const MediumStack& media, SampleContext& context,
                                                 int holes) const {
  // Beer–Lambert per wavelength, σ(λ) from the RGB σ by the reflectance upsampling.
  SampledSpectrum attenuation(1.0f);
  if (!media.empty()) {
    const Rgb& sigma_rgb = scene_.materials[media.innermost()].absorption;
    if (sigma_rgb != Rgb(0.0f)) {
      const SampledSpectrum sigma = lanes.reflectance(sigma_rgb);
      const float s = found ? found->t * length(ray.direction) : INFINITY;
      for (int i = 0; i < kSpectrumLanes; ++i) {
        const float si = std::max(0.0f, sigma[i]);
        attenuation[i] = si > 0 ? std::exp(-si * s) : 1.0f;
      }
    }
  }
  const SampledSpectrum weight = weight_in * attenuation;
  if (!found) return lanes.illuminant(scene_.background) * attenuation;

  const Hit& hit = *found;
  const Material& stored = scene_.materials[hit.material];
  if (holes < kMaxHolePasses && WhittedIntegrator::passes_through(stored, hit, context)) {
    const Ray onward = spawn_ray(hit, ray.direction, ray.time, options_.ray_offset);
    return attenuation * trace(onward, depth, weight, lanes, media, context, holes + 1);
  }
  std::optional<Material> textured;
  const Material& m = material_at_hit(stored, hit, textured);
  const Vec3 d = normalize(ray.direction);
  const Vec3 to_viewer = -d;
  bool entering;
  const Vec3 n = facing_normal(hit, d, entering);

  Rgb local = rgb_.surface_lighting(hit, m, n, to_viewer, ray.time, context);
  if (m.emission != Rgb(0.0f) && (entering || m.two_sided_emission)) local += m.emission;
  SampledSpectrum result = local == Rgb(0.0f) ? SampledSpectrum(0.0f) : lanes.illuminant(local);

  if (depth < options_.max_depth) {
    const float cos_i = dot(to_viewer, n);
    SampledSpectrum fresnel(0.0f);
    float hero_fresnel = 0.0f;
    Vec3 transmitted;
    bool can_refract = false;
    bool splits = false;  // the refracted direction depends on the wavelength: keep the hero only
    if (m.is_dielectric()) {
      const MediumStack beyond = media.left(hit.material);
      const Material* outside = entering ? (media.empty() ? nullptr : &scene_.materials[media.innermost()])
                                         : (beyond.empty() ? nullptr : &scene_.materials[beyond.innermost()]);
      const bool lane_dependent = m.is_dispersive() || (outside && outside->is_dispersive());
      splits = lane_dependent && !lanes.hero_only && !m.thin_walled;
      for (int i = 0; i < kSpectrumLanes; ++i) {
        if (i > 0 && !lane_dependent) {
          fresnel[i] = fresnel[0];
          continue;
        }
        const float l = lanes.wavelengths.lambda[size_t(i)];
        const Material* other = m.thin_walled ? (media.empty() ? nullptr : &scene_.materials[media.innermost()])
                                              : outside;
        const float n_out = other ? ior(*other, l) : 1.0f, n_in = ior(m, l);
        // A thin wall is entered and left at once: the ray goes on undeviated.
        const float eta_i = entering || m.thin_walled ? n_out : n_in;
        const float eta_t = entering || m.thin_walled ? n_in : n_out;
        fresnel[i] = fresnel_dielectric(cos_i, eta_i, eta_t);
        if (i == 0) {
          if (m.thin_walled) {
            can_refract = fresnel[0] < 1.0f;
            transmitted = d;
          } else {
            can_refract = fresnel[0] < 1.0f && refract(d, n, eta_i / eta_t, transmitted);
          }
          if (!can_refract) fresnel[0] = 1.0f;
          hero_fresnel = fresnel[0];
        }
      }
    }
    const Vec3 mirror = reflect(d, n);
    if (m.glossy_exponent > 0 && m.ks > 0) {
      const SampledSpectrum gloss_weight = lanes.reflectance(m.specular_color) * m.ks;
      const int count = depth == 0 ? std::max(1, m.glossy_samples) : 1;
      const SampledSpectrum branch = weight * gloss_weight * (1.0f / float(count));
      if ((weight * gloss_weight).max_value() > options_.min_contribution) {
        const Frame lobe = Frame::from_normal(mirror);
        const Vec3 outward = entering ? hit.geometric_normal : -hit.geometric_normal;
        SampledSpectrum sum(0.0f);
        for (int i = 0; i < count; ++i) {
          float u1, u2;
          pattern_sample(SamplePattern::Stratified, i, count, context.rng, u1, u2);
          const Vec3 w = lobe.to_world(sample_cosine_power(u1, u2, m.glossy_exponent));
          if (dot(w, outward) <= 0) continue;
          ++context.counters.secondary;
          sum += trace(spawn_ray(hit, w, ray.time, options_.ray_offset), depth + 1, branch, lanes, media, context);
        }
        result += gloss_weight * sum * (1.0f / float(count));
      }
    }
    SampledSpectrum reflect_weight = fresnel * m.transmittance;
    if (m.glossy_exponent <= 0) reflect_weight += lanes.reflectance(m.specular_color) * m.ks;
    const SampledSpectrum branch_r = weight * reflect_weight;
    if (branch_r.max_value() > options_.min_contribution) {
      const Ray reflected = spawn_ray(hit, mirror, ray.time, options_.ray_offset);
      ++context.counters.secondary;
      result += reflect_weight * trace(reflected, depth + 1, branch_r, lanes, media, context);
    }
    if (can_refract) {
      SampledSpectrum transmit_weight(0.0f);
      if (splits) {
        transmit_weight[0] = float(kSpectrumLanes) * m.transmittance * (1.0f - hero_fresnel);
      } else {
        for (int i = 0; i < kSpectrumLanes; ++i) transmit_weight[i] = m.transmittance * (1.0f - fresnel[i]);
      }
      if (m.transmission_color != Rgb(1.0f)) transmit_weight = transmit_weight * lanes.reflectance(m.transmission_color);
      const SampledSpectrum branch_t = weight * transmit_weight;
      if (branch_t.max_value() > options_.min_contribution) {
        Lanes child_lanes = lanes;
        child_lanes.hero_only = lanes.hero_only || splits;
        const Ray refracted = spawn_ray(hit, normalize(transmitted), ray.time, options_.ray_offset);
        ++context.counters.secondary;
        const MediumStack inside =
            m.thin_walled ? media : (entering ? media.entered(hit.material) : media.left(hit.material));
        result += transmit_weight * trace(refracted, depth + 1, branch_t, child_lanes, inside, context);
      }
    }
  }
  return result * attenuation;
}

}  // namespace durer
