// Mesh instances (Scene::instances): the Embree backend (instanced scenes) and the naive one
// (rays moved into object space) agree on random rays, hit for hit, and Scene::surface_at
// reports world-space points and normals for both.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "renderer/embree/embree_intersector.h"
#include "renderer/intersector.h"
#include "renderer/naive/naive_intersector.h"
#include "renderer/scene.h"

namespace {

using durer::Affine3;
using durer::Vec3;

// A closed octahedron, placed by four instances (turned, non-uniformly scaled, mirrored)
// beside a flat copy and a sphere.
durer::Scene instanced_scene() {
  durer::Scene scene;
  durer::TriangleMesh octa;
  octa.positions = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  octa.indices = {0, 2, 4, 2, 1, 4, 1, 3, 4, 3, 0, 4, 2, 0, 5, 1, 2, 5, 3, 1, 5, 0, 3, 5};
  for (const Vec3& p : octa.positions) octa.normals.push_back(p);
  scene.meshes.push_back(octa);  // mesh 0: drawn through instances
  durer::TriangleMesh flat = octa;
  for (Vec3& p : flat.positions) p = p * 0.5f + Vec3(0, 0, 3);
  scene.meshes.push_back(flat);  // mesh 1: in world space
  const float c = std::cos(0.7f), s = std::sin(0.7f);
  Affine3 turn;
  turn.m[0][0] = c, turn.m[0][1] = -s, turn.m[1][0] = s, turn.m[1][1] = c;
  scene.instances.push_back({0, Affine3::translation({-3, 0, 0})});
  scene.instances.push_back({0, Affine3::translation({3, 0, 0}) * turn * Affine3::scaling({0.5f, 2, 1})});
  scene.instances.push_back({0, Affine3::translation({0, -3, 0}) * Affine3::scaling({-1, 1, 1})});
  scene.instances.push_back({0, Affine3::translation({0, 3, 0}) * Affine3::scaling({1e-2f, 1e-2f, 1e-2f})});
  scene.spheres.push_back({{0, 0, -3}, 0.8f, 0, false});
  scene.materials.push_back({});
  scene.finalize();
  return scene;
}

TEST(Instancing, SceneCountsInstancedTrianglesOnceForEachPlacement) {
  const durer::Scene scene = instanced_scene();
  EXPECT_TRUE(scene.is_instanced(0));
  EXPECT_FALSE(scene.is_instanced(1));
  EXPECT_EQ(scene.primitive_count(), 8u * 5u + 1u);
  EXPECT_EQ(scene.geometry_table().size(), 1u + 1u + 4u);  // flat mesh, spheres, four instances
}

TEST(Instancing, EmbreeAndNaiveAgreeOnRandomRays) {
  const durer::Scene scene = instanced_scene();
  const auto embree = durer::make_embree_intersector(scene);
  const auto naive = durer::make_naive_intersector(scene);
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> box(-6, 6);
  int hits = 0, instance_hits = 0;
  for (int i = 0; i < 20000; ++i) {
    durer::Ray ray;
    ray.origin = {box(rng), box(rng), box(rng)};
    const Vec3 target(box(rng) * 0.6f, box(rng) * 0.6f, box(rng) * 0.6f);
    ray.direction = target - ray.origin;
    durer::Hit a, b;
    const bool found_a = embree->intersect(ray, a);
    const bool found_b = naive->intersect(ray, b);
    // Rays grazing an edge may go either way between the two triangle tests; count those.
    if (found_a != found_b) {
      ADD_FAILURE() << "ray " << i << ": embree " << found_a << ", naive " << found_b;
      continue;
    }
    EXPECT_EQ(embree->occluded(ray), found_a);
    EXPECT_EQ(naive->occluded(ray), found_b);
    if (!found_a) continue;
    ++hits;
    EXPECT_NEAR(a.t, b.t, 1e-4f * std::max(1.0f, b.t)) << "ray " << i;
    EXPECT_EQ(a.primitive, b.primitive) << "ray " << i;
    EXPECT_LT(durer::length(a.point - b.point), 1e-4f) << "ray " << i;
    EXPECT_GT(durer::dot(a.geometric_normal, b.geometric_normal), 0.9999f) << "ray " << i;
    EXPECT_NEAR(durer::length(a.shading_normal), 1.0f, 1e-5f);
    // The point lies on the ray, in world space.
    EXPECT_LT(durer::length(a.point - (ray.origin + ray.direction * a.t)), 1e-3f);
    if (scene.geometry_table()[a.primitive.geometry].kind == durer::GeometryKind::Instance) ++instance_hits;
  }
  EXPECT_GT(hits, 1000);
  EXPECT_GT(instance_hits, 500);
}

TEST(Instancing, NormalsFollowTheInverseTransposeUnderNonUniformScale) {
  const durer::Scene scene = instanced_scene();
  const auto embree = durer::make_embree_intersector(scene);
  // Instance 1 (at x = 3) is squashed to half width in its turned x: its outward normals
  // stay perpendicular to its faces, which is what surface_at's inverse transpose gives.
  for (int i = 0; i < 200; ++i) {
    durer::Ray ray;
    const float a = 0.0314f * float(i);
    ray.origin = Vec3(3, 0, 0) + Vec3(std::cos(a), std::sin(a), 0.3f) * 10.0f;
    ray.direction = Vec3(3, 0, 0) - ray.origin;
    durer::Hit hit;
    if (!embree->intersect(ray, hit)) continue;
    // The geometric normal is perpendicular to the hit triangle's world-space edges.
    const auto& mesh = scene.meshes[0];
    const auto& placement = scene.instances[1].object_to_world;
    const uint32_t* idx = &mesh.indices[3 * hit.primitive.primitive];
    const Vec3 p0 = placement.point(mesh.positions[idx[0]]), p1 = placement.point(mesh.positions[idx[1]]),
               p2 = placement.point(mesh.positions[idx[2]]);
    EXPECT_NEAR(durer::dot(hit.geometric_normal, durer::normalize(p1 - p0)), 0.0f, 1e-5f);
    EXPECT_NEAR(durer::dot(hit.geometric_normal, durer::normalize(p2 - p0)), 0.0f, 1e-5f);
    EXPECT_GT(durer::dot(hit.geometric_normal, hit.point - Vec3(3, 0, 0)), 0.0f);  // outward
  }
}

}  // namespace
