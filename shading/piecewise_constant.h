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

  size_t size() const { return f_.size(); }
  // The integral of f over [0,1): the mean of the bins' values.
  float integral() const { return integral_; }
  float value(size_t i) const { return f_[i]; }
  // The density at a point of bin i: f[i] / integral (0 when the integral is).
  float pdf(size_t i) const { return integral_ > 0 ? f_[i] / integral_ : 0.0f; }
  // x in [0,1) distributed as f with u in [0,1); `bin` gets the bin x lies in and `pdf` its
  // density. Bins of value 0 are never drawn. Call only when integral() > 0.
  float sample(float u, float& pdf, size_t& bin) const;

 private:
  std::vector<float> f_;
  std::vector<double> cdf_;  // size n + 1, cdf_[0] = 0, cdf_[n] = 1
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
