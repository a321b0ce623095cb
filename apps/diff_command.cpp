#include "apps/diff_command.h"

#include <cstdio>
#include <exception>

#include <fmt/format.h>

namespace durer {

CLI::App* add_diff_command(CLI::App& app, DiffCommandArguments& a) {
  DiffThresholds& t = a.options.thresholds;
  CLI::App* diff = app.add_subcommand(
      "diff",
      "Compare a TEST image with a REFERENCE, as idiff does (exit 0 pass or warn, 1 fail, 2 error).\n"
      "A pixel fails if any channel's |test - reference| > --fail; FAIL if more than --failpercent % of pixels "
      "fail or any error > --hardfail; else WARN likewise with --warn/--warnpercent/--hardwarn; else PASS.\n"
      "--noise-aware instead runs per-pixel and image-wide z-tests of equal means against a variance image.");
  diff->add_option("reference", a.reference_path, "Reference image (any format OpenImageIO reads)")->required();
  diff->add_option("test", a.test_path, "Test image")->required();
  diff->add_option("--fail", t.fail, "A pixel fails if any channel's absolute error exceeds this (default 0.016)");
  diff->add_option("--failpercent", t.fail_percent, "FAIL if more than this percentage of pixels fail (default 1)");
  diff->add_option("--hardfail", t.hard_fail, "FAIL if any channel's absolute error exceeds this (default inf)");
  diff->add_option("--warn", t.warn, "A pixel warns if any channel's absolute error exceeds this (default 1e-06)");
  diff->add_option("--warnpercent", t.warn_percent, "WARN if more than this percentage of pixels warn (default 0)");
  diff->add_option("--hardwarn", t.hard_warn, "WARN if any channel's absolute error exceeds this (default inf)");
  diff->add_flag("--allow-nonfinite", a.options.allow_nonfinite,
                 "Compare NaN and infinite values as idiff does (the same in both: no error; in one: infinite "
                 "error) instead of failing on any");
  diff->add_option("--diff-image", a.diff_image_path,
                   "Write a PNG heat map of each pixel's largest channel error / --fail (noise-aware: |z| / critical "
                   "z): black 0, blue 0.5, cyan 1, yellow 1.5, red 2 and above");
  diff->add_option("--html", a.html_path,
                   "Write an HTML report; REPORT_reference.png, REPORT_test.png and REPORT_diff.png go beside it");
  diff->add_flag("--noise-aware", a.options.noise_aware,
                 "Decide by z-tests of equal per-pixel means (needs --variance) instead of the thresholds; a correct "
                 "render fails with probability --false-alarm-rate");
  diff->add_option("--variance", a.options.variance_path,
                   "Per-pixel variance image: of the test's pixel estimate, or of one sample with --test-spp");
  diff->add_option("--test-spp", a.options.test_spp,
                   "Samples per pixel of the test; makes --variance the variance of one sample (divided by this)")
      ->check(CLI::PositiveNumber);
  diff->add_option("--reference-spp", a.options.reference_spp,
                   "Samples per pixel of the reference: adds its noise, variance / this (default: reference exact)")
      ->check(CLI::PositiveNumber);
  diff->add_option("--false-alarm-rate", a.options.false_alarm_rate,
                   "Probability that a correct render fails the noise-aware test, whole image (default 0.01)")
      ->check(CLI::Range(0.0, 1.0));
  diff->add_option("--variance-floor", a.options.variance_floor,
                   "Lower bound on variance values (default 1e-4 with --test-spp, as Mitsuba 3; else 1e-12)");
  return diff;
}

namespace {

void print_stats(const DiffCommandArguments& a, const DiffResult& r) {
  const DiffStats& s = r.stats;
  const DiffThresholds& t = a.options.thresholds;
  std::string names;
  for (size_t c = 0; c < s.channel_names.size(); ++c) names += (c ? "," : "") + s.channel_names[c];
  fmt::print("reference: {}\ntest:      {}\n", a.reference_path, a.test_path);
  fmt::print("  size            {} x {} ({} pixels), {} channels compared ({})\n", r.width, r.height, s.pixels,
             s.channels, names);
  if (!s.channel_note.empty()) fmt::print("  channels        {}\n", s.channel_note);
  if (s.max_abs_error > 0)
    fmt::print("  max error       {:.6g} at ({}, {}, {})\n", s.max_abs_error, s.max_x, s.max_y,
               s.channel_names[s.max_channel]);
  else
    fmt::print("  max error       0\n");
  fmt::print("  mean error      {:.6g}\n", s.mean_abs_error);
  fmt::print("  RMSE            {:.6g}\n", s.rmse);
  fmt::print("  relative MSE    {:.6g} (epsilon 0.01)\n", s.relative_mse);
  fmt::print("  PSNR            {:.4g} dB (peak 1)\n", s.psnr);
  if (s.nonfinite_reference + s.nonfinite_test > 0)
    fmt::print("  non-finite      {} in the reference, {} in the test; first: {}\n", s.nonfinite_reference,
               s.nonfinite_test, s.first_nonfinite);
  fmt::print("  over fail       {} pixels ({:.4g}%) over {:g}; limit {:g}%, hard fail {:g}\n", s.pixels_over_fail,
             100 * s.fraction_over_fail, t.fail, t.fail_percent, t.hard_fail);
  fmt::print("  over warn       {} pixels ({:.4g}%) over {:g}; limit {:g}%, hard warn {:g}\n", s.pixels_over_warn,
             100 * s.fraction_over_warn, t.warn, t.warn_percent, t.hard_warn);
  if (s.noise.ran) {
    const NoiseTestStats& n = s.noise;
    fmt::print("  noise test      false-alarm rate {}, variance {}{}{}\n", a.options.false_alarm_rate,
               a.options.variance_path,
               a.options.test_spp > 0 ? fmt::format(" per sample / {} spp", a.options.test_spp) : " of the estimate",
               a.options.reference_spp > 0 ? fmt::format(", reference {} spp", a.options.reference_spp)
                                           : ", reference exact");
    fmt::print("  per-pixel z     {} of {} rejected at level {:.3g} (|z| > {:.4g}); max |z| {:.4g} at ({}, {}, {}), "
               "p = {:.3g}\n",
               n.rejected, n.tests, n.per_pixel_alpha, n.per_pixel_critical_z, n.max_abs_z, n.max_z_x, n.max_z_y,
               s.channel_names[n.max_z_channel], n.min_p_value);
    std::string bias;
    for (size_t c = 0; c < n.bias_z.size(); ++c) bias += fmt::format("{}{} {:+.4g}", c ? ", " : "", s.channel_names[c], n.bias_z[c]);
    fmt::print("  image-wide z    {} (limit |Z| {:.4g})\n", bias, n.bias_critical_z);
  }
}

}  // namespace

int run_diff_command(const DiffCommandArguments& a) {
  DiffResult result;
  try {
    result = compare_images(a.reference_path, a.test_path, a.options);
  } catch (const std::exception& e) {
    fmt::print(stderr, "durer: error: {}\n", e.what());
    return 2;
  }
  print_stats(a, result);
  try {
    if (!a.diff_image_path.empty()) write_diff_heatmap(result, a.options, a.diff_image_path);
    if (!a.html_path.empty()) write_diff_html(result, a.options, a.reference_path, a.test_path, a.html_path);
  } catch (const std::exception& e) {
    fmt::print(stderr, "durer: error: {}\n", e.what());
    fmt::print("{}\n", result.summary_line);
    return 2;
  }
  fmt::print("{}\n", result.summary_line);
  std::fflush(stdout);
  return result.verdict == DiffVerdict::Fail ? 1 : 0;
}

}  // namespace durer
