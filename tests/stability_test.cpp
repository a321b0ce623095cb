// The facts of the stability study (durer-stability, apps/stability_*.h) in a fast form:
// where a classic method fails, and that durer's choice holds there.
#include <gtest/gtest.h>
#include <pthread.h>

#include <cmath>
#include <functional>
#include <sstream>
#include <string>

#include "apps/ray_tree_json.h"
#include "apps/stability_degenerate.h"
#include "apps/stability_optics.h"
#include "apps/stability_placement.h"
#include "apps/stability_recursion.h"
#include "apps/stability_scenes.h"
#include "apps/stability_self_intersection.h"
#include "apps/stability_sphere_precision.h"
#include "apps/stability_watertightness.h"
#include "renderer/embree/embree_intersector.h"
#include "renderer/naive/naive_intersector.h"
#include "renderer/threading.h"
#include "shading/path_integrator.h"

namespace durer::stability {
namespace {

RayOffsetPolicy fixed_epsilon(float epsilon) {
  RayOffsetPolicy p;
  p.kind = RayOffsetPolicy::Kind::FixedEpsilon;
  p.epsilon = epsilon;
  return p;
}

// ---------------------------------------------------------------- self-intersection

class SelfIntersectionAtScale : public ::testing::TestWithParam<int> {};

TEST_P(SelfIntersectionAtScale, error_bound_offset_has_no_acne_and_no_leaks_where_a_fixed_epsilon_fails) {
  TracingThreads threads(2);
  const Scene base = GetParam() == 0 ? sphereflake_scene(3, 96) : large_floor_scene(96);
  const Film reference = render_with_offset(base, RayOffsetPolicy{});
  PixelFaults worst_fixed;
  for (const Placement& p : placements(/*quick=*/true)) {
    const Scene moved = scaled_and_moved(base, p.scale, Vec3(p.offset, -p.offset, p.offset));
    RenderStats stats;
    const PixelFaults durer = count_pixel_faults(reference, render_with_offset(moved, RayOffsetPolicy{}, &stats));
    EXPECT_EQ(durer.total(), 0) << "scale " << p.scale << ", moved " << p.offset;
    EXPECT_EQ(stats.rays.nonfinite_samples, 0u);
    const PixelFaults fixed = count_pixel_faults(reference, render_with_offset(moved, fixed_epsilon(1e-4f)));
    worst_fixed.acne = std::max(worst_fixed.acne, fixed.acne);
    worst_fixed.leaks = std::max(worst_fixed.leaks, fixed.leaks);
  }
  // The failure the offset guards against: the lecture's epsilon of 1e-4 shows acne when the
  // scene is large, and in the sphereflake, whose spheres touch, leaks light through the
  // contacts when it is small.
  EXPECT_GT(worst_fixed.acne, 0);
  if (GetParam() == 0) {
    EXPECT_GT(worst_fixed.leaks, 0);
  }
}

INSTANTIATE_TEST_SUITE_P(SphereflakeAndLargeFloor, SelfIntersectionAtScale, ::testing::Values(0, 1),
                         [](const auto& info) { return info.param == 0 ? "sphereflake" : "large_floor"; });

// ---------------------------------------------------------------- ray/sphere precision

TEST(SpherePrecision, stable_formulation_stays_within_a_few_ulps_up_to_a_million_radii_away) {
  for (double ratio : {1e1, 1e2, 1e3, 1e4, 1e5, 1e6}) {
    const SpherePrecision p = measure_sphere_precision(NaiveOptions::SphereMethod::Stable, ratio, 5000);
    EXPECT_EQ(p.misses, 0u) << "ratio " << ratio;
    EXPECT_LE(p.max_ulps, 8.0) << "ratio " << ratio;
  }
}

TEST(SpherePrecision, textbook_quadratic_and_geometric_test_lose_t_and_then_the_sphere) {
  for (auto method : {NaiveOptions::SphereMethod::Algebraic, NaiveOptions::SphereMethod::Geometric}) {
    // A thousand radii away the error in t is hundreds of ulps; ten thousand away, rays
    // aimed well inside the silhouette miss.
    EXPECT_GT(measure_sphere_precision(method, 1e3, 5000).max_ulps, 500.0) << sphere_method_name(method);
    const SpherePrecision far = measure_sphere_precision(method, 1e4, 5000);
    EXPECT_GT(double(far.misses), 0.05 * double(far.rays)) << sphere_method_name(method);
  }
}

// ---------------------------------------------------------------- watertightness

struct ClosedMesh {
  TriangleMesh mesh = icosphere_mesh(4);
  MeshTopology topo = mesh_topology(mesh);
  Scene scene = mesh_scene(mesh);
};

uint64_t leaks(const ClosedMesh& m, WatertightMethod method, const Intersector* intersector, AimTarget target,
               uint64_t rays_per_side) {
  uint64_t total = 0;
  for (AimSide side : {AimSide::Outside, AimSide::Inside}) {
    const LeakCount c = count_leaks(m.mesh, m.topo, method, intersector, side, target, rays_per_side);
    EXPECT_EQ(c.rays, rays_per_side);
    total += c.leaks;
  }
  return total;
}

TEST(Watertightness, icosphere_is_closed_and_consistently_oriented) {
  const ClosedMesh m;
  EXPECT_EQ(m.mesh.triangle_count(), 20u * 256u);
  EXPECT_EQ(m.topo.skipped_edges, 0u);
  EXPECT_EQ(m.topo.edges.size(), 3u * m.mesh.triangle_count() / 2u);
  EXPECT_EQ(m.topo.vertices.size(), m.mesh.positions.size());
}

// Embree's own triangles with RTC_SCENE_FLAG_ROBUST (`--triangles embree`).
EmbreeOptions native_robust() {
  EmbreeOptions options;
  options.triangles = EmbreeOptions::Triangles::Embree;
  return options;
}

// durer's watertight test in Embree's traversal (`--triangles watertight`, and the default for
// meshes that bound a medium).
EmbreeOptions watertight_test() {
  EmbreeOptions options;
  options.triangles = EmbreeOptions::Triangles::Watertight;
  return options;
}

TEST(Watertightness, embree_robust_lets_no_ray_through_shared_edges) {
  TracingThreads threads(2);
  const ClosedMesh m;
  const auto robust = make_embree_intersector(m.scene, native_robust());
  EXPECT_EQ(leaks(m, WatertightMethod::EmbreeRobust, robust.get(), AimTarget::Edge, 50000), 0u);
}

// The watertight test (EmbreeOptions::Triangles::Watertight): Embree's traversal over durer's
// watertight test closes the cracks that Embree 3's robust triangles still have exactly at
// vertices (RenderKit/embree issues #174, #181, #188, #381; durer-stability measures about
// 1 in 3,000 vertex rays through), from outside and inside. Without the few-ulp padding of
// the user bounds, the traversal culled about 1 in 8 vertex rays: this fails then.
TEST(Watertightness, the_watertight_test_lets_no_ray_through_edges_or_vertices) {
  TracingThreads threads(2);
  const ClosedMesh m;
  const auto watertight = make_embree_intersector(m.scene, watertight_test());
  EXPECT_EQ(leaks(m, WatertightMethod::EmbreeWatertight, watertight.get(), AimTarget::Edge, 50000), 0u);
  EXPECT_EQ(leaks(m, WatertightMethod::EmbreeWatertight, watertight.get(), AimTarget::Vertex, 50000), 0u);
}

// --triangles auto, the default: the watertight test where a ray slipping through a mesh
// would carry the wrong medium (a closed dielectric), Embree's triangles elsewhere.
TEST(Watertightness, auto_gives_the_watertight_test_to_meshes_that_bound_a_medium_only) {
  using T = EmbreeOptions::Triangles;
  Material opaque, glass, thin_glass;
  glass.transmittance = thin_glass.transmittance = 1;
  thin_glass.thin_walled = true;
  const std::vector<Material> materials = {opaque, glass, thin_glass};
  TriangleMesh mesh = icosphere_mesh(1);
  for (uint32_t m : {0u, 2u}) {
    mesh.material = m;
    EXPECT_FALSE(uses_watertight_test(mesh, materials, T::Auto)) << m;
    EXPECT_TRUE(uses_watertight_test(mesh, materials, T::Watertight)) << m;
  }
  mesh.material = 1;
  EXPECT_TRUE(uses_watertight_test(mesh, materials, T::Auto));
  EXPECT_FALSE(uses_watertight_test(mesh, materials, T::Embree));
  // One glass triangle among opaque ones is enough.
  mesh.material = 0;
  mesh.triangle_materials.assign(mesh.triangle_count(), 0);
  mesh.triangle_materials[7] = 1;
  EXPECT_TRUE(uses_watertight_test(mesh, materials, T::Auto));
  // And a closed glass mesh under the default lets no ray through, even at vertices.
  TracingThreads threads(2);
  ClosedMesh m;
  m.scene.materials[0] = glass;
  m.scene.finalize();
  const auto by_default = make_embree_intersector(m.scene);
  EXPECT_EQ(leaks(m, WatertightMethod::EmbreeWatertight, by_default.get(), AimTarget::Vertex, 20000), 0u);
}

// The watertight mode finds the same hits as Embree's triangles away from edges: the same
// primitive, t and barycentrics on random rays through the icosphere.
TEST(Watertightness, watertight_triangles_agree_with_embree_triangles_on_ordinary_rays) {
  const ClosedMesh m;
  const auto watertight = make_embree_intersector(m.scene, watertight_test());
  const auto robust = make_embree_intersector(m.scene, native_robust());
  Pcg32 rng(5, 9);
  int compared = 0;
  for (int i = 0; i < 20000; ++i) {
    Ray ray;
    ray.origin = Vec3(rng.next_float() * 2.4f - 1.2f, rng.next_float() * 2.4f - 1.2f, 4);
    ray.direction = Vec3(rng.next_float() * 0.4f - 0.2f, rng.next_float() * 0.4f - 0.2f, -1);
    Hit a, b;
    const bool ha = robust->intersect(ray, a), hb = watertight->intersect(ray, b);
    ASSERT_EQ(ha, hb) << i;
    if (!ha) continue;
    ++compared;
    EXPECT_EQ(a.primitive, b.primitive) << i;
    EXPECT_NEAR(a.t, b.t, 1e-5f * a.t) << i;
    EXPECT_NEAR(a.point.x, b.point.x, 1e-5f) << i;
    EXPECT_NEAR(a.point.y, b.point.y, 1e-5f) << i;
  }
  EXPECT_GT(compared, 5000);
}

// The four-wide SSE test that durer's default runs (intersect_triangles_watertight4) gives
// the scalar test's answer bit for bit, lane by lane: on random triangles, on the vertex fans
// of the icosphere with rays aimed exactly at the vertices (edge functions within rounding of
// zero), on a fan whose edge functions are exactly zero (the double fallback), and with
// unused NaN lanes, which never hit.
TEST(Watertightness, four_wide_test_matches_the_scalar_test_bit_for_bit) {
  const ClosedMesh m;
  Pcg32 rng(11, 3);
  int hits = 0, aimed_hits = 0;
  for (int i = 0; i < 40000; ++i) {
    alignas(16) float vertex[3][3][4];
    Vec3 p[4][3];
    const bool aimed = i % 2 == 1;
    const uint32_t v = rng.next_u32() % uint32_t(m.topo.vertices.size());
    const uint32_t fan_start = m.topo.fan_offsets[v], fan_size = m.topo.fan_offsets[v + 1] - fan_start;
    for (int l = 0; l < 4; ++l)
      for (int c = 0; c < 3; ++c) {
        if (aimed) {
          const uint32_t tri = m.topo.fan[fan_start + uint32_t(l) % fan_size];
          p[l][c] = m.mesh.positions[m.mesh.indices[3 * size_t(tri) + size_t(c)]];
        } else {
          p[l][c] = Vec3(rng.next_float(), rng.next_float(), rng.next_float()) * 2.0f - Vec3(1.0f);
        }
        if (l == 3 && i % 3 == 0) p[l][c] = Vec3(NAN);  // an unused lane
        for (int axis = 0; axis < 3; ++axis) vertex[c][axis][l] = p[l][c][axis];
      }
    const Vec3 target = aimed ? m.mesh.positions[m.topo.vertices[v]] : Vec3(0.0f);
    const Vec3 origin = target + normalize(Vec3(rng.next_float() - 0.5f, rng.next_float() - 0.5f,
                                                rng.next_float() - 0.5f)) * (0.5f + 3.0f * rng.next_float());
    const Vec3 direction = aimed ? normalize(target - origin)
                                 : normalize(Vec3(rng.next_float() - 0.5f, rng.next_float() - 0.5f,
                                                  rng.next_float() - 0.5f) - origin * 0.3f);
    const RayShear shear = ray_shear(direction);
    // The scalar test, triangle by triangle, closest first.
    int best = -1;
    float t_best = INFINITY, u_best = 0, v_best = 0;
    for (int l = 0; l < 4; ++l) {
      float t, u, w;
      if (intersect_triangle_watertight(origin, shear, p[l][0], p[l][1], p[l][2], 0.0f, t_best, t, u, w))
        best = l, t_best = t, u_best = u, v_best = w;
    }
    float t = -1, u = -1, w = -1;
    const int lane = intersect_triangles_watertight4(origin, shear, vertex, 0.0f, INFINITY, t, u, w);
    ASSERT_EQ(lane, best) << i;
    if (i % 3 == 0) {
      EXPECT_NE(lane, 3) << i;
    }
    if (lane < 0) continue;
    ++hits;
    aimed_hits += aimed;
    EXPECT_EQ(t, t_best) << i;
    EXPECT_EQ(u, u_best) << i;
    EXPECT_EQ(w, v_best) << i;
  }
  EXPECT_GT(hits, 15000);
  EXPECT_GT(aimed_hits, 12000);

  // Four triangles around the origin in z = 0 and rays straight down through their shared
  // vertex and along their shared edges: the projected vertices are exact, edge functions
  // are exactly zero, and both tests must take the double fallback to the same answer.
  alignas(16) float fan[3][3][4];
  const Vec3 corners[4] = {{1, 0, 0}, {0, 1, 0}, {-1, 0, 0}, {0, -1, 0}};
  for (int l = 0; l < 4; ++l) {
    const Vec3 tri[3] = {Vec3(0.0f), corners[l], corners[(l + 1) % 4]};
    for (int c = 0; c < 3; ++c)
      for (int axis = 0; axis < 3; ++axis) fan[c][axis][l] = tri[c][axis];
  }
  for (const Vec3 at : {Vec3(0, 0, 0), Vec3(0.5f, 0, 0), Vec3(0, -0.25f, 0), Vec3(0.25f, 0.25f, 0)}) {
    const Vec3 origin = at + Vec3(0, 0, 3);
    const RayShear shear = ray_shear(Vec3(0, 0, -1));
    int best = -1;
    float t_best = INFINITY;
    for (int l = 0; l < 4; ++l) {
      const Vec3 tri[3] = {Vec3(0.0f), corners[l], corners[(l + 1) % 4]};
      float t, u, w;
      if (intersect_triangle_watertight(origin, shear, tri[0], tri[1], tri[2], 0.0f, t_best, t, u, w))
        best = l, t_best = t;
    }
    float t, u, w;
    EXPECT_GE(best, 0) << at.x << " " << at.y;
    EXPECT_EQ(intersect_triangles_watertight4(origin, shear, fan, 0.0f, INFINITY, t, u, w), best);
    EXPECT_EQ(t, t_best);
  }
}

TEST(Watertightness, watertight_test_lets_no_ray_through_edges_or_vertices) {
  TracingThreads threads(2);
  const ClosedMesh m;
  EXPECT_EQ(leaks(m, WatertightMethod::Watertight, nullptr, AimTarget::Edge, 25000), 0u);
  EXPECT_EQ(leaks(m, WatertightMethod::Watertight, nullptr, AimTarget::Vertex, 25000), 0u);
}

TEST(Watertightness, moller_trumbore_and_embree_default_let_rays_through_edges_and_vertices) {
  TracingThreads threads(2);
  const ClosedMesh m;
  EmbreeOptions fast = native_robust();
  fast.robust = false;
  const auto embree_default = make_embree_intersector(m.scene, fast);
  EXPECT_GT(leaks(m, WatertightMethod::MollerTrumbore, nullptr, AimTarget::Edge, 25000), 0u);
  EXPECT_GT(leaks(m, WatertightMethod::MollerTrumbore, nullptr, AimTarget::Vertex, 25000), 0u);
  EXPECT_GT(leaks(m, WatertightMethod::EmbreeDefault, embree_default.get(), AimTarget::Edge, 25000), 0u);
}

// ---------------------------------------------------------------- grazing and critical angles

TEST(GrazingAndCriticalAngles, reflectance_and_transmittance_are_finite_and_add_up_to_one) {
  for (const InterfaceCase& c : interface_cases()) {
    const InterfaceResult r = check_interface(c);
    EXPECT_TRUE(r.finite) << c.name;
    EXPECT_LT(r.energy_error, 1e-6) << c.name;
  }
  const InterfaceSweep sweep = sweep_interface(20000);
  EXPECT_EQ(sweep.nonfinite, 0u);
  EXPECT_LT(sweep.max_energy_error, 1e-6);
}

TEST(GrazingAndCriticalAngles, past_the_critical_angle_all_light_is_reflected) {
  const float cos_c = std::sqrt(1.0f - 1.0f / (1.5f * 1.5f));
  const InterfaceResult beyond = check_interface({"", std::nextafter(cos_c, 0.0f), 1.5f, 1.0f});
  EXPECT_FALSE(beyond.refracted);
  EXPECT_EQ(beyond.reflectance, 1.0f);
}

TEST(GrazingAndCriticalAngles, glass_rays_at_grazing_and_critical_incidence_have_finite_radiance) {
  TracingThreads threads(1);
  const GlassRays g = trace_glass_rays(500);
  EXPECT_GT(g.total_internal_reflections, 0u);
  EXPECT_EQ(g.nonfinite, 0u);
}

// ---------------------------------------------------------------- deep recursion

TEST(DeepRecursion, parallel_mirrors_of_ks_0_9_stop_at_the_contribution_threshold_not_at_depth_10000) {
  TracingThreads threads(2);
  const MirrorRun run = run_parallel_mirrors(0.9f, 10000, 8);
  // 0.9^n < 1e-3 from n = 66 on: the threshold ends every path after 65 reflections.
  EXPECT_EQ(run.mean_depth, 65.0);
  EXPECT_EQ(run.nonfinite, 0u);
  EXPECT_LT(run.seconds, 5.0);
}

// Every worker's own stack (TBB's default): the Whitted integrator walks the ray tree with a
// stack of its own, so depth takes no C++ stack.
TEST(DeepRecursion, parallel_mirrors_of_ks_1_reach_depth_10000_without_overflowing_a_stack) {
  TracingThreads threads(2);
  const MirrorRun run = run_parallel_mirrors(1.0f, 10000, 4);
  EXPECT_EQ(run.mean_depth, 10000.0);
  EXPECT_EQ(run.nonfinite, 0u);
}

// Runs `work` on a thread with 64 KB of stack for the work itself. glibc carves the static TLS
// of every loaded library out of a thread's stack and refuses (EINVAL) a stack smaller than
// it; that TLS depends on the machine (OpenBLAS, which libgdal can bring in through
// OpenImageIO, takes 60 KB), so the smallest stack this process accepts is found first and
// 64 KB added to it.
void run_on_a_64_kb_stack(const std::function<void()>& work) {
  const auto starts_with = [](size_t bytes) {
    pthread_attr_t probe;
    pthread_attr_init(&probe);
    pthread_t t;
    const bool ok = pthread_attr_setstacksize(&probe, bytes) == 0 &&
                    pthread_create(&t, &probe, [](void*) -> void* { return nullptr; }, nullptr) == 0;
    if (ok) pthread_join(t, nullptr);
    pthread_attr_destroy(&probe);
    return ok;
  };
  size_t least = 16 * 1024;
  while (!starts_with(least) && least < 16 * 1024 * 1024) least += 4 * 1024;
  ASSERT_TRUE(starts_with(least)) << "no thread starts with a stack of up to 16 MB";
  pthread_attr_t attr;
  pthread_attr_init(&attr);
  ASSERT_EQ(pthread_attr_setstacksize(&attr, least + 64 * 1024), 0);
  pthread_t thread;
  ASSERT_EQ(pthread_create(
                &thread, &attr,
                [](void* f) -> void* {
                  (*static_cast<const std::function<void()>*>(f))();
                  return nullptr;
                },
                const_cast<std::function<void()>*>(&work)),
            0);
  pthread_join(thread, nullptr);
  pthread_attr_destroy(&attr);
}

// The depth limit on a thread with 64 KB of stack, a tenth of what one bounce per frame pair
// of a recursive tracer takes at this depth: the integrator's walk and the ray tree (built,
// then freed) take no C++ stack in proportion to the depth.
TEST(DeepRecursion, a_path_at_the_depth_limit_needs_no_stack_in_proportion_to_its_depth) {
  constexpr int kDepth = 10000;
  const Scene scene = parallel_mirrors_scene(1.0f, kDepth, 1);
  const auto intersector = make_embree_intersector(scene);
  WhittedOptions options;
  options.max_depth = kDepth;
  options.min_contribution = 0;
  const WhittedIntegrator integrator(scene, *intersector, options);
  struct Outcome {
    uint64_t secondary = 0, secondary_in_tree = 0;
    int tree_height = 0;
    bool finite = false;
  } outcome;
  run_on_a_64_kb_stack([&] {
    Ray ray;
    ray.origin = {0, 0, 0};
    ray.direction = {1, 1e-4f, 1e-4f};
    SampleContext context;
    const Rgb value = integrator.radiance(ray, context);
    outcome.secondary = context.counters.secondary;
    outcome.finite = std::isfinite(value.x) && std::isfinite(value.y) && std::isfinite(value.z);
    SampleContext traced;
    RayTreeNode tree;
    integrator.radiance_with_tree(ray, traced, tree);
    outcome.secondary_in_tree = traced.counters.secondary;
    outcome.tree_height = tree.height();
  });
  EXPECT_EQ(outcome.secondary, uint64_t(kDepth));
  EXPECT_EQ(outcome.secondary_in_tree, uint64_t(kDepth));
  // The camera ray, 10,000 reflections, and the last hit's shadow ray.
  EXPECT_EQ(outcome.tree_height, kDepth + 2);
  EXPECT_TRUE(outcome.finite);
}

// The path integrator's path between two ideal mirrors (Ks = 1 and no highlight: a delta
// lobe, throughput 1 at every bounce), with Russian roulette put off past the depth limit, on
// the same 64 KB of stack: 10,000 reflections traced, recorded, written as JSON by
// write_ray_tree_json (the form `durer trace` prints a deep tree in) and freed.
TEST(DeepRecursion, a_recorded_path_tracer_path_at_the_depth_limit_needs_no_stack_in_proportion_to_its_depth) {
  constexpr int kDepth = 10000;
  Scene scene = parallel_mirrors_scene(1.0f, kDepth, 1);
  scene.materials[0].kd = 0;
  scene.materials[0].shininess = 0;
  scene.materials[0].specular_color = Rgb(1.0f);
  const auto intersector = make_embree_intersector(scene);
  PathOptions options = PathOptions::from(scene.settings);
  options.rr_depth = kDepth;
  const PathIntegrator integrator(scene, *intersector, options);
  struct Outcome {
    uint64_t secondary = 0;
    int tree_height = 0, reflections = 0;
    std::string end;
    size_t json_size = 0;
  } outcome;
  run_on_a_64_kb_stack([&] {
    Ray ray;
    ray.origin = {0, 0, 0};
    ray.direction = {1, 1e-4f, 1e-4f};
    SampleContext traced;
    RayTreeNode tree;
    integrator.radiance_with_tree(ray, traced, tree);
    outcome.secondary = traced.counters.secondary;
    outcome.tree_height = tree.height();
    std::ostringstream json;
    write_ray_tree_json(json, tree, scene);
    const std::string text = json.str();
    outcome.json_size = text.size();
    for (size_t at = text.find("\"reflection\""); at != std::string::npos; at = text.find("\"reflection\"", at + 1))
      ++outcome.reflections;
    const size_t end = text.rfind("\"terminated\":\"");
    if (end != std::string::npos) outcome.end = text.substr(end + 14, text.find('"', end + 14) - end - 14);
  });
  EXPECT_EQ(outcome.secondary, uint64_t(kDepth));
  // The camera ray and 10,000 reflections: a delta lobe takes no shadow rays.
  EXPECT_EQ(outcome.tree_height, kDepth + 1);
  EXPECT_EQ(outcome.reflections, kDepth);
  EXPECT_EQ(outcome.end, "max_depth");
  EXPECT_LT(outcome.json_size, size_t(2000) * kDepth);
}

// ---------------------------------------------------------------- placement

// The sphereflake moved 1e5 from the origin in its file: in the file's coordinates rounded to
// float, its small spheres snap to a grid of 0.0078 and most of the picture changes; read
// camera-relative, it is the picture at the origin.
TEST(Placement, a_scene_moved_1e5_away_renders_as_at_the_origin_when_read_camera_relative) {
  TracingThreads threads(2);
  constexpr int kSize = 64;
  const std::string nff = spd_nff("balls", 3);
  const std::string moved = moved_nff(nff, 1.0, 1e5);
  const int relative = pixels_differing(render_nff(nff, kSize, true), render_nff(moved, kSize, true));
  const int file = pixels_differing(render_nff(nff, kSize, false), render_nff(moved, kSize, false));
  EXPECT_EQ(relative, 0);
  EXPECT_GT(file, kSize * kSize / 2);
}

TEST(Placement, moved_nff_moves_positions_and_scales_lengths_only) {
  const std::string text =
      "v\nfrom 1 2 3\nat 0 0 0\nup 0 0 1\nangle 45\nhither 0.5\nresolution 4 4\nl 1 1 1 0.5 0.5 0.5\n"
      "s 1 0 0 0.25\npp 3\n0 0 0 0 0 1\n1 0 0 0 0 1\n0 1 0 0 0 1\n";
  std::istringstream in(moved_nff(text, 2.0, 10.0));
  const Scene scene = read_nff(in, "moved", nullptr, false);
  EXPECT_EQ(scene.camera.from, Vec3(12, -6, 16));
  EXPECT_EQ(scene.camera.hither, 1.0f);
  EXPECT_EQ(scene.spheres[0].center, Vec3(12, -10, 10));
  EXPECT_EQ(scene.spheres[0].radius, 0.5f);
  EXPECT_EQ(scene.point_lights[0].position, Vec3(12, -8, 12));
  EXPECT_EQ(scene.meshes[0].positions[1], Vec3(12, -10, 10));
  EXPECT_EQ(scene.meshes[0].normals[1], Vec3(0, 0, 1));
}

// ---------------------------------------------------------------- degenerate input

class DegenerateInput : public ::testing::TestWithParam<DegenerateCase> {};

TEST_P(DegenerateInput, is_skipped_or_rejected_and_never_renders_a_non_finite_sample) {
  TracingThreads threads(1);
  const DegenerateCase& c = GetParam();
  const DegenerateOutcome o = run_degenerate_case(c);
  EXPECT_EQ(verdict_name(o.verdict), std::string(verdict_name(c.expected))) << o.message;
  EXPECT_EQ(o.nonfinite_samples, 0u);
  EXPECT_EQ(o.nonfinite_pixels, 0u);
}

INSTANTIATE_TEST_SUITE_P(EveryCase, DegenerateInput, ::testing::ValuesIn(degenerate_cases()),
                         [](const ::testing::TestParamInfo<DegenerateCase>& info) {
                           std::string name;
                           for (char ch : info.param.name)
                             name += std::isalnum(static_cast<unsigned char>(ch)) ? ch : '_';
                           return std::to_string(info.index) + "_" + name;
                         });

}  // namespace
}  // namespace durer::stability
