#include "io/nff_reader.h"

#include <array>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include <spdlog/spdlog.h>

#include "io/scene_error.h"
#include "io/scene_limits.h"
#include "renderer/polygon.h"

namespace durer {

float nff_angle_to_edge_fov(float angle_degrees, int resolution) {
  if (resolution < 2) return angle_degrees;
  const double half = angle_degrees * 0.5 * M_PI / 180.0;
  return float(2.0 * std::atan(std::tan(half) * resolution / (resolution - 1.0)) * 180.0 / M_PI);
}

namespace {

// NFF is a stream of tokens: the generators print all numbers of a record on one line, the
// specification shows them on several. Tokens remember their line for error messages.
class NffTokens {
 public:
  NffTokens(std::istream& in, std::string source) : in_(in), source_(std::move(source)) {}

  bool next(std::string& token) {
    while (true) {
      if (pos_ < line_text_.size()) {
        while (pos_ < line_text_.size() && std::isspace(static_cast<unsigned char>(line_text_[pos_]))) ++pos_;
        if (pos_ < line_text_.size() && line_text_[pos_] != '#') {
          const size_t start = pos_;
          while (pos_ < line_text_.size() && !std::isspace(static_cast<unsigned char>(line_text_[pos_]))) ++pos_;
          token.assign(line_text_, start, pos_ - start);
          token_line_ = line_;
          return true;
        }
      }
      if (!std::getline(in_, line_text_)) return false;
      ++line_;
      pos_ = 0;
    }
  }

  std::string expect_token(const char* what) {
    std::string t;
    if (!next(t)) fail(std::string("unexpected end of file, expected ") + what);
    return t;
  }

  double number(const char* what) {
    const std::string t = expect_token(what);
    char* end = nullptr;
    errno = 0;
    const double value = std::strtod(t.c_str(), &end);
    if (end == t.c_str() || *end != '\0' || errno == ERANGE) fail("malformed number '" + t + "' for " + what);
    if (!std::isfinite(value)) fail(std::string("non-finite number '") + t + "' for " + what);
    return value;
  }

  float real(const char* what) {
    const double value = number(what);
    if (std::fabs(value) > kMaxSceneNumber) fail(std::string("number out of range (beyond 1e17) for ") + what);
    return float(value);
  }

  int integer(const char* what) {
    const double v = number(what);
    if (v != std::floor(v) || std::fabs(v) > 1e9) fail(std::string("expected an integer for ") + what);
    return int(v);
  }

  Vec3 vec3(const char* what) {
    const float x = real(what), y = real(what), z = real(what);
    return {x, y, z};
  }

  // A position: read in double and rounded to float in the scene's frame (Scene::file_origin).
  Vec3 point(const char* what, const Scene& scene) {
    double v[3];
    for (double& c : v) {
      c = number(what);
      if (std::fabs(c) > kMaxSceneNumber) fail(std::string("number out of range (beyond 1e17) for ") + what);
    }
    return scene.from_file(v[0], v[1], v[2]);
  }

  // True if the next token on the current line is a number (used for optional fields).
  bool number_follows_on_line() {
    size_t p = pos_;
    while (p < line_text_.size() && std::isspace(static_cast<unsigned char>(line_text_[p]))) ++p;
    if (p >= line_text_.size() || line_text_[p] == '#') return false;
    const char c = line_text_[p];
    return std::isdigit(static_cast<unsigned char>(c)) || c == '-' || c == '+' || c == '.';
  }

  [[noreturn]] void fail(const std::string& message) const { throw SceneError(source_, token_line_, message); }
  void expect_keyword(const char* keyword) {
    const std::string t = expect_token(keyword);
    if (t != keyword) fail(std::string("expected '") + keyword + "', found '" + t + "'");
  }
  int line() const { return token_line_; }

 private:
  std::istream& in_;
  std::string source_;
  std::string line_text_;
  size_t pos_ = 0;
  int line_ = 0;
  int token_line_ = 0;
};

struct NffBuilder {
  Scene scene;
  TriangleMesh flat;      // `p` polygons
  TriangleMesh smooth;    // `pp` polygons, with vertex normals
  std::vector<Rgb> light_colors;
  std::vector<Vec3> light_positions;
  bool have_material = false;
  NffReadReport report;

  uint32_t current_material() {
    if (!have_material) {
      // Objects before any `f` get a plain white diffuse material.
      Material m;
      m.name = "default";
      scene.materials.push_back(m);
      have_material = true;
    }
    return uint32_t(scene.materials.size() - 1);
  }

  void add_polygon(NffTokens& tokens, bool with_normals, int vertex_count) {
    // Grow as vertices arrive: the count is the file's word, and a corrupt one must end in
    // "unexpected end of file", not in a reservation of gigabytes.
    std::vector<Vec3> vertices;
    std::vector<Vec3> normals;
    for (int i = 0; i < vertex_count; ++i) {
      vertices.push_back(tokens.point("polygon vertex", scene));
      if (with_normals) normals.push_back(tokens.vec3("polygon vertex normal"));
    }
    const auto triangles = triangulate_polygon(vertices);
    if (triangles.empty()) {
      ++report.skipped_degenerate;
      return;
    }
    TriangleMesh& mesh = with_normals ? smooth : flat;
    const uint32_t base = uint32_t(mesh.positions.size());
    const uint32_t material = current_material();
    for (size_t i = 0; i < vertices.size(); ++i) {
      mesh.positions.push_back(vertices[i]);
      if (with_normals) {
        const float len = length(normals[i]);
        // A zero-length vertex normal says nothing: use the face's.
        mesh.normals.push_back(len > 0 ? normals[i] / len : normalize(newell_normal(vertices)));
      }
    }
    for (const auto& t : triangles) {
      const Vec3 e = cross(vertices[t[1]] - vertices[t[0]], vertices[t[2]] - vertices[t[0]]);
      if (!(length_squared(e) > 0)) {
        ++report.skipped_degenerate;
        continue;
      }
      mesh.indices.insert(mesh.indices.end(), {base + t[0], base + t[1], base + t[2]});
      mesh.triangle_materials.push_back(material);
    }
  }
};

// The first `from` record's point, or the origin if there is none that reads as three
// finite numbers (the reader then reports what is wrong with it).
std::array<double, 3> find_viewpoint(const std::string& text) {
  std::istringstream lines(text);
  std::string line;
  while (std::getline(lines, line)) {
    line = line.substr(0, line.find('#'));
    std::istringstream words(line);
    std::string first;
    if (!(words >> first) || first != "from") continue;
    std::array<double, 3> p{};
    for (double& c : p) {
      std::string word;
      if (!(words >> word)) return {0, 0, 0};
      char* end = nullptr;
      c = std::strtod(word.c_str(), &end);
      if (end == word.c_str() || *end != '\0' || !std::isfinite(c) || std::fabs(c) > kMaxSceneNumber) return {0, 0, 0};
    }
    return p;
  }
  return {0, 0, 0};
}

void read_view(NffTokens& tokens, Scene& scene, int& resolution_x, int& resolution_y, float& angle) {
  tokens.expect_keyword("from");
  scene.camera.from = tokens.point("from", scene);
  tokens.expect_keyword("at");
  scene.camera.at = tokens.point("at", scene);
  tokens.expect_keyword("up");
  scene.camera.up = tokens.vec3("up");
  tokens.expect_keyword("angle");
  angle = tokens.real("angle");
  if (!(angle > 0 && angle < 180)) tokens.fail("angle must be between 0 and 180 degrees");
  tokens.expect_keyword("hither");
  scene.camera.hither = tokens.real("hither");
  if (scene.camera.hither < 0) tokens.fail("hither must not be negative");
  tokens.expect_keyword("resolution");
  resolution_x = tokens.integer("resolution x");
  resolution_y = tokens.integer("resolution y");
  if (resolution_x <= 0 || resolution_y <= 0) tokens.fail("resolution must be positive");
  if (length(scene.camera.at - scene.camera.from) == 0) tokens.fail("'from' and 'at' are the same point");
  if (length(cross(scene.camera.at - scene.camera.from, scene.camera.up)) == 0)
    tokens.fail("'up' is parallel to the view direction");
}

}  // namespace

Scene read_nff(std::istream& in, const std::string& source_name, NffReadReport* report, bool camera_relative) {
  std::stringstream text;
  text << in.rdbuf();
  NffTokens tokens(text, source_name);
  NffBuilder b;
  b.scene.source = source_name;
  // The whole scene in the frame of its viewpoint, whether or not the `v` record comes first.
  if (camera_relative) b.scene.file_origin = find_viewpoint(text.str());
  bool have_view = false;
  int resolution_x = 512, resolution_y = 512;
  float angle = 45;
  std::string keyword;
  while (tokens.next(keyword)) {
    if (keyword == "v") {
      read_view(tokens, b.scene, resolution_x, resolution_y, angle);
      have_view = true;
    } else if (keyword == "b") {
      b.scene.background = tokens.vec3("background colour");
    } else if (keyword == "l") {
      b.light_positions.push_back(tokens.point("light position", b.scene));
      b.light_colors.push_back(tokens.number_follows_on_line() ? tokens.vec3("light colour") : Rgb(1.0f));
    } else if (keyword == "f") {
      Material m;
      m.color = tokens.vec3("material colour");
      m.kd = tokens.real("Kd");
      m.ks = tokens.real("Ks");
      m.shininess = tokens.real("Shine");
      m.transmittance = tokens.real("T");
      m.ior = tokens.real("index of refraction");
      // Opaque SPD materials carry ior 0, which means nothing without transmission.
      if (m.transmittance > 0 && m.ior <= 0) tokens.fail("index of refraction must be positive when T > 0");
      if (m.ior <= 0) m.ior = 1.0f;
      if (m.kd < 0 || m.ks < 0 || m.transmittance < 0 || m.shininess < 0) tokens.fail("negative material weight");
      m.name = "f" + std::to_string(b.scene.materials.size());
      b.scene.materials.push_back(m);
      b.have_material = true;
    } else if (keyword == "s") {
      Sphere s;
      s.center = tokens.point("sphere centre", b.scene);
      const float r = tokens.real("sphere radius");
      s.radius = std::fabs(r);
      s.inside_only = r < 0;
      s.material = b.current_material();
      if (s.radius == 0) {
        ++b.report.skipped_degenerate;
        continue;
      }
      b.scene.spheres.push_back(s);
    } else if (keyword == "c") {
      Cone c;
      c.base = tokens.point("cone base", b.scene);
      const float r0 = tokens.real("cone base radius");
      c.apex = tokens.point("cone apex", b.scene);
      const float r1 = tokens.real("cone apex radius");
      // Both radii negative: only the inside is visible (NFF).
      c.inside_only = r0 < 0 && r1 < 0;
      c.base_radius = c.inside_only ? -r0 : r0;
      c.apex_radius = c.inside_only ? -r1 : r1;
      if (c.base_radius < 0 || c.apex_radius < 0) tokens.fail("cone radii must both be negative or both not");
      c.material = b.current_material();
      if (length(c.apex - c.base) == 0 || (c.base_radius == 0 && c.apex_radius == 0)) {
        ++b.report.skipped_degenerate;
        continue;
      }
      b.scene.cones.push_back(c);
    } else if (keyword == "p" || keyword == "pp") {
      const int n = tokens.integer("polygon vertex count");
      if (n < 3) tokens.fail("a polygon needs at least 3 vertices, this one has " + std::to_string(n));
      b.add_polygon(tokens, keyword == "pp", n);
    } else {
      tokens.fail("unknown NFF record '" + keyword + "'");
    }
  }
  if (!have_view) throw SceneError(source_name, 0, "no viewpoint ('v' record)");

  b.scene.camera.fov_degrees = nff_angle_to_edge_fov(angle, std::min(resolution_x, resolution_y));
  b.scene.settings.width = resolution_x;
  b.scene.settings.height = resolution_y;
  // NFF leaves light intensity unspecified; the SPD documentation suggests 1/sqrt(N) each
  // for N lights, so that scenes with more lights are not washed out.
  const float intensity = b.light_positions.empty() ? 0.0f : 1.0f / std::sqrt(float(b.light_positions.size()));
  for (size_t i = 0; i < b.light_positions.size(); ++i)
    b.scene.point_lights.push_back({b.light_positions[i], b.light_colors[i] * intensity, false});
  if (!b.flat.indices.empty()) {
    b.flat.name = "polygons";
    b.scene.meshes.push_back(std::move(b.flat));
  }
  if (!b.smooth.indices.empty()) {
    b.smooth.name = "polygons with normals";
    b.scene.meshes.push_back(std::move(b.smooth));
  }
  if (b.report.skipped_degenerate > 0)
    spdlog::warn("{}: skipped {} degenerate primitives (zero area or radius)", source_name, b.report.skipped_degenerate);
  if (report) *report = b.report;
  b.scene.finalize();
  return std::move(b.scene);
}

Scene read_nff_file(const std::string& path, NffReadReport* report) {
  std::ifstream in(path);
  if (!in) throw SceneError(path, 0, "cannot open file");
  return read_nff(in, path, report);
}

}  // namespace durer
