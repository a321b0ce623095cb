#include "shading/whitted_integrator.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <stdexcept>
#include <type_traits>

#include "renderer/ray_offset.h"
#include "shading/bsdf.h"
#include "shading/optics.h"
#include "shading/shadow_rays.h"

namespace durer {

WhittedDirectLighting::WhittedDirectLighting(const Scene& scene, const Intersector& intersector,
                                             const WhittedOptions& options)
    : scene_(scene), intersector_(intersector), options_(options) {
  for (const Material& m : scene.materials) has_holes_ |= m.has_holes();
  for (const AreaLight& light : scene.area_lights) light_samplers_.emplace_back(light);
}

const BSDF& WhittedDirectLighting::direct_light_bsdf(const Material& m, const Hit& hit, const Vec3& n,
                                                     const Vec3& to_viewer, BSDFStorage& storage) {
  // Phong materials are shaded about Whitted's facing normal n, as the recursion uses it; the
  // physically based ones by their own BSDF (the same as the path integrator's), so that
  // direct light is the same radiance in both integrators.
  if (m.model == MaterialModel::NffPhong || m.model == MaterialModel::Phong) return storage.emplace<PhongBSDF>(m, n);
  return make_bsdf(m, hit, to_viewer, m.ior, storage);
}

bool WhittedDirectLighting::shadow_blocked(const Ray& ray, SampleContext& context) const {
  return shadow_ray_blocked(intersector_, scene_, has_holes_, ray, context.rng, options_.ray_offset);
}

void WhittedDirectLighting::trace_point_shadow_packets(const Ray* camera_rays, const Hit* hits, const bool* found,
                                                       const bool* active, int count, PointShadows* traced) const {
  // Surfaces with holes need every shadow ray traced closest-hit (shadow_blocked): those go
  // one by one.
  if (!has_holes_ && scene_.point_lights.size() <= kMaxPacketLights) {
    Vec3 normal[Intersector::kPacketSize], viewer_side[Intersector::kPacketSize];
    bool lit[Intersector::kPacketSize];
    for (int i = 0; i < count; ++i) {
      // As shade and shade_surface see the hit; a textured material is left to its lane.
      lit[i] = false;
      if (!active[i] || !found[i]) continue;
      const Material& m = scene_.materials[hits[i].material];
      if (m.textured() || (m.kd <= 0 && m.ks <= 0)) continue;
      const Vec3 d = normalize(camera_rays[i].direction);
      bool entering;
      normal[i] = facing_normal(hits[i], d, entering);
      viewer_side[i] = face_forward(hits[i].geometric_normal, -d);
      lit[i] = true;
    }
    // Made once for all the lights: Ray's member initialisers make each array a memset.
    Ray rays[Intersector::kPacketSize];
    int lane[Intersector::kPacketSize];
    for (size_t li = 0; li < scene_.point_lights.size(); ++li) {
      int n = 0;
      for (int i = 0; i < count; ++i) {
        float spot;
        if (lit[i] && point_shadow_ray(scene_.point_lights[li], hits[i], normal[i], viewer_side[i],
                                       camera_rays[i].time, rays[n], spot))
          lane[n++] = i;
      }
      if (n == 0) continue;
      bool blocked[Intersector::kPacketSize];
      intersector_.occluded_packet(rays, n, blocked);
      for (int k = 0; k < n; ++k) {
        traced[lane[k]].traced |= 1u << li;
        if (blocked[k]) traced[lane[k]].blocked |= 1u << li;
      }
    }
  }
}

Rgb WhittedDirectLighting::surface_lighting(const Hit& hit, const Material& m, const Vec3& n, const Vec3& to_viewer,
                                        float time, SampleContext& context) const {
  Rgb result = direct_lighting(hit, m, n, to_viewer, time, context, nullptr);
  if (!scene_.area_lights.empty()) result += area_lighting(hit, m, n, to_viewer, time, context, nullptr);
  return result;
}

bool WhittedDirectLighting::point_shadow_ray(const PointLight& light, const Hit& hit, const Vec3& n,
                                         const Vec3& viewer_side, float time, Ray& shadow, float& spot) const {
  // Lights on the far side of the surface (as the viewer sees it) cannot light this side.
  const Vec3 to_light = light.directional ? -light.direction : light.position - hit.point;
  if (dot(to_light, viewer_side) <= 0 || dot(to_light, n) <= 0) return false;
  spot = 1.0f;
  if (light.is_spot()) {
    spot = light.spot_factor(normalize(-to_light));
    if (spot <= 0) return false;
  }
  shadow = light.directional ? spawn_ray(hit, to_light, time, options_.ray_offset)
                             : spawn_ray_to(hit, light.position, time, options_.ray_offset);
  return true;
}

Rgb WhittedDirectLighting::direct_lighting(const Hit& hit, const Material& m, const Vec3& n, const Vec3& to_viewer,
                                       float time, SampleContext& context, RayTreeNode* node,
                                       const PointShadows* traced) const {
  Rgb sum(0.0f);
  if (m.kd <= 0 && m.ks <= 0) return sum;
  const Vec3 viewer_side = face_forward(hit.geometric_normal, to_viewer);
  BSDFStorage storage;
  const BSDF& bsdf = direct_light_bsdf(m, hit, n, to_viewer, storage);
  for (size_t i = 0; i < scene_.point_lights.size(); ++i) {
    const PointLight& light = scene_.point_lights[i];
    const Vec3 to_light = light.directional ? -light.direction : light.position - hit.point;
    // A ray traced in the packet of its neighbours was made by point_shadow_ray from this
    // same hit, normal and light; only its spot factor is wanted again.
    const bool in_packet = traced && (traced->traced >> i & 1u) && !node;
    Ray shadow;
    float spot = 1.0f;
    if (in_packet) {
      if (light.is_spot()) spot = light.spot_factor(normalize(-to_light));
    } else if (!point_shadow_ray(light, hit, n, viewer_side, time, shadow, spot)) {
      continue;
    }
    ++context.counters.shadow;
    const bool blocked = in_packet ? (traced->blocked >> i & 1u) != 0 : shadow_blocked(shadow, context);
    Rgb contribution(0.0f);
    if (!blocked) {
      const float distance2 = length_squared(to_light);
      const Vec3 l = to_light / std::sqrt(distance2);
      const Rgb strength = (light.falloff && !light.directional ? light.intensity / distance2 : light.intensity) * spot;
      contribution = bsdf.eval(to_viewer, l) * strength;
      sum += contribution;
    }
    if (node) {
      RayTreeNode* child = node->add_child(RayKind::Shadow);
      child->origin = shadow.origin;
      child->direction = shadow.direction;
      child->hit = blocked;
      child->light = int(i);
      child->weight = node->weight;
      child->radiance = contribution;
    }
  }
  return sum;
}

Rgb WhittedDirectLighting::area_lighting(const Hit& hit, const Material& m, const Vec3& n, const Vec3& to_viewer,
                                     float time, SampleContext& context, RayTreeNode* node) const {
  Rgb sum(0.0f);
  if (m.kd <= 0 && m.ks <= 0) return sum;
  const Vec3 viewer_side = face_forward(hit.geometric_normal, to_viewer);
  constexpr int kMaxSamples = 1024;
  // Left uninitialised (LightSample's members have default initialisers): zeroing 1,024 of
  // them, 40 KB, on every call cost more than sampling the light. Entries [0, count) are
  // written before they are read.
  union SampleSlot {
    LightSample sample;
    SampleSlot() {}
  };
  static_assert(std::is_trivially_destructible_v<LightSample>);
  SampleSlot samples[kMaxSamples];
  bool usable[kMaxSamples];
  // Exact lit sub-grids only: each stratum's (u1, u2), drawn up front so that the random
  // stream does not depend on which strata are evaluated, and whether it has been evaluated.
  float sample_u[kMaxSamples], sample_v[kMaxSamples];
  bool evaluated[kMaxSamples];
  // Shadow-ray packets (below), made once for every light: Ray's member initialisers make
  // each array a memset.
  Ray rays[Intersector::kPacketSize];
  int lane[Intersector::kPacketSize];
  bool blocked[Intersector::kPacketSize];
  // One BSDF for the shading point, whichever light's samples it reflects.
  BSDFStorage storage;
  const BSDF& bsdf = direct_light_bsdf(m, hit, n, to_viewer, storage);
  for (size_t li = 0; li < scene_.area_lights.size(); ++li) {
    const AreaLight& light = scene_.area_lights[li];
    const int count = std::min(std::max(1, options_.light_samples > 0 ? options_.light_samples : light.samples), kMaxSamples);
    const AreaLightSampler& sampler = light_samplers_[li];
    const int grid = grid_size(count);
    const bool square = grid * grid == count;
    const bool walk_cells = square && count > 1 && options_.light_pattern != SamplePattern::Random;
    const bool adaptive = options_.adaptive_penumbra && count >= 8 && square;
    // Exact lit sub-grids: where adaptive sampling takes a sub-grid as wholly lit, the
    // expected value of its cells' samples is known in closed form for a quad light on a
    // diffuse surface (Lambert's polygon formula over the cells), so it replaces their sum and
    // the samples inside are never evaluated. (The light's Phong highlight has no such form:
    // a material with one keeps its samples.)
    const bool exact_lit = adaptive && options_.exact_lit_subgrids && light.shape == AreaLight::Shape::Quad &&
                           !(m.ks > 0 && m.shininess > 0);
    auto evaluate = [&](int i, float u1, float u2) {
      // A textured emitter's lookup waits for the shadow ray (contribution() makes it): most
      // samples of an asset's lamps are hidden or face away.
      usable[i] = sampler.sample_deferring_scale(hit.point, u1, u2, samples[i].sample) &&
                  dot(samples[i].sample.direction, viewer_side) > 0 && dot(samples[i].sample.direction, n) > 0;
    };
    // A regular grid's cells are their centres, drawn from nothing: with the closed form they
    // are made as they are evaluated.
    const bool centres = exact_lit && walk_cells && options_.light_pattern == SamplePattern::Regular;
    if (centres) std::fill(evaluated, evaluated + count, false);
    for (int i = 0, cx = 0, cy = 0; i < (centres ? 0 : count); ++i, cx = cx + 1 == grid ? 0 : cx + 1, cy += cx == 0) {
      float u1, u2;
      if (walk_cells) {
        // pattern_sample's cells for a square count (sample i in cell (i mod k, i div k)),
        // walked in order instead of divided out per sample.
        grid_cell_sample(options_.light_pattern, cx, cy, grid, context.rng, u1, u2);
      } else {
        pattern_sample(options_.light_pattern, i, count, context.rng, u1, u2);
      }
      if (exact_lit) {
        sample_u[i] = u1;
        sample_v[i] = u2;
        evaluated[i] = false;
      } else {
        evaluate(i, u1, u2);
      }
    }
    auto ensure_evaluated = [&](int i) {
      if (exact_lit && !evaluated[i]) {
        if (centres) {
          float u1, u2;
          grid_cell_sample(SamplePattern::Regular, i % grid, i / grid, grid, context.rng, u1, u2);
          evaluate(i, u1, u2);
        } else {
          evaluate(i, sample_u[i], sample_v[i]);
        }
        evaluated[i] = true;
      }
    };
    auto visible = [&](int i) {
      ++context.counters.shadow;
      const Ray shadow = spawn_ray_to(hit, samples[i].sample.point, time, options_.ray_offset);
      const bool blocked = shadow_blocked(shadow, context);
      if (node) {
        RayTreeNode* child = node->add_child(RayKind::Shadow);
        child->origin = shadow.origin;
        child->direction = shadow.direction;
        child->hit = blocked;
        child->light = int(scene_.point_lights.size() + li);
        child->weight = node->weight;
      }
      return !blocked;
    };
    // Emissive triangles are geometry that mirror and glossy rays see; their highlight comes
    // through those rays, so light sampling adds only the diffuse part (no double count).
    const bool reflections_see_it = light.shape == AreaLight::Shape::Triangles && m.ks > 0;
    auto contribution = [&](int i) {
      LightSample& s = samples[i].sample;
      AreaLightSampler::apply_deferred_scale(s);
      return bsdf.eval(to_viewer, s.direction, reflections_see_it ? kLobeDiffuse : kLobeAll) * s.weight;
    };
    Rgb light_sum(0.0f);   // sum of sample contributions, divided by the count below
    Rgb exact_sum(0.0f);   // closed-form parts, already per unit of the light's estimate
    // The irradiance, per unit radiance, of cells [cx0, cx1) x [cy0, cy1) of the quad.
    auto cells_irradiance = [&](int cx0, int cy0, int cx1, int cy1) {
      const float inv = 1.0f / float(grid);
      const float ua = float(cx0) * inv, ub = float(cx1) * inv, va = float(cy0) * inv, vb = float(cy1) * inv;
      const Vec3 corners[4] = {light.center + light.edge_u * ua + light.edge_v * va,
                               light.center + light.edge_u * ub + light.edge_v * va,
                               light.center + light.edge_u * ub + light.edge_v * vb,
                               light.center + light.edge_u * ua + light.edge_v * vb};
      return polygon_irradiance(corners, 4, hit.point, n, viewer_side);
    };
    // Adaptive penumbra sampling, as POV-Ray's adaptive area lights (POV-Ray 3.7 reference,
    // "area_light ... adaptive"): the light's k x k strata form a grid. A rectangle of strata
    // whose four corner samples agree takes their visibility for all the samples inside it,
    // without shadow rays; one whose corners disagree is split in four (sharing edges), down
    // to neighbouring strata, which are all traced. Where the light is wholly visible or
    // wholly hidden, 4 rays stand for N; in a penumbra, the rays follow the shadow's edge
    // across the light. Rectangles above `adaptive_penumbra_level` are split whatever their
    // corners say (POV-Ray's "adaptive n": (2^n + 1)^2 rays first), which catches an occluder
    // that hides the middle of the light but none of its corners.
    int8_t known[kMaxSamples];  // -1 untested; 0 blocked, 1 visible (traced); 2, 3 the same, inferred
    std::fill(known, known + count, int8_t(-1));
    if (adaptive) {
      struct Rect {
        int x0, y0, x1, y1, level;
      };
      Rect stack[4 * 16 + 1];  // depth first: at most 3 siblings waiting per level, log2(32) levels
      int top = 0;
      stack[top++] = {0, 0, grid - 1, grid - 1, 0};
      while (top > 0) {
        const Rect r = stack[--top];
        const int corners[4] = {r.y0 * grid + r.x0, r.y0 * grid + r.x1, r.y1 * grid + r.x0, r.y1 * grid + r.x1};
        bool all_usable = true, any_lit = false, any_blocked = false;
        for (int c : corners) {
          ensure_evaluated(c);
          if (!usable[c]) {
            all_usable = false;
            continue;
          }
          if (known[c] < 0) known[c] = visible(c) ? 1 : 0;
          (known[c] & 1 ? any_lit : any_blocked) = true;
        }
        const bool agree = all_usable && !(any_lit && any_blocked) && r.level >= options_.adaptive_penumbra_level;
        const bool smallest = r.x1 - r.x0 <= 1 && r.y1 - r.y0 <= 1;
        // The cells of the rectangle (edges included) in rows, or only those on its edges:
        // the cells strictly inside a rectangle that ends the subdivision are never another
        // rectangle's corners, so the closed form needs nothing of them one by one.
        auto for_cells = [&](bool edges_only, auto&& f) {
          for (int y = r.y0; y <= r.y1; ++y) {
            const bool edge_row = y == r.y0 || y == r.y1;
            const int step = edges_only && !edge_row ? std::max(1, r.x1 - r.x0) : 1;
            for (int x = r.x0; x <= r.x1; x += step) f(x, y, y * grid + x);
          }
        };
        if (agree) {
          const int8_t inferred = any_lit ? 3 : 2;
          for_cells(exact_lit, [&](int, int, int c) {
            // (An unevaluated sample is taken as usable, as its corners are.)
            if (known[c] >= 0 || ((!exact_lit || evaluated[c]) && !usable[c])) return;
            known[c] = inferred;
            ++context.counters.shadow_saved;
          });
          if (exact_lit) {
            // The inside's rays are saved too.
            context.counters.shadow_saved += uint64_t(std::max(0, r.x1 - r.x0 - 1) * std::max(0, r.y1 - r.y0 - 1));
          }
        }
        if (exact_lit && (agree || smallest)) {
          // The rectangles that end the subdivision partition the cells if each owns its
          // cells up to but not including its far edges (the next rectangle's), and those too
          // at the grid's far boundary. A lit one adds the closed form over what it owns; a
          // cell whose visibility was settled otherwise (traced, or inferred by a rectangle
          // it is a corner or edge of) keeps it, as it does without the closed form.
          const int ox1 = r.x1 == grid - 1 ? grid : r.x1, oy1 = r.y1 == grid - 1 ? grid : r.y1;
          // Lambert's formula costs about as much as evaluating 8 samples: smaller lit
          // rectangles sum their samples instead.
          const bool lit = agree && any_lit && (ox1 - r.x0) * (oy1 - r.y0) >= 8;
          if (lit) exact_sum += light.radiance * cells_irradiance(r.x0, r.y0, ox1, oy1);
          if (!lit && agree && any_lit) {
            // A small lit rectangle: its own samples, inside ones included.
            for (int y = r.y0; y < oy1; ++y)
              for (int x = r.x0; x < ox1; ++x) {
                const int c = y * grid + x;
                if (known[c] < 0) known[c] = 3;  // inside: not marked above
                ensure_evaluated(c);
              }
          }
          for_cells(agree && !(any_lit && !lit), [&](int x, int y, int c) {
            if (x >= ox1 || y >= oy1) return;  // the next rectangle's
            if (known[c] < 0 || (evaluated[c] && !usable[c])) return;
            const bool cell_lit = (known[c] & 1) != 0;
            if (lit && !cell_lit) {
              exact_sum -= light.radiance * cells_irradiance(x, y, x + 1, y + 1);
            } else if (!lit && cell_lit) {
              if (evaluated[c]) {
                light_sum += contribution(c);
              } else {
                exact_sum += light.radiance * cells_irradiance(x, y, x + 1, y + 1);
              }
            }
          });
          continue;
        }
        if (agree) continue;
        if (smallest) continue;  // every stratum is a corner: traced
        const int mx = (r.x0 + r.x1) / 2, my = (r.y0 + r.y1) / 2;
        const int xs[3] = {r.x0, mx, r.x1}, ys[3] = {r.y0, my, r.y1};
        const bool split_x = r.x1 - r.x0 >= 2, split_y = r.y1 - r.y0 >= 2;
        for (int j = 0; j < (split_y ? 2 : 1); ++j)
          for (int i = 0; i < (split_x ? 2 : 1); ++i)
            stack[top++] = {split_x ? xs[i] : r.x0, split_y ? ys[j] : r.y0, split_x ? xs[i + 1] : r.x1,
                            split_y ? ys[j + 1] : r.y1, r.level + 1};
      }
    }
    if (exact_lit) {
      // The quad's closed form covers kd times the colour; light_sum's samples carry theirs.
      sum += light_sum / float(count) + m.color * exact_sum * (m.kd * (m.physical() ? kInvPi : 1.0f));
      continue;
    }
    if (!adaptive && !node && !has_holes_ && options_.packet_shadow_rays) {
      // The samples' shadow rays all leave this point for one light: coherent enough to go
      // as packets of up to 16 (Intersector::occluded_packet), in the samples' order, so
      // that the sum is the same as one by one.
      for (int i = 0; i < count;) {
        int k = 0;
        for (; i < count && k < Intersector::kPacketSize; ++i) {
          if (!usable[i]) continue;
          rays[k] = spawn_ray_to(hit, samples[i].sample.point, time, options_.ray_offset);
          lane[k++] = i;
        }
        if (k == 0) break;
        if (k == 1)
          blocked[0] = intersector_.occluded(rays[0]);
        else
          intersector_.occluded_packet(rays, k, blocked);
        context.counters.shadow += uint64_t(k);
        for (int j = 0; j < k; ++j)
          if (!blocked[j]) light_sum += contribution(lane[j]);
      }
    } else {
      for (int i = 0; i < count; ++i) {
        if (!usable[i]) continue;
        const bool lit = known[i] >= 0 ? (known[i] & 1) != 0 : visible(i);
        if (!lit) continue;
        light_sum += contribution(i);
      }
    }
    sum += light_sum / float(count);
  }
  return sum;
}


// ---------------------------------------------------------------------------------------
// The walk of a sample's ray tree, once for RGB and once at sampled wavelengths.

// A ray waiting to be traced. A sample of a glossy or rough-transmission lobe draws its
// direction only when it is taken off the stack, so that the random stream is used in the
// order of the recursive formulation (each sample's subtree before the next sample's
// direction).
template <typename Lanes>
struct BasicWhittedIntegrator<Lanes>::PendingRay {
  // Not value-initialised: emplace_back() would zero the whole record first (a rep stos per
  // spawned ray, 10% of a glossy scene's shading time), then set the members below anyway.
  PendingRay() {}
  Ray ray;          // a lobe sample: its time only, until drawn
  Spectrum weight;  // the weight of this ray's radiance in the pixel
  MediumStack media;
  int depth = 0;
  int holes = 0;  // open surfaces this ray has passed through (bounded by kMaxHolePasses)
  bool hero_only = false;
  // The ray tree, when recorded: the node the ray adds its child to (`new_child`) or continues
  // (a ray through a hole), the record of the ray whose radiance this one is part of, and its
  // weight in that radiance.
  RayTreeNode* node = nullptr;
  bool new_child = false;
  RayKind kind = RayKind::Primary;
  int parent = -1;
  Spectrum factor;
  // A lobe sample (lobe_count > 0): sample `lobe_index` of `lobe_count`, stratified, from the
  // cos^n lobe about `axis`, leaving the surface at `site`; directions with dot(w, side) <= 0
  // carry nothing but count in the mean (their share of the weight is dropped).
  int lobe_index = 0, lobe_count = 0;
  Vec3 axis, side;
  float exponent = 0;
  Vec3 site_point, site_normal;  // the hit's point, geometric normal and offset bound:
  float site_offset = 0;         // what spawn_ray reads
};

template <typename Lanes>
struct BasicWhittedIntegrator<Lanes>::Walk {
  // The recorded tree's rays: each one's own light, and what its children have added, summed
  // back to the root once the walk is over (children come after their parent).
  struct Record {
    int parent;
    Spectrum factor;  // weight in the parent's radiance
    Spectrum value;   // own light, then plus the children's
    RayTreeNode* node;
    bool sets_radiance;  // false for the segment before a hole: the node holds the one after it
    bool hero_only;
  };
  std::vector<PendingRay> pending;
  std::vector<Record> records;
  Spectrum sum;
  bool recording = false;
};

template <typename Lanes>
Rgb BasicWhittedIntegrator<Lanes>::radiance(const Ray& camera_ray, SampleContext& context) const {
  const Lanes lanes = Lanes::for_sample(context);
  return lanes.to_rgb(estimate(camera_ray, false, nullptr, lanes, context, nullptr, nullptr));
}

template <typename Lanes>
Rgb BasicWhittedIntegrator<Lanes>::radiance_from_first_hit(const Ray& camera_ray, const Hit* hit,
                                                           SampleContext& context) const {
  const Lanes lanes = Lanes::for_sample(context);
  return lanes.to_rgb(estimate(camera_ray, true, hit, lanes, context, nullptr, nullptr));
}

template <typename Lanes>
void BasicWhittedIntegrator<Lanes>::radiance_from_first_hits(const Ray* camera_rays, const Hit* hits,
                                                             const bool* found, const bool* active, int count,
                                                             SampleContext* contexts, Rgb* out) const {
  PointShadows traced[Intersector::kPacketSize];
  trace_point_shadow_packets(camera_rays, hits, found, active, count, traced);
  for (int i = 0; i < count; ++i) {
    if (!active[i]) {
      out[i] = Rgb(0.0f);
      continue;
    }
    // The shadow packets drew nothing from the streams: each lane's wavelengths come first,
    // as in radiance().
    const Lanes lanes = Lanes::for_sample(contexts[i]);
    out[i] = lanes.to_rgb(
        estimate(camera_rays[i], true, found[i] ? &hits[i] : nullptr, lanes, contexts[i], nullptr, &traced[i]));
  }
}

template <typename Lanes>
Rgb BasicWhittedIntegrator<Lanes>::radiance_with_tree(const Ray& camera_ray, SampleContext& context,
                                                      RayTreeNode& tree) const {
  tree.kind = RayKind::Primary;
  const Lanes lanes = Lanes::for_sample(context);
  return lanes.to_rgb(estimate(camera_ray, false, nullptr, lanes, context, &tree, nullptr));
}

template <typename Lanes>
SampledSpectrum BasicWhittedIntegrator<Lanes>::spectral_radiance(const Ray& camera_ray,
                                                                 const SampledWavelengths& wavelengths,
                                                                 SampleContext& context) const {
  if constexpr (Lanes::kSpectral) {
    const Lanes lanes(wavelengths);
    return estimate(camera_ray, false, nullptr, lanes, context, nullptr, nullptr);
  } else {
    throw std::logic_error("spectral_radiance needs the spectral integrator");
  }
}

template <typename Lanes>
auto BasicWhittedIntegrator<Lanes>::estimate(const Ray& camera_ray, bool hit_known, const Hit* first_hit,
                                             const Lanes& lanes, SampleContext& context, RayTreeNode* tree,
                                             const PointShadows* traced) const -> Spectrum {
  // One walk per thread, reused: its stack keeps the capacity the deepest sample needed.
  static thread_local Walk walk;
  walk.pending.clear();
  walk.records.clear();
  walk.sum = Lanes::uniform(0.0f);
  walk.recording = tree != nullptr;

  PendingRay root;
  root.ray = camera_ray;
  root.weight = Lanes::uniform(1.0f);
  root.node = tree;
  root.factor = Lanes::uniform(1.0f);
  {
    Hit hit;
    const Hit* found = first_hit;
    if (!hit_known) found = intersector_.intersect(camera_ray, hit) ? &hit : nullptr;
    shade(root, lanes, found, context, walk, traced);
  }
  Lanes ray_lanes = lanes;
  while (!walk.pending.empty()) {
    PendingRay ray = std::move(walk.pending.back());
    walk.pending.pop_back();
    if (ray.lobe_count > 0) {
      float u1, u2;
      pattern_sample(SamplePattern::Stratified, ray.lobe_index, ray.lobe_count, context.rng, u1, u2);
      const Vec3 w = Frame::from_normal(ray.axis).to_world(sample_cosine_power(u1, u2, ray.exponent));
      if (dot(w, ray.side) <= 0) continue;
      Hit site;
      site.point = ray.site_point;
      site.geometric_normal = ray.site_normal;
      site.offset_scale = ray.site_offset;
      respawn_ray(ray.ray, site, w, options_.ray_offset);
      ++context.counters.secondary;
    }
    if (ray.node && ray.new_child) ray.node = ray.node->add_child(ray.kind);
    ray_lanes.hero_only = ray.hero_only;
    Hit hit;
    const bool found = intersector_.intersect(ray.ray, hit);
    shade(ray, ray_lanes, found ? &hit : nullptr, context, walk, nullptr);
  }

  if (walk.recording) {
    // Children were recorded after their parents: summing from the last record back gives
    // every ray its subtree's radiance, as the recursive formulation returns it.
    for (int i = int(walk.records.size()) - 1; i >= 0; --i) {
      const typename Walk::Record& r = walk.records[i];
      if (r.sets_radiance && r.node) {
        ray_lanes.hero_only = r.hero_only;
        r.node->radiance = ray_lanes.to_rgb(r.value);
      }
      if (r.parent >= 0) walk.records[r.parent].value += r.factor * r.value;
    }
  }
  return walk.sum;
}

template <typename Lanes>
void BasicWhittedIntegrator<Lanes>::shade(const PendingRay& pending, const Lanes& lanes, const Hit* found,
                                          SampleContext& context, Walk& walk, const PointShadows* traced) const {
  const Ray& ray = pending.ray;
  const MediumStack& media = pending.media;
  RayTreeNode* node = pending.node;
  // Beer–Lambert: inside an absorbing dielectric the radiance arriving along this segment is
  // attenuated by e^(−σ s), s the geometric length travelled (infinite on a miss); at sampled
  // wavelengths σ(λ) comes from the RGB σ by the reflectance upsampling.
  Spectrum attenuation = Lanes::uniform(1.0f);
  if (!media.empty()) {
    const Rgb& sigma_rgb = scene_.materials[media.innermost()].absorption;
    if (sigma_rgb != Rgb(0.0f)) {
      const float s = found ? found->t * length(ray.direction) : INFINITY;
      attenuation = Lanes::map(lanes.reflectance(sigma_rgb), [s](float sigma) {
        sigma = std::max(0.0f, sigma);
        return sigma > 0 ? std::exp(-sigma * s) : 1.0f;
      });
    }
  }
  const Spectrum weight = pending.weight * attenuation;
  int record = -1;
  if (walk.recording) {
    record = int(walk.records.size());
    walk.records.push_back(
        {pending.parent, pending.factor, Lanes::uniform(0.0f), node, true, lanes.hero_only});
  }
  if (node) {
    node->origin = ray.origin;
    node->direction = ray.direction;
    node->weight = lanes.weight_to_rgb(weight);
  }
  if (!found) {
    // The environment, where the scene has one, replaces the flat background colour.
    const Rgb missed = scene_.environment.present() ? scene_.environment.radiance(normalize(ray.direction))
                                                    : scene_.background;
    const Spectrum background = lanes.illuminant(missed);
    walk.sum += weight * background;
    if (record >= 0) walk.records[record].value = background * attenuation;
    return;
  }
  const Hit& hit = *found;
  const Material& stored = scene_.materials[hit.material];
  if (pending.holes < kMaxHolePasses && passes_through_hole(stored, hit, context.rng)) {
    // A hole: the ray goes on unbent, and the absorption of the segment so far still applies.
    PendingRay onward;
    onward.ray = spawn_ray(hit, ray.direction, ray.time, options_.ray_offset);
    onward.weight = weight;
    onward.media = media;
    onward.depth = pending.depth;
    onward.holes = pending.holes + 1;
    onward.hero_only = lanes.hero_only;
    onward.node = node;
    onward.parent = record;
    onward.factor = attenuation;
    if (record >= 0) walk.records[record].sets_radiance = false;
    walk.pending.push_back(std::move(onward));
    return;
  }
  if (stored.textured()) {
    // Only textured hits build a material of their own: an untextured one (the common case)
    // is shaded from the scene's record without constructing or copying anything.
    const Material textured = stored.at(hit.attributes);
    shade_surface(pending, lanes, hit, textured, weight, attenuation, record, context, walk, traced);
    return;
  }
  shade_surface(pending, lanes, hit, stored, weight, attenuation, record, context, walk, traced);
}

template <typename Lanes>
void BasicWhittedIntegrator<Lanes>::shade_surface(const PendingRay& pending, const Lanes& lanes, const Hit& hit,
                                                  const Material& m, const Spectrum& weight,
                                                  const Spectrum& attenuation, int record, SampleContext& context,
                                                  Walk& walk, const PointShadows* traced) const {
  const Ray& ray = pending.ray;
  const MediumStack& media = pending.media;
  RayTreeNode* node = pending.node;
  const int depth = pending.depth;
  const Vec3 d = normalize(ray.direction);
  const Vec3 to_viewer = -d;
  bool entering;
  const Vec3 n = facing_normal(hit, d, entering);
  if (node) {
    node->hit = true;
    node->t = hit.t;
    node->point = hit.point;
    node->normal = n;
    node->primitive = hit.primitive;
    node->material = hit.material;
  }

  // The lights' colours are RGB: the local light is summed in RGB and turned into a spectrum
  // once.
  Rgb local = direct_lighting(hit, m, n, to_viewer, ray.time, context, node, traced);
  if (!scene_.area_lights.empty()) local += area_lighting(hit, m, n, to_viewer, ray.time, context, node);
  if (m.emission != Rgb(0.0f) && (entering || m.two_sided_emission)) local += m.emission;
  if (local != Rgb(0.0f)) {
    const Spectrum own = lanes.illuminant(local);
    walk.sum += weight * own;
    if (record >= 0) walk.records[record].value = own * attenuation;
  }
  if (depth >= options_.max_depth) return;

  // The rays this hit spawns, in the order the recursive formulation traces them: the glossy
  // lobe's samples, the mirror ray, then the refracted ray or its lobe's samples. They are
  // pushed in that order and the range reversed, so that they come off the stack in it.
  const size_t first_spawned = walk.pending.size();
  auto spawn = [&](const Spectrum& branch, const Spectrum& factor, const MediumStack& beyond, bool hero_only,
                   RayKind kind) -> PendingRay& {
    PendingRay& r = walk.pending.emplace_back();
    r.ray.time = ray.time;
    r.weight = branch;
    r.media = beyond;
    r.depth = depth + 1;
    r.hero_only = hero_only;
    r.node = node;
    r.new_child = true;
    r.kind = kind;
    r.parent = record;
    r.factor = factor * attenuation;
    return r;
  };
  auto spawn_lobe = [&](int count, const Spectrum& branch, const Spectrum& factor, const MediumStack& beyond,
                        bool hero_only, RayKind kind, const Vec3& axis, float exponent, const Vec3& side) {
    for (int i = 0; i < count; ++i) {
      PendingRay& r = spawn(branch, factor, beyond, hero_only, kind);
      r.lobe_index = i;
      r.lobe_count = count;
      r.axis = axis;
      r.side = side;
      r.exponent = exponent;
      r.site_point = hit.point;
      r.site_normal = hit.geometric_normal;
      r.site_offset = hit.offset_scale;
    }
  };

  const float cos_i = dot(to_viewer, n);
  // NFF's T is the weight of a smooth dielectric: Fresnel splits it into reflection and
  // refraction, and total internal reflection sends all of it to the mirror direction.
  // At sampled wavelengths a dispersive interface has a Fresnel term per wavelength, and
  // the refracted ray follows the hero's direction only (`splits`).
  Spectrum fresnel = Lanes::uniform(0.0f);
  float hero_fresnel = 0.0f;
  Vec3 transmitted;
  bool can_refract = false;
  bool splits = false;
  if (m.is_dielectric()) {
    // The medium on the other side is the one the ray is in (entering) or returns to
    // (leaving): air unless this glass is nested inside another. A thin wall has the
    // same medium on both sides and lets the ray through undeviated.
    const MediumStack beyond = media.left(hit.material);
    const Material* here = media.empty() ? nullptr : &scene_.materials[media.innermost()];
    const Material* outside = entering ? here : (beyond.empty() ? nullptr : &scene_.materials[beyond.innermost()]);
    const Material* other = m.thin_walled ? here : outside;
    const bool lane_dependent = Lanes::kSpectral && (m.is_dispersive() || (outside && outside->is_dispersive()));
    splits = lane_dependent && !lanes.hero_only && !m.thin_walled;
    float f[Lanes::kIorLanes];
    for (int i = 0; i < Lanes::kIorLanes; ++i) {
      if (i > 0 && !lane_dependent) {
        f[i] = f[0];
        continue;
      }
      const float n_out = other ? lanes.ior(*other, i) : 1.0f, n_in = lanes.ior(m, i);
      const float eta_i = entering || m.thin_walled ? n_out : n_in;
      const float eta_t = entering || m.thin_walled ? n_in : n_out;
      f[i] = fresnel_dielectric(cos_i, eta_i, eta_t);
      if (i == 0) {
        if (m.thin_walled) {
          can_refract = f[0] < 1.0f;
          transmitted = d;
        } else {
          can_refract = f[0] < 1.0f && refract(d, n, eta_i / eta_t, transmitted);
        }
        if (!can_refract) f[0] = 1.0f;
        hero_fresnel = f[0];
      }
    }
    fresnel = Lanes::from_lanes(f);
  }
  const Vec3 mirror = reflect(d, n);
  if (m.glossy_exponent > 0 && m.ks > 0) {
    // Glossy: the Ks part of the mirror spread over a cos^n lobe around the mirror
    // direction; its estimate is Ks times the mean radiance of rays drawn from the lobe
    // (directions below the surface carry nothing). The dielectric part stays a mirror.
    const Spectrum gloss_weight = lanes.reflectance(m.specular_color) * m.ks;
    const int count = depth == 0 ? std::max(1, m.glossy_samples) : 1;
    if (Lanes::max_value(weight * gloss_weight) > options_.min_contribution) {
      const Vec3 outward = entering ? hit.geometric_normal : -hit.geometric_normal;
      spawn_lobe(count, weight * gloss_weight / float(count), gloss_weight / float(count), media, lanes.hero_only,
                 RayKind::Reflection, mirror, m.glossy_exponent, outward);
    }
  }
  Spectrum reflect_weight = fresnel * m.transmittance;
  if (m.glossy_exponent <= 0) reflect_weight = lanes.reflectance(m.specular_color) * m.ks + reflect_weight;
  const Spectrum branch_r = weight * reflect_weight;
  if (Lanes::max_value(branch_r) > options_.min_contribution) {
    PendingRay& r = spawn(branch_r, reflect_weight, media, lanes.hero_only, RayKind::Reflection);
    r.ray = spawn_ray(hit, mirror, ray.time, options_.ray_offset);
    ++context.counters.secondary;
  }
  if (can_refract) {
    Spectrum transmit_weight;
    if (splits) {
      float t[Lanes::kIorLanes] = {};
      t[0] = float(Lanes::kIorLanes) * m.transmittance * (1.0f - hero_fresnel);
      transmit_weight = Lanes::from_lanes(t);
    } else {
      transmit_weight = Lanes::map(fresnel, [&m](float f) { return m.transmittance * (1.0f - f); });
    }
    transmit_weight = lanes.reflectance(m.transmission_color) * transmit_weight;
    const Spectrum branch_t = weight * transmit_weight;
    if (Lanes::max_value(branch_t) > options_.min_contribution) {
      const bool hero_only = lanes.hero_only || splits;
      const MediumStack inside =
          m.thin_walled ? media : (entering ? media.entered(hit.material) : media.left(hit.material));
      const Vec3 ideal = normalize(transmitted);
      if (m.transmission_glossy_exponent > 0) {
        // Rough transmission: the refracted ray spread over a cos^n lobe around the ideal
        // refracted direction, as glossy reflection spreads the mirror ray; directions that
        // would not cross the surface carry nothing.
        const int count = depth == 0 ? std::max(1, m.glossy_samples) : 1;
        const Vec3 beyond_side = entering ? -hit.geometric_normal : hit.geometric_normal;
        spawn_lobe(count, branch_t / float(count), transmit_weight / float(count), inside, hero_only,
                   RayKind::Refraction, ideal, m.transmission_glossy_exponent, beyond_side);
      } else {
        PendingRay& r = spawn(branch_t, transmit_weight, inside, hero_only, RayKind::Refraction);
        r.ray = spawn_ray(hit, ideal, ray.time, options_.ray_offset);
        ++context.counters.secondary;
      }
    }
  }
  std::reverse(walk.pending.begin() + first_spawned, walk.pending.end());
}

template class BasicWhittedIntegrator<RgbLanes>;
template class BasicWhittedIntegrator<SpectralLanes>;

}  // namespace durer
