// Anti-aliasing: uniform patterns, Whitted's adaptive supersampling, variance-driven
// sampling, the reconstruction filters, and determinism for all of them.
#include <cmath>
#include <gtest/gtest.h>

#include <cstring>
#include <sstream>
#include <vector>

#include "io/nff_reader.h"
#include "io/spd_generators.h"
#include "renderer/embree/embree_intersector.h"
#include "renderer/intersector.h"
#include "renderer/sample_loop.h"
#include "renderer/threading.h"
#include "shading/whitted_integrator.h"

namespace durer {
namespace {

// A white emissive half-plane x > 0 against black: one vertical edge through the image.
Scene edge_scene() {
  Scene scene;
  Material white;
  white.kd = 0;
  white.emission = Rgb(1.0f);
  scene.materials.push_back(white);
  TriangleMesh half;
  half.positions = {{0.013f, -10, 0}, {10, -10, 0}, {10, 10, 0}, {0.013f, 10, 0}};
  half.indices = {0, 1, 2, 0, 2, 3};
  scene.meshes.push_back(half);
  scene.camera.from = {0, 0, 5};
  scene.camera.at = {0, 0, 0};
  scene.camera.up = {0, 1, 0};
  scene.camera.fov_degrees = 30;
  scene.settings.width = scene.settings.height = 32;
  scene.finalize();
  return scene;
}

Film render(const Scene& scene, int threads, RenderStats* out_stats = nullptr) {
  TracingThreads tracing(threads);
  const auto intersector = make_embree_intersector(scene);
  WhittedIntegrator integrator(scene, *intersector, WhittedOptions::from(scene.settings));
  RenderStats stats;
  Film film = render_image(scene, *intersector, integrator, scene.settings, stats);
  if (out_stats) *out_stats = stats;
  return film;
}

// The SPD sphereflake of level 2 (91 spheres) at a small size.
Scene small_balls(int width, int height, int spp) {
  std::stringstream nff;
  spd::write_spd_scene("balls", 2, nff);
  Scene scene = read_nff(nff, "balls-2");
  scene.settings.width = width;
  scene.settings.height = height;
  scene.settings.samples_per_pixel = spp;
  return scene;
}

// The exact coverage of the half-plane in pixel (x, y) of edge_scene().
double exact_coverage(const Scene& scene, int x, int y) {
  const Camera camera(scene.camera, scene.settings.width, scene.settings.height);
  float fx, fy;
  camera.project(Vec3(0.013f, 0, 0) - scene.camera.from, fx, fy);
  return std::clamp(double(x + 1) - fx, 0.0, 1.0);
}

TEST(PixelSampling, every_strategy_estimates_edge_coverage) {
  Scene scene = edge_scene();
  struct Case {
    PixelSampling sampling;
    SamplePattern pattern;
    int spp;
    double tolerance;
  };
  for (const Case& c : {Case{PixelSampling::Uniform, SamplePattern::Regular, 64, 1.0 / 8 + 1e-6},
                        Case{PixelSampling::Uniform, SamplePattern::Stratified, 64, 0.1},
                        Case{PixelSampling::Uniform, SamplePattern::Random, 256, 0.2},
                        // A (0,6)-net: within 1/64 on an edge (one elementary interval of 1 x 64).
                        Case{PixelSampling::Uniform, SamplePattern::Sobol, 64, 1.0 / 64 + 1e-6},
                        Case{PixelSampling::AdaptiveContrast, SamplePattern::Stratified, 1, 1.0 / 16 + 1e-6}}) {
    scene.settings.pixel_sampling = c.sampling;
    scene.settings.pixel_pattern = c.pattern;
    scene.settings.samples_per_pixel = c.spp;
    scene.settings.contrast_max_depth = 4;
    const Film film = render(scene, 2);
    for (int x = 0; x < 32; ++x)
      EXPECT_NEAR(film.at(x, 16).x, exact_coverage(scene, x, 16), c.tolerance)
          << pixel_sampling_name(c.sampling) << " " << sample_pattern_name(c.pattern) << " x=" << x;
  }
}

// The defining property of a (0,2)-sequence in base 2: for every m, the first 2^m points
// (and every later aligned block of 2^m) put exactly one point in each elementary interval
// [a/2^j, (a+1)/2^j) x [b/2^(m-j), (b+1)/2^(m-j)), for every j. Checked up to m = 10 for
// several digital shifts; a stratified pattern drawn per batch fails it.
TEST(PixelSampling, sobol_points_are_a_0_2_sequence_under_every_scramble) {
  for (uint64_t scramble : {uint64_t(0), pixel_scramble(0, 17), pixel_scramble(7, 123456), ~uint64_t(0)}) {
    for (int m = 0; m <= 10; ++m) {
      const uint32_t n = 1u << m;
      for (uint32_t block = 0; block < 2; ++block) {
        for (int j = 0; j <= m; ++j) {
          std::vector<int> cells(n, 0);
          for (uint32_t i = block * n; i < (block + 1) * n; ++i) {
            float u1, u2;
            sobol_02(i, scramble, u1, u2);
            ASSERT_GE(u1, 0.0f);
            ASSERT_LT(u1, 1.0f);
            ASSERT_LT(u2, 1.0f);
            const uint32_t a = uint32_t(u1 * float(1u << j)), b = uint32_t(u2 * float(1u << (m - j)));
            ++cells[(size_t(a) << (m - j)) + b];
          }
          for (uint32_t c = 0; c < n; ++c)
            ASSERT_EQ(cells[c], 1) << "m=" << m << " j=" << j << " cell " << c << " block " << block;
        }
      }
    }
  }
}

TEST(PixelSampling, adaptive_contrast_subdivides_only_at_the_edge) {
  Scene scene = edge_scene();
  scene.settings.pixel_sampling = PixelSampling::AdaptiveContrast;
  scene.settings.contrast_max_depth = 3;
  RenderStats stats;
  render(scene, 1, &stats);
  const double per_pixel = double(stats.camera_samples) / (32.0 * 32.0);
  // Flat pixels share their corners with their neighbours (about one sample each, 289 per
  // 16 x 16 tile); the one column the edge crosses goes 3 levels deep.
  EXPECT_LT(per_pixel, 2.5);
  EXPECT_GT(per_pixel, 1.0 + 1.0 / 8);
}

// Whitted's lattice: a corner is traced once for all the pixels that share it, so a flat
// image takes (w + 1)(h + 1) samples per tile of w x h pixels, whatever the depth allows.
TEST(PixelSampling, adaptive_contrast_traces_each_shared_corner_once) {
  Scene scene = edge_scene();
  scene.meshes.clear();
  scene.finalize();
  scene.settings.pixel_sampling = PixelSampling::AdaptiveContrast;
  scene.settings.contrast_max_depth = 4;
  scene.settings.width = 40;
  scene.settings.height = 24;
  scene.settings.tile_size = 16;
  RenderStats stats;
  const Film film = render(scene, 2, &stats);
  // Tiles of 16 x 16, 16 x 8, 8 x 16 and 8 x 8 pixels: (3 x 2 tiles in all).
  const uint64_t expected = 2 * (17 * 17) + 2 * (17 * 9) + (9 * 17) + (9 * 9);
  EXPECT_EQ(stats.camera_samples, expected);
  EXPECT_EQ(film.at(3, 3).x, 0.0f);
}

// The white edge differs from black by 1 in each channel: 1 by the largest channel, 3 by
// POV-Ray's sum. A threshold of 2 splits it under the sum and leaves it alone under the max.
TEST(PixelSampling, adaptive_contrast_metric_sum_is_povrays_threshold) {
  Scene scene = edge_scene();
  scene.settings.pixel_sampling = PixelSampling::AdaptiveContrast;
  scene.settings.contrast_threshold = 2.0f;
  RenderStats max_stats, sum_stats;
  scene.settings.contrast_metric = ContrastMetric::Max;
  render(scene, 1, &max_stats);
  scene.settings.contrast_metric = ContrastMetric::Sum;
  render(scene, 1, &sum_stats);
  EXPECT_EQ(max_stats.camera_samples, uint64_t(4 * 17 * 17)) << "no pixel splits";
  EXPECT_GT(sum_stats.camera_samples, max_stats.camera_samples + 32 * 8) << "the edge's column splits";
}

// A dark edge: 0.01 against black differs by 0.01 in linear radiance, under the threshold of
// 0.05, but by 0.01^(1/2.5) = 0.16 as POV-Ray's Antialias_Gamma of 2.5 sees it.
TEST(PixelSampling, adaptive_contrast_gamma_refines_dark_edges) {
  Scene scene = edge_scene();
  scene.materials[0].emission = Rgb(0.01f);
  scene.finalize();
  scene.settings.pixel_sampling = PixelSampling::AdaptiveContrast;
  scene.settings.contrast_threshold = 0.05f;
  RenderStats linear_stats, gamma_stats;
  render(scene, 1, &linear_stats);
  scene.settings.contrast_gamma = 2.5f;
  render(scene, 1, &gamma_stats);
  EXPECT_EQ(linear_stats.camera_samples, uint64_t(4 * 17 * 17)) << "no pixel splits";
  EXPECT_GT(gamma_stats.camera_samples, linear_stats.camera_samples + 32 * 8) << "the edge's column splits";
}

TEST(PixelSampling, adaptive_variance_takes_more_samples_where_the_image_is_noisy) {
  Scene scene = edge_scene();
  scene.settings.pixel_sampling = PixelSampling::AdaptiveVariance;
  scene.settings.samples_per_pixel = 256;
  scene.settings.variance_min_samples = 8;
  scene.settings.variance_threshold = 0.02f;
  RenderStats stats;
  const Film film = render(scene, 2, &stats);
  const double per_pixel = double(stats.camera_samples) / (32.0 * 32.0);
  EXPECT_LT(per_pixel, 16.0) << "flat pixels stop after one batch";
  EXPECT_GT(stats.camera_samples, uint64_t(32 * 32 * 8)) << "edge pixels take more";
  for (int x = 0; x < 32; ++x) EXPECT_NEAR(film.at(x, 16).x, exact_coverage(scene, x, 16), 0.1) << x;
}

bool bitwise_equal(const Film& a, const Film& b) {
  return std::memcmp(a.pixels().data(), b.pixels().data(), a.pixels().size() * sizeof(Rgb)) == 0;
}

// Neyman's allocation with unequal costs draws n in proportion to sigma / sqrt(rays per
// sample). Where every sample traces one ray (the emissive half-plane: no lights, no
// reflections) it is plain Neyman, to the bit; in a lit scene the pixels whose samples spawn
// shadow and reflected rays stop sooner, and the image stays within noise of the plain one.
TEST(PixelSampling, neyman_cost_is_neyman_where_samples_cost_alike_and_spends_less_where_they_cost_more) {
  Scene scene = edge_scene();
  scene.settings.pixel_sampling = PixelSampling::AdaptiveVariance;
  scene.settings.samples_per_pixel = 64;
  scene.settings.variance_threshold = 0.01f;
  scene.settings.variance_criterion = VarianceCriterion::Neyman;
  RenderStats plain_stats, cost_stats;
  const Film plain = render(scene, 2, &plain_stats);
  scene.settings.variance_criterion = VarianceCriterion::NeymanCost;
  const Film cost = render(scene, 2, &cost_stats);
  EXPECT_TRUE(bitwise_equal(plain, cost));
  EXPECT_EQ(plain_stats.camera_samples, cost_stats.camera_samples);

  Scene balls = small_balls(48, 48, 1);
  balls.settings.pixel_sampling = PixelSampling::AdaptiveVariance;
  balls.settings.samples_per_pixel = 64;
  balls.settings.variance_threshold = 0.002f;
  balls.settings.variance_criterion = VarianceCriterion::Neyman;
  const Film lit_plain = render(balls, 2, &plain_stats);
  balls.settings.variance_criterion = VarianceCriterion::NeymanCost;
  const Film lit_cost = render(balls, 2, &cost_stats);
  EXPECT_LT(cost_stats.camera_samples, plain_stats.camera_samples);
  EXPECT_GT(cost_stats.camera_samples, uint64_t(48 * 48 * 4));  // some pixels still go past the first batch
  double squared = 0;
  for (size_t i = 0; i < lit_plain.pixels().size(); ++i) {
    const Rgb d = lit_plain.pixels()[i] - lit_cost.pixels()[i];
    squared += (d.x * d.x + d.y * d.y + d.z * d.z) / 3.0;
  }
  EXPECT_LT(std::sqrt(squared / double(lit_plain.pixels().size())), 0.02);
}

TEST(PixelSampling, gaussian_filter_keeps_a_flat_image_flat_and_softens_the_edge) {
  Scene scene = edge_scene();
  scene.settings.samples_per_pixel = 16;
  scene.settings.filter = ReconstructionFilter::Gaussian;
  const Film film = render(scene, 2);
  EXPECT_NEAR(film.at(31, 5).x, 1.0f, 1e-6);
  EXPECT_NEAR(film.at(0, 5).x, 0.0f, 1e-6);
  // The pixel next to the edge picks up some of its neighbour's light.
  const int edge_x = 16;
  EXPECT_GT(film.at(edge_x - 1, 5).x + 1e-3f, float(exact_coverage(scene, edge_x - 1, 5)));
}

TEST(PixelSampling, every_strategy_is_bit_identical_with_one_two_and_eight_threads) {
  Scene scene = small_balls(40, 32, 8);
  for (PixelSampling sampling : {PixelSampling::Uniform, PixelSampling::AdaptiveContrast, PixelSampling::AdaptiveVariance}) {
    for (ReconstructionFilter filter : {ReconstructionFilter::Box, ReconstructionFilter::Gaussian}) {
      scene.settings.pixel_sampling = sampling;
      scene.settings.pixel_pattern = filter == ReconstructionFilter::Box ? SamplePattern::Stratified : SamplePattern::Sobol;
      scene.settings.filter = filter;
      const Film one = render(scene, 1);
      EXPECT_TRUE(bitwise_equal(one, render(scene, 2))) << pixel_sampling_name(sampling);
      scene.settings.tile_size = 7;
      EXPECT_TRUE(bitwise_equal(one, render(scene, 8))) << pixel_sampling_name(sampling);
      scene.settings.tile_size = 16;
    }
  }
}

// A crop window renders the pixels the whole image would have, bit for bit: the same camera
// rays and seeds, shared adaptive corners, and (with a wide filter) the samples of the pixels
// just outside the window.
TEST(PixelSampling, crop_window_gives_the_whole_renders_pixels) {
  Scene scene = small_balls(40, 32, 8);
  for (PixelSampling sampling : {PixelSampling::Uniform, PixelSampling::AdaptiveContrast, PixelSampling::AdaptiveVariance}) {
    for (ReconstructionFilter filter : {ReconstructionFilter::Box, ReconstructionFilter::Gaussian}) {
      scene.settings.pixel_sampling = sampling;
      scene.settings.filter = filter;
      scene.settings.crop = CropWindow{};
      const Film whole = render(scene, 2);
      // Windows inside, at the corner, and at the far edge; one not aligned to tiles or packets.
      for (const CropWindow& c : {CropWindow{13, 5, 9, 11}, CropWindow{0, 0, 17, 3}, CropWindow{23, 30, 17, 2}}) {
        scene.settings.crop = c;
        RenderStats stats;
        const Film part = render(scene, 2, &stats);
        ASSERT_EQ(part.width(), c.width);
        ASSERT_EQ(part.height(), c.height);
        int differing = 0;
        for (int y = 0; y < c.height; ++y)
          for (int x = 0; x < c.width; ++x) {
            const Rgb a = part.at(x, y), b = whole.at(c.x + x, c.y + y);
            differing += std::memcmp(&a, &b, sizeof(Rgb)) != 0;
          }
        EXPECT_EQ(differing, 0) << pixel_sampling_name(sampling) << " " << reconstruction_filter_name(filter) << " crop at "
                                << c.x << "," << c.y;
        // Only the window is traced (and, with a wide filter, its margin).
        EXPECT_LT(stats.pixels_sampled, uint64_t(40 * 32) / 2);
        EXPECT_GE(stats.pixels_sampled, uint64_t(c.width) * c.height);
      }
    }
  }
}

TEST(PixelSampling, crop_window_must_fit_the_image) {
  RenderSettings s;
  s.width = 40;
  s.height = 30;
  EXPECT_EQ(crop_window_error(s), "");
  s.crop = CropWindow{30, 0, 10, 30};
  EXPECT_EQ(crop_window_error(s), "");
  s.crop = CropWindow{31, 0, 10, 30};
  EXPECT_EQ(crop_window_error(s), "crop window 10x30 at (31, 0) does not fit the 40x30 image");
  s.crop = CropWindow{0, 0, 0, 5};
  EXPECT_NE(crop_window_error(s), "");
  s.crop = CropWindow{-1, 0, 5, 5};
  EXPECT_NE(crop_window_error(s), "");
}

// The sample-variance image: each pixel's unbiased variance of one sample. Pixels the
// emissive half-plane covers wholly (or not at all) have none; a pixel the edge crosses with
// coverage c, sampled at random positions, holds a Bernoulli variance c (1 - c).
TEST(PixelSampling, sample_variance_image_is_the_bernoulli_variance_at_the_edge) {
  Scene scene = edge_scene();
  scene.settings.samples_per_pixel = 64;
  scene.settings.pixel_pattern = SamplePattern::Random;
  TracingThreads tracing(2);
  const auto intersector = make_embree_intersector(scene);
  WhittedIntegrator integrator(scene, *intersector, WhittedOptions::from(scene.settings));
  RenderStats stats;
  Film variance;
  const Film film = render_image(scene, *intersector, integrator, scene.settings, stats, {}, &variance);
  ASSERT_EQ(variance.width(), 32);
  EXPECT_EQ(variance.at(31, 5).x, 0.0f);
  EXPECT_EQ(variance.at(0, 5).x, 0.0f);
  const int edge_x = 16;
  const double c = exact_coverage(scene, edge_x, 5);
  ASSERT_GT(c, 0.1);
  ASSERT_LT(c, 0.9);
  // The mean of the column's 32 estimates, against c (1 - c) within 3 standard errors:
  // Var[s^2] = (mu4 - sigma^4 (n - 3) / (n - 1)) / n, with a Bernoulli's mu4 = c(1-c)(1-3c+3c^2).
  const double n = 64, sigma2 = c * (1 - c), mu4 = sigma2 * (1 - 3 * c + 3 * c * c);
  const double se = std::sqrt((mu4 - sigma2 * sigma2 * (n - 3) / (n - 1)) / n / 32);
  double mean = 0;
  for (int y = 0; y < 32; ++y) mean += variance.at(edge_x, y).x / 32.0;
  EXPECT_NEAR(mean, sigma2, 3 * se) << "coverage " << c;
  // The image is the same with or without the variance image.
  RenderStats plain_stats;
  EXPECT_TRUE(bitwise_equal(film, render_image(scene, *intersector, integrator, scene.settings, plain_stats)));
}

TEST(PixelSampling, noise_spread_is_the_neyman_bound) {
  Film v(4, 2);
  for (int x = 0; x < 4; ++x) v.at(x, 0) = v.at(x, 1) = Rgb(0.3f);
  EXPECT_NEAR(noise_spread(v).neyman_sample_ratio, 1.0, 1e-6);  // even noise: nothing to gain
  for (int x = 0; x < 4; ++x) v.at(x, 1) = Rgb(0.0f);
  // Half the pixels noiseless: (s/2)^2 / (s^2/2) = 1/2.
  EXPECT_NEAR(noise_spread(v).neyman_sample_ratio, 0.5, 1e-6);
  EXPECT_NEAR(noise_spread(v).mean_variance, 0.15, 1e-6);
}

TEST(PixelSampling, the_pooled_neyman_bound_spreads_each_variance_over_its_neighbours) {
  Film v(16, 16);
  EXPECT_NEAR(noise_spread(v).neyman_sample_ratio_pooled, 1.0, 1e-12);  // no noise at all
  for (Rgb& p : v.pixels()) p = Rgb(0.25f);
  EXPECT_NEAR(noise_spread(v).neyman_sample_ratio_pooled, 1.0, 1e-6);  // even noise stays even
  // One noisy pixel inside: alone it is 1/256 of the pixels; over 3 x 3 it is 9 pixels of a
  // ninth of its variance each, (9 s/3 / 256)^2 / (s^2 / 256) = 9/256.
  for (Rgb& p : v.pixels()) p = Rgb(0.0f);
  v.at(8, 8) = Rgb(9.0f);
  const NoiseSpread n = noise_spread(v);
  EXPECT_NEAR(n.neyman_sample_ratio, 1.0 / 256, 1e-9);
  EXPECT_NEAR(n.neyman_sample_ratio_pooled, 9.0 / 256, 1e-9);
  // At a corner the neighbourhood is clipped: the corner pixel's own is 2 x 2 (a quarter of
  // the variance), its two edge neighbours' 2 x 3 (a sixth), the diagonal one's 3 x 3 (a ninth).
  v.at(8, 8) = Rgb(0.0f);
  v.at(0, 0) = Rgb(4.0f);
  const double deviation = (1.0 + 2 * std::sqrt(4.0 / 6) + std::sqrt(4.0 / 9)) / 256;
  const double variance = (1.0 + 2 * 4.0 / 6 + 4.0 / 9) / 256;
  EXPECT_NEAR(noise_spread(v).neyman_sample_ratio_pooled, deviation * deviation / variance, 1e-9);
}

TEST(PixelSampling, sample_variance_needs_unit_weight_samples) {
  RenderSettings s;
  EXPECT_EQ(sample_variance_error(s), "");
  s.pixel_sampling = PixelSampling::AdaptiveVariance;
  EXPECT_EQ(sample_variance_error(s), "");
  s.filter = ReconstructionFilter::Gaussian;
  EXPECT_NE(sample_variance_error(s), "");
  s.filter = ReconstructionFilter::Box;
  s.pixel_sampling = PixelSampling::AdaptiveContrast;
  EXPECT_NE(sample_variance_error(s), "");
}

}  // namespace
}  // namespace durer
