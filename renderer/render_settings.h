// Settings of one render: what the command line and the scene file's "render" block set.
#pragma once

#include <cstdint>

#include "renderer/sampling.h"

namespace durer {

// How a pixel's samples are placed and how many are taken.
enum class PixelSampling {
  Uniform,           // samples_per_pixel samples laid out by pixel_pattern
  AdaptiveContrast,  // Whitted's adaptive supersampling: corners, subdivided where they differ
  AdaptiveVariance,  // batches until the pixel's standard error falls under a threshold
};

// Whether to trace at sampled wavelengths (needed for dispersion) or in RGB.
enum class SpectralMode {
  Auto,  // spectral only when the scene has a dispersive material
  On,
  Off,   // RGB even for dispersive glass (each renders at its index at the d line)
};

// When adaptive-variance sampling stops taking samples in a pixel (sample_loop.cpp).
enum class VarianceCriterion {
  Neyman,    // sigma / n < threshold: samples in proportion to the pixel's noise (least image MSE)
  // sigma / (n sqrt(r)) < threshold, r the pixel's mean rays per sample: samples in proportion
  // to sigma / sqrt(cost), the least MSE for the time when samples cost unequally (Neyman's
  // allocation with unequal costs, Cochran, Sampling Techniques, 3rd ed. 1977, eq. 5.23).
  NeymanCost,
  Relative,  // standard error < threshold * (mean + 0.01)
};

// How adaptive-contrast sampling measures the difference between two corners.
enum class ContrastMetric {
  Max,  // the largest of |dr|, |dg|, |db|
  Sum,  // |dr| + |dg| + |db|: POV-Ray's antialiasing threshold, so +A0.3 is threshold 0.3 here
};

enum class ReconstructionFilter {
  Box,       // each sample counts for its own pixel only
  Gaussian,  // radius 1.5 pixels, standard deviation 0.5 pixel, truncated and renormalised
};

// A crop window: only these pixels of the width x height image are rendered, and the film is
// this size (Mitsuba's crop_offset/crop_size, pbrt's --pixelbounds). Each pixel is the one the
// whole render would give: same camera rays, same seeds, and with a wide filter the samples of
// the pixels just outside the window are taken too.
struct CropWindow {
  int x = 0, y = 0;
  int width = 0, height = 0;  // 0: no crop, the whole image
  bool active() const { return width > 0 && height > 0; }
};

// Which integrator solves for the light along camera rays (shading/integrators.h builds it).
enum class IntegratorKind {
  Whitted,  // Whitted recursion with the distribution effects (Cook et al. 1984)
  Path,     // unidirectional path tracing with next-event estimation and MIS (Kajiya 1986)
};

// The deepest recursion any source (command line, scene file, manifest) may ask for. Whitted's
// recursion costs one stack frame pair per bounce (about 1.2 KB in a release build, several
// times that under a sanitizer); the tracing threads' 256 MB stacks hold this depth in every
// build with room to spare, so no depth a user can ask for overflows them.
inline constexpr int kMaxRecursionDepth = 10000;
// The largest image side the settings take; whether the film fits the machine is checked
// against its memory when the render is assembled (apps/render_assembly.cpp).
inline constexpr int kMaxImageSide = 65536;
inline constexpr int kMaxSamplesPerPixel = 1 << 20;

struct RenderSettings {
  IntegratorKind integrator = IntegratorKind::Whitted;
  int width = 512;
  int height = 512;
  CropWindow crop;
  int samples_per_pixel = 1;
  int max_depth = 8;
  // A path stops when its throughput (the weight its radiance has in the pixel) falls below
  // this: Whitted's adaptive tree-depth control (Hall & Greenberg 1983).
  float min_contribution = 1e-3f;
  uint64_t seed = 0;
  int threads = 0;     // 0: every core
  int tile_size = 16;
  // Trace camera rays in 4x4 packets (Intersector::intersect_packet) rather than one by one.
  // The image is the same either way, up to the backend's float rounding.
  bool packet_primary_rays = true;

  // Anti-aliasing.
  PixelSampling pixel_sampling = PixelSampling::Uniform;
  SamplePattern pixel_pattern = SamplePattern::Stratified;  // one sample: the centre, unless Random
  float contrast_threshold = 0.05f;  // AdaptiveContrast: subdivide where corners differ more
  ContrastMetric contrast_metric = ContrastMetric::Max;  // AdaptiveContrast: how "differ" is measured
  // AdaptiveContrast: corners are compared as c^(1/gamma), so that dark edges, which a display
  // brightens, are refined as much as bright ones (POV-Ray's Antialias_Gamma; 1: linear).
  float contrast_gamma = 1.0f;
  int contrast_max_depth = 3;        // AdaptiveContrast: at most 4^depth cells per pixel
  VarianceCriterion variance_criterion = VarianceCriterion::Neyman;  // AdaptiveVariance: when to stop
  float variance_threshold = 0.005f;  // AdaptiveVariance: the criterion's threshold
  int variance_min_samples = 4;      // AdaptiveVariance: first batch; samples_per_pixel is the cap
  ReconstructionFilter filter = ReconstructionFilter::Box;

  // Area lights.
  SamplePattern light_pattern = SamplePattern::Stratified;
  bool adaptive_penumbra = false;
  // The grid's first 2^level x 2^level sub-grids are split whatever their corners say, so that
  // (2^level + 1)^2 rays go first: POV-Ray's "adaptive level" (0: the four corners only).
  int adaptive_penumbra_level = 0;
  // With adaptive_penumbra, for quad lights on surfaces without a Phong highlight: a sub-grid
  // taken as wholly lit adds its cells' exact irradiance (Lambert's polygon formula) instead of
  // the sum of their samples, which are then not evaluated.
  bool exact_lit_subgrids = false;
  int light_samples = 0;  // > 0: shadow rays per area light for every light, overriding each one's own N

  SpectralMode spectral = SpectralMode::Auto;
  // Spread the hero wavelengths of a pixel's samples over the spectrum (renderer/sampler.h);
  // false draws each independently, as a baseline for measuring what the strata save.
  bool stratified_wavelengths = true;
};

}  // namespace durer

#include <stdexcept>
#include <string>
#include <vector>

namespace durer {

// A render setting out of its range, or at odds with another. `key` is the setting's name in
// the scene file's "render" block and the batch manifest (the command line's option is
// --key with - for _); `message` says what was expected. The same rules, and the same
// message, whichever source the value came from.
class SettingError : public std::invalid_argument {
 public:
  SettingError(const std::string& key, const std::string& message)
      : std::invalid_argument(key + ": " + message), key_(key), message_(message) {}
  const std::string& key() const { return key_; }
  const std::string& message() const { return message_; }
  // The command-line option that sets `key`: --max-depth for max_depth.
  std::string option() const;

 private:
  std::string key_, message_;
};

// Throws SettingError for the first invalid setting. Every source calls it once its values
// are in: the scene readers after the "render" block, the batch after a job's keys, the
// command line after its overrides.
void validate_render_settings(const RenderSettings& settings);

// Names of the enumerations, as the scene format and the command line spell them.
bool parse_integrator(const std::string& name, IntegratorKind& out);                // whitted, path
const char* integrator_name(IntegratorKind k);
bool parse_sample_pattern(const std::string& name, SamplePattern& out);     // regular|random|stratified|sobol
bool parse_pixel_sampling(const std::string& name, PixelSampling& out);     // uniform|adaptive-contrast|adaptive-variance
bool parse_reconstruction_filter(const std::string& name, ReconstructionFilter& out);  // box|gaussian
bool parse_variance_criterion(const std::string& name, VarianceCriterion& out);  // neyman|neyman-cost|relative
const char* variance_criterion_name(VarianceCriterion c);
bool parse_contrast_metric(const std::string& name, ContrastMetric& out);  // max|sum
const char* contrast_metric_name(ContrastMetric m);
bool parse_spectral_mode(const std::string& name, SpectralMode& out);       // auto|on|off
const char* spectral_mode_name(SpectralMode m);
const char* sample_pattern_name(SamplePattern p);
const char* pixel_sampling_name(PixelSampling p);
const char* reconstruction_filter_name(ReconstructionFilter f);
// Why the crop window does not fit the image ("" when it does, or when there is none).
std::string crop_window_error(const RenderSettings& s);

}  // namespace durer
