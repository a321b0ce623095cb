// Samplers: the sample values of one pixel sample, dimension by dimension (pbrt-v4 §8.3). Each
// pixel sample's values come from its own stream, seeded from (seed, pixel, sample index), never
// from the thread or the tile that draws it, so images are bit-identical for any thread count,
// tile size or order. The integrator draws its further dimensions from the same stream.
#pragma once

#include <algorithm>
#include <cstdint>

#include "renderer/random.h"
#include "renderer/render_settings.h"
#include "renderer/sampling.h"

namespace durer {

// A bijection of [0, mask] (mask = 2^b - 1) picked by `key`: rounds of xor with the key,
// multiplication by an odd number and a right xorshift, each invertible on b bits.
inline uint32_t permute_bits(uint32_t x, uint32_t mask, uint64_t key) {
  for (int round = 0; round < 3; ++round) {
    const uint64_t k = mix64(key + uint64_t(round) * 0x9e3779b97f4a7c15ull);
    x = (x ^ uint32_t(k)) & mask;
    x = (x * (uint32_t(k >> 32) | 1u)) & mask;
    x ^= x >> (1 + (k >> 59) % 4);
  }
  return x;
}

// Element i of a permutation of [0, n) picked by `key`: permute_bits on the smallest power of
// two that holds n, walked until it lands below n (cycle-walking, Black and Rogaway, "Ciphers
// with Arbitrary Finite Domains", CT-RSA 2002), which leaves a bijection of [0, n).
inline uint32_t permutation_element(uint32_t i, uint32_t n, uint64_t key) {
  uint32_t mask = n - 1;
  mask |= mask >> 1;
  mask |= mask >> 2;
  mask |= mask >> 4;
  mask |= mask >> 8;
  mask |= mask >> 16;
  do i = permute_bits(i, mask, key);
  while (i >= n);
  return i;
}

// The radical inverse of `index` in base 2 under a nested uniform (Owen) scrambling picked by
// `seed`: every prefix of 2^k points has one point in each interval [j/2^k, (j+1)/2^k), for a
// sampler that does not know in advance how many samples a pixel takes. A digit of the radical
// inverse may be flipped by any function of the digits before it; on the index (whose bit 0 is
// the first digit) x + c and x ^ (x * even) do just that (Laine and Karras, "Stratified Sampling
// for Stochastic Transparency", EGSR 2011; Burley, "Practical Hash-based Owen Scrambling", JCGT
// 2020). With c uniform, each point alone is uniform on [0, 1): the estimate stays unbiased.
inline float owen_scrambled_radical_inverse(uint32_t index, uint64_t seed) {
  const uint64_t k0 = mix64(seed), k1 = mix64(k0);
  uint32_t x = index + uint32_t(k0);
  x ^= x * (uint32_t(k0 >> 32) << 1);
  x ^= x * (uint32_t(k1) << 1);
  x += uint32_t(k1 >> 32);
  x ^= x * 0x2c1b3c6cu;  // even: bit k depends on the bits below it only
  // Reversed, the index's bit 0 is the most significant digit of the radical inverse.
  x = (x << 16) | (x >> 16);
  x = ((x & 0x00ff00ffu) << 8) | ((x & 0xff00ff00u) >> 8);
  x = ((x & 0x0f0f0f0fu) << 4) | ((x & 0xf0f0f0f0u) >> 4);
  x = ((x & 0x33333333u) << 2) | ((x & 0xccccccccu) >> 2);
  x = ((x & 0x55555555u) << 1) | ((x & 0xaaaaaaaau) >> 1);
  return float(x >> 8) * (1.0f / 16777216.0f);  // 24 bits: never 1
}

// The key of one pixel's wavelength strata: a pure function of (seed, pixel), apart from the
// pixel position's scramble.
inline uint64_t wavelength_scramble(uint64_t seed, uint64_t pixel) {
  return mix64(mix64(seed ^ 0x452821e638d01377ull) ^ (pixel + 0xbe5466cf34e90c6cull));
}

// Sample `index` of a pixel's `count` hero-wavelength values: one in each of the `count`
// strata [j/count, (j+1)/count), jittered, the strata dealt to the samples by a permutation of
// the pixel's own (so that the wavelength is independent of the lens and shutter strata, which
// follow the index), and rotated by a random whole number of strata, so each sample alone is
// uniform on [0, 1): stratification lowers the variance of what depends on the wavelength and
// keeps the estimate unbiased (jittered sampling: Cook, "Stochastic Sampling in Computer
// Graphics", TOG 1986; over wavelengths: Wilkie et al., "Hero Wavelength Spectral Sampling",
// EGSR 2014, whose hero is drawn per sample).
inline float stratified_wavelength_sample(int index, int count, uint64_t key) {
  const uint32_t n = uint32_t(std::max(count, 1));
  const uint64_t h = mix64(key ^ mix64(uint64_t(index) + 0x3c6ef372fe94f82bull));
  const uint32_t stratum = (permutation_element(uint32_t(index) % n, n, key) + uint32_t(mix64(key + 1) % n)) % n;
  const float jitter = float(h >> 40) * (1.0f / 16777216.0f);
  return std::min((float(stratum) + jitter) / float(n), 0x1.fffffep-1f);
}

class Sampler {
 public:
  virtual ~Sampler() = default;
  // Sample `index` of the `count` the pixel (x, y) takes: seeds the sample's stream.
  virtual void start_pixel_sample(int x, int y, int index, int count) = 0;
  virtual float get_1d() = 0;
  virtual void get_2d(float& u1, float& u2) = 0;
  // The sample's position within its pixel, in [0,1)^2.
  virtual void get_pixel_2d(float& dx, float& dy) = 0;
  // The hero wavelength's sample value in [0, 1), or a negative value for "draw it from the
  // stream" (SampleContext::wavelength_u). It draws nothing from the stream, so the other
  // dimensions are the same with or without it.
  virtual float get_wavelength() = 0;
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
  float get_wavelength() override { return -1.0f; }

 private:
  uint64_t seed_, width_;
};

// durer's uniform pixel sampling: the pixel position by the settings' pattern (regular grid
// centres, random, a jittered grid, or the pixel's scrambled (0,2)-sequence, stratified at
// every prefix: Kollig and Keller 2002), the lens (get_2d) and shutter (get_1d) stratified
// over the pixel's samples, and the hero wavelength (get_wavelength) in strata of its own
// unless the settings ask for independent wavelengths. One sample alone sits at the pixel's
// centre unless random.
class PixelPatternSampler final : public Sampler {
 public:
  explicit PixelPatternSampler(const RenderSettings& settings)
      : pattern_(settings.pixel_pattern),
        seed_(settings.seed),
        width_(uint64_t(settings.width)),
        stratified_wavelengths_(settings.stratified_wavelengths) {}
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
  float get_wavelength() override {
    if (!stratified_wavelengths_) return -1.0f;
    return stratified_wavelength_sample(index_, count_, wavelength_scramble(seed_, pixel_));
  }

 private:
  SamplePattern pattern_;
  uint64_t seed_, width_;
  bool stratified_wavelengths_;
  uint64_t pixel_ = 0;
  int index_ = 0, count_ = 1;
};

}  // namespace durer
