#include "renderer/render_settings.h"

#include <cmath>

#include <fmt/format.h>

namespace durer {

std::string SettingError::option() const {
  std::string o = "--" + key_;
  for (char& c : o)
    if (c == '_') c = '-';
  return o;
}

bool parse_integrator(const std::string& name, IntegratorKind& out) {
  if (name == "whitted") out = IntegratorKind::Whitted;
  else if (name == "path") out = IntegratorKind::Path;
  else return false;
  return true;
}

const char* integrator_name(IntegratorKind k) {
  switch (k) {
    case IntegratorKind::Whitted: return "whitted";
    case IntegratorKind::Path: return "path";
  }
  return "?";
}

void validate_render_settings(const RenderSettings& s) {
  auto in_range = [](const char* key, long long value, long long low, long long high) {
    if (value < low || value > high)
      throw SettingError(key, fmt::format("must be in [{}, {}], got {}", low, high, value));
  };
  auto positive = [](const char* key, float value) {
    if (!(value > 0) || !std::isfinite(value)) throw SettingError(key, fmt::format("must be a positive number, got {}", value));
  };
  in_range("width", s.width, 1, kMaxImageSide);
  in_range("height", s.height, 1, kMaxImageSide);
  if (const std::string e = crop_window_error(s); !e.empty()) throw SettingError("crop", e);
  in_range("spp", s.samples_per_pixel, 1, kMaxSamplesPerPixel);
  in_range("max_depth", s.max_depth, 0, kMaxRecursionDepth);
  if (!(s.min_contribution >= 0) || !std::isfinite(s.min_contribution))
    throw SettingError("min_contribution", fmt::format("must be a non-negative number, got {}", s.min_contribution));
  in_range("threads", s.threads, 0, 4096);
  in_range("tile_size", s.tile_size, 1, kMaxImageSide);
  if (s.light_pattern == SamplePattern::Sobol)
    throw SettingError("light_sampling", "sobol is a pixel pattern; lights take regular, random or stratified");
  in_range("adaptive_penumbra_level", s.adaptive_penumbra_level, 0, 5);
  if (s.exact_lit_subgrids && !s.adaptive_penumbra)
    throw SettingError("exact_lit_subgrids", "needs adaptive_penumbra (it refines what adaptive penumbra sampling infers)");
  in_range("light_samples", s.light_samples, 0, 1024);
  if (!(s.contrast_threshold >= 0) || !std::isfinite(s.contrast_threshold))
    throw SettingError("contrast_threshold", fmt::format("must be a non-negative number, got {}", s.contrast_threshold));
  positive("contrast_gamma", s.contrast_gamma);
  in_range("contrast_max_depth", s.contrast_max_depth, 0, 8);
  positive("variance_threshold", s.variance_threshold);
  in_range("variance_min_samples", s.variance_min_samples, 2, kMaxSamplesPerPixel);
}

bool parse_sample_pattern(const std::string& name, SamplePattern& out) {
  if (name == "regular") out = SamplePattern::Regular;
  else if (name == "random") out = SamplePattern::Random;
  else if (name == "stratified") out = SamplePattern::Stratified;
  else if (name == "sobol") out = SamplePattern::Sobol;
  else return false;
  return true;
}

bool parse_pixel_sampling(const std::string& name, PixelSampling& out) {
  if (name == "uniform") out = PixelSampling::Uniform;
  else if (name == "adaptive-contrast") out = PixelSampling::AdaptiveContrast;
  else if (name == "adaptive-variance") out = PixelSampling::AdaptiveVariance;
  else return false;
  return true;
}

bool parse_reconstruction_filter(const std::string& name, ReconstructionFilter& out) {
  if (name == "box") out = ReconstructionFilter::Box;
  else if (name == "gaussian") out = ReconstructionFilter::Gaussian;
  else return false;
  return true;
}

bool parse_variance_criterion(const std::string& name, VarianceCriterion& out) {
  if (name == "neyman") out = VarianceCriterion::Neyman;
  else if (name == "neyman-cost") out = VarianceCriterion::NeymanCost;
  else if (name == "relative") out = VarianceCriterion::Relative;
  else return false;
  return true;
}

const char* variance_criterion_name(VarianceCriterion c) {
  return c == VarianceCriterion::Neyman       ? "neyman"
         : c == VarianceCriterion::NeymanCost ? "neyman-cost"
                                              : "relative";
}

bool parse_contrast_metric(const std::string& name, ContrastMetric& out) {
  if (name == "max") out = ContrastMetric::Max;
  else if (name == "sum") out = ContrastMetric::Sum;
  else return false;
  return true;
}

const char* contrast_metric_name(ContrastMetric m) { return m == ContrastMetric::Max ? "max" : "sum"; }

bool parse_spectral_mode(const std::string& name, SpectralMode& out) {
  if (name == "auto") out = SpectralMode::Auto;
  else if (name == "on") out = SpectralMode::On;
  else if (name == "off") out = SpectralMode::Off;
  else return false;
  return true;
}

const char* spectral_mode_name(SpectralMode m) {
  switch (m) {
    case SpectralMode::Auto: return "auto";
    case SpectralMode::On: return "on";
    case SpectralMode::Off: return "off";
  }
  return "?";
}

const char* sample_pattern_name(SamplePattern p) {
  switch (p) {
    case SamplePattern::Regular: return "regular";
    case SamplePattern::Random: return "random";
    case SamplePattern::Stratified: return "stratified";
    case SamplePattern::Sobol: return "sobol";
  }
  return "?";
}

const char* pixel_sampling_name(PixelSampling p) {
  switch (p) {
    case PixelSampling::Uniform: return "uniform";
    case PixelSampling::AdaptiveContrast: return "adaptive-contrast";
    case PixelSampling::AdaptiveVariance: return "adaptive-variance";
  }
  return "?";
}

const char* reconstruction_filter_name(ReconstructionFilter f) {
  return f == ReconstructionFilter::Box ? "box" : "gaussian";
}

std::string crop_window_error(const RenderSettings& s) {
  const CropWindow& c = s.crop;
  if (c.width == 0 && c.height == 0 && c.x == 0 && c.y == 0) return "";
  if (c.width <= 0 || c.height <= 0) return "crop window width and height must be positive";
  if (c.x < 0 || c.y < 0 || c.x + c.width > s.width || c.y + c.height > s.height)
    return "crop window " + std::to_string(c.width) + "x" + std::to_string(c.height) + " at (" + std::to_string(c.x) +
           ", " + std::to_string(c.y) + ") does not fit the " + std::to_string(s.width) + "x" +
           std::to_string(s.height) + " image";
  return "";
}

}  // namespace durer
