// The film: the image being formed. `Film` is a resolved image in linear RGB; `RgbFilm`
// gathers a render's samples into it through a reconstruction `Filter`, owning the crop window
// and the sample-variance image (pbrt-v4's Film and Filter, §5.4 and §8.8).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "renderer/render_settings.h"
#include "renderer/vector.h"

namespace durer {

class Film {
 public:
  Film() = default;
  Film(int width, int height) : width_(width), height_(height), pixels_(size_t(width) * height) {}
  int width() const { return width_; }
  int height() const { return height_; }
  Rgb& at(int x, int y) { return pixels_[size_t(y) * width_ + x]; }
  const Rgb& at(int x, int y) const { return pixels_[size_t(y) * width_ + x]; }
  const std::vector<Rgb>& pixels() const { return pixels_; }
  std::vector<Rgb>& pixels() { return pixels_; }

 private:
  int width_ = 0, height_ = 0;
  std::vector<Rgb> pixels_;
};

// A reconstruction filter, separable: a sample at offset (dx, dy) from a pixel's centre adds to
// it with weight profile(dx) profile(dy).
class Filter {
 public:
  virtual ~Filter() = default;
  // The box: each sample counts for its own pixel only (and no other profile is consulted).
  virtual bool is_box() const = 0;
  // How far from its pixel's centre a sample still adds, in pixels.
  virtual float radius() const = 0;
  virtual float profile(float d) const = 0;
  // The pixels beyond a tile that its samples reach, and so must be sampled for a crop.
  int margin() const { return is_box() ? 0 : int(std::ceil(radius())); }
};

class BoxFilter final : public Filter {
 public:
  bool is_box() const override { return true; }
  float radius() const override { return 0.5f; }
  float profile(float d) const override { return d >= -0.5f && d < 0.5f ? 1.0f : 0.0f; }
};

// A Gaussian of standard deviation 0.5 pixel truncated at 1.5 pixels, shifted down to reach 0
// there so that it has no step (pbrt-v4 §8.8.3).
class GaussianFilter final : public Filter {
 public:
  static constexpr float kRadius = 1.5f, kSigma = 0.5f;
  bool is_box() const override { return false; }
  float radius() const override { return kRadius; }
  float profile(float d) const override;
};

std::unique_ptr<Filter> make_filter(ReconstructionFilter kind);

// One tile's share of the film, with a margin for filters wider than a pixel. Sums are kept in
// 64-bit fixed point (2^-30 units): integer addition is associative, so a pixel's value does
// not depend on the order its contributions arrive in, which changes with the tile size when a
// filter spreads samples over neighbouring pixels (and tiles).
struct FilmTile {
  static constexpr double kScale = 1073741824.0;  // 2^30
  static constexpr double kLimit = 4.0e9;         // |contribution| kept below 2^63 / 2^30 / 2
  int x0 = 0, y0 = 0, w = 0, h = 0;  // covered region including the margin
  std::vector<int64_t> sum;          // 4 per pixel: r, g, b, weight
  // With a sample-variance image: 3 per pixel, the sums of the squared sample values (box
  // filter, unit weights; a pixel's samples arrive in a fixed order, so doubles are exact
  // enough and deterministic).
  std::vector<double> squares;
  const Filter* filter = nullptr;

  // Rounded half away from zero, as llround, but inline: this runs four times per sample.
  static int64_t fixed(double v) {
    const double scaled = std::clamp(v, -kLimit, kLimit) * kScale;
    return int64_t(scaled + (scaled < 0 ? -0.5 : 0.5));
  }
  void add(int px, int py, const Rgb& value, float wgt) {
    const int lx = px - x0, ly = py - y0;
    if (lx < 0 || ly < 0 || lx >= w || ly >= h) return;
    int64_t* p = &sum[(size_t(ly) * w + lx) * 4];
    p[0] += fixed(double(value.x) * wgt);
    p[1] += fixed(double(value.y) * wgt);
    p[2] += fixed(double(value.z) * wgt);
    p[3] += fixed(wgt);
    if (!squares.empty()) {
      double* q = &squares[(size_t(ly) * w + lx) * 3];
      q[0] += double(value.x) * value.x;
      q[1] += double(value.y) * value.y;
      q[2] += double(value.z) * value.z;
    }
  }
  // A sample of pixel (px, py) at film position (fx, fy) with weight `wgt`, spread by the filter.
  void splat(int px, int py, float fx, float fy, const Rgb& value, float wgt);
};

// The render's film: the image (or its crop window) that the tiles' samples resolve into.
class RgbFilm {
 public:
  // The settings' resolution, crop window and filter; with `sample_variance`, also each pixel's
  // variance of one sample (needs the box filter: sample_variance_error).
  RgbFilm(const RenderSettings& settings, bool sample_variance);
  // The pixels whose samples the film needs: the crop window (or the image) and, with a wide
  // filter, the pixels within its margin around it. [x0, x1) x [y0, y1).
  int sample_x0() const { return sx0_; }
  int sample_y0() const { return sy0_; }
  int sample_x1() const { return sx1_; }
  int sample_y1() const { return sy1_; }
  // A tile for the sampled pixels [x0, x1) x [y0, y1): their share of the film with the margin.
  FilmTile tile(int x0, int y0, int x1, int y1) const;
  // Before the tiles come in: how many there will be.
  void expect_tiles(int count);
  // A finished tile, number `index` (callable from several threads at once for different
  // tiles). A box filter's tile resolves its own pixels at once; a wider filter's tiles
  // overlap and are merged by finish().
  void add_tile(int index, FilmTile&& tile);
  // The image and, when asked for, the sample-variance image.
  Film finish();
  Film& sample_variance() { return variance_; }

 private:
  std::unique_ptr<Filter> filter_;
  int fx0_, fy0_, fx1_, fy1_;  // the film's pixels in the image: the crop window or all
  int sx0_, sy0_, sx1_, sy1_;
  bool with_variance_;
  Film image_, variance_;
  std::vector<FilmTile> pending_;  // wide filters: tiles kept for the merge
};

}  // namespace durer
