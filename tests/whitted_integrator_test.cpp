// Rendered pixels against their hand-computed Whitted values.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>

#include "renderer/camera.h"
#include "renderer/embree/embree_intersector.h"
#include "renderer/intersector.h"
#include "renderer/threading.h"
#include "shading/whitted_integrator.h"
#include "tests/test_support.h"

namespace durer {
namespace {

TriangleMesh quad(float z, float half, uint32_t material, bool facing_down) {
  TriangleMesh m;
  m.positions = {{-half, -half, z}, {half, -half, z}, {half, half, z}, {-half, half, z}};
  m.indices = facing_down ? std::vector<uint32_t>{0, 2, 1, 0, 3, 2} : std::vector<uint32_t>{0, 1, 2, 0, 2, 3};
  m.material = material;
  return m;
}

Material diffuse(const Rgb& color, float kd) {
  Material m;
  m.color = color;
  m.kd = kd;
  return m;
}

// The radiance of the centre pixel of an odd-sized image, whose ray runs exactly along
// the view direction.
Rgb centre_pixel(const Scene& scene) {
  TracingThreads threads(1);
  const auto intersector = make_embree_intersector(scene);
  WhittedIntegrator integrator(scene, *intersector, WhittedOptions::from(scene.settings));
  const PinholeCamera camera(scene.camera, 33, 33);
  SampleContext context;
  return integrator.radiance(camera.generate_ray(16.5f, 16.5f), context);
}

const Rgb kFloorColor{1.0f, 0.5f, 0.25f};

Scene floor_under_light(const Vec3& light) {
  Scene scene;
  scene.materials.push_back(diffuse(kFloorColor, 0.8f));
  scene.meshes.push_back(quad(0.0f, 10.0f, 0, false));
  scene.point_lights.push_back({light, Rgb(1.0f), false});
  scene.camera.from = {0, 0, 5};
  scene.camera.at = {0, 0, 0};
  scene.camera.up = {0, 1, 0};
  scene.finalize();
  return scene;
}

void expect_rgb_near(const Rgb& got, const Rgb& want, float tolerance) {
  EXPECT_NEAR(got.x, want.x, tolerance);
  EXPECT_NEAR(got.y, want.y, tolerance);
  EXPECT_NEAR(got.z, want.z, tolerance);
}

TEST(WhittedIntegrator, diffuse_plane_under_a_point_light_reflects_kd_times_colour_times_cosine) {
  // L = I kd C cos(theta), with NFF's light of no fall-off.
  expect_rgb_near(centre_pixel(floor_under_light({0, 0, 2})), kFloorColor * 0.8f, 1e-6f);
  const float cosine = 1.0f / std::sqrt(1.25f);  // light at (0.5, 0, 1) seen from the origin
  expect_rgb_near(centre_pixel(floor_under_light({0.5f, 0, 1})), kFloorColor * (0.8f * cosine), 1e-6f);
}

TEST(WhittedIntegrator, physical_point_light_falls_off_with_the_square_of_distance) {
  Scene scene = floor_under_light({0, 0, 2});
  scene.point_lights[0].falloff = true;
  scene.point_lights[0].intensity = Rgb(8.0f);
  expect_rgb_near(centre_pixel(scene), kFloorColor * (0.8f * 8.0f / 4.0f), 1e-5f);
}

TEST(WhittedIntegrator, occluder_between_point_and_light_casts_a_full_shadow) {
  Scene scene = floor_under_light({0, 0, 2});
  scene.spheres.push_back({{0.0f, 0.0f, 1.0f}, 0.1f, 0, false});
  scene.camera.from = {0.5f, 0, 5};  // look past the occluder at the shadowed point
  scene.camera.at = {0, 0, 0};
  scene.finalize();
  expect_rgb_near(centre_pixel(scene), Rgb(0.0f), 0.0f);
}

TEST(WhittedIntegrator, mirror_shows_the_lit_floor_weighted_by_ks) {
  // Camera between a floor (z = 0) and a mirror facing down (z = 2), looking up.
  Scene scene;
  scene.materials.push_back(diffuse(kFloorColor, 0.8f));
  Material mirror;
  mirror.kd = 0;
  mirror.ks = 0.7f;
  scene.materials.push_back(mirror);
  scene.meshes.push_back(quad(0.0f, 10.0f, 0, false));
  scene.meshes.push_back(quad(2.0f, 10.0f, 1, true));
  scene.point_lights.push_back({{0.5f, 0, 1}, Rgb(1.0f), false});
  scene.camera.from = {0, 0, 0.5f};
  scene.camera.at = {0, 0, 2};
  scene.camera.up = {0, 1, 0};
  scene.finalize();
  const float cosine = 1.0f / std::sqrt(1.25f);
  expect_rgb_near(centre_pixel(scene), kFloorColor * (0.7f * 0.8f * cosine), 1e-6f);
}

// The same pixel computed by hand: a ray down the axis of a glass sphere above the lit
// floor. Each interface at normal incidence reflects R = 0.04 and transmits 0.96; the
// series is cut where the tracer's depth limit cuts it.
TEST(WhittedIntegrator, glass_sphere_on_axis_sums_the_fresnel_series_to_the_depth_limit) {
  Scene scene = floor_under_light({2, 0, 1});
  Material glass;
  glass.kd = 0;
  glass.transmittance = 1;
  glass.ior = 1.5f;
  scene.materials.push_back(glass);
  scene.spheres.push_back({{0, 0, 1}, 0.5f, 1, false});
  scene.background = {0.1f, 0.2f, 0.3f};
  scene.settings.max_depth = 6;
  scene.settings.min_contribution = 0;
  scene.finalize();

  const float R = 0.04f, T = 1 - R;
  const Rgb floor = kFloorColor * (0.8f / std::sqrt(5.0f));  // light (2,0,1) seen from the origin
  const Rgb background = scene.background;
  const int max_depth = scene.settings.max_depth;
  // A ray of depth d that hits the glass spawns children of depth d + 1 only if d < max.
  std::function<Rgb(int)> inside_down, inside_up;
  inside_down = [&](int d) -> Rgb {  // at the bottom interface, from inside
    if (d >= max_depth) return Rgb(0.0f);
    return inside_up(d + 1) * R + floor * T;  // the floor returns its direct light at any depth
  };
  inside_up = [&](int d) -> Rgb {  // at the top interface, from inside
    if (d >= max_depth) return Rgb(0.0f);
    return inside_down(d + 1) * R + background * T;
  };
  const Rgb expected = background * R + inside_down(1) * T;
  expect_rgb_near(centre_pixel(scene), expected, 2e-6f);
}

TEST(WhittedIntegrator, contribution_threshold_prunes_weak_branches) {
  Scene scene = floor_under_light({2, 0, 1});
  Material glass;
  glass.kd = 0;
  glass.transmittance = 1;
  glass.ior = 1.5f;
  scene.materials.push_back(glass);
  scene.spheres.push_back({{0, 0, 1}, 0.5f, 1, false});
  scene.settings.max_depth = 50;
  scene.settings.min_contribution = 0.05f;  // prunes every branch weighted R = 0.04
  scene.background = {0.1f, 0.2f, 0.3f};
  scene.finalize();
  const Rgb floor = kFloorColor * (0.8f / std::sqrt(5.0f));
  expect_rgb_near(centre_pixel(scene), floor * (0.96f * 0.96f), 2e-6f);
}

}  // namespace
}  // namespace durer
