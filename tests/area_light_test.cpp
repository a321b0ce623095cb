// Area lights against closed forms: on-axis irradiance under a disk, Lambert's polygon
// formula under a quad, a sphere light, and the penumbra behind a sphere occluder. Monte
// Carlo estimates are checked within 3 standard errors.
#include <gtest/gtest.h>

#include <cmath>

#include "renderer/embree/embree_intersector.h"
#include "renderer/intersector.h"
#include "renderer/camera.h"
#include "renderer/sample_loop.h"
#include "renderer/ray_offset.h"
#include "renderer/threading.h"
#include "shading/light_sampling.h"
#include "shading/whitted_integrator.h"
#include "tests/test_support.h"

namespace durer {
namespace {

// Irradiance at p (normal n) from the light, estimated with `count` samples of `pattern`.
double estimate_irradiance(const AreaLight& light, const Vec3& p, const Vec3& n, SamplePattern pattern, int count,
                           Pcg32& rng) {
  double sum = 0;
  for (int i = 0; i < count; ++i) {
    float u1, u2;
    pattern_sample(pattern, i, count, rng, u1, u2);
    LightSample s;
    if (!sample_area_light(light, p, u1, u2, s)) continue;
    const float cos_s = dot(s.direction, n);
    if (cos_s > 0) sum += double(s.weight.x) * cos_s;
  }
  return sum / count;
}

struct Estimate {
  double mean, standard_error;
};

// Mean and standard error of `trials` independent estimates.
Estimate repeated(const AreaLight& light, const Vec3& p, const Vec3& n, SamplePattern pattern, int count,
                  int trials) {
  Pcg32 rng(12345, 678);
  double sum = 0, sum2 = 0;
  for (int t = 0; t < trials; ++t) {
    const double e = estimate_irradiance(light, p, n, pattern, count, rng);
    sum += e;
    sum2 += e * e;
  }
  const double mean = sum / trials;
  const double var = std::max(0.0, sum2 / trials - mean * mean) * trials / (trials - 1);
  return {mean, std::sqrt(var / trials)};
}

AreaLight disk_light(float radius, float height, float radiance) {
  AreaLight l;
  l.shape = AreaLight::Shape::Disk;
  l.center = {0, 0, height};
  l.normal = {0, 0, -1};
  l.radius = radius;
  l.radiance = Rgb(radiance);
  return l;
}

TEST(AreaLight, disk_irradiance_on_axis_is_pi_l_r2_over_r2_plus_h2) {
  const float r = 0.5f, h = 2.0f, L = 3.0f;
  const double exact = M_PI * L * r * r / (r * r + h * h);
  for (SamplePattern pattern : {SamplePattern::Random, SamplePattern::Stratified}) {
    const Estimate e = repeated(disk_light(r, h, L), {0, 0, 0}, {0, 0, 1}, pattern, 16, 400);
    EXPECT_NEAR(e.mean, exact, 3 * e.standard_error) << sample_pattern_name(pattern);
    EXPECT_GT(e.standard_error, 0);
  }
  // A regular grid has no noise; with 32 x 32 cells it is within 0.5% of the closed form.
  Pcg32 rng;
  EXPECT_NEAR(estimate_irradiance(disk_light(r, h, L), {0, 0, 0}, {0, 0, 1}, SamplePattern::Regular, 1024, rng),
              exact, 0.005 * exact);
}

TEST(AreaLight, stratified_samples_have_less_variance_than_random_ones) {
  const AreaLight light = disk_light(1.0f, 1.0f, 1.0f);
  const Estimate random = repeated(light, {0.3f, 0, 0}, {0, 0, 1}, SamplePattern::Random, 16, 400);
  const Estimate stratified = repeated(light, {0.3f, 0, 0}, {0, 0, 1}, SamplePattern::Stratified, 16, 400);
  EXPECT_LT(stratified.standard_error, 0.5 * random.standard_error);
}

// Lambert's formula for a polygon of uniform radiance L: E = (L/2) sum_i Theta_i (n . Gamma_i),
// Theta_i the angle edge i subtends at p and Gamma_i the unit normal of the plane through p
// and that edge.
double lambert_polygon_irradiance(const std::vector<Vec3>& polygon, const Vec3& p, const Vec3& n, double L) {
  double sum = 0;
  for (size_t i = 0; i < polygon.size(); ++i) {
    const Vec3 a = normalize(polygon[i] - p), b = normalize(polygon[(i + 1) % polygon.size()] - p);
    const double theta = std::acos(std::clamp(double(dot(a, b)), -1.0, 1.0));
    sum += theta * dot(n, normalize(cross(a, b)));
  }
  return 0.5 * L * std::fabs(sum);
}

TEST(AreaLight, quad_irradiance_matches_lamberts_polygon_formula) {
  AreaLight quad;
  quad.shape = AreaLight::Shape::Quad;
  quad.center = {-0.3f, -0.5f, 1.5f};
  quad.edge_u = {0, 1.0f, 0};  // edge_u x edge_v points down, towards the receiver
  quad.edge_v = {0.8f, 0, 0};
  quad.radiance = Rgb(2.0f);
  const std::vector<Vec3> corners = {quad.center, quad.center + quad.edge_u, quad.center + quad.edge_u + quad.edge_v,
                                     quad.center + quad.edge_v};
  for (const Vec3& p : {Vec3(0, 0, 0), Vec3(1.2f, 0.4f, 0), Vec3(-0.8f, -1.0f, 0.2f)}) {
    const Vec3 n = normalize(Vec3(0.1f, -0.05f, 1.0f));
    const double exact = lambert_polygon_irradiance(corners, p, n, 2.0);
    const Estimate e = repeated(quad, p, n, SamplePattern::Stratified, 16, 400);
    EXPECT_NEAR(e.mean, exact, 3 * e.standard_error) << p.x << " " << p.y;
  }
}

// Emissive triangles (glTF emissive meshes): an L-shaped polygon cut into four triangles of
// different sizes, facing down, against Lambert's formula for the L; each triangle is chosen
// in proportion to its area, so the estimate is unbiased for the whole shape.
TEST(AreaLight, emissive_triangles_match_lamberts_formula_for_their_polygon) {
  const float z = 1.2f;
  const std::vector<Vec3> l_shape = {{-1, -1, z}, {-1, 1, z}, {0, 1, z}, {0, 0, z}, {1, 0, z}, {1, -1, z}};
  auto tris = std::make_shared<EmissiveTriangles>();
  // Wound so that cross(b - a, c - a) points down (-z), towards the receivers.
  tris->add(l_shape[0], l_shape[1], l_shape[2]);
  tris->add(l_shape[0], l_shape[2], l_shape[3]);
  tris->add(l_shape[0], l_shape[3], l_shape[5]);
  tris->add(l_shape[3], l_shape[4], l_shape[5]);
  tris->add(l_shape[3], l_shape[3], l_shape[4]);  // no area: skipped
  ASSERT_EQ(tris->size(), 4u);
  EXPECT_FLOAT_EQ(tris->total_area, 3.0f);
  AreaLight light;
  light.shape = AreaLight::Shape::Triangles;
  light.triangles = tris;
  light.radiance = Rgb(1.5f);
  EXPECT_FLOAT_EQ(light.area(), 3.0f);
  for (const Vec3& p : {Vec3(0, 0, 0), Vec3(0.6f, 0.6f, 0), Vec3(-1.5f, 0.3f, 0.1f)}) {
    const Vec3 n = normalize(Vec3(0.05f, 0.1f, 1.0f));
    const double exact = lambert_polygon_irradiance(l_shape, p, n, 1.5);
    for (SamplePattern pattern : {SamplePattern::Random, SamplePattern::Stratified}) {
      const Estimate e = repeated(light, p, n, pattern, 16, 400);
      EXPECT_NEAR(e.mean, exact, 3 * e.standard_error) << p.x << " " << p.y << " " << sample_pattern_name(pattern);
    }
  }
  // Seen from above, the one-sided triangles emit nothing.
  Pcg32 rng;
  EXPECT_EQ(estimate_irradiance(light, {0, 0, 3}, {0, 0, -1}, SamplePattern::Stratified, 16, rng), 0.0);
}

TEST(AreaLight, sphere_light_irradiance_is_pi_l_sin2_of_the_half_angle) {
  AreaLight sphere;
  sphere.shape = AreaLight::Shape::Sphere;
  sphere.center = {0, 0, 3};
  sphere.radius = 1;
  sphere.radiance = Rgb(1.5f);
  const double exact = M_PI * 1.5 * (1.0 / 9.0);  // sin^2 = (r/d)^2, on axis
  const Estimate e = repeated(sphere, {0, 0, 0}, {0, 0, 1}, SamplePattern::Stratified, 16, 400);
  EXPECT_NEAR(e.mean, exact, 3 * e.standard_error);
}

TEST(AreaLight, back_of_a_one_sided_light_emits_nothing) {
  const AreaLight light = disk_light(0.5f, 2.0f, 1.0f);
  Pcg32 rng;
  EXPECT_EQ(estimate_irradiance(light, {0, 0, 4}, {0, 0, -1}, SamplePattern::Stratified, 16, rng), 0.0);
}

// Penumbra behind a sphere: disk light of radius R at height H, opaque sphere of radius r
// centred on the axis at height h, floor at z = 0. In the plane through the axis, the
// umbra ends where the ray to the near rim of the light grazes the sphere, and the
// penumbra where the ray to the far rim does.
double grazing_floor_radius(double light_x, double H, double r, double h) {
  // Floor point P = (x, 0), light point L = (light_x, H), sphere centre C = (0, h): the
  // signed distance from C to the line PL is ((L - P) x (C - P)) / |L - P|. Find the x > 0
  // where it equals r, between the line through the centre and far out, by bisection.
  auto distance = [&](double x) {
    return ((light_x - x) * h + H * x) / std::sqrt((light_x - x) * (light_x - x) + H * H);
  };
  double lo = -light_x * h / (H - h), hi = 100;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    if (distance(mid) < r) lo = mid; else hi = mid;
  }
  return 0.5 * (lo + hi);
}

TEST(AreaLight, penumbra_behind_a_sphere_spans_the_width_the_geometry_predicts) {
  const double R = 0.5, H = 4.0, r = 0.5, h = 2.0;
  Scene scene;
  scene.materials.push_back(Material{});
  scene.spheres.push_back({{0, 0, float(h)}, float(r), 0, false});
  TriangleMesh floor;
  floor.positions = {{-20, -20, 0}, {20, -20, 0}, {20, 20, 0}, {-20, 20, 0}};
  floor.indices = {0, 1, 2, 0, 2, 3};
  scene.meshes.push_back(floor);
  scene.finalize();
  TracingThreads threads(1);
  const auto intersector = make_embree_intersector(scene);
  const AreaLight light = disk_light(float(R), float(H), 1.0f);

  // The umbra ends where the line to the near rim of the light (x = +R) grazes the sphere;
  // the penumbra ends where the line to the far rim (x = -R) does.
  const double inner = grazing_floor_radius(R, H, r, h);
  const double outer = grazing_floor_radius(-R, H, r, h);
  EXPECT_NEAR(outer - inner, 1.0, 0.2);  // similar triangles: about 2R h / (H - h)

  auto visible_fraction = [&](double x) {
    Hit hit;
    hit.point = {float(x), 0, 0};
    hit.geometric_normal = hit.shading_normal = {0, 0, 1};
    hit.offset_scale = kRelativeOffset * 20;
    Pcg32 rng(7, 11);
    int visible = 0, total = 0;
    const int n = 4096;
    for (int i = 0; i < n; ++i) {
      float u1, u2;
      pattern_sample(SamplePattern::Stratified, i, n, rng, u1, u2);
      LightSample s;
      if (!sample_area_light(light, hit.point, u1, u2, s)) continue;
      ++total;
      if (!intersector->occluded(spawn_ray_to(hit, s.point, 0))) ++visible;
    }
    return double(visible) / total;
  };
  const double margin = 0.02 * (outer - inner);
  EXPECT_EQ(visible_fraction(inner - margin), 0.0) << "umbra edge at " << inner;
  EXPECT_GT(visible_fraction(inner + margin), 0.0);
  EXPECT_LT(visible_fraction(outer - margin), 1.0);
  EXPECT_EQ(visible_fraction(outer + margin), 1.0) << "penumbra edge at " << outer;
}

// End to end: a white floor (kd = 1) lit only by a disk light reflects L_r = E, durer's
// diffuse convention (the NFF/POV-Ray one: kd C cos, no 1/pi).
TEST(AreaLight, rendered_floor_under_a_disk_light_shows_the_closed_form_irradiance) {
  const float r = 0.5f, h = 2.0f, L = 3.0f;
  Scene scene;
  Material white;
  white.kd = 1;
  scene.materials.push_back(white);
  TriangleMesh floor;
  floor.positions = {{-20, -20, 0}, {20, -20, 0}, {20, 20, 0}, {-20, 20, 0}};
  floor.indices = {0, 1, 2, 0, 2, 3};
  scene.meshes.push_back(floor);
  scene.area_lights.push_back(disk_light(r, h, L));
  scene.camera.from = {0, -1, 1};  // looks at the origin past the light
  scene.camera.at = {0, 0, 0};
  scene.camera.up = {0, 0, 1};
  scene.settings.width = scene.settings.height = 33;
  scene.finalize();
  TracingThreads threads(1);
  const auto intersector = make_embree_intersector(scene);
  const PinholeCamera camera(scene.camera, 33, 33);
  const double exact = M_PI * L * r * r / (r * r + h * h);
  for (SamplePattern pattern : {SamplePattern::Random, SamplePattern::Stratified}) {
    WhittedOptions options;
    options.light_pattern = pattern;
    WhittedIntegrator integrator(scene, *intersector, options);
    double sum = 0, sum2 = 0;
    const int trials = 400;
    for (int t = 0; t < trials; ++t) {
      SampleContext context;
      context.rng = Pcg32::for_sample(1, 0, uint64_t(t));
      const double v = integrator.radiance(camera.generate_ray(16.5f, 16.5f), context).x;
      sum += v;
      sum2 += v * v;
    }
    const double mean = sum / trials;
    const double se = std::sqrt(std::max(0.0, sum2 / trials - mean * mean) / (trials - 1));
    EXPECT_NEAR(mean, exact, 3 * se + 1e-6) << sample_pattern_name(pattern);
  }
}

// At a point in the middle of a penumbra the light's corner rays disagree; the hierarchy
// then traces the cells along the shadow's edge across the light, not all N, and the
// visibility it infers for the rest matches what tracing all N finds.
TEST(AreaLight, adaptive_penumbra_traces_fewer_than_n_rays_inside_a_penumbra) {
  const double R = 0.5, H = 4.0, r = 0.5, h = 2.0;
  Scene scene;
  Material white;
  white.kd = 1;
  scene.materials.push_back(white);
  scene.spheres.push_back({{0, 0, float(h)}, float(r), 0, false});
  AreaLight light = disk_light(float(R), float(H), 1.0f);
  light.samples = 289;  // 17 x 17, the grid of POV-Ray's finer settings
  scene.area_lights.push_back(light);
  scene.finalize();
  TracingThreads threads(1);
  const auto intersector = make_embree_intersector(scene);
  const double middle = 0.5 * (grazing_floor_radius(R, H, r, h) + grazing_floor_radius(-R, H, r, h));
  Hit hit;
  hit.point = {float(middle), 0, 0};
  hit.geometric_normal = hit.shading_normal = {0, 0, 1};
  hit.offset_scale = kRelativeOffset * 20;
  const Vec3 up(0, 0, 1);
  WhittedOptions options;
  options.light_pattern = SamplePattern::Regular;  // no jitter: both runs see the same cells
  const WhittedIntegrator all(scene, *intersector, options);
  options.adaptive_penumbra = true;
  const WhittedIntegrator adaptive(scene, *intersector, options);
  SampleContext full_context, adaptive_context;
  const Rgb full = all.surface_lighting(hit, white, up, up, 0, full_context);
  const Rgb fast = adaptive.surface_lighting(hit, white, up, up, 0, adaptive_context);
  EXPECT_EQ(full_context.counters.shadow, 289u);
  EXPECT_GT(full.x, 0.0f);
  const uint64_t traced = adaptive_context.counters.shadow, saved = adaptive_context.counters.shadow_saved;
  EXPECT_EQ(traced + saved, 289u);
  EXPECT_GT(traced, 4u) << "the corners disagree in a penumbra";
  EXPECT_LT(traced, 289u / 2) << "the rays follow the shadow's edge, not the whole grid";
  EXPECT_NEAR(fast.x, full.x, 0.02 * full.x) << traced << " rays traced";
  std::printf("penumbra point, 17x17 light: %llu of 289 shadow rays traced\n", (unsigned long long)traced);
}

// Adaptive penumbra sampling's failure case: a small occluder that hides the middle of the
// light but none of its corner strata. From the four corners alone the point looks wholly lit;
// POV-Ray's "adaptive 1" (a 3 x 3 grid of rays first) sees the occluder and finds its shadow.
TEST(AreaLight, adaptive_penumbra_level_finds_an_occluder_the_corners_miss) {
  Scene scene;
  Material white;
  white.kd = 1;
  scene.materials.push_back(white);
  scene.spheres.push_back({{0, 0, 2}, 0.15f, 0, false});  // hides the middle of the light
  AreaLight light;
  light.shape = AreaLight::Shape::Quad;
  light.center = {-0.5f, -0.5f, 4};  // the corner
  light.edge_u = {0, 1, 0};
  light.edge_v = {1, 0, 0};  // edge_u x edge_v points down, at the floor
  light.radiance = Rgb(1.0f);
  light.samples = 81;  // 9 x 9
  scene.area_lights.push_back(light);
  scene.finalize();
  TracingThreads threads(1);
  const auto intersector = make_embree_intersector(scene);
  Hit hit;
  hit.point = {0, 0, 0};
  hit.geometric_normal = hit.shading_normal = {0, 0, 1};
  hit.offset_scale = kRelativeOffset * 4;
  const Vec3 up(0, 0, 1);
  WhittedOptions options;
  options.light_pattern = SamplePattern::Regular;
  auto lighting = [&](bool adaptive, int level, SampleContext& context) {
    options.adaptive_penumbra = adaptive;
    options.adaptive_penumbra_level = level;
    const WhittedIntegrator integrator(scene, *intersector, options);
    return integrator.surface_lighting(hit, white, up, up, 0, context).x;
  };
  SampleContext full_context, corners_context, level1_context;
  const float full = lighting(false, 0, full_context);
  const float corners = lighting(true, 0, corners_context);
  const float level1 = lighting(true, 1, level1_context);
  // With the closed form for lit sub-grids the same rays find the same shadow.
  options.exact_lit_subgrids = true;
  SampleContext exact_context;
  const float exact = lighting(true, 1, exact_context);
  options.exact_lit_subgrids = false;
  EXPECT_EQ(exact_context.counters.shadow, level1_context.counters.shadow);
  EXPECT_NEAR(exact, full, 0.01f * full);
  SampleContext unoccluded_context;
  scene.spheres.clear();
  scene.finalize();
  const auto empty = make_embree_intersector(scene);
  const float open = WhittedIntegrator(scene, *empty, options).surface_lighting(hit, white, up, up, 0, unoccluded_context).x;
  EXPECT_LT(full, 0.9f * open) << "the occluder casts a shadow on the point";
  EXPECT_EQ(corners_context.counters.shadow, 4u) << "the four corners agree";
  EXPECT_FLOAT_EQ(corners, open) << "and the point is wrongly taken as wholly lit";
  EXPECT_FLOAT_EQ(level1, full) << "the 3 x 3 first rays see the occluder; the shadow is found exactly";
  EXPECT_LT(level1_context.counters.shadow, 81u);
  std::printf("occluded middle: full %.4f, corners only %.4f, level 1 %.4f (%llu of 81 rays)\n", full, corners, level1,
              (unsigned long long)level1_context.counters.shadow);
}

// polygon_irradiance (shading/area_light.cpp) against this file's acos form of Lambert's
// formula where nothing is clipped, and against a stratified estimate (3 standard errors)
// for a quad that the horizon cuts.
TEST(AreaLight, polygon_irradiance_matches_lamberts_formula_and_clips_at_the_horizon) {
  const Vec3 n = normalize(Vec3(0.1f, -0.05f, 1.0f));
  const Vec3 quad[4] = {{-0.3f, -0.5f, 1.5f}, {-0.3f, 0.5f, 1.5f}, {0.5f, 0.5f, 1.5f}, {0.5f, -0.5f, 1.5f}};
  for (const Vec3& p : {Vec3(0, 0, 0), Vec3(1.2f, 0.4f, 0), Vec3(-0.3f, -0.4f, 1.2f)}) {
    const double exact = lambert_polygon_irradiance({quad[0], quad[1], quad[2], quad[3]}, p, n, 1.0);
    EXPECT_NEAR(polygon_irradiance(quad, 4, p, n, n), exact, 2e-5 * exact) << p.x << " " << p.z;
  }
  // A vertical quad in front of a floor point: only its upper part is above the horizon.
  AreaLight wall;
  wall.shape = AreaLight::Shape::Quad;
  wall.center = {-1, 1, -1};
  wall.edge_u = {0, 0, 2};
  wall.edge_v = {2, 0, 0};  // edge_u x edge_v points at -y, towards the point
  wall.radiance = Rgb(1.0f);
  wall.two_sided = true;
  const Vec3 p(0, 0, 0), up(0, 0, 1);
  const Vec3 corners[4] = {wall.center, wall.center + wall.edge_u, wall.center + wall.edge_u + wall.edge_v,
                           wall.center + wall.edge_v};
  const double clipped = polygon_irradiance(corners, 4, p, up, up);
  const double upper_half = lambert_polygon_irradiance({{-1, 1, 0}, {-1, 1, 1}, {1, 1, 1}, {1, 1, 0}}, p, up, 1.0);
  EXPECT_NEAR(clipped, upper_half, 2e-5 * upper_half);
  const Estimate e = repeated(wall, p, up, SamplePattern::Stratified, 64, 400);
  EXPECT_NEAR(clipped, e.mean, 3 * e.standard_error);
  const Vec3 down(0, 0, -1);
  EXPECT_EQ(polygon_irradiance(quad, 4, Vec3(0, 0, 0), down, down), 0.0f) << "wholly below the horizon";
}

// Exact lit sub-grids: under an open quad light, the four corners agree and the whole light
// is added by Lambert's formula; in a penumbra the same shadow rays are traced as without
// the closed form, and the result is as near a 1,024-sample stratified estimate.
TEST(AreaLight, exact_lit_subgrids_give_lamberts_irradiance_and_keep_the_penumbras_rays) {
  Scene scene;
  Material white;
  white.kd = 0.8f;
  scene.materials.push_back(white);
  AreaLight quad;
  quad.shape = AreaLight::Shape::Quad;
  quad.center = {-0.5f, -0.4f, 3.0f};
  quad.edge_u = {0, 0.8f, 0};  // edge_u x edge_v points down
  quad.edge_v = {1.0f, 0, 0};
  quad.radiance = Rgb(2.0f);
  quad.samples = 289;  // 17 x 17
  scene.area_lights.push_back(quad);
  scene.spheres.push_back({{0.9f, 0, 1.5f}, 0.4f, 0, false});  // casts a penumbra near x = 1.3
  scene.finalize();
  TracingThreads threads(1);
  const auto intersector = make_embree_intersector(scene);
  const Vec3 up(0, 0, 1);
  WhittedOptions options;
  options.light_pattern = SamplePattern::Stratified;
  options.adaptive_penumbra = true;
  options.adaptive_penumbra_level = 1;
  const WhittedIntegrator sampled(scene, *intersector, options);
  options.exact_lit_subgrids = true;
  const WhittedIntegrator exact(scene, *intersector, options);
  options.adaptive_penumbra = options.exact_lit_subgrids = false;
  options.light_samples = 1024;
  const WhittedIntegrator reference(scene, *intersector, options);
  const std::vector<Vec3> corners = {quad.center, quad.center + quad.edge_u, quad.center + quad.edge_u + quad.edge_v,
                                     quad.center + quad.edge_v};
  for (const float x : {-0.6f, 1.3f}) {
    Hit hit;
    hit.point = {x, 0, 0};
    hit.geometric_normal = hit.shading_normal = up;
    hit.offset_scale = kRelativeOffset * 4;
    SampleContext a, b, c;
    const double with_samples = sampled.surface_lighting(hit, white, up, up, 0, a).x;
    const double closed_form = exact.surface_lighting(hit, white, up, up, 0, b).x;
    double truth = 0;
    const int trials = 16;
    for (int t = 0; t < trials; ++t) truth += reference.surface_lighting(hit, white, up, up, 0, c).x / trials;
    EXPECT_EQ(a.counters.shadow, b.counters.shadow) << "the same visibility decisions at x = " << x;
    EXPECT_EQ(b.counters.shadow + b.counters.shadow_saved, 289u);
    if (x < 0) {
      const double lambert = 0.8 * lambert_polygon_irradiance(corners, hit.point, up, 2.0);
      EXPECT_EQ(b.counters.shadow, 9u) << "open: the 3 x 3 first rays agree";
      EXPECT_NEAR(closed_form, lambert, 1e-4 * lambert) << "the whole light by Lambert's formula";
    } else {
      EXPECT_GT(b.counters.shadow, 9u) << "a penumbra: the corners disagree";
      EXPECT_GT(closed_form, 0.05 * truth);
      EXPECT_LT(std::fabs(closed_form - truth), std::max(0.01 * truth, std::fabs(with_samples - truth) + 1e-3 * truth));
    }
    std::printf("x = %.1f: %llu rays; samples %.5f, exact lit sub-grids %.5f, 16 x 1,024 stratified %.5f\n", x,
                (unsigned long long)b.counters.shadow, with_samples, closed_form, truth);
  }
}

TEST(AreaLight, adaptive_penumbra_sampling_saves_shadow_rays_outside_penumbrae_and_keeps_the_image) {
  Scene scene;
  scene.materials.push_back(Material{});
  scene.spheres.push_back({{0, 0, 1}, 0.5f, 0, false});
  TriangleMesh floor;
  floor.positions = {{-5, -5, 0}, {5, -5, 0}, {5, 5, 0}, {-5, 5, 0}};
  floor.indices = {0, 1, 2, 0, 2, 3};
  scene.meshes.push_back(floor);
  AreaLight light = disk_light(0.6f, 3.0f, 2.0f);
  light.samples = 64;
  scene.area_lights.push_back(light);
  scene.camera.from = {0, -4, 4};
  scene.camera.at = {0, 0, 0.5f};
  scene.camera.up = {0, 0, 1};
  scene.settings.width = scene.settings.height = 48;
  scene.finalize();
  TracingThreads threads(2);
  const auto intersector = make_embree_intersector(scene);
  RenderStats full_stats, adaptive_stats;
  scene.settings.light_pattern = SamplePattern::Stratified;
  WhittedIntegrator full(scene, *intersector, WhittedOptions::from(scene.settings));
  const Film a = render_image(scene, *intersector, full, scene.settings, full_stats);
  scene.settings.adaptive_penumbra = true;
  WhittedIntegrator adaptive(scene, *intersector, WhittedOptions::from(scene.settings));
  const Film b = render_image(scene, *intersector, adaptive, scene.settings, adaptive_stats);
  EXPECT_GT(adaptive_stats.rays.shadow_saved, full_stats.rays.shadow / 2) << "most of the floor is fully lit";
  EXPECT_EQ(adaptive_stats.rays.shadow + adaptive_stats.rays.shadow_saved, full_stats.rays.shadow);
  double worst = 0;
  for (size_t i = 0; i < a.pixels().size(); ++i)
    worst = std::max(worst, double(max_abs_component(a.pixels()[i] - b.pixels()[i])));
  EXPECT_LT(worst, 0.05) << "where the corners agree, the remaining samples agree too";
  std::printf("adaptive penumbra: %llu of %llu shadow rays saved (%.0f%%), worst pixel change %.4f\n",
              (unsigned long long)adaptive_stats.rays.shadow_saved, (unsigned long long)full_stats.rays.shadow,
              100.0 * double(adaptive_stats.rays.shadow_saved) / double(full_stats.rays.shadow), worst);
}

}  // namespace
}  // namespace durer
