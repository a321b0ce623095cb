#include "renderer/render_settings.h"

namespace durer {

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
