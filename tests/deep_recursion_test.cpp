// Deep recursion never crashes: a camera inside a mirror sphere (Ks = 1) with no contribution
// cut-off bounces to the depth limit in `render`, `batch` and `trace`, and a depth beyond the
// limit is refused with one message from every source, while the batch goes on.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

#include "renderer/render_settings.h"
#include "tests/test_support.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace durer {
namespace {

using testing::run_durer;

std::string quoted(const fs::path& p) { return "'" + p.string() + "'"; }

class DeepRecursion : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::temporary_folder("deep");
    std::ofstream(dir_ / "mirror_ball.json") << R"({
      "camera": {"from": [0, 0, 0], "at": [0, 0, -1], "up": [0, 1, 0], "fov": 60},
      "render": {"width": 6, "height": 6},
      "materials": {"mirror": {"kd": 0, "ks": 1}},
      "lights": [{"position": [0, 0.5, 0]}],
      "shapes": [{"type": "sphere", "center": [0, 0, 0], "radius": 1, "material": "mirror"}]})";
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
  const std::string deepest_ = " --max-depth " + std::to_string(kMaxRecursionDepth) + " --min-contribution 0";
};

TEST_F(DeepRecursion, render_at_the_depth_limit_bounces_every_ray_to_it) {
  const auto r = run_durer("render " + quoted(dir_ / "mirror_ball.json") + deepest_ + " -o " + quoted(dir_ / "a.exr"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  // 36 camera rays, each reflected kMaxRecursionDepth times.
  EXPECT_NE(r.output.find(std::to_string(36 * kMaxRecursionDepth) + " secondary"), std::string::npos) << r.output;
  EXPECT_TRUE(fs::exists(dir_ / "a.exr"));
}

TEST_F(DeepRecursion, trace_at_the_depth_limit_prints_the_whole_path) {
  const auto r = testing::run_durer_stdout("trace " + quoted(dir_ / "mirror_ball.json") + " --pixel 2 2" + deepest_);
  ASSERT_EQ(r.exit_code, 0);
  const json out = json::parse(r.output);
  EXPECT_EQ(out.at("rays").at("secondary").get<int>(), kMaxRecursionDepth);
  // A deep tree is printed on one line: its size grows with the depth, not with its square.
  EXPECT_LT(r.output.size(), size_t(2000) * kMaxRecursionDepth);
}

// The path tracer at the depth limit: a mirror of Ks = 1 keeps the path's throughput at 1, so
// Russian roulette (survival 0.95 per bounce past the fifth) ends it long before the limit,
// and the printed path says so.
TEST_F(DeepRecursion, path_trace_at_the_depth_limit_prints_the_path_roulette_ended) {
  const auto r = testing::run_durer_stdout("trace " + quoted(dir_ / "mirror_ball.json") + " --pixel 2 2" + deepest_ +
                                           " --integrator path");
  ASSERT_EQ(r.exit_code, 0);
  const json out = json::parse(r.output);
  const int secondary = out.at("rays").at("secondary").get<int>();
  EXPECT_GT(secondary, 5);
  EXPECT_LT(secondary, kMaxRecursionDepth);
  const json* ray = &out.at("tree");
  int depth = 0;
  while (ray->contains("children")) {
    ray = &ray->at("children").back();
    ASSERT_EQ(ray->at("type"), "reflection");
    ASSERT_EQ(ray->at("lobe"), "specular reflection");
    ++depth;
  }
  EXPECT_EQ(depth, secondary);
  EXPECT_EQ(ray->at("terminated"), "roulette");
  EXPECT_FLOAT_EQ(ray->at("survival_probability").get<float>(), 0.95f);
}

TEST_F(DeepRecursion, a_depth_beyond_the_limit_is_refused_and_the_batch_goes_on) {
  std::ofstream(dir_ / "jobs.json") << json{
      {"jobs",
       {{{"name", "too deep"}, {"scene", "mirror_ball.json"}, {"output", "deep.exr"}, {"max_depth", 1000000}},
        {{"name", "deepest"}, {"scene", "mirror_ball.json"}, {"output", "ok.exr"}, {"max_depth", kMaxRecursionDepth},
         {"min_contribution", 0}}}}}.dump();
  const auto batch = run_durer("batch " + quoted(dir_ / "jobs.json"));
  EXPECT_EQ(batch.exit_code, 1) << batch.output;
  EXPECT_NE(batch.output.find("max_depth: must be in [0, " + std::to_string(kMaxRecursionDepth) + "], got 1000000"),
            std::string::npos)
      << batch.output;
  EXPECT_FALSE(fs::exists(dir_ / "deep.exr"));
  EXPECT_TRUE(fs::exists(dir_ / "ok.exr")) << batch.output;

  const auto cli = run_durer("render " + quoted(dir_ / "mirror_ball.json") + " --max-depth 300000 -o " +
                             quoted(dir_ / "b.exr"));
  EXPECT_NE(cli.exit_code, 0);
  EXPECT_NE(cli.output.find("--max-depth: must be in"), std::string::npos) << cli.output;
  const auto trace = run_durer("trace " + quoted(dir_ / "mirror_ball.json") + " --pixel 1 1 --max-depth 20000");
  EXPECT_NE(trace.exit_code, 0);
  EXPECT_NE(trace.output.find("--max-depth: must be in"), std::string::npos) << trace.output;

  // JSON numbers such as 1e9 are not integers, and an integer beyond the limit is refused.
  std::ofstream(dir_ / "float.json") << R"({"render": {"max_depth": 1e9}, "shapes": []})";
  const auto as_float = run_durer("render " + quoted(dir_ / "float.json") + " -o " + quoted(dir_ / "c.exr"));
  EXPECT_EQ(as_float.exit_code, 1);
  EXPECT_NE(as_float.output.find("render.max_depth"), std::string::npos) << as_float.output;
  std::ofstream(dir_ / "huge.json") << R"({"render": {"max_depth": 1000000000}, "shapes": []})";
  const auto huge = run_durer("render " + quoted(dir_ / "huge.json") + " -o " + quoted(dir_ / "c.exr"));
  EXPECT_EQ(huge.exit_code, 1);
  EXPECT_NE(huge.output.find("render.max_depth: must be in"), std::string::npos) << huge.output;
  EXPECT_FALSE(fs::exists(dir_ / "b.exr") || fs::exists(dir_ / "c.exr"));
}

}  // namespace
}  // namespace durer
