// Sample warps: maps from the unit square to disks, lobes and cones, with their densities,
// and the sample patterns of one pixel or one light (regular, random, stratified).
#pragma once

#include <cmath>

#include "renderer/random.h"
#include "renderer/vector.h"

namespace durer {

constexpr float kPi = 3.14159265358979323846f;
constexpr float kInvPi = 0.31830988618379067154f;

// Shirley & Chiu, "A Low Distortion Map Between Disk and Square" (JGT 1997): keeps strata
// of the square compact on the disk, so stratified lens and light samples stay stratified.
inline void concentric_disk(float u1, float u2, float& x, float& y) {
  const float a = 2.0f * u1 - 1.0f, b = 2.0f * u2 - 1.0f;
  if (a == 0 && b == 0) {
    x = y = 0;
    return;
  }
  float r, phi;
  if (std::fabs(a) > std::fabs(b)) {
    r = a;
    phi = (kPi / 4.0f) * (b / a);
  } else {
    r = b;
    phi = (kPi / 2.0f) - (kPi / 4.0f) * (a / b);
  }
  x = r * std::cos(phi);
  y = r * std::sin(phi);
}

// Directions around +z distributed as cos^n(alpha): the Phong lobe (Phong 1975, sampled as
// in Lafortune & Willems 1994). pdf = (n + 1) / (2 pi) cos^n(alpha) per steradian.
inline Vec3 sample_cosine_power(float u1, float u2, float n) {
  const float cos_a = std::pow(u1, 1.0f / (n + 1.0f));
  const float sin_a = std::sqrt(std::max(0.0f, 1.0f - cos_a * cos_a));
  const float phi = 2.0f * kPi * u2;
  return {sin_a * std::cos(phi), sin_a * std::sin(phi), cos_a};
}
inline float cosine_power_pdf(float cos_alpha, float n) {
  return cos_alpha <= 0 ? 0.0f : (n + 1.0f) / (2.0f * kPi) * std::pow(cos_alpha, n);
}

// Uniform directions in the cone of half-angle acos(cos_max) around +z.
inline Vec3 sample_uniform_cone(float u1, float u2, float cos_max) {
  const float cos_t = 1.0f - u1 * (1.0f - cos_max);
  const float sin_t = std::sqrt(std::max(0.0f, 1.0f - cos_t * cos_t));
  const float phi = 2.0f * kPi * u2;
  return {sin_t * std::cos(phi), sin_t * std::sin(phi), cos_t};
}
inline float uniform_cone_pdf(float cos_max) { return 1.0f / (2.0f * kPi * (1.0f - cos_max)); }

// How N samples cover the unit square.
enum class SamplePattern {
  Regular,     // centres of a k x k grid (k = ceil(sqrt N)): no noise, but aliasing and banding
  Random,      // independent uniform samples
  Stratified,  // one jittered sample per grid cell
  Sobol,       // pixels only: the (0,2)-sequence, scrambled per pixel; every prefix is stratified
};

// The first two dimensions of Sobol's sequence, a (0,2)-sequence in base 2 (Sobol' 1967; as
// in Kollig & Keller, "Efficient Multidimensional Sampling", 2002): the first 2^m points
// put one point in each of the 2^m elementary intervals of every shape (2^m x 1, ...,
// 1 x 2^m), so a pixel's samples are stratified however many of them an adaptive sampler
// takes. The first dimension is the van der Corput radical inverse; the second has the
// direction numbers v_1 = 1/2, v_k = v_(k-1) xor v_(k-1)/2. A random digital shift (xor
// with `scramble`, one per pixel) keeps the net property and decorrelates the pixels.
inline void sobol_02(uint32_t index, uint64_t scramble, float& u1, float& u2) {
  uint32_t x = index;
  x = (x << 16) | (x >> 16);
  x = ((x & 0x00ff00ffu) << 8) | ((x & 0xff00ff00u) >> 8);
  x = ((x & 0x0f0f0f0fu) << 4) | ((x & 0xf0f0f0f0u) >> 4);
  x = ((x & 0x33333333u) << 2) | ((x & 0xccccccccu) >> 2);
  x = ((x & 0x55555555u) << 1) | ((x & 0xaaaaaaaau) >> 1);
  uint32_t y = 0;
  for (uint32_t v = 1u << 31; index != 0; index >>= 1, v ^= v >> 1)
    if (index & 1u) y ^= v;
  x ^= uint32_t(scramble);
  y ^= uint32_t(scramble >> 32);
  u1 = float(x >> 8) * (1.0f / 16777216.0f);  // 24 bits: never 1
  u2 = float(y >> 8) * (1.0f / 16777216.0f);
}

// The digital shift of one pixel's Sobol' points: a pure function of (seed, pixel).
inline uint64_t pixel_scramble(uint64_t seed, uint64_t pixel) {
  return mix64(mix64(seed ^ 0x243f6a8885a308d3ull) ^ (pixel + 0x13198a2e03707344ull));
}

// k = ceil(sqrt(n)), the side of the smallest square grid with n cells; in integers after
// a float estimate (exact for any sample count), since it is evaluated for every sample.
inline int grid_size(int n) {
  int k = int(std::sqrt(float(n)));
  while (k * k < n) ++k;
  while (k > 1 && (k - 1) * (k - 1) >= n) --k;
  return k;
}

// The sample in cell (cx, cy) of a k x k grid: its centre (Regular) or a point jittered in it
// (Stratified; x drawn before y). pattern_sample's grid patterns, and callers that walk the
// cells in order without its per-sample division.
inline void grid_cell_sample(SamplePattern pattern, int cx, int cy, int k, Pcg32& rng, float& u1, float& u2) {
  const float jx = pattern == SamplePattern::Stratified ? rng.next_float() : 0.5f;
  const float jy = pattern == SamplePattern::Stratified ? rng.next_float() : 0.5f;
  u1 = (float(cx) + jx) / float(k);
  u2 = (float(cy) + jy) / float(k);
}

// Sample `index` of `count` of the pattern, drawing jitter from `rng`. Non-square counts
// use the k x k grid with k = ceil(sqrt(count)) and its first `count` cells in a
// scrambled order, so they still spread over the square.
inline void pattern_sample(SamplePattern pattern, int index, int count, Pcg32& rng, float& u1, float& u2) {
  // Sobol needs one scramble for all the samples of a set, which a pixel has (see
  // PixelPatternSampler, renderer/sampler.h) and this per-sample call does not: here it is
  // stratified.
  if (pattern == SamplePattern::Sobol) pattern = SamplePattern::Stratified;
  if (pattern == SamplePattern::Random || count == 1) {
    if (pattern == SamplePattern::Regular) {
      u1 = u2 = 0.5f;
    } else {
      u1 = rng.next_float();
      u2 = rng.next_float();
    }
    return;
  }
  const int k = grid_size(count);
  int cell = index;
  if (k * k != count) cell = int((uint64_t(index) * 2654435761u) % uint64_t(k * k));  // spread over cells
  grid_cell_sample(pattern, cell % k, cell / k, k, rng, u1, u2);
}

}  // namespace durer
