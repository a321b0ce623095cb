// Motion blur: a sphere moving across a pixel covers it for the fraction of the shutter the
// geometry predicts, with Embree and with the naive backend, and the still scene pays no
// time samples.
#include <gtest/gtest.h>

#include "renderer/embree/embree_intersector.h"
#include "renderer/intersector.h"
#include "renderer/naive/naive_intersector.h"
#include "renderer/sample_loop.h"
#include "renderer/threading.h"
#include "shading/whitted_integrator.h"

namespace durer {
namespace {

Scene moving_sphere_scene(bool as_mesh) {
  Scene scene;
  Material glow;
  glow.kd = 0;
  glow.emission = Rgb(1.0f);
  scene.materials.push_back(glow);
  if (as_mesh) {
    // A small square moving the same way: x from -1 to +1 over the shutter.
    TriangleMesh quad;
    quad.positions = {{-1.25f, -0.25f, 0}, {-0.75f, -0.25f, 0}, {-0.75f, 0.25f, 0}, {-1.25f, 0.25f, 0}};
    for (const Vec3& p : quad.positions) quad.positions_end.push_back(p + Vec3(2, 0, 0));
    quad.indices = {0, 1, 2, 0, 2, 3};
    scene.meshes.push_back(quad);
  } else {
    Sphere s{{-1, 0, 0}, 0.25f, 0, false};
    s.velocity = {2, 0, 0};
    scene.spheres.push_back(s);
  }
  scene.camera.from = {0, 0, 10};
  scene.camera.at = {0, 0, 0};
  scene.camera.up = {0, 1, 0};
  scene.camera.fov_degrees = 1;  // nearly parallel rays
  scene.settings.width = scene.settings.height = 3;
  scene.settings.samples_per_pixel = 256;
  scene.finalize();
  return scene;
}

double centre_value(const Scene& scene, bool naive) {
  TracingThreads threads(2);
  const auto intersector = naive ? make_naive_intersector(scene) : make_embree_intersector(scene);
  WhittedIntegrator integrator(scene, *intersector, WhittedOptions::from(scene.settings));
  RenderStats stats;
  return render_image(scene, *intersector, integrator, scene.settings, stats).at(1, 1).x;
}

TEST(MotionBlur, moving_sphere_covers_the_pixel_for_a_quarter_of_the_shutter) {
  // The centre x(t) = -1 + 2t is within 0.25 of the axis for t in [0.375, 0.625].
  const Scene scene = moving_sphere_scene(false);
  EXPECT_TRUE(scene.has_motion());
  EXPECT_NEAR(centre_value(scene, false), 0.25, 0.02);  // 256 stratified times
  EXPECT_NEAR(centre_value(scene, true), centre_value(scene, false), 1e-6);
}

TEST(MotionBlur, moving_triangles_cover_the_pixel_for_a_quarter_of_the_shutter) {
  const Scene scene = moving_sphere_scene(true);
  EXPECT_NEAR(centre_value(scene, false), 0.25, 0.02);
  EXPECT_NEAR(centre_value(scene, true), centre_value(scene, false), 1e-6);
}

TEST(MotionBlur, a_still_scene_has_no_motion) {
  Scene scene = moving_sphere_scene(false);
  scene.spheres[0].velocity = Vec3(0.0f);
  scene.finalize();
  EXPECT_FALSE(scene.has_motion());
  EXPECT_EQ(centre_value(scene, false), 0.0);  // the sphere sits at x = -1, off the axis
}

}  // namespace
}  // namespace durer
