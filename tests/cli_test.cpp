// Tests of the durer command line (apps/durer.cpp), run as a user runs it: every failure exits
// non-zero with one line that says "error" (and file:line where there is one) and leaves no
// image behind; every success writes exactly what was asked for.
#include <gtest/gtest.h>

#include <cmath>

#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "tests/test_support.h"

namespace fs = std::filesystem;

namespace {

using durer::testing::run_durer;

// A sphere filling the middle of a 32 x 32 view, lit from above the eye.
const char* const kSmallScene =
    "v\nfrom 0 -5 0\nat 0 0 0\nup 0 0 1\nangle 40\nhither 0\nresolution 32 32\n"
    "b 0.1 0.1 0.2\n"
    "l 0 -5 5\n"
    "f 0.8 0.5 0.3 0.7 0.3 20 0 0\n"
    "s 0 0 0 1\n";

const char* const kView = "v\nfrom 0 -5 0\nat 0 0 0\nup 0 0 1\nangle 40\nhither 0\nresolution 32 32\n";

std::string quoted(const fs::path& p) { return "'" + p.string() + "'"; }

std::vector<std::string> nonempty_lines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line))
    if (line.find_first_not_of(" \t\r") != std::string::npos) lines.push_back(line);
  return lines;
}

std::set<std::string> files_in(const fs::path& folder) {
  std::set<std::string> names;
  for (const auto& entry : fs::directory_iterator(folder)) names.insert(entry.path().filename().string());
  return names;
}

std::string first_bytes(const fs::path& file, size_t n) {
  std::ifstream in(file, std::ios::binary);
  std::string bytes(n, '\0');
  in.read(bytes.data(), std::streamsize(n));
  bytes.resize(size_t(in.gcount()));
  return bytes;
}

class Cli : public ::testing::Test {
 protected:
  void SetUp() override {
    scenes_ = durer::testing::temporary_folder("cli-scenes");
    images_ = durer::testing::temporary_folder("cli-images");
  }
  void TearDown() override {
    std::error_code ignored;
    fs::remove_all(scenes_, ignored);
    fs::remove_all(images_, ignored);
  }

  fs::path write_scene(const std::string& name, const std::string& text) const {
    const fs::path path = scenes_ / name;
    std::ofstream(path) << text;
    return path;
  }

  // The command must fail with one line naming an error (and `fragment`), and write no image.
  void expect_one_line_error(const std::string& arguments, const std::string& fragment) const {
    const auto result = run_durer(arguments);
    EXPECT_NE(result.exit_code, 0) << "durer " << arguments;
    const auto lines = nonempty_lines(result.output);
    EXPECT_EQ(lines.size(), 1u) << "durer " << arguments << " said:\n" << result.output;
    EXPECT_NE(result.output.find("error"), std::string::npos) << result.output;
    EXPECT_NE(result.output.find(fragment), std::string::npos)
        << "expected '" << fragment << "' in:\n" << result.output;
    EXPECT_TRUE(fs::is_empty(images_)) << "durer " << arguments << " left files in " << images_;
  }

  std::string output_option() const { return "-o " + quoted(images_ / "out.exr") + " -o " + quoted(images_ / "out.png"); }

  fs::path scenes_, images_;
};

// ---------------------------------------------------------------------------------------------
// Failures

TEST_F(Cli, unknown_command_is_a_one_line_error) {
  expect_one_line_error("frobnicate", "frobnicate");
}

TEST_F(Cli, malformed_number_on_the_command_line_is_a_one_line_error) {
  expect_one_line_error("render --width abc " + output_option(), "abc");
}

TEST_F(Cli, negative_width_on_the_command_line_is_a_one_line_error) {
  const fs::path scene = write_scene("small.nff", kSmallScene);
  expect_one_line_error("render " + quoted(scene) + " --width -5 " + output_option(), "-5");
}

TEST_F(Cli, crop_window_outside_the_image_is_a_one_line_error) {
  const fs::path scene = write_scene("small.nff", kSmallScene);
  expect_one_line_error("render " + quoted(scene) + " --crop 20,0,16,8 " + output_option(),
                        "crop window 16x8 at (20, 0) does not fit the 32x32 image");
  expect_one_line_error("render " + quoted(scene) + " --crop 1,2,3 " + output_option(), "crop");
}

TEST_F(Cli, unknown_triangle_test_is_a_one_line_error_naming_the_option) {
  const fs::path scene = write_scene("small.nff", kSmallScene);
  expect_one_line_error("render " + quoted(scene) + " --triangles fast " + output_option(), "--triangles");
}

TEST_F(Cli, missing_scene_file_is_a_one_line_error_naming_it) {
  expect_one_line_error("render " + quoted(scenes_ / "absent.nff") + " " + output_option(), "absent.nff");
}

TEST_F(Cli, nff_polygon_with_two_vertices_is_a_one_line_error_naming_file_and_line) {
  const fs::path scene = write_scene("two_vertices.nff", std::string(kView) + "p 2\n0 0 0\n1 0 0\n");
  expect_one_line_error("render " + quoted(scene) + " " + output_option(), "two_vertices.nff:8:");
}

TEST_F(Cli, negative_resolution_in_an_nff_file_is_a_one_line_error_naming_file_and_line) {
  const fs::path scene =
      write_scene("negative.nff", "v\nfrom 0 -5 0\nat 0 0 0\nup 0 0 1\nangle 40\nhither 0\nresolution 32 -32\n");
  expect_one_line_error("render " + quoted(scene) + " " + output_option(), "negative.nff:7:");
}

TEST_F(Cli, nan_in_the_scene_file_is_a_one_line_error_naming_file_and_line) {
  const fs::path scene = write_scene("nan.nff", std::string(kView) + "l 0 -5 5\ns 0 nan 0 1\n");
  expect_one_line_error("render " + quoted(scene) + " " + output_option(), "nan.nff:9:");
}

TEST_F(Cli, output_into_a_folder_that_does_not_exist_is_a_one_line_error_and_writes_nothing) {
  const fs::path scene = write_scene("small.nff", kSmallScene);
  expect_one_line_error("render " + quoted(scene) + " -o " + quoted(images_ / "out.exr") + " -o " +
                            quoted(images_ / "missing" / "out.png"),
                        "does not exist");
  // The other output, whose folder exists, is not written either: nothing was rendered.
  EXPECT_FALSE(fs::exists(images_ / "out.exr"));
}

// ---------------------------------------------------------------------------------------------
// Successes

TEST_F(Cli, render_removes_the_temporaries_a_killed_run_left_in_its_output_folder) {
  const fs::path scene = write_scene("small.nff", kSmallScene);
  // A pid that no longer runs: a child that has exited and been reaped.
  const pid_t child = fork();
  if (child == 0) _exit(0);
  ASSERT_GT(child, 0);
  waitpid(child, nullptr, 0);
  const std::string dead = std::to_string(child), alive = std::to_string(getpid());
  for (const std::string& name : std::vector<std::string>{".tmp-" + dead + "-x.exr", ".tmp-" + alive + "-young.png",
                                 ".tmp-" + alive + "-old.png", ".tmp-notapid-x.png", ".tmp-" + dead,
                                 "notes.txt"})
    std::ofstream(images_ / name) << "partial";
  // A live process's temporary older than an hour: its pid was reused.
  fs::last_write_time(images_ / (".tmp-" + alive + "-old.png"),
                      fs::file_time_type::clock::now() - std::chrono::hours(2));
  const auto result = run_durer("render " + quoted(scene) + " --threads 1 -o " + quoted(images_ / "x.exr"));
  ASSERT_EQ(result.exit_code, 0) << result.output;
  EXPECT_EQ(files_in(images_), (std::set<std::string>{"x.exr", ".tmp-" + alive + "-young.png", ".tmp-notapid-x.png",
                                                      ".tmp-" + dead, "notes.txt"}));
}

TEST_F(Cli, render_writes_only_the_image_it_is_asked_for) {
  const fs::path scene = write_scene("small.nff", kSmallScene);
  const auto result = run_durer("render " + quoted(scene) + " --threads 1 -o " + quoted(images_ / "x.exr"));
  ASSERT_EQ(result.exit_code, 0) << result.output;
  EXPECT_EQ(files_in(images_), std::set<std::string>{"x.exr"});
  EXPECT_EQ(first_bytes(images_ / "x.exr", 4), std::string("\x76\x2f\x31\x01", 4));  // OpenEXR magic
  EXPECT_EQ(files_in(scenes_), std::set<std::string>{"small.nff"});
}

TEST_F(Cli, render_with_two_outputs_writes_both) {
  const fs::path scene = write_scene("small.nff", kSmallScene);
  const auto result = run_durer("render " + quoted(scene) + " --width 16 --height 8 -o " +
                                quoted(images_ / "a.exr") + " -o " + quoted(images_ / "b.png"));
  ASSERT_EQ(result.exit_code, 0) << result.output;
  EXPECT_EQ(files_in(images_), (std::set<std::string>{"a.exr", "b.png"}));
  EXPECT_EQ(first_bytes(images_ / "a.exr", 4), std::string("\x76\x2f\x31\x01", 4));
  EXPECT_EQ(first_bytes(images_ / "b.png", 4), std::string("\x89PNG", 4));
}

TEST_F(Cli, render_with_a_crop_window_writes_an_image_of_the_windows_size) {
  const fs::path scene = write_scene("small.nff", kSmallScene);
  const auto result = run_durer("render " + quoted(scene) + " --crop 5,9,12,7 -o " + quoted(images_ / "c.png"));
  ASSERT_EQ(result.exit_code, 0) << result.output;
  EXPECT_NE(result.output.find("32x32 (crop 12x7 at 5,9)"), std::string::npos) << result.output;
  // PNG's IHDR: width and height, big-endian, at bytes 16 and 20.
  const std::string header = first_bytes(images_ / "c.png", 24);
  ASSERT_EQ(header.size(), 24u);
  EXPECT_EQ(std::string(header.data() + 16, 8), std::string("\0\0\0\x0c\0\0\0\x07", 8));
}

// The variance image serves durer diff's noise-aware test, as Mitsuba 3's reference variance
// images do: the reference is rendered with one, a render of the same scene passes against
// it, and a render whose light is 10% brighter fails. (The test's own 16 samples would make a
// poor variance estimate: a pixel of a penumbra whose 16 shadow rays all miss the light shows
// none.)
TEST_F(Cli, variance_image_drives_the_noise_aware_diff) {
  const std::string area =
      "v\nfrom 0 -5 2\nat 0 0 0\nup 0 0 1\nangle 40\nhither 0\nresolution 24 24\nb 0 0 0\n"
      "f 0.8 0.8 0.8 0.9 0 0 0 0\np 4 -3 -3 0 3 -3 0 3 3 0 -3 3 0\ns 0 0 0.6 0.5\n";
  write_scene("area.nff", area);
  const std::string light = "\"lights\": [{\"type\": \"quad\", \"corner\": [-1, -1, 3], \"edge_u\": [0, 2, 0], "
                            "\"edge_v\": [2, 0, 0], \"samples\": 1, \"radiance\": ";
  const fs::path json = write_scene("area.json", "{\"include_nff\": \"area.nff\", " + light + "[3, 3, 3]}]}");
  const fs::path bright = write_scene("bright.json", "{\"include_nff\": \"area.nff\", " + light + "[3.3, 3.3, 3.3]}]}");
  const fs::path ref = images_ / "ref.exr", var = images_ / "var.exr", test = images_ / "test.exr",
                 hot = images_ / "hot.exr";
  const auto reference = run_durer("render " + quoted(json) + " --spp 1024 --seed 7 -o " + quoted(ref) +
                                   " --variance-image " + quoted(var));
  ASSERT_EQ(reference.exit_code, 0) << reference.output;
  EXPECT_NE(reference.output.find("(Neyman) would reach uniform sampling's MSE with"), std::string::npos)
      << reference.output;
  ASSERT_EQ(run_durer("render " + quoted(json) + " --spp 16 --seed 1 -o " + quoted(test)).exit_code, 0);
  ASSERT_EQ(run_durer("render " + quoted(bright) + " --spp 16 --seed 1 -o " + quoted(hot)).exit_code, 0);
  const std::string noise_aware = " --noise-aware --variance " + quoted(var) + " --test-spp 16 --reference-spp 1024";
  const auto same = run_durer("diff " + quoted(ref) + " " + quoted(test) + noise_aware);
  EXPECT_EQ(same.exit_code, 0) << same.output;
  const auto biased = run_durer("diff " + quoted(ref) + " " + quoted(hot) + noise_aware);
  EXPECT_EQ(biased.exit_code, 1) << biased.output;
  // Not with weights that make a per-sample variance meaningless, and not into a PNG; and
  // then no image at all.
  const auto contrast = run_durer("render " + quoted(json) + " --pixel-sampling adaptive-contrast -o " +
                                  quoted(images_ / "c.exr") + " --variance-image " + quoted(images_ / "cv.exr"));
  EXPECT_EQ(contrast.exit_code, 1);
  EXPECT_NE(contrast.output.find("adaptive-contrast"), std::string::npos) << contrast.output;
  EXPECT_FALSE(fs::exists(images_ / "c.exr"));
  EXPECT_NE(run_durer("render " + quoted(json) + " -o " + quoted(images_ / "p.exr") + " --variance-image " +
                      quoted(images_ / "v.png")).exit_code, 0);
  EXPECT_FALSE(fs::exists(images_ / "p.exr"));
}

const char* const kRenderOptions[] = {"--width", "--height", "--spp", "--threads", "--max-depth", "--seed", "-o"};

TEST_F(Cli, help_exits_zero_and_names_every_render_option) {
  const auto result = run_durer("--help");
  EXPECT_EQ(result.exit_code, 0) << result.output;
  for (const char* command : {"render", "trace", "spd"})
    EXPECT_NE(result.output.find(command), std::string::npos) << "no " << command << " in:\n" << result.output;
  for (const char* option : kRenderOptions)
    EXPECT_NE(result.output.find(option), std::string::npos) << "no " << option << " in:\n" << result.output;
}

TEST_F(Cli, render_help_exits_zero_and_names_every_option) {
  const auto result = run_durer("render --help");
  EXPECT_EQ(result.exit_code, 0) << result.output;
  for (const char* option : kRenderOptions)
    EXPECT_NE(result.output.find(option), std::string::npos) << "no " << option << " in:\n" << result.output;
}

TEST_F(Cli, spd_balls_of_size_two_prints_an_nff_sphereflake_of_91_spheres) {
  const auto result = run_durer("spd balls --size 2");
  ASSERT_EQ(result.exit_code, 0) << result.output;
  int spheres = 0, views = 0;
  for (const std::string& line : nonempty_lines(result.output)) {
    if (line.rfind("s ", 0) == 0) ++spheres;
    if (line == "v") ++views;
  }
  EXPECT_EQ(spheres, 91);  // 1 + 9 + 81
  EXPECT_EQ(views, 1);
}

TEST_F(Cli, trace_prints_json_whose_primary_ray_has_shadow_children) {
  const fs::path scene = write_scene("small.nff", kSmallScene);
  const auto result = run_durer("trace " + quoted(scene) + " --pixel 16 16");
  ASSERT_EQ(result.exit_code, 0) << result.output;
  nlohmann::json trace;
  ASSERT_NO_THROW(trace = nlohmann::json::parse(result.output)) << result.output;
  EXPECT_EQ(trace["pixel"], nlohmann::json::array({16, 16}));
  const nlohmann::json& tree = trace["tree"];
  EXPECT_EQ(tree["type"], "primary");
  ASSERT_TRUE(tree["hit"].is_object()) << tree.dump(2);
  EXPECT_EQ(tree["hit"]["shape"], "sphere");
  ASSERT_TRUE(tree.contains("children")) << tree.dump(2);
  int shadow_rays = 0;
  for (const auto& child : tree["children"])
    if (child["type"] == "shadow") {
      ++shadow_rays;
      EXPECT_EQ(child["occluded"], false);  // nothing lies between the sphere's front and the light
    }
  EXPECT_EQ(shadow_rays, 1);  // one light
  EXPECT_EQ(trace["rays"]["shadow"], 1);
  EXPECT_TRUE(files_in(scenes_) == std::set<std::string>{"small.nff"});
}

// A scene far from its file's origin is rendered in the camera's frame, but `trace` speaks the
// file's coordinates: the camera ray starts at the file's `from` and hits the sphere's front.
TEST_F(Cli, trace_prints_positions_in_the_files_coordinates) {
  const fs::path scene = write_scene(
      "far.nff",
      "v\nfrom 100000 -99995 100000\nat 100000 -100000 100000\nup 0 0 1\nangle 30\nhither 0\nresolution 9 9\n"
      "l 100000 -99990 100005\nf 1 1 1 1 0 0 0 0\ns 100000 -100000 100000 1\n");
  const auto result = run_durer("trace " + quoted(scene) + " --pixel 4 4");
  ASSERT_EQ(result.exit_code, 0) << result.output;
  const nlohmann::json tree = nlohmann::json::parse(result.output)["tree"];
  EXPECT_EQ(tree["origin"], nlohmann::json::array({100000.0, -99995.0, 100000.0}));
  ASSERT_TRUE(tree["hit"].is_object()) << tree.dump(2);
  // On the sphere of radius 1 about (1e5, -1e5, 1e5), on its side facing the camera.
  const auto& p = tree["hit"]["point"];
  const double dx = p[0].get<double>() - 100000.0, dy = p[1].get<double>() + 100000.0,
               dz = p[2].get<double>() - 100000.0;
  EXPECT_NEAR(std::sqrt(dx * dx + dy * dy + dz * dz), 1.0, 1e-4);
  EXPECT_GT(dy, 0.9);
}

}  // namespace
