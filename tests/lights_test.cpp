// Tests of the Light interface (shading/lights.h) against closed forms: the irradiance that
// sample_li's estimator gives from a quad, a disk, a sphere and emissive triangles is the one
// Lambert's formula or the shape's own closed form gives, and pdf_li agrees with the pdf of
// every sample.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "renderer/random.h"
#include "renderer/sampling.h"
#include "shading/light_sampling.h"
#include "shading/lights.h"

namespace durer {
namespace {

const Vec3 kUp(0, 0, 1);

// E at p with normal n from N stratified samples of sample_li: sum L cos / pdf / N.
double estimated_irradiance(const Light& light, const Vec3& p, const Vec3& n, int grid = 64) {
  Pcg32 rng = Pcg32::for_sample(3, 1, 4);
  double sum = 0;
  for (int i = 0; i < grid; ++i)
    for (int j = 0; j < grid; ++j) {
      const float u1 = (float(i) + rng.next_float()) / grid, u2 = (float(j) + rng.next_float()) / grid;
      const auto s = light.sample_li(p, u1, u2);
      if (!s) continue;
      sum += s->L.x * std::max(0.0f, dot(n, s->wi)) / s->pdf;
    }
  return sum / (grid * grid);
}

AreaLight quad_light() {
  AreaLight q;
  q.shape = AreaLight::Shape::Quad;
  q.center = {-0.5f, -0.2f, 2.0f};
  q.edge_u = {1.2f, 0, 0};
  q.edge_v = {0, 0.8f, 0};
  q.normal = {0, 0, -1};
  q.radiance = Rgb(3.0f);
  return q;
}

TEST(Lights, a_quads_estimated_irradiance_is_lamberts_closed_form) {
  AreaLight q = quad_light();
  // The quad faces down (edge_v x edge_u): its emitting side is its normal's.
  q.edge_u = {0, 0.8f, 0};
  q.edge_v = {1.2f, 0, 0};
  const AreaLightSource light(q);
  const Vec3 p(0.3f, 0.1f, 0.0f);
  const Vec3 corners[4] = {q.center, q.center + q.edge_u, q.center + q.edge_u + q.edge_v, q.center + q.edge_v};
  const double exact = q.radiance.x * polygon_irradiance(corners, 4, p, kUp, kUp);
  EXPECT_NEAR(estimated_irradiance(light, p, kUp), exact, 0.005 * exact);
}

TEST(Lights, a_disks_on_axis_irradiance_is_l_pi_r2_over_h2_plus_r2) {
  AreaLight d;
  d.shape = AreaLight::Shape::Disk;
  d.center = {0, 0, 1.5f};
  d.normal = {0, 0, -1};
  d.radius = 0.7f;
  d.radiance = Rgb(2.0f);
  const AreaLightSource light(d);
  const double exact = 2.0 * kPi * 0.49 / (1.5 * 1.5 + 0.49);
  EXPECT_NEAR(estimated_irradiance(light, Vec3(0.0f), kUp), exact, 0.005 * exact);
}

TEST(Lights, a_spheres_irradiance_above_the_horizon_is_l_pi_r2_over_d2) {
  AreaLight s;
  s.shape = AreaLight::Shape::Sphere;
  s.center = {0, 0, 3};
  s.radius = 0.5f;
  s.radiance = Rgb(4.0f);
  const AreaLightSource light(s);
  const double exact = 4.0 * kPi * 0.25 / 9.0;
  EXPECT_NEAR(estimated_irradiance(light, Vec3(0.0f), kUp), exact, 0.005 * exact);
  EXPECT_FALSE(light.sample_li(Vec3(0, 0, 3.1f), 0.5f, 0.5f));  // inside the emitter
}

TEST(Lights, emissive_triangles_light_as_the_quad_they_tile) {
  const AreaLight q = quad_light();
  auto tris = std::make_shared<EmissiveTriangles>();
  const Vec3 a = q.center, b = q.center + q.edge_u, c = q.center + q.edge_u + q.edge_v, d = q.center + q.edge_v;
  // Wound to face down (-z), the way the quad's light leaves.
  tris->add(a, c, b);
  tris->add(a, d, c);
  AreaLight t;
  t.shape = AreaLight::Shape::Triangles;
  t.triangles = tris;
  t.radiance = q.radiance;
  const AreaLightSource light(t);
  const Vec3 p(0.3f, 0.1f, 0.0f);
  const Vec3 corners[4] = {a, b, c, d};
  const double exact = q.radiance.x * polygon_irradiance(corners, 4, p, kUp, kUp);
  EXPECT_NEAR(estimated_irradiance(light, p, kUp), exact, 0.005 * exact);
}

TEST(Lights, pdf_li_is_the_pdf_of_each_sample) {
  AreaLight quad = quad_light();
  quad.edge_u = {0, 0.8f, 0};
  quad.edge_v = {1.2f, 0, 0};
  AreaLight sphere;
  sphere.shape = AreaLight::Shape::Sphere;
  sphere.center = {0.4f, 0, 3};
  sphere.radius = 0.5f;
  const Vec3 quad_normal = normalize(cross(quad.edge_u, quad.edge_v));
  const Vec3 p(0.2f, -0.3f, 0.0f);
  Pcg32 rng = Pcg32::for_sample(9, 9, 9);
  for (const AreaLight* l : {&quad, &sphere}) {
    const AreaLightSource light(*l);
    for (int i = 0; i < 200; ++i) {
      const auto s = light.sample_li(p, rng.next_float(), rng.next_float());
      ASSERT_TRUE(s);
      const Vec3 normal = l->shape == AreaLight::Shape::Sphere ? normalize(s->point - l->center) : quad_normal;
      EXPECT_NEAR(light.pdf_li(p, s->point, normal), s->pdf, 1e-3f * s->pdf);
      EXPECT_EQ(light.emitted(normal, -s->wi), l->radiance);
    }
  }
  // A one-sided quad sends nothing backwards.
  EXPECT_EQ(AreaLightSource(quad).emitted(quad_normal, -quad_normal), Rgb(0.0f));
}

TEST(Lights, a_physical_point_light_falls_off_with_the_square_of_distance_and_is_a_delta) {
  PointLight pl;
  pl.position = {0, 0, 2};
  pl.intensity = Rgb(8.0f);
  pl.falloff = true;
  const PointLightSource light(pl);
  EXPECT_TRUE(light.is_delta());
  const auto s = light.sample_li(Vec3(0.0f), 0.3f, 0.7f);
  ASSERT_TRUE(s);
  EXPECT_FLOAT_EQ(s->L.x, 2.0f);
  EXPECT_FLOAT_EQ(s->distance, 2.0f);
  EXPECT_EQ(s->pdf, 1.0f);
  EXPECT_EQ(light.pdf_li(Vec3(0.0f), pl.position, kUp), 0.0f);
}

}  // namespace
}  // namespace durer
