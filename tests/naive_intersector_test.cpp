// The naive backend against Embree: random rays in random scenes, known-answer cases for
// each primitive test, and whole SPD renders.
#include "renderer/embree/embree_intersector.h"
#include "renderer/naive/naive_intersector.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <optional>
#include <string>
#include <vector>

#include "io/scene_loader.h"
#include "renderer/intersector.h"
#include "renderer/random.h"
#include "renderer/sample_loop.h"
#include "renderer/shapes.h"
#include "renderer/threading.h"
#include "shading/whitted_integrator.h"
#include "tests/test_support.h"

namespace durer {
namespace {

using SphereMethod = NaiveOptions::SphereMethod;
constexpr SphereMethod kSphereMethods[] = {SphereMethod::Geometric, SphereMethod::Algebraic, SphereMethod::Stable};

const char* method_name(SphereMethod m) {
  switch (m) {
    case SphereMethod::Geometric: return "geometric";
    case SphereMethod::Algebraic: return "algebraic";
    case SphereMethod::Stable: return "stable";
  }
  return "?";
}

float uniform(Pcg32& rng, float lo, float hi) { return lo + (hi - lo) * rng.next_float(); }
Vec3 uniform_in_box(Pcg32& rng, float lo, float hi) {
  return {uniform(rng, lo, hi), uniform(rng, lo, hi), uniform(rng, lo, hi)};
}
Vec3 uniform_direction(Pcg32& rng) {
  while (true) {
    const Vec3 v = uniform_in_box(rng, -1, 1);
    const float l2 = length_squared(v);
    if (l2 > 1e-4f && l2 <= 1) return v / std::sqrt(l2);
  }
}

// 200 spheres (every tenth inside-only), a soup of 1000 triangles, a wavy 25x20 grid of
// 1000 triangles sharing edges and vertices, and 20 cones, in [-10, 10]^3.
Scene random_scene(uint64_t seed) {
  Pcg32 rng(seed, 1);
  Scene scene;
  scene.materials.push_back(Material{});
  TriangleMesh soup;
  for (uint32_t i = 0; i < 1000; ++i) {
    const Vec3 c = uniform_in_box(rng, -10, 10);
    for (int k = 0; k < 3; ++k) soup.positions.push_back(c + uniform_in_box(rng, -1.5f, 1.5f));
    for (uint32_t k = 0; k < 3; ++k) soup.indices.push_back(3 * i + k);
  }
  scene.meshes.push_back(soup);
  TriangleMesh grid;
  const int nx = 25, ny = 20;
  for (int y = 0; y <= ny; ++y)
    for (int x = 0; x <= nx; ++x)
      grid.positions.push_back({-10 + 20.0f * x / nx, uniform(rng, -2, 2), -10 + 20.0f * y / ny});
  for (int y = 0; y < ny; ++y)
    for (int x = 0; x < nx; ++x) {
      const uint32_t a = uint32_t(y * (nx + 1) + x), b = a + 1, c = a + uint32_t(nx + 1), d = c + 1;
      for (uint32_t i : {a, b, d, a, d, c}) grid.indices.push_back(i);
    }
  scene.meshes.push_back(grid);
  for (int i = 0; i < 200; ++i) {
    Sphere s;
    s.center = uniform_in_box(rng, -10, 10);
    s.radius = uniform(rng, 0.1f, 1.5f);
    s.inside_only = i % 10 == 0;
    scene.spheres.push_back(s);
  }
  for (int i = 0; i < 20; ++i) {
    Cone c;
    c.base = uniform_in_box(rng, -10, 10);
    c.apex = c.base + uniform_direction(rng) * uniform(rng, 0.5f, 3);
    c.base_radius = uniform(rng, 0.1f, 1);
    c.apex_radius = i % 3 == 0 ? c.base_radius : uniform(rng, 0, 1);
    c.inside_only = i % 5 == 0;
    scene.cones.push_back(c);
  }
  scene.finalize();
  return scene;
}

// Origins in [-12, 12]^3, directions of length 0.25 to 4; a quarter with a finite t_max
// and an eighth with t_min > 0, so the interval is tested as well.
std::vector<Ray> random_rays(uint64_t seed, int count) {
  Pcg32 rng(seed, 2);
  std::vector<Ray> rays(static_cast<size_t>(count));
  for (Ray& r : rays) {
    r.origin = uniform_in_box(rng, -12, 12);
    const float len = uniform(rng, 0.25f, 4);
    r.direction = uniform_direction(rng) * len;
    if (rng.next_u32() % 4 == 0) r.t_max = uniform(rng, 0, 20) / len;
    if (rng.next_u32() % 8 == 0) r.t_min = uniform(rng, 0, 5) / len;
  }
  return rays;
}

constexpr int kRandomRays = 100000;
// At most 0.01% of random rays may disagree: those that graze an edge or a silhouette, or
// meet two surfaces at the same t to within rounding, where either answer is right.
constexpr int kMaxDisagreements = kRandomRays / 10000;
constexpr float kRelativeT = 1e-5f;
// The rays start anywhere in [-12, 12]^3: the magnitude of every coordinate involved.
constexpr float kSceneMagnitude = 12 * 1.7320508f;

// Whether t of two hits agrees to kRelativeT relative to the larger of t and the scene's size
// in units of the ray parameter. The rounding error of t is absolute, a few ulps of the
// coordinates over |d| (more at grazing angles), so for hits near the ray's origin a bound
// relative to t alone counts rounding: measured against double precision, both backends are
// within 4e-7 world units of the exact t at such hits, naive and Embree alike.
bool same_t(float t, float t_reference, float direction_length) {
  const float scale = std::max(std::fabs(t_reference), kSceneMagnitude / direction_length);
  return std::fabs(t - t_reference) <= kRelativeT * scale;
}

TEST(NaiveIntersector, agrees_with_embree_on_the_closest_hit_of_random_rays) {
  enable_flush_denormals_on_this_thread();
  const Scene scene = random_scene(7);
  const std::vector<Ray> rays = random_rays(11, kRandomRays);
  const auto embree = make_embree_intersector(scene);
  std::vector<Hit> reference(rays.size());
  std::vector<char> reference_hit(rays.size());
  int hits = 0;
  for (size_t i = 0; i < rays.size(); ++i) hits += reference_hit[i] = embree->intersect(rays[i], reference[i]);
  EXPECT_GT(hits, kRandomRays / 4);  // the scene is dense enough for the test to mean something
  for (SphereMethod method : kSphereMethods) {
    const auto naive = make_naive_intersector(scene, {method});
    EXPECT_EQ(naive->name(), "naive");
    int hit_miss = 0, other_primitive = 0, other_t = 0;
    int beyond_relative_t[3] = {0, 0, 0};  // by GeometryKind
    for (size_t i = 0; i < rays.size(); ++i) {
      Hit hit;
      const bool found = naive->intersect(rays[i], hit);
      const Hit& ref = reference[i];
      bool disagree = true;
      if (found != bool(reference_hit[i])) {
        ++hit_miss;
      } else if (found && !(hit.primitive == ref.primitive)) {
        ++other_primitive;
      } else if (found && !same_t(hit.t, ref.t, length(rays[i].direction))) {
        ++other_t;
      } else {
        disagree = false;
        if (found && std::fabs(hit.t - ref.t) > kRelativeT * std::fabs(ref.t))
          ++beyond_relative_t[int(scene.geometry_table()[hit.primitive.geometry].kind)];
      }
      if (disagree && hit_miss + other_primitive + other_t <= 3)
        std::printf("  ray %zu: naive %s (%u,%u) t=%.9g, embree %s (%u,%u) t=%.9g\n", i, found ? "hit" : "miss",
                    hit.primitive.geometry, hit.primitive.primitive, hit.t, reference_hit[i] ? "hit" : "miss",
                    ref.primitive.geometry, ref.primitive.primitive, ref.t);
    }
    const int total = hit_miss + other_primitive + other_t;
    std::printf("intersect, %s spheres: %d of %d rays disagree (%d hit/miss, %d other primitive, %d t) among %d "
                "embree hits; agreeing to %g of the scene's size but not of t: %d on triangles, %d on spheres, %d "
                "on cones\n",
                method_name(method), total, kRandomRays, hit_miss, other_primitive, other_t, hits, double(kRelativeT),
                beyond_relative_t[0], beyond_relative_t[1], beyond_relative_t[2]);
    EXPECT_LE(total, kMaxDisagreements) << method_name(method);
  }
}

TEST(NaiveIntersector, agrees_with_embree_on_occlusion_of_random_rays) {
  enable_flush_denormals_on_this_thread();
  const Scene scene = random_scene(8);
  const std::vector<Ray> rays = random_rays(12, kRandomRays);
  const auto embree = make_embree_intersector(scene);
  std::vector<char> reference(rays.size());
  int blocked = 0;
  for (size_t i = 0; i < rays.size(); ++i) blocked += reference[i] = embree->occluded(rays[i]);
  EXPECT_GT(blocked, kRandomRays / 4);
  for (SphereMethod method : kSphereMethods) {
    const auto naive = make_naive_intersector(scene, {method});
    int disagree = 0;
    for (size_t i = 0; i < rays.size(); ++i) disagree += naive->occluded(rays[i]) != bool(reference[i]);
    std::printf("occluded, %s spheres: %d of %d rays disagree (%d blocked for embree)\n", method_name(method),
                disagree, kRandomRays, blocked);
    EXPECT_LE(disagree, kMaxDisagreements) << method_name(method);
  }
}

// Shadow rays in packets (rtcOccluded16) find what they find one by one, with durer's
// watertight triangles and with Embree's own; the default (naive) loops.
TEST(EmbreeIntersector, occluded_packet_agrees_with_occluded_ray_by_ray) {
  enable_flush_denormals_on_this_thread();
  const Scene scene = random_scene(10);
  const std::vector<Ray> rays = random_rays(14, 16000);
  for (const bool watertight : {true, false}) {
    EmbreeOptions options;
    options.triangles = watertight ? EmbreeOptions::Triangles::Watertight : EmbreeOptions::Triangles::Embree;
    const auto embree = make_embree_intersector(scene, options);
    int blocked = 0, disagree = 0;
    for (size_t start = 0; start < rays.size(); start += 13) {  // packets of 13, and a short last one
      const int count = int(std::min<size_t>(13, rays.size() - start));
      bool packet[Intersector::kPacketSize];
      embree->occluded_packet(&rays[start], count, packet);
      for (int i = 0; i < count; ++i) {
        blocked += packet[i];
        disagree += packet[i] != embree->occluded(rays[start + size_t(i)]);
      }
    }
    EXPECT_EQ(disagree, 0) << (watertight ? "watertight" : "native") << " triangles";
    EXPECT_GT(blocked, 16000 / 4);
    // Shadow-ray packets: 4 x 4 points around the foot of a light, all aimed at it, so the
    // packet's directions span all four octants below it. (With Embree's coherent flag,
    // rtcOccluded16 never returned on some shadow packets; these did not show it, but
    // GltfReader.TwoNodesSharingOneMeshBecomeTwoInstancesAndBothRender hung, and is the test
    // that would.)
    int packets = 0;
    for (float lx = -2.0f; lx <= 2.0f; lx += 0.5f)
      for (float ly = -2.0f; ly <= 2.0f; ly += 0.5f) {
        const Vec3 light(lx, ly, 3.0f);
        Ray shadow[Intersector::kPacketSize];
        for (int i = 0; i < 16; ++i) {
          shadow[i].origin = {lx + 0.01f * float(i % 4 - 2), ly + 0.01f * float(i / 4 - 2), -3.0f};
          shadow[i].direction = light - shadow[i].origin;
          shadow[i].t_max = 0.999f;
        }
        bool packet[Intersector::kPacketSize];
        embree->occluded_packet(shadow, 16, packet);
        for (int i = 0; i < 16; ++i) EXPECT_EQ(packet[i], embree->occluded(shadow[i]));
        ++packets;
      }
    EXPECT_EQ(packets, 81);
  }
}

TEST(NaiveIntersector, occluded_agrees_with_intersect_on_the_same_backend) {
  const Scene scene = random_scene(9);
  const std::vector<Ray> rays = random_rays(13, 20000);
  const auto naive = make_naive_intersector(scene);
  for (const Ray& r : rays) {
    Hit hit;
    ASSERT_EQ(naive->occluded(r), naive->intersect(r, hit));
  }
}

// --- Möller–Trumbore -------------------------------------------------------------------

const Vec3 kP0{0, 0, 0}, kP1{1, 0, 0}, kP2{0, 1, 0};

bool mt(const Vec3& o, const Vec3& d, float& t, float& u, float& v, float t_min = 0, float t_max = INFINITY) {
  return intersect_triangle_moller_trumbore(o, d, kP0, kP1, kP2, t_min, t_max, t, u, v);
}

TEST(MollerTrumbore, ray_through_the_inside_hits_with_embree_barycentrics) {
  float t, u, v;
  ASSERT_TRUE(mt({0.2f, 0.3f, 2}, {0, 0, -2}, t, u, v));
  EXPECT_FLOAT_EQ(t, 1);
  EXPECT_FLOAT_EQ(u, 0.2f);  // weight of p1
  EXPECT_FLOAT_EQ(v, 0.3f);  // weight of p2
}

TEST(MollerTrumbore, back_face_hits_too) {
  float t, u, v;
  ASSERT_TRUE(mt({0.2f, 0.3f, -1}, {0, 0, 1}, t, u, v));
  EXPECT_FLOAT_EQ(t, 1);
}

TEST(MollerTrumbore, ray_outside_each_edge_misses) {
  float t, u, v;
  EXPECT_FALSE(mt({0.5f, -0.01f, 1}, {0, 0, -1}, t, u, v));   // beyond edge p0 p1 (v < 0)
  EXPECT_FALSE(mt({-0.01f, 0.5f, 1}, {0, 0, -1}, t, u, v));   // beyond edge p0 p2 (u < 0)
  EXPECT_FALSE(mt({0.51f, 0.51f, 1}, {0, 0, -1}, t, u, v));   // beyond edge p1 p2 (u + v > 1)
  EXPECT_TRUE(mt({0.49f, 0.49f, 1}, {0, 0, -1}, t, u, v));    // just inside it
}

TEST(MollerTrumbore, parallel_ray_misses) {
  float t, u, v;
  EXPECT_FALSE(mt({0.2f, 0.2f, 1}, {1, 0, 0}, t, u, v));   // above the plane
  EXPECT_FALSE(mt({-1, 0.2f, 0}, {1, 0, 0}, t, u, v));     // in the plane itself
}

TEST(MollerTrumbore, triangle_behind_the_origin_or_beyond_t_max_misses) {
  float t, u, v;
  EXPECT_FALSE(mt({0.2f, 0.2f, 1}, {0, 0, 1}, t, u, v));
  EXPECT_FALSE(mt({0.2f, 0.2f, 1}, {0, 0, -1}, t, u, v, 0, 0.99f));
  EXPECT_FALSE(mt({0.2f, 0.2f, 1}, {0, 0, -1}, t, u, v, 1.01f, INFINITY));
}

TEST(MollerTrumbore, surface_point_matches_embree) {
  enable_flush_denormals_on_this_thread();
  Scene scene;
  scene.materials.push_back(Material{});
  TriangleMesh mesh;
  mesh.positions = {{1, 2, 3}, {4, 2.5f, 3.5f}, {1.5f, 5, 2}};
  mesh.indices = {0, 1, 2};
  scene.meshes.push_back(mesh);
  scene.finalize();
  const auto naive = make_naive_intersector(scene);
  const auto embree = make_embree_intersector(scene);
  // A point of barycentrics (0.5, 0.3, 0.2), approached from off the plane.
  const Vec3 target = mesh.positions[0] * 0.5f + mesh.positions[1] * 0.3f + mesh.positions[2] * 0.2f;
  Ray ray;
  ray.origin = {0, 0, 10};
  ray.direction = target - ray.origin;
  Hit a, b;
  ASSERT_TRUE(naive->intersect(ray, a));
  ASSERT_TRUE(embree->intersect(ray, b));
  EXPECT_NEAR(a.t, 1, 1e-6);
  EXPECT_NEAR(length(a.point - target), 0, 1e-5);
  EXPECT_NEAR(length(a.point - b.point), 0, 1e-5);
  EXPECT_EQ(a.primitive, b.primitive);
}

// --- Ray/sphere ------------------------------------------------------------------------

class SphereMethodTest : public ::testing::TestWithParam<SphereMethod> {
 protected:
  bool hit(const Vec3& o, const Vec3& d, const Sphere& s, float& t, float t_min = 0, float t_max = INFINITY) {
    return intersect_sphere_by(GetParam(), o, d, s, t_min, t_max, t);
  }
  static Sphere sphere(Vec3 c, float r, bool inside_only = false) {
    Sphere s;
    s.center = c;
    s.radius = r;
    s.inside_only = inside_only;
    return s;
  }
};

TEST_P(SphereMethodTest, ray_from_outside_hits_the_near_side) {
  float t;
  ASSERT_TRUE(hit({0, 0, 0}, {0, 0, 1}, sphere({0, 0, 5}, 1), t));
  EXPECT_FLOAT_EQ(t, 4);
  ASSERT_TRUE(hit({0, 0, 0}, {0, 0, 2}, sphere({0, 0, 5}, 1), t));  // t in units of |d|
  EXPECT_FLOAT_EQ(t, 2);
  ASSERT_TRUE(hit({0.6f, 0, 0}, {0, 0, 1}, sphere({0, 0, 5}, 1), t));
  EXPECT_NEAR(t, 4.2f, 1e-6);  // 5 - sqrt(1 - 0.36)
}

TEST_P(SphereMethodTest, ray_from_inside_hits_the_far_side) {
  float t;
  ASSERT_TRUE(hit({0, 0, 5}, {0, 0, 1}, sphere({0, 0, 5}, 1), t));
  EXPECT_FLOAT_EQ(t, 1);
  ASSERT_TRUE(hit({0, 0, 4.5f}, {0, 0, -1}, sphere({0, 0, 5}, 1), t));
  EXPECT_FLOAT_EQ(t, 0.5f);
  // The near root lies before t_min: the far one counts.
  ASSERT_TRUE(hit({0, 0, 0}, {0, 0, 1}, sphere({0, 0, 5}, 1), t, 4.5f));
  EXPECT_FLOAT_EQ(t, 6);
}

TEST_P(SphereMethodTest, tangent_ray_touches_and_a_ray_just_beside_misses) {
  float t;
  ASSERT_TRUE(hit({1, 0, 0}, {0, 0, 1}, sphere({0, 0, 5}, 1), t));
  EXPECT_FLOAT_EQ(t, 5);
  EXPECT_FALSE(hit({1.001f, 0, 0}, {0, 0, 1}, sphere({0, 0, 5}, 1), t));
}

TEST_P(SphereMethodTest, ray_past_the_sphere_misses) {
  float t;
  EXPECT_FALSE(hit({2, 0, 0}, {0, 0, 1}, sphere({0, 0, 5}, 1), t));
  EXPECT_FALSE(hit({0, 0, 0}, {0, 1, 0}, sphere({0, 0, 5}, 1), t));
}

TEST_P(SphereMethodTest, sphere_behind_the_origin_misses) {
  float t;
  EXPECT_FALSE(hit({0, 0, 0}, {0, 0, 1}, sphere({0, 0, -5}, 1), t));
  EXPECT_FALSE(hit({0, 0, 0}, {0, 0, 1}, sphere({0, 0, 5}, 1), t, 0, 3.9f));  // beyond t_max
}

TEST_P(SphereMethodTest, inside_only_sphere_shows_only_its_inner_wall) {
  float t;
  const Sphere s = sphere({0, 0, 5}, 1, true);
  ASSERT_TRUE(hit({0, 0, 0}, {0, 0, 1}, s, t));  // from outside: through the front, onto the back wall
  EXPECT_FLOAT_EQ(t, 6);
  ASSERT_TRUE(hit({0, 0, 5}, {0, 0, -1}, s, t));  // from inside
  EXPECT_FLOAT_EQ(t, 1);
  EXPECT_FALSE(hit({0, 0, 0}, {0, 0, 1}, s, t, 0, 5.5f));
  EXPECT_FALSE(hit({0, 0, 10}, {0, 0, 1}, s, t));  // behind
}

TEST_P(SphereMethodTest, agrees_with_the_stable_method_where_both_are_well_conditioned) {
  Pcg32 rng(3, 4);
  for (int i = 0; i < 10000; ++i) {
    const Sphere s = sphere(uniform_in_box(rng, -3, 3), uniform(rng, 0.5f, 2), i % 4 == 0);
    const Vec3 o = uniform_in_box(rng, -5, 5);
    // Aim at a point well inside the sphere's silhouette, so neither root is near-double.
    const Vec3 d = (s.center + uniform_direction(rng) * (0.5f * s.radius) - o) * uniform(rng, 0.5f, 2);
    float t_method, t_stable;
    const bool a = hit(o, d, s, t_method), b = intersect_sphere(o, d, s, 0, INFINITY, t_stable);
    ASSERT_EQ(a, b) << i;
    if (a) {
      ASSERT_NEAR(t_method, t_stable, 1e-5f * t_stable + 1e-6f) << i;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(AllMethods, SphereMethodTest, ::testing::ValuesIn(kSphereMethods),
                         [](const ::testing::TestParamInfo<SphereMethod>& info) {
                           return std::string(method_name(info.param));
                         });

TEST(SphereMethods, stable_method_keeps_precision_for_a_small_distant_sphere) {
  // A sphere of radius 0.01 at distance 1000, hit halfway between centre and silhouette:
  // b^2 - 4ac and |L|^2 - t_ca^2 both cancel (Ray Tracing Gems ch. 7); the stable form not.
  Sphere s;
  s.center = {0, 0, 1000};
  s.radius = 0.01f;
  const Vec3 o{0.005f, 0, 0}, d{0, 0, 1};
  const double exact = 1000.0 - std::sqrt(0.01 * 0.01 - double(0.005f) * double(0.005f));
  float error[3];
  for (SphereMethod m : kSphereMethods) {
    float t = 0;
    ASSERT_TRUE(intersect_sphere_by(m, o, d, s, 0, INFINITY, t)) << method_name(m);
    error[int(m)] = float(std::fabs(t - exact));
    std::printf("%s: t = %.9g, |error| = %.3g (exact %.9g)\n", method_name(m), t, error[int(m)], exact);
  }
  // 1000 itself carries 6e-5 of rounding; the stable form stays within an ulp of that, the
  // other two are off by several times the sphere's depth resolution.
  EXPECT_LE(error[int(SphereMethod::Stable)], 1.2e-4f);
  EXPECT_GT(error[int(SphereMethod::Geometric)], 10 * error[int(SphereMethod::Stable)]);
  EXPECT_GT(error[int(SphereMethod::Algebraic)], 10 * error[int(SphereMethod::Stable)]);
}

// --- Whole renders ---------------------------------------------------------------------

Film render_with_naive(const Scene& scene, const NaiveOptions& options) {
  TracingThreads tracing(0);
  const auto intersector = make_naive_intersector(scene, options);
  WhittedIntegrator integrator(scene, *intersector, WhittedOptions::from(scene.settings));
  RenderStats stats;
  return render_image(scene, *intersector, integrator, scene.settings, stats);
}

constexpr float kPixelTolerance = 1e-4f;

struct RenderComparison {
  int pixels_over = 0;  // pixels whose largest channel difference exceeds kPixelTolerance
  int allowed = 0;      // 0.1% of the pixels: those whose ray grazes an edge may go either way
  float max_difference = 0;
};

// Renders an SPD scene at 64x64 with Embree and with the naive backend, and prints how
// the two differ.
RenderComparison compare_with_embree(const std::string& file, const NaiveOptions& options) {
  const std::string path = testing::spd_scene(file);
  Scene scene = load_scene(path);
  scene.settings.width = scene.settings.height = 64;
  const Film embree = testing::render_with_embree(scene);
  const Film naive = render_with_naive(scene, options);
  RenderComparison result;
  size_t worst_at = 0;
  for (size_t i = 0; i < embree.pixels().size(); ++i) {
    const float diff = max_abs_component(embree.pixels()[i] - naive.pixels()[i]);
    if (diff > result.max_difference) result.max_difference = diff, worst_at = i;
    result.pixels_over += diff > kPixelTolerance;
  }
  result.allowed = int(embree.pixels().size() / 1000);
  std::printf("%s, naive with %s spheres vs embree, 64x64: %d pixels differ by more than %g (allowed %d), max "
              "|difference| %.3g at (%d, %d)\n",
              file.c_str(), method_name(options.sphere_method), result.pixels_over, double(kPixelTolerance),
              result.allowed, double(result.max_difference), int(worst_at % 64), int(worst_at / 64));
  return result;
}

void expect_render_matches_embree(const std::string& file, const NaiveOptions& options) {
  const RenderComparison result = compare_with_embree(file, options);
  EXPECT_LE(result.pixels_over, result.allowed) << file;
}

// With the stable ray/sphere test, the formulation Embree's sphere callback uses, any
// difference comes from the backend itself: its triangle test, closest-hit and any-hit logic.
TEST(NaiveRender, balls_matches_embree) { expect_render_matches_embree("balls.nff", {SphereMethod::Stable}); }
TEST(NaiveRender, mount_matches_embree) { expect_render_matches_embree("mount.nff", {SphereMethod::Stable}); }
TEST(NaiveRender, jacks_matches_embree) { expect_render_matches_embree("jacks.nff", {SphereMethod::Stable}); }
// Triangles only: the sphere method plays no part, so the default options.
TEST(NaiveRender, tetra_matches_embree) { expect_render_matches_embree("tetra.nff", {}); }

// The geometric and algebraic tests are not expected to reproduce Embree's image: both form
// d^2 = |L|^2 - t_ca^2 (or b^2 - 4ac) in float, which cancels for spheres small against their
// distance (Ray Tracing Gems ch. 7). Measured at balls' pixel (30, 30), a sphere of r = 0.0185
// at 2.35: t off by 5.4e-5 (geometric) against 2e-7 (stable) from a double-precision
// reference; the normal turns by 1.4e-3 and the mirror ray meets another sphere. This test
// prints the size of the effect and checks only that the scene without spheres is unaffected.
TEST(NaiveRender, textbook_sphere_methods_differ_from_embree_only_where_spheres_are_small_and_far) {
  for (SphereMethod method : {SphereMethod::Geometric, SphereMethod::Algebraic}) {
    for (const char* file : {"balls.nff", "mount.nff", "jacks.nff"}) compare_with_embree(file, {method});
    const RenderComparison triangles_only = compare_with_embree("tetra.nff", {method});
    EXPECT_EQ(triangles_only.pixels_over, 0);
  }
}

}  // namespace
}  // namespace durer
