#include "shading/piecewise_constant.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>

namespace durer {

PiecewiseConstant1D::PiecewiseConstant1D(std::vector<float> f) {
  const size_t n = f.size();
  bins_.assign(n + 1, Bin{0.0, 0.0f});
  for (size_t i = 0; i < n; ++i) bins_[i].f = std::isfinite(f[i]) ? std::max(f[i], 0.0f) : 0.0f;
  // Summed in double: a 4096-texel row in float would lose its small bins.
  for (size_t i = 0; i < n; ++i) bins_[i + 1].cdf = bins_[i].cdf + double(bins_[i].f);
  const double total = bins_[n].cdf;
  integral_ = n > 0 ? float(total / double(n)) : 0.0f;
  if (total > 0) {
    for (size_t i = 1; i < n; ++i) bins_[i].cdf /= total;
    bins_[n].cdf = 1.0;
  } else {
    for (size_t i = 1; i <= n; ++i) bins_[i].cdf = double(i) / double(n);
  }
  const size_t m = (n + 7) / 8;
  guide_.resize(m);
  size_t bin = 0;
  for (size_t j = 0; j < m; ++j) {
    const double start = double(j) / double(m);
    while (bin + 1 < n && bins_[bin + 1].cdf <= start) ++bin;
    guide_[j] = unsigned(bin);
  }
}

float PiecewiseConstant1D::sample(float u, float& pdf, size_t& bin) const {
  const size_t n = size(), m = guide_.size();
  const double ud = std::clamp(double(u), 0.0, std::nextafter(1.0, 0.0));
  // The last bin whose CDF starts at or below u. A bin of value 0 has the next one's CDF start,
  // so when it starts at or below u so does the next: the search moves past it. guide_[j]
  // starts at or below j / m, and j / m <= u up to the rounding of u m, which the backward step
  // undoes: the bin found is exactly upper_bound(cdf, u) - 1.
  size_t i = guide_[std::min(size_t(ud * double(m)), m - 1)];
  while (i > 0 && bins_[i].cdf > ud) --i;
  while (i + 1 < n && bins_[i + 1].cdf <= ud) ++i;
  bin = i;
  const double start = bins_[bin].cdf, width = bins_[bin + 1].cdf - start;
  double offset = width > 0 ? (ud - start) / width : 0.5;
  offset = std::clamp(offset, 0.0, 1.0);
  pdf = this->pdf(bin);
  const float x = float((double(bin) + offset) / double(n));
  // Stay inside the bin drawn (and below 1) when rounding to float would leave it. The upper
  // end is the float below (bin + 1) / n, which is positive: one less in its bits.
  const float lo = float(double(bin) / double(n));
  float hi = float(double(bin + 1) / double(n));
  uint32_t bits;
  std::memcpy(&bits, &hi, sizeof bits);
  --bits;
  std::memcpy(&hi, &bits, sizeof bits);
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
