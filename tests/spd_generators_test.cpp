// Tests for the SPD-style scene generators (io/spd_generators.h).
#include "io/spd_generators.h"
#include "tests/test_support.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace {

using durer::spd::default_size;
using durer::spd::generator_names;
using durer::spd::write_spd_scene;

std::string generate(const std::string& name, int size) {
  std::ostringstream out;
  write_spd_scene(name, size, out);
  return out.str();
}

// Number of records of each NFF keyword ("s", "p", "f", "l", "v", "b", ...).
// Vertex lines of polygons start with a number and are not counted.
std::map<std::string, long> count_records(const std::string& text) {
  std::map<std::string, long> counts;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream words(line);
    std::string first;
    if (!(words >> first)) continue;
    const char c = first[0];
    if (c == '-' || c == '.' || (c >= '0' && c <= '9')) continue;
    ++counts[first];
  }
  return counts;
}

long sphereflake_spheres(int level) {  // sum_{k=0..level} 9^k
  long total = 0, power = 1;
  for (int k = 0; k <= level; ++k, power *= 9) total += power;
  return total;
}

// A reference NFF file written by Eric Haines' SPD programs (tests/data/spd.tar.gz, unpacked
// by CMake into the build tree).
std::string read_reference(const std::string& file) {
  std::ifstream in(durer::testing::spd_scene(file));
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) lines.push_back(line);
  return lines;
}

// Lines up to (not including) the first line starting with `stop`.
std::vector<std::string> header_of(const std::string& text, const std::string& stop) {
  std::vector<std::string> header;
  for (const std::string& line : lines_of(text)) {
    if (line.compare(0, stop.size(), stop) == 0) break;
    header.push_back(line);
  }
  return header;
}

TEST(SpdGenerators, names_are_balls_tetra_and_mount) {
  EXPECT_EQ(generator_names(), (std::vector<std::string>{"balls", "tetra", "mount"}));
}

TEST(SpdGenerators, default_sizes_are_the_spd_defaults) {
  EXPECT_EQ(default_size("balls"), 4);
  EXPECT_EQ(default_size("tetra"), 6);
  EXPECT_EQ(default_size("mount"), 6);
}

TEST(SpdGenerators, sphereflake_levels_one_to_five_have_the_closed_form_sphere_count) {
  for (int level = 1; level <= 5; ++level) {
    const auto counts = count_records(generate("balls", level));
    EXPECT_EQ(counts.at("s"), sphereflake_spheres(level)) << "level " << level;
    EXPECT_EQ(counts.at("p"), 1) << "level " << level;  // the floor
    EXPECT_EQ(counts.at("l"), 3) << "level " << level;
    EXPECT_EQ(counts.at("f"), 2) << "level " << level;
    EXPECT_EQ(counts.at("v"), 1) << "level " << level;
  }
  EXPECT_EQ(sphereflake_spheres(1), 10);
  EXPECT_EQ(sphereflake_spheres(4), 7381);
}

TEST(SpdGenerators, sphereflake_children_touch_their_parent_at_one_third_its_radius) {
  std::istringstream in(generate("balls", 1));
  std::string line;
  std::vector<std::vector<double>> spheres;
  while (std::getline(in, line)) {
    std::istringstream words(line);
    std::string kind;
    words >> kind;
    if (kind != "s") continue;
    std::vector<double> s(4);
    for (double& v : s) words >> v;
    spheres.push_back(s);
  }
  ASSERT_EQ(spheres.size(), 10u);
  const auto& root = spheres[0];
  for (std::size_t i = 1; i < spheres.size(); ++i) {
    const auto& c = spheres[i];
    const double dx = c[0] - root[0], dy = c[1] - root[1], dz = c[2] - root[2];
    const double d = std::sqrt(dx * dx + dy * dy + dz * dz);
    EXPECT_NEAR(c[3], root[3] / 3.0, 1e-6);
    EXPECT_NEAR(d, root[3] + c[3], 1e-5);
  }
}

TEST(SpdGenerators, tetra_size_n_has_four_to_the_n_triangles) {
  for (int size = 1; size <= 5; ++size) {
    const auto counts = count_records(generate("tetra", size));
    EXPECT_EQ(counts.at("p"), 1L << (2 * size)) << "size " << size;
  }
}

TEST(SpdGenerators, mount_size_n_has_two_times_four_to_the_n_triangles_and_four_spheres) {
  for (int size = 1; size <= 5; ++size) {
    const auto counts = count_records(generate("mount", size));
    EXPECT_EQ(counts.at("p"), 2L << (2 * size)) << "size " << size;
    EXPECT_EQ(counts.at("s"), 4) << "size " << size;
  }
}

TEST(SpdGenerators, mount_is_the_same_on_every_run) {
  EXPECT_EQ(generate("mount", 4), generate("mount", 4));
}

TEST(SpdGenerators, mount_uses_the_reference_glass_for_its_spheres) {
  const std::string text = generate("mount", 2);
  EXPECT_NE(text.find("f 1 1 1 0.1 0.1 101.148 0.9 1.5\ns "), std::string::npos);
}

TEST(SpdGenerators, unknown_generator_name_throws_naming_it) {
  try {
    generate("teapotz", 1);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("teapotz"), std::string::npos);
  }
  EXPECT_THROW(default_size("teapotz"), std::invalid_argument);
}

TEST(SpdGenerators, size_out_of_range_throws_naming_the_generator) {
  const std::vector<std::pair<std::string, int>> bad = {
    {"balls", 0}, {"balls", -1}, {"balls", 9}, {"tetra", 0}, {"tetra", 11}, {"mount", 0}, {"mount", 11}};
  for (const auto& [name, size] : bad) {
    try {
      generate(name, size);
      ADD_FAILURE() << name << " size " << size << " did not throw";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(name), std::string::npos) << e.what();
    }
  }
}

TEST(SpdGenerators, sphereflake_at_default_size_has_as_many_spheres_as_the_reference) {
  const std::string ref = read_reference("balls.nff");
  ASSERT_FALSE(ref.empty());
  const std::string ours = generate("balls", default_size("balls"));
  EXPECT_EQ(count_records(ours), count_records(ref));
  EXPECT_EQ(count_records(ours).at("s"), 7381);
}

TEST(SpdGenerators, sphereflake_at_default_size_has_the_reference_view_lights_floor_and_materials) {
  const std::string ref = read_reference("balls.nff");
  ASSERT_FALSE(ref.empty());
  EXPECT_EQ(header_of(generate("balls", default_size("balls")), "s "), header_of(ref, "s "));
}

TEST(SpdGenerators, sphereflake_at_default_size_matches_the_reference_spheres_to_1e_5) {
  const std::string ref = read_reference("balls.nff");
  ASSERT_FALSE(ref.empty());
  const auto ours = lines_of(generate("balls", default_size("balls")));
  const auto theirs = lines_of(ref);
  ASSERT_EQ(ours.size(), theirs.size());
  double worst = 0.0;
  for (std::size_t i = 0; i < ours.size(); ++i) {
    if (ours[i].compare(0, 2, "s ") != 0) {
      EXPECT_EQ(ours[i], theirs[i]) << "line " << i + 1;
      continue;
    }
    std::istringstream a(ours[i].substr(2)), b(theirs[i].substr(2));
    for (int k = 0; k < 4; ++k) {
      double x = 0, y = 0;
      ASSERT_TRUE(a >> x) << "line " << i + 1;
      ASSERT_TRUE(b >> y) << "line " << i + 1;
      worst = std::max(worst, std::fabs(x - y));
    }
  }
  EXPECT_LT(worst, 1e-5);
}

TEST(SpdGenerators, tetra_at_default_size_has_as_many_triangles_as_the_reference_and_its_view) {
  const std::string ref = read_reference("tetra.nff");
  ASSERT_FALSE(ref.empty());
  const std::string ours = generate("tetra", default_size("tetra"));
  EXPECT_EQ(count_records(ours), count_records(ref));
  EXPECT_EQ(count_records(ours).at("p"), 4096);
  EXPECT_EQ(header_of(ours, "p "), header_of(ref, "p "));
}

TEST(SpdGenerators, mount_at_default_size_has_as_many_triangles_and_spheres_as_the_reference) {
  const std::string ref = read_reference("mount.nff");
  ASSERT_FALSE(ref.empty());
  const std::string ours = generate("mount", default_size("mount"));
  EXPECT_EQ(count_records(ours), count_records(ref));
  EXPECT_EQ(count_records(ours).at("p"), 8192);
  EXPECT_EQ(count_records(ours).at("s"), 4);
  EXPECT_EQ(header_of(ours, "f "), header_of(ref, "f "));  // background, view and light
}

}  // namespace
