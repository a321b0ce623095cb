// Dispersion and absorption against the numbers optics predicts: Schott's indices of BK7,
// Snell's deviation through a prism, Beer–Lambert through a slab with its internal
// reflections, a white furnace, and spectral rendering agreeing with RGB where nothing
// disperses.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "renderer/camera.h"
#include "renderer/embree/embree_intersector.h"
#include "renderer/intersector.h"
#include "renderer/sample_loop.h"
#include "renderer/threading.h"
#include "renderer/dispersion.h"
#include "shading/optics.h"
#include "shading/integrators.h"
#include "shading/whitted_integrator.h"
#include "shading/spectrum.h"

namespace durer {
namespace {

constexpr double kPi = 3.14159265358979323846;

Dispersion bk7() {
  Dispersion d;
  EXPECT_TRUE(builtin_sellmeier("BK7", d));
  return d;
}

TEST(Sellmeier, reproduces_schott_bk7_indices_to_five_decimals) {
  const Dispersion d = bk7();
  std::printf("BK7 Sellmeier: n_F %.6f  n_d %.6f  n_C %.6f  n(400) %.6f  n(700) %.6f\n", d.ior(kLineF, 0),
              d.ior(kLineD, 0), d.ior(kLineC, 0), d.ior(400, 0), d.ior(700, 0));
  EXPECT_NEAR(d.ior(kLineF, 0), 1.52238, 5e-6);
  EXPECT_NEAR(d.ior(kLineD, 0), 1.51680, 5e-6);
  EXPECT_NEAR(d.ior(kLineC, 0), 1.51432, 5e-6);
  EXPECT_NEAR(d.ior(400, 0), 1.53085, 5e-6);
  EXPECT_NEAR(d.ior(700, 0), 1.51306, 5e-6);
}

TEST(Sellmeier, builtin_fused_silica_and_flint_have_their_d_line_indices) {
  Dispersion silica, flint;
  ASSERT_TRUE(builtin_sellmeier("fused-silica", silica));
  ASSERT_TRUE(builtin_sellmeier("SF11", flint));
  EXPECT_NEAR(silica.ior(kLineD, 0), 1.45846, 5e-5);
  EXPECT_NEAR(flint.ior(kLineD, 0), 1.78472, 5e-5);  // Schott SF11 n_d
  EXPECT_FALSE(builtin_sellmeier("unobtainium", flint));
}

TEST(AbbeNumber, khr_formula_gives_bk7_line_indices) {
  std::printf("KHR Abbe (n_d 1.5168, V_d 64.17): n_F %.5f  n_d %.5f  n_C %.5f\n", abbe_ior(1.5168, 64.17, kLineF),
              abbe_ior(1.5168, 64.17, kLineD), abbe_ior(1.5168, 64.17, kLineC));
  EXPECT_NEAR(abbe_ior(1.5168, 64.17, kLineF), 1.52243, 5e-6);
  EXPECT_NEAR(abbe_ior(1.5168, 64.17, kLineD), 1.51680, 5e-6);
  EXPECT_NEAR(abbe_ior(1.5168, 64.17, kLineC), 1.51438, 5e-6);
}

// A ray through a 60° prism (2D, in the xy plane) with the renderer's refract(), at the index
// the integrator uses for the wavelength; the deviation against Snell's law worked by hand:
// θ2 = asin(sin θ1 / n), θ3 = A − θ2, θ4 = asin(n sin θ3), δ = θ1 + θ4 − A.
TEST(Prism, bk7_deviation_matches_snell_at_f_d_c_lines) {
  const Dispersion glass = bk7();
  const double apex = 60.0 * kPi / 180.0, theta1 = 50.0 * kPi / 180.0;
  // Face normals (outward), the faces meeting at the apex on +y: left face tilted by A/2.
  const Vec3 n1(float(-std::cos(apex / 2)), float(std::sin(apex / 2)), 0);
  const Vec3 n2(float(std::cos(apex / 2)), float(std::sin(apex / 2)), 0);
  // Incident direction at θ1 to the inward normal −n1, turned towards the apex.
  const double phi1 = std::atan2(-n1.y, -n1.x) + theta1;
  const Vec3 d_in(float(std::cos(phi1)), float(std::sin(phi1)), 0);
  for (double lambda : {kLineF, kLineD, kLineC}) {
    const float n = float(glass.ior(lambda, 0));
    Vec3 inside, out;
    ASSERT_TRUE(refract(d_in, n1, 1.0f / n, inside));
    ASSERT_TRUE(refract(normalize(inside), -n2, n, out));
    const double traced = std::acos(std::clamp(double(dot(d_in, normalize(out))), -1.0, 1.0)) * 180.0 / kPi;
    const double t2 = std::asin(std::sin(theta1) / n), t3 = apex - t2, t4 = std::asin(n * std::sin(t3));
    const double snell = (theta1 + t4 - apex) * 180.0 / kPi;
    std::printf("prism BK7 60 deg, incidence 50 deg: lambda %.2f nm  n %.5f  deviation traced %.4f deg, Snell %.4f deg\n",
                lambda, n, traced, snell);
    EXPECT_NEAR(traced, snell, 0.05);
  }
}

// --- Scenes built in code ---------------------------------------------------------------

TriangleMesh quad_facing_up(float z, float half, uint32_t material) {
  TriangleMesh m;
  m.positions = {{-half, -half, z}, {half, -half, z}, {half, half, z}, {-half, half, z}};
  m.indices = {0, 1, 2, 0, 2, 3};
  m.material = material;
  return m;
}

// A closed box, outward-facing triangles.
TriangleMesh box(const Vec3& lo, const Vec3& hi, uint32_t material) {
  TriangleMesh m;
  for (int i = 0; i < 8; ++i) m.positions.push_back({i & 1 ? hi.x : lo.x, i & 2 ? hi.y : lo.y, i & 4 ? hi.z : lo.z});
  const uint32_t faces[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  const Vec3 centre = (lo + hi) * 0.5f;
  for (const auto& f : faces) {
    const uint32_t tris[2][3] = {{f[0], f[1], f[2]}, {f[0], f[2], f[3]}};
    for (const auto& t : tris) {
      const Vec3 p0 = m.positions[t[0]], p1 = m.positions[t[1]], p2 = m.positions[t[2]];
      const bool outward = dot(cross(p1 - p0, p2 - p0), (p0 + p1 + p2) / 3.0f - centre) > 0;
      m.indices.insert(m.indices.end(), {t[0], outward ? t[1] : t[2], outward ? t[2] : t[1]});
    }
  }
  m.material = material;
  return m;
}

Material glass(float ior, const Rgb& sigma) {
  Material m;
  m.kd = 0;
  m.transmittance = 1;
  m.ior = ior;
  m.absorption = sigma;
  return m;
}

Material emitter(const Rgb& radiance) {
  Material m;
  m.kd = 0;
  m.emission = radiance;
  return m;
}

// A slab z in [−d/2, d/2] over an emitting plane of radiance 1 at z = −5, seen from z = 5
// straight down; black background, so only light through the slab reaches the camera.
Scene slab_scene(float thickness, const Rgb& sigma) {
  Scene scene;
  scene.materials = {glass(1.5f, sigma), emitter(Rgb(1.0f))};
  scene.meshes.push_back(box({-10, -10, -thickness / 2}, {10, 10, thickness / 2}, 0));
  scene.meshes.push_back(quad_facing_up(-5.0f, 20.0f, 1));
  scene.settings.max_depth = 16;
  scene.settings.min_contribution = 1e-7f;
  scene.finalize();
  return scene;
}

Ray down_the_axis() {
  Ray r;
  r.origin = {0.01f, 0.02f, 5.0f};
  r.direction = {0, 0, -1};
  return r;
}

// Every internal reflection (the geometric series): T = (1−R)² e^(−σd) / (1 − R² e^(−2σd)).
// The settings above keep every term above 1e-7 of the pixel, so the series is complete to
// far better than the 0.5% tolerance.
TEST(Absorption, slab_transmission_follows_beer_lambert_with_internal_reflections) {
  const float d = 0.5f;
  const Rgb sigma(0.2f, 1.0f, 3.0f);
  const Scene scene = slab_scene(d, sigma);
  TracingThreads threads(1);
  const auto intersector = make_embree_intersector(scene);
  const WhittedIntegrator integrator(scene, *intersector, WhittedOptions::from(scene.settings));
  SampleContext context;
  const Rgb got = integrator.radiance(down_the_axis(), context);
  const double r = 0.04;  // ((n−1)/(n+1))², normal incidence
  const float s[3] = {sigma.x, sigma.y, sigma.z};
  const float g[3] = {got.x, got.y, got.z};
  for (int c = 0; c < 3; ++c) {
    const double a = std::exp(-double(s[c]) * d);
    const double want = (1 - r) * (1 - r) * a / (1 - r * r * a * a);
    std::printf("slab d=%.2f sigma=%.2f: traced %.6f  formula (multiple reflections) %.6f  error %.4f%%\n", d, s[c],
                g[c], want, 100.0 * (g[c] - want) / want);
    EXPECT_NEAR(g[c], want, 0.005 * want);
  }
}

TEST(Absorption, spectral_slab_transmission_follows_beer_lambert_for_grey_sigma) {
  // A grey σ is flat over wavelength, so every wavelength sees e^(−σd): the spectral estimate
  // must match the formula (here without noise, as every lane carries the same value).
  const float d = 0.5f, sigma = 1.0f;
  const Scene scene = slab_scene(d, Rgb(sigma));
  TracingThreads threads(1);
  const auto intersector = make_embree_intersector(scene);
  const SpectralWhittedIntegrator integrator(scene, *intersector, WhittedOptions::from(scene.settings));
  SampleContext context;
  const SampledSpectrum l = integrator.spectral_radiance(down_the_axis(), SampledWavelengths::sample(0.3f), context);
  const double a = std::exp(-double(sigma) * d), r = 0.04;
  const double want = (1 - r) * (1 - r) * a / (1 - r * r * a * a);
  for (int i = 0; i < kSpectrumLanes; ++i) {
    const float lambda = SampledWavelengths::sample(0.3f).lambda[size_t(i)];
    const double emitted = RgbToSpectrum::instance().white_illuminant(lambda);
    EXPECT_NEAR(l[i] / emitted, want, 0.005 * want);
  }
}

// The mean colour along a ray over `samples` hero wavelengths stratified over the range.
Rgb stratified_mean(const SpectralWhittedIntegrator& integrator, const Ray& ray, int samples) {
  Rgb sum(0.0f);
  for (int i = 0; i < samples; ++i) {
    SampleContext context;
    context.rng = Pcg32::for_sample(7, uint64_t(i), 0);
    const SampledWavelengths wl = SampledWavelengths::sample((float(i) + 0.5f) / float(samples));
    sum += spectrum_to_rgb(integrator.spectral_radiance(ray, wl, context), wl);
  }
  return sum / float(samples);
}

TEST(Absorption, white_through_non_dispersive_slab_stays_neutral) {
  const Scene scene = slab_scene(0.5f, Rgb(0.0f));
  TracingThreads threads(1);
  const auto intersector = make_embree_intersector(scene);
  const WhittedIntegrator rgb(scene, *intersector, WhittedOptions::from(scene.settings));
  const SpectralWhittedIntegrator spectral(scene, *intersector, WhittedOptions::from(scene.settings));
  SampleContext context;
  const Rgb a = rgb.radiance(down_the_axis(), context);
  EXPECT_FLOAT_EQ(a.x, a.y);
  EXPECT_FLOAT_EQ(a.y, a.z);
  const Rgb b = stratified_mean(spectral, down_the_axis(), 1024);
  std::printf("white through a clear slab: RGB (%.5f %.5f %.5f), spectral (%.5f %.5f %.5f)\n", a.x, a.y, a.z, b.x,
              b.y, b.z);
  EXPECT_NEAR(b.x, a.x, 0.01f * a.x);
  EXPECT_NEAR(b.y, a.y, 0.01f * a.y);
  EXPECT_NEAR(b.z, a.z, 0.01f * a.z);
}

TEST(Absorption, nested_glass_absorbs_with_the_innermost_medium) {
  // A clear slab (σ = 0) containing an absorbing core of thickness 0.2 (σ = 2, same index so
  // its faces neither reflect nor bend): only the core's 0.2 absorbs.
  Scene scene;
  scene.materials = {glass(1.5f, Rgb(0.0f)), glass(1.5f, Rgb(2.0f)), emitter(Rgb(1.0f))};
  scene.meshes.push_back(box({-10, -10, -0.5f}, {10, 10, 0.5f}, 0));
  scene.meshes.push_back(box({-9, -9, -0.1f}, {9, 9, 0.1f}, 1));
  scene.meshes.push_back(quad_facing_up(-5.0f, 20.0f, 2));
  scene.settings.max_depth = 24;
  scene.settings.min_contribution = 1e-7f;
  scene.finalize();
  TracingThreads threads(1);
  const auto intersector = make_embree_intersector(scene);
  const WhittedIntegrator integrator(scene, *intersector, WhittedOptions::from(scene.settings));
  SampleContext context;
  const Rgb got = integrator.radiance(down_the_axis(), context);
  const double a = std::exp(-2.0 * 0.2), r = 0.04;
  const double want = (1 - r) * (1 - r) * a / (1 - r * r * a * a);
  std::printf("nested: traced %.6f, formula %.6f\n", got.x, want);
  EXPECT_NEAR(got.x, want, 0.005 * want);
}

// --- Spectral furnace -------------------------------------------------------------------

TEST(SpectralFurnace, dispersive_sphere_before_white_background_returns_the_background) {
  // No lights, no absorption: at every interface Fresnel splits the weight into reflection
  // and refraction summing to 1, so every ray returns the background's radiance, less what the
  // depth limit (32) and the pruning threshold (1e-6 per branch) cut off, well under 0.5%.
  Scene scene;
  Material m = glass(1.5f, Rgb(0.0f));
  builtin_sellmeier("SF11", m.dispersion);
  m.ior = float(m.dispersion.ior(kLineD, 0));
  scene.materials = {m};
  Sphere s;
  s.center = {0, 0, 0};
  s.radius = 1;
  s.material = 0;
  scene.spheres.push_back(s);
  scene.background = Rgb(1.0f);
  scene.settings.max_depth = 32;
  scene.settings.min_contribution = 1e-6f;
  scene.finalize();
  ASSERT_TRUE(scene_needs_wavelengths(scene));
  TracingThreads threads(1);
  const auto intersector = make_embree_intersector(scene);
  const SpectralWhittedIntegrator integrator(scene, *intersector, WhittedOptions::from(scene.settings));
  for (float offset : {0.0f, 0.5f, 0.9f}) {
    Ray ray;
    ray.origin = {offset, 0.013f, 5.0f};
    ray.direction = {0, 0, -1};
    const Rgb got = stratified_mean(integrator, ray, 2048);
    std::printf("furnace, SF11 sphere, ray offset %.1f: (%.4f %.4f %.4f)\n", offset, got.x, got.y, got.z);
    EXPECT_NEAR(got.x, 1.0f, 0.005f);
    EXPECT_NEAR(got.y, 1.0f, 0.005f);
    EXPECT_NEAR(got.z, 1.0f, 0.005f);
  }
}

TEST(SpectralMode, auto_turns_on_for_a_thin_film_as_for_dispersion) {
  // A thin film's reflectance oscillates with wavelength (Belcour & Barla 2017): the spectral
  // path evaluates it exactly, so `auto` must choose it, and must not for the same material
  // without a film.
  Scene scene;
  Material m;
  m.model = MaterialModel::Gltf;
  m.from_pbr = true;
  m.layers.factors.iridescence = 1.0f;
  m.layers.factors.iridescence_thickness = 400.0f;
  scene.materials = {m};
  RenderSettings settings;
  settings.spectral = SpectralMode::Auto;
  EXPECT_TRUE(scene_needs_wavelengths(scene));
  EXPECT_TRUE(renders_spectrally(scene, settings));
  settings.spectral = SpectralMode::Off;
  EXPECT_FALSE(renders_spectrally(scene, settings));
  settings.spectral = SpectralMode::Auto;
  scene.materials[0].layers.factors.iridescence = 0.0f;
  EXPECT_FALSE(scene_needs_wavelengths(scene));
  EXPECT_FALSE(renders_spectrally(scene, settings));
  scene.materials[0].layers.factors.iridescence = 1.0f;
  scene.materials[0].layers.factors.iridescence_thickness = 0.0f;  // no film at all
  EXPECT_FALSE(scene_needs_wavelengths(scene));
}

// --- Spectral against RGB where nothing disperses ----------------------------------------

TEST(SpectralMode, forced_on_a_non_dispersive_scene_gives_the_rgb_image_within_noise) {
  Scene scene;
  Material floor;
  floor.color = {0.8f, 0.3f, 0.1f};
  floor.kd = 0.8f;
  scene.materials = {floor, glass(1.5f, Rgb(0.0f))};
  scene.meshes.push_back(quad_facing_up(0.0f, 5.0f, 0));
  Sphere s;
  s.center = {0, 0, 1};
  s.radius = 0.8f;
  s.material = 1;
  scene.spheres.push_back(s);
  scene.point_lights.push_back({{2, -2, 5}, Rgb(1.0f, 0.9f, 0.8f), false});
  scene.background = {0.2f, 0.4f, 0.9f};
  scene.camera.from = {0, -5, 3};
  scene.camera.at = {0, 0, 0.8f};
  scene.camera.up = {0, 0, 1};
  scene.settings.width = scene.settings.height = 24;
  scene.settings.samples_per_pixel = 64;
  scene.finalize();
  ASSERT_FALSE(scene_needs_wavelengths(scene));
  TracingThreads threads(1);
  const auto intersector = make_embree_intersector(scene);
  const WhittedIntegrator rgb(scene, *intersector, WhittedOptions::from(scene.settings));
  const SpectralWhittedIntegrator spectral(scene, *intersector, WhittedOptions::from(scene.settings));
  RenderStats stats;
  const Film a = render_image(scene, *intersector, rgb, scene.settings, stats);
  const Film b = render_image(scene, *intersector, spectral, scene.settings, stats);
  RenderSettings other_seed = scene.settings;
  other_seed.seed = 12345;
  const Film c = render_image(scene, *intersector, spectral, other_seed, stats);
  // "Within noise": the spectral image differs from the RGB one no more than from another
  // spectral image with other random numbers (for an unbiased estimate the first difference
  // holds one image's noise, the second two).
  Rgb mean_a(0.0f), mean_b(0.0f);
  double rgb_vs_spectral = 0, spectral_vs_spectral = 0;
  for (size_t i = 0; i < a.pixels().size(); ++i) {
    mean_a += a.pixels()[i];
    mean_b += b.pixels()[i];
    rgb_vs_spectral += max_abs_component(a.pixels()[i] - b.pixels()[i]);
    spectral_vs_spectral += max_abs_component(c.pixels()[i] - b.pixels()[i]);
  }
  const float count = float(a.pixels().size());
  mean_a = mean_a / count, mean_b = mean_b / count;
  std::printf("RGB mean (%.4f %.4f %.4f), spectral mean (%.4f %.4f %.4f); mean |difference| per pixel: RGB vs "
              "spectral %.4f, spectral vs spectral (other seed) %.4f\n",
              mean_a.x, mean_a.y, mean_a.z, mean_b.x, mean_b.y, mean_b.z, rgb_vs_spectral / count,
              spectral_vs_spectral / count);
  EXPECT_NEAR(mean_b.x, mean_a.x, 0.01f * mean_a.x + 0.002f);
  EXPECT_NEAR(mean_b.y, mean_a.y, 0.01f * mean_a.y + 0.002f);
  EXPECT_NEAR(mean_b.z, mean_a.z, 0.01f * mean_a.z + 0.002f);
  EXPECT_LT(rgb_vs_spectral, spectral_vs_spectral);
}

TEST(SpectralMode, auto_turns_on_only_for_dispersive_scenes) {
  Scene scene;
  scene.materials = {glass(1.5f, Rgb(0.0f))};
  EXPECT_FALSE(renders_spectrally(scene, scene.settings));
  scene.materials[0].dispersion.kind = Dispersion::Kind::Abbe;
  scene.materials[0].dispersion.abbe = 30;
  EXPECT_TRUE(renders_spectrally(scene, scene.settings));
  scene.settings.spectral = SpectralMode::Off;
  EXPECT_FALSE(renders_spectrally(scene, scene.settings));
}

// --- RGB → spectrum → RGB -----------------------------------------------------------------

TEST(RgbToSpectrum, round_trip_error_on_a_set_of_colours) {
  const Rgb colours[] = {{1, 1, 1}, {0.5f, 0.5f, 0.5f}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 1, 0}, {0, 1, 1},
                         {1, 0, 1}, {0.8f, 0.3f, 0.1f}, {0.2f, 0.4f, 0.9f}, {0.12f, 0.6f, 0.12f}, {0.75f, 0.1f, 0.08f}};
  const RgbToSpectrum& up = RgbToSpectrum::instance();
  double worst_quadrature = 0, worst_mc = 0;
  for (const Rgb& c : colours) {
    auto spectrum = [](float l, const void* p) {
      const Rgb& rgb = *static_cast<const Rgb*>(p);
      return RgbToSpectrum::instance().reflectance_at(rgb, l) * RgbToSpectrum::instance().white_illuminant(l);
    };
    const Rgb q = integrate_to_rgb(spectrum, &c);
    // The renderer's own estimator: hero wavelengths, 4096 stratified hero positions.
    Rgb mc(0.0f);
    const int n = 4096;
    for (int i = 0; i < n; ++i) {
      const SampledWavelengths wl = SampledWavelengths::sample((float(i) + 0.5f) / float(n));
      mc += spectrum_to_rgb(up.illuminant(c, wl), wl);
    }
    mc = mc / float(n);
    float lowest = 1e9f;
    for (float l = kLambdaMin; l <= kLambdaMax; l += 1.0f) lowest = std::min(lowest, up.reflectance_at(c, l));
    const double eq = max_abs_component(q - c), em = max_abs_component(mc - c);
    worst_quadrature = std::max(worst_quadrature, eq), worst_mc = std::max(worst_mc, em);
    std::printf("rgb (%.2f %.2f %.2f) -> spectrum (min reflectance %+.3f) -> (%.4f %.4f %.4f) quadrature, "
                "(%.4f %.4f %.4f) hero MC; max error %.2e / %.2e\n",
                c.x, c.y, c.z, lowest, q.x, q.y, q.z, mc.x, mc.y, mc.z, eq, em);
  }
  std::printf("round trip, worst error: %.2e (1 nm quadrature), %.2e (hero-wavelength estimate)\n", worst_quadrature,
              worst_mc);
  EXPECT_LT(worst_quadrature, 1e-3);
  EXPECT_LT(worst_mc, 1e-2);
  // White reflectance is 1 at every wavelength.
  for (float l : {380.0f, 500.0f, 700.0f}) EXPECT_NEAR(up.reflectance_at(Rgb(1.0f), l), 1.0f, 1e-4f);
}

}  // namespace
}  // namespace durer
