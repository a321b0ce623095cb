// Tests of durer's error messages, run as a user runs the command line: every error is one
// line that names the file (and the file that includes it), the key or line, and what was
// expected; bad input exits 1 and bad command-line usage 2. Raw bytes are escaped.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "io/atomic_file.h"
#include "tests/test_support.h"

namespace fs = std::filesystem;

namespace {

using durer::testing::CommandResult;
using durer::testing::run_durer;

const char* const kSmallScene =
    "v\nfrom 0 -5 0\nat 0 0 0\nup 0 0 1\nangle 40\nhither 0\nresolution 8 8\n"
    "b 0.1 0.1 0.2\nl 0 -5 5\nf 0.8 0.5 0.3 0.7 0.3 20 0 0\ns 0 0 0 1\n";

// One triangle in the x-z plane, seen by the default view of a mesh file.
const char* const kTrianglePlyBody =
    "element vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
    "element face 1\nproperty list uchar int vertex_indices\nend_header\n"
    "0 0 0\n1 0 0\n0 0 1\n3 0 1 2\n";

std::string quoted(const fs::path& p) { return "'" + p.string() + "'"; }

std::vector<std::string> nonempty_lines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line))
    if (line.find_first_not_of(" \t\r") != std::string::npos) lines.push_back(line);
  return lines;
}

// A glTF of one triangle whose only buffer is at `uri`.
std::string triangle_gltf(const std::string& uri) {
  return R"({"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0}],
  "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
  "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
                 "min": [0, 0, 0], "max": [1, 1, 0]}],
  "bufferViews": [{"buffer": 0, "byteLength": 36}],
  "buffers": [{"uri": ")" + uri + R"(", "byteLength": 36}]})";
}

void write_triangle_buffer(const fs::path& path) {
  const float positions[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  std::ofstream(path, std::ios::binary).write(reinterpret_cast<const char*>(positions), sizeof(positions));
}

class ErrorMessages : public ::testing::Test {
 protected:
  void SetUp() override { folder_ = durer::testing::temporary_folder("error-messages"); }
  void TearDown() override {
    std::error_code ignored;
    fs::remove_all(folder_, ignored);
  }

  fs::path write(const std::string& name, const std::string& text) const {
    const fs::path path = folder_ / name;
    fs::create_directories(path.parent_path());
    std::ofstream(path, std::ios::binary) << text;
    return path;
  }

  // `durer arguments` must exit `code` with one line that says "error" and holds every fragment.
  CommandResult expect_one_line_error(const std::string& arguments, int code,
                                      const std::vector<std::string>& fragments) const {
    const CommandResult result = run_durer(arguments);
    EXPECT_EQ(result.exit_code, code) << "durer " << arguments << " said:\n" << result.output;
    EXPECT_EQ(nonempty_lines(result.output).size(), 1u) << "durer " << arguments << " said:\n" << result.output;
    EXPECT_NE(result.output.find("error"), std::string::npos) << result.output;
    for (const std::string& fragment : fragments)
      EXPECT_NE(result.output.find(fragment), std::string::npos) << "expected '" << fragment << "' in:\n" << result.output;
    return result;
  }

  std::string output() const { return "-o " + quoted(folder_ / "out.exr"); }

  fs::path folder_;
};

// 1. A folder is not a scene, whatever its name says.
TEST_F(ErrorMessages, a_folder_passed_as_a_scene_is_named_as_a_folder) {
  fs::create_directories(folder_ / "scenes.json");
  fs::create_directories(folder_ / "plain");
  expect_one_line_error("render " + quoted(folder_ / "scenes.json") + " " + output(), 1,
                        {"scenes.json: is a folder, not a scene file"});
  expect_one_line_error("render " + quoted(folder_ / "plain") + " " + output(), 1,
                        {"plain: is a folder, not a scene file"});
  EXPECT_FALSE(fs::exists(folder_ / "out.exr"));
}

// 2. An output that names an existing folder is refused before the render, by render and batch.
TEST_F(ErrorMessages, render_onto_an_existing_folder_is_refused_before_rendering) {
  const fs::path scene = write("small.nff", kSmallScene);
  fs::create_directories(folder_ / "taken.png");
  expect_one_line_error("render " + quoted(scene) + " -o " + quoted(folder_ / "out.exr") + " -o " +
                            quoted(folder_ / "taken.png"),
                        1, {"taken.png: is a folder"});
  EXPECT_FALSE(fs::exists(folder_ / "out.exr")) << "nothing is rendered when one output cannot be written";
}

TEST_F(ErrorMessages, batch_job_onto_an_existing_folder_fails_naming_it) {
  write("small.nff", kSmallScene);
  fs::create_directories(folder_ / "taken.exr");
  const fs::path manifest = write("jobs.json", R"({"jobs": [{"scene": "small.nff", "output": "taken.exr"}]})");
  const CommandResult result = run_durer("batch " + quoted(manifest));
  EXPECT_EQ(result.exit_code, 1) << result.output;
  EXPECT_NE(result.output.find("taken.exr: is a folder"), std::string::npos) << result.output;
  EXPECT_EQ(result.output.find("Success"), std::string::npos) << result.output;
}

TEST_F(ErrorMessages, a_failed_rename_says_why) {
  fs::create_directories(folder_ / "taken.png" / "inside");
  try {
    durer::write_file_atomically((folder_ / "taken.png").string(), "bytes");
    FAIL() << "a file was renamed onto a folder";
  } catch (const std::runtime_error& e) {
    const std::string message = e.what();
    EXPECT_EQ(message.find("Success"), std::string::npos) << message;
    EXPECT_NE(message.find(std::strerror(EISDIR)), std::string::npos) << message;
  }
}

// 3. Bad usage exits 2.
TEST_F(ErrorMessages, a_malformed_shard_is_bad_usage) {
  write("small.nff", kSmallScene);
  const fs::path manifest = write("jobs.json", R"({"jobs": [{"scene": "small.nff", "output": "a.exr"}]})");
  expect_one_line_error("batch " + quoted(manifest) + " --shard 3", 2, {"--shard", "'3' is not I/N"});
  expect_one_line_error("batch " + quoted(manifest) + " --shard 4/4", 2, {"--shard", "'4/4' needs 0 <= I < N"});
  EXPECT_FALSE(fs::exists(folder_ / "a.exr"));
}

TEST_F(ErrorMessages, help_for_an_unknown_command_is_an_error) {
  expect_one_line_error("combine --help", 2, {"unknown command 'combine'"});
  expect_one_line_error("combine", 2, {"unknown command 'combine'"});
}

// 4. A film larger than the machine is refused before the render, naming the keys.
TEST_F(ErrorMessages, a_film_larger_than_the_machine_names_the_resolution) {
  const double memory = double(::sysconf(_SC_PHYS_PAGES)) * double(::sysconf(_SC_PAGESIZE));
  if (65536.0 * 65536.0 * 44.0 <= memory) GTEST_SKIP() << "this machine holds a 65536x65536 film";
  const fs::path scene = write("small.nff", kSmallScene);
  expect_one_line_error("render " + quoted(scene) + " --width 65536 --height 65536 " + output(), 1,
                        {"small.nff: render.width x render.height: a 65536x65536 film needs", "more than this machine's"});
}

TEST_F(ErrorMessages, running_out_of_memory_is_one_line) {
  // Under a 3 GB address-space limit a 20000x20000 film (17.6 GB) cannot be allocated.
  const double memory = double(::sysconf(_SC_PHYS_PAGES)) * double(::sysconf(_SC_PAGESIZE));
  if (20000.0 * 20000.0 * 44.0 > memory) GTEST_SKIP() << "the film check refuses this film first";
  const fs::path scene = write("small.nff", kSmallScene);
  const CommandResult result = durer::testing::run_durer_in(
      "ulimit -v 3000000 && ", "render " + quoted(scene) + " --width 20000 --height 20000 --threads 1 " + output());
  EXPECT_EQ(result.exit_code, 1) << result.output;
  EXPECT_EQ(nonempty_lines(result.output).size(), 1u) << result.output;
  EXPECT_NE(result.output.find("error: out of memory"), std::string::npos) << result.output;
  EXPECT_EQ(result.output.find("bad_alloc"), std::string::npos) << result.output;
}

// 5. Raw bytes of a file are escaped in its error.
TEST_F(ErrorMessages, garbage_bytes_in_an_nff_error_are_escaped) {
  const fs::path scene = write("garbage.nff", std::string("\x1b[2J\x01\xff\x7f zap\n"));
  const CommandResult result =
      expect_one_line_error("render " + quoted(scene) + " " + output(), 1, {"garbage.nff:1:", "\\x1b[2J\\x01\\xff\\x7f"});
  for (const char byte : result.output)
    EXPECT_TRUE(byte == '\n' || (byte >= 0x20 && byte < 0x7f)) << "raw byte " << int(static_cast<unsigned char>(byte));
}

// 6. An error in an included file names the JSON that includes it, and the key.
TEST_F(ErrorMessages, an_error_in_an_included_ply_names_the_including_json_and_key) {
  write("bad.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nend_header\n0\n1\n");
  const fs::path scene = write(
      "scene.json", R"({"camera": {"from": [0, -5, 0], "at": [0, 0, 0], "up": [0, 0, 1]},
        "shapes": [{"type": "sphere", "center": [0, 0, 0], "radius": 1},
                   {"type": "mesh", "file": "bad.ply"}]})");
  expect_one_line_error("render " + quoted(scene) + " " + output(), 1, {"scene.json: scene.shapes[1].file: ", "bad.ply:"});
}

TEST_F(ErrorMessages, an_error_in_an_included_nff_names_the_including_json) {
  write("two_vertices.nff", "v\nfrom 0 -5 0\nat 0 0 0\nup 0 0 1\nangle 40\nhither 0\nresolution 8 8\np 2\n0 0 0\n1 0 0\n");
  const fs::path scene = write("scene.json", R"({"include_nff": "two_vertices.nff"})");
  expect_one_line_error("render " + quoted(scene) + " " + output(), 1,
                        {"scene.json: scene.include_nff: ", "two_vertices.nff:8:"});
}

// 7. Free text in a PLY header (Blender 2.47) is read as a comment, with a warning.
TEST_F(ErrorMessages, a_ply_header_line_without_comment_is_read_with_a_warning) {
  const fs::path mesh =
      write("blender.ply", std::string("ply\nformat ascii 1.0\nCreated by Blender3D 247 - www.blender.org\n") +
                               kTrianglePlyBody);
  const CommandResult result = run_durer("render " + quoted(mesh) + " --width 8 --height 8 " + output());
  EXPECT_EQ(result.exit_code, 0) << result.output;
  EXPECT_NE(result.output.find("blender.ply:3: header line 'Created by Blender3D 247"), std::string::npos)
      << result.output;
  EXPECT_TRUE(fs::exists(folder_ / "out.exr"));
}

// 8. A glTF reads buffers only from its own folder.
TEST_F(ErrorMessages, a_gltf_buffer_outside_its_folder_is_refused) {
  write_triangle_buffer(folder_ / "outside.bin");
  const fs::path up = write("model/up.gltf", triangle_gltf("../outside.bin"));
  expect_one_line_error("render " + quoted(up) + " " + output(), 1, {"up.gltf: URI '../outside.bin' leaves"});
  const fs::path absolute = write("model/absolute.gltf", triangle_gltf((folder_ / "outside.bin").string()));
  expect_one_line_error("render " + quoted(absolute) + " " + output(), 1,
                        {"absolute.gltf: URI '" + (folder_ / "outside.bin").string() + "' leaves"});
  // The same buffer inside the folder reads.
  write_triangle_buffer(folder_ / "model" / "inside.bin");
  const fs::path inside = write("model/inside.gltf", triangle_gltf("inside.bin"));
  const CommandResult result = run_durer("render " + quoted(inside) + " --width 8 --height 8 " + output());
  EXPECT_EQ(result.exit_code, 0) << result.output;
}

// 9. A deep hierarchy is not a cycle, and a cycle still is.
TEST_F(ErrorMessages, a_deep_gltf_node_chain_is_reported_as_deep_not_as_a_cycle) {
  std::string nodes;
  const int depth = 100000;
  for (int i = 0; i < depth; ++i)
    nodes += (i ? "," : "") + (i + 1 < depth ? "{\"children\": [" + std::to_string(i + 1) + "]}" : std::string("{}"));
  const fs::path deep = write("deep.gltf", R"({"asset": {"version": "2.0"}, "scenes": [{"nodes": [0]}], "nodes": [)" +
                                               nodes + "]}");
  const CommandResult result =
      expect_one_line_error("render " + quoted(deep) + " " + output(), 1, {"deep.gltf: node hierarchy deeper than"});
  EXPECT_EQ(result.output.find("cycle"), std::string::npos) << result.output;

  const fs::path cycle = write("cycle.gltf", R"({"asset": {"version": "2.0"}, "scenes": [{"nodes": [0]}],
    "nodes": [{"children": [1]}, {"children": [0]}]})");
  expect_one_line_error("render " + quoted(cycle) + " " + output(), 1, {"cycle.gltf: the node hierarchy has a cycle"});
}

}  // namespace
