// The hero wavelengths of a pixel's samples (renderer/sampler.h): spread one to a stratum over
// the spectrum, each sample alone still uniform, so that a pixel's spectral estimate keeps its
// mean and loses variance against independent wavelengths drawn at the same sample count.
#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <string>
#include <vector>

#include "renderer/sampler.h"
#include "shading/spectrum.h"
#include "shading/wavelength_lanes.h"

namespace durer {
namespace {

// Pearson's chi^2 of `values` in [0, 1) over `bins` equal bins, against uniform.
double chi2_uniform(const std::vector<float>& values, int bins) {
  std::vector<double> counts(size_t(bins), 0.0);
  for (const float v : values) counts[size_t(std::min(bins - 1, int(v * float(bins))))] += 1;
  const double expected = double(values.size()) / bins;
  double chi2 = 0;
  for (const double c : counts) chi2 += (c - expected) * (c - expected) / expected;
  return chi2;
}
// The chi^2 quantile at 1 - 0.001 by Wilson and Hilferty's approximation (z = 3.0902).
double chi2_critical_at_0_1_percent(double df) {
  const double k = 2.0 / (9.0 * df);
  return df * std::pow(1 - k + 3.0902 * std::sqrt(k), 3);
}

TEST(WavelengthStrata, a_pixels_samples_take_one_stratum_each_for_any_count) {
  for (const int count : {1, 2, 3, 7, 16, 33, 100})
    for (uint64_t key = 0; key < 20; ++key) {
      std::set<int> strata;
      for (int i = 0; i < count; ++i) {
        const float u = stratified_wavelength_sample(i, count, mix64(key));
        ASSERT_GE(u, 0.0f);
        ASSERT_LT(u, 1.0f);
        strata.insert(int(u * float(count)));
      }
      EXPECT_EQ(int(strata.size()), count) << count << " samples, key " << key;
    }
}

TEST(WavelengthStrata, the_scrambled_radical_inverse_is_stratified_at_every_power_of_two) {
  for (uint64_t seed = 0; seed < 20; ++seed)
    for (int k = 0; k <= 8; ++k) {
      const int n = 1 << k;
      std::set<int> strata;
      for (int i = 0; i < n; ++i) strata.insert(int(owen_scrambled_radical_inverse(uint32_t(i), mix64(seed)) * float(n)));
      EXPECT_EQ(int(strata.size()), n) << "first " << n << " points, seed " << seed;
    }
}

// Unbiasedness: over pixels (keys), any one sample's value is uniform on [0, 1), whatever its
// index; so is its wavelength.
TEST(WavelengthStrata, each_sample_alone_is_uniform_over_pixels) {
  constexpr int kPixels = 40000, kBins = 50;
  for (const int index : {0, 5, 15}) {
    std::vector<float> strata_values, sequence_values;
    for (int p = 0; p < kPixels; ++p) {
      strata_values.push_back(stratified_wavelength_sample(index, 16, wavelength_scramble(3, uint64_t(p))));
      sequence_values.push_back(owen_scrambled_radical_inverse(uint32_t(index), wavelength_scramble(3, uint64_t(p))));
    }
    EXPECT_LT(chi2_uniform(strata_values, kBins), chi2_critical_at_0_1_percent(kBins - 1)) << "sample " << index;
    EXPECT_LT(chi2_uniform(sequence_values, kBins), chi2_critical_at_0_1_percent(kBins - 1)) << "sample " << index;
  }
}

// The uniform sample loop's sampler: strata per pixel, or the stream's own draws when the
// settings ask for independent wavelengths (then it gives nothing and the integrator draws).
TEST(WavelengthStrata, the_pixel_sampler_stratifies_unless_told_not_to) {
  RenderSettings settings;
  settings.width = 8;
  settings.samples_per_pixel = 8;
  PixelPatternSampler sampler(settings);
  std::set<int> strata;
  for (int i = 0; i < 8; ++i) {
    sampler.start_pixel_sample(3, 2, i, 8);
    strata.insert(int(sampler.get_wavelength() * 8));
  }
  EXPECT_EQ(strata.size(), 8u);
  settings.stratified_wavelengths = false;
  PixelPatternSampler independent(settings);
  independent.start_pixel_sample(3, 2, 0, 8);
  EXPECT_LT(independent.get_wavelength(), 0.0f);
}

// A dispersive-only estimate: what a wall lit through a prism sees, the hero's radiance alone
// (its companions ended at the glass, the hero weighed 4x), here a band of light between 560
// and 620 nm. Its luminance, estimated per pixel from 16 samples over 4000 pixels, with the
// wavelengths the sample loop gives (via SpectralLanes::for_sample, as the integrators draw
// them), against the exact integral of the band under the CIE y-bar, by dense quadrature.
struct PixelEstimates {
  double mean = 0, variance = 0;  // over pixels, of the 16-sample pixel estimate
};
PixelEstimates band_luminance_per_pixel(bool stratified, int pixels, int spp) {
  RenderSettings settings;
  settings.width = pixels;
  settings.samples_per_pixel = spp;
  settings.stratified_wavelengths = stratified;
  settings.seed = 7;
  PixelPatternSampler sampler(settings);
  double sum = 0, sum2 = 0;
  for (int p = 0; p < pixels; ++p) {
    double pixel = 0;
    for (int i = 0; i < spp; ++i) {
      sampler.start_pixel_sample(p, 0, i, spp);
      SampleContext context;
      context.wavelength_u = sampler.get_wavelength();
      context.rng = sampler.stream();
      const SpectralLanes lanes = SpectralLanes::for_sample(context);
      SampledSpectrum L(0.0f);
      const float hero = lanes.wavelengths.lambda[0];
      if (hero >= 560.0f && hero < 620.0f) L[0] = float(kSpectrumLanes);
      pixel += luminance(spectrum_to_rgb(L, lanes.wavelengths));
    }
    pixel /= spp;
    sum += pixel;
    sum2 += pixel * pixel;
  }
  PixelEstimates e;
  e.mean = sum / pixels;
  e.variance = (sum2 - sum * sum / pixels) / (pixels - 1);
  return e;
}

TEST(WavelengthStrata, strata_keep_the_mean_of_a_dispersive_estimate_and_cut_its_variance) {
  constexpr int kPixels = 4000, kSpp = 16;
  double exact = 0;
  for (int i = 0; i < 60000; ++i) {
    const float l = 560.0f + (float(i) + 0.5f) * (60.0f / 60000.0f);
    exact += double(cie_xyz_bar(l).y) * (60.0 / 60000.0);
  }
  exact /= double(cie_y_integral());
  const PixelEstimates independent = band_luminance_per_pixel(false, kPixels, kSpp);
  const PixelEstimates stratified = band_luminance_per_pixel(true, kPixels, kSpp);
  for (const PixelEstimates* e : {&independent, &stratified}) {
    const double standard_error = std::sqrt(e->variance / kPixels);
    EXPECT_NEAR(e->mean, exact, 4 * standard_error) << (e == &stratified ? "stratified" : "independent");
  }
  // F = s_independent^2 / s_stratified^2 with (3999, 3999) degrees of freedom: under equal
  // variances its log has standard deviation sqrt(2/3999 + 2/3999) = 0.032, so F > 2
  // (log F = 0.69, over 20 standard deviations) is a reduction beyond any doubt.
  const double F = independent.variance / stratified.variance;
  EXPECT_GT(F, 2.0) << "independent " << independent.variance << ", stratified " << stratified.variance;
  ::testing::Test::RecordProperty("variance_ratio", std::to_string(F));
  ::testing::Test::RecordProperty("exact", std::to_string(exact));
  ::testing::Test::RecordProperty("mean_stratified", std::to_string(stratified.mean));
}

}  // namespace
}  // namespace durer
