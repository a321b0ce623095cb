// Samplers: the sample values of one pixel sample, dimension by dimension (pbrt-v4 §8.3). Each
// pixel sample's values come from its own stream, seeded from (seed, pixel, sample index), never
// from the thread or the tile that draws it, so images are bit-identical for any thread count,
// tile size or order. The integrator draws its further dimensions from the same stream.
#pragma once

#include <cstdint>

#include "renderer/random.h"
#include "renderer/render_settings.h"
#include "renderer/sampling.h"

namespace durer {

class Sampler {
 public:
  virtual ~Sampler() = default;
  // Sample `index` of the `count` the pixel (x, y) takes: seeds the sample's stream.
  virtual void start_pixel_sample(int x, int y, int index, int count) = 0;
  virtual float get_1d() = 0;
  virtual void get_2d(float& u1, float& u2) = 0;
  // The sample's position within its pixel, in [0,1)^2.
  virtual void get_pixel_2d(float& dx, float& dy) = 0;
  // The stream of the current sample, for the dimensions the integrator draws itself.
  Pcg32& stream() { return rng_; }

 protected:
  Pcg32 rng_;
};

// Every dimension uniform and independent of every other sample's.
class IndependentSampler final : public Sampler {
 public:
  IndependentSampler(uint64_t seed, int image_width) : seed_(seed), width_(uint64_t(image_width)) {}
  void start_pixel_sample(int x, int y, int index, int) override {
    rng_ = Pcg32::for_sample(seed_, uint64_t(y) * width_ + uint64_t(x), uint64_t(index));
  }
  float get_1d() override { return rng_.next_float(); }
  void get_2d(float& u1, float& u2) override {
    u1 = rng_.next_float();
    u2 = rng_.next_float();
  }
  void get_pixel_2d(float& dx, float& dy) override { get_2d(dx, dy); }

 private:
  uint64_t seed_, width_;
};

// durer's uniform pixel sampling: the pixel position by the settings' pattern (regular grid
// centres, random, a jittered grid, or the pixel's scrambled (0,2)-sequence, stratified at
// every prefix: Kollig and Keller 2002), and the lens (get_2d) and shutter (get_1d) stratified
// over the pixel's samples. One sample alone sits at the pixel's centre unless random.
class PixelPatternSampler final : public Sampler {
 public:
  explicit PixelPatternSampler(const RenderSettings& settings)
      : pattern_(settings.pixel_pattern), seed_(settings.seed), width_(uint64_t(settings.width)) {}
  void start_pixel_sample(int x, int y, int index, int count) override {
    pixel_ = uint64_t(y) * width_ + uint64_t(x);
    index_ = index;
    count_ = count;
    rng_ = Pcg32::for_sample(seed_, pixel_, uint64_t(index));
  }
  void get_pixel_2d(float& dx, float& dy) override {
    if (pattern_ == SamplePattern::Sobol)
      sobol_02(uint32_t(index_), pixel_scramble(seed_, pixel_), dx, dy);
    else
      pattern_sample(pattern_, index_, count_, rng_, dx, dy);
  }
  void get_2d(float& u1, float& u2) override { pattern_sample(SamplePattern::Stratified, index_, count_, rng_, u1, u2); }
  float get_1d() override { return (float(index_) + rng_.next_float()) / float(count_); }

 private:
  SamplePattern pattern_;
  uint64_t seed_, width_;
  uint64_t pixel_ = 0;
  int index_ = 0, count_ = 1;
};

}  // namespace durer
