// Tests of batch rendering through the CLI (apps/batch.h): `durer batch MANIFEST` with frame
// ranges, per-job overrides, a failing job that does not stop the others, --resume by the
// job hash in the image metadata, the JSON-lines log, --shard, and `durer render a b`.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "io/image_metadata.h"
#include "io/image_output.h"
#include "renderer/film.h"
#include "tests/test_support.h"

namespace fs = std::filesystem;
using durer::testing::run_durer;
using nlohmann::json;

namespace {

class Batch : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = durer::testing::temporary_folder("batch");
    std::ofstream(path("ball.json")) << R"({"camera": {"from": [0, 0, 4]}, "render": {"width": 16, "height": 12},
      "lights": [{"position": [2, 2, 4]}], "shapes": [{"type": "sphere", "center": [0, 0, 0], "radius": 1}]})";
    std::ofstream(path("cone.json")) << R"({"camera": {"from": [0, 0, 5]}, "render": {"width": 16, "height": 12},
      "lights": [{"position": [2, 2, 4]}],
      "shapes": [{"type": "cone", "base": [0, -1, 0], "apex": [0, 1, 0], "base_radius": 1, "apex_radius": 0}]})";
    std::ofstream(path("manifest.json")) << R"({
      "defaults": {"spp": 1, "resolution": [12, 10]},
      "jobs": [
        {"name": "still", "scene": "ball.json", "output": "out/still.exr"},
        {"name": "turn", "scene": "ball.json", "output": "out/turn_{frame:03d}.exr", "frames": [1, 3],
         "orbit": {"degrees": 90}},
        {"name": "missing", "scene": "nowhere.json", "output": "out/missing.exr"},
        {"name": "close", "scene": "cone.json", "output": ["out/close.exr", "out/close.png"], "spp": 2,
         "camera": {"from": [0, 0, 3], "fov": 30}}
      ]})";
    fs::create_directories(path("out"));
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& name) const { return (fs::path(dir_) / name).string(); }
  std::vector<json> log_lines(const std::string& name) const {
    std::ifstream in(path(name));
    std::vector<json> lines;
    for (std::string line; std::getline(in, line);) lines.push_back(json::parse(line));
    return lines;
  }
  std::string dir_;
};

TEST_F(Batch, RendersEveryJobAndFrameReportsTheFailureAndExitsNonZero) {
  const auto r = run_durer("batch '" + path("manifest.json") + "' --threads 1 --log '" + path("log.jsonl") + "'");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  for (const char* f : {"still.exr", "turn_001.exr", "turn_002.exr", "turn_003.exr", "close.exr", "close.png"})
    EXPECT_TRUE(fs::exists(path(std::string("out/") + f))) << f << "\n" << r.output;
  EXPECT_FALSE(fs::exists(path("out/missing.exr")));
  EXPECT_NE(r.output.find("5 ok"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("1 failed"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("nowhere.json"), std::string::npos) << "the summary says why:\n" << r.output;

  const auto lines = log_lines("log.jsonl");
  ASSERT_EQ(lines.size(), 6u);  // still, three frames, missing, close
  int ok = 0, failed = 0;
  for (const json& l : lines) {
    for (const char* key : {"status", "wall_s", "rays", "peak_rss_mb", "output", "job"}) EXPECT_TRUE(l.contains(key)) << key;
    if (l["status"] == "ok") {
      ++ok;
      EXPECT_GT(l["rays"].get<uint64_t>(), 0u);
      EXPECT_GT(l["peak_rss_mb"].get<double>(), 0.0);
    }
    if (l["status"] == "failed") {
      ++failed;
      EXPECT_EQ(l["job"], "missing");
      EXPECT_TRUE(l.contains("error"));
    }
  }
  EXPECT_EQ(ok, 5);
  EXPECT_EQ(failed, 1);

  // Per-job overrides reached the image; the frames differ (the camera turned).
  EXPECT_EQ(durer::read_image_attribute(path("out/close.exr"), "durer:spp"), std::optional<std::string>("2"));
  EXPECT_EQ(durer::read_image_attribute(path("out/turn_002.exr"), "durer:frame"), std::optional<std::string>("2"));
  EXPECT_TRUE(durer::read_image_attribute(path("out/still.exr"), "durer:job_hash").has_value());
}

TEST_F(Batch, ResumeSkipsJobsWhoseOutputHasTheSameJobHash) {
  ASSERT_EQ(run_durer("batch '" + path("manifest.json") + "' --threads 1").exit_code, 1);
  const auto before = fs::last_write_time(path("out/still.exr"));
  // Change one job: only that one renders again.
  std::ifstream in(path("manifest.json"));
  std::stringstream text;
  text << in.rdbuf();
  std::string manifest = text.str();
  manifest.replace(manifest.find("\"spp\": 2"), 8, "\"spp\": 1");
  std::ofstream(path("manifest.json")) << manifest;
  const auto r = run_durer("batch '" + path("manifest.json") + "' --threads 1 --resume --log '" + path("log.jsonl") + "'");
  EXPECT_EQ(r.exit_code, 1) << r.output;  // the missing scene still fails
  EXPECT_EQ(fs::last_write_time(path("out/still.exr")), before);
  int skipped = 0, ok = 0;
  for (const json& l : log_lines("log.jsonl")) {
    skipped += l["status"] == "skipped";
    if (l["status"] == "ok") {
      ++ok;
      EXPECT_EQ(l["job"], "close");
    }
  }
  EXPECT_EQ(skipped, 4);
  EXPECT_EQ(ok, 1);
}

TEST_F(Batch, ShardsSplitTheJobsBetweenMachines) {
  // Six tasks (frames count): shard 1/2 renders tasks 1, 3 and 5: turn frames 1 and 3, close.
  const auto r = run_durer("batch '" + path("manifest.json") + "' --threads 1 --shard 1/2");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_FALSE(fs::exists(path("out/still.exr")));
  EXPECT_TRUE(fs::exists(path("out/turn_001.exr")));
  EXPECT_FALSE(fs::exists(path("out/turn_002.exr")));
  EXPECT_TRUE(fs::exists(path("out/turn_003.exr")));
  EXPECT_TRUE(fs::exists(path("out/close.exr")));
  EXPECT_EQ(run_durer("batch '" + path("manifest.json") + "' --shard 2/2").exit_code, 2);  // bad usage
}

TEST_F(Batch, RenderWithSeveralScenesNamesOutputsByTheSceneStem) {
  const auto r = run_durer("render '" + path("ball.json") + "' '" + path("cone.json") + "' --threads 1 -o '" +
                           path("out/{scene}.exr") + "'");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(fs::exists(path("out/ball.exr")));
  EXPECT_TRUE(fs::exists(path("out/cone.exr")));
  const auto without = run_durer("render '" + path("ball.json") + "' '" + path("cone.json") + "' -o '" +
                                 path("out/x.exr") + "'");
  EXPECT_NE(without.exit_code, 0);
  EXPECT_NE(without.output.find("{scene}"), std::string::npos) << without.output;
}

TEST_F(Batch, AMalformedJobFailsAloneAndABadManifestFailsClearly) {
  std::ofstream(path("bad.json")) << R"({"jobs": [{"scene": "ball.json", "output": "out/a.exr", "colour": 1},
                                                 {"scene": "ball.json", "output": "out/b.exr"}]})";
  const auto r = run_durer("batch '" + path("bad.json") + "' --threads 1");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("unknown key 'colour'"), std::string::npos) << r.output;
  EXPECT_TRUE(fs::exists(path("out/b.exr")));
  std::ofstream(path("broken.json")) << "{\"jobs\": [";
  const auto broken = run_durer("batch '" + path("broken.json") + "'");
  EXPECT_EQ(broken.exit_code, 1);
  EXPECT_NE(broken.output.find("broken.json"), std::string::npos) << broken.output;
}

TEST_F(Batch, AJobWhoseErrorQuotesBytesThatAreNotUtf8IsLoggedEscapedAndTheNextJobRuns) {
  // A scene of raw bytes: the reader's error quotes them, and JSON holds only UTF-8.
  std::ofstream(path("garbage.nff"), std::ios::binary) << std::string("\xff\xfe\xc3\x28 \x80\x81\n", 8);
  std::ofstream(path("jobs.json")) << R"({"jobs": [{"name": "garbage", "scene": "garbage.nff", "output": "out/g.exr"},
                                                  {"name": "good", "scene": "ball.json", "output": "out/good.exr"}]})";
  const auto r = run_durer("batch '" + path("jobs.json") + "' --threads 1 --log '" + path("log.jsonl") + "'");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_TRUE(fs::exists(path("out/good.exr"))) << r.output;
  const auto lines = log_lines("log.jsonl");
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_EQ(lines[0]["job"], "garbage");
  EXPECT_EQ(lines[0]["status"], "failed");
  EXPECT_NE(lines[0]["error"].get<std::string>().find("\\xff\\xfe"), std::string::npos) << lines[0].dump();
  EXPECT_EQ(lines[1]["job"], "good");
  EXPECT_EQ(lines[1]["status"], "ok");
}

TEST_F(Batch, AnUnknownPlaceholderInAnOutputNameFailsThatJobNamingThePattern) {
  std::ofstream(path("jobs.json")) << R"({"jobs": [
      {"name": "typo", "scene": "ball.json", "output": "out/x_{nope}.exr"},
      {"name": "positional", "scene": "ball.json", "output": "out/y_{}.exr"},
      {"name": "good", "scene": "ball.json", "output": "out/{job}_{scene}_{frame:04d}.exr", "frames": [7, 7]}]})";
  const auto r = run_durer("batch '" + path("jobs.json") + "' --threads 1");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("FAILED   typo: output pattern 'out/x_{nope}.exr': unknown placeholder {nope}"),
            std::string::npos) << r.output;
  EXPECT_NE(r.output.find("FAILED   positional: output pattern 'out/y_{}.exr'"), std::string::npos) << r.output;
  std::set<std::string> written;
  for (const auto& entry : fs::directory_iterator(path("out"))) written.insert(entry.path().filename().string());
  EXPECT_EQ(written, std::set<std::string>{"good_ball_0007.exr"}) << r.output;

  const auto render = run_durer("render '" + path("ball.json") + "' '" + path("cone.json") + "' --threads 1 -o '" +
                                path("out/{scene}_{nope}.exr") + "'");
  EXPECT_EQ(render.exit_code, 1) << render.output;
  EXPECT_NE(render.output.find("unknown placeholder {nope}"), std::string::npos) << render.output;
}

// A quad with a base-colour texture of size x size pixels, as a glTF file (quad.gltf's geometry
// in `bin`, its texture a PNG beside it): a scene whose memory is mostly its texture.
void write_textured_gltf(const fs::path& gltf, const fs::path& bin, int size) {
  const fs::path png = fs::path(gltf).replace_extension(".png");
  durer::Film texture(size, size);
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x)
      texture.at(x, y) = durer::Rgb(float(x) / float(size), float(y) / float(size), float((x ^ y) & 255) / 255.0f);
  durer::write_image(png.string(), texture, {});
  const json doc = {
      {"asset", {{"version", "2.0"}}},
      {"scene", 0},
      {"scenes", {{{"nodes", {0}}}}},
      {"nodes", {{{"mesh", 0}}}},
      {"meshes", {{{"primitives", {{{"attributes", {{"POSITION", 0}, {"TEXCOORD_0", 1}}}, {"indices", 2}, {"material", 0}}}}}}},
      {"materials", {{{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}, {"metallicFactor", 0.0}}}}}},
      {"textures", {{{"source", 0}}}},
      {"images", {{{"uri", png.filename().string()}}}},
      {"buffers", {{{"uri", bin.filename().string()}, {"byteLength", 92}}}},
      {"bufferViews", {{{"buffer", 0}, {"byteOffset", 0}, {"byteLength", 48}},
                       {{"buffer", 0}, {"byteOffset", 48}, {"byteLength", 32}},
                       {{"buffer", 0}, {"byteOffset", 80}, {"byteLength", 12}}}},
      {"accessors", {{{"bufferView", 0}, {"componentType", 5126}, {"count", 4}, {"type", "VEC3"},
                      {"min", {-1, -1, 0}}, {"max", {1, 1, 0}}},
                     {{"bufferView", 1}, {"componentType", 5126}, {"count", 4}, {"type", "VEC2"}},
                     {{"bufferView", 2}, {"componentType", 5123}, {"count", 6}, {"type", "SCALAR"}}}}};
  std::ofstream(gltf) << doc.dump();
}

void write_quad_buffer(const fs::path& bin) {
  const float positions[12] = {-1, -1, 0, 1, -1, 0, 1, 1, 0, -1, 1, 0};
  const float uvs[8] = {0, 1, 1, 1, 1, 0, 0, 0};
  const uint16_t indices[6] = {0, 1, 2, 0, 2, 3};
  std::ofstream out(bin, std::ios::binary);
  out.write(reinterpret_cast<const char*>(positions), sizeof positions);
  out.write(reinterpret_cast<const char*>(uvs), sizeof uvs);
  out.write(reinterpret_cast<const char*>(indices), sizeof indices);
}

// A batch frees each scene and its textures, and the texture cache's copies of them, before it
// loads the next: five textured glTF scenes at 64^2, their textures 512^2 to 2048^2 (each about
// twice the pixels of the one before), smallest first, so that what one scene keeps adds to the
// next. Were nothing freed, the batch would hold the four smaller textures, about as many pixels
// as the largest, on top of the largest.
TEST_F(Batch, FiveGltfScenesInOneBatchPeakBelowOnePointTwoTimesTheLargestAlone) {
  const fs::path bin = path("quad.bin");
  write_quad_buffer(bin);
  std::vector<fs::path> scenes;
  for (const int size : {512, 724, 1024, 1448, 2048}) {
    scenes.push_back(path("texture" + std::to_string(size) + ".gltf"));
    write_textured_gltf(scenes.back(), bin, size);
  }
  auto manifest = [&](const std::vector<fs::path>& paths, const std::string& name) {
    json jobs = json::array();
    for (const fs::path& p : paths) jobs.push_back({{"scene", p.string()}, {"output", "out/{scene}.exr"}});
    std::ofstream(path(name)) << json{{"defaults", {{"resolution", {64, 64}}}}, {"jobs", jobs}}.dump();
    return path(name);
  };
  auto peak_megabytes = [&](const std::string& manifest_path, const std::string& log) {
    const auto r = run_durer("batch '" + manifest_path + "' --threads 2 --log '" + path(log) + "'");
    EXPECT_EQ(r.exit_code, 0) << r.output;
    const auto lines = log_lines(log);
    return lines.empty() ? 0.0 : lines.back()["peak_rss_mb"].get<double>();
  };
  double largest_alone = 0;
  for (size_t i = 0; i < scenes.size(); ++i) {
    const std::string n = std::to_string(i);
    largest_alone = std::max(largest_alone, peak_megabytes(manifest({scenes[i]}, "alone" + n + ".json"), "alone" + n + ".jsonl"));
  }
  const double batch = peak_megabytes(manifest(scenes, "five.json"), "five.jsonl");
  std::printf("batch of five textured scenes: peak %.0f MB, largest scene alone %.0f MB\n", batch, largest_alone);
  EXPECT_GT(largest_alone, 0.0);
  EXPECT_LE(batch, 1.2 * largest_alone) << "batch " << batch << " MB, largest scene alone " << largest_alone << " MB";
}

}  // namespace

namespace {

// --resume goes by what determines the image, not by how the command was typed, and checks
// that what it skips is complete and current.
class Resume : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = durer::testing::temporary_folder("resume");
    // A JSON scene that includes a PLY mesh: editing the PLY must re-render.
    std::ofstream(path("tri.ply")) << "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                                      "property float z\nelement face 1\nproperty list uchar int vertex_indices\n"
                                      "end_header\n-1 -1 0\n1 -1 0\n0 1 0\n3 0 1 2\n";
    std::ofstream(path("scene.json")) << R"({"camera": {"from": [0, 0, 4]}, "render": {"width": 16, "height": 12},
      "lights": [{"position": [2, 2, 4]}], "shapes": [{"type": "mesh", "file": "tri.ply"}]})";
    std::ofstream(path("jobs.json")) << R"({"jobs": [
      {"name": "exr", "scene": "scene.json", "output": "out/a.exr"},
      {"name": "display", "scene": "scene.json", "output": ["out/b.jpg", "out/b.tif", "out/b.png"], "seed": 2}]})";
    fs::create_directories(path("out"));
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& name) const { return (fs::path(dir_) / name).string(); }
  // How many jobs a batch rendered and skipped, from its summary line.
  std::pair<int, int> rendered_and_skipped(const std::string& arguments, const std::string& cwd = "") {
    const std::string cd = cwd.empty() ? "" : "cd '" + cwd + "' && ";
    const auto r = durer::testing::run_durer_in(cd, "batch " + arguments);
    int ok = -1, skipped = -1;
    const size_t at = r.output.find("durer: batch: ");
    if (at != std::string::npos) std::sscanf(r.output.c_str() + at, "durer: batch: %d ok, %d skipped", &ok, &skipped);
    return {ok, skipped};
  }
  std::string dir_;
};

TEST_F(Resume, the_command_as_typed_does_not_matter_but_its_settings_do) {
  ASSERT_EQ(rendered_and_skipped("jobs.json --spp 2 --seed 1", dir_), std::make_pair(2, 0));
  // Another spelling of the manifest, another working folder, --opt=value, another option
  // order and other thread counts: all the same images.
  EXPECT_EQ(rendered_and_skipped("./jobs.json --seed 1 --spp 2 --resume", dir_), std::make_pair(0, 2));
  EXPECT_EQ(rendered_and_skipped("'" + path("jobs.json") + "' --spp=2 --seed=1 --threads=1 --resume", "/"),
            std::make_pair(0, 2));
  EXPECT_EQ(rendered_and_skipped("jobs.json --seed 1 --spp 2 --tile-size 5 --resume", dir_), std::make_pair(0, 2));
  // A setting that changes the image re-renders.
  EXPECT_EQ(rendered_and_skipped("jobs.json --seed 1 --spp 3 --resume", dir_), std::make_pair(2, 0));
}

TEST_F(Resume, jpeg_tiff_and_png_outputs_are_skipped_when_up_to_date) {
  ASSERT_EQ(rendered_and_skipped("jobs.json", dir_), std::make_pair(2, 0));
  EXPECT_EQ(rendered_and_skipped("jobs.json --resume", dir_), std::make_pair(0, 2));
}

TEST_F(Resume, a_truncated_output_is_rendered_again) {
  ASSERT_EQ(rendered_and_skipped("jobs.json", dir_), std::make_pair(2, 0));
  // Cut the EXR short, as a full disk or a killed copy leaves it: its header still reads.
  const auto size = fs::file_size(path("out/a.exr"));
  fs::resize_file(path("out/a.exr"), size * 3 / 4);
  EXPECT_EQ(rendered_and_skipped("jobs.json --resume", dir_), std::make_pair(1, 1));
  EXPECT_EQ(fs::file_size(path("out/a.exr")), size);
}

TEST_F(Resume, an_edited_included_file_renders_again) {
  ASSERT_EQ(rendered_and_skipped("jobs.json", dir_), std::make_pair(2, 0));
  std::ofstream(path("tri.ply")) << "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                                    "property float z\nelement face 1\nproperty list uchar int vertex_indices\n"
                                    "end_header\n-1 -1 0\n1 -1 0\n0 0.5 0\n3 0 1 2\n";
  EXPECT_EQ(rendered_and_skipped("jobs.json --resume", dir_), std::make_pair(2, 0));
  EXPECT_EQ(rendered_and_skipped("jobs.json --resume", dir_), std::make_pair(0, 2));
}

}  // namespace
