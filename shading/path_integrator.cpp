#include "shading/path_integrator.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <type_traits>
#include <vector>

#include "renderer/sampling.h"
#include "shading/material_bsdf.h"
#include "shading/medium_stack.h"
#include "shading/shadow_rays.h"

namespace durer {

namespace {

// The power heuristic with beta = 2 (Veach and Guibas 1995), for one sample of each technique.
float power_heuristic(float pdf_a, float pdf_b) {
  const float a = pdf_a * pdf_a, b = pdf_b * pdf_b;
  if (!(a > 0)) return 0.0f;
  if (std::isinf(a)) return 1.0f;
  return a / (a + b);
}

// A ray parameter t along `ray` at which it meets the plane through `p0` with unit normal n.
bool plane_hit(const Ray& ray, const Vec3& p0, const Vec3& n, float t_max, float& t) {
  const float denom = dot(ray.direction, n);
  if (!(std::fabs(denom) > 0)) return false;
  t = dot(p0 - ray.origin, n) / denom;
  return t > ray.t_min && t < t_max;
}

// The lobe a BSDF sample was drawn from, as the ray tree names it.
const char* lobe_name(uint8_t lobe) {
  const bool t = (lobe & kLobeTransmission) != 0;
  if (lobe & kLobeSpecular) return t ? "specular transmission" : "specular reflection";
  if (lobe & kLobeGlossy) return t ? "glossy transmission" : "glossy reflection";
  if (lobe & kLobeDiffuse) return t ? "diffuse transmission" : "diffuse reflection";
  return t ? "transmission" : "reflection";
}

// The radiance a ray of the path returned, per lane: what the path added to the pixel from
// that ray on (total − before) over the throughput the ray had (`beta`). A lane the path
// carries none of (beta 0) added nothing from there on.
template <typename Spectrum>
Spectrum returned_radiance(const Spectrum& total, const Spectrum& before, const Spectrum& beta) {
  constexpr int kLanes = std::is_same_v<Spectrum, Rgb> ? 3 : kSpectrumLanes;
  Spectrum out = total;
  for (int i = 0; i < kLanes; ++i) out[i] = beta[i] != 0 ? (total[i] - before[i]) / beta[i] : 0.0f;
  return out;
}

}  // namespace

template <typename Lanes>
BasicPathIntegrator<Lanes>::BasicPathIntegrator(const Scene& scene, const Intersector& intersector, const PathOptions& options)
    : scene_(scene), intersector_(intersector), options_(options), lights_(make_lights(scene)) {
  for (const Material& m : scene.materials) has_holes_ |= m.has_holes();
  light_of_material_.assign(scene.materials.size(), -1);
  const int first_area = int(scene.point_lights.size());
  for (size_t i = 0; i < lights_.size(); ++i)
    if (lights_[i]->is_infinite()) environment_ = int(i);
  for (size_t i = 0; i < scene.area_lights.size(); ++i) {
    const AreaLight& a = scene.area_lights[i];
    if (a.shape == AreaLight::Shape::Triangles) {
      if (a.material < light_of_material_.size()) light_of_material_[a.material] = first_area + int(i);
    } else {
      ShapeLight shape{first_area + int(i), a.shape, a.center, a.normal, Vec3(0.0f), Vec3(0.0f), a.radius * a.radius};
      if (a.shape == AreaLight::Shape::Quad) {
        shape.normal = normalize(cross(a.edge_u, a.edge_v));
        const Vec3 cu = cross(a.edge_v, shape.normal), cv = cross(shape.normal, a.edge_u);
        shape.to_u = cu / dot(a.edge_u, cu);
        shape.to_v = cv / dot(a.edge_v, cv);
      }
      shape_lights_.push_back(shape);
    }
  }
}

template <typename Lanes>
bool BasicPathIntegrator<Lanes>::intersect_light_shapes(const Ray& ray, float t_max, LightHit& found) const {
  bool any = false;
  for (const ShapeLight& a : shape_lights_) {
    float t = 0;
    Vec3 normal;
    switch (a.shape) {
      case AreaLight::Shape::Quad: {
        if (!plane_hit(ray, a.center, a.normal, t_max, t)) continue;
        // The point's coordinates along the two edges of the parallelogram.
        const Vec3 d = ray.origin + ray.direction * t - a.center;
        const float u = dot(d, a.to_u), v = dot(d, a.to_v);
        if (!(u >= 0 && u <= 1 && v >= 0 && v <= 1)) continue;
        normal = a.normal;
        break;
      }
      case AreaLight::Shape::Disk: {
        if (!plane_hit(ray, a.center, a.normal, t_max, t)) continue;
        if (!(length_squared(ray.origin + ray.direction * t - a.center) <= a.radius2)) continue;
        normal = a.normal;
        break;
      }
      case AreaLight::Shape::Sphere: {
        // |o + t d − c|² = r², solved in the numerically stable form (pbrt-v4 §6.8.1).
        const Vec3 oc = ray.origin - a.center;
        const float A = length_squared(ray.direction), B = dot(oc, ray.direction);
        const Vec3 perp = oc - ray.direction * (B / A);
        const float disc = a.radius2 - length_squared(perp);
        if (disc < 0) continue;
        const float q = -B - std::copysign(std::sqrt(A * disc), B);
        float t0 = q / A, t1 = (length_squared(oc) - a.radius2) / q;
        if (t0 > t1) std::swap(t0, t1);
        t = t0 > ray.t_min ? t0 : t1;
        if (!(t > ray.t_min && t < t_max)) continue;
        normal = normalize(ray.origin + ray.direction * t - a.center);
        break;
      }
      case AreaLight::Shape::Triangles: continue;
    }
    t_max = t;
    found.light = a.light;
    found.t = t;
    found.point = ray.origin + ray.direction * t;
    found.normal = normal;
    any = true;
  }
  return any;
}

template <typename Lanes>
bool BasicPathIntegrator<Lanes>::occluded(const Ray& ray, SampleContext& context) const {
  return shadow_ray_blocked(intersector_, scene_, has_holes_, ray, context.rng, options_.ray_offset);
}

template <typename Lanes>
Rgb BasicPathIntegrator<Lanes>::radiance(const Ray& camera_ray, SampleContext& context) const {
  Lanes lanes = Lanes::for_sample(context);
  return lanes.to_rgb(trace_path<false>(camera_ray, nullptr, false, lanes, context, nullptr));
}

template <typename Lanes>
Rgb BasicPathIntegrator<Lanes>::radiance_with_tree(const Ray& camera_ray, SampleContext& context,
                                                   RayTreeNode& tree) const {
  Lanes lanes = Lanes::for_sample(context);
  tree.kind = RayKind::Primary;
  const Rgb value = lanes.to_rgb(trace_path<true>(camera_ray, nullptr, false, lanes, context, &tree));
  tree.radiance = value;  // the value itself, not (total - 0) / 1 recomputed
  return value;
}

template <typename Lanes>
Rgb BasicPathIntegrator<Lanes>::radiance_from_first_hit(const Ray& camera_ray, const Hit* hit,
                                                       SampleContext& context) const {
  Lanes lanes = Lanes::for_sample(context);
  return lanes.to_rgb(trace_path<false>(camera_ray, hit, true, lanes, context, nullptr));
}

template <typename Lanes>
template <bool kRecord>
auto BasicPathIntegrator<Lanes>::trace_path(const Ray& camera_ray, const Hit* first_hit, bool first_known,
                                            Lanes& lanes, SampleContext& context, RayTreeNode* tree) const
    -> Spectrum {
  Spectrum L = Lanes::uniform(0.0f), beta = Lanes::uniform(1.0f);
  Ray ray = camera_ray;
  MediumStack media;
  // What the previous vertex's BSDF sample was, for weighing an emitter the ray then hits.
  bool specular_bounce = false;
  float bsdf_pdf = 0;
  Vec3 previous_point;
  // The product of the squared index ratios crossed: radiance scaling inflates beta inside
  // glass, which Russian roulette must not read as importance (pbrt-v4 §13.4.3's etaScale).
  float eta_scale = 1.0f;
  int holes = 0;
  // The recorded path: each ray's node, with the throughput it carried and what the path had
  // added before it, from which the radiance it returned follows once the path has ended.
  // Every use is under `if constexpr (kRecord)`: the render's instance has none of it.
  struct Recorded {
    RayTreeNode* node;
    Spectrum beta, before;
  };
  [[maybe_unused]] std::conditional_t<kRecord, std::vector<Recorded>, std::nullptr_t> chain{};
  [[maybe_unused]] RayTreeNode* node = tree;
  // The ray's node records the emission `Le` it picked up, with its MIS weight and the light
  // it came from (-1: the background).
  [[maybe_unused]] const auto record_emission = [&](const Spectrum& Le, float weight, int light) {
    if constexpr (kRecord) {
      node->emission = lanes.to_rgb(Le * weight);
      node->contribution = lanes.to_rgb(beta * Le * weight);
      node->mis_weight = weight;
      node->light = light;
    }
  };
  for (int depth = 0;;) {
    Hit hit_storage;
    const Hit* hit = nullptr;
    if (depth == 0 && first_known && holes == 0) {
      hit = first_hit;  // traced by the caller, in a packet with its neighbours
    } else if (intersector_.intersect(ray, hit_storage)) {
      hit = &hit_storage;
    }
    // (The caller counts camera rays.)
    if (depth > 0 && holes == 0) ++context.counters.secondary;
    // Beer–Lambert along the segment inside an absorbing dielectric.
    if (!media.empty()) {
      const Rgb& sigma = scene_.materials[media.innermost()].absorption;
      if (sigma != Rgb(0.0f)) {
        const float s = hit ? hit->t * length(ray.direction) : INFINITY;
        beta = beta * Lanes::map(lanes.reflectance(sigma), [s](float sigma_lane) {
          return sigma_lane > 0 ? std::exp(-sigma_lane * s) : 1.0f;
        });
      }
    }
    // The ray's weight includes the absorption along it, as Whitted's tree has it: it is the
    // factor by which what the ray returns counts in the pixel.
    if constexpr (kRecord) {
      if (holes == 0) {
        node->origin = ray.origin;
        node->direction = ray.direction;
        chain.push_back({node, beta, L});
      } else {
        chain.back().beta = beta;  // the segment beyond a hole is the same ray
      }
      node->weight = lanes.weight_to_rgb(beta);
    }
    // A quad, disk or sphere light in front of the surface (or of nothing).
    LightHit light_hit;
    if (!shape_lights_.empty() && intersect_light_shapes(ray, hit ? hit->t : INFINITY, light_hit)) {
      const Light& light = *lights_[size_t(light_hit.light)];
      const Vec3 w = -normalize(ray.direction);
      const Rgb Le = light.emitted(light_hit.normal, w);
      if (Le != Rgb(0.0f)) {
        float weight = 1.0f;
        if (depth > 0 && !specular_bounce) {
          const float light_pdf =
              light_choice_pdf(light_hit.light) * light.pdf_li(previous_point, light_hit.point, light_hit.normal);
          weight = power_heuristic(bsdf_pdf, light_pdf);
        }
        L += beta * lanes.illuminant(Le) * weight;
        record_emission(lanes.illuminant(Le), weight, light_hit.light);
      }
      if constexpr (kRecord) {
        node->hit = node->hit_light = true;
        node->t = light_hit.t;
        node->point = light_hit.point;
        node->normal = light_hit.normal;
        node->light = light_hit.light;
        node->terminated = PathEnd::Light;
      }
      break;  // lights are opaque and do not reflect
    }
    if (!hit) {
      // Light arriving from far away, seen by camera and escaping rays: the environment light
      // (weighed against its own sampling), else the flat background (reached this way only).
      const Vec3 w = normalize(ray.direction);
      if (environment_ >= 0) {
        const Light& env = *lights_[size_t(environment_)];
        const bool weighed = depth > 0 && !specular_bounce;
        float light_pdf = 0;
        const Rgb Le = weighed ? env.escaped(w, light_pdf) : env.escaped(w);
        if (Le != Rgb(0.0f)) {
          float weight = 1.0f;
          if (weighed) weight = power_heuristic(bsdf_pdf, light_choice_pdf(environment_) * light_pdf);
          L += beta * lanes.illuminant(Le) * weight;
          record_emission(lanes.illuminant(Le), weight, environment_);
        }
      } else if (scene_.background != Rgb(0.0f)) {
        L += beta * lanes.illuminant(scene_.background);
        record_emission(lanes.illuminant(scene_.background), 1.0f, -1);
      }
      if constexpr (kRecord) node->terminated = PathEnd::Escaped;
      break;
    }
    const Material& stored = scene_.materials[hit->material];
    if (holes < kMaxHolePasses && passes_through_hole(stored, *hit, context.rng)) {
      respawn_ray(ray, *hit, ray.direction, options_.ray_offset);
      ++holes;
      continue;
    }
    holes = 0;
    if constexpr (kRecord) {
      node->hit = true;
      node->t = hit->t;
      node->point = hit->point;
      // On the side the ray arrives from, as Whitted's tree has it.
      node->normal = dot(ray.direction, hit->geometric_normal) < 0 ? hit->shading_normal : -hit->shading_normal;
      node->primitive = hit->primitive;
      node->material = hit->material;
    }
    MaterialScratch scratch;
    const Material& m = material_at_hit(stored, *hit, scratch);
    const Vec3 wo = -normalize(ray.direction);
    const bool front = dot(wo, hit->geometric_normal) > 0;

    // Emission of the surface itself (emissive triangles), weighed against light sampling.
    if (m.emission != Rgb(0.0f) && (front || m.two_sided_emission)) {
      float weight = 1.0f;
      const int light = light_of_material_[hit->material];
      if (depth > 0 && !specular_bounce && light >= 0) {
        const float light_pdf = light_choice_pdf(light) *
                                lights_[size_t(light)]->pdf_li_primitive(previous_point, hit->point, hit->geometric_normal,
                                                                               hit->primitive);
        weight = power_heuristic(bsdf_pdf, light_pdf);
      }
      L += beta * lanes.illuminant(m.emission) * weight;
      record_emission(lanes.illuminant(m.emission), weight, light);
    }
    if (depth >= options_.max_depth) {
      if constexpr (kRecord) node->terminated = PathEnd::MaxDepth;
      break;
    }

    // The media on the two sides of a dielectric: the one the ray is in and the one beyond
    // (air unless nested in other glass); a thin wall has the same on both sides.
    float eta = 1.0f;
    if (m.is_dielectric()) {
      const MediumStack beyond = media.left(hit->material);
      const Material* here = media.empty() ? nullptr : &scene_.materials[media.innermost()];
      const Material* outside = front ? here : (beyond.empty() ? nullptr : &scene_.materials[beyond.innermost()]);
      if constexpr (Lanes::kSpectral) {
        // The index differs per wavelength: from here on the path follows the hero's, and
        // its companions end (their share goes to the hero, 4 x lane 0: unbiased).
        if (!lanes.hero_only && (m.is_dispersive() || (outside && outside->is_dispersive()))) {
          float hero[Lanes::kIorLanes] = {};
          hero[0] = float(Lanes::kIorLanes) * Lanes::lane(beta, 0);
          beta = Lanes::from_lanes(hero);
          lanes.hero_only = true;
        }
      }
      const float n_outside = outside ? lanes.ior(*outside, 0) : 1.0f;
      eta = m.thin_walled ? lanes.ior(m, 0) : lanes.ior(m, 0) / n_outside;
    }
    BSDFStorage storage;
    const BSDF& bsdf = make_bsdf(m, *hit, wo, eta, storage);
    const uint8_t lobes = bsdf.lobes();

    // Next-event estimation: one light, chosen uniformly, one point on it.
    if ((lobes & (kLobeDiffuse | kLobeGlossy)) && !lights_.empty()) {
      const int chosen = std::min(int(context.rng.next_float() * float(lights_.size())), int(lights_.size()) - 1);
      const Light& light = *lights_[size_t(chosen)];
      const float u1 = context.rng.next_float(), u2 = context.rng.next_float();
      if (const std::optional<LightLiSample> ls = light.sample_li(hit->point, u1, u2)) {
        const Rgb f = bsdf.eval(wo, ls->wi);
        // A light below the geometric surface cannot light it, whatever the shading normal
        // says (no light leaks through the surface: Veach 1996 §5.3).
        const bool same_side = (dot(ls->wi, hit->geometric_normal) > 0) == front || (lobes & kLobeTransmission);
        if (same_side && f != Rgb(0.0f) && ls->L != Rgb(0.0f) && ls->pdf > 0) {
          const Ray shadow = std::isfinite(ls->distance) ? spawn_ray_to(*hit, ls->point, ray.time, options_.ray_offset)
                                                         : spawn_ray(*hit, ls->wi, ray.time, options_.ray_offset);
          ++context.counters.shadow;
          const bool blocked = occluded(shadow, context);
          [[maybe_unused]] RayTreeNode* shadow_node = nullptr;
          if constexpr (kRecord) {
            shadow_node = node->add_child(RayKind::Shadow);
            shadow_node->origin = shadow.origin;
            shadow_node->direction = shadow.direction;
            shadow_node->hit = blocked;
            shadow_node->light = chosen;
            // beta here, not the ray's: a dispersive surface may just have changed it.
            shadow_node->weight = lanes.weight_to_rgb(beta);
          }
          if (!blocked) {
            const float choice = light_choice_pdf(chosen);
            const float light_pdf = choice * ls->pdf;
            const float weight = light.is_delta() ? 1.0f : power_heuristic(light_pdf, bsdf.pdf(wo, ls->wi));
            const Spectrum fr = lanes.bsdf_value(bsdf, wo, ls->wi, f), Li = lanes.illuminant(ls->L);
            L += beta * fr * Li * (weight / light_pdf);
            if constexpr (kRecord) {
              shadow_node->radiance = lanes.to_rgb(fr * Li * (weight / light_pdf));
              shadow_node->contribution = lanes.to_rgb(beta * fr * Li * (weight / light_pdf));
              shadow_node->mis_weight = weight;
            }
          }
        }
      }
    }

    // The next direction, from the BSDF.
    const float uc = context.rng.next_float(), u1 = context.rng.next_float(), u2 = context.rng.next_float();
    const std::optional<BSDFSample> bs = bsdf.sample(wo, uc, u1, u2);
    if (!bs || bs->weight == Rgb(0.0f)) {
      if constexpr (kRecord) node->terminated = PathEnd::Absorbed;
      break;
    }
    const bool transmits = (bs->lobe & kLobeTransmission) != 0;
    // A reflected ray must leave on the viewer's side of the geometric surface and a
    // transmitted one on the other, or it would cross the surface the shading normal bent.
    if (((dot(bs->wi, hit->geometric_normal) > 0) == front) == transmits) {
      if constexpr (kRecord) node->terminated = PathEnd::Absorbed;
      break;
    }
    beta = beta * lanes.bsdf_weight(bsdf, wo, *bs);
    specular_bounce = bs->is_specular();
    bsdf_pdf = bs->pdf;
    previous_point = hit->point;
    if (transmits && m.bounds_a_medium()) {
      media = front ? media.entered(hit->material) : media.left(hit->material);
      eta_scale *= front ? eta * eta : 1.0f / (eta * eta);
    }
    respawn_ray(ray, *hit, bs->wi, options_.ray_offset);
    ++depth;

    // Russian roulette (pbrt-v4 §13.4.3): past rr_depth, a path continues with probability
    // its throughput (at least 5%), and is divided by it, so the estimate stays unbiased.
    const float importance = Lanes::max_value(beta) * eta_scale;
    if (!(importance > 0) || !std::isfinite(importance)) {
      if constexpr (kRecord) node->terminated = PathEnd::Absorbed;
      break;
    }
    if (depth > options_.rr_depth) {
      const float q = std::max(0.05f, 1.0f - importance);
      if constexpr (kRecord) node->survival_probability = 1.0f - q;
      if (context.rng.next_float() < q) {
        if constexpr (kRecord) node->terminated = PathEnd::Roulette;
        break;
      }
      beta = beta / (1.0f - q);
    }
    // The scattered ray, on the side of the surface it was sampled on.
    if constexpr (kRecord) {
      node = node->add_child(transmits ? RayKind::Refraction : RayKind::Reflection);
      node->pdf = bs->pdf;
      node->lobe = lobe_name(bs->lobe);
    }
  }
  if constexpr (kRecord)
    for (const Recorded& r : chain) r.node->radiance = lanes.to_rgb(returned_radiance(L, r.before, r.beta));
  return L;
}

template class BasicPathIntegrator<RgbLanes>;
template class BasicPathIntegrator<SpectralLanes>;

}  // namespace durer
