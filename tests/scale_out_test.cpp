// Rendering past one machine (apps/scale_out.h): batch shards from the scheduler's
// environment, balanced by cost; one frame as tiles (`durer render --tile I/N`) merged by
// `durer merge` into the very bits one render gives; and the errors of both.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "apps/scale_out.h"
#include "io/image_metadata.h"
#include "tests/test_support.h"

namespace fs = std::filesystem;
using durer::testing::CommandResult;
using durer::testing::run_durer;

namespace durer {
namespace {

std::string quoted(const fs::path& p) { return "'" + p.string() + "'"; }

std::vector<std::string> nonempty_lines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);)
    if (line.find_first_not_of(" \t\r") != std::string::npos) lines.push_back(line);
  return lines;
}

// ---------------------------------------------------------------------------------------------
// The split itself.

TEST(ScaleOut, index_of_count_is_parsed_strictly) {
  int i = -1, n = -1;
  parse_index_of_count("3/8", i, n);
  EXPECT_EQ(i, 3);
  EXPECT_EQ(n, 8);
  for (const char* bad : {"3", "3/", "/8", "a/8", "3/8x", "-1/4", "1/-4", "+1/4", " 1/4", "1/4/2", "99999999999/4"})
    EXPECT_THROW(parse_index_of_count(bad, i, n), std::invalid_argument) << bad;
  for (const char* out_of_range : {"4/4", "0/0", "9/3"}) {
    try {
      parse_index_of_count(out_of_range, i, n);
      ADD_FAILURE() << out_of_range;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("needs 0 <= I < N"), std::string::npos) << e.what();
    }
  }
}

std::function<const char*(const char*)> environment(const std::map<std::string, std::string>& vars) {
  return [vars](const char* name) -> const char* {
    const auto it = vars.find(name);
    return it == vars.end() ? nullptr : it->second.c_str();
  };
}

TEST(ScaleOut, shard_auto_reads_slurms_array_task) {
  ShardSlot s = shard_slot("auto", environment({{"SLURM_ARRAY_TASK_ID", "2"}, {"SLURM_ARRAY_TASK_COUNT", "5"},
                                                {"SLURM_ARRAY_JOB_ID", "77"}}));
  EXPECT_EQ(s.index, 2);
  EXPECT_EQ(s.count, 5);
  EXPECT_TRUE(s.balanced);
  EXPECT_EQ(s.task, "77_2");
  // --array=1-4: ids 1..4 are tasks 0..3; --array=10-16:3: ids 10, 13, 16 are tasks 0, 1, 2.
  s = shard_slot("auto", environment({{"SLURM_ARRAY_TASK_ID", "4"}, {"SLURM_ARRAY_TASK_COUNT", "4"},
                                      {"SLURM_ARRAY_TASK_MIN", "1"}}));
  EXPECT_EQ(s.index, 3);
  s = shard_slot("auto", environment({{"SLURM_ARRAY_TASK_ID", "13"}, {"SLURM_ARRAY_TASK_COUNT", "3"},
                                      {"SLURM_ARRAY_TASK_MIN", "10"}, {"SLURM_ARRAY_TASK_STEP", "3"}}));
  EXPECT_EQ(s.index, 1);
  EXPECT_EQ(s.count, 3);
  // auto/N with Slurm: N must be the array's size.
  EXPECT_EQ(shard_slot("auto/5", environment({{"SLURM_ARRAY_TASK_ID", "2"}, {"SLURM_ARRAY_TASK_COUNT", "5"}})).count, 5);
  EXPECT_THROW(shard_slot("auto/4", environment({{"SLURM_ARRAY_TASK_ID", "2"}, {"SLURM_ARRAY_TASK_COUNT", "5"}})),
               UsageError);
  // I/N is the old split, by index modulo N, whatever the environment says.
  s = shard_slot("1/3", environment({{"SLURM_ARRAY_TASK_ID", "2"}, {"SLURM_ARRAY_TASK_COUNT", "5"}}));
  EXPECT_EQ(s.index, 1);
  EXPECT_EQ(s.count, 3);
  EXPECT_FALSE(s.balanced);
}

TEST(ScaleOut, shard_auto_reads_kubernetes_completion_index_with_a_given_count) {
  const ShardSlot s = shard_slot("auto/6", environment({{"JOB_COMPLETION_INDEX", "5"}}));
  EXPECT_EQ(s.index, 5);
  EXPECT_EQ(s.count, 6);
  EXPECT_EQ(s.task, "index 5");
}

TEST(ScaleOut, a_missing_or_malformed_environment_is_bad_usage_naming_the_variable) {
  auto message = [](const std::string& spec, const std::map<std::string, std::string>& vars) {
    try {
      shard_slot(spec, environment(vars));
    } catch (const UsageError& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  EXPECT_NE(message("auto", {}).find("SLURM_ARRAY_TASK_ID"), std::string::npos);
  EXPECT_NE(message("auto", {}).find(kShardUsage), std::string::npos);
  EXPECT_NE(message("auto", {{"JOB_COMPLETION_INDEX", "1"}}).find("auto/N"), std::string::npos);
  EXPECT_NE(message("auto", {{"SLURM_ARRAY_TASK_ID", "x1"}, {"SLURM_ARRAY_TASK_COUNT", "4"}}).find("SLURM_ARRAY_TASK_ID='x1'"),
            std::string::npos);
  EXPECT_NE(message("auto", {{"SLURM_ARRAY_TASK_ID", "1"}}).find("SLURM_ARRAY_TASK_COUNT"), std::string::npos);
  // --array=0,5,9: id 9 of 3 tasks is out of range.
  EXPECT_NE(message("auto", {{"SLURM_ARRAY_TASK_ID", "9"}, {"SLURM_ARRAY_TASK_COUNT", "3"}}).find("of an array of 3"),
            std::string::npos);
  EXPECT_NE(message("auto/3", {{"JOB_COMPLETION_INDEX", "3"}}).find("below N=3"), std::string::npos);
  EXPECT_NE(message("auto/0", {{"JOB_COMPLETION_INDEX", "0"}}).find("auto/N"), std::string::npos);
  EXPECT_NE(message("auto/x", {}).find("auto/N"), std::string::npos);
}

double most_expensive_shard(const std::vector<double>& costs, const std::vector<int>& shard, int count) {
  std::vector<double> load(size_t(count), 0);
  for (size_t i = 0; i < costs.size(); ++i) load[size_t(shard[i])] += costs[i];
  return *std::max_element(load.begin(), load.end());
}

// The best split into consecutive runs, by trying every one (small cases only).
double best_consecutive_split(const std::vector<double>& costs, int count) {
  const size_t n = costs.size();
  std::vector<std::vector<double>> best(n + 1, std::vector<double>(size_t(count) + 1, 1e300));
  best[0][0] = 0;
  for (size_t i = 1; i <= n; ++i)
    for (int k = 1; k <= count; ++k)
      for (size_t j = 0; j < i; ++j) {
        double run = 0;
        for (size_t t = j; t < i; ++t) run += costs[t];
        best[i][size_t(k)] = std::min(best[i][size_t(k)], std::max(best[j][size_t(k) - 1], run));
      }
  double b = 1e300;
  for (int k = 1; k <= count; ++k) b = std::min(b, best[n][size_t(k)]);
  return b;
}

TEST(ScaleOut, balanced_shards_keep_one_heavy_job_from_holding_up_the_array) {
  // One job of 100 units among 20 of 1: modulo 4 puts the heavy one with 5 others (105), the
  // balanced split gives it a shard alone and shares the rest among the other three.
  std::vector<double> costs(21, 1.0);
  costs[4] = 100;
  const std::vector<int> shard = balance_shards(costs, 4);
  EXPECT_DOUBLE_EQ(most_expensive_shard(costs, shard, 4), 100);
  std::vector<int> modulo(costs.size());
  for (size_t i = 0; i < costs.size(); ++i) modulo[i] = int(i % 4);
  EXPECT_DOUBLE_EQ(most_expensive_shard(costs, modulo, 4), 105);
  // Consecutive runs, each shard used.
  for (size_t i = 1; i < shard.size(); ++i) EXPECT_TRUE(shard[i] == shard[i - 1] || shard[i] == shard[i - 1] + 1);
  EXPECT_EQ(shard.front(), 0);
  EXPECT_EQ(shard.back(), 3);
}

TEST(ScaleOut, balanced_shards_are_the_best_consecutive_split_and_fill_every_shard) {
  uint64_t state = 12345;
  auto next = [&state] {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    return double((state >> 33) % 1000) + 1;
  };
  for (int trial = 0; trial < 200; ++trial) {
    const size_t n = 1 + size_t(trial % 13);
    const int count = 1 + trial % 5;
    std::vector<double> costs(n);
    for (double& c : costs) c = (trial % 3 == 0) ? 1.0 : next();
    const std::vector<int> shard = balance_shards(costs, count);
    ASSERT_EQ(shard.size(), n);
    const double got = most_expensive_shard(costs, shard, count), best = best_consecutive_split(costs, count);
    EXPECT_LE(got, best * (1 + 1e-9)) << "trial " << trial;
    std::set<int> used(shard.begin(), shard.end());
    EXPECT_EQ(used.size(), std::min(n, size_t(count))) << "trial " << trial;
    for (size_t i = 1; i < n; ++i) EXPECT_GE(shard[i], shard[i - 1]);
    EXPECT_EQ(balance_shards(costs, count), shard) << "the same costs give the same split";
  }
}

TEST(ScaleOut, tiles_cover_the_image_exactly_once_on_a_grid_cut_at_multiples_of_16) {
  for (const auto& [w, h, n] : std::vector<std::tuple<int, int, int>>{
           {1920, 1080, 4}, {1920, 1080, 6}, {1000, 700, 7}, {32, 32, 4}, {5, 3, 15}, {640, 480, 1}, {97, 61, 12}}) {
    const std::vector<PixelWindow> tiles = tile_windows(w, h, n);
    ASSERT_EQ(int(tiles.size()), n);
    std::vector<int> covered(size_t(w) * h, 0);
    for (const PixelWindow& t : tiles) {
      ASSERT_GT(t.width, 0);
      ASSERT_GT(t.height, 0);
      for (int y = t.y; y < t.y + t.height; ++y)
        for (int x = t.x; x < t.x + t.width; ++x) ++covered[size_t(y) * w + x];
    }
    for (int c : covered) ASSERT_EQ(c, 1) << w << "x" << h << " in " << n;
  }
  // 1920x1080 in 4: 2x2, cut at 960 and 544 (540 moved to a multiple of 16).
  const std::vector<PixelWindow> four = tile_windows(1920, 1080, 4);
  EXPECT_EQ(four[1], (PixelWindow{960, 0, 960, 544}));
  EXPECT_EQ(four[2], (PixelWindow{0, 544, 960, 536}));
  // 7 tiles: a prime, so strips across the longer side.
  EXPECT_EQ(tile_windows(1000, 700, 7)[0].height, 700);
  EXPECT_THROW(tile_windows(4, 4, 17), std::invalid_argument);
  EXPECT_THROW(tile_windows(3, 3, 5), std::invalid_argument);  // 5 makes no grid on 3x3
}

// ---------------------------------------------------------------------------------------------
// Through the command line.

// Two spheres on a plane, one lit by a point light, one by a sphere light (NFF): edges, a
// penumbra and a highlight, so that the strategies place their samples differently.
const char* const kScene =
    "v\nfrom 0 -6 1.5\nat 0 0 0.4\nup 0 0 1\nangle 40\nhither 0.01\nresolution 48 40\n"
    "b 0.2 0.25 0.4\n"
    "l -3 -4 6\n"
    "f 0.8 0.5 0.3 0.7 0.3 20 0 0\n"
    "s -0.8 0 0.6 0.6\n"
    "f 0.3 0.6 0.9 0.6 0.4 40 0.3 1.5\n"
    "s 0.9 0.3 0.5 0.5\n"
    "f 0.7 0.7 0.7 1 0 0 0 0\n"
    "p 4\n-5 -5 0\n5 -5 0\n5 5 0\n-5 5 0\n";

class Tiles : public ::testing::Test {
 protected:
  void SetUp() override {
    folder_ = durer::testing::temporary_folder("scale-out");
    std::ofstream(folder_ / "scene.nff") << kScene;
    std::ofstream(folder_ / "other.nff") << std::string(kScene) + "s 0 -1 1.2 0.2\n";
  }
  void TearDown() override {
    std::error_code ignored;
    fs::remove_all(folder_, ignored);
  }
  fs::path path(const std::string& name) const { return folder_ / name; }

  // Renders `scene` whole and as `count` tiles with `options`, merges them and returns whether
  // every pixel is bit for bit the whole render's.
  void expect_tiles_merge_to_the_whole_render(const std::string& options, int count, const std::string& tag) {
    const std::string scene = quoted(path("scene.nff"));
    const CommandResult whole = run_durer("render " + scene + " " + options + " -o " + quoted(path(tag + "-whole.exr")));
    ASSERT_EQ(whole.exit_code, 0) << whole.output;
    std::string tiles;
    for (int i = 0; i < count; ++i) {
      const fs::path tile = path(tag + "-tile" + std::to_string(i) + ".exr");
      const CommandResult r = run_durer("render " + scene + " " + options + " --threads " + std::to_string(1 + i % 2) +
                                        " --tile " + std::to_string(i) + "/" + std::to_string(count) + " -o " + quoted(tile));
      ASSERT_EQ(r.exit_code, 0) << r.output;
      tiles = quoted(tile) + " " + tiles;  // in reverse order: merge takes them in any order
    }
    const CommandResult m = run_durer("merge " + tiles + "-o " + quoted(path(tag + "-merged.exr")));
    ASSERT_EQ(m.exit_code, 0) << m.output;
    const Film a = read_film(path(tag + "-whole.exr").string()), b = read_film(path(tag + "-merged.exr").string());
    ASSERT_EQ(a.width(), b.width());
    ASSERT_EQ(a.height(), b.height());
    int differing = 0;
    for (size_t i = 0; i < a.pixels().size(); ++i)
      differing += std::memcmp(&a.pixels()[i], &b.pixels()[i], sizeof(Rgb)) != 0;
    EXPECT_EQ(differing, 0) << tag << ": " << options << " in " << count << " tiles";
    // The merged image says what one render says (less timings), and how many tiles made it.
    auto whole_meta = read_image_attributes(path(tag + "-whole.exr").string(), "durer:");
    auto merged_meta = read_image_attributes(path(tag + "-merged.exr").string(), "durer:");
    EXPECT_EQ(merged_meta["durer:merged_tiles"], std::to_string(count));
    for (const char* key : {"durer:render_time_s", "durer:render_cpu_s", "durer:threads", "durer:merged_tiles"}) {
      whole_meta.erase(key);
      merged_meta.erase(key);
    }
    EXPECT_EQ(whole_meta, merged_meta);
  }

  fs::path folder_;
};

TEST_F(Tiles, merged_tiles_are_the_whole_render_bit_for_bit_for_every_strategy_and_filter) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"box", "--spp 4 --pixel-pattern stratified --filter box"},
      {"gaussian", "--spp 4 --pixel-pattern sobol --filter gaussian"},
      {"random-gaussian", "--spp 3 --pixel-pattern random --filter gaussian --aperture 0.05 --focal-distance 6"},
      {"contrast", "--pixel-sampling adaptive-contrast --contrast-threshold 0.02 --filter box"},
      {"contrast-gaussian", "--pixel-sampling adaptive-contrast --contrast-threshold 0.02 --filter gaussian"},
      {"variance", "--pixel-sampling adaptive-variance --spp 32 --variance-threshold 0.01"},
      {"path-gaussian", "--integrator path --spp 4 --filter gaussian --max-depth 4"},
  };
  for (const auto& [tag, options] : cases) expect_tiles_merge_to_the_whole_render(options, 4, tag);
  // A prime count (strips) and a size whose cuts move to multiples of 16.
  expect_tiles_merge_to_the_whole_render("--spp 2 --filter gaussian", 3, "three");
  expect_tiles_merge_to_the_whole_render("--width 100 --height 72 --spp 2 --filter gaussian", 6, "six");
}

TEST_F(Tiles, a_tile_is_an_exr_with_its_data_window_in_the_whole_image) {
  const fs::path tile = path("t.exr");
  const CommandResult r = run_durer("render " + quoted(path("scene.nff")) + " --width 100 --height 72 --tile 3/4 -o " + quoted(tile));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("tile 3/4"), std::string::npos) << r.output;
  const WindowedFilm w = read_windowed_film(tile.string());
  EXPECT_EQ(w.full_width, 100);
  EXPECT_EQ(w.full_height, 72);
  // 2x2, the cuts at 50 and 36 moved to multiples of 16.
  EXPECT_EQ(w.x, 48);
  EXPECT_EQ(w.y, 32);
  EXPECT_EQ(w.film.width(), 52);
  EXPECT_EQ(w.film.height(), 40);
  EXPECT_EQ(w.attributes.at("durer:tile"), "3/4");
  EXPECT_EQ(run_durer("render " + quoted(path("scene.nff")) + " --tile 0/4 -o " + quoted(path("t.png"))).exit_code, 1);
  EXPECT_FALSE(fs::exists(path("t.png")));
}

// A failed merge exits 1 naming the tile at fault, and writes nothing.
TEST_F(Tiles, merge_refuses_missing_overlapping_and_foreign_tiles) {
  const std::string scene = quoted(path("scene.nff"));
  auto render_tile = [&](const std::string& scene_arg, const std::string& extra, int i, const std::string& name) {
    const CommandResult r =
        run_durer("render " + scene_arg + " --spp 2 " + extra + " --tile " + std::to_string(i) + "/4 -o " + quoted(path(name)));
    ASSERT_EQ(r.exit_code, 0) << r.output;
  };
  for (int i = 0; i < 4; ++i) render_tile(scene, "", i, "t" + std::to_string(i) + ".exr");
  render_tile(quoted(path("other.nff")), "", 2, "other2.exr");
  render_tile(scene, "--seed 9", 2, "seed2.exr");
  render_tile(scene, "--fov 30", 2, "fov2.exr");
  ASSERT_EQ(run_durer("render " + scene + " --spp 2 -o " + quoted(path("whole.exr"))).exit_code, 0);
  const CommandResult eight = run_durer("render " + scene + " --spp 2 --tile 5/8 -o " + quoted(path("eighth.exr")));
  ASSERT_EQ(eight.exit_code, 0) << eight.output;

  const fs::path out = path("merged.exr");
  auto expect_refused = [&](const std::vector<std::string>& tiles, const std::vector<std::string>& fragments) {
    std::string args;
    for (const std::string& t : tiles) args += quoted(path(t)) + " ";
    const CommandResult r = run_durer("merge " + args + "-o " + quoted(out));
    EXPECT_EQ(r.exit_code, 1) << r.output;
    EXPECT_EQ(nonempty_lines(r.output).size(), 1u) << r.output;
    EXPECT_NE(r.output.find("error"), std::string::npos) << r.output;
    for (const std::string& f : fragments) EXPECT_NE(r.output.find(f), std::string::npos) << f << " in " << r.output;
    EXPECT_FALSE(fs::exists(out)) << r.output;
  };
  expect_refused({"t0.exr", "t1.exr", "t3.exr"}, {"tile 2/4", "missing"});
  expect_refused({"t0.exr", "t1.exr", "t2.exr", "t3.exr", "t1.exr"}, {"t1.exr", "overlaps"});
  expect_refused({"t0.exr", "t1.exr", "other2.exr", "t3.exr"}, {"other2.exr", "durer:scene_hash"});
  expect_refused({"t0.exr", "t1.exr", "seed2.exr", "t3.exr"}, {"seed2.exr", "durer:seed"});
  expect_refused({"t0.exr", "t1.exr", "fov2.exr", "t3.exr"}, {"fov2.exr", "options"});
  expect_refused({"t0.exr", "t1.exr", "t2.exr", "eighth.exr"}, {"eighth.exr", "of 8 tiles"});
  expect_refused({"t0.exr", "whole.exr"}, {"whole.exr", "not a tile"});
  expect_refused({"t0.exr", "t1.exr", "t2.exr", "gone.exr"}, {"gone.exr"});
  // And the four together merge.
  const CommandResult ok = run_durer("merge " + quoted(path("t2.exr")) + " " + quoted(path("t0.exr")) + " " +
                                     quoted(path("t3.exr")) + " " + quoted(path("t1.exr")) + " -o " + quoted(out));
  EXPECT_EQ(ok.exit_code, 0) << ok.output;
  EXPECT_TRUE(fs::exists(out));
}

TEST_F(Tiles, a_malformed_or_out_of_range_tile_or_shard_is_bad_usage_with_the_usage_line) {
  const std::string scene = quoted(path("scene.nff"));
  std::ofstream(path("jobs.json")) << R"({"jobs": [{"scene": "scene.nff", "output": "a.exr"}]})";
  const std::string manifest = quoted(path("jobs.json"));
  auto expect_usage = [&](const std::string& args, const std::string& usage, const std::string& fragment,
                          const std::string& prefix = "") {
    const CommandResult r = durer::testing::run_durer_in(prefix, args);
    EXPECT_EQ(r.exit_code, 2) << args << ": " << r.output;
    EXPECT_EQ(nonempty_lines(r.output).size(), 1u) << r.output;
    EXPECT_NE(r.output.find(usage), std::string::npos) << args << ": " << r.output;
    EXPECT_NE(r.output.find(fragment), std::string::npos) << args << ": " << r.output;
  };
  const std::string o = " -o " + quoted(path("t.exr"));
  expect_usage("render " + scene + " --tile 4/4" + o, kTileUsage, "needs 0 <= I < N");
  expect_usage("render " + scene + " --tile 0/0" + o, kTileUsage, "needs 0 <= I < N");
  expect_usage("render " + scene + " --tile 2" + o, kTileUsage, "is not I/N");
  expect_usage("render " + scene + " --tile -1/4" + o, kTileUsage, "is not I/N");
  expect_usage("render " + scene + " --tile a/b" + o, kTileUsage, "is not I/N");
  expect_usage("render " + scene + " --tile 0/2000" + o, kTileUsage, "too few pixels");  // 48x40 image
  expect_usage("batch " + manifest + " --shard 1/0", kShardUsage, "needs 0 <= I < N");
  expect_usage("batch " + manifest + " --shard auto/0", kShardUsage, "is not auto/N with N >= 1");
  expect_usage("batch " + manifest + " --shard autox", kShardUsage, "is not I/N");
  expect_usage("batch " + manifest + " --shard auto", kShardUsage, "SLURM_ARRAY_TASK_ID",
               "unset SLURM_ARRAY_TASK_ID JOB_COMPLETION_INDEX; ");
  expect_usage("batch " + manifest + " --shard auto", kShardUsage, "of an array of 2",
               "export SLURM_ARRAY_TASK_ID=2 SLURM_ARRAY_TASK_COUNT=2; ");
  EXPECT_FALSE(fs::exists(path("t.exr")));
  EXPECT_FALSE(fs::exists(path("a.exr")));
  EXPECT_EQ(run_durer("render " + scene + " --tile 0/4 --crop 0,0,4,4" + o).exit_code, 2);
}

// run_durer runs `durer ARGS` through the shell; a prefix of variables goes before the binary.
CommandResult run_with_environment(const std::string& variables, const std::string& arguments) {
  return durer::testing::run_durer_in("export " + variables + " && ", arguments);
}

TEST_F(Tiles, batch_shard_auto_splits_a_slurm_array_by_cost_and_logs_the_task) {
  // Six jobs, the fourth 16 times the others' pixels: balanced over 3 tasks it gets a task alone.
  std::ofstream(path("jobs.json")) << R"({"defaults": {"resolution": [16, 16], "spp": 1}, "jobs": [
      {"name": "a", "scene": "scene.nff", "output": "a.exr"},
      {"name": "b", "scene": "scene.nff", "output": "b.exr"},
      {"name": "c", "scene": "scene.nff", "output": "c.exr"},
      {"name": "big", "scene": "scene.nff", "output": "big.exr", "resolution": [64, 64]},
      {"name": "d", "scene": "scene.nff", "output": "d.exr"},
      {"name": "e", "scene": "scene.nff", "output": "e.exr"}]})";
  std::map<std::string, std::string> task_of;
  for (int t = 0; t < 3; ++t) {
    const std::string log = path("log" + std::to_string(t) + ".jsonl").string();
    const CommandResult r = run_with_environment(
        "SLURM_ARRAY_JOB_ID=41 SLURM_ARRAY_TASK_ID=" + std::to_string(t + 1) +
            " SLURM_ARRAY_TASK_MIN=1 SLURM_ARRAY_TASK_COUNT=3 SLURM_RESTART_COUNT=0",
        "batch " + quoted(path("jobs.json")) + " --threads 1 --shard auto --log " + quoted(fs::path(log)));
    ASSERT_EQ(r.exit_code, 0) << r.output;
    std::ifstream in(log);
    for (std::string line; std::getline(in, line);) {
      const nlohmann::json j = nlohmann::json::parse(line);
      EXPECT_EQ(j["task"], "41_" + std::to_string(t + 1));
      EXPECT_EQ(j["shard"], std::to_string(t) + "/3");
      EXPECT_EQ(j["restart"], "0");
      task_of[j["job"].get<std::string>()] = j["shard"];
    }
  }
  // Consecutive runs: a, b, c (768 pixels) | big (4096) | d, e (512).
  EXPECT_EQ(task_of, (std::map<std::string, std::string>{
                         {"a", "0/3"}, {"b", "0/3"}, {"c", "0/3"}, {"big", "1/3"}, {"d", "2/3"}, {"e", "2/3"}}));
  for (const char* f : {"a.exr", "b.exr", "c.exr", "big.exr", "d.exr", "e.exr"}) EXPECT_TRUE(fs::exists(path(f))) << f;

  // With a previous run's log as costs: "e" took far longest, so it goes alone to the last task.
  std::ofstream(path("costs.jsonl")) << R"({"job": "a", "status": "ok", "wall_s": 1})" "\n"
                                     << R"({"job": "b", "status": "ok", "wall_s": 1})" "\n"
                                     << R"({"job": "c", "status": "ok", "wall_s": 1})" "\n"
                                     << R"({"job": "big", "status": "ok", "wall_s": 1})" "\n"
                                     << R"({"job": "d", "status": "ok", "wall_s": 1})" "\n"
                                     << R"({"job": "e", "status": "ok", "wall_s": 50})" "\n";
  const std::string log = path("costlog.jsonl").string();
  const CommandResult r = run_with_environment(
      "SLURM_ARRAY_JOB_ID=42 SLURM_ARRAY_TASK_ID=2 SLURM_ARRAY_TASK_COUNT=3",
      "batch " + quoted(path("jobs.json")) + " --threads 1 --shard auto --shard-costs " + quoted(path("costs.jsonl")) +
          " --log " + quoted(fs::path(log)));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::ifstream in(log);
  std::vector<std::string> jobs;
  for (std::string line; std::getline(in, line);) jobs.push_back(nlohmann::json::parse(line)["job"]);
  EXPECT_EQ(jobs, std::vector<std::string>{"e"});
  // The log this run appends to cannot be its costs: later tasks would split otherwise.
  const CommandResult same = run_with_environment(
      "SLURM_ARRAY_TASK_ID=2 SLURM_ARRAY_TASK_COUNT=3",
      "batch " + quoted(path("jobs.json")) + " --shard auto --shard-costs " + quoted(path("costs.jsonl")) + " --log " +
          quoted(path("costs.jsonl")));
  EXPECT_EQ(same.exit_code, 2) << same.output;
}

}  // namespace
}  // namespace durer
