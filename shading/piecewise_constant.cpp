#include "shading/piecewise_constant.h"

#include <algorithm>
#include <cmath>

namespace durer {

PiecewiseConstant1D::PiecewiseConstant1D(std::vector<float> f) : f_(std::move(f)) {
  const size_t n = f_.size();
  for (float& x : f_) x = std::isfinite(x) ? std::max(x, 0.0f) : 0.0f;
  cdf_.assign(n + 1, 0.0);
  // Summed in double: a 4096-texel row in float would lose its small bins.
  for (size_t i = 0; i < n; ++i) cdf_[i + 1] = cdf_[i] + double(f_[i]);
  const double total = cdf_[n];
  integral_ = n > 0 ? float(total / double(n)) : 0.0f;
  if (total > 0) {
    for (size_t i = 1; i < n; ++i) cdf_[i] /= total;
    cdf_[n] = 1.0;
  } else {
    for (size_t i = 1; i <= n; ++i) cdf_[i] = double(i) / double(n);
  }
}

float PiecewiseConstant1D::sample(float u, float& pdf, size_t& bin) const {
  const size_t n = f_.size();
  const double ud = std::clamp(double(u), 0.0, std::nextafter(1.0, 0.0));
  // The last bin whose CDF starts at or below u. A bin of value 0 has cdf[i + 1] == cdf[i],
  // so when it starts at or below u so does the next: the search moves past it.
  const size_t i = size_t(std::upper_bound(cdf_.begin(), cdf_.end(), ud) - cdf_.begin()) - 1;
  bin = std::min(i, n - 1);
  const double width = cdf_[bin + 1] - cdf_[bin];
  double offset = width > 0 ? (ud - cdf_[bin]) / width : 0.5;
  offset = std::clamp(offset, 0.0, 1.0);
  pdf = this->pdf(bin);
  const float x = float((double(bin) + offset) / double(n));
  // Stay inside the bin drawn (and below 1) when rounding to float would leave it.
  const float lo = float(double(bin) / double(n)), hi = std::nextafter(float(double(bin + 1) / double(n)), 0.0f);
  return std::clamp(x, lo, hi);
}

PiecewiseConstant2D::PiecewiseConstant2D(const std::vector<float>& f, int width, int height) {
  conditional_.reserve(size_t(height));
  std::vector<float> row_integrals(static_cast<size_t>(height));
  for (int y = 0; y < height; ++y) {
    const auto first = f.begin() + std::ptrdiff_t(size_t(y) * size_t(width));
    conditional_.emplace_back(std::vector<float>(first, first + width));
    row_integrals[size_t(y)] = conditional_.back().integral();
  }
  marginal_ = PiecewiseConstant1D(std::move(row_integrals));
}

void PiecewiseConstant2D::sample(float u1, float u2, float& u, float& v, float& pdf) const {
  float pdf_v, pdf_u;
  size_t row, column;
  v = marginal_.sample(u2, pdf_v, row);
  u = conditional_[row].sample(u1, pdf_u, column);
  pdf = pdf_v * pdf_u;
}

float PiecewiseConstant2D::pdf(int x, int y) const {
  // p(v) p(u | v) = (I_row / I) (f / I_row) = f / I.
  const float total = marginal_.integral();
  return total > 0 ? conditional_[size_t(y)].value(size_t(x)) / total : 0.0f;
}

}  // namespace durer
