// Disk-full fault injection: durer run with a per-file size limit (RLIMIT_FSIZE), or with
// fsync() failing (see run_durer_on_a_full_disk), for every kind of file it writes, in render,
// batch, spd and diff. A write that does not fit is an error naming the file, with a non-zero
// exit; whatever the file held before stays as it was, no temporary is left behind, and a
// batch carries on with its other jobs, logs every one and renders the failed ones again on
// --resume.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "io/image_output.h"
#include "tests/test_support.h"

namespace fs = std::filesystem;
using durer::testing::run_durer;
using durer::testing::DiskFaults;
using durer::testing::run_durer_on_a_full_disk;
using nlohmann::json;

namespace {

// A sphere under a light, filling the middle of the view; its resolution comes from --width/--height.
const char* const kScene =
    "v\nfrom 0 -5 0\nat 0 0 0\nup 0 0 1\nangle 40\nhither 0\nresolution 32 32\n"
    "b 0.1 0.1 0.2\n"
    "l 0 -5 5\n"
    "f 0.8 0.5 0.3 0.7 0.3 20 0 0\n"
    "s 0 0 0 1\n";

// Every output format durer writes compresses a 256^2 render to more than this, and an 8^2 one
// to less (each test checks its own case), so the large write fails part way and the small one fits.
constexpr unsigned long kFileLimit = 4096;
const DiskFaults kWritesPastTheLimitFail{kFileLimit, false};
const DiskFaults kSyncFails{0, true};

durer::testing::CommandResult run_durer_with_file_limit(const std::string& arguments, unsigned long limit) {
  return run_durer_on_a_full_disk(arguments, {limit, false});
}

std::string quoted(const fs::path& p) { return "'" + p.string() + "'"; }

std::string contents(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::set<std::string> files_in(const fs::path& folder) {
  std::set<std::string> names;
  for (const auto& entry : fs::directory_iterator(folder)) names.insert(entry.path().filename().string());
  return names;
}

std::vector<std::string> nonempty_lines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);)
    if (line.find_first_not_of(" \t\r") != std::string::npos) lines.push_back(line);
  return lines;
}

class DiskFull : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = durer::testing::temporary_folder("disk-full");
    out_ = dir_ / "out";
    fs::create_directories(out_);
    scene_ = dir_ / "sphere.nff";
    std::ofstream(scene_) << kScene;
  }
  void TearDown() override {
    std::error_code ignored;
    fs::remove_all(dir_, ignored);
  }

  std::string render(int size, const fs::path& output) const {
    return "render " + quoted(scene_) + " --threads 1 --width " + std::to_string(size) + " --height " +
           std::to_string(size) + " -o " + quoted(output);
  }

  // Renders a good small image to `name`, then a large one over it on a "full disk": the
  // command fails naming the file, and the small image and nothing else is in the folder.
  void expect_render_keeps_the_previous_image(const std::string& name, const DiskFaults& faults) {
    const fs::path folder = out_ / ("case-" + name);
    fs::create_directories(folder);
    const fs::path image = folder / name;
    const fs::path unlimited = dir_ / ("unlimited-" + name);
    ASSERT_EQ(run_durer(render(256, unlimited)).exit_code, 0);
    ASSERT_GT(fs::file_size(unlimited), kFileLimit) << "the large render must not fit under the limit";
    fs::remove(unlimited);
    const auto small = run_durer(render(8, image));
    ASSERT_EQ(small.exit_code, 0) << small.output;
    ASSERT_LT(fs::file_size(image), kFileLimit);
    const std::string before = contents(image);

    const auto full = run_durer_on_a_full_disk(render(256, image), faults);
    EXPECT_EQ(full.exit_code, 1) << full.output;
    const auto lines = nonempty_lines(full.output);
    ASSERT_EQ(lines.size(), 1u) << full.output;
    EXPECT_NE(lines[0].find("error"), std::string::npos) << full.output;
    EXPECT_NE(lines[0].find(image.string()), std::string::npos) << "names the file:\n" << full.output;
    EXPECT_TRUE(contents(image) == before) << "the previous image was replaced";
    EXPECT_EQ(files_in(folder), std::set<std::string>{name}) << "a temporary was left behind";
  }

  fs::path dir_, out_, scene_;
};

TEST_F(DiskFull, render_to_exr_fails_and_keeps_the_previous_image) {
  expect_render_keeps_the_previous_image("a.exr", kWritesPastTheLimitFail);
  expect_render_keeps_the_previous_image("b.exr", kSyncFails);
}
TEST_F(DiskFull, render_to_png_fails_and_keeps_the_previous_image) {
  expect_render_keeps_the_previous_image("a.png", kWritesPastTheLimitFail);
  expect_render_keeps_the_previous_image("b.png", kSyncFails);
}
TEST_F(DiskFull, render_to_jpeg_fails_and_keeps_the_previous_image) {
  expect_render_keeps_the_previous_image("a.jpg", kWritesPastTheLimitFail);
  expect_render_keeps_the_previous_image("b.jpg", kSyncFails);
}
TEST_F(DiskFull, render_to_tiff_fails_and_keeps_the_previous_image) {
  expect_render_keeps_the_previous_image("a.tif", kWritesPastTheLimitFail);
  expect_render_keeps_the_previous_image("b.tif", kSyncFails);
}
// SGI's plugin cannot encode into memory: the image is written by the plugin and read back.
TEST_F(DiskFull, render_to_a_format_written_by_its_plugin_fails_and_keeps_the_previous_image) {
  expect_render_keeps_the_previous_image("a.sgi", kWritesPastTheLimitFail);
  expect_render_keeps_the_previous_image("b.sgi", kSyncFails);
}

TEST_F(DiskFull, batch_fails_the_jobs_that_do_not_fit_renders_the_rest_logs_all_and_resumes_the_failed) {
  const fs::path manifest = dir_ / "jobs.json";
  std::ofstream(manifest) << R"({"defaults": {"resolution": [8, 8]}, "jobs": [
      {"name": "first", "scene": "sphere.nff", "output": "out/first.exr"},
      {"name": "large png", "scene": "sphere.nff", "output": "out/large.png", "resolution": [256, 256]},
      {"name": "large jpeg", "scene": "sphere.nff", "output": "out/large.jpg", "resolution": [256, 256]},
      {"name": "last", "scene": "sphere.nff", "output": "out/last.exr"}]})";
  const fs::path log = dir_ / "log.jsonl";
  const std::string batch = "batch " + quoted(manifest) + " --threads 1 --log " + quoted(log);
  const auto full = run_durer_with_file_limit(batch, kFileLimit);
  EXPECT_EQ(full.exit_code, 1) << full.output;
  EXPECT_NE(full.output.find("2 ok, 0 skipped, 2 failed"), std::string::npos) << full.output;
  EXPECT_NE(full.output.find((out_ / "large.png").string()), std::string::npos) << full.output;
  EXPECT_NE(full.output.find((out_ / "large.jpg").string()), std::string::npos) << full.output;
  EXPECT_EQ(files_in(out_), (std::set<std::string>{"first.exr", "last.exr"})) << full.output;

  std::vector<json> lines;
  std::ifstream in(log);
  for (std::string line; std::getline(in, line);) lines.push_back(json::parse(line));
  ASSERT_EQ(lines.size(), 4u) << contents(log);
  std::map<std::string, std::string> status;
  for (const json& l : lines) status[l["job"].get<std::string>()] = l["status"].get<std::string>();
  EXPECT_EQ(status, (std::map<std::string, std::string>{
                        {"first", "ok"}, {"large png", "failed"}, {"large jpeg", "failed"}, {"last", "ok"}}));

  const auto resumed = run_durer(batch + " --resume");
  EXPECT_EQ(resumed.exit_code, 0) << resumed.output;
  EXPECT_NE(resumed.output.find("2 ok, 2 skipped, 0 failed"), std::string::npos) << resumed.output;
  EXPECT_EQ(files_in(out_), (std::set<std::string>{"first.exr", "large.png", "large.jpg", "last.exr"}));
}

TEST_F(DiskFull, batch_log_that_cannot_grow_is_an_error_and_keeps_whole_lines) {
  const fs::path manifest = dir_ / "jobs.json";
  std::ofstream(manifest) << R"({"jobs": [{"scene": "sphere.nff", "output": "out/a.exr", "resolution": [8, 8]}]})";
  const fs::path log = dir_ / "log.jsonl";
  // A log that a job's line (about 400 bytes) no longer fits under the limit.
  std::string earlier;
  while (earlier.size() + 200 < kFileLimit) earlier += R"({"job": "earlier", "status": "ok"})" "\n";
  std::ofstream(log) << earlier;
  const auto full =
      run_durer_with_file_limit("batch " + quoted(manifest) + " --threads 1 --log " + quoted(log), kFileLimit);
  EXPECT_NE(full.exit_code, 0) << full.output;
  EXPECT_NE(full.output.find(log.string()), std::string::npos) << "names the log:\n" << full.output;
  EXPECT_TRUE(contents(log) == earlier) << "the log lost its last line or gained half a one:\n"
                                       << contents(log).substr(earlier.size() - 40);
}

TEST_F(DiskFull, spd_output_fails_and_keeps_the_previous_scene) {
  const fs::path nff = out_ / "balls.nff";
  ASSERT_EQ(run_durer("spd balls --size 1 -o " + quoted(nff)).exit_code, 0);
  const std::string before = contents(nff);
  ASSERT_GT(run_durer("spd balls --size 3").output.size(), kFileLimit);
  const auto full = run_durer_with_file_limit("spd balls --size 3 -o " + quoted(nff), kFileLimit);
  EXPECT_EQ(full.exit_code, 1) << full.output;
  EXPECT_NE(full.output.find(nff.string()), std::string::npos) << full.output;
  EXPECT_TRUE(contents(nff) == before) << "the previous scene was replaced";
  EXPECT_EQ(files_in(out_), std::set<std::string>{"balls.nff"});
}

// /dev/full refuses every write with ENOSPC.
TEST_F(DiskFull, spd_to_a_full_standard_output_fails) {
  ASSERT_TRUE(fs::exists("/dev/full"));
  const auto full = run_durer_on_a_full_disk("spd balls --size 1 > /dev/full", DiskFaults{});
  EXPECT_EQ(full.exit_code, 1) << full.output;
  EXPECT_NE(full.output.find("standard output"), std::string::npos) << full.output;
}

class DiskFullDiff : public DiskFull {
 protected:
  // Grey with uniform noise of +-0.02: two of them differ by up to 0.04, so their heat map
  // (errors over 2 x --fail 0.016 are all red) is noise too, which does not compress.
  std::string noise_image(const std::string& name, int size, unsigned seed) const {
    durer::Film film(size, size);
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(0.48f, 0.52f);
    for (durer::Rgb& p : film.pixels()) p = durer::Rgb(u(rng), u(rng), u(rng));
    const fs::path path = dir_ / name;
    durer::write_image(path.string(), film, {});
    return quoted(path);
  }
};

TEST_F(DiskFullDiff, diff_image_fails_and_keeps_the_previous_heat_map) {
  const fs::path heat = out_ / "heat.png";
  ASSERT_EQ(run_durer("diff " + noise_image("a8.exr", 8, 1) + " " + noise_image("b8.exr", 8, 2) + " --diff-image " +
                      quoted(heat)).exit_code, 1);
  const std::string before = contents(heat);
  const std::string images = noise_image("a.exr", 128, 1) + " " + noise_image("b.exr", 128, 2);
  const auto full = run_durer_with_file_limit("diff " + images + " --diff-image " + quoted(heat), kFileLimit);
  EXPECT_EQ(full.exit_code, 2) << full.output;
  EXPECT_NE(full.output.find(heat.string() + ": "), std::string::npos) << full.output;
  EXPECT_TRUE(contents(heat) == before) << "the previous heat map was replaced";
  EXPECT_EQ(files_in(out_), std::set<std::string>{"heat.png"});
}

TEST_F(DiskFullDiff, html_report_fails_and_keeps_the_previous_report) {
  const fs::path html = out_ / "report.html";
  const std::string images = noise_image("a.exr", 8, 1) + " " + noise_image("b.exr", 8, 2);
  ASSERT_EQ(run_durer("diff " + images + " --html " + quoted(html)).exit_code, 1);
  // The report's three small pictures fit under the limit; the report itself does not.
  constexpr unsigned long kReportLimit = 1024;
  for (const char* png : {"report_reference.png", "report_test.png", "report_diff.png"})
    ASSERT_LT(fs::file_size(out_ / png), kReportLimit) << png;
  ASSERT_GT(fs::file_size(html), kReportLimit);
  const std::string before = contents(html);
  const auto full = run_durer_with_file_limit("diff " + images + " --html " + quoted(html), kReportLimit);
  EXPECT_EQ(full.exit_code, 2) << full.output;
  EXPECT_NE(full.output.find(html.string() + ": "), std::string::npos) << full.output;
  EXPECT_TRUE(contents(html) == before) << "the previous report was replaced";
  EXPECT_EQ(files_in(out_), (std::set<std::string>{"report.html", "report_reference.png", "report_test.png",
                                                   "report_diff.png"}));
}

}  // namespace
