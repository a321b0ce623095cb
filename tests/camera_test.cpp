// Cameras: where known directions land in the image, for every projection, and the thin
// lens' focus and circle of confusion.
#include <gtest/gtest.h>

#include <cmath>

#include "renderer/camera.h"
#include "renderer/sampling.h"

namespace durer {
namespace {

CameraDesc looking_down_z(Projection projection, float fov) {
  CameraDesc d;
  d.projection = projection;
  d.from = {0, 0, 0};
  d.at = {0, 0, -1};
  d.up = {0, 1, 0};
  d.fov_degrees = fov;
  return d;
}

Vec3 at_angle(float degrees_from_forward, float azimuth_degrees) {
  const float t = degrees_from_forward * kPi / 180, p = azimuth_degrees * kPi / 180;
  // Forward -z, right +x, up +y.
  return {std::sin(t) * std::cos(p), std::sin(t) * std::sin(p), -std::cos(t)};
}

TEST(Camera, pinhole_maps_the_view_direction_to_the_image_centre_and_the_fov_edge_to_the_border) {
  const Camera camera(looking_down_z(Projection::Perspective, 90), 200, 100);
  float x, y;
  ASSERT_TRUE(camera.project({0, 0, -1}, x, y));
  EXPECT_NEAR(x, 100, 1e-3);
  EXPECT_NEAR(y, 50, 1e-3);
  // 90 degrees across the shorter (vertical) axis: 45 degrees up reaches the top edge.
  ASSERT_TRUE(camera.project(at_angle(45, 90), x, y));
  EXPECT_NEAR(y, 0, 1e-3);
  EXPECT_FALSE(camera.project({0, 0, 1}, x, y));
  // generate_ray and project are inverses.
  const Ray r = camera.generate_ray(37.25f, 81.5f);
  ASSERT_TRUE(camera.project(r.direction, x, y));
  EXPECT_NEAR(x, 37.25f, 1e-3);
  EXPECT_NEAR(y, 81.5f, 1e-3);
}

TEST(Camera, equidistant_fisheye_puts_the_angle_from_the_axis_proportional_to_the_radius) {
  for (float fov : {180.0f, 270.0f, 360.0f}) {
    const Camera camera(looking_down_z(Projection::Fisheye, fov), 400, 400);
    for (float angle : {0.0f, 30.0f, 60.0f, 89.0f, fov / 2 - 1}) {
      for (float azimuth : {0.0f, 45.0f, 160.0f, 270.0f}) {
        float x, y;
        ASSERT_TRUE(camera.project(at_angle(angle, azimuth), x, y)) << fov << " " << angle;
        const float radius = std::hypot(x - 200, y - 200);
        EXPECT_NEAR(radius, 200 * angle / (fov / 2), 0.05f) << fov << " " << angle;
        if (angle > 0) EXPECT_NEAR(std::atan2(200 - y, x - 200) * 180 / kPi, azimuth > 180 ? azimuth - 360 : azimuth, 0.05f);
        Ray ray;
        ASSERT_TRUE(camera.generate_ray(x, y, 0.5f, 0.5f, ray));
        EXPECT_NEAR(dot(ray.direction, at_angle(angle, azimuth)), 1.0f, 1e-5);
      }
    }
  }
  // With 360 degrees, straight behind lands on the rim of the image circle.
  const Camera full(looking_down_z(Projection::Fisheye, 360), 400, 400);
  float x, y;
  ASSERT_TRUE(full.project(at_angle(179.9f, 0), x, y));
  EXPECT_NEAR(std::hypot(x - 200, y - 200), 200 * 179.9f / 180, 0.05f);
  Ray outside;
  EXPECT_FALSE(full.generate_ray(1, 1, 0.5f, 0.5f, outside));  // corner: outside the circle
}

TEST(Camera, equirectangular_maps_longitude_across_and_latitude_down) {
  const Camera camera(looking_down_z(Projection::Equirectangular, 0), 360, 180);
  float x, y;
  ASSERT_TRUE(camera.project({0, 0, -1}, x, y));  // forward: the centre
  EXPECT_NEAR(x, 180, 1e-3);
  EXPECT_NEAR(y, 90, 1e-3);
  ASSERT_TRUE(camera.project({1, 0, 0}, x, y));  // right: a quarter turn
  EXPECT_NEAR(x, 270, 1e-3);
  EXPECT_NEAR(y, 90, 1e-3);
  ASSERT_TRUE(camera.project({0, 1, 0}, x, y));  // straight up: the top row
  EXPECT_NEAR(y, 0, 1e-3);
  ASSERT_TRUE(camera.project(normalize(Vec3(0, 1, -1)), x, y));  // 45 degrees up
  EXPECT_NEAR(y, 45, 1e-3);
  ASSERT_TRUE(camera.project({0, 0, 1}, x, y));  // behind: the left and right edges
  EXPECT_NEAR(std::fmod(x, 360.0f), 0, 1e-2);
}

TEST(Camera, dome_master_centres_the_tilted_axis_and_keeps_the_horizon_in_the_circle) {
  CameraDesc desc = looking_down_z(Projection::Dome, 180);
  desc.dome_tilt_degrees = 30;
  const Camera camera(desc, 400, 400);
  float x, y;
  ASSERT_TRUE(camera.project(at_angle(30, 90), x, y));  // 30 degrees up from forward
  EXPECT_NEAR(x, 200, 1e-2);
  EXPECT_NEAR(y, 200, 1e-2);
  ASSERT_TRUE(camera.project({0, 0, -1}, x, y));  // the forward direction sits below the centre
  EXPECT_NEAR(y, 200 + 200 * 30.0f / 90.0f, 0.05f);
}

TEST(Camera, thin_lens_focuses_the_plane_of_focus_and_blurs_by_the_circle_of_confusion) {
  CameraDesc desc = looking_down_z(Projection::Perspective, 40);
  desc.aperture_radius = 0.1f;
  desc.focal_distance = 5;
  const Camera camera(desc, 100, 100);
  const Ray chief = camera.generate_ray(60.5f, 30.5f);
  const Vec3 focus = chief.origin + chief.direction * (5.0f / -chief.direction.z);
  float max_spread_at_10 = 0;
  for (int i = 0; i < 64; ++i) {
    float u1, u2;
    Pcg32 rng(3, uint64_t(i));
    pattern_sample(SamplePattern::Stratified, i, 64, rng, u1, u2);
    Ray ray;
    ASSERT_TRUE(camera.generate_ray(60.5f, 30.5f, u1, u2, ray));
    // Every ray through the lens meets the chief ray on the plane of focus.
    const Vec3 p = ray.origin + ray.direction * ((-5.0f - ray.origin.z) / ray.direction.z);
    EXPECT_NEAR(length(p - focus), 0.0f, 1e-4);
    // At twice the focal distance the rays spread over the aperture's radius again.
    const Vec3 q = ray.origin + ray.direction * ((-10.0f - ray.origin.z) / ray.direction.z);
    const Vec3 c = chief.origin + chief.direction * (10.0f / -chief.direction.z);
    max_spread_at_10 = std::max(max_spread_at_10, length(q - c));
  }
  EXPECT_NEAR(max_spread_at_10, 0.1f, 0.012f);  // aperture * |z - f| / f, outermost strata
}

}  // namespace
}  // namespace durer

namespace durer {
namespace {

TEST(CameraError, names_the_key_of_every_degenerate_view) {
  CameraDesc ok;
  EXPECT_EQ(camera_error(ok), "");
  CameraDesc same = ok;
  same.at = same.from;
  EXPECT_EQ(camera_error(same), "camera.at coincides with camera.from");
  CameraDesc no_up = ok;
  no_up.up = Vec3(0.0f);
  EXPECT_EQ(camera_error(no_up), "camera.up is zero");
  CameraDesc along = ok;
  along.up = ok.at - ok.from;
  EXPECT_EQ(camera_error(along), "camera.up is parallel to the view direction");
  CameraDesc far = ok;
  far.from = {1e30f, 0, 0};
  EXPECT_EQ(camera_error(far), "camera.from is beyond 1e17");
  CameraDesc close = ok;
  close.from = {1e16f, 0, 0};
  close.at = {1e16f + 1, 0, 0};  // 1 apart at 1e16: rounds to the same point
  EXPECT_EQ(camera_error(close), "camera.at coincides with camera.from");
  CameraDesc nan = ok;
  nan.from.x = NAN;
  EXPECT_EQ(camera_error(nan), "camera.from is not finite");
  CameraDesc wide = ok;
  wide.fov_degrees = 200;
  EXPECT_NE(camera_error(wide).find("camera.fov"), std::string::npos);
}

}  // namespace
}  // namespace durer
