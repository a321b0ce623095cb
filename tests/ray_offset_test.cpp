// Spawning secondary rays (renderer/ray_offset.h): respawn_ray, which writes the next segment
// of a path over the ray in place, must give exactly the ray spawn_ray builds, for every
// offset policy and on both sides of the surface, also when its direction is the ray's own.
#include "renderer/ray_offset.h"

#include <gtest/gtest.h>

#include <cmath>

#include "renderer/random.h"

namespace durer {
namespace {

void expect_same_ray(const Ray& a, const Ray& b) {
  EXPECT_EQ(a.origin.x, b.origin.x);
  EXPECT_EQ(a.origin.y, b.origin.y);
  EXPECT_EQ(a.origin.z, b.origin.z);
  EXPECT_EQ(a.direction.x, b.direction.x);
  EXPECT_EQ(a.direction.y, b.direction.y);
  EXPECT_EQ(a.direction.z, b.direction.z);
  EXPECT_EQ(a.t_min, b.t_min);
  EXPECT_EQ(a.t_max, b.t_max);
  EXPECT_EQ(a.time, b.time);
}

TEST(RayOffset, respawn_ray_gives_the_ray_spawn_ray_gives_and_keeps_the_time) {
  Pcg32 rng(3, 11);
  const RayOffsetPolicy::Kind kinds[] = {RayOffsetPolicy::Kind::ErrorBound, RayOffsetPolicy::Kind::FixedEpsilon,
                                         RayOffsetPolicy::Kind::None};
  for (const auto kind : kinds) {
    RayOffsetPolicy policy;
    policy.kind = kind;
    policy.epsilon = 3e-3f;
    for (int i = 0; i < 200; ++i) {
      Hit hit;
      hit.point = Vec3(rng.next_float(), rng.next_float(), rng.next_float()) * 10.0f;
      hit.geometric_normal = normalize(Vec3(rng.next_float() - 0.5f, rng.next_float() - 0.5f, 1.0f));
      hit.offset_scale = 1e-5f * (1 + rng.next_float());
      // Half the directions leave on the normal's side, half through the surface.
      const Vec3 d = Vec3(rng.next_float() - 0.5f, rng.next_float() - 0.5f, i % 2 ? 0.7f : -0.7f) * 2.0f;
      Ray ray;
      ray.origin = Vec3(-1, -2, -3);
      ray.direction = Vec3(4, 5, 6);
      ray.t_min = 0.25f;
      ray.t_max = 7.0f;
      ray.time = 0.375f;
      const Ray expected = spawn_ray(hit, d, ray.time, policy);
      respawn_ray(ray, hit, d, policy);
      expect_same_ray(ray, expected);
      // The direction may be the ray's own (a ray passing on through an alpha-masked hole).
      const Ray onward = spawn_ray(hit, ray.direction, ray.time, policy);
      respawn_ray(ray, hit, ray.direction, policy);
      expect_same_ray(ray, onward);
    }
  }
}

}  // namespace
}  // namespace durer
