// The prism caustic (assets/scenes/prism_caustic.json): a thin SF11 prism under a slit of
// light throws a rainbow on a diffuse wall, reached by the path integrator only through BSDF
// samples from the wall that refract twice and hit the light. The test checks the physics: at
// 650 nm and at 450 nm the light lands on the wall where Snell's law, with the glass's own
// index at each wavelength, sends the ray from the slit's centre through the middle of the
// prism's near face; red and blue fall apart by the distance the two indices predict, blue
// deviated more. The same scene without dispersion puts them together.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <optional>
#include <string>
#include <vector>

#include <tbb/parallel_for.h>

#include "apps/render_assembly.h"
#include "io/scene_loader.h"
#include "shading/integrators.h"
#include "shading/path_integrator.h"

namespace durer {
namespace {

const std::string kScene = std::string(DURER_SOURCE_DIR) + "/assets/scenes/prism_caustic.json";
const int kSamples = std::getenv("PRISM_SAMPLES") ? std::atoi(std::getenv("PRISM_SAMPLES")) : 20000;  // per wall point

struct V2 {
  double x = 0, y = 0;
};
V2 operator+(V2 a, V2 b) { return {a.x + b.x, a.y + b.y}; }
V2 operator-(V2 a, V2 b) { return {a.x - b.x, a.y - b.y}; }
V2 operator*(V2 a, double s) { return {a.x * s, a.y * s}; }
double dot(V2 a, V2 b) { return a.x * b.x + a.y * b.y; }
V2 unit(V2 a) { return a * (1.0 / std::sqrt(dot(a, a))); }
V2 flat(const Vec3& p) { return {p.x, p.y}; }

// Snell's law in vector form (n1 sin i = n2 sin t): d refracted at a surface of unit normal
// `n` facing the incoming side, eta = n1 / n2; nothing on total internal reflection.
std::optional<V2> refract(V2 d, V2 n, double eta) {
  const double cos_i = -dot(d, n);
  const double sin2_t = eta * eta * (1 - cos_i * cos_i);
  if (sin2_t > 1) return std::nullopt;
  return d * eta + n * (eta * cos_i - std::sqrt(1 - sin2_t));
}

// The scene in the plane z = 0, in which the slit's centre lies and along whose normal the
// prism is extruded: the slit's centre, the prism's corners, the wall's centre, axis, normal.
struct Layout {
  V2 slit, prism[3], wall_centre, wall_axis, wall_normal;
  double wall_half_width = 0;
};
Layout layout_of(const Scene& scene) {
  Layout l;
  const AreaLight& slit = scene.area_lights.at(0);
  l.slit = flat(slit.center + (slit.edge_u + slit.edge_v) * 0.5f);
  for (const TriangleMesh& m : scene.meshes) {
    if (m.name == "prism") {
      int k = 0;
      for (const Vec3& p : m.positions)
        if (p.z < 0 && k < 3) l.prism[k++] = flat(p);
    } else if (m.name == "wall") {
      const V2 a = flat(m.positions[0]), b = flat(m.positions[1]);  // the wall's bottom edge
      l.wall_centre = (a + b) * 0.5;
      l.wall_axis = unit(b - a);
      l.wall_normal = {-l.wall_axis.y, l.wall_axis.x};
      l.wall_half_width = 0.5 * std::sqrt(dot(b - a, b - a));
    }
  }
  return l;
}
// The ray from the slit's centre through the middle of face `entry`, refracted in and out by
// Snell's law: where it lands along the wall's axis, if it crosses the prism and meets the wall.
std::optional<double> landing(const Layout& l, int entry, double n, double* beam_width = nullptr) {
  const V2 centroid = (l.prism[0] + l.prism[1] + l.prism[2]) * (1.0 / 3);
  auto outward = [&](int i) {
    const V2 e = l.prism[(i + 1) % 3] - l.prism[i];
    const V2 normal = unit(V2{-e.y, e.x});
    return dot(normal, l.prism[i] - centroid) > 0 ? normal : normal * -1.0;
  };
  const V2 m1 = (l.prism[entry] + l.prism[(entry + 1) % 3]) * 0.5;
  const V2 face = l.prism[(entry + 1) % 3] - l.prism[entry];
  if (beam_width) *beam_width = std::sqrt(dot(face, face)) * std::fabs(dot(unit(m1 - l.slit), outward(entry)));
  const std::optional<V2> inside = refract(unit(m1 - l.slit), outward(entry), 1.0 / n);
  if (!inside) return std::nullopt;
  const V2 d = unit(*inside);
  // The exit: the nearest other face the ray meets.
  double t_exit = 1e30;
  int exit_face = -1;
  for (int i = 0; i < 3; ++i) {
    if (i == entry) continue;
    const V2 a = l.prism[i], e = l.prism[(i + 1) % 3] - a;
    const double denom = d.x * e.y - d.y * e.x;
    if (std::fabs(denom) < 1e-12) continue;
    const V2 w = a - m1;
    const double t = (w.x * e.y - w.y * e.x) / denom, s = (w.x * d.y - w.y * d.x) / denom;
    if (t > 1e-9 && s >= 0 && s <= 1 && t < t_exit) t_exit = t, exit_face = i;
  }
  if (exit_face < 0) return std::nullopt;
  const V2 m2 = m1 + d * t_exit;
  const std::optional<V2> out = refract(d, outward(exit_face) * -1.0, n);
  if (!out) return std::nullopt;  // total internal reflection
  const V2 o = unit(*out);
  const double t_wall = dot(l.wall_centre - m2, l.wall_normal) / dot(o, l.wall_normal);
  if (!(t_wall > 0)) return std::nullopt;
  const double s = dot(m2 + o * t_wall - l.wall_centre, l.wall_axis);
  if (std::fabs(s) > l.wall_half_width) return std::nullopt;
  return s;
}
// The landing of the one face whose central ray reaches the wall (the slit faces two of the
// prism's faces at about the same angle; through the other the ray leaves away from the wall).
double predicted_position(const Layout& l, double n, double* beam_width = nullptr) {
  std::optional<double> found;
  int faces = 0;
  for (int entry = 0; entry < 3; ++entry) {
    double width = 0;
    if (const std::optional<double> s = landing(l, entry, n, &width)) {
      found = s, ++faces;
      if (beam_width) *beam_width = width;
    }
  }
  EXPECT_EQ(faces, 1) << "faces whose central ray reaches the wall at n = " << n;
  return found.value_or(0.0);
}

// The centroid, along the wall's axis at z = 0, of the wall's luminance lit by the hero
// wavelength `lambda` alone: rays from the camera's eye to points of the wall, traced by the
// spectral path integrator with the hero fixed at lambda, the wall lit by the slit alone.
double measured_position(Scene scene, const Layout& l, float lambda, int samples_per_point) {
  // Without the scene's dim fill light (its constant environment): the slit's light alone.
  scene.environment = Environment{};
  // The slit cut down to its middle, z in [-0.25, 0.25], 7 degrees either way as seen from the
  // wall: a ray that climbs through a prism meets a larger effective index (Bravais: n' =
  // sqrt(n^2 - sin^2 e) / cos e at elevation e) and is bent further, so the whole slit's
  // 37 degrees would smear each band towards more deviation than the plane's Snell's law says.
  AreaLight& slit = scene.area_lights.at(0);
  const float height = length(slit.edge_v);
  slit.center = slit.center + slit.edge_v * (0.5f - 0.25f / height);
  slit.edge_v = slit.edge_v * (0.5f / height);
  const auto backend = make_backend(scene, BackendChoice{});
  const SpectralPathIntegrator integrator(scene, *backend, PathOptions::from(scene.settings));
  constexpr int kPoints = 64;
  constexpr double kHalfWidth = 0.28;
  std::vector<double> sums(kPoints, 0.0);
  tbb::parallel_for(0, kPoints, [&](int k) {
    const double s = -kHalfWidth + (k + 0.5) * 2 * kHalfWidth / kPoints;
    const V2 p = l.wall_centre + l.wall_axis * s;
    Ray ray;
    ray.origin = scene.camera.from;
    ray.direction = Vec3(float(p.x), float(p.y), 0.0f) - scene.camera.from;
    double sum = 0;
    for (int i = 0; i < samples_per_point; ++i) {
      SampleContext context;
      context.rng = Pcg32::for_sample(uint64_t(lambda), uint64_t(k), uint64_t(i));
      context.wavelength_u = (lambda - kLambdaMin) / (kLambdaMax - kLambdaMin);
      sum += luminance(integrator.radiance(ray, context));
    }
    sums[size_t(k)] = sum;
  });
  double weight = 0, moment = 0;
  for (int k = 0; k < kPoints; ++k) {
    const double s = -kHalfWidth + (k + 0.5) * 2 * kHalfWidth / kPoints;
    weight += sums[size_t(k)];
    moment += sums[size_t(k)] * s;
  }
  EXPECT_GT(weight, 0) << "no light reached the wall at " << lambda << " nm";
  return moment / weight;
}

TEST(PrismCaustic, the_scene_renders_spectrally_by_itself) {
  const Scene scene = load_scene(kScene);
  EXPECT_EQ(scene.settings.integrator, IntegratorKind::Path);
  EXPECT_TRUE(renders_spectrally(scene, scene.settings)) << "--spectral auto switches on for a dispersive glass";
}

TEST(PrismCaustic, red_and_blue_fall_where_snells_law_with_the_glass_index_puts_them) {
  const Scene scene = load_scene(kScene);
  const Layout l = layout_of(scene);
  const Material* glass = nullptr;
  for (const Material& m : scene.materials)
    if (m.is_dispersive()) glass = &m;
  ASSERT_NE(glass, nullptr);
  const double n_red = glass->dispersion.ior(650.0, glass->ior), n_blue = glass->dispersion.ior(450.0, glass->ior);
  double beam = 0;  // the width of the beam the slit's centre sends through the near face
  const double red = predicted_position(l, n_red, &beam), blue = predicted_position(l, n_blue);
  const double red_seen = measured_position(scene, l, 650.0f, kSamples);
  const double blue_seen = measured_position(scene, l, 450.0f, kSamples);
  const double separation = blue - red, seen = blue_seen - red_seen;
  ::testing::Test::RecordProperty("n_650", std::to_string(n_red));
  ::testing::Test::RecordProperty("n_450", std::to_string(n_blue));
  ::testing::Test::RecordProperty("predicted_separation", std::to_string(separation));
  ::testing::Test::RecordProperty("measured_separation", std::to_string(seen));
  ::testing::Test::RecordProperty("red_offset", std::to_string(red_seen - red));
  ::testing::Test::RecordProperty("blue_offset", std::to_string(blue_seen - blue));
  ::testing::Test::RecordProperty("beam_width", std::to_string(beam));
  // The separation within 10% of Snell's. Each end within half the beam's width of its central
  // ray: the band is lit through the whole face, and its centroid need not be the ray through
  // the face's middle (both ends sit about 0.02 to the side of more deviation, alike, which the
  // separation does not see).
  EXPECT_NEAR(seen, separation, 0.10 * std::fabs(separation)) << "red " << red_seen << ", blue " << blue_seen;
  EXPECT_NEAR(red_seen, red, 0.5 * beam);
  EXPECT_NEAR(blue_seen, blue, 0.5 * beam);
}

TEST(PrismCaustic, without_dispersion_red_and_blue_land_together) {
  Scene scene = load_scene(kScene);
  for (Material& m : scene.materials) m.dispersion = Dispersion{};
  const Layout l = layout_of(scene);
  const double red_seen = measured_position(scene, l, 650.0f, kSamples);
  const double blue_seen = measured_position(scene, l, 450.0f, kSamples);
  const Scene dispersive = load_scene(kScene);
  const Material* glass = nullptr;
  for (const Material& m : dispersive.materials)
    if (m.is_dispersive()) glass = &m;
  ASSERT_NE(glass, nullptr);
  const double separation = predicted_position(l, glass->dispersion.ior(450.0, glass->ior)) -
                            predicted_position(l, glass->dispersion.ior(650.0, glass->ior));
  // What the test above tells apart: here the two centroids agree to a tenth of it, and the
  // separation test above would fail.
  EXPECT_LT(std::fabs(blue_seen - red_seen), 0.1 * std::fabs(separation));
  ::testing::Test::RecordProperty("separation_without_dispersion", std::to_string(blue_seen - red_seen));
}

}  // namespace
}  // namespace durer
