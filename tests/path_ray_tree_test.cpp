// The path integrator's ray tree (`durer trace --integrator path`): the recorded path is the
// one radiance() traces (same random numbers, same value, same rays), its recorded
// contributions add up to its radiance, it scatters no more often than max_depth allows, and
// it says how it ended: escaped to the environment, Russian roulette, the depth limit.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "apps/ray_tree_json.h"
#include "apps/render_assembly.h"
#include "io/scene_loader.h"
#include "renderer/camera.h"
#include "shading/path_integrator.h"

namespace fs = std::filesystem;

namespace durer {
namespace {

const fs::path kScenes = fs::path(DURER_SOURCE_DIR) / "assets" / "scenes";

// The camera ray, then each scattered ray: the path's chain (shadow rays hang off it).
std::vector<const RayTreeNode*> path_of(const RayTreeNode& tree) {
  std::vector<const RayTreeNode*> chain{&tree};
  for (;;) {
    const RayTreeNode* next = nullptr;
    for (const auto& child : chain.back()->children) {
      if (child->kind == RayKind::Shadow) continue;
      EXPECT_EQ(next, nullptr) << "a path ray has one scattered child at most";
      next = child.get();
    }
    if (!next) return chain;
    chain.push_back(next);
  }
}

// What the tree says each of its rays added to the pixel: a path ray its weight times the
// emission it saw, a shadow ray its weight times the light it let through (RGB); or the
// `contribution` each records, taken per wavelength (RGB and spectral).
Rgb sum_of_contributions(const RayTreeNode& tree, bool recorded) {
  Rgb sum(0.0f);
  std::vector<const RayTreeNode*> pending{&tree};
  while (!pending.empty()) {
    const RayTreeNode* n = pending.back();
    pending.pop_back();
    sum += recorded ? n->contribution : n->weight * (n->kind == RayKind::Shadow ? n->radiance : n->emission);
    for (const auto& c : n->children) pending.push_back(c.get());
  }
  return sum;
}

bool same_bits(float a, float b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// A scene loaded from assets/scenes, its camera rays jittered within pixels, each with its
// own stream, traced by both entry points of the path integrator.
class PathRayTree : public ::testing::Test {
 protected:
  void load(const std::string& name) {
    scene_ = load_scene((kScenes / name).string());
    backend_ = make_backend(scene_, BackendChoice{});
  }
  Ray camera_ray(int i) const {
    const Camera camera(scene_.camera, scene_.settings.width, scene_.settings.height);
    Pcg32 jitter(7, uint64_t(i));
    return camera.generate_ray(jitter.next_float() * float(scene_.settings.width),
                               jitter.next_float() * float(scene_.settings.height));
  }
  static SampleContext context_for(int i) {
    SampleContext c;
    c.rng = Pcg32(0x5eed, uint64_t(i));
    return c;
  }
  Scene scene_;
  std::unique_ptr<Intersector> backend_;
};

// radiance_with_tree draws the same numbers as radiance(): the same value to the bit, the same
// rays counted, and the stream left in the same state; RGB and at sampled wavelengths.
TEST_F(PathRayTree, the_recorded_path_is_the_one_radiance_traces) {
  load("cornell_area.json");  // diffuse walls, a quad light, a glass sphere
  PathOptions options = PathOptions::from(scene_.settings);
  options.max_depth = 16;
  const PathIntegrator rgb(scene_, *backend_, options);
  const SpectralPathIntegrator spectral(scene_, *backend_, options);
  for (const Integrator* integrator : {static_cast<const Integrator*>(&rgb), static_cast<const Integrator*>(&spectral)}) {
    int nonzero = 0, refracted = 0;
    for (int i = 0; i < 400; ++i) {
      const Ray ray = camera_ray(i);
      SampleContext plain = context_for(i), traced = context_for(i);
      const Rgb expected = integrator->radiance(ray, plain);
      RayTreeNode tree;
      const Rgb value = integrator->radiance_with_tree(ray, traced, tree);
      for (int c = 0; c < 3; ++c) {
        ASSERT_TRUE(same_bits(value[c], expected[c])) << "sample " << i << " channel " << c;
        ASSERT_TRUE(same_bits(tree.radiance[c], expected[c])) << "sample " << i << " channel " << c;
      }
      ASSERT_EQ(traced.counters.shadow, plain.counters.shadow) << "sample " << i;
      ASSERT_EQ(traced.counters.secondary, plain.counters.secondary) << "sample " << i;
      ASSERT_EQ(traced.rng.next_u32(), plain.rng.next_u32()) << "sample " << i;
      // Every traced ray is in the tree: the scene has no surfaces with holes, so each
      // secondary ray is one scattered node and each shadow ray one shadow node.
      const std::vector<const RayTreeNode*> chain = path_of(tree);
      uint64_t shadows = 0;
      for (const RayTreeNode* n : chain)
        for (const auto& c : n->children) shadows += c->kind == RayKind::Shadow;
      ASSERT_EQ(uint64_t(chain.size() - 1), plain.counters.secondary) << "sample " << i;
      ASSERT_EQ(shadows, plain.counters.shadow) << "sample " << i;
      nonzero += max_component(expected) > 0;
      for (const RayTreeNode* n : chain) refracted += n->kind == RayKind::Refraction;
    }
    EXPECT_GT(nonzero, 200);
    EXPECT_GT(refracted, 0);  // some paths go through the glass sphere
  }
}

// The pixel's value is the sum of what the tree records: emission seen by path rays (MIS
// weighted) and light let through by shadow rays, each times its ray's weight. And each path
// ray's radiance, times its weight, is what the path added from that ray on. At sampled
// wavelengths the recorded contributions add up (the RGB products do not: each factor is
// the RGB estimate of four lanes).
TEST_F(PathRayTree, the_recorded_contributions_add_up_to_the_radiance) {
  load("cornell_area.json");
  PathOptions options = PathOptions::from(scene_.settings);
  options.max_depth = 12;
  const PathIntegrator rgb(scene_, *backend_, options);
  const SpectralPathIntegrator spectral(scene_, *backend_, options);
  for (const Integrator* integrator : {static_cast<const Integrator*>(&rgb), static_cast<const Integrator*>(&spectral)}) {
    const bool is_rgb = integrator == &rgb;
    int weighed = 0, bsdf_hits = 0;
    for (int i = 0; i < 400; ++i) {
      SampleContext context = context_for(i);
      RayTreeNode tree;
      const Rgb L = integrator->radiance_with_tree(camera_ray(i), context, tree);
      const float tolerance = 1e-5f * max_component(L) + 1e-7f;
      const Rgb recorded = sum_of_contributions(tree, true);
      for (int c = 0; c < 3; ++c) ASSERT_NEAR(recorded[c], L[c], tolerance) << "sample " << i << " channel " << c;
      const std::vector<const RayTreeNode*> chain = path_of(tree);
      for (size_t k = 0; k < chain.size(); ++k) {
        const RayTreeNode& n = *chain[k];
        for (const auto& c : n.children)
          if (c->kind == RayKind::Shadow && !c->hit) weighed += c->mis_weight > 0 && c->mis_weight < 1;
        bsdf_hits += n.depth > 0 && n.mis_weight > 0 && n.mis_weight < 1;
      }
      if (!is_rgb) continue;
      const Rgb sum = sum_of_contributions(tree, false);
      for (int c = 0; c < 3; ++c) ASSERT_NEAR(sum[c], L[c], tolerance) << "sample " << i << " channel " << c;
      for (size_t k = 0; k < chain.size(); ++k) {
        // From this ray on: the emission each ray saw and the light its shadow rays let through.
        Rgb from_here(0.0f);
        for (size_t j = k; j < chain.size(); ++j) {
          from_here += chain[j]->weight * chain[j]->emission;
          for (const auto& c : chain[j]->children)
            if (c->kind == RayKind::Shadow) from_here += c->weight * c->radiance;
        }
        const Rgb returned = chain[k]->weight * chain[k]->radiance;
        for (int c = 0; c < 3; ++c)
          ASSERT_NEAR(returned[c], from_here[c], tolerance) << "sample " << i << " ray " << k;
      }
    }
    // Both sampling techniques reach the quad light and are weighed against each other.
    EXPECT_GT(weighed, 100);
    EXPECT_GT(bsdf_hits, 0);
  }
}

// A path scatters at most max_depth times; where it stops there, the tree says so.
TEST_F(PathRayTree, a_path_scatters_no_more_often_than_max_depth_allows) {
  load("cornell_area.json");
  for (const int max_depth : {0, 1, 2, 3}) {
    PathOptions options = PathOptions::from(scene_.settings);
    options.max_depth = max_depth;
    const PathIntegrator integrator(scene_, *backend_, options);
    int at_limit = 0;
    for (int i = 0; i < 200; ++i) {
      SampleContext context = context_for(i);
      RayTreeNode tree;
      integrator.radiance_with_tree(camera_ray(i), context, tree);
      const std::vector<const RayTreeNode*> chain = path_of(tree);
      const int bounces = int(chain.size()) - 1;
      ASSERT_LE(bounces, max_depth) << "sample " << i;
      for (size_t k = 0; k + 1 < chain.size(); ++k) ASSERT_EQ(chain[k]->terminated, PathEnd::None);
      ASSERT_NE(chain.back()->terminated, PathEnd::None) << "sample " << i;
      if (chain.back()->terminated == PathEnd::MaxDepth) {
        ASSERT_EQ(bounces, max_depth) << "sample " << i;
        ASSERT_TRUE(chain.back()->hit);
        ++at_limit;
      }
      for (size_t k = 1; k < chain.size(); ++k) {
        ASSERT_EQ(chain[k]->depth, int(k));
        ASSERT_GT(chain[k]->pdf, 0.0f);
        ASSERT_NE(chain[k]->lobe, nullptr);
      }
    }
    EXPECT_GT(at_limit, 50) << "max_depth " << max_depth;  // the box (open at the front) holds many paths
  }
}

// Past rr_depth bounces the path plays Russian roulette at each hit: the tree records the
// survival probability, and where the path lost, that roulette ended it. A survivor's weight
// is divided by its probability.
TEST_F(PathRayTree, russian_roulette_records_its_survival_probability_and_ends_paths) {
  load("cornell_area.json");
  PathOptions options = PathOptions::from(scene_.settings);
  options.max_depth = 64;
  const PathIntegrator integrator(scene_, *backend_, options);
  int ended = 0, survived = 0;
  for (int i = 0; i < 300; ++i) {
    SampleContext context = context_for(i);
    RayTreeNode tree;
    integrator.radiance_with_tree(camera_ray(i), context, tree);
    const std::vector<const RayTreeNode*> chain = path_of(tree);
    for (size_t k = 0; k < chain.size(); ++k) {
      const RayTreeNode& n = *chain[k];
      const bool played = n.survival_probability >= 0;
      // Roulette is played at the hit of ray rr_depth and later ones, where the path goes on.
      const bool goes_on = k + 1 < chain.size() || n.terminated == PathEnd::Roulette;
      ASSERT_EQ(played, n.depth >= options.rr_depth && goes_on) << "sample " << i << " ray " << k;
      if (played) {
        ASSERT_GT(n.survival_probability, 0.0f);
        ASSERT_LE(n.survival_probability, 0.95f);
      }
      if (n.terminated == PathEnd::Roulette) {
        ASSERT_TRUE(played);
        ++ended;
      }
      // Lambertian walls: a diffuse sample's weight is the albedo (f cos / pdf), so the next
      // ray's weight is this one's times an albedo, over the survival probability.
      if (played && k + 1 < chain.size() &&
          chain[k + 1]->lobe == std::string("diffuse reflection")) {
        const float ratio = chain[k + 1]->weight.y / n.weight.y * n.survival_probability;
        EXPECT_LT(ratio, 1.0f) << "sample " << i;
        EXPECT_GT(ratio, 0.05f) << "sample " << i;
        ++survived;
      }
    }
  }
  EXPECT_GT(ended, 10);
  EXPECT_GT(survived, 10);
}

// A ray that leaves the scene sees the environment: the tree records it, with the emission
// it saw and its MIS weight (1 for the camera ray, which no light sample can reach).
TEST_F(PathRayTree, a_ray_that_escapes_records_the_environment_it_sees) {
  load("environment_spheres.json");  // a sun-and-sky map and a directional light
  ASSERT_TRUE(scene_.environment.present());
  const int environment = int(scene_.point_lights.size() + scene_.area_lights.size());
  const PathIntegrator integrator(scene_, *backend_, PathOptions::from(scene_.settings));
  int camera_escapes = 0, bounce_escapes = 0, weighed = 0;
  for (int i = 0; i < 300; ++i) {
    SampleContext context = context_for(i);
    RayTreeNode tree;
    const Rgb L = integrator.radiance_with_tree(camera_ray(i), context, tree);
    const std::vector<const RayTreeNode*> chain = path_of(tree);
    const RayTreeNode& last = *chain.back();
    if (last.terminated != PathEnd::Escaped) continue;
    ASSERT_FALSE(last.hit);
    ASSERT_GE(last.mis_weight, 0.0f) << "sample " << i;
    ASSERT_EQ(last.light, environment);
    ASSERT_GT(max_component(last.emission), 0.0f);
    if (chain.size() == 1) {
      ++camera_escapes;
      EXPECT_EQ(last.mis_weight, 1.0f);
      for (int c = 0; c < 3; ++c) EXPECT_EQ(L[c], last.emission[c]);  // the sky is all it sees
    } else {
      ++bounce_escapes;
      weighed += last.mis_weight < 1.0f && !chain[chain.size() - 2]->children.empty();
    }
  }
  EXPECT_GT(camera_escapes, 10);
  EXPECT_GT(bounce_escapes, 10);
  EXPECT_GT(weighed, 0);  // off the clay sphere, weighed against sampling the environment
}

// The JSON `durer trace` prints for a path: the path fields where they belong.
TEST_F(PathRayTree, the_json_tree_names_lobes_pdfs_emission_and_the_end_of_the_path) {
  load("cornell_area.json");
  PathOptions options = PathOptions::from(scene_.settings);
  const PathIntegrator integrator(scene_, *backend_, options);
  bool found = false;
  for (int i = 0; i < 200 && !found; ++i) {
    SampleContext context = context_for(i);
    RayTreeNode tree;
    integrator.radiance_with_tree(camera_ray(i), context, tree);
    const std::vector<const RayTreeNode*> chain = path_of(tree);
    if (chain.size() < 3 || chain.back()->terminated != PathEnd::Light) continue;
    found = true;
    const nlohmann::json j = ray_tree_to_json(tree, scene_);
    std::ostringstream compact;
    write_ray_tree_json(compact, tree, scene_);
    EXPECT_EQ(nlohmann::json::parse(compact.str()), j);
    EXPECT_EQ(j.at("type"), "primary");
    EXPECT_FALSE(j.contains("pdf"));
    const nlohmann::json* ray = &j;
    for (size_t k = 1; k < chain.size(); ++k) {
      const nlohmann::json* next = nullptr;
      for (const nlohmann::json& c : ray->at("children")) {
        if (c.at("type") == "shadow") {
          EXPECT_TRUE(c.contains("light"));
          EXPECT_TRUE(c.contains("occluded"));
        } else {
          next = &c;
        }
      }
      ASSERT_NE(next, nullptr);
      ray = next;
      EXPECT_GT(ray->at("pdf").get<float>(), 0.0f);
      EXPECT_TRUE(ray->at("lobe").is_string());
    }
    EXPECT_EQ(ray->at("terminated"), "light");
    EXPECT_EQ(ray->at("hit").at("shape"), "light");
    EXPECT_EQ(ray->at("hit").at("light"), 0);
    EXPECT_EQ(ray->at("light"), 0);
    EXPECT_TRUE(ray->contains("emission"));
    EXPECT_TRUE(ray->contains("mis_weight"));
    EXPECT_TRUE(ray->contains("contribution"));
  }
  EXPECT_TRUE(found) << "no path of two bounces or more reached the light";
}

}  // namespace
}  // namespace durer
