// `durer validate`: every scene durer ships and tests with is valid, in each format; each scene
// of tests/data/invalid_scenes is refused with the key at fault named (expected.tsv, which
// tests/scene_schema_test.py reads too, so that the JSON Schema refuses the same set).
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "tests/test_support.h"

namespace fs = std::filesystem;
using durer::testing::run_durer;

namespace {

const fs::path kSource = DURER_SOURCE_DIR;
const fs::path kInvalid = kSource / "tests" / "data" / "invalid_scenes";

std::string quoted(const fs::path& p) { return "'" + p.string() + "'"; }

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

bool has_line_starting(const std::string& output, const std::string& start) {
  for (const std::string& line : lines_of(output))
    if (line.rfind(start, 0) == 0) return true;
  return false;
}

void write(const fs::path& path, const std::string& text) { std::ofstream(path, std::ios::binary) << text; }

// Every scene file in the repository that durer reads: assets/scenes (less the POV-Ray
// original of the Cornell box, which durer does not read), the JSON scenes of tests/data
// (less the batch manifest), the Khronos glTF models and the SPD scenes.
std::vector<fs::path> good_scenes() {
  std::vector<fs::path> scenes;
  for (const auto& e : fs::directory_iterator(kSource / "assets" / "scenes"))
    if (e.path().extension() != ".pov") scenes.push_back(e.path());
  for (const auto& e : fs::recursive_directory_iterator(kSource / "tests" / "data")) {
    const fs::path& p = e.path();
    const std::string ext = p.extension().string();
    if (p.parent_path() == kInvalid || p.filename() == "batch.json") continue;
    if (ext == ".json" || ext == ".glb" || ext == ".gltf" || ext == ".nff") scenes.push_back(p);
  }
  for (const auto& e : fs::directory_iterator(durer::testing::spd_dir()))
    if (e.path().extension() == ".nff") scenes.push_back(e.path());
  std::sort(scenes.begin(), scenes.end());
  return scenes;
}

struct InvalidScene {
  fs::path path;
  std::string message;  // what durer prints after "FILE: "
};

std::vector<InvalidScene> invalid_scenes() {
  std::ifstream in(kInvalid / "expected.tsv");
  std::vector<InvalidScene> rows;
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    const size_t tab = line.find('\t'), second = line.find('\t', tab + 1);
    rows.push_back({kInvalid / line.substr(0, tab), line.substr(tab + 1, second - tab - 1)});
  }
  return rows;
}

TEST(Validate, EveryShippedSceneIsValid) {
  const std::vector<fs::path> scenes = good_scenes();
  ASSERT_GT(scenes.size(), 30u);
  std::string arguments;
  for (const fs::path& p : scenes) arguments += " " + quoted(p);
  const auto r = run_durer("validate" + arguments);
  EXPECT_EQ(r.exit_code, 0) << r.output;
  for (const fs::path& p : scenes) EXPECT_TRUE(has_line_starting(r.output, p.string() + ": ok: ")) << p << "\n" << r.output;
}

TEST(Validate, SaysWhatItCounted) {
  const auto r = run_durer("validate " + quoted(kSource / "tests" / "data" / "docs" / "ball.json"));
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("ball.json: ok: 1 sphere; 1 light; 1 material"), std::string::npos) << r.output;
}

TEST(Validate, EachInvalidSceneIsRefusedWithItsKeyNamed) {
  const std::vector<InvalidScene> rows = invalid_scenes();
  ASSERT_GE(rows.size(), 20u);
  size_t listed = 0;
  for (const auto& e : fs::directory_iterator(kInvalid)) listed += e.path().extension() == ".json";
  EXPECT_EQ(listed, rows.size()) << "every scene of tests/data/invalid_scenes needs its row in expected.tsv";
  // One run for them all (durer takes a while to start): one line each, in order.
  std::string arguments;
  for (const InvalidScene& row : rows) arguments += " " + quoted(row.path);
  const auto r = run_durer("validate" + arguments);
  EXPECT_EQ(r.exit_code, 1) << r.output;
  for (const InvalidScene& row : rows)
    EXPECT_TRUE(has_line_starting(r.output, row.path.string() + ": " + row.message)) << row.path << "\n" << r.output;
  // Each alone is refused too: one invalid scene is enough for exit 1.
  const auto one = run_durer("validate " + quoted(rows.front().path));
  EXPECT_EQ(one.exit_code, 1) << one.output;
}

TEST(Validate, OneLinePerFileAndExitOneIfAnyIsInvalid) {
  const fs::path good = kSource / "assets" / "scenes" / "cornell_whitted.json";
  const fs::path bad = kInvalid / "sphere_without_radius.json";
  const fs::path missing = kInvalid / "no_such_scene.json";
  const auto r = run_durer("validate " + quoted(good) + " " + quoted(bad) + " " + quoted(missing));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  const std::vector<std::string> lines = lines_of(r.output);
  ASSERT_EQ(lines.size(), 3u) << r.output;
  EXPECT_EQ(lines[0].rfind(good.string() + ": ok: ", 0), 0u) << r.output;
  EXPECT_EQ(lines[1], bad.string() + ": scene.shapes[0].radius: missing");
  EXPECT_EQ(lines[2], missing.string() + ": no such file");
}

TEST(Validate, UsageErrorsExitTwo) {
  EXPECT_EQ(run_durer("validate").exit_code, 2);
  EXPECT_EQ(run_durer("validate --no-such-option " + quoted(kSource / "tests" / "data" / "docs" / "ball.json")).exit_code, 2);
}

TEST(Validate, ReadsEveryFormat) {
  const fs::path dir = durer::testing::temporary_folder("validate");
  write(dir / "quad.ply",
        "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
        "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3\n");
  write(dir / "bad_index.ply",
        "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
        "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n1 1 0\n3 0 1 7\n");
  write(dir / "triangle.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  write(dir / "ball.nff", "v\nfrom 0 0 5\nat 0 0 0\nup 0 1 0\nangle 45\nhither 0\nresolution 8 8\n"
                          "l 2 2 4\nf 1 1 1 1 0 0 0 1\ns 0 0 0 1\n");
  write(dir / "bad_record.nff", "v\nfrom 0 0 5\nat 0 0 0\nup 0 1 0\nangle 45\nhither 0\nresolution 8 8\nq 1 2 3\n");
  const auto good = run_durer("validate " + quoted(dir / "quad.ply") + " " + quoted(dir / "triangle.obj") + " " +
                              quoted(dir / "ball.nff"));
  EXPECT_EQ(good.exit_code, 0) << good.output;
  EXPECT_TRUE(has_line_starting(good.output, (dir / "quad.ply").string() + ": ok: 1 mesh of 2 triangles")) << good.output;
  EXPECT_TRUE(has_line_starting(good.output, (dir / "ball.nff").string() + ": ok: 1 sphere; 1 light")) << good.output;
  for (const char* bad : {"bad_index.ply", "bad_record.nff"}) {
    const auto r = run_durer("validate " + quoted(dir / bad));
    EXPECT_EQ(r.exit_code, 1) << r.output;
    EXPECT_TRUE(has_line_starting(r.output, (dir / bad).string() + ":")) << r.output;
  }
  fs::remove_all(dir);
}

// The schema's own key, for editors, is no unknown section; another unknown top-level key is
// warned about and the scene is still valid, as it renders.
TEST(Validate, TopLevelKeysOutsideTheFormatAreWarnedAboutNotRefused) {
  const fs::path dir = durer::testing::temporary_folder("validate");
  write(dir / "with_schema.json", R"({"$schema": "../docs/scene.schema.json", "camera": {"from": [0, 0, 4]}})");
  write(dir / "misspelt.json", R"({"objects": [], "camera": {"from": [0, 0, 4]}})");
  const auto with_schema = run_durer("validate " + quoted(dir / "with_schema.json"));
  EXPECT_EQ(with_schema.exit_code, 0) << with_schema.output;
  EXPECT_EQ(with_schema.output.find("unknown top-level key"), std::string::npos) << with_schema.output;
  const auto misspelt = run_durer("validate " + quoted(dir / "misspelt.json"));
  EXPECT_EQ(misspelt.exit_code, 0) << misspelt.output;
  EXPECT_NE(misspelt.output.find("unknown top-level key 'objects'"), std::string::npos) << misspelt.output;
  fs::remove_all(dir);
}

// A scene the reader takes is one durer render takes, and one it refuses render refuses: the
// widest perspective view is the camera's own limit in both.
TEST(Validate, AgreesWithRenderOnTheWidestPerspectiveView) {
  const fs::path dir = durer::testing::temporary_folder("validate");
  write(dir / "widest.json", R"({"camera": {"fov": 179}, "render": {"width": 4, "height": 4}})");
  write(dir / "too_wide.json", R"({"camera": {"fov": 179.5}, "render": {"width": 4, "height": 4}})");
  EXPECT_EQ(run_durer("validate " + quoted(dir / "widest.json")).exit_code, 0);
  const auto widest = run_durer("render " + quoted(dir / "widest.json") + " -o " + quoted(dir / "widest.exr"));
  EXPECT_EQ(widest.exit_code, 0) << widest.output;
  const auto validate = run_durer("validate " + quoted(dir / "too_wide.json"));
  EXPECT_EQ(validate.exit_code, 1) << validate.output;
  EXPECT_NE(validate.output.find("scene.camera.fov: out of range"), std::string::npos) << validate.output;
  EXPECT_EQ(run_durer("render " + quoted(dir / "too_wide.json") + " -o " + quoted(dir / "too_wide.exr")).exit_code, 1);
  fs::remove_all(dir);
}

}  // namespace
