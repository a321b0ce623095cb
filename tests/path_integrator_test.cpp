// The path integrator against closed forms of the rendering equation: furnaces (an enclosure
// of uniform emission E and albedo rho has radiance E / (1 − rho) everywhere inside), a
// convex object in a uniform environment, and direct light from a quad by Lambert's formula.
// Each Monte Carlo estimate is checked within 4 of its own standard errors (a false failure
// about once in 16,000 runs per check; the seeds are fixed, so a run is repeatable).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "renderer/camera.h"
#include "renderer/dispersion.h"
#include "renderer/embree/embree_intersector.h"
#include "renderer/sampling.h"
#include "renderer/threading.h"
#include "shading/light_sampling.h"
#include "shading/path_integrator.h"
#include "shading/whitted_integrator.h"

namespace durer {
namespace {

Material lambert(const Rgb& albedo, const Rgb& emission = Rgb(0.0f)) {
  Material m;
  m.model = MaterialModel::Phong;  // physical units: Kd C / pi
  m.color = albedo;
  m.kd = 1.0f;
  m.emission = emission;
  m.two_sided_emission = true;
  return m;
}

// A UV sphere of triangles (outward winding).
TriangleMesh triangle_sphere(const Vec3& centre, float radius, int rings, int segments, uint32_t material) {
  TriangleMesh mesh;
  for (int i = 0; i <= rings; ++i) {
    const float theta = kPi * float(i) / float(rings);
    for (int j = 0; j < segments; ++j) {
      const float phi = 2.0f * kPi * float(j) / float(segments);
      mesh.positions.push_back(centre + Vec3(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi),
                                             std::cos(theta)) * radius);
    }
  }
  for (int i = 0; i < rings; ++i)
    for (int j = 0; j < segments; ++j) {
      const uint32_t a = uint32_t(i * segments + j), b = uint32_t(i * segments + (j + 1) % segments);
      const uint32_t c = a + uint32_t(segments), d = b + uint32_t(segments);
      if (i > 0) mesh.indices.insert(mesh.indices.end(), {a, c, b});
      if (i + 1 < rings) mesh.indices.insert(mesh.indices.end(), {b, c, d});
    }
  mesh.material = material;
  return mesh;
}

struct Estimate {
  Rgb mean;
  Rgb standard_error;
};

// The mean radiance of `samples` paths along `ray`, each with its own random stream.
Estimate estimate(const Integrator& integrator, const Ray& ray, int samples) {
  Rgb sum(0.0f), sum2(0.0f);
  for (int i = 0; i < samples; ++i) {
    SampleContext context;
    context.rng = Pcg32(0x5eed, uint64_t(i));
    const Rgb L = integrator.radiance(ray, context);
    sum += L;
    sum2 += L * L;
  }
  const float n = float(samples);
  Estimate e;
  e.mean = sum / n;
  for (int c = 0; c < 3; ++c)
    e.standard_error[c] = std::sqrt(std::max(0.0f, sum2[c] / n - e.mean[c] * e.mean[c]) / (n - 1));
  return e;
}

void expect_within_errors(const Estimate& e, const Rgb& expected, float max_relative_error) {
  for (int c = 0; c < 3; ++c) {
    EXPECT_NEAR(e.mean[c], expected[c], 4.0f * e.standard_error[c] + 1e-6f) << "channel " << c;
    // The estimate is precise enough for the check to mean something.
    EXPECT_LT(e.standard_error[c], max_relative_error * expected[c]) << "channel " << c;
  }
}

Ray ray_from(const Vec3& origin, const Vec3& direction) {
  Ray r;
  r.origin = origin;
  r.direction = normalize(direction);
  return r;
}

PathOptions deep_paths() {
  PathOptions o;
  o.max_depth = 200;
  return o;
}

TEST(PathIntegrator, inside_an_emissive_diffuse_sphere_radiance_is_emission_over_one_minus_albedo) {
  // Sphere geometry is not a light: every bounce is BSDF-sampled, and each vertex adds E.
  Scene scene;
  scene.materials.push_back(lambert(Rgb(0.5f, 0.25f, 0.75f), Rgb(1.0f)));
  scene.spheres.push_back({{0, 0, 0}, 1.0f, 0, false});
  scene.finalize();
  TracingThreads threads(1);
  const auto intersector = make_embree_intersector(scene);
  const PathIntegrator path(scene, *intersector, deep_paths());
  const Estimate e = estimate(path, ray_from({0.1f, 0.2f, 0}, {0.3f, -1, 0.2f}), 20000);
  expect_within_errors(e, Rgb(1.0f / 0.5f, 1.0f / 0.75f, 1.0f / 0.25f), 0.02f);
}

TEST(PathIntegrator, emissive_triangle_enclosure_weighs_light_and_bsdf_samples_without_bias) {
  // The same furnace made of emissive triangles: now a light, reached both by next-event
  // estimation and by BSDF-sampled rays, and MIS must count it exactly once.
  Scene scene;
  scene.materials.push_back(lambert(Rgb(0.6f), Rgb(0.5f, 1.0f, 2.0f)));
  scene.meshes.push_back(triangle_sphere({0, 0, 0}, 1.0f, 12, 24, 0));
  scene.finalize();
  ASSERT_EQ(scene.area_lights.size(), 1u);
  TracingThreads threads(1);
  const auto intersector = make_embree_intersector(scene);
  const PathIntegrator path(scene, *intersector, deep_paths());
  const Estimate e = estimate(path, ray_from({0.2f, 0, 0.1f}, {0.3f, 1, -0.2f}), 20000);
  expect_within_errors(e, Rgb(0.5f, 1.0f, 2.0f) / 0.4f, 0.02f);
}

TEST(PathIntegrator, convex_diffuse_object_in_a_uniform_environment_returns_albedo_times_it) {
  // Every direction above a convex surface sees the background: L = rho L_b exactly.
  Scene scene;
  scene.materials.push_back(lambert(Rgb(0.8f, 0.5f, 0.2f)));
  scene.spheres.push_back({{0, 0, 0}, 1.0f, 0, false});
  scene.background = Rgb(2.0f);
  scene.finalize();
  TracingThreads threads(1);
  const auto intersector = make_embree_intersector(scene);
  const PathIntegrator path(scene, *intersector, deep_paths());
  const Estimate e = estimate(path, ray_from({0.3f, 0.2f, 5}, {0, 0, -1}), 20000);
  expect_within_errors(e, Rgb(1.6f, 1.0f, 0.4f), 0.02f);
}

struct QuadLightScene {
  Scene scene;
  Vec3 floor_point{0.3f, -0.2f, 0};
};

QuadLightScene floor_under_quad_light(float radiance) {
  QuadLightScene q;
  Scene& s = q.scene;
  s.materials.push_back(lambert(Rgb(0.7f, 0.5f, 0.3f)));
  TriangleMesh floor;
  floor.positions = {{-5, -5, 0}, {5, -5, 0}, {5, 5, 0}, {-5, 5, 0}};
  floor.indices = {0, 1, 2, 0, 2, 3};
  floor.material = 0;
  s.meshes.push_back(floor);
  AreaLight light;
  light.shape = AreaLight::Shape::Quad;
  light.center = {-0.25f, -0.2f, 1.0f};
  light.edge_u = {0.5f, 0, 0};
  light.edge_v = {0, -0.4f, 0};  // cross(u, v) points down, at the floor
  light.normal = normalize(cross(light.edge_u, light.edge_v));
  light.radiance = Rgb(radiance);
  light.samples = 1;
  s.area_lights.push_back(light);
  s.finalize();
  return q;
}

Rgb quad_light_closed_form(const QuadLightScene& q) {
  const AreaLight& a = q.scene.area_lights[0];
  const Vec3 corners[4] = {a.center, a.center + a.edge_u, a.center + a.edge_u + a.edge_v, a.center + a.edge_v};
  const float E = polygon_irradiance(corners, 4, q.floor_point, {0, 0, 1}, {0, 0, 1});
  return q.scene.materials[0].color * (kInvPi * E) * a.radiance;
}

TEST(PathIntegrator, direct_light_from_a_quad_matches_lamberts_formula_and_whitted) {
  QuadLightScene q = floor_under_quad_light(15.0f);
  TracingThreads threads(1);
  const auto intersector = make_embree_intersector(q.scene);
  PathOptions direct;
  direct.max_depth = 1;
  const PathIntegrator path(q.scene, *intersector, direct);
  const Ray ray = ray_from(q.floor_point + Vec3(0.4f, 0.3f, 2.0f), -Vec3(0.4f, 0.3f, 2.0f));
  const Rgb expected = quad_light_closed_form(q);
  expect_within_errors(estimate(path, ray, 20000), expected, 0.01f);

  // Whitted's direct light of the same physical material is the same radiance.
  WhittedOptions w;
  w.max_depth = 0;
  w.light_samples = 64;
  const WhittedIntegrator whitted(q.scene, *intersector, w);
  expect_within_errors(estimate(whitted, ray, 2000), expected, 0.01f);
}

TEST(PathIntegrator, camera_rays_see_quad_lights_and_max_depth_zero_shows_only_emitters) {
  QuadLightScene q = floor_under_quad_light(15.0f);
  TracingThreads threads(1);
  const auto intersector = make_embree_intersector(q.scene);
  PathOptions emitters;
  emitters.max_depth = 0;
  const PathIntegrator path(q.scene, *intersector, emitters);
  // From below, looking up at the light's emitting face.
  SampleContext context;
  const Rgb seen = path.radiance(ray_from({0, -0.4f, 0.5f}, {0, 0, 1}), context);
  EXPECT_EQ(seen, Rgb(15.0f));
  // From above, its back: one-sided, black, and opaque.
  EXPECT_EQ(path.radiance(ray_from({0, -0.4f, 3}, {0, 0, -1}), context), Rgb(0.0f));
  // The floor, lit, is not an emitter.
  EXPECT_EQ(path.radiance(ray_from({2, 2, 1}, {0, 0, -1}), context), Rgb(0.0f));
}

TEST(PathIntegrator, light_shape_intersection_finds_quads_disks_and_spheres) {
  Scene scene;
  scene.materials.push_back(lambert(Rgb(0.5f)));
  AreaLight disk;
  disk.shape = AreaLight::Shape::Disk;
  disk.center = {0, 0, 2};
  disk.normal = {0, 0, -1};
  disk.radius = 0.5f;
  AreaLight sphere;
  sphere.shape = AreaLight::Shape::Sphere;
  sphere.center = {3, 0, 0};
  sphere.radius = 1.0f;
  scene.area_lights = {disk, sphere};
  scene.finalize();
  TracingThreads threads(1);
  const auto intersector = make_embree_intersector(scene);
  const PathIntegrator path(scene, *intersector, PathOptions{});
  PathIntegrator::LightHit hit;
  ASSERT_TRUE(path.intersect_light_shapes(ray_from({0.4f, 0, 0}, {0, 0, 1}), INFINITY, hit));
  EXPECT_FLOAT_EQ(hit.t, 2.0f);
  EXPECT_FALSE(path.intersect_light_shapes(ray_from({0.6f, 0, 0}, {0, 0, 1}), INFINITY, hit));
  ASSERT_TRUE(path.intersect_light_shapes(ray_from({0, 0, 0}, {1, 0, 0}), INFINITY, hit));
  EXPECT_NEAR(hit.t, 2.0f, 1e-5f);
  EXPECT_NEAR(hit.normal.x, -1.0f, 1e-5f);
  EXPECT_FALSE(path.intersect_light_shapes(ray_from({0, 0, 0}, {1, 0, 0}), 1.5f, hit));  // beyond t_max
  ASSERT_TRUE(path.intersect_light_shapes(ray_from({3, 0, 0}, {0, 1, 0}), INFINITY, hit));  // from inside
  EXPECT_NEAR(hit.t, 1.0f, 1e-5f);
}

TEST(PathIntegrator, glass_and_mirror_spheres_in_a_uniform_environment_return_it) {
  // White furnaces for the delta BSDFs: a non-absorbing dielectric (every path leaves again,
  // the radiance scaling of going in and coming out cancelling) and a perfect mirror.
  for (const MaterialModel model : {MaterialModel::Dielectric, MaterialModel::Conductor}) {
    Scene scene;
    Material m;
    m.model = model;
    if (model == MaterialModel::Dielectric) {
      m.transmittance = 1;
      m.ior = 1.5f;
    } else {
      m.ks = 1;
      m.specular_color = Rgb(1.0f);  // Schlick with F0 = 1
    }
    m.kd = 0;
    scene.materials.push_back(m);
    scene.spheres.push_back({{0, 0, 0}, 1.0f, 0, false});
    scene.background = Rgb(0.5f, 1.0f, 2.0f);
    scene.finalize();
    TracingThreads threads(1);
    const auto intersector = make_embree_intersector(scene);
    const PathIntegrator path(scene, *intersector, deep_paths());
    for (const Vec3& origin : {Vec3(0.2f, 0.1f, 5), Vec3(0.9f, 0, 5)}) {
      const Estimate e = estimate(path, ray_from(origin, {0, 0, -1}), 4000);
      for (int c = 0; c < 3; ++c) EXPECT_NEAR(e.mean[c], scene.background[c], 0.01f * scene.background[c]) << c;
    }
  }
}

// The white furnace of a rough dielectric: a closed sphere of clear rough glass in a uniform
// environment returns the environment when multiple scattering is compensated (Turquin 2019,
// shading/microfacet_albedo.h), within 0.5%. Each estimate has a standard error below 0.125%,
// so 0.5% is 4 of them for an unbiased renderer (a false failure with probability 6e-5). The
// tables' interpolation error (up to 0.22% per surface event in tests/
// microfacet_energy_test.cpp) adds up over a path's events: measured at this seed, alpha 1
// returns 1.0038 ± 0.0012 through the sphere's centre, a margin of 1 standard error.
// Single scattering loses light at every rough crossing and reflection: it returns less.
TEST(PathIntegrator, rough_glass_sphere_with_energy_compensation_returns_a_uniform_environment) {
  for (const float alpha : {0.3f, 1.0f})
    for (const bool compensated : {true, false}) {
      Scene scene;
      Material m;
      m.model = MaterialModel::Dielectric;
      m.transmittance = 1;
      m.ior = 1.5f;
      m.kd = 0;
      m.microfacet_alpha = alpha;
      m.energy_compensation = compensated;
      scene.materials.push_back(m);
      scene.spheres.push_back({{0, 0, 0}, 1.0f, 0, false});
      scene.background = Rgb(1.0f);
      scene.finalize();
      TracingThreads threads(1);
      const auto intersector = make_embree_intersector(scene);
      const PathIntegrator path(scene, *intersector, deep_paths());
      for (const Vec3& origin : {Vec3(0.2f, 0.1f, 5), Vec3(0.85f, 0, 5)}) {
        const Estimate e = estimate(path, ray_from(origin, {0, 0, -1}), compensated ? 1000000 : 20000);
        std::printf("[ measured ] rough glass sphere alpha %.1f %s, ray at x %.2f: %.4f ± %.4f\n", alpha,
                    compensated ? "compensated" : "single scattering", origin.x, e.mean.y, e.standard_error.y);
        if (compensated) {
          EXPECT_NEAR(e.mean.y, 1.0f, 0.005f) << alpha << " " << origin.x;
          EXPECT_LT(e.standard_error.y, 0.00125f);
        } else {
          EXPECT_LT(e.mean.y, 1.0f - 4 * e.standard_error.y) << alpha << " " << origin.x;
        }
      }
    }
}

TEST(PathIntegrator, environment_light_is_sampled_with_mis_without_bias) {
  // A constant environment is a light: next-event estimation and BSDF samples both reach it,
  // and a convex diffuse object returns rho L exactly; an image with a bright sun likewise
  // agrees with BSDF sampling alone (the background path, MIS off).
  for (const bool image : {false, true}) {
    Scene scene;
    scene.materials.push_back(lambert(Rgb(0.8f, 0.5f, 0.2f)));
    scene.spheres.push_back({{0, 0, 0}, 1.0f, 0, false});
    if (image) {
      scene.environment.width = 16;
      scene.environment.height = 8;
      scene.environment.rgb.assign(16 * 8 * 3, 0.25f);
      for (int c = 0; c < 3; ++c) scene.environment.rgb[size_t((1 * 16 + 5) * 3 + c)] = 400.0f;  // the sun
    } else {
      scene.environment.constant = Rgb(2.0f);
    }
    scene.finalize();
    TracingThreads threads(1);
    const auto intersector = make_embree_intersector(scene);
    const PathIntegrator path(scene, *intersector, deep_paths());
    const Ray ray = ray_from({0.3f, 0.9f, 5}, {0, 0, -1});
    const Estimate e = estimate(path, ray, 20000);
    if (!image) {
      expect_within_errors(e, Rgb(1.6f, 1.0f, 0.4f), 0.02f);
      continue;
    }
    // The same surface point by cosine sampling of the environment directly (no MIS): the
    // integral of rho/pi L(w) cos over the hemisphere that the sphere does not shadow.
    Hit hit;
    ASSERT_TRUE(intersector->intersect(ray, hit));
    const Frame frame = Frame::from_normal(hit.geometric_normal);
    Rgb sum(0.0f), sum2(0.0f);
    Pcg32 rng(7, 7);
    const int n = 400000;
    for (int i = 0; i < n; ++i) {
      const Vec3 w = frame.to_world(sample_cosine_power(rng.next_float(), rng.next_float(), 1.0f));
      const Rgb v = scene.materials[0].color * scene.environment.radiance(normalize(w));
      sum += v;
      sum2 += v * v;
    }
    Estimate reference;
    reference.mean = sum / float(n);
    for (int c = 0; c < 3; ++c)
      reference.standard_error[c] = std::sqrt((sum2[c] / n - reference.mean[c] * reference.mean[c]) / (n - 1));
    for (int c = 0; c < 3; ++c) {
      const float se = std::sqrt(e.standard_error[c] * e.standard_error[c] +
                                 reference.standard_error[c] * reference.standard_error[c]);
      EXPECT_NEAR(e.mean[c], reference.mean[c], 4.0f * se) << c;
      EXPECT_LT(se, 0.03f * reference.mean[c]) << c;
    }
  }
}

TEST(PathIntegrator, dispersive_glass_at_sampled_wavelengths_returns_a_uniform_environment) {
  // The spectral furnace: a dispersive SF11 sphere (each wavelength refracts its own way, and
  // the hero's companions end at the first crossing) in a uniform white environment still
  // returns it, and the same scene without dispersion renders the same at sampled wavelengths.
  for (const bool dispersive : {true, false}) {
    Scene scene;
    Material glass;
    glass.model = MaterialModel::Dielectric;
    glass.kd = 0;
    glass.transmittance = 1;
    glass.ior = 1.78f;
    if (dispersive) {
      ASSERT_TRUE(builtin_sellmeier("SF11", glass.dispersion));
      glass.ior = float(glass.dispersion.ior(kLineD, glass.ior));
    }
    scene.materials.push_back(glass);
    scene.spheres.push_back({{0, 0, 0}, 1.0f, 0, false});
    scene.background = Rgb(1.0f);
    scene.finalize();
    ASSERT_EQ(scene.materials[0].is_dispersive(), dispersive);
    TracingThreads threads(1);
    const auto intersector = make_embree_intersector(scene);
    const SpectralPathIntegrator path(scene, *intersector, deep_paths());
    const Estimate e = estimate(path, ray_from({0.4f, 0.2f, 5}, {0, 0, -1}), 40000);
    // White through the observer and back is white within the upsampling's round trip.
    for (int c = 0; c < 3; ++c) {
      EXPECT_NEAR(e.mean[c], 1.0f, 4.0f * e.standard_error[c] + 0.01f) << c << (dispersive ? " dispersive" : "");
      EXPECT_LT(e.standard_error[c], 0.02f) << c;
    }
  }
}

}  // namespace
}  // namespace durer
