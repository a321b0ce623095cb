// Texture files and the bounded texture cache (io/oiio_texture.h): texels kept at the image's
// bit depth, sRGB stored linear, the cache's bound, and images that do not depend on it.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "io/oiio_texture.h"
#include "io/scene_loader.h"
#include "tests/test_support.h"

namespace {

namespace fs = std::filesystem;
using durer::TextureSampling;

// A binary PPM (P6, 8 bits) of `rgb`, rows top to bottom.
std::string ppm(int width, int height, const std::vector<unsigned char>& rgb) {
  std::string s = "P6\n" + std::to_string(width) + " " + std::to_string(height) + "\n255\n";
  s.append(reinterpret_cast<const char*>(rgb.data()), rgb.size());
  return s;
}

std::vector<unsigned char> random_bytes(size_t n, unsigned seed) {
  std::mt19937 rng(seed);
  std::vector<unsigned char> bytes(n);
  for (auto& b : bytes) b = static_cast<unsigned char>(rng() & 0xff);
  return bytes;
}

std::shared_ptr<const durer::Texture> texture_of(const std::string& encoded, bool srgb, TextureSampling sampling = {}) {
  return durer::texture_from_encoded_image("test", "image.ppm", reinterpret_cast<const unsigned char*>(encoded.data()),
                                           encoded.size(), srgb, sampling);
}

double srgb_to_linear(double v) { return v <= 0.04045 ? v / 12.92 : std::pow((v + 0.055) / 1.055, 2.4); }

// Bilinear between texel centres with repeat wrapping, of texel values v(x, y): what the float
// decode gave (OIIO's convention: texel i's centre at s = (i + 0.5) / width).
template <class Value>
double bilinear(int width, int height, float s, float t, Value v) {
  const double x = double(s) * width - 0.5, y = double(t) * height - 0.5;
  const double x0 = std::floor(x), y0 = std::floor(y), fx = x - x0, fy = y - y0;
  auto wrap = [](long i, int n) { return int(((i % n) + n) % n); };
  const int xa = wrap(long(x0), width), xb = wrap(long(x0) + 1, width);
  const int ya = wrap(long(y0), height), yb = wrap(long(y0) + 1, height);
  return (1 - fy) * ((1 - fx) * v(xa, ya) + fx * v(xb, ya)) + fy * ((1 - fx) * v(xa, yb) + fx * v(xb, yb));
}

TEST(TextureFiles, EightBitDataReadsBackItsTexelsAndFiltersAsTheFloatDecode) {
  const int w = 97, h = 61;  // neither a multiple of the 64-texel tile
  const std::vector<unsigned char> rgb = random_bytes(size_t(w) * h * 3, 1);
  TextureSampling nearest;
  nearest.nearest = true;
  const auto exact = texture_of(ppm(w, h, rgb), false, nearest);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const durer::TextureSample v = exact->lookup((x + 0.5f) / w, (y + 0.5f) / h);
      const unsigned char* p = &rgb[(size_t(y) * w + x) * 3];
      ASSERT_NEAR(v.rgb.x, p[0] / 255.0, 1e-6) << x << "," << y;
      ASSERT_NEAR(v.rgb.y, p[1] / 255.0, 1e-6) << x << "," << y;
      ASSERT_NEAR(v.rgb.z, p[2] / 255.0, 1e-6) << x << "," << y;
      ASSERT_EQ(v.alpha, 1.0f);
    }
  const auto filtered = texture_of(ppm(w, h, rgb), false);
  std::mt19937 rng(2);
  std::uniform_real_distribution<float> u(-0.5f, 1.5f);
  for (int i = 0; i < 2000; ++i) {
    const float s = u(rng), t = u(rng);
    const double expected = bilinear(w, h, s, t, [&](int x, int y) { return rgb[(size_t(y) * w + x) * 3 + 1] / 255.0; });
    ASSERT_NEAR(filtered->lookup(s, t).rgb.y, expected, 1e-5) << s << "," << t;
  }
}

TEST(TextureFiles, SrgbColourHoldsEveryEightBitCodeWithinItsStatedTolerance) {
  // 16 x 16 texels: every code once in red, reversed in green.
  std::vector<unsigned char> rgb(256 * 3);
  for (int c = 0; c < 256; ++c) rgb[size_t(c) * 3] = rgb[size_t(c) * 3 + 2] = (unsigned char)c, rgb[size_t(c) * 3 + 1] = (unsigned char)(255 - c);
  TextureSampling nearest;
  nearest.nearest = true;
  const auto t = texture_of(ppm(16, 16, rgb), true, nearest);
  for (int c = 0; c < 256; ++c) {
    const durer::TextureSample v = t->lookup((c % 16 + 0.5f) / 16, (c / 16 + 0.5f) / 16);
    // 16-bit linear: within half a step of 1/65535 (7.6e-6) plus OCIO's curve, against
    // IEC 61966-2-1 in double. 8-bit linear storage would miss the dark codes by up to 2e-3.
    ASSERT_NEAR(v.rgb.x, srgb_to_linear(c / 255.0), 1e-5) << c;
    ASSERT_NEAR(v.rgb.y, srgb_to_linear((255 - c) / 255.0), 1e-5) << c;
  }
  // Bilinear filtering interpolates the linear values, not the encoded ones.
  const auto filtered = texture_of(ppm(16, 16, rgb), true);
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  for (int i = 0; i < 500; ++i) {
    const float s = u(rng), tt = u(rng);
    const double expected =
        bilinear(16, 16, s, tt, [&](int x, int y) { return srgb_to_linear(rgb[size_t(y * 16 + x) * 3] / 255.0); });
    ASSERT_NEAR(filtered->lookup(s, tt).rgb.x, expected, 1e-5) << s << "," << tt;
  }
}

// Reads every texel of `t` (w x h) once.
void touch_every_texel(const durer::Texture& t, int w, int h) {
  TextureSampling nearest;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) (void)t.lookup((x + 0.5f) / w, (y + 0.5f) / h);
}

TEST(TextureFiles, AnEightBitTextureCostsItsEightBitSizeInTheCache) {
  const int w = 256, h = 256;
  TextureSampling nearest;
  nearest.nearest = true;
  const int64_t before = durer::texture_cache_bytes_in_use();
  const auto t = texture_of(ppm(w, h, random_bytes(size_t(w) * h * 3, 4)), false, nearest);
  touch_every_texel(*t, w, h);
  const double held = double(durer::texture_cache_bytes_in_use() - before);
  const double eight_bit = double(w) * h * 3;  // 196,608 bytes; as float RGBA it was 1 MiB
  // The earlier tests' last tiles, which the per-thread micro-cache kept until now, may have
  // been freed meanwhile: the difference can fall short by two of them.
  EXPECT_GE(held, 0.8 * eight_bit);
  EXPECT_LE(held, 1.25 * eight_bit);
}

TEST(TextureFiles, TheTilesOfATextureGoWithIt) {
  const int w = 256, h = 256;
  const int64_t before = durer::texture_cache_bytes_in_use();
  {
    const auto t = texture_of(ppm(w, h, random_bytes(size_t(w) * h * 3, 5)), false);
    touch_every_texel(*t, w, h);
    EXPECT_GE(durer::texture_cache_bytes_in_use() - before, int64_t(0.8 * w * h * 3));
  }
  // Only the tiles the per-thread micro-cache still refers to (two) may stay.
  EXPECT_LE(durer::texture_cache_bytes_in_use() - before, 2 * 64 * 64 * 3 + 1024);
}

TEST(TextureFiles, ACacheSmallerThanTheTexturesGivesTheSameLookups) {
  const int w = 1024, h = 1024;  // 3 MB of texels
  const std::string encoded = ppm(w, h, random_bytes(size_t(w) * h * 3, 6));
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  std::vector<std::pair<float, float>> points(40000);
  for (auto& p : points) p = {u(rng), u(rng)};
  auto lookups = [&](int cache_mb, int64_t& held) {
    durer::set_texture_cache_megabytes(cache_mb);
    const auto t = texture_of(encoded, false);
    std::vector<float> v;
    for (const auto& [s, tt] : points) {
      const durer::TextureSample x = t->lookup(s, tt);
      v.insert(v.end(), {x.rgb.x, x.rgb.y, x.rgb.z});
    }
    held = durer::texture_cache_bytes_in_use();
    return v;
  };
  const int previous = durer::texture_cache_megabytes();
  int64_t held_small = 0, held_large = 0;
  const std::vector<float> small = lookups(1, held_small);
  const std::vector<float> large = lookups(1024, held_large);
  durer::set_texture_cache_megabytes(previous);
  EXPECT_EQ(small, large);
  EXPECT_LE(held_small, int64_t(1.5 * 1024 * 1024));  // the bound held, tiles were evicted
  EXPECT_GE(held_large, int64_t(w) * h * 3);           // unbounded: every tile stayed
}

TEST(TextureFiles, TheCacheBoundIsAtLeastOneMegabyteAndDefaultsToTheMachine) {
  EXPECT_THROW(durer::set_texture_cache_megabytes(0), std::invalid_argument);
  EXPECT_THROW(durer::set_texture_cache_megabytes(-5), std::invalid_argument);
  EXPECT_GE(durer::default_texture_cache_megabytes(), 64);
}

TEST(TextureFiles, AreWrittenOnceUnderTheirImagesHashAndReused) {
  const std::string folder = durer::testing::temporary_folder("texture-files");
  const char* old = std::getenv("DURER_TEXTURE_CACHE");
  const std::string saved = old ? old : "";
  setenv("DURER_TEXTURE_CACHE", folder.c_str(), 1);
  const std::string encoded = ppm(70, 70, random_bytes(70 * 70 * 3, 8));
  const auto a = texture_of(encoded, false);
  const auto b = texture_of(encoded, true);  // the same bytes as colour: a second file
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(folder)) files.push_back(e.path());
  ASSERT_EQ(files.size(), 2u);  // no temporaries left beside them
  const auto written = fs::last_write_time(files[0]);
  const auto c = texture_of(encoded, false);
  EXPECT_EQ(fs::last_write_time(files[0]), written);
  size_t count = 0;
  for (const auto& e : fs::directory_iterator(folder)) count += e.is_regular_file();
  EXPECT_EQ(count, 2u);
  // A folder that cannot be made is an error naming it.
  const std::string blocked = folder + "/file";
  std::ofstream(blocked) << "x";
  setenv("DURER_TEXTURE_CACHE", (blocked + "/sub").c_str(), 1);
  try {
    texture_of(ppm(3, 3, random_bytes(27, 9)), false);
    ADD_FAILURE() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(blocked + "/sub"), std::string::npos) << e.what();
  }
  if (old) setenv("DURER_TEXTURE_CACHE", saved.c_str(), 1);
  else unsetenv("DURER_TEXTURE_CACHE");
}

// A glTF scene rendered with its textures' tiles in a 1 MB cache, which they exceed (the
// window's 2048 x 2048 JPEGs), and in an unbounded one: the same image, bit for bit.
TEST(TextureFiles, ARenderWithATinyCacheEqualsTheUnboundedRender) {
  const std::string path = durer::testing::test_data_dir() + "/gltf/GlassBrokenWindow/GlassBrokenWindow.glb";
  const int previous = durer::texture_cache_megabytes();
  auto render = [&](int cache_mb, int64_t& held) {
    durer::set_texture_cache_megabytes(cache_mb);
    durer::Scene scene = durer::load_scene(path);
    scene.settings.width = scene.settings.height = 64;
    const durer::Film film = durer::testing::render_with_embree(scene, 2);
    held = durer::texture_cache_bytes_in_use();
    return film;
  };
  int64_t held_small = 0, held_large = 0;
  const durer::Film small = render(1, held_small);
  const durer::Film large = render(4096, held_large);
  durer::set_texture_cache_megabytes(previous);
  EXPECT_LE(held_small, int64_t(1.5 * 1024 * 1024));
  EXPECT_GT(held_large, 2 * held_small);  // the render's tiles do not fit in 1 MB
  ASSERT_EQ(small.pixels().size(), large.pixels().size());
  size_t different = 0;
  for (size_t i = 0; i < small.pixels().size(); ++i) different += !(small.pixels()[i] == large.pixels()[i]);
  EXPECT_EQ(different, 0u);
}

TEST(TextureCacheOption, BadValuesAreOneLineErrors) {
  for (const char* value : {"0", "-1", "lots"}) {
    const durer::testing::CommandResult r =
        durer::testing::run_durer(std::string("render --texture-cache-mb ") + value + " -o /dev/null");
    EXPECT_EQ(r.exit_code, 2) << value;
    EXPECT_NE(r.output.find("--texture-cache-mb"), std::string::npos) << r.output;
    EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
  }
}

}  // namespace
