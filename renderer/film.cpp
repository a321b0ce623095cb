#include "renderer/film.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace durer {

float GaussianFilter::profile(float d) const {
  const float g = std::exp(-d * d / (2 * kSigma * kSigma)) - std::exp(-kRadius * kRadius / (2 * kSigma * kSigma));
  return std::max(0.0f, g);
}

std::unique_ptr<Filter> make_filter(ReconstructionFilter kind) {
  if (kind == ReconstructionFilter::Gaussian) return std::make_unique<GaussianFilter>();
  return std::make_unique<BoxFilter>();
}

void FilmTile::splat(int px, int py, float fx, float fy, const Rgb& value, float wgt) {
  if (filter->is_box()) {
    add(px, py, value, wgt);
    return;
  }
  const float r = filter->radius();
  const int xa = int(std::floor(fx - r)), xb = int(std::floor(fx + r));
  const int ya = int(std::floor(fy - r)), yb = int(std::floor(fy + r));
  for (int y = ya; y <= yb; ++y) {
    const float wy = filter->profile(float(y) + 0.5f - fy);
    if (wy <= 0) continue;
    for (int x = xa; x <= xb; ++x) {
      const float wx = filter->profile(float(x) + 0.5f - fx);
      if (wx > 0) add(x, y, value, wgt * wx * wy);
    }
  }
}

namespace {

// A pixel's value from its fixed-point sums (r, g, b, weight): the weighted mean, black
// where no sample landed.
Rgb resolve(const int64_t* p) {
  if (p[3] <= 0) return Rgb(0.0f);
  const double w = double(p[3]);
  return Rgb(float(double(p[0]) / w), float(double(p[1]) / w), float(double(p[2]) / w));
}

// The unbiased variance of one sample, per channel, from the pixel's sums and squares (unit
// weights, so the weight sum is the sample count n): sum (x - mean)^2 / (n - 1). 0 below two
// samples.
Rgb resolve_sample_variance(const int64_t* p, const double* q) {
  const double n = double(p[3]) / FilmTile::kScale;
  if (n < 1.5) return Rgb(0.0f);
  float v[3];
  for (int c = 0; c < 3; ++c) {
    const double mean = double(p[c]) / FilmTile::kScale / n;
    v[c] = float(std::max(0.0, (q[c] - n * mean * mean) / (n - 1)));
  }
  return Rgb(v[0], v[1], v[2]);
}

}  // namespace

RgbFilm::RgbFilm(const RenderSettings& settings, bool sample_variance)
    : filter_(make_filter(settings.filter)), with_variance_(sample_variance) {
  const int margin = filter_->margin();
  const bool cropped = settings.crop.active();
  fx0_ = cropped ? settings.crop.x : 0;
  fy0_ = cropped ? settings.crop.y : 0;
  fx1_ = cropped ? settings.crop.x + settings.crop.width : settings.width;
  fy1_ = cropped ? settings.crop.y + settings.crop.height : settings.height;
  sx0_ = std::max(0, fx0_ - margin);
  sy0_ = std::max(0, fy0_ - margin);
  sx1_ = std::min(settings.width, fx1_ + margin);
  sy1_ = std::min(settings.height, fy1_ + margin);
  image_ = Film(fx1_ - fx0_, fy1_ - fy0_);
  if (with_variance_) {
    if (!filter_->is_box()) throw std::invalid_argument("a sample-variance image needs the box filter");
    variance_ = Film(fx1_ - fx0_, fy1_ - fy0_);
  }
}

FilmTile RgbFilm::tile(int x0, int y0, int x1, int y1) const {
  const int margin = filter_->margin();
  FilmTile t;
  t.filter = filter_.get();
  // The tile's share of the film: its pixels and its filter margin, inside the film.
  t.x0 = std::max(fx0_, x0 - margin);
  t.y0 = std::max(fy0_, y0 - margin);
  t.w = std::max(0, std::min(fx1_, x1 + margin) - t.x0);
  t.h = std::max(0, std::min(fy1_, y1 + margin) - t.y0);
  t.sum.assign(size_t(t.w) * t.h * 4, 0);
  if (with_variance_) t.squares.assign(size_t(t.w) * t.h * 3, 0.0);
  return t;
}

void RgbFilm::expect_tiles(int count) {
  if (!filter_->is_box()) pending_.assign(size_t(count), FilmTile{});
}

void RgbFilm::add_tile(int index, FilmTile&& t) {
  if (!filter_->is_box()) {
    pending_[size_t(index)] = std::move(t);
    return;
  }
  // A box filter keeps each sample in its own pixel, so tiles do not overlap: the tile
  // resolves its pixels itself, in parallel, and no serial merge is needed.
  for (int ly = 0; ly < t.h; ++ly)
    for (int lx = 0; lx < t.w; ++lx) {
      const size_t i = size_t(ly) * t.w + lx;
      image_.at(t.x0 + lx - fx0_, t.y0 + ly - fy0_) = resolve(&t.sum[i * 4]);
      if (with_variance_)
        variance_.at(t.x0 + lx - fx0_, t.y0 + ly - fy0_) = resolve_sample_variance(&t.sum[i * 4], &t.squares[i * 3]);
    }
}

Film RgbFilm::finish() {
  if (!filter_->is_box()) {
    // Wider filters: merge the overlapping tiles (integer sums: the order does not matter)
    // and normalise by the weights.
    const int film_w = fx1_ - fx0_;
    std::vector<int64_t> sums(size_t(film_w) * (fy1_ - fy0_) * 4, 0);
    for (const FilmTile& b : pending_)
      for (int ly = 0; ly < b.h; ++ly)
        for (int lx = 0; lx < b.w; ++lx) {
          const size_t i = (size_t(b.y0 + ly - fy0_) * film_w + (b.x0 + lx - fx0_)) * 4, li = (size_t(ly) * b.w + lx) * 4;
          for (int c = 0; c < 4; ++c) sums[i + c] += b.sum[li + c];
        }
    for (size_t i = 0; i < image_.pixels().size(); ++i) image_.pixels()[i] = resolve(&sums[4 * i]);
    pending_.clear();
  }
  return std::move(image_);
}

}  // namespace durer
