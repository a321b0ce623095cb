// Piecewise-constant distributions (shading/piecewise_constant.h): samples land only where the
// function is positive, with the density it implies, and the inverse CDF is monotone.
#include "shading/piecewise_constant.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "renderer/random.h"

namespace durer {
namespace {

TEST(PiecewiseConstant1D, bins_of_value_zero_are_never_drawn_even_at_the_ends_of_u) {
  const PiecewiseConstant1D d({0, 1, 0, 0, 3, 0});
  EXPECT_FLOAT_EQ(d.integral(), 4.0f / 6.0f);
  const float ends[] = {0.0f, 0.25f, 0.2500001f, std::nextafter(1.0f, 0.0f), 1.0f};
  for (float u : ends) {
    float pdf;
    size_t bin;
    const float x = d.sample(u, pdf, bin);
    EXPECT_TRUE(bin == 1 || bin == 4) << "u " << u << " drew bin " << bin;
    EXPECT_GE(x, float(bin) / 6.0f);
    EXPECT_LT(x, float(bin + 1) / 6.0f);
    EXPECT_FLOAT_EQ(pdf, d.value(bin) / d.integral());
  }
  float last = -1;
  for (int i = 0; i <= 10000; ++i) {
    float pdf;
    size_t bin;
    const float x = d.sample(float(i) / 10000.0f, pdf, bin);
    ASSERT_TRUE(bin == 1 || bin == 4) << i;
    ASSERT_GE(x, last) << "the inverse CDF is monotone";
    last = x;
  }
}

TEST(PiecewiseConstant1D, samples_fall_in_each_bin_in_proportion_to_its_value) {
  const PiecewiseConstant1D d({1, 1, 2});
  int in_last = 0, n = 100000;
  Pcg32 rng(1, 2);
  for (int i = 0; i < n; ++i) {
    float pdf;
    size_t bin;
    d.sample(rng.next_float(), pdf, bin);
    in_last += bin == 2;
  }
  // The last bin holds half the mass, the others a quarter each; binomial sigma 0.0016.
  EXPECT_NEAR(double(in_last) / n, 0.5, 0.008);
  EXPECT_NEAR(double(n - in_last) / n / 2, 0.25, 0.008);
}

// The guide table's search must find the bin an inversion of the CDF by binary search finds,
// on distributions where a guide cell spans many bins (a sun in a dim sky) and where many cells
// share one bin, with runs of empty bins, and at the u just below each bin's CDF boundary.
TEST(PiecewiseConstant1D, finds_the_bin_a_binary_search_of_the_cdf_finds) {
  Pcg32 rng(7, 3);
  for (int trial = 0; trial < 40; ++trial) {
    const size_t n = 1 + size_t(rng.next_float() * 700);
    std::vector<float> f(n);
    for (float& x : f) {
      const float r = rng.next_float();
      x = r < 0.3f ? 0.0f : r < 0.95f ? r * 1e-3f : r * 1e4f;  // empty, dim, and a few suns
    }
    if (trial % 5 == 0) std::fill(f.begin(), f.end(), 0.0f);  // nothing to draw: the uniform CDF
    const PiecewiseConstant1D d(f);
    std::vector<double> cdf(n + 1, 0.0);
    for (size_t i = 0; i < n; ++i) cdf[i + 1] = cdf[i] + double(std::max(f[i], 0.0f));
    const double total = cdf[n];
    for (size_t i = 1; i <= n; ++i) cdf[i] = total > 0 ? (i < n ? cdf[i] / total : 1.0) : double(i) / double(n);
    std::vector<float> us;
    for (int k = 0; k < 2000; ++k) us.push_back(rng.next_float());
    for (size_t i = 1; i < n; ++i) {  // just below, at and above each boundary
      const float b = float(cdf[i]);
      us.insert(us.end(), {std::nextafter(b, 0.0f), b, std::nextafter(b, 1.0f)});
    }
    for (float u : us) {
      const double ud = std::clamp(double(u), 0.0, std::nextafter(1.0, 0.0));
      const size_t expected = std::min(size_t(std::upper_bound(cdf.begin(), cdf.end(), ud) - cdf.begin()) - 1, n - 1);
      float pdf;
      size_t bin;
      d.sample(u, pdf, bin);
      ASSERT_EQ(bin, expected) << "n " << n << " u " << u << " trial " << trial;
    }
  }
}

TEST(PiecewiseConstant2D, its_density_integrates_to_one_and_matches_what_sample_reports) {
  const int w = 7, h = 5;
  std::vector<float> f(size_t(w) * h);
  for (int i = 0; i < w * h; ++i) f[size_t(i)] = float((i * 37) % 11);  // zeros among them
  const PiecewiseConstant2D d(f, w, h);
  double total = 0;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) total += d.pdf(x, y) / (double(w) * h);
  EXPECT_NEAR(total, 1.0, 1e-6);
  Pcg32 rng(3, 4);
  for (int i = 0; i < 1000; ++i) {
    float u, v, pdf;
    d.sample(rng.next_float(), rng.next_float(), u, v, pdf);
    const int x = int(u * w), y = int(v * h);
    ASSERT_GT(f[size_t(y) * w + size_t(x)], 0.0f) << "drew a cell of value 0";
    EXPECT_NEAR(pdf, d.pdf(x, y), 1e-5f * pdf);
  }
}

}  // namespace
}  // namespace durer
