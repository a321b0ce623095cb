// Piecewise-constant distributions on [0,1) and [0,1)^2, sampled by inverting their CDFs
// (Pharr, Jakob, Humphreys, "Physically Based Rendering", 4th ed., §A.5: PiecewiseConstant1D
// and PiecewiseConstant2D; 3rd ed. §13.6.7 "Piecewise-Constant 2D Distributions").
#pragma once

#include <cstddef>
#include <vector>

namespace durer {

// n bins of equal width 1/n over [0,1), bin i holding the value f[i] >= 0.
class PiecewiseConstant1D {
 public:
  PiecewiseConstant1D() = default;
  explicit PiecewiseConstant1D(std::vector<float> f);

  size_t size() const { return bins_.empty() ? 0 : bins_.size() - 1; }
  // The integral of f over [0,1): the mean of the bins' values.
  float integral() const { return integral_; }
  float value(size_t i) const { return bins_[i].f; }
  // The density at a point of bin i: f[i] / integral (0 when the integral is).
  float pdf(size_t i) const { return integral_ > 0 ? bins_[i].f / integral_ : 0.0f; }
  // x in [0,1) distributed as f with u in [0,1); `bin` gets the bin x lies in and `pdf` its
  // density. Bins of value 0 are never drawn. Call only when integral() > 0.
  float sample(float u, float& pdf, size_t& bin) const;

 private:
  // Bin i's value beside the CDF at its start, so that a draw, which reads the CDF at both
  // ends of its bin and the bin's value, and a density, which reads the value, touch one or
  // two cache lines: an environment's table is megabytes, read at random.
  struct Bin {
    double cdf;  // the CDF where bin i starts: cdf of bin 0 is 0, of the sentinel bin n is 1
    float f;     // the bin's value (0 for the sentinel)
  };
  std::vector<Bin> bins_;  // n + 1
  // The guide table of the cutpoint method (Chen and Asau 1974; Devroye, "Non-Uniform Random
  // Variate Generation", 1986, §III.3.4): guide_[j] is the last bin whose CDF starts at or below
  // j / m, m = ceil(n / 8), so a search for u starts at guide_[floor(u m)] and steps forward
  // along contiguous memory, about 8 bins on average for any f. It finds the bin a binary
  // search finds, without its unpredictable branches and its cache misses across a row.
  std::vector<unsigned> guide_;
  float integral_ = 0;
};

// A width x height grid over [0,1)^2 (row y covers v in [y/height, (y+1)/height)): the
// marginal distribution over rows, then the conditional distribution within the row drawn.
class PiecewiseConstant2D {
 public:
  PiecewiseConstant2D() = default;
  // f row by row, width values per row.
  PiecewiseConstant2D(const std::vector<float>& f, int width, int height);

  float integral() const { return marginal_.integral(); }
  // (u, v) distributed as f, with its density over [0,1)^2. Call only when integral() > 0.
  void sample(float u1, float u2, float& u, float& v, float& pdf) const;
  // The density at a point of cell (x, y).
  float pdf(int x, int y) const;

 private:
  std::vector<PiecewiseConstant1D> conditional_;  // one per row, over u
  PiecewiseConstant1D marginal_;                  // over rows, of each row's integral
};

}  // namespace durer
