// Ray/shape intersection: spheres (durer's stable formulation), cones, and triangles
// through the Embree backend.
#include <gtest/gtest.h>

#include <cmath>

#include "renderer/embree/embree_intersector.h"
#include "renderer/intersector.h"
#include "renderer/scene.h"
#include "renderer/shapes.h"
#include "renderer/threading.h"

namespace durer {
namespace {

const Sphere kUnitSphere{{0, 0, 0}, 1.0f, 0, false};

TEST(SphereIntersection, ray_from_outside_hits_the_near_side) {
  float t;
  ASSERT_TRUE(intersect_sphere({0, 0, -5}, {0, 0, 1}, kUnitSphere, 0, INFINITY, t));
  EXPECT_FLOAT_EQ(t, 4.0f);
}

TEST(SphereIntersection, ray_from_inside_hits_the_far_side) {
  float t;
  ASSERT_TRUE(intersect_sphere({0, 0, 0.25f}, {0, 0, 1}, kUnitSphere, 0, INFINITY, t));
  EXPECT_FLOAT_EQ(t, 0.75f);
}

TEST(SphereIntersection, unnormalised_direction_scales_t) {
  float t;
  ASSERT_TRUE(intersect_sphere({0, 0, -5}, {0, 0, 2}, kUnitSphere, 0, INFINITY, t));
  EXPECT_FLOAT_EQ(t, 2.0f);
}

TEST(SphereIntersection, tangent_ray_touches_and_a_slightly_wider_one_misses) {
  float t;
  EXPECT_TRUE(intersect_sphere({1, 0, -5}, {0, 0, 1}, kUnitSphere, 0, INFINITY, t));
  EXPECT_NEAR(t, 5.0f, 1e-3);
  EXPECT_FALSE(intersect_sphere({1.0001f, 0, -5}, {0, 0, 1}, kUnitSphere, 0, INFINITY, t));
}

TEST(SphereIntersection, sphere_behind_the_ray_is_missed) {
  float t;
  EXPECT_FALSE(intersect_sphere({0, 0, 5}, {0, 0, 1}, kUnitSphere, 0, INFINITY, t));
}

TEST(SphereIntersection, t_range_limits_the_hit) {
  float t;
  EXPECT_FALSE(intersect_sphere({0, 0, -5}, {0, 0, 1}, kUnitSphere, 0, 3.9f, t));
  ASSERT_TRUE(intersect_sphere({0, 0, -5}, {0, 0, 1}, kUnitSphere, 4.5f, INFINITY, t));
  EXPECT_FLOAT_EQ(t, 6.0f);  // the far side, since the near one is before t_min
}

TEST(SphereIntersection, far_away_small_sphere_is_hit_accurately) {
  // distance / radius = 1e6: the textbook b^2 - 4ac loses every digit here.
  const Sphere small{{0, 0, 1e4f}, 1e-2f, 0, false};
  float t;
  ASSERT_TRUE(intersect_sphere({0, 0, 0}, {0, 0, 1}, small, 0, INFINITY, t));
  EXPECT_NEAR(t, 1e4f - 1e-2f, 1e-3);
  // Off-axis by half the radius, still a hit, with the near root where geometry says.
  ASSERT_TRUE(intersect_sphere({0.005f, 0, 0}, {0, 0, 1}, small, 0, INFINITY, t));
  EXPECT_NEAR(t, 1e4f - std::sqrt(1e-4f - 0.25e-4f), 2e-3);
}

TEST(SphereIntersection, inside_only_sphere_is_seen_only_from_within) {
  Sphere s = kUnitSphere;
  s.inside_only = true;
  float t;
  ASSERT_TRUE(intersect_sphere({0, 0, -5}, {0, 0, 1}, s, 0, INFINITY, t));
  EXPECT_FLOAT_EQ(t, 6.0f);  // the near side is invisible, the inside of the far side is seen
}

TEST(ConeIntersection, cylinder_is_hit_at_its_radius_and_missed_beyond_its_ends) {
  const Cone cylinder{{0, 0, 0}, 1.0f, {0, 0, 2}, 1.0f, 0, false};
  float t;
  ASSERT_TRUE(intersect_cone({-5, 0, 1}, {1, 0, 0}, cylinder, 0, INFINITY, t));
  EXPECT_NEAR(t, 4.0f, 1e-5);
  EXPECT_FALSE(intersect_cone({-5, 0, 2.5f}, {1, 0, 0}, cylinder, 0, INFINITY, t));
  const Vec3 n = cone_normal(cylinder, {-1, 0, 1});
  EXPECT_NEAR(n.x, -1.0f, 1e-6);
}

TEST(ConeIntersection, cone_radius_shrinks_linearly_towards_the_apex) {
  const Cone cone{{0, 0, 0}, 1.0f, {0, 0, 2}, 0.0f, 0, false};
  float t;
  ASSERT_TRUE(intersect_cone({-5, 0, 1}, {1, 0, 0}, cone, 0, INFINITY, t));
  EXPECT_NEAR(t, 4.5f, 1e-5);  // radius 0.5 at half height
  const Vec3 n = cone_normal(cone, {-0.5f, 0, 1});
  EXPECT_NEAR(n.z, 1.0f / std::sqrt(5.0f), 1e-5);  // tilted up by the slope 1/2
}

Scene triangle_scene() {
  Scene scene;
  TriangleMesh mesh;
  mesh.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  mesh.indices = {0, 1, 2};
  scene.meshes.push_back(mesh);
  scene.materials.push_back(Material{});
  scene.finalize();
  return scene;
}

TEST(TriangleIntersection, embree_hits_inside_and_reports_point_and_normal_from_the_triangle) {
  TracingThreads threads(1);
  const Scene scene = triangle_scene();
  const auto embree = make_embree_intersector(scene);
  Hit hit;
  Ray ray{{0.25f, 0.25f, 1.0f}, {0, 0, -1}};
  ASSERT_TRUE(embree->intersect(ray, hit));
  EXPECT_NEAR(hit.t, 1.0f, 1e-6);
  EXPECT_NEAR(hit.point.x, 0.25f, 1e-6);
  EXPECT_NEAR(hit.point.y, 0.25f, 1e-6);
  EXPECT_EQ(hit.point.z, 0.0f);  // exactly on the plane: rebuilt from barycentrics
  EXPECT_NEAR(hit.geometric_normal.z, 1.0f, 1e-6);
  EXPECT_TRUE(embree->occluded(ray));
}

TEST(TriangleIntersection, embree_misses_outside_the_edges_and_beyond_t_max) {
  TracingThreads threads(1);
  const Scene scene = triangle_scene();
  const auto embree = make_embree_intersector(scene);
  Hit hit;
  EXPECT_FALSE(embree->intersect({{0.6f, 0.6f, 1.0f}, {0, 0, -1}}, hit));
  EXPECT_FALSE(embree->intersect({{-0.1f, 0.5f, 1.0f}, {0, 0, -1}}, hit));
  Ray short_ray{{0.25f, 0.25f, 1.0f}, {0, 0, -1}};
  short_ray.t_max = 0.5f;
  EXPECT_FALSE(embree->intersect(short_ray, hit));
  EXPECT_FALSE(embree->occluded(short_ray));
}

TEST(SphereIntersection, embree_user_geometry_agrees_with_the_analytic_hit) {
  TracingThreads threads(1);
  Scene scene;
  scene.spheres.push_back({{0, 0, 0}, 1.0f, 0, false});
  scene.spheres.push_back({{0, 0, 3}, 0.5f, 0, false});
  scene.materials.push_back(Material{});
  scene.finalize();
  const auto embree = make_embree_intersector(scene);
  Hit hit;
  ASSERT_TRUE(embree->intersect({{0, 0, 10}, {0, 0, -1}}, hit));
  EXPECT_NEAR(hit.t, 6.5f, 1e-5);
  EXPECT_EQ(hit.primitive.primitive, 1u);
  EXPECT_NEAR(hit.geometric_normal.z, 1.0f, 1e-6);
  EXPECT_NEAR(length(hit.point - Vec3(0, 0, 3)), 0.5f, 1e-6);
}

}  // namespace
}  // namespace durer
