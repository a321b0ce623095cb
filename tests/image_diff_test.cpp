// durer diff: idiff-style thresholds, the noise-aware z-tests, the reports and the CLI's exit codes.
#include "io/image_diff.h"

#include <sys/wait.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>

#include "tests/test_support.h"

namespace fs = std::filesystem;

namespace durer {
namespace {

struct TestImage {
  int width = 0, height = 0;
  std::vector<std::string> channels{"R", "G", "B"};
  std::vector<float> pixels;

  TestImage(int w, int h, float value, std::vector<std::string> names = {"R", "G", "B"})
      : width(w), height(h), channels(std::move(names)), pixels(size_t(w) * h * channels.size(), value) {}
  int nchannels() const { return int(channels.size()); }
  float& at(int x, int y, int c) { return pixels[(size_t(y) * width + x) * channels.size() + c]; }
  float at(int x, int y, int c) const { return pixels[(size_t(y) * width + x) * channels.size() + c]; }
  TestImage scaled(float factor) const {
    TestImage out = *this;
    for (float& v : out.pixels) v *= factor;
    return out;
  }
};

void write_exr(const std::string& path, const TestImage& image) {
  auto out = OIIO::ImageOutput::create(path);
  ASSERT_TRUE(out) << OIIO::geterror();
  OIIO::ImageSpec spec(image.width, image.height, image.nchannels(), OIIO::TypeDesc::FLOAT);
  spec.channelnames = image.channels;
  spec.alpha_channel = -1;
  ASSERT_TRUE(out->open(path, spec) && out->write_image(OIIO::TypeDesc::FLOAT, image.pixels.data()) && out->close())
      << out->geterror();
}

// 0.2 / 0.8 squares of `square` pixels.
TestImage checkerboard(int w, int h, int square) {
  TestImage image(w, h, 0.0f);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < 3; ++c) image.at(x, y, c) = ((x / square + y / square) % 2) ? 0.8f : 0.2f;
  return image;
}

// The image moved one pixel to the right, its first column repeated.
TestImage shifted_right(const TestImage& in) {
  TestImage out = in;
  for (int y = 0; y < in.height; ++y)
    for (int x = 1; x < in.width; ++x)
      for (int c = 0; c < in.nchannels(); ++c) out.at(x, y, c) = in.at(x - 1, y, c);
  return out;
}

// A smooth "true image" in [0.3, 0.9] and a per-pixel noise level sigma in [lo, hi].
TestImage truth_image(int w, int h) {
  TestImage image(w, h, 0.0f);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < 3; ++c) image.at(x, y, c) = 0.3f + 0.6f * float(x + y + 7 * c) / float(w + h + 14);
  return image;
}
TestImage sigma_image(int w, int h, float lo, float hi) {
  TestImage image(w, h, 0.0f);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < 3; ++c) image.at(x, y, c) = lo + (hi - lo) * float((x * 7 + y * 13 + c * 5) % 32) / 31.0f;
  return image;
}
TestImage plus_noise(const TestImage& mean, const TestImage& sigma, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  TestImage out = mean;
  for (size_t i = 0; i < out.pixels.size(); ++i) out.pixels[i] = float(mean.pixels[i] + sigma.pixels[i] * normal(rng));
  return out;
}
TestImage squared(const TestImage& sigma, float factor = 1.0f) {
  TestImage out = sigma;
  for (float& v : out.pixels) v = v * v * factor;
  return out;
}

std::string quoted(const std::string& s) { return "'" + s + "'"; }

class ImageDiff : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = durer::testing::temporary_folder("image-diff"); }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  std::string path(const std::string& name) const { return (fs::path(dir_) / name).string(); }
  std::string save(const std::string& name, const TestImage& image) {
    const std::string p = path(name);
    write_exr(p, image);
    return p;
  }
  std::string dir_;
};

TEST_F(ImageDiff, identical_images_pass_with_zero_error) {
  const std::string a = save("a.exr", checkerboard(32, 24, 4));
  const std::string b = save("b.exr", checkerboard(32, 24, 4));
  const DiffResult r = compare_images(a, b);
  EXPECT_EQ(r.verdict, DiffVerdict::Pass);
  EXPECT_EQ(r.stats.max_abs_error, 0.0);
  EXPECT_EQ(r.stats.rmse, 0.0);
  EXPECT_TRUE(std::isinf(r.stats.psnr));
  EXPECT_EQ(r.stats.pixels, 32u * 24u);
  EXPECT_EQ(r.stats.channels, 3);
  EXPECT_EQ(r.summary_line.rfind("PASS", 0), 0u) << r.summary_line;

  const auto cli = durer::testing::run_durer("diff " + quoted(a) + " " + quoted(b));
  EXPECT_EQ(cli.exit_code, 0) << cli.output;
  EXPECT_NE(cli.output.find("\nPASS"), std::string::npos) << cli.output;
}

TEST_F(ImageDiff, one_wrong_channel_gives_the_statistics_their_formulas_predict) {
  TestImage ref(16, 8, 0.5f);
  TestImage test = ref;
  test.at(5, 3, 1) = 0.75f;
  const DiffResult r = compare_images(save("ref.exr", ref), save("test.exr", test));
  const double n = 16.0 * 8.0 * 3.0;
  EXPECT_DOUBLE_EQ(r.stats.max_abs_error, 0.25);
  EXPECT_EQ(r.stats.max_x, 5);
  EXPECT_EQ(r.stats.max_y, 3);
  EXPECT_EQ(r.stats.max_channel, 1);
  EXPECT_DOUBLE_EQ(r.stats.mean_abs_error, 0.25 / n);
  EXPECT_DOUBLE_EQ(r.stats.rmse, std::sqrt(0.0625 / n));
  EXPECT_DOUBLE_EQ(r.stats.relative_mse, 0.0625 / (0.25 + 0.01) / n);
  EXPECT_NEAR(r.stats.psnr, 20.0 * std::log10(1.0 / std::sqrt(0.0625 / n)), 1e-9);
  EXPECT_EQ(r.stats.pixels_over_fail, 1u);
  EXPECT_DOUBLE_EQ(r.stats.fraction_over_fail, 1.0 / 128.0);
  // 1 of 128 pixels (0.78%) is under the 1% allowance: only a warning.
  EXPECT_EQ(r.verdict, DiffVerdict::Warn);
  DiffOptions strict;
  strict.thresholds.hard_fail = 0.2f;
  EXPECT_EQ(compare_images(path("ref.exr"), path("test.exr"), strict).verdict, DiffVerdict::Fail);
}

TEST_F(ImageDiff, checkerboard_shifted_one_pixel_fails_default_thresholds) {
  // 8-pixel squares on 64 columns: 7 of every 64 pixels change by 0.6 when shifted.
  const std::string ref = save("ref.exr", checkerboard(64, 64, 8));
  const std::string test = save("test.exr", shifted_right(checkerboard(64, 64, 8)));
  const DiffResult r = compare_images(ref, test);
  EXPECT_EQ(r.verdict, DiffVerdict::Fail);
  EXPECT_DOUBLE_EQ(r.stats.fraction_over_fail, 7.0 / 64.0);
  EXPECT_NEAR(r.stats.max_abs_error, 0.6, 1e-6);

  DiffOptions loose;
  loose.thresholds.fail_percent = 11.0f;  // 10.94% of pixels fail: allowed
  EXPECT_NE(compare_images(ref, test, loose).verdict, DiffVerdict::Fail);
  loose.thresholds.fail_percent = 10.9f;
  EXPECT_EQ(compare_images(ref, test, loose).verdict, DiffVerdict::Fail);
  loose = {};
  loose.thresholds.fail = 0.61f;  // above every pixel's error
  EXPECT_EQ(compare_images(ref, test, loose).verdict, DiffVerdict::Warn);
  loose.thresholds.warn = 0.61f;
  EXPECT_EQ(compare_images(ref, test, loose).verdict, DiffVerdict::Pass);

  EXPECT_EQ(durer::testing::run_durer("diff " + quoted(ref) + " " + quoted(test)).exit_code, 1);
  EXPECT_EQ(durer::testing::run_durer("diff --failpercent 11 " + quoted(ref) + " " + quoted(test)).exit_code, 0);
  EXPECT_EQ(durer::testing::run_durer("diff --fail 0.61 " + quoted(ref) + " " + quoted(test)).exit_code, 0);
}

TEST_F(ImageDiff, two_percent_brighter_fails_and_one_percent_brighter_passes) {
  const TestImage ref(32, 32, 0.9f);
  const std::string r = save("ref.exr", ref);
  const std::string two = save("two.exr", ref.scaled(1.02f));  // +0.018 > 0.016 everywhere
  const std::string one = save("one.exr", ref.scaled(1.01f));  // +0.009 < 0.016 everywhere
  const DiffResult brighter = compare_images(r, two);
  EXPECT_EQ(brighter.verdict, DiffVerdict::Fail);
  EXPECT_NEAR(brighter.stats.max_abs_error, 0.018, 1e-6);
  EXPECT_DOUBLE_EQ(brighter.stats.fraction_over_fail, 1.0);
  const DiffResult slightly = compare_images(r, one);
  EXPECT_EQ(slightly.verdict, DiffVerdict::Warn);  // over idiff's warn 1e-6, under fail
  EXPECT_EQ(slightly.stats.pixels_over_fail, 0u);

  DiffOptions options;
  options.thresholds.fail = 0.019f;
  EXPECT_EQ(compare_images(r, two, options).verdict, DiffVerdict::Warn);
  options.thresholds.warn = 0.019f;
  EXPECT_EQ(compare_images(r, two, options).verdict, DiffVerdict::Pass);
  options = {};
  options.thresholds.hard_fail = 0.005f;
  EXPECT_EQ(compare_images(r, one, options).verdict, DiffVerdict::Fail);

  const auto fail = durer::testing::run_durer("diff " + quoted(r) + " " + quoted(two));
  EXPECT_EQ(fail.exit_code, 1) << fail.output;
  EXPECT_NE(fail.output.find("\nFAIL: "), std::string::npos) << fail.output;
  const auto warn = durer::testing::run_durer("diff " + quoted(r) + " " + quoted(one));
  EXPECT_EQ(warn.exit_code, 0) << warn.output;
  EXPECT_NE(warn.output.find("\nWARN: "), std::string::npos) << warn.output;
  EXPECT_EQ(durer::testing::run_durer("diff --hardfail 0.005 " + quoted(r) + " " + quoted(one)).exit_code, 1);
}

TEST_F(ImageDiff, gaussian_noise_fails_or_passes_as_the_thresholds_say) {
  const double sigma = 0.01;
  const TestImage ref(128, 128, 0.5f);
  const TestImage noisy = plus_noise(ref, TestImage(128, 128, float(sigma)), 7);
  const std::string r = save("ref.exr", ref), t = save("noisy.exr", noisy);
  const DiffResult d = compare_images(r, t);
  // A pixel fails when any of 3 channels' |N(0, sigma)| > 1.6 sigma.
  const double q = 1.0 - std::pow(1.0 - std::erfc(1.6 / std::sqrt(2.0)), 3);
  const double pixels = 128.0 * 128.0;
  EXPECT_NEAR(d.stats.fraction_over_fail, q, 4.0 * std::sqrt(q * (1 - q) / pixels));
  EXPECT_NEAR(d.stats.rmse, sigma, 0.03 * sigma);
  EXPECT_NEAR(d.stats.mean_abs_error, sigma * std::sqrt(2.0 / M_PI), 0.03 * sigma);
  EXPECT_EQ(d.verdict, DiffVerdict::Fail);  // about 29% of pixels over 0.016

  DiffOptions options;
  options.thresholds.fail_percent = float(100.0 * q + 2.0);
  EXPECT_EQ(compare_images(r, t, options).verdict, DiffVerdict::Warn);
  options.thresholds.fail_percent = float(100.0 * q - 2.0);
  EXPECT_EQ(compare_images(r, t, options).verdict, DiffVerdict::Fail);
  options = {};
  options.thresholds.fail = float(7.0 * sigma);  // 7 sigma: about 1e-7 expected exceedances in 49152 values
  EXPECT_EQ(compare_images(r, t, options).verdict, DiffVerdict::Warn);
}

TEST_F(ImageDiff, different_sizes_are_an_error_naming_the_files) {
  const std::string a = save("a.exr", TestImage(16, 16, 0.5f));
  const std::string b = save("b.exr", TestImage(16, 15, 0.5f));
  try {
    compare_images(a, b);
    FAIL() << "expected ImageDiffError";
  } catch (const ImageDiffError& e) {
    EXPECT_NE(std::string(e.what()).find(a), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(b), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("16x15"), std::string::npos) << e.what();
  }
  const auto cli = durer::testing::run_durer("diff " + quoted(a) + " " + quoted(b));
  EXPECT_EQ(cli.exit_code, 2) << cli.output;
  EXPECT_NE(cli.output.find("differ in size"), std::string::npos) << cli.output;
}

TEST_F(ImageDiff, different_channel_counts_are_an_error_unless_the_names_pair_up) {
  const std::string rgb = save("rgb.exr", TestImage(8, 8, 0.5f));
  const std::string grey = save("y.exr", TestImage(8, 8, 0.5f, {"Y"}));
  EXPECT_THROW(compare_images(rgb, grey), ImageDiffError);
  const auto cli = durer::testing::run_durer("diff " + quoted(rgb) + " " + quoted(grey));
  EXPECT_EQ(cli.exit_code, 2) << cli.output;
  EXPECT_NE(cli.output.find("channel mismatch"), std::string::npos) << cli.output;

  // RGBA against RGB: R, G, B are named in both, so they are compared and A is noted.
  TestImage rgba(8, 8, 0.5f, {"R", "G", "B", "A"});
  for (int y = 0; y < 8; ++y)
    for (int x = 0; x < 8; ++x) rgba.at(x, y, 3) = 1.0f;
  const DiffResult r = compare_images(rgb, save("rgba.exr", rgba));
  EXPECT_EQ(r.verdict, DiffVerdict::Pass);
  EXPECT_EQ(r.stats.channels, 3);
  EXPECT_NE(r.stats.channel_note.find("A only in the test"), std::string::npos) << r.stats.channel_note;
}

TEST_F(ImageDiff, a_test_image_lacking_channels_of_the_reference_is_an_error) {
  const std::string rgb = save("rgb.exr", TestImage(8, 8, 0.5f));
  const std::string red = save("r.exr", TestImage(8, 8, 0.5f, {"R"}));
  const std::string rgba = save("rgba.exr", TestImage(8, 8, 0.5f, {"R", "G", "B", "A"}));
  for (const auto& [reference, test] : {std::pair{rgb, red}, std::pair{rgba, rgb}}) {
    const auto cli = durer::testing::run_durer("diff " + quoted(reference) + " " + quoted(test));
    EXPECT_EQ(cli.exit_code, 2) << cli.output;
    EXPECT_NE(cli.output.find("test image " + test + " lacks"), std::string::npos) << cli.output;
  }
}

TEST_F(ImageDiff, non_finite_values_fail_unless_allowed) {
  TestImage ref(20, 10, 0.5f);
  TestImage one_nan = ref;
  one_nan.at(3, 2, 1) = NAN;  // one pixel of 200: under --failpercent 1
  TestImage inf_ref = ref;
  inf_ref.at(5, 5, 0) = INFINITY;
  const std::string r = save("ref.exr", ref), nan_test = save("nan.exr", one_nan), inf = save("inf.exr", inf_ref);
  for (const auto& [reference, test, where] : {std::tuple{r, nan_test, "NaN at (3, 2, G) in the test"},
                                               std::tuple{inf, r, "inf at (5, 5, R) in the reference"},
                                               std::tuple{nan_test, nan_test, "NaN at (3, 2, G) in the reference"}}) {
    const auto cli = durer::testing::run_durer("diff " + quoted(reference) + " " + quoted(test));
    EXPECT_EQ(cli.exit_code, 1) << cli.output;
    EXPECT_NE(cli.output.find(std::string("FAIL: ")), std::string::npos) << cli.output;
    EXPECT_NE(cli.output.find(where), std::string::npos) << cli.output;
  }
  const DiffResult counted = compare_images(r, nan_test);
  EXPECT_EQ(counted.verdict, DiffVerdict::Fail);
  EXPECT_EQ(counted.stats.nonfinite_reference, 0u);
  EXPECT_EQ(counted.stats.nonfinite_test, 1u);
  // Allowed, they are compared as idiff compares them: NaN against NaN is no error.
  const auto same = durer::testing::run_durer("diff --allow-nonfinite " + quoted(nan_test) + " " + quoted(nan_test));
  EXPECT_EQ(same.exit_code, 0) << same.output;
  EXPECT_NE(same.output.find("PASS"), std::string::npos) << same.output;
  const auto one = durer::testing::run_durer("diff --allow-nonfinite " + quoted(r) + " " + quoted(nan_test));
  EXPECT_EQ(one.exit_code, 0) << one.output;
  EXPECT_NE(one.output.find("WARN"), std::string::npos) << one.output;
}

TEST_F(ImageDiff, thresholds_that_are_not_finite_numbers_are_errors_naming_the_option) {
  const std::string a = save("a.exr", TestImage(8, 8, 0.5f));
  DiffOptions nan_fail;
  nan_fail.thresholds.fail = NAN;
  EXPECT_THROW(compare_images(a, a, nan_fail), std::invalid_argument);
  for (const char* option : {"--fail nan", "--fail inf", "--fail -1", "--failpercent nan", "--failpercent 101",
                             "--warn nan", "--warnpercent -0.5", "--hardfail nan", "--hardwarn nan"}) {
    const auto cli = durer::testing::run_durer(std::string("diff ") + option + " " + quoted(a) + " " + quoted(a));
    EXPECT_EQ(cli.exit_code, 2) << option << ": " << cli.output;
    const std::string name = std::string(option).substr(0, std::string(option).find(' '));
    EXPECT_NE(cli.output.find(name), std::string::npos) << option << ": " << cli.output;
    EXPECT_EQ(cli.output.find("PASS"), std::string::npos) << option << ": " << cli.output;
  }
}

TEST_F(ImageDiff, unreadable_files_are_an_error) {
  const std::string good = save("good.exr", TestImage(8, 8, 0.5f));
  const std::string missing = path("missing.exr");
  const std::string garbage = path("garbage.exr");
  std::ofstream(garbage) << "this is not an OpenEXR file\n";
  EXPECT_THROW(compare_images(good, missing), ImageDiffError);
  EXPECT_THROW(compare_images(garbage, good), ImageDiffError);
  const auto a = durer::testing::run_durer("diff " + quoted(good) + " " + quoted(missing));
  EXPECT_EQ(a.exit_code, 2) << a.output;
  EXPECT_NE(a.output.find(missing), std::string::npos) << a.output;
  const auto b = durer::testing::run_durer("diff " + quoted(garbage) + " " + quoted(good));
  EXPECT_EQ(b.exit_code, 2) << b.output;
  EXPECT_NE(b.output.find(garbage), std::string::npos) << b.output;
}

TEST_F(ImageDiff, fail_verdicts_and_statistics_agree_with_idiff) {
  if (std::system("idiff --help > /dev/null 2>&1") != 0) GTEST_SKIP() << "no idiff on PATH";
  const std::string ref = save("ref.exr", truth_image(48, 40));
  const std::string noisy = save("noisy.exr", plus_noise(truth_image(48, 40), sigma_image(48, 40, 0.002f, 0.03f), 9));
  const std::string shifted = save("shifted.exr", shifted_right(checkerboard(48, 40, 6)));
  const std::string board = save("board.exr", checkerboard(48, 40, 6));
  struct Case {
    std::string a, b;
    float fail, fail_percent, hard_fail;
  };
  const std::vector<Case> cases = {
      {ref, noisy, 0.016f, 1.0f, INFINITY}, {ref, noisy, 0.05f, 1.0f, INFINITY}, {ref, noisy, 0.05f, 5.0f, INFINITY},
      {ref, noisy, 0.05f, 5.0f, 0.08f},     {ref, noisy, 0.1f, 1.0f, INFINITY},  {board, shifted, 0.016f, 12.0f, INFINITY},
      {board, shifted, 0.016f, 16.0f, INFINITY}, {board, shifted, 0.016f, 20.0f, 0.5f}, {ref, ref, 0.016f, 1.0f, INFINITY}};
  int fails = 0;
  for (const Case& k : cases) {
    DiffOptions options;
    options.thresholds.fail = k.fail;
    options.thresholds.fail_percent = k.fail_percent;
    options.thresholds.hard_fail = k.hard_fail;
    const DiffResult r = compare_images(k.a, k.b, options);
    std::string command = "idiff -fail " + std::to_string(k.fail) + " -failpercent " + std::to_string(k.fail_percent);
    if (std::isfinite(k.hard_fail)) command += " -hardfail " + std::to_string(k.hard_fail);
    command += " " + quoted(k.a) + " " + quoted(k.b) + " > /dev/null 2>&1";
    const int status = std::system(command.c_str());
    ASSERT_TRUE(WIFEXITED(status));
    const bool idiff_fails = WEXITSTATUS(status) == 2;  // idiff: 0 pass, 1 warn, 2 fail
    EXPECT_EQ(r.verdict == DiffVerdict::Fail, idiff_fails) << command << "\n" << r.summary_line;
    fails += idiff_fails;
  }
  EXPECT_GT(fails, 2);
  EXPECT_LT(fails, int(cases.size()) - 2);

  // idiff -v prints "  Mean error = m", "  RMS error = r", "  Peak SNR = p", "  Max error  = e @ ...".
  FILE* pipe = popen(("idiff -v " + quoted(ref) + " " + quoted(noisy) + " 2>&1").c_str(), "r");
  ASSERT_TRUE(pipe);
  std::string output;
  char buffer[4096];
  size_t n;
  while ((n = fread(buffer, 1, sizeof buffer, pipe)) > 0) output.append(buffer, n);
  pclose(pipe);
  auto number_after = [&output](const std::string& label) {
    const size_t at = output.find(label);
    return at == std::string::npos ? NAN : std::strtod(output.c_str() + at + label.size(), nullptr);
  };
  const DiffResult r = compare_images(ref, noisy);
  EXPECT_NEAR(number_after("Mean error = "), r.stats.mean_abs_error, 1e-5 * r.stats.mean_abs_error) << output;
  EXPECT_NEAR(number_after("RMS error = "), r.stats.rmse, 1e-5 * r.stats.rmse) << output;
  EXPECT_NEAR(number_after("Peak SNR = "), r.stats.psnr, 1e-4) << output;
  EXPECT_NEAR(number_after("Max error  = "), r.stats.max_abs_error, 1e-5 * r.stats.max_abs_error) << output;
}

// Noise-aware mode. 64x64 RGB: 12288 pixel-channel tests.
class NoiseAwareDiff : public ImageDiff {
 protected:
  static constexpr int kSize = 64;
  const TestImage truth = truth_image(kSize, kSize);
  const TestImage sigma = sigma_image(kSize, kSize, 0.01f, 0.05f);
  DiffOptions noise_options(const std::string& variance) const {
    DiffOptions o;
    o.noise_aware = true;
    o.variance_path = variance;
    o.false_alarm_rate = 0.01;
    return o;
  }
};

TEST_F(NoiseAwareDiff, correct_noisy_renders_pass_at_the_false_alarm_rate) {
  const std::string ref = save("truth.exr", truth);
  const DiffOptions options = noise_options(save("variance.exr", squared(sigma)));
  int passed = 0;
  for (uint64_t seed = 1; seed <= 20; ++seed) {
    const std::string test = save("render.exr", plus_noise(truth, sigma, seed));
    const DiffResult r = compare_images(ref, test, options);
    passed += r.verdict == DiffVerdict::Pass;
    EXPECT_EQ(r.stats.noise.tests, size_t(kSize) * kSize * 3);
    if (seed == 1) {
      EXPECT_EQ(compare_images(ref, test).verdict, DiffVerdict::Fail) << "thresholds reject the noise";
    }
  }
  EXPECT_GE(passed, 18) << "a correct render fails with probability 0.01";
}

TEST_F(NoiseAwareDiff, two_percent_brighter_render_fails) {
  const std::string ref = save("truth.exr", truth);
  const DiffOptions options = noise_options(save("variance.exr", squared(sigma)));
  int failed = 0;
  for (uint64_t seed = 1; seed <= 20; ++seed) {
    const DiffResult r = compare_images(ref, save("render.exr", plus_noise(truth.scaled(1.02f), sigma, seed)), options);
    failed += r.verdict == DiffVerdict::Fail;
    // At sigma 0.01..0.05 a 1.2%-of-0.6 shift is under 1.2 sigma per pixel: only the image-wide test sees it.
    EXPECT_TRUE(r.stats.noise.bias_rejects) << r.summary_line;
  }
  EXPECT_EQ(failed, 20);

  // With enough samples (sigma 0.001) every pixel reveals the bias on its own.
  const TestImage fine = sigma_image(kSize, kSize, 0.001f, 0.001f);
  const DiffOptions fine_options = noise_options(save("fine_variance.exr", squared(fine)));
  const DiffResult r = compare_images(ref, save("fine.exr", plus_noise(truth.scaled(1.02f), fine, 3)), fine_options);
  EXPECT_EQ(r.verdict, DiffVerdict::Fail);
  EXPECT_GT(r.stats.noise.rejected, r.stats.noise.tests / 2);
  EXPECT_EQ(compare_images(ref, save("fine_ok.exr", plus_noise(truth, fine, 3)), fine_options).verdict,
            DiffVerdict::Pass);
}

TEST_F(NoiseAwareDiff, a_local_bias_fails_the_per_pixel_test) {
  TestImage biased = truth;
  for (int y = 20; y < 24; ++y)
    for (int x = 30; x < 34; ++x) biased.at(x, y, 0) += 0.4f;  // 8 sigma or more in 16 pixels
  const DiffResult r = compare_images(save("truth.exr", truth), save("render.exr", plus_noise(biased, sigma, 5)),
                                      noise_options(save("variance.exr", squared(sigma))));
  EXPECT_EQ(r.verdict, DiffVerdict::Fail);
  EXPECT_TRUE(r.stats.noise.per_pixel_rejects);
  EXPECT_GE(r.stats.noise.max_z_x, 30);
  EXPECT_LT(r.stats.noise.max_z_x, 34);
  EXPECT_EQ(r.stats.noise.max_z_channel, 0);
}

TEST_F(NoiseAwareDiff, per_sample_variance_divided_by_test_spp_matches_the_estimate_variance) {
  const int spp = 16;
  const std::string ref = save("truth.exr", truth);
  const std::string test = save("render.exr", plus_noise(truth, sigma, 11));
  const DiffResult by_estimate = compare_images(ref, test, noise_options(save("var_estimate.exr", squared(sigma))));
  DiffOptions per_sample = noise_options(save("var_sample.exr", squared(sigma, float(spp))));
  per_sample.test_spp = spp;
  const DiffResult by_sample = compare_images(ref, test, per_sample);
  ASSERT_EQ(by_estimate.stats.noise.bias_z.size(), 3u);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(by_sample.stats.noise.bias_z[c], by_estimate.stats.noise.bias_z[c], 1e-4);
  EXPECT_NEAR(by_sample.stats.noise.max_abs_z, by_estimate.stats.noise.max_abs_z, 1e-4);
  EXPECT_EQ(by_sample.verdict, by_estimate.verdict);
}

TEST_F(NoiseAwareDiff, a_noisy_reference_is_accounted_for_with_reference_spp) {
  // Reference and test at the same spp: the difference has twice the test's variance.
  const int spp = 16;
  const std::string variance = save("var_sample.exr", squared(sigma, float(spp)));
  int passed_without = 0, passed_with = 0;
  for (uint64_t seed = 1; seed <= 20; ++seed) {
    const std::string ref = save("ref.exr", plus_noise(truth, sigma, 1000 + seed));
    const std::string test = save("render.exr", plus_noise(truth, sigma, seed));
    DiffOptions options = noise_options(variance);
    options.test_spp = spp;
    passed_without += compare_images(ref, test, options).verdict == DiffVerdict::Pass;
    options.reference_spp = spp;
    passed_with += compare_images(ref, test, options).verdict == DiffVerdict::Pass;
  }
  EXPECT_GE(passed_with, 18);
  EXPECT_LE(passed_without, 5) << "ignoring the reference's noise raises false alarms";
}

TEST_F(NoiseAwareDiff, bad_noise_options_are_errors) {
  const std::string ref = save("truth.exr", truth);
  DiffOptions options;
  options.noise_aware = true;
  EXPECT_THROW(compare_images(ref, ref, options), std::invalid_argument);
  options.variance_path = save("small_variance.exr", TestImage(8, 8, 0.01f));
  EXPECT_THROW(compare_images(ref, ref, options), ImageDiffError);
  options.variance_path = save("variance.exr", squared(sigma));
  options.reference_spp = 64;
  EXPECT_THROW(compare_images(ref, ref, options), std::invalid_argument);
  EXPECT_EQ(durer::testing::run_durer("diff --noise-aware " + quoted(ref) + " " + quoted(ref)).exit_code, 2);
}

TEST_F(NoiseAwareDiff, cli_passes_a_correct_render_and_fails_a_biased_one) {
  const int spp = 16;
  const std::string ref = save("truth.exr", truth);
  const std::string variance = save("var_sample.exr", squared(sigma, float(spp)));
  // Seed 2 happens to be one of the 1% of correct renders that fail (image-wide z -3.25 in R);
  // over 1000 seeds 98.7% pass. Seed 3 passes.
  const std::string good = save("good.exr", plus_noise(truth, sigma, 3));
  const std::string bad = save("bad.exr", plus_noise(truth.scaled(1.02f), sigma, 2));
  const std::string flags = "--noise-aware --variance " + quoted(variance) + " --test-spp 16 ";
  const auto pass = durer::testing::run_durer("diff " + flags + quoted(ref) + " " + quoted(good));
  EXPECT_EQ(pass.exit_code, 0) << pass.output;
  EXPECT_NE(pass.output.find("\nPASS: "), std::string::npos) << pass.output;
  const auto fail = durer::testing::run_durer("diff " + flags + quoted(ref) + " " + quoted(bad));
  EXPECT_EQ(fail.exit_code, 1) << fail.output;
  EXPECT_NE(fail.output.find("image-wide"), std::string::npos) << fail.output;
}

TEST_F(ImageDiff, diff_image_and_html_report_are_written) {
  TestImage ref(20, 10, 0.5f);
  TestImage test = ref;
  test.at(3, 2, 0) = 0.5f + 2 * 0.016f + 0.01f;  // past twice the fail threshold: red
  const std::string r = save("ref.exr", ref), t = save("test.exr", test);
  const std::string heat = path("heat.png"), html = path("report.html");
  const auto cli = durer::testing::run_durer("diff --diff-image " + quoted(heat) + " --html " + quoted(html) + " " +
                                             quoted(r) + " " + quoted(t));
  EXPECT_EQ(cli.exit_code, 0) << cli.output;  // one pixel of 200 is under 1%
  ASSERT_TRUE(fs::exists(heat)) << cli.output;
  auto in = OIIO::ImageInput::open(heat);
  ASSERT_TRUE(in);
  EXPECT_EQ(in->spec().width, 20);
  EXPECT_EQ(in->spec().height, 10);
  std::vector<float> rgb(20 * 10 * 3);
  ASSERT_TRUE(in->read_image(0, 0, 0, 3, OIIO::TypeDesc::FLOAT, rgb.data()));
  const size_t hot = (2 * 20 + 3) * 3, cold = 0;
  EXPECT_FLOAT_EQ(rgb[hot + 0], 1.0f);
  EXPECT_FLOAT_EQ(rgb[hot + 1], 0.0f);
  EXPECT_FLOAT_EQ(rgb[cold + 0] + rgb[cold + 1] + rgb[cold + 2], 0.0f);

  ASSERT_TRUE(fs::exists(html));
  for (const char* png : {"report_reference.png", "report_test.png", "report_diff.png"})
    EXPECT_TRUE(fs::exists(path(png))) << png;
  std::ifstream file(html);
  const std::string text((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("<img src=\"report_reference.png\">"), std::string::npos);
  EXPECT_NE(text.find("<img src=\"report_test.png\">"), std::string::npos);
  EXPECT_NE(text.find("<img src=\"report_diff.png\">"), std::string::npos);
  EXPECT_NE(text.find("RMSE"), std::string::npos);
  EXPECT_NE(text.find("WARN"), std::string::npos);
  // The reference (0.5 linear) is shown sRGB-encoded: 0.735.
  auto shown = OIIO::ImageInput::open(path("report_reference.png"));
  ASSERT_TRUE(shown);
  std::vector<float> shown_rgb(20 * 10 * 3);
  ASSERT_TRUE(shown->read_image(0, 0, 0, 3, OIIO::TypeDesc::FLOAT, shown_rgb.data()));
  EXPECT_NEAR(shown_rgb[0], 0.735f, 1.0f / 255.0f);
}

TEST_F(ImageDiff, help_documents_the_defaults) {
  const auto help = durer::testing::run_durer("diff --help");
  EXPECT_EQ(help.exit_code, 0) << help.output;
  for (const char* text : {"--fail", "default 0.016", "--failpercent", "default 1)", "--hardfail", "--warn",
                           "--warnpercent", "--noise-aware", "--variance", "--test-spp", "--reference-spp",
                           "--false-alarm-rate", "default 0.01", "--diff-image", "--html"})
    EXPECT_NE(help.output.find(text), std::string::npos) << text;
}

}  // namespace
}  // namespace durer
