// Back-face culling (Material::cull_back_faces, glTF doubleSided: false) in the backends:
// the Embree backend (watertight and native triangles) and the naive one keep no hit on the
// back of a culled triangle, closest, any-hit and in packets alike, agree with each other
// on random rays through a scene of culled, unculled and mixed meshes (moving and mirrored
// ones among them), and reverse the front under a mirroring instance.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "renderer/embree/embree_intersector.h"
#include "renderer/intersector.h"
#include "renderer/naive/naive_intersector.h"
#include "renderer/random.h"
#include "renderer/scene.h"

namespace durer {
namespace {

constexpr uint32_t kTwoSided = 0, kCulled = 1;

float uniform(Pcg32& rng, float lo, float hi) { return lo + (hi - lo) * rng.next_float(); }
Vec3 uniform_in_box(Pcg32& rng, float lo, float hi) {
  return {uniform(rng, lo, hi), uniform(rng, lo, hi), uniform(rng, lo, hi)};
}

// In [-10, 10]^3: a soup whose triangles alternate between a culled and a two-sided
// material, a culled wavy grid, a culled soup that moves during the shutter, and a closed
// culled octahedron placed by a plain, a turned and scaled, and a mirroring instance.
// `cull` false makes the same scene with nothing culled.
Scene culling_scene(bool cull) {
  Pcg32 rng(21, 1);
  Scene scene;
  scene.materials.resize(2);
  scene.materials[kCulled].cull_back_faces = cull;
  TriangleMesh soup;
  for (uint32_t i = 0; i < 600; ++i) {
    const Vec3 c = uniform_in_box(rng, -10, 10);
    for (int k = 0; k < 3; ++k) soup.positions.push_back(c + uniform_in_box(rng, -1.5f, 1.5f));
    for (uint32_t k = 0; k < 3; ++k) soup.indices.push_back(3 * i + k);
    soup.triangle_materials.push_back(i % 2 ? kCulled : kTwoSided);
  }
  scene.meshes.push_back(soup);
  TriangleMesh grid;
  const int nx = 20, ny = 20;
  for (int y = 0; y <= ny; ++y)
    for (int x = 0; x <= nx; ++x)
      grid.positions.push_back({-10 + 20.0f * x / nx, uniform(rng, -2, 2), -10 + 20.0f * y / ny});
  for (int y = 0; y < ny; ++y)
    for (int x = 0; x < nx; ++x) {
      const uint32_t a = uint32_t(y * (nx + 1) + x), b = a + 1, c = a + uint32_t(nx + 1), d = c + 1;
      for (uint32_t i : {a, b, d, a, d, c}) grid.indices.push_back(i);
    }
  grid.material = kCulled;
  scene.meshes.push_back(grid);
  TriangleMesh moving;
  for (uint32_t i = 0; i < 100; ++i) {
    const Vec3 c = uniform_in_box(rng, -10, 10), shift = uniform_in_box(rng, -1, 1);
    for (int k = 0; k < 3; ++k) {
      moving.positions.push_back(c + uniform_in_box(rng, -1.5f, 1.5f));
      moving.positions_end.push_back(moving.positions.back() + shift);
    }
    for (uint32_t k = 0; k < 3; ++k) moving.indices.push_back(3 * i + k);
  }
  moving.material = kCulled;
  scene.meshes.push_back(moving);
  TriangleMesh octa;
  octa.positions = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  octa.indices = {0, 2, 4, 2, 1, 4, 1, 3, 4, 3, 0, 4, 2, 0, 5, 1, 2, 5, 3, 1, 5, 0, 3, 5};
  octa.material = kCulled;
  scene.meshes.push_back(octa);  // drawn through the instances only
  const uint32_t octa_id = uint32_t(scene.meshes.size() - 1);
  const float c = std::cos(0.7f), s = std::sin(0.7f);
  Affine3 turn;
  turn.m[0][0] = c, turn.m[0][1] = -s, turn.m[1][0] = s, turn.m[1][1] = c;
  scene.instances.push_back({octa_id, Affine3::translation({-4, 0, 0}) * Affine3::scaling({3, 3, 3})});
  scene.instances.push_back({octa_id, Affine3::translation({4, 0, 0}) * turn * Affine3::scaling({1.5f, 4, 2})});
  scene.instances.push_back({octa_id, Affine3::translation({0, -4, 0}) * Affine3::scaling({-3, 2, 3})});
  scene.finalize();
  return scene;
}

// Origins in [-12, 12]^3, directions of length 0.25 to 4, times across the shutter; a
// quarter with a finite t_max, as shadow rays have.
std::vector<Ray> random_rays(uint64_t seed, int count) {
  Pcg32 rng(seed, 2);
  std::vector<Ray> rays(static_cast<size_t>(count));
  for (Ray& r : rays) {
    r.origin = uniform_in_box(rng, -12, 12);
    Vec3 d;
    do d = uniform_in_box(rng, -1, 1);
    while (!(length_squared(d) > 1e-4f && length_squared(d) <= 1));
    const float len = uniform(rng, 0.25f, 4);
    r.direction = d / length(d) * len;
    r.time = rng.next_float();
    if (rng.next_u32() % 4 == 0) r.t_max = uniform(rng, 0, 20) / len;
  }
  return rays;
}

// The ray's direction against the triangle's winding normal, both in the mesh's own space
// (where the winding defines the front however an instance mirrors it): > 0 at the back.
float back_facing(const Scene& scene, const Ray& ray, PrimitiveRef primitive, bool& culled) {
  const GeometryEntry& entry = scene.geometry_table()[primitive.geometry];
  const TriangleMesh* mesh = nullptr;
  Vec3 d = ray.direction;
  if (entry.kind == GeometryKind::Triangles) {
    mesh = &scene.meshes[entry.index];
  } else {
    mesh = &scene.meshes[scene.instances[entry.index].mesh];
    d = scene.world_to_object(entry.index).vector(d);
  }
  const uint32_t* idx = &mesh->indices[3 * size_t(primitive.primitive)];
  Vec3 p[3];
  for (int k = 0; k < 3; ++k) {
    p[k] = mesh->positions[idx[k]];
    if (!mesh->positions_end.empty()) p[k] = p[k] * (1 - ray.time) + mesh->positions_end[idx[k]] * ray.time;
  }
  culled = scene.materials[mesh->material_of(primitive.primitive)].cull_back_faces;
  const Vec3 n = cross(p[1] - p[0], p[2] - p[0]);
  return dot(d, n) / (length(d) * length(n));
}

struct Backend {
  std::string name;
  std::unique_ptr<Intersector> intersector;
};

std::vector<Backend> every_backend(const Scene& scene) {
  std::vector<Backend> backends;
  EmbreeOptions watertight;
  watertight.triangles = EmbreeOptions::Triangles::Watertight;
  backends.push_back({"embree (watertight)", make_embree_intersector(scene, watertight)});
  EmbreeOptions native;
  native.triangles = EmbreeOptions::Triangles::Embree;
  backends.push_back({"embree (native)", make_embree_intersector(scene, native)});
  backends.push_back({"naive", make_naive_intersector(scene)});
  return backends;
}

constexpr int kRays = 40000;
// Rays that graze an edge, or meet two surfaces at one t to within rounding, may go either
// way between two triangle tests.
constexpr int kMaxDisagreements = kRays / 2000;
// A hit this close to edge-on counts as neither side (the backends' own determinants and this
// test's normal round differently).
constexpr float kGrazing = 1e-5f;

TEST(BackFaceCulling, NoBackendReportsTheBackOfACulledTriangle) {
  const Scene scene = culling_scene(true);
  const std::vector<Ray> rays = random_rays(5, kRays);
  // The same rays without culling: how many met a culled back first, so that the test means
  // something.
  const Scene unculled = culling_scene(false);
  const auto plain = make_embree_intersector(unculled);
  int culled_backs = 0;
  for (const Ray& r : rays) {
    Hit hit;
    bool culled = false;
    if (!plain->intersect(r, hit)) continue;
    const float facing = back_facing(scene, r, hit.primitive, culled);
    culled_backs += culled && facing > kGrazing;
  }
  EXPECT_GT(culled_backs, kRays / 20);
  for (const Backend& backend : every_backend(scene)) {
    SCOPED_TRACE(backend.name);
    int backs = 0, front_culled = 0;
    for (const Ray& r : rays) {
      Hit hit;
      if (!backend.intersector->intersect(r, hit)) continue;
      bool culled = false;
      const float facing = back_facing(scene, r, hit.primitive, culled);
      if (!culled) continue;
      backs += facing > kGrazing;
      front_culled += facing < -kGrazing;
    }
    EXPECT_EQ(backs, 0);
    EXPECT_GT(front_culled, kRays / 20);
    std::printf("%s: %d front hits on culled triangles, none at the back; %d rays met a culled back first "
                "without culling\n",
                backend.name.c_str(), front_culled, culled_backs);
  }
}

TEST(BackFaceCulling, EmbreeAndNaiveAgreeOnCulledScenes) {
  const Scene scene = culling_scene(true);
  const std::vector<Ray> rays = random_rays(6, kRays);
  const std::vector<Backend> backends = every_backend(scene);
  const Intersector& naive = *backends.back().intersector;
  std::vector<Hit> reference(rays.size());
  std::vector<char> found(rays.size()), blocked(rays.size());
  for (size_t i = 0; i < rays.size(); ++i) {
    found[i] = naive.intersect(rays[i], reference[i]);
    blocked[i] = naive.occluded(rays[i]);
    EXPECT_EQ(found[i], blocked[i]) << "ray " << i;
  }
  for (size_t b = 0; b + 1 < backends.size(); ++b) {
    const Intersector& embree = *backends[b].intersector;
    SCOPED_TRACE(backends[b].name);
    int closest = 0, occlusion = 0, packet_closest = 0, packet_occlusion = 0;
    for (size_t start = 0; start < rays.size(); start += Intersector::kPacketSize) {
      // Packets of 16 neighbours in the list: incoherent, but every lane must still find
      // what the single-ray query finds.
      const int count = Intersector::kPacketSize;
      Hit hits[Intersector::kPacketSize];
      bool packet_found[Intersector::kPacketSize], packet_blocked[Intersector::kPacketSize];
      embree.intersect_packet(&rays[start], count, hits, packet_found);
      embree.occluded_packet(&rays[start], count, packet_blocked);
      for (int k = 0; k < count; ++k) {
        const size_t i = start + size_t(k);
        Hit hit;
        const bool f = embree.intersect(rays[i], hit);
        const bool o = embree.occluded(rays[i]);
        closest += f != bool(found[i]) || (f && !(hit.primitive == reference[i].primitive));
        occlusion += o != bool(blocked[i]);
        packet_closest += packet_found[k] != f || (f && !(hits[k].primitive == hit.primitive));
        packet_occlusion += packet_blocked[k] != o;
      }
    }
    std::printf("%s against naive: %d of %d closest hits and %d occlusions disagree\n", backends[b].name.c_str(),
                closest, kRays, occlusion);
    EXPECT_LE(closest, kMaxDisagreements);
    EXPECT_LE(occlusion, kMaxDisagreements);
    EXPECT_EQ(packet_closest, 0);
    EXPECT_EQ(packet_occlusion, 0);
  }
}

// One culled quad in the plane z = 0, wound to face +z, alone or placed by a mirror in z;
// the mirror leaves its vertices where they are and turns its front to −z, as glTF's
// reversed winding under a negative determinant asks.
Scene quad_scene(bool mirrored) {
  Scene scene;
  scene.materials.resize(1);
  scene.materials[0].cull_back_faces = true;
  TriangleMesh quad;
  quad.positions = {{-1, -1, 0}, {1, -1, 0}, {1, 1, 0}, {-1, 1, 0}};
  quad.indices = {0, 1, 2, 0, 2, 3};
  scene.meshes.push_back(quad);
  if (mirrored) scene.instances.push_back({0, Affine3::scaling({1, 1, -1})});
  scene.finalize();
  return scene;
}

TEST(BackFaceCulling, CameraAndShadowRaysPassTheBackAndStopAtTheFront) {
  for (const bool mirrored : {false, true}) {
    SCOPED_TRACE(mirrored ? "mirrored instance" : "mesh");
    const Scene scene = quad_scene(mirrored);
    for (const Backend& backend : every_backend(scene)) {
      SCOPED_TRACE(backend.name);
      for (const float side : {1.0f, -1.0f}) {
        const bool front = (side > 0) != mirrored;
        // A 4 × 4 block of rays from one side towards the quad, as camera rays, and as
        // shadow rays towards a light beyond it.
        Ray rays[Intersector::kPacketSize];
        for (int k = 0; k < Intersector::kPacketSize; ++k) {
          rays[k].origin = {0, 0, 3 * side};
          rays[k].direction = Vec3(-0.6f + 0.4f * float(k % 4), -0.6f + 0.4f * float(k / 4), 0) - rays[k].origin;
        }
        Hit hits[Intersector::kPacketSize];
        bool found[Intersector::kPacketSize], blocked[Intersector::kPacketSize];
        backend.intersector->intersect_packet(rays, Intersector::kPacketSize, hits, found);
        for (Ray& r : rays) r.t_max = 2;  // the light, twice as far as the quad
        backend.intersector->occluded_packet(rays, Intersector::kPacketSize, blocked);
        for (int k = 0; k < Intersector::kPacketSize; ++k) {
          Hit hit;
          EXPECT_EQ(backend.intersector->intersect(rays[k], hit), front) << "side " << side << ", ray " << k;
          EXPECT_EQ(backend.intersector->occluded(rays[k]), front) << "side " << side << ", ray " << k;
          EXPECT_EQ(found[k], front) << "side " << side << ", packet ray " << k;
          EXPECT_EQ(blocked[k], front) << "side " << side << ", packet ray " << k;
          if (front) {
            EXPECT_NEAR(hit.t, 1.0f, 1e-5f);
          }
        }
      }
    }
  }
}

}  // namespace
}  // namespace durer
