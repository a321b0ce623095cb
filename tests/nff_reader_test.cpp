// Tests for the NFF reader (io/nff_reader.h): every record of SPD 3.9, the errors it reports
// with file and line, and the real SPD scenes (tests/data/spd.tar.gz).
#include "io/nff_reader.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include "io/scene_error.h"
#include "renderer/polygon.h"
#include "tests/test_support.h"

namespace {

using durer::Cone;
using durer::read_nff;
using durer::Scene;
using durer::SceneError;
using durer::Sphere;
using durer::TriangleMesh;
using durer::Vec3;

constexpr double kPi = 3.14159265358979323846;

// A view every small test scene starts with (7 lines).
const char* const kView =
    "v\n"
    "from 0 -10 0\n"
    "at 0 0 0\n"
    "up 0 0 1\n"
    "angle 40\n"
    "hither 0.5\n"
    "resolution 64 48\n";

// In the file's coordinates, so that each record's numbers read back as written; the
// camera-relative frame has tests of its own.
Scene parse(const std::string& text, const std::string& name = "test.nff") {
  std::istringstream in(text);
  return read_nff(in, name, nullptr, /*camera_relative=*/false);
}

Scene parse_camera_relative(const std::string& text) {
  std::istringstream in(text);
  return read_nff(in, "test.nff");
}

// Parses `text`, which must fail, and returns the error.
SceneError parse_error(const std::string& text, const std::string& name = "bad.nff") {
  try {
    parse(text, name);
  } catch (const SceneError& e) {
    return e;
  }
  ADD_FAILURE() << "no SceneError for:\n" << text;
  return SceneError(name, -1, "none");
}

// The error must name the file and the line: "bad.nff:LINE: ...".
void expect_error_at(const std::string& text, int line, const std::string& fragment) {
  const SceneError e = parse_error(text);
  EXPECT_EQ(e.file(), "bad.nff");
  EXPECT_EQ(e.line(), line) << e.what();
  const std::string what = e.what();
  EXPECT_EQ(what.rfind("bad.nff:" + std::to_string(line) + ": ", 0), 0u) << what;
  EXPECT_NE(what.find(fragment), std::string::npos) << what;
}

const TriangleMesh* mesh_named(const Scene& scene, const std::string& name) {
  for (const TriangleMesh& m : scene.meshes)
    if (m.name == name) return &m;
  return nullptr;
}

size_t triangle_count(const Scene& scene) {
  size_t n = 0;
  for (const TriangleMesh& m : scene.meshes) n += m.triangle_count();
  return n;
}

Vec3 triangle_cross(const TriangleMesh& m, size_t t) {
  const Vec3& a = m.positions[m.indices[3 * t]];
  const Vec3& b = m.positions[m.indices[3 * t + 1]];
  const Vec3& c = m.positions[m.indices[3 * t + 2]];
  return cross(b - a, c - a);
}

void expect_vec_eq(const Vec3& actual, const Vec3& expected) {
  EXPECT_FLOAT_EQ(actual.x, expected.x);
  EXPECT_FLOAT_EQ(actual.y, expected.y);
  EXPECT_FLOAT_EQ(actual.z, expected.z);
}

// ---------------------------------------------------------------------------------------------
// Records

const std::string kEveryRecord = std::string("# every record of NFF 3.9\n") + kView +
                                 "b 0.1 0.2 0.3\n"
                                 "l 1 2 3\n"
                                 "l 4 5 6 0.5 0.25 1   # a coloured light\n"
                                 "l -1 -2\n"
                                 "  -3\n"
                                 "f 1 0.5 0 0.7 0.3 20 0 0\n"
                                 "s 0 0 0 1\n"
                                 "s 1 1 1 -2\n"
                                 "c 0 0 0 0.5 0 0 2 0.5\n"
                                 "c 0 0 0 1\n"
                                 "  0 0 2 0.25\n"
                                 "c 1 0 0 -1 1 0 2 -0.5\n"
                                 "f 0 1 0 0.1 0.2 100 0.9 1.5\n"
                                 "p 3\n"
                                 "0 0 0\n"
                                 "1 0 0\n"
                                 "0 1 0\n"
                                 "p 4 # a square\n"
                                 "0 0 1 1 0 1\n"
                                 "1 1 1\n"
                                 "0 1 1\n"
                                 "pp 3\n"
                                 "0 0 0 0 0 1\n"
                                 "1 0 0 0 0.6 0.8\n"
                                 "0 1 0 0.6 0 0.8\n";

TEST(NffReader, view_record_sets_camera_and_render_resolution) {
  const Scene scene = parse(kEveryRecord);
  expect_vec_eq(scene.camera.from, {0, -10, 0});
  expect_vec_eq(scene.camera.at, {0, 0, 0});
  expect_vec_eq(scene.camera.up, {0, 0, 1});
  EXPECT_FLOAT_EQ(scene.camera.hither, 0.5f);
  EXPECT_EQ(scene.settings.width, 64);
  EXPECT_EQ(scene.settings.height, 48);
  // The camera takes the field of view edge to edge across the shorter axis (48 rows).
  EXPECT_FLOAT_EQ(scene.camera.fov_degrees, durer::nff_angle_to_edge_fov(40, 48));
  EXPECT_EQ(scene.source, "test.nff");
}

TEST(NffReader, nff_angle_between_pixel_centres_widens_to_the_edge_to_edge_fov) {
  // R rows span R pixels edge to edge but R - 1 between the centres of the outer rows.
  const double half = 20.0 * kPi / 180.0;
  const double expected = 2.0 * std::atan(std::tan(half) * 48.0 / 47.0) * 180.0 / kPi;
  EXPECT_NEAR(durer::nff_angle_to_edge_fov(40, 48), expected, 1e-4);
  EXPECT_GT(durer::nff_angle_to_edge_fov(40, 48), 40.0f);
  // Two rows: the centres are one pixel apart, the edges two, so tan(half) doubles.
  EXPECT_NEAR(durer::nff_angle_to_edge_fov(90, 2), 2.0 * std::atan(2.0) * 180.0 / kPi, 1e-4);
  // At 512 rows the difference is a fraction of a percent; one row has no centre-to-centre span.
  EXPECT_NEAR(durer::nff_angle_to_edge_fov(45, 512), 45.0, 0.1);
  EXPECT_FLOAT_EQ(durer::nff_angle_to_edge_fov(45, 1), 45.0f);
}

TEST(NffReader, background_record_sets_the_background_colour) {
  expect_vec_eq(parse(kEveryRecord).background, {0.1f, 0.2f, 0.3f});
}

TEST(NffReader, each_of_n_lights_gets_intensity_one_over_sqrt_n) {
  const Scene scene = parse(kEveryRecord);
  ASSERT_EQ(scene.point_lights.size(), 3u);
  const float w = 1.0f / std::sqrt(3.0f);
  expect_vec_eq(scene.point_lights[0].position, {1, 2, 3});
  expect_vec_eq(scene.point_lights[0].intensity, {w, w, w});
  expect_vec_eq(scene.point_lights[1].position, {4, 5, 6});
  expect_vec_eq(scene.point_lights[1].intensity, {0.5f * w, 0.25f * w, w});
  // Its position continues on the next line; no colour follows, so it is white.
  expect_vec_eq(scene.point_lights[2].position, {-1, -2, -3});
  expect_vec_eq(scene.point_lights[2].intensity, {w, w, w});
  for (const auto& light : scene.point_lights) EXPECT_FALSE(light.falloff);
}

TEST(NffReader, single_light_has_intensity_one) {
  const Scene scene = parse(std::string(kView) + "l 0 0 5\ns 0 0 0 1\n");
  ASSERT_EQ(scene.point_lights.size(), 1u);
  expect_vec_eq(scene.point_lights[0].intensity, {1, 1, 1});
}

TEST(NffReader, fill_record_sets_the_material_of_the_objects_after_it) {
  const Scene scene = parse(kEveryRecord);
  ASSERT_EQ(scene.materials.size(), 2u);
  const durer::Material& opaque = scene.materials[0];
  expect_vec_eq(opaque.color, {1, 0.5f, 0});
  EXPECT_FLOAT_EQ(opaque.kd, 0.7f);
  EXPECT_FLOAT_EQ(opaque.ks, 0.3f);
  EXPECT_FLOAT_EQ(opaque.shininess, 20);
  EXPECT_FLOAT_EQ(opaque.transmittance, 0);
  EXPECT_FLOAT_EQ(opaque.ior, 1.0f);  // SPD writes ior 0 for opaque materials
  const durer::Material& glass = scene.materials[1];
  EXPECT_FLOAT_EQ(glass.transmittance, 0.9f);
  EXPECT_FLOAT_EQ(glass.ior, 1.5f);
  for (const Sphere& s : scene.spheres) EXPECT_EQ(s.material, 0u);
  for (const Cone& c : scene.cones) EXPECT_EQ(c.material, 0u);
  for (const TriangleMesh& m : scene.meshes)
    for (size_t t = 0; t < m.triangle_count(); ++t) EXPECT_EQ(m.material_of(t), 1u);
}

TEST(NffReader, objects_before_any_fill_record_get_a_default_material) {
  const Scene scene = parse(std::string(kView) + "s 0 0 0 1\n");
  ASSERT_EQ(scene.materials.size(), 1u);
  EXPECT_EQ(scene.spheres.at(0).material, 0u);
}

TEST(NffReader, sphere_with_negative_radius_is_visible_only_from_inside) {
  const Scene scene = parse(kEveryRecord);
  ASSERT_EQ(scene.spheres.size(), 2u);
  expect_vec_eq(scene.spheres[0].center, {0, 0, 0});
  EXPECT_FLOAT_EQ(scene.spheres[0].radius, 1);
  EXPECT_FALSE(scene.spheres[0].inside_only);
  expect_vec_eq(scene.spheres[1].center, {1, 1, 1});
  EXPECT_FLOAT_EQ(scene.spheres[1].radius, 2);
  EXPECT_TRUE(scene.spheres[1].inside_only);
}

TEST(NffReader, cone_record_reads_cylinders_cones_and_inside_only_cones) {
  const Scene scene = parse(kEveryRecord);
  ASSERT_EQ(scene.cones.size(), 3u);
  const Cone& cylinder = scene.cones[0];
  expect_vec_eq(cylinder.base, {0, 0, 0});
  expect_vec_eq(cylinder.apex, {0, 0, 2});
  EXPECT_FLOAT_EQ(cylinder.base_radius, 0.5f);
  EXPECT_FLOAT_EQ(cylinder.apex_radius, 0.5f);
  EXPECT_FALSE(cylinder.inside_only);
  // Written on two lines, as the specification shows it.
  const Cone& cone = scene.cones[1];
  EXPECT_FLOAT_EQ(cone.base_radius, 1);
  expect_vec_eq(cone.apex, {0, 0, 2});
  EXPECT_FLOAT_EQ(cone.apex_radius, 0.25f);
  EXPECT_FALSE(cone.inside_only);
  const Cone& inside = scene.cones[2];
  EXPECT_FLOAT_EQ(inside.base_radius, 1);
  EXPECT_FLOAT_EQ(inside.apex_radius, 0.5f);
  EXPECT_TRUE(inside.inside_only);
}

TEST(NffReader, cone_with_radii_of_mixed_sign_is_an_error_naming_the_line) {
  expect_error_at(std::string(kView) + "c 0 0 0 -1 0 0 2 0.5\n", 8, "must both be negative");
}

TEST(NffReader, triangle_and_quad_become_one_and_two_triangles) {
  const Scene scene = parse(kEveryRecord);
  const TriangleMesh* flat = mesh_named(scene, "polygons");
  ASSERT_NE(flat, nullptr);
  EXPECT_EQ(flat->triangle_count(), 3u);
  EXPECT_TRUE(flat->normals.empty());
  // The square's two triangles cover its area of 1 and face +z, as its vertices wind.
  double square_area = 0;
  for (size_t t = 1; t < 3; ++t) {
    const Vec3 n = triangle_cross(*flat, t);
    EXPECT_GT(n.z, 0);
    square_area += 0.5 * length(n);
  }
  EXPECT_NEAR(square_area, 1.0, 1e-6);
}

TEST(NffReader, polygon_with_vertex_normals_keeps_them) {
  const Scene scene = parse(kEveryRecord);
  const TriangleMesh* smooth = mesh_named(scene, "polygons with normals");
  ASSERT_NE(smooth, nullptr);
  EXPECT_EQ(smooth->triangle_count(), 1u);
  ASSERT_EQ(smooth->positions.size(), 3u);
  ASSERT_EQ(smooth->normals.size(), 3u);
  expect_vec_eq(smooth->normals[0], {0, 0, 1});
  expect_vec_eq(smooth->normals[1], {0, 0.6f, 0.8f});
  expect_vec_eq(smooth->normals[2], {0.6f, 0, 0.8f});
  expect_vec_eq(smooth->positions[1], {1, 0, 0});
}

TEST(NffReader, concave_polygon_triangulates_into_n_minus_two_triangles_covering_its_area) {
  // A U in the plane y = 5, eight vertices, area 3 x 2 minus the 1 x 1 notch = 5.
  const Scene scene = parse(std::string(kView) +
                            "p 8\n"
                            "0 5 0\n3 5 0\n3 5 2\n2 5 2\n"
                            "2 5 1\n1 5 1\n1 5 2\n0 5 2\n");
  ASSERT_EQ(scene.meshes.size(), 1u);
  const TriangleMesh& m = scene.meshes[0];
  ASSERT_EQ(m.triangle_count(), 6u);
  const Vec3 polygon_normal = durer::newell_normal(m.positions);
  double area = 0;
  for (size_t t = 0; t < m.triangle_count(); ++t) {
    const Vec3 n = triangle_cross(m, t);
    EXPECT_GT(dot(n, polygon_normal), 0) << "triangle " << t << " is flipped";
    area += 0.5 * length(n);
  }
  EXPECT_NEAR(area, 5.0, 1e-5);
  EXPECT_NEAR(0.5 * length(polygon_normal), 5.0, 1e-5);
}

TEST(NffReader, comments_and_blank_lines_are_ignored_anywhere) {
  const Scene scene = parse(
      "# header\n\n"
      "v # the view\n"
      "from 0 -10 0   # eye\n"
      "at 0 0 0\nup 0 0 1\n"
      "# between fields\n"
      "angle 30\nhither 0\nresolution 8 8\n"
      "   \n"
      "s 0 0 0 1 # a sphere\n"
      "#s 5 5 5 1\n");
  EXPECT_EQ(scene.spheres.size(), 1u);
  EXPECT_EQ(scene.settings.width, 8);
}

TEST(NffReader, windows_line_endings_and_tabs_read_like_unix_ones) {
  const Scene scene = parse(
      "v\r\nfrom 0 -10 0\r\nat 0 0 0\r\nup 0 0 1\r\nangle 40\r\nhither 0\r\nresolution 16 8\r\n"
      "l\t0 0 5\r\ns 0\t0 0 1\r\n");
  EXPECT_EQ(scene.settings.height, 8);
  ASSERT_EQ(scene.spheres.size(), 1u);
  EXPECT_FLOAT_EQ(scene.spheres[0].radius, 1);
  expect_vec_eq(scene.point_lights.at(0).intensity, {1, 1, 1});
}

TEST(NffReader, numbers_of_a_record_may_be_split_across_lines) {
  const Scene scene = parse(std::string(kView) +
                            "s 1\n2\n\n3 0.5\n"
                            "p 3 0 0 0 1 0 0\n0 1 0\n");
  ASSERT_EQ(scene.spheres.size(), 1u);
  expect_vec_eq(scene.spheres[0].center, {1, 2, 3});
  EXPECT_FLOAT_EQ(scene.spheres[0].radius, 0.5f);
  EXPECT_EQ(triangle_count(scene), 1u);
}

TEST(NffReader, zero_radius_spheres_and_zero_area_polygons_are_skipped_and_reported) {
  std::istringstream in(std::string(kView) +
                        "s 0 0 0 0\n"
                        "s 0 0 0 1\n"
                        "p 3\n0 0 0\n1 0 0\n2 0 0\n");
  durer::NffReadReport report;
  const Scene scene = read_nff(in, "degenerate.nff", &report);
  EXPECT_EQ(report.skipped_degenerate, 2);
  EXPECT_EQ(scene.spheres.size(), 1u);
  EXPECT_EQ(triangle_count(scene), 0u);
}

// ---------------------------------------------------------------------------------------------
// Errors: each names the source and the line

TEST(NffReader, unknown_record_is_an_error_naming_the_line) {
  expect_error_at(std::string(kView) + "s 0 0 0 1\nq 1 2 3\n", 9, "unknown NFF record 'q'");
}

TEST(NffReader, malformed_number_is_an_error_naming_the_line) {
  expect_error_at(std::string(kView) + "s 0 0 1.2.3 1\n", 8, "malformed number '1.2.3'");
  expect_error_at(std::string(kView) + "s 0 0 0 1\nl 1 abc 2\n", 9, "malformed number 'abc'");
  expect_error_at("v\nfrom 0 0 x\n", 2, "malformed number 'x'");
}

TEST(NffReader, polygon_with_two_vertices_is_an_error_naming_the_line) {
  expect_error_at(std::string(kView) + "p 2\n0 0 0\n1 0 0\n", 8, "at least 3 vertices");
}

TEST(NffReader, truncated_polygon_claiming_a_billion_vertices_is_an_error_not_an_allocation) {
  // The count comes from the file: the reader must not reserve 12 GB on its word.
  expect_error_at(std::string(kView) + "p 999999999\n0 0 0\n1 0 0\n", 10, "unexpected end of file");
}

TEST(NffReader, polygon_vertex_count_that_is_not_an_integer_is_an_error) {
  expect_error_at(std::string(kView) + "p 3.5\n0 0 0\n1 0 0\n0 1 0\n", 8, "integer");
}

TEST(NffReader, negative_resolution_is_an_error_naming_the_line) {
  expect_error_at("v\nfrom 0 -10 0\nat 0 0 0\nup 0 0 1\nangle 40\nhither 0\nresolution -5 32\n", 7,
                  "resolution must be positive");
}

TEST(NffReader, nan_or_infinity_in_the_scene_is_an_error_naming_the_line) {
  expect_error_at(std::string(kView) + "s 0 0 nan 1\n", 8, "non-finite");
  expect_error_at(std::string(kView) + "s 0 0 0 1\n\ns inf 0 0 1\n", 10, "non-finite");
  expect_error_at(std::string(kView) + "f 1 1 1 1 0 0 -INF 0\n", 8, "non-finite");
  expect_error_at(std::string(kView) + "s 0 0 0 1e999\n", 8, "malformed number");  // overflows
}

TEST(NffReader, missing_file_is_an_error_naming_the_file) {
  const std::string path = testing::TempDir() + "no-such-scene.nff";
  try {
    durer::read_nff_file(path);
    FAIL() << "no error for a missing file";
  } catch (const SceneError& e) {
    EXPECT_EQ(e.file(), path);
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
}

TEST(NffReader, scene_without_a_view_is_an_error_naming_the_source) {
  const SceneError e = parse_error("l 0 0 5\ns 0 0 0 1\n");
  EXPECT_EQ(e.file(), "bad.nff");
  const std::string what = e.what();
  EXPECT_EQ(what.rfind("bad.nff", 0), 0u) << what;
  EXPECT_NE(what.find("'v'"), std::string::npos) << what;
}

TEST(NffReader, truncated_file_is_an_error_naming_the_last_line) {
  expect_error_at(std::string(kView) + "p 4\n0 0 0\n1 0 0\n1 1", 11, "unexpected end of file");
  expect_error_at(std::string(kView) + "s 0 0 0 1\nf 1 1 1 0.5 0.5\n", 9, "unexpected end of file");
  expect_error_at("v\nfrom 0 -10 0\nat 0 0 0\n", 3, "unexpected end of file");
}

TEST(NffReader, transmitting_material_without_positive_ior_is_an_error_naming_the_line) {
  expect_error_at(std::string(kView) + "f 1 1 1 0 0 0 0.5 0\n", 8, "index of refraction");
  expect_error_at(std::string(kView) + "f 1 1 1 0 0 0 0.5 -1.5\n", 8, "index of refraction");
}

TEST(NffReader, view_fields_out_of_order_are_an_error_naming_the_line) {
  expect_error_at("v\nfrom 0 -10 0\nup 0 0 1\nat 0 0 0\n", 3, "expected 'at'");
}

// ---------------------------------------------------------------------------------------------
// The real SPD scenes (tests/data/spd.tar.gz, generated by Eric Haines' programs at their default sizes)

struct SpdCounts {
  const char* name;
  size_t spheres;
  size_t cones;
  size_t triangles;
};

// Names the case in test listings (ctest shows the parameter).
void PrintTo(const SpdCounts& counts, std::ostream* os) { *os << counts.name; }

// Camera-relative reading: a scene 1e5 from the file's origin keeps detail that float cannot
// hold there (its spacing at 1e5 is 0.0078), because positions are read in double and the
// viewpoint is subtracted before rounding.
TEST(NffReader, positions_are_read_in_double_relative_to_the_viewpoint) {
  const Scene scene = parse_camera_relative(
      "s 100000.0001 -99999.9999 100000 0.001\n"  // before the view: the frame is still the viewpoint's
      "v\nfrom 100000.25 -100000 100000\nat 100000 -99999 100000\nup 0 0 1\nangle 40\nhither 0.5\n"
      "resolution 8 8\n"
      "l 100001 -100000 100002\n"
      "p 3\n100000.001 -99999 99999.999\n100000.002 -99999 99999.999\n100000.001 -99999 100000.001\n");
  EXPECT_EQ(scene.file_origin[0], 100000.25);
  EXPECT_EQ(scene.file_origin[1], -100000.0);
  EXPECT_EQ(scene.file_origin[2], 100000.0);
  expect_vec_eq(scene.camera.from, {0, 0, 0});
  expect_vec_eq(scene.camera.at, {-0.25f, 1, 0});
  ASSERT_EQ(scene.spheres.size(), 1u);
  EXPECT_EQ(scene.spheres[0].center.x, float(100000.0001 - 100000.25));
  EXPECT_EQ(scene.spheres[0].center.y, float(-99999.9999 + 100000.0));
  EXPECT_EQ(scene.spheres[0].center.z, 0.0f);
  // Rounded to float at 1e5, the first two vertices would be one point.
  const TriangleMesh* flat = mesh_named(scene, "polygons");
  ASSERT_NE(flat, nullptr);
  ASSERT_EQ(flat->triangle_count(), 1u);
  EXPECT_NEAR(flat->positions[1].x - flat->positions[0].x, 0.001f, 1e-7f);
  expect_vec_eq(scene.point_lights[0].position, {0.75f, 0, 2});
  // And back in the file's coordinates:
  const auto p = scene.to_file(scene.camera.at);
  EXPECT_EQ(p[0], 100000.0);
  EXPECT_EQ(p[1], -99999.0);
}

TEST(NffReader, file_coordinates_are_kept_when_asked) {
  std::istringstream in(std::string(kView) + "s 100000.0001 0 0 1\n");
  const Scene scene = read_nff(in, "test.nff", nullptr, /*camera_relative=*/false);
  EXPECT_EQ(scene.file_origin, (std::array<double, 3>{0, 0, 0}));
  expect_vec_eq(scene.camera.from, {0, -10, 0});
  EXPECT_EQ(scene.spheres[0].center.x, 100000.0f);
}

class SpdScene : public ::testing::TestWithParam<SpdCounts> {};

TEST_P(SpdScene, reads_without_error_with_the_primitive_counts_of_the_reference) {
  const SpdCounts expected = GetParam();
  const std::string path = durer::testing::spd_scene(std::string(expected.name) + ".nff");
  durer::NffReadReport report;
  const Scene scene = durer::read_nff_file(path, &report);
  EXPECT_EQ(scene.spheres.size(), expected.spheres);
  EXPECT_EQ(scene.cones.size(), expected.cones);
  EXPECT_EQ(triangle_count(scene), expected.triangles);
  EXPECT_EQ(report.skipped_degenerate, 0);
  EXPECT_GT(scene.point_lights.size(), 0u);
  EXPECT_EQ(scene.settings.width, 512);
  EXPECT_EQ(scene.settings.height, 512);
}

// Counts from shared/REFERENCE.md. A floor square (`p 4`, two triangles) comes with balls, rings
// and tree. gears: 9,345 polygons, of which 9,217 quads and 128 gear faces of 144 vertices,
// 9,217 x 2 + 128 x 142 = 36,610 triangles.
INSTANTIATE_TEST_SUITE_P(SharedSpd, SpdScene,
                         ::testing::Values(SpdCounts{"balls", 7381, 0, 2}, SpdCounts{"gears", 0, 0, 36610},
                                           SpdCounts{"mount", 4, 0, 8192}, SpdCounts{"rings", 4200, 4200, 2},
                                           SpdCounts{"tetra", 0, 0, 4096}, SpdCounts{"tree", 4095, 4095, 2},
                                           SpdCounts{"lattice", 2197, 6084, 0}, SpdCounts{"shells", 5761, 0, 0}),
                         [](const ::testing::TestParamInfo<SpdCounts>& info) { return std::string(info.param.name); });

}  // namespace
