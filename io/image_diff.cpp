#include "io/image_diff.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <sstream>
#include <tuple>

#include <OpenImageIO/imageio.h>
#include <fmt/format.h>

#include "io/atomic_file.h"
#include "io/image_file.h"

namespace fs = std::filesystem;

namespace durer {

const char* verdict_name(DiffVerdict verdict) {
  switch (verdict) {
    case DiffVerdict::Pass: return "PASS";
    case DiffVerdict::Warn: return "WARN";
    case DiffVerdict::Fail: return "FAIL";
  }
  return "?";
}

namespace {

constexpr double kRelativeMseEpsilon = 1e-2;
constexpr double kPerSampleVarianceFloor = 1e-4;  // Mitsuba 3, test_renders.py z_test
constexpr double kEstimateVarianceFloor = 1e-12;  // float rounding only

struct LoadedImage {
  std::string path;
  int width = 0, height = 0, channels = 0;
  std::vector<std::string> names;
  std::vector<float> pixels;  // interleaved, row-major from the top left
  bool display_referred = false;  // integer data (PNG, JPEG): already encoded for display
  float at(size_t pixel, int channel) const { return pixels[pixel * channels + channel]; }
};

LoadedImage read_image_as_float(const std::string& path, const std::string& role) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw ImageDiffError(fmt::format("{} image {}: no such file", role, path));
  auto in = OIIO::ImageInput::open(path);
  if (!in) throw ImageDiffError(fmt::format("{} image {}: cannot read: {}", role, path, OIIO::geterror()));
  const OIIO::ImageSpec spec = in->spec();
  if (spec.deep) throw ImageDiffError(fmt::format("{} image {}: deep images are not supported", role, path));
  if (spec.depth > 1) throw ImageDiffError(fmt::format("{} image {}: volume images are not supported", role, path));
  LoadedImage image;
  image.path = path;
  image.width = spec.width;
  image.height = spec.height;
  image.channels = spec.nchannels;
  for (int c = 0; c < spec.nchannels; ++c)
    image.names.push_back(c < int(spec.channelnames.size()) ? spec.channelnames[c] : fmt::format("channel{}", c));
  const OIIO::TypeDesc::BASETYPE base = OIIO::TypeDesc::BASETYPE(spec.format.basetype);
  image.display_referred =
      base != OIIO::TypeDesc::FLOAT && base != OIIO::TypeDesc::HALF && base != OIIO::TypeDesc::DOUBLE;
  image.pixels.resize(size_t(spec.width) * spec.height * spec.nchannels);
  if (!in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, image.pixels.data()))
    throw ImageDiffError(fmt::format("{} image {}: cannot read pixels: {}", role, path, in->geterror()));
  in->close();
  return image;
}

std::string join(const std::vector<std::string>& names) {
  std::string out;
  for (size_t i = 0; i < names.size(); ++i) out += (i ? "," : "") + names[i];
  return out;
}

int index_of(const std::vector<std::string>& names, const std::string& name) {
  const auto it = std::find(names.begin(), names.end(), name);
  return it == names.end() ? -1 : int(it - names.begin());
}

// Which channel of each image is compared with which; see compare_images in the header.
struct ChannelPairing {
  std::vector<int> reference, test;
  std::vector<std::string> names;
  std::string note;
};

ChannelPairing pair_channels(const LoadedImage& ref, const LoadedImage& test) {
  ChannelPairing pairing;
  auto by_name = [&](const std::vector<std::string>& names) {
    for (const std::string& name : names) {
      pairing.reference.push_back(index_of(ref.names, name));
      pairing.test.push_back(index_of(test.names, name));
      pairing.names.push_back(name);
    }
  };
  auto subset = [](const std::vector<std::string>& small, const std::vector<std::string>& large) {
    for (const std::string& name : small)
      if (index_of(large, name) < 0) return false;
    return true;
  };
  if (ref.channels == test.channels) {
    if (subset(ref.names, test.names) && subset(test.names, ref.names)) {
      by_name(ref.names);
    } else {
      for (int c = 0; c < ref.channels; ++c) {
        pairing.reference.push_back(c);
        pairing.test.push_back(c);
        pairing.names.push_back(ref.names[c]);
      }
      pairing.note = fmt::format("channel names differ (reference {}, test {}); compared by position",
                                 join(ref.names), join(test.names));
    }
    return pairing;
  }
  // A test that lacks some of the reference's channels lacks part of the picture: comparing
  // only the channels it has would pass an R-only image against an RGB reference.
  if (test.channels < ref.channels) {
    std::vector<std::string> missing;
    for (const std::string& name : ref.names)
      if (index_of(test.names, name) < 0) missing.push_back(name);
    throw ImageDiffError(fmt::format("channel mismatch: test image {} lacks {} of the reference {} (test {}, "
                                     "reference {})",
                                     test.path, missing.empty() ? "channels" : join(missing), ref.path,
                                     join(test.names), join(ref.names)));
  }
  if (!subset(ref.names, test.names))
    throw ImageDiffError(fmt::format(
        "channel mismatch: reference {} has {} channels ({}), test {} has {} ({}), and the reference's are not "
        "all named in the test",
        ref.path, ref.channels, join(ref.names), test.path, test.channels, join(test.names)));
  by_name(ref.names);
  std::vector<std::string> extra;
  for (const std::string& name : test.names)
    if (index_of(ref.names, name) < 0) extra.push_back(name);
  pairing.note = fmt::format("compared {}; {} only in the test", join(ref.names), join(extra));
  return pairing;
}

// |t - r| with the non-finite rules of the header.
double channel_error(float r, float t) {
  if (std::isfinite(r) && std::isfinite(t)) return std::fabs(double(t) - double(r));
  if (std::isnan(r) && std::isnan(t)) return 0.0;
  if (std::isinf(r) && r == t) return 0.0;
  return std::numeric_limits<double>::infinity();
}

// z with erfc(z / sqrt 2) = alpha: the two-sided critical value of N(0, 1).
double two_sided_critical_z(double alpha) {
  if (!(alpha > 0)) return std::numeric_limits<double>::infinity();
  if (alpha >= 1) return 0;
  double lo = 0, hi = 40;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (std::erfc(mid / std::sqrt(2.0)) > alpha ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

// 1 - (1 - a)^(1/k), computed without cancellation.
double sidak_level(double a, double k) { return -std::expm1(std::log1p(-a) / k); }

std::string percent(double fraction) { return fmt::format("{:.4g}%", 100.0 * fraction); }

// A NaN threshold compares false with every error, so it would pass any image.
void check_thresholds(const DiffThresholds& t) {
  const auto error_limit = [](float value, const char* option) {
    if (!(std::isfinite(value) && value >= 0))
      throw std::invalid_argument(fmt::format("{} must be a finite number >= 0, got {}", option, value));
  };
  const auto percentage = [](float value, const char* option) {
    if (!(value >= 0 && value <= 100))
      throw std::invalid_argument(fmt::format("{} must be a percentage in [0, 100], got {}", option, value));
  };
  // The hard limits may be infinite: that is their default, no hard limit.
  const auto hard_limit = [](float value, const char* option) {
    if (!(value >= 0))
      throw std::invalid_argument(fmt::format("{} must be a number >= 0 (inf: no hard limit), got {}", option, value));
  };
  error_limit(t.fail, "--fail");
  percentage(t.fail_percent, "--failpercent");
  hard_limit(t.hard_fail, "--hardfail");
  error_limit(t.warn, "--warn");
  percentage(t.warn_percent, "--warnpercent");
  hard_limit(t.hard_warn, "--hardwarn");
}

std::string nonfinite_summary(const DiffStats& s) {
  const size_t count = s.nonfinite_reference + s.nonfinite_test;
  return fmt::format("{} non-finite value{} ({} in the reference, {} in the test; first: {}); --allow-nonfinite "
                     "compares them as idiff does",
                     count, count == 1 ? "" : "s", s.nonfinite_reference, s.nonfinite_test, s.first_nonfinite);
}

void run_noise_test(const LoadedImage& ref, const LoadedImage& test, const ChannelPairing& pairing,
                    const DiffOptions& options, DiffResult& result) {
  if (options.variance_path.empty())
    throw std::invalid_argument("noise-aware comparison needs a variance image (--variance)");
  if (!(options.false_alarm_rate > 0 && options.false_alarm_rate < 1))
    throw std::invalid_argument(fmt::format("false-alarm rate must be in (0, 1), got {}", options.false_alarm_rate));
  if (options.test_spp < 0 || options.reference_spp < 0)
    throw std::invalid_argument("sample counts must not be negative");
  if (options.reference_spp > 0 && options.test_spp == 0)
    throw std::invalid_argument(
        "--reference-spp needs --test-spp: the variance image must then be the variance of one sample");
  const LoadedImage var = read_image_as_float(options.variance_path, "variance");
  if (var.width != ref.width || var.height != ref.height)
    throw ImageDiffError(fmt::format("variance image {} is {}x{}, the images are {}x{}", var.path, var.width,
                                     var.height, ref.width, ref.height));
  const int channels = int(pairing.names.size());
  std::vector<int> var_channel(channels);
  for (int c = 0; c < channels; ++c) {
    if (var.channels == 1) {
      var_channel[c] = 0;
    } else if (index_of(var.names, pairing.names[c]) >= 0) {
      var_channel[c] = index_of(var.names, pairing.names[c]);
    } else if (var.channels == channels) {
      var_channel[c] = c;
    } else {
      throw ImageDiffError(fmt::format("variance image {} has channels {}; it needs one channel or {}", var.path,
                                       join(var.names), join(pairing.names)));
    }
  }
  const bool per_sample = options.test_spp > 0;
  const double floor =
      options.variance_floor >= 0 ? options.variance_floor : (per_sample ? kPerSampleVarianceFloor : kEstimateVarianceFloor);
  // Var[T - R] = V * scale.
  const double scale = per_sample ? 1.0 / options.test_spp + (options.reference_spp > 0 ? 1.0 / options.reference_spp : 0.0)
                                  : 1.0;

  NoiseTestStats& n = result.stats.noise;
  n.ran = true;
  const size_t pixels = size_t(ref.width) * ref.height;
  n.tests = pixels * channels;
  const double family_alpha = -std::expm1(0.5 * std::log1p(-options.false_alarm_rate));  // a1 = a2
  n.per_pixel_alpha = sidak_level(family_alpha, double(n.tests));
  n.per_pixel_critical_z = two_sided_critical_z(n.per_pixel_alpha);
  n.bias_alpha = sidak_level(family_alpha, double(channels));
  n.bias_critical_z = two_sided_critical_z(n.bias_alpha);

  result.z_map.assign(pixels, 0.0f);
  // The image-wide test is of the mean difference: sum(T − R) over sqrt(sum Var), not a sum
  // of per-pixel z (Stouffer's). Each z divides by its own sampled variance, and for the skewed
  // estimates of a path tracer that variance is large exactly where the difference is (a
  // pixel that caught a firefly), so the z's mean is biased below 0 even for an unbiased
  // renderer (the bias of a studentised mean); the pooled variance of many pixels is not.
  std::vector<double> difference_sum(channels, 0.0), variance_sum(channels, 0.0);
  for (size_t p = 0; p < pixels; ++p) {
    for (int c = 0; c < channels; ++c) {
      const float r = ref.at(p, pairing.reference[c]);
      const float t = test.at(p, pairing.test[c]);
      double v = var.at(p, var_channel[c]);
      if (!(v >= floor)) v = floor;  // also replaces NaN
      double z;
      if (std::isfinite(r) && std::isfinite(t)) {
        z = (double(t) - double(r)) / std::sqrt(v * scale);
      } else {
        z = channel_error(r, t) == 0 ? 0.0 : std::numeric_limits<double>::infinity();
      }
      const double abs_z = std::fabs(z);
      if (std::isfinite(z)) {
        difference_sum[c] += double(t) - double(r);
        variance_sum[c] += v * scale;
      }
      if (abs_z > n.per_pixel_critical_z) ++n.rejected;
      if (abs_z > n.max_abs_z) {
        n.max_abs_z = abs_z;
        n.max_z_x = int(p % ref.width);
        n.max_z_y = int(p / ref.width);
        n.max_z_channel = c;
      }
      result.z_map[p] = std::max(result.z_map[p], float(abs_z));
    }
  }
  n.min_p_value = std::erfc(n.max_abs_z / std::sqrt(2.0));
  n.bias_z.resize(channels);
  for (int c = 0; c < channels; ++c) {
    n.bias_z[c] = variance_sum[c] > 0 ? difference_sum[c] / std::sqrt(variance_sum[c]) : 0.0;
    if (std::fabs(n.bias_z[c]) > n.bias_critical_z) n.bias_rejects = true;
  }
  n.per_pixel_rejects = n.rejected > 0;
}

std::string noise_summary(const DiffStats& s, const DiffOptions& options) {
  const NoiseTestStats& n = s.noise;
  int worst_bias = 0;
  for (size_t c = 0; c < n.bias_z.size(); ++c)
    if (std::fabs(n.bias_z[c]) > std::fabs(n.bias_z[worst_bias])) worst_bias = int(c);
  return fmt::format(
      "{} of {} pixel-channel z-tests reject equal means (max |z| {:.3g} at ({}, {}, {}), limit {:.3g}); "
      "image-wide bias z {:+.3g} in {} (limit {:.3g}); false-alarm rate {}",
      n.rejected, n.tests, n.max_abs_z, n.max_z_x, n.max_z_y, s.channel_names[n.max_z_channel],
      n.per_pixel_critical_z, n.bias_z.empty() ? 0.0 : n.bias_z[worst_bias],
      n.bias_z.empty() ? "-" : s.channel_names[worst_bias], n.bias_critical_z, options.false_alarm_rate);
}

std::string threshold_summary(const DiffStats& s, const DiffThresholds& t) {
  std::string where = s.max_abs_error > 0 ? fmt::format(" at ({}, {}, {})", s.max_x, s.max_y,
                                                        s.channel_names[s.max_channel])
                                          : "";
  return fmt::format("max error {:.4g}{}; {} pixels ({}) over fail {:g} (limit {:g}%); {} ({}) over warn {:g} "
                     "(limit {:g}%)",
                     s.max_abs_error, where, s.pixels_over_fail, percent(s.fraction_over_fail), t.fail,
                     t.fail_percent, s.pixels_over_warn, percent(s.fraction_over_warn), t.warn, t.warn_percent);
}

// Writes 8-bit RGB (io/image_file.h: complete or not at all).
void write_png(const std::string& path, int width, int height, const std::vector<float>& rgb) {
  OIIO::ImageSpec spec(width, height, 3, OIIO::TypeDesc::UINT8);
  spec.attribute("oiio:ColorSpace", "sRGB");
  spec.attribute("Software", "durer diff");
  write_image_file(path, spec, rgb.data());
}

// IEC 61966-2-1 sRGB encoding, clamped to [0, 1]; NaN shows as black.
float srgb_encode(float linear) {
  if (!(linear > 0)) return 0.0f;
  if (linear >= 1) return 1.0f;
  return linear <= 0.0031308f ? 12.92f * linear : 1.055f * std::pow(linear, 1.0f / 2.4f) - 0.055f;
}

// The image as viewable RGB: R, G, B when named (else the first three), grey from one channel.
std::vector<float> viewable_rgb(const LoadedImage& image) {
  int chan[3] = {0, 0, 0};
  if (index_of(image.names, "R") >= 0 && index_of(image.names, "G") >= 0 && index_of(image.names, "B") >= 0) {
    chan[0] = index_of(image.names, "R");
    chan[1] = index_of(image.names, "G");
    chan[2] = index_of(image.names, "B");
  } else if (image.channels >= 3) {
    chan[1] = 1;
    chan[2] = 2;
  }
  const size_t pixels = size_t(image.width) * image.height;
  std::vector<float> rgb(pixels * 3);
  for (size_t p = 0; p < pixels; ++p)
    for (int k = 0; k < 3; ++k) {
      const float v = image.at(p, chan[k]);
      rgb[3 * p + k] = image.display_referred ? std::clamp(std::isnan(v) ? 0.0f : v, 0.0f, 1.0f) : srgb_encode(v);
    }
  return rgb;
}

std::string html_escape(const std::string& text) {
  std::string out;
  for (char ch : text) {
    switch (ch) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += ch;
    }
  }
  return out;
}

}  // namespace

DiffResult compare_images(const std::string& reference_path, const std::string& test_path,
                          const DiffOptions& options) {
  check_thresholds(options.thresholds);
  const LoadedImage ref = read_image_as_float(reference_path, "reference");
  const LoadedImage test = read_image_as_float(test_path, "test");
  if (ref.width != test.width || ref.height != test.height)
    throw ImageDiffError(fmt::format("images differ in size: reference {} is {}x{}, test {} is {}x{}", ref.path,
                                     ref.width, ref.height, test.path, test.width, test.height));
  if (ref.width == 0 || ref.height == 0) throw ImageDiffError(fmt::format("reference image {} is empty", ref.path));
  const ChannelPairing pairing = pair_channels(ref, test);
  const DiffThresholds& th = options.thresholds;

  DiffResult result;
  DiffStats& s = result.stats;
  result.width = ref.width;
  result.height = ref.height;
  s.pixels = size_t(ref.width) * ref.height;
  s.channels = int(pairing.names.size());
  s.channel_names = pairing.names;
  s.channel_note = pairing.note;
  result.error_map.assign(s.pixels, 0.0f);

  double sum_abs = 0, sum_sq = 0, sum_rel = 0;
  s.max_abs_error = 0;
  for (size_t p = 0; p < s.pixels; ++p) {
    bool fails = false, warns = false;
    double pixel_max = 0;
    for (int c = 0; c < s.channels; ++c) {
      const float r = ref.at(p, pairing.reference[c]);
      const float t = test.at(p, pairing.test[c]);
      for (const auto& [value, image, count] : {std::tuple{r, "reference", &s.nonfinite_reference},
                                                std::tuple{t, "test", &s.nonfinite_test}}) {
        if (std::isfinite(value)) continue;
        if (s.nonfinite_reference + s.nonfinite_test == 0)
          s.first_nonfinite = fmt::format("{} at ({}, {}, {}) in the {}",
                                          std::isnan(value) ? "NaN" : (value > 0 ? "inf" : "-inf"), p % ref.width,
                                          p / ref.width, pairing.names[c], image);
        ++*count;
      }
      const double e = channel_error(r, t);
      sum_abs += e;
      sum_sq += e * e;
      sum_rel += e * e / (double(r) * double(r) + kRelativeMseEpsilon);
      if (e > s.max_abs_error) {
        s.max_abs_error = e;
        s.max_x = int(p % ref.width);
        s.max_y = int(p / ref.width);
        s.max_channel = c;
      }
      pixel_max = std::max(pixel_max, e);
      fails = fails || e > th.fail;
      warns = warns || e > th.warn;
    }
    result.error_map[p] = float(pixel_max);
    s.pixels_over_fail += fails;
    s.pixels_over_warn += warns;
  }
  const double values = double(s.pixels) * s.channels;
  s.mean_abs_error = sum_abs / values;
  s.rmse = std::sqrt(sum_sq / values);
  s.relative_mse = sum_rel / values;
  s.psnr = s.rmse > 0 ? 20.0 * std::log10(1.0 / s.rmse) : std::numeric_limits<double>::infinity();
  s.fraction_over_fail = double(s.pixels_over_fail) / double(s.pixels);
  s.fraction_over_warn = double(s.pixels_over_warn) / double(s.pixels);

  const bool hard_failed = s.max_abs_error > th.hard_fail;
  // A NaN or an infinity is a broken render, whatever the thresholds say about one pixel.
  const bool nonfinite_fails = !options.allow_nonfinite && s.nonfinite_reference + s.nonfinite_test > 0;
  if (options.noise_aware) {
    run_noise_test(ref, test, pairing, options, result);
    const bool failed = s.noise.per_pixel_rejects || s.noise.bias_rejects || hard_failed || nonfinite_fails;
    result.verdict = failed ? DiffVerdict::Fail : DiffVerdict::Pass;
    result.summary_line = std::string(verdict_name(result.verdict)) + ": " +
                          (nonfinite_fails ? nonfinite_summary(s) + "; " : "") + noise_summary(s, options);
    if (hard_failed) result.summary_line += fmt::format("; max error {:.4g} over hard fail {:g}", s.max_abs_error, th.hard_fail);
    return result;
  }
  const double npixels = double(s.pixels);
  if (nonfinite_fails) {
    result.verdict = DiffVerdict::Fail;
    result.summary_line = "FAIL: " + nonfinite_summary(s) + "; " + threshold_summary(s, th);
    return result;
  }
  if (double(s.pixels_over_fail) > th.fail_percent / 100.0 * npixels || hard_failed) {
    result.verdict = DiffVerdict::Fail;
  } else if (double(s.pixels_over_warn) > th.warn_percent / 100.0 * npixels || s.max_abs_error > th.hard_warn) {
    result.verdict = DiffVerdict::Warn;
  } else {
    result.verdict = DiffVerdict::Pass;
  }
  result.summary_line = std::string(verdict_name(result.verdict)) + ": " + threshold_summary(s, th);
  if (hard_failed) result.summary_line += fmt::format("; over hard fail {:g}", th.hard_fail);
  else if (result.verdict == DiffVerdict::Warn && s.max_abs_error > th.hard_warn)
    result.summary_line += fmt::format("; over hard warn {:g}", th.hard_warn);
  return result;
}

void write_diff_heatmap(const DiffResult& result, const DiffOptions& options, const std::string& png_path) {
  const bool by_z = options.noise_aware && result.stats.noise.ran;
  const std::vector<float>& values = by_z ? result.z_map : result.error_map;
  double scale = by_z ? result.stats.noise.per_pixel_critical_z : double(options.thresholds.fail);
  if (!(scale > 0) || !std::isfinite(scale)) scale = result.stats.max_abs_error > 0 && std::isfinite(result.stats.max_abs_error)
                                                          ? result.stats.max_abs_error
                                                          : 1.0;
  static const float ramp[5][3] = {{0, 0, 0}, {0, 0, 1}, {0, 1, 1}, {1, 1, 0}, {1, 0, 0}};
  std::vector<float> rgb(values.size() * 3);
  for (size_t p = 0; p < values.size(); ++p) {
    double u = double(values[p]) / scale * 2.0;  // ramp position in [0, 4]; the threshold sits at 2
    if (!(u < 4.0)) u = 4.0;                     // also NaN
    const int i = std::min(3, int(u));
    const float f = float(u - i);
    for (int k = 0; k < 3; ++k) rgb[3 * p + k] = ramp[i][k] + f * (ramp[i + 1][k] - ramp[i][k]);
  }
  write_png(png_path, result.width, result.height, rgb);
}

void write_diff_html(const DiffResult& result, const DiffOptions& options, const std::string& reference_path,
                     const std::string& test_path, const std::string& html_path) {
  const fs::path report(html_path);
  const fs::path folder = report.has_parent_path() ? report.parent_path() : fs::path(".");
  if (!fs::is_directory(folder))
    throw std::runtime_error(html_path + ": folder " + folder.string() + " does not exist");
  const std::string stem = report.stem().string();
  const std::string ref_png = stem + "_reference.png", test_png = stem + "_test.png", diff_png = stem + "_diff.png";
  const LoadedImage ref = read_image_as_float(reference_path, "reference");
  const LoadedImage test = read_image_as_float(test_path, "test");
  write_png((folder / ref_png).string(), ref.width, ref.height, viewable_rgb(ref));
  write_png((folder / test_png).string(), test.width, test.height, viewable_rgb(test));
  write_diff_heatmap(result, options, (folder / diff_png).string());

  const DiffStats& s = result.stats;
  const DiffThresholds& t = options.thresholds;
  std::ostringstream rows;
  auto row = [&rows](const std::string& name, const std::string& value) {
    rows << "<tr><th>" << html_escape(name) << "</th><td>" << html_escape(value) << "</td></tr>\n";
  };
  row("verdict", verdict_name(result.verdict));
  row("summary", result.summary_line);
  row("size", fmt::format("{} x {} ({} pixels)", result.width, result.height, s.pixels));
  row("channels compared", join(s.channel_names) + (s.channel_note.empty() ? "" : " (" + s.channel_note + ")"));
  row("max |error|", s.max_abs_error > 0 ? fmt::format("{:.6g} at ({}, {}, {})", s.max_abs_error, s.max_x, s.max_y,
                                                      s.channel_names[s.max_channel])
                                         : "0");
  row("mean |error|", fmt::format("{:.6g}", s.mean_abs_error));
  row("RMSE", fmt::format("{:.6g}", s.rmse));
  row("relative MSE (epsilon 0.01)", fmt::format("{:.6g}", s.relative_mse));
  row("PSNR (peak 1)", fmt::format("{:.4g} dB", s.psnr));
  if (s.nonfinite_reference + s.nonfinite_test > 0)
    row("non-finite values", fmt::format("{} in the reference, {} in the test; first: {}", s.nonfinite_reference,
                                         s.nonfinite_test, s.first_nonfinite));
  row("pixels over fail", fmt::format("{} ({}) over {:g}; limit {:g}%, hard fail {:g}", s.pixels_over_fail,
                                      percent(s.fraction_over_fail), t.fail, t.fail_percent, t.hard_fail));
  row("pixels over warn", fmt::format("{} ({}) over {:g}; limit {:g}%, hard warn {:g}", s.pixels_over_warn,
                                      percent(s.fraction_over_warn), t.warn, t.warn_percent, t.hard_warn));
  if (s.noise.ran) {
    const NoiseTestStats& n = s.noise;
    row("false-alarm rate", fmt::format("{}", options.false_alarm_rate));
    row("per-pixel z-tests", fmt::format("{} rejected of {} at level {:.3g} (|z| > {:.4g})", n.rejected, n.tests,
                                         n.per_pixel_alpha, n.per_pixel_critical_z));
    row("max |z|", fmt::format("{:.4g} at ({}, {}, {}), p = {:.3g}", n.max_abs_z, n.max_z_x, n.max_z_y,
                               s.channel_names[n.max_z_channel], n.min_p_value));
    std::vector<std::string> bias;
    for (size_t c = 0; c < n.bias_z.size(); ++c) bias.push_back(fmt::format("{} {:+.4g}", s.channel_names[c], n.bias_z[c]));
    row("image-wide bias z", fmt::format("{} (limit |Z| {:.4g})", join(bias), n.bias_critical_z));
  }
  const std::string legend =
      s.noise.ran ? "per pixel, largest |z| over channels / critical z" : "per pixel, largest |error| over channels / fail";
  std::ostringstream html;
  html << "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>durer diff: " << html_escape(verdict_name(result.verdict))
       << "</title>\n<style>body{font-family:sans-serif;background:#222;color:#eee} figure{display:inline-block;"
          "margin:4px} img{image-rendering:pixelated;max-width:32vw;border:1px solid #555} table{border-collapse:"
          "collapse} th,td{text-align:left;padding:2px 10px;border-bottom:1px solid #444}"
          " .FAIL{color:#f66} .WARN{color:#fc6} .PASS{color:#6f6}</style></head><body>\n"
       << "<h1 class=\"" << verdict_name(result.verdict) << "\">" << verdict_name(result.verdict) << "</h1>\n"
       << "<figure><img src=\"" << html_escape(ref_png) << "\"><figcaption>reference: " << html_escape(reference_path)
       << "</figcaption></figure>\n"
       << "<figure><img src=\"" << html_escape(test_png) << "\"><figcaption>test: " << html_escape(test_path)
       << "</figcaption></figure>\n"
       << "<figure><img src=\"" << html_escape(diff_png) << "\"><figcaption>difference: " << html_escape(legend)
       << " (black 0, blue 0.5, cyan 1, yellow 1.5, red 2+)</figcaption></figure>\n"
       << "<table>\n" << rows.str() << "</table>\n</body></html>\n";

  write_file_atomically(html_path, html.str());
}

}  // namespace durer
