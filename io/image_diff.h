// Image comparison for CI, in the terms of OpenImageIO's idiff, plus a noise-aware
// statistical test for Monte Carlo renders in the manner of Mitsuba 3's render tests
// (src/render/tests/test_renders.py).
//
// THRESHOLD MODE (idiff semantics; OIIO src/idiff/idiff.cpp)
//   The error of a pixel channel is |test - reference|. A pixel "fails" when the error of
//   ANY of its compared channels is > fail, and "warns" when any is > warn (strictly
//   greater, as idiff). With P pixels:
//     FAIL  if (#failing pixels) > fail_percent/100 * P  or  max error > hard_fail
//     WARN  else if (#warning pixels) > warn_percent/100 * P  or  max error > hard_warn
//     PASS  otherwise.
//   Non-finite values: any NaN or infinity in a compared channel of either image FAILs the
//   comparison (both modes), since a render that produced one is broken even where a single
//   pixel would stay under fail_percent. With allow_nonfinite they are compared instead: a
//   channel where both images hold NaN, or both the same infinity, has error 0; where only one
//   is non-finite (or the infinities differ) the error is +inf. These are the rules of idiff up
//   to OIIO 2.3. idiff 2.4+ (Debian's 2.4.7 included) first
//   PASSes any comparison with at most -allowfailures (default 0) failing pixels, skipping
//   the warn and hard-fail checks; durer does not. With hard_fail >= fail (the defaults)
//   the FAIL verdicts agree; durer then reports WARN where idiff 2.4 says PASS.
//
// NOISE-AWARE MODE (DiffOptions::noise_aware)
//   The question is whether the test render's per-pixel expectation equals the
//   reference's: H0: E[T_pc] = E[R_pc] for every pixel p and channel c. T is the mean
//   of N samples; the variance image V gives, per pixel channel, either
//     - with test_spp = N > 0: the variance of ONE sample (a "moment" render, as the
//       variance images of Mitsuba 3's references), so Var[T_pc] = V_pc / N; or
//     - with test_spp = 0: the variance of the test's pixel estimate itself, Var[T_pc] = V_pc.
//   Reference noise: with reference_spp = M > 0 (needs test_spp) the reference is taken as
//   an independent estimate of the same integrand with the same per-sample variance, so
//   Var[R_pc] = V_pc / M; with reference_spp = 0 the reference is treated as exact.
//   V_pc is first raised to variance_floor (Mitsuba 3 uses 1e-4 on per-sample variances),
//   which keeps pixels with an estimated variance of 0 from failing on float rounding.
//     z_pc = (T_pc - R_pc) / sqrt(Var[T_pc] + Var[R_pc])           ~ N(0, 1) under H0
//   Two families of two-sided z-tests are run; the false-alarm rate a is split so that
//   (1 - a1)(1 - a2) = 1 - a, i.e. a1 = a2 = 1 - sqrt(1 - a):
//     1. per pixel channel (Mitsuba's test; catches local bias): K = pixels * channels
//        tests, each at the Sidak-corrected level a1' = 1 - (1 - a1)^(1/K); reject where
//        p_pc = erfc(|z_pc| / sqrt 2) < a1', i.e. |z_pc| > z1 = Phi^-1(1 - a1'/2).
//     2. image-wide bias per channel (Stouffer's combined z; catches a small bias spread
//        over the whole image, such as 2% too bright, that no single pixel reveals):
//        Z_c = sum_p z_pc / sqrt(P) ~ N(0, 1) under H0 when pixels are independent (a box
//        pixel filter and independent sample streams per pixel, as durer renders); C tests
//        at a2' = 1 - (1 - a2)^(1/C); reject where |Z_c| > z2 = Phi^-1(1 - a2'/2).
//   Sidak's inequality holds for jointly normal statistics under any correlation, so the
//   probability that a correct render FAILS is at most a (exactly a for independent
//   channels). Unlike Mitsuba, no fraction of rejected pixels is tolerated: one rejection
//   fails, which is what makes the false-alarm rate the user's a. The verdict is FAIL if
//   either family rejects or max error > hard_fail, else PASS (never WARN); the threshold
//   statistics are still computed and reported.
//
// Summary statistics over P pixels and C compared channels, d = test - reference:
//   mean_abs_error = sum |d| / (P C);  rmse = sqrt(sum d^2 / (P C))
//   relative_mse   = sum d^2 / (reference^2 + 0.01) / (P C)  (epsilon 1e-2 keeps black
//                    reference pixels from dominating)
//   psnr           = 20 log10(1 / rmse) dB, peak 1 (+inf when rmse = 0)
#pragma once

#include <cmath>
#include <cstddef>
#include <stdexcept>
#include <string>
#include <vector>

namespace durer {

// Unreadable file, different sizes, channels that cannot be paired, a bad variance image.
// The message names the file.
class ImageDiffError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Defaults: fail and fail_percent as Blender's Cycles render tests call idiff
// (`idiff -fail 0.016 -failpercent 1`); the others are idiff's own defaults, so any
// difference above float rounding (1e-6) is reported as WARN, which still exits 0.
struct DiffThresholds {
  float fail = 0.016f;          // a pixel fails if any channel's |error| > fail
  float fail_percent = 1.0f;    // FAIL if more than this % of pixels fail
  float hard_fail = INFINITY;   // FAIL if any channel's |error| > hard_fail
  float warn = 1e-6f;           // a pixel warns if any channel's |error| > warn
  float warn_percent = 0.0f;    // WARN if more than this % of pixels warn
  float hard_warn = INFINITY;   // WARN if any channel's |error| > hard_warn
};

struct DiffOptions {
  DiffThresholds thresholds;
  bool allow_nonfinite = false;   // compare NaN and infinities (idiff's rules) instead of failing
  bool noise_aware = false;       // decide by the z-tests above instead of the thresholds
  double false_alarm_rate = 0.01; // probability that a correct render fails, whole image
  std::string variance_path;      // required in noise-aware mode
  int test_spp = 0;               // > 0: the variance image is per sample (divide by test_spp)
  int reference_spp = 0;          // > 0: include reference noise V / reference_spp
  double variance_floor = -1;     // < 0: 1e-4 for per-sample variances, 1e-12 otherwise
};

// Results of the noise-aware test (all zero when it did not run).
struct NoiseTestStats {
  bool ran = false;
  size_t tests = 0;                 // K = pixels * channels
  double per_pixel_alpha = 0;       // a1'
  double per_pixel_critical_z = 0;  // z1
  size_t rejected = 0;              // pixel channels with |z| > z1
  double max_abs_z = 0;             // largest |z_pc|, at (max_z_x, max_z_y, max_z_channel)
  int max_z_x = 0, max_z_y = 0, max_z_channel = 0;
  double min_p_value = 1;           // erfc(max_abs_z / sqrt 2)
  std::vector<double> bias_z;       // Z_c per compared channel
  double bias_alpha = 0;            // a2'
  double bias_critical_z = 0;       // z2
  bool per_pixel_rejects = false, bias_rejects = false;
};

struct DiffStats {
  double max_abs_error = 0;
  int max_x = 0, max_y = 0, max_channel = 0;  // pixel from the top left; index into channel_names
  double mean_abs_error = 0;
  double rmse = 0;
  double relative_mse = 0;
  double psnr = INFINITY;
  double fraction_over_fail = 0;  // failing pixels / pixels, in [0, 1]
  double fraction_over_warn = 0;
  size_t pixels_over_fail = 0, pixels_over_warn = 0;
  size_t pixels = 0;
  int channels = 0;                        // channels compared
  std::vector<std::string> channel_names;  // the reference's names of the compared channels
  std::string channel_note;                // how channels were paired, when not one to one by name
  size_t nonfinite_reference = 0, nonfinite_test = 0;  // NaN or infinite values in compared channels
  std::string first_nonfinite;             // "NaN at (x, y, G) in the test", the first in scan order
  NoiseTestStats noise;
};

enum class DiffVerdict { Pass, Warn, Fail };

struct DiffResult {
  DiffStats stats;
  DiffVerdict verdict = DiffVerdict::Pass;
  std::string summary_line;  // "PASS: ...", "WARN: ..." or "FAIL: ..."
  int width = 0, height = 0;
  std::vector<float> error_map;  // per pixel: largest |error| over channels, row-major
  std::vector<float> z_map;      // per pixel: largest |z| over channels (noise-aware only)
};

const char* verdict_name(DiffVerdict verdict);  // "PASS", "WARN", "FAIL"

// Reads both images (any format OpenImageIO reads; first subimage, as float) and compares
// them. Channels: with equal counts they are paired by name when the names are the same
// set, else by position (as idiff); a test with more channels than the reference must name
// all of the reference's (an RGB reference against an RGBA test compares R, G, B); a test
// with fewer lacks some of the picture, which is an error. Throws ImageDiffError for
// unreadable files, different sizes, unpairable or missing channels or a bad variance image;
// std::invalid_argument for inconsistent options and thresholds that are NaN, negative,
// infinite (fail and warn; the hard limits may be infinite, their default) or percentages
// outside [0, 100].
DiffResult compare_images(const std::string& reference_path, const std::string& test_path,
                          const DiffOptions& options = {});

// A PNG heat map of `result.error_map` / thresholds.fail (noise-aware: z_map / the
// per-pixel critical z) through the ramp black 0, blue 0.5, cyan 1 (the threshold),
// yellow 1.5, red 2 and above. Throws std::runtime_error naming the file on failure.
void write_diff_heatmap(const DiffResult& result, const DiffOptions& options, const std::string& png_path);

// An HTML report: reference, test and heat map side by side and the numbers in a table.
// Beside the report it writes <stem>_reference.png, <stem>_test.png (float images are
// sRGB-encoded and clamped for viewing; 8-bit ones copied as they are) and <stem>_diff.png.
void write_diff_html(const DiffResult& result, const DiffOptions& options, const std::string& reference_path,
                     const std::string& test_path, const std::string& html_path);

}  // namespace durer
