#include "io/json_scene_reader.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <optional>
#include <sstream>

#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include "io/environment_image.h"
#include "io/gltf_reader.h"
#include "io/json_mesh_shapes.h"
#include "io/nff_reader.h"
#include "io/scene_error.h"
#include "io/scene_limits.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace durer {
namespace {

int line_of_offset(const std::string& text, size_t offset) {
  int line = 1;
  for (size_t i = 0; i < offset && i < text.size(); ++i)
    if (text[i] == '\n') ++line;
  return line;
}

// Reads values out of one JSON object, naming the path in every error.
class Reader {
 public:
  Reader(const std::string& source, std::string path) : source_(source), path_(std::move(path)) {}

  [[noreturn]] void fail(const std::string& key, const std::string& message) const {
    throw SceneError(source_, 0, path_ + (key.empty() ? "" : "." + key) + ": " + message);
  }

  // Runs `read`, which reads the file named at `key`: an error in that file then names this
  // one and the key too ("scene.json: scene.shapes[2].file: mesh.ply:5: ..."), as a compiler
  // names the including file. Errors this file's own checks raised pass unchanged.
  template <class Read>
  auto included(const std::string& key, Read&& read) const {
    try {
      return read();
    } catch (const SceneError& e) {
      if (e.file() == source_) throw;
      throw SceneError(source_, path_ + "." + key, e);
    } catch (const std::runtime_error& e) {
      fail(key, e.what());
    }
  }

  float real(const json& obj, const std::string& key, float fallback) const {
    if (!obj.contains(key)) return fallback;
    return real_value(obj.at(key), key);
  }
  float real_required(const json& obj, const std::string& key) const {
    if (!obj.contains(key)) fail(key, "missing");
    return real_value(obj.at(key), key);
  }
  float real_value(const json& v, const std::string& key) const { return float(double_value(v, key)); }
  int integer(const json& obj, const std::string& key, int fallback) const {
    if (!obj.contains(key)) return fallback;
    const json& v = obj.at(key);
    if (!v.is_number_integer()) fail(key, "expected an integer, found " + v.dump());
    // get<int>() would wrap silently: 4294967304 would become 8.
    const bool in_range = v.is_number_unsigned() ? v.get<uint64_t>() <= uint64_t(std::numeric_limits<int>::max())
                                                 : v.get<int64_t>() >= std::numeric_limits<int>::min() &&
                                                       v.get<int64_t>() <= std::numeric_limits<int>::max();
    if (!in_range) fail(key, "integer " + v.dump() + " is out of range");
    return v.get<int>();
  }
  Vec3 vec3(const json& obj, const std::string& key, const Vec3& fallback) const {
    if (!obj.contains(key)) return fallback;
    return vec3_value(obj.at(key), key);
  }
  Vec3 vec3_required(const json& obj, const std::string& key) const {
    if (!obj.contains(key)) fail(key, "missing");
    return vec3_value(obj.at(key), key);
  }
  Vec3 vec3_value(const json& v, const std::string& key) const {
    if (v.is_number()) return Vec3(real_value(v, key));  // a grey: one number for all three
    if (!v.is_array() || v.size() != 3) fail(key, "expected [x, y, z], found " + v.dump());
    return {real_value(v[0], key), real_value(v[1], key), real_value(v[2], key)};
  }
  // A position: its numbers in double, rounded to float in the scene's frame (Scene::file_origin).
  std::array<double, 3> file_point(const json& v, const std::string& key) const {
    if (!v.is_array() || v.size() != 3) fail(key, "expected [x, y, z], found " + v.dump());
    std::array<double, 3> p{};
    for (size_t i = 0; i < 3; ++i) p[i] = double_value(v[i], key);
    return p;
  }
  Vec3 point(const json& obj, const std::string& key, const Vec3& fallback, const Scene& scene) const {
    if (!obj.contains(key)) return fallback;
    const auto p = file_point(obj.at(key), key);
    return scene.from_file(p[0], p[1], p[2]);
  }
  Vec3 point_required(const json& obj, const std::string& key, const Scene& scene) const {
    if (!obj.contains(key)) fail(key, "missing");
    return point(obj, key, Vec3(0.0f), scene);
  }
  double double_value(const json& v, const std::string& key) const {
    if (!v.is_number()) fail(key, "expected a number, found " + v.dump());
    const double d = v.get<double>();
    if (!std::isfinite(d)) fail(key, "not a finite number");
    if (std::fabs(d) > kMaxSceneNumber) fail(key, v.dump() + " is out of range (beyond 1e17)");
    return d;
  }
  std::string string(const json& obj, const std::string& key, const std::string& fallback) const {
    if (!obj.contains(key)) return fallback;
    if (!obj.at(key).is_string()) fail(key, "expected a string");
    return obj.at(key).get<std::string>();
  }
  bool boolean(const json& obj, const std::string& key, bool fallback) const {
    if (!obj.contains(key)) return fallback;
    if (!obj.at(key).is_boolean()) fail(key, "expected true or false, found " + obj.at(key).dump());
    return obj.at(key).get<bool>();
  }
  Reader child(const std::string& name) const { return Reader(source_, path_ + "." + name); }
  Reader element(const std::string& name, size_t i) const {
    return Reader(source_, path_ + "." + name + "[" + std::to_string(i) + "]");
  }

 private:
  const std::string& source_;
  std::string path_;
};

// "dispersion": {"abbe": V_d} | {"sellmeier": "BK7"} | {"sellmeier": {"b": [..3], "c": [..3 µm²]}};
// "absorption": σ per unit length (a number or [r, g, b]), or "attenuation_color" with
// "attenuation_distance" (glTF KHR_materials_volume: σ = −ln(c) / d).
void read_dispersion_and_absorption(const Reader& r, const json& j, Material& m) {
  if (j.contains("dispersion")) {
    const json& d = j.at("dispersion");
    const Reader rd = r.child("dispersion");
    if (!d.is_object()) r.fail("dispersion", "expected {\"abbe\": V} or {\"sellmeier\": ...}");
    if (d.contains("abbe")) {
      m.dispersion.kind = Dispersion::Kind::Abbe;
      m.dispersion.abbe = rd.real_required(d, "abbe");
      if (!(m.dispersion.abbe > 0)) rd.fail("abbe", "must be positive");
    } else if (d.contains("sellmeier")) {
      const json& s = d.at("sellmeier");
      if (s.is_string()) {
        if (!builtin_sellmeier(s.get<std::string>(), m.dispersion))
          rd.fail("sellmeier", "unknown glass '" + s.get<std::string>() + "' (BK7, fused-silica, SF11)");
      } else if (s.is_object()) {
        const Reader rs = rd.child("sellmeier");
        const Vec3 b = rs.vec3_required(s, "b"), c = rs.vec3_required(s, "c");
        m.dispersion.kind = Dispersion::Kind::Sellmeier;
        m.dispersion.b[0] = b.x, m.dispersion.b[1] = b.y, m.dispersion.b[2] = b.z;
        m.dispersion.c[0] = c.x, m.dispersion.c[1] = c.y, m.dispersion.c[2] = c.z;
      } else {
        rd.fail("sellmeier", "expected a glass name or {\"b\": [...], \"c\": [...]}");
      }
      // The index RGB rendering uses: the glass's own at the d line, unless "ior" says otherwise.
      if (!j.contains("ior")) m.ior = float(m.dispersion.ior(kLineD, m.ior));
    } else {
      rd.fail("", "expected \"abbe\" or \"sellmeier\"");
    }
  }
  if (j.contains("absorption")) {
    m.absorption = r.vec3(j, "absorption", m.absorption);
    if (m.absorption.x < 0 || m.absorption.y < 0 || m.absorption.z < 0) r.fail("absorption", "must not be negative");
  } else if (j.contains("attenuation_color")) {
    const Rgb c = r.vec3(j, "attenuation_color", Rgb(1.0f));
    const float distance = r.real_required(j, "attenuation_distance");
    if (!(distance > 0)) r.fail("attenuation_distance", "must be positive");
    if (!(c.x > 0 && c.y > 0 && c.z > 0 && c.x <= 1 && c.y <= 1 && c.z <= 1))
      r.fail("attenuation_color", "components must be in (0, 1]");
    m.absorption = {-std::log(c.x) / distance, -std::log(c.y) / distance, -std::log(c.z) / distance};
  }
}

// Phong exponents at or above this are mirrors (renderer/material.cpp's limit).
constexpr float kMirrorExponent = 10000.0f;

// Walter et al. 2007 (§5.2): a GGX width α matches a Phong exponent of 2 / α² − 2. Whitted's
// glossy lobes use it for the microfacet materials; 0 (a mirror) below α = 1e-3.
float phong_exponent_of_alpha(float alpha) {
  if (alpha < 1e-3f) return 0.0f;
  const float n = 2.0f / (alpha * alpha) - 2.0f;
  return n >= kMirrorExponent ? 0.0f : std::max(n, 1e-3f);
}

// The microfacet width: "alpha" (GGX α, as Mitsuba 3's) or "roughness" (perceptual, α =
// roughness², as glTF and Blender's Principled BSDF), not both; each in [0, 1].
float read_microfacet_alpha(const Reader& r, const json& j) {
  if (j.contains("alpha") && j.contains("roughness")) r.fail("roughness", "give \"alpha\" or \"roughness\", not both");
  if (j.contains("roughness")) {
    const float roughness = r.real(j, "roughness", 0.0f);
    if (!(roughness >= 0 && roughness <= 1)) r.fail("roughness", "must be in [0, 1]");
    return roughness * roughness;
  }
  const float alpha = r.real(j, "alpha", 0.0f);
  if (!(alpha >= 0 && alpha <= 1)) r.fail("alpha", "must be in [0, 1]");
  return alpha;
}

Rgb read_reflectance(const Reader& r, const json& j, const std::string& key, Rgb fallback) {
  const Rgb c = r.vec3(j, key, fallback);
  if (c.x < 0 || c.y < 0 || c.z < 0) r.fail(key, "must not be negative");
  return c;
}

// Unknown parameters of a typed material are errors: a misspelt "roughnes" would otherwise
// render a mirror without a word.
void check_material_keys(const Reader& r, const json& j, const std::string& type,
                         std::initializer_list<const char*> allowed) {
  for (const auto& [key, value] : j.items()) {
    if (key == "type") continue;
    if (std::find_if(allowed.begin(), allowed.end(), [&](const char* a) { return key == a; }) != allowed.end()) continue;
    std::string list;
    for (const char* a : allowed) list += std::string(list.empty() ? "" : ", ") + a;
    r.fail(key, "unknown parameter of a " + type + " material (it takes " + list + ")");
  }
}

// The physically based materials: "type": "diffuse" | "conductor" | "dielectric" | "gltf"
// (docs/scene-formats.md). Their Phong fields are set too, as Whitted's recursion (mirror,
// refraction, glossy lobes) reads them; direct light is the BSDF's own in every integrator.
Material read_typed_material(const Reader& r, const json& j, const std::string& name, const std::string& type) {
  Material m;
  m.name = name;
  if (type == "diffuse") {
    check_material_keys(r, j, type, {"reflectance", "emission"});
    m.model = MaterialModel::Diffuse;
    m.color = read_reflectance(r, j, "reflectance", Rgb(0.5f));
    m.kd = 1;
  } else if (type == "conductor") {
    check_material_keys(r, j, type, {"alpha", "roughness", "eta", "k", "f0", "energy_compensation", "emission"});
    m.model = MaterialModel::Conductor;
    m.microfacet_alpha = read_microfacet_alpha(r, j);
    m.energy_compensation = r.boolean(j, "energy_compensation", false);
    if (j.contains("f0") && (j.contains("eta") || j.contains("k"))) r.fail("f0", "give \"f0\" or \"eta\" and \"k\", not both");
    Rgb f0(1.0f);
    if (j.contains("eta") || j.contains("k")) {
      m.complex_ior = true;
      m.conductor_eta = r.vec3_required(j, "eta");
      m.conductor_k = r.vec3(j, "k", Rgb(0.0f));
      for (int i = 0; i < 3; ++i) {
        if (!(m.conductor_eta[i] > 0)) r.fail("eta", "must be positive");
        if (m.conductor_k[i] < 0) r.fail("k", "must not be negative");
        const float n = m.conductor_eta[i], k = m.conductor_k[i];
        f0[i] = ((n - 1) * (n - 1) + k * k) / ((n + 1) * (n + 1) + k * k);
      }
    } else {
      f0 = read_reflectance(r, j, "f0", Rgb(1.0f));
      if (f0.x > 1 || f0.y > 1 || f0.z > 1) r.fail("f0", "components must be in [0, 1]");
    }
    m.specular_color = f0;
    m.kd = 0;
    m.ks = 1;
    m.glossy_exponent = phong_exponent_of_alpha(m.microfacet_alpha);
    m.shininess = m.glossy_exponent;
  } else if (type == "dielectric") {
    check_material_keys(r, j, type, {"ior", "alpha", "roughness", "thin", "transmission_color", "dispersion",
                                     "absorption", "attenuation_color", "attenuation_distance", "energy_compensation"});
    m.model = MaterialModel::Dielectric;
    m.ior = r.real(j, "ior", 1.5f);
    if (!(m.ior > 0)) r.fail("ior", "must be positive");
    m.microfacet_alpha = read_microfacet_alpha(r, j);
    m.thin_walled = r.boolean(j, "thin", false);
    m.energy_compensation = r.boolean(j, "energy_compensation", false);
    if (m.thin_walled && m.microfacet_alpha > 0) r.fail("thin", "a thin dielectric is smooth (alpha 0)");
    m.transmission_color = read_reflectance(r, j, "transmission_color", Rgb(1.0f));
    read_dispersion_and_absorption(r, j, m);
    m.kd = 0;
    m.transmittance = 1;
    m.transmission_glossy_exponent = phong_exponent_of_alpha(m.microfacet_alpha);
  } else if (type == "gltf") {
    check_material_keys(r, j, type, {"base_color", "metallic", "roughness", "ior", "transmission", "emission"});
    m.model = MaterialModel::Gltf;
    m.from_pbr = true;
    m.pbr.base_color = read_reflectance(r, j, "base_color", Rgb(1.0f));
    m.pbr.metallic = r.real(j, "metallic", 1.0f);
    m.pbr.roughness = r.real(j, "roughness", 1.0f);
    m.pbr.transmission = r.real(j, "transmission", 0.0f);
    if (!(m.pbr.metallic >= 0 && m.pbr.metallic <= 1)) r.fail("metallic", "must be in [0, 1]");
    if (!(m.pbr.roughness >= 0 && m.pbr.roughness <= 1)) r.fail("roughness", "must be in [0, 1]");
    if (!(m.pbr.transmission >= 0 && m.pbr.transmission <= 1)) r.fail("transmission", "must be in [0, 1]");
    pbr_to_phong(m.pbr, m);
    m.ior = r.real(j, "ior", 1.5f);
    if (!(m.ior >= 1)) r.fail("ior", "must be at least 1");
    m.thin_walled = true;
  } else {
    r.fail("type", "unknown material type '" + type + "' (diffuse, conductor, dielectric, gltf, phong)");
  }
  m.emission = read_reflectance(r, j, "emission", m.emission);
  return m;
}

Material read_material(const Reader& r, const json& j, const std::string& name) {
  if (!j.is_object()) r.fail("", "a material is an object");
  const std::string type = r.string(j, "type", "phong");
  if (type != "phong") return read_typed_material(r, j, name, type);
  Material m;
  m.model = MaterialModel::Phong;
  m.name = name;
  m.color = r.vec3(j, "color", m.color);
  m.kd = r.real(j, "kd", m.kd);
  m.ks = r.real(j, "ks", m.ks);
  m.shininess = r.real(j, "shininess", m.shininess);
  m.transmittance = r.real(j, "transmittance", m.transmittance);
  m.ior = r.real(j, "ior", m.ior);
  m.specular_color = r.vec3(j, "specular_color", m.specular_color);
  m.glossy_exponent = r.real(j, "glossy_exponent", m.glossy_exponent);
  m.glossy_samples = r.integer(j, "glossy_samples", m.glossy_samples);
  m.emission = r.vec3(j, "emission", m.emission);
  read_dispersion_and_absorption(r, j, m);
  if (m.glossy_exponent < 0) r.fail("glossy_exponent", "must not be negative");
  if (m.glossy_samples < 1) r.fail("glossy_samples", "must be at least 1");
  if (m.ior <= 0) r.fail("ior", "must be positive");
  if (m.kd < 0 || m.ks < 0 || m.transmittance < 0 || m.shininess < 0) r.fail("", "negative material weight");
  return m;
}

// "rotation": world <- environment, as three rows [[..], [..], [..]], nine numbers row by row,
// or {"axis": [x, y, z], "angle": degrees} (right-handed about the axis).
Affine3 read_environment_rotation(const Reader& r, const json& v) {
  Affine3 a;
  if (v.is_object()) {
    for (const auto& [key, value] : v.items())
      if (key != "axis" && key != "angle") r.fail("rotation." + key, "unknown key (axis, angle)");
    Vec3 axis = r.vec3_required(v, "axis");
    if (!(length(axis) > 0)) r.fail("rotation.axis", "must not be zero");
    axis = normalize(axis);
    const double half = r.real_required(v, "angle") * M_PI / 360.0;
    const float s = float(std::sin(half));
    return Affine3::rotation(axis.x * s, axis.y * s, axis.z * s, float(std::cos(half)));
  }
  const char* expected = "expected [[r00, r01, r02], [r10, r11, r12], [r20, r21, r22]], nine numbers or "
                         "{\"axis\": [x, y, z], \"angle\": degrees}";
  if (!v.is_array()) r.fail("rotation", expected);
  if (v.size() == 9) {
    for (int i = 0; i < 9; ++i) a.m[i / 3][i % 3] = r.real_value(v[size_t(i)], "rotation");
  } else if (v.size() == 3) {
    for (int i = 0; i < 3; ++i) {
      const Vec3 row = r.vec3_value(v[size_t(i)], "rotation");
      a.m[i][0] = row.x, a.m[i][1] = row.y, a.m[i][2] = row.z;
    }
  } else {
    r.fail("rotation", expected);
  }
  // A rotation: orthonormal rows and determinant +1, within what six printed digits allow.
  float worst = std::fabs(a.determinant() - 1.0f);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      const float d = a.m[i][0] * a.m[j][0] + a.m[i][1] * a.m[j][1] + a.m[i][2] * a.m[j][2];
      worst = std::max(worst, std::fabs(d - (i == j ? 1.0f : 0.0f)));
    }
  if (!(worst <= 1e-3f)) r.fail("rotation", "is not a rotation (orthonormal rows, determinant 1)");
  return a;
}

// "environment": {"file": "sky.exr", "intensity": 1, "rotation": ..} | {"color": [r, g, b], ..}
// | [r, g, b]: the light from infinitely far (renderer/environment.h). The file is found
// relative to the scene file.
Environment read_environment(const Reader& top, const json& e, const fs::path& base, Scene& scene) {
  Environment env;
  if (e.is_array() || e.is_number()) {
    env.constant = top.vec3_value(e, "environment");
    if (env.constant.x < 0 || env.constant.y < 0 || env.constant.z < 0) top.fail("environment", "must not be negative");
    return env;
  }
  if (!e.is_object())
    top.fail("environment", "expected {\"file\": \"sky.exr\"}, {\"color\": [r, g, b]} or [r, g, b]");
  const Reader r = top.child("environment");
  for (const auto& [key, value] : e.items())
    if (key != "file" && key != "color" && key != "intensity" && key != "rotation")
      r.fail(key, "unknown key (file, color, intensity, rotation)");
  if (e.contains("file") && e.contains("color")) r.fail("color", "an environment is a file or a color, not both");
  if (!e.contains("file") && !e.contains("color")) r.fail("", "needs a \"file\" or a \"color\"");
  env.intensity = r.real(e, "intensity", env.intensity);
  if (!(env.intensity >= 0)) r.fail("intensity", "must not be negative");
  if (e.contains("rotation")) env.to_world = read_environment_rotation(r, e.at("rotation"));
  if (e.contains("color")) {
    env.constant = r.vec3(e, "color", env.constant);
    if (env.constant.x < 0 || env.constant.y < 0 || env.constant.z < 0) r.fail("color", "must not be negative");
    return env;
  }
  const std::string file = r.string(e, "file", "");
  if (file.empty()) r.fail("file", "is empty");
  const fs::path path = base / file;
  scene.input_files.push_back(path.lexically_normal().string());
  r.included("file", [&] { read_environment_image(path.string(), env); });
  return env;
}

// A placement of an "instances" entry: the linear part (scale, then rotation) in float, the
// translation in double so that it can be moved into the scene's frame exactly once.
struct Placement {
  Affine3 linear;
  std::array<double, 3> translation{0, 0, 0};
};

// {"translate": [x, y, z], "rotate": {"axis": [..], "angle": degrees}, "scale": s | [sx, sy, sz]}
// (applied scale first, translation last, as Mitsuba's and pbrt's transform lists compose),
// or {"matrix": [12 or 16 numbers, row by row]} (the last row 0 0 0 1).
Placement read_placement(const Reader& r, const json& t, bool translate_allowed) {
  if (!t.is_object()) r.fail("", "a transform is an object");
  Placement p;
  if (t.contains("matrix")) {
    for (const auto& [key, value] : t.items())
      if (key != "matrix") r.fail(key, "give \"matrix\" or translate/rotate/scale, not both");
    const json& m = t.at("matrix");
    if (!m.is_array() || (m.size() != 12 && m.size() != 16)) r.fail("matrix", "expected 12 or 16 numbers, row by row");
    if (m.size() == 16)
      for (size_t c = 0; c < 4; ++c)
        if (r.double_value(m[12 + c], "matrix") != (c == 3 ? 1.0 : 0.0)) r.fail("matrix", "the last row must be 0 0 0 1");
    for (int row = 0; row < 3; ++row) {
      for (int c = 0; c < 3; ++c) p.linear.m[row][c] = r.real_value(m[size_t(4 * row + c)], "matrix");
      p.translation[size_t(row)] = r.double_value(m[size_t(4 * row + 3)], "matrix");
    }
  } else {
    for (const auto& [key, value] : t.items())
      if (!(key == "rotate" || key == "scale" || (translate_allowed && key == "translate")))
        r.fail(key, translate_allowed ? "unknown key (translate, rotate, scale, matrix)"
                                      : "unknown key (rotate, scale; the grid gives the translation)");
    Vec3 scale(1.0f);
    if (t.contains("scale")) {
      scale = r.vec3(t, "scale", scale);
      if (scale.x == 0 || scale.y == 0 || scale.z == 0) r.fail("scale", "must not be zero");
    }
    const Affine3 rotate = t.contains("rotate") ? read_environment_rotation(r.child("rotate"), t.at("rotate")) : Affine3();
    p.linear = rotate * Affine3::scaling(scale);
    if (t.contains("translate")) p.translation = r.file_point(t.at("translate"), "translate");
  }
  const Affine3 inv = p.linear.inverse();
  for (int row = 0; row < 3; ++row)
    for (int c = 0; c < 3; ++c)
      if (!std::isfinite(inv.m[row][c])) r.fail(t.contains("matrix") ? "matrix" : "scale", "the transform is singular");
  return p;
}

// "instances": [{"shape": {a mesh shape}, "transforms": [...]} | {"shape": ..., "grid":
// {"count": [nx, ny, nz], "spacing": [dx, dy, dz], "origin": [x, y, z], "rotate", "scale"}}]:
// the shape's meshes are built once and placed by each transform as a MeshInstance, which
// Embree traces through one BVH per mesh under a two-level hierarchy (docs/scene-formats.md).
template <typename AddShape>
void read_instances(const Reader& top, const json& list, Scene& scene, const AddShape& add_shape) {
  if (!list.is_array()) top.fail("instances", "expected an array");
  for (size_t i = 0; i < list.size(); ++i) {
    const Reader r = top.element("instances", i);
    const json& e = list[i];
    if (!e.is_object()) r.fail("", "an instance entry is an object");
    for (const auto& [key, value] : e.items())
      if (key != "shape" && key != "transforms" && key != "grid") r.fail(key, "unknown key (shape, transforms, grid)");
    if (!e.contains("shape")) r.fail("shape", "missing");
    if (e.contains("transforms") == e.contains("grid")) r.fail("transforms", "give \"transforms\" or \"grid\", one of them");
    const json& shape = e.at("shape");
    if (!shape.is_object() || shape.value("type", "") != "mesh")
      r.child("shape").fail("type", "instances place mesh shapes (\"type\": \"mesh\")");

    std::vector<Placement> placements;
    if (e.contains("transforms")) {
      const json& ts = e.at("transforms");
      if (!ts.is_array() || ts.empty()) r.fail("transforms", "expected a non-empty array");
      for (size_t k = 0; k < ts.size(); ++k) placements.push_back(read_placement(r.element("transforms", k), ts[k], true));
    } else {
      const Reader g = r.child("grid");
      const json& grid = e.at("grid");
      if (!grid.is_object()) r.fail("grid", "expected {\"count\": [nx, ny, nz], \"spacing\": [dx, dy, dz]}");
      json rest = json::object();
      for (const auto& [key, value] : grid.items())
        if (key == "rotate" || key == "scale") rest[key] = value;
        else if (key != "count" && key != "spacing" && key != "origin")
          g.fail(key, "unknown key (count, spacing, origin, rotate, scale)");
      if (!grid.contains("count")) g.fail("count", "missing");
      const json& count = grid.at("count");
      if (!count.is_array() || count.size() != 3) g.fail("count", "expected [nx, ny, nz]");
      int64_t n[3], total = 1;
      for (size_t a = 0; a < 3; ++a) {
        if (!count[a].is_number_integer() || count[a].get<int64_t>() < 1 || count[a].get<int64_t>() > 1000000)
          g.fail("count", "expected positive integers, found " + count.dump());
        n[a] = count[a].get<int64_t>();
        total *= n[a];
        if (total > kMaxInstances) g.fail("count", "more than " + std::to_string(kMaxInstances) + " instances");
      }
      const Vec3 spacing = g.vec3_required(grid, "spacing");
      const std::array<double, 3> origin = grid.contains("origin") ? g.file_point(grid.at("origin"), "origin")
                                                                   : std::array<double, 3>{0, 0, 0};
      const Placement base = read_placement(g, rest, false);
      for (int64_t z = 0; z < n[2]; ++z)
        for (int64_t y = 0; y < n[1]; ++y)
          for (int64_t x = 0; x < n[0]; ++x) {
            Placement p = base;
            p.translation = {origin[0] + double(x) * spacing.x, origin[1] + double(y) * spacing.y,
                             origin[2] + double(z) * spacing.z};
            placements.push_back(p);
          }
    }
    if (placements.size() > size_t(kMaxInstances))
      r.fail("transforms", "more than " + std::to_string(kMaxInstances) + " instances");

    // The shape in object space: read with the scene's frame at the file's origin, so that
    // its positions are the file's own, and each placement moved into the frame instead.
    const std::array<double, 3> frame = scene.file_origin;
    const size_t first_mesh = scene.meshes.size(), first_instance = scene.instances.size();
    scene.file_origin = {0, 0, 0};
    try {
      add_shape(r.child("shape"), shape, "scene.instances[" + std::to_string(i) + "].shape", i);
    } catch (...) {
      scene.file_origin = frame;
      throw;
    }
    scene.file_origin = frame;
    // A glTF file may bring instances of its own: each is placed again by every placement.
    std::vector<MeshInstance> own(scene.instances.begin() + std::ptrdiff_t(first_instance), scene.instances.end());
    scene.instances.resize(first_instance);
    std::vector<bool> placed_by_file(scene.meshes.size(), false);
    for (const MeshInstance& m : own) placed_by_file[m.mesh] = true;
    scene.instances.reserve(scene.instances.size() + placements.size() * (own.size() + scene.meshes.size() - first_mesh));
    for (const Placement& p : placements) {
      Affine3 to_frame = p.linear;
      for (int row = 0; row < 3; ++row) to_frame.m[row][3] = float(p.translation[size_t(row)] - frame[size_t(row)]);
      for (uint32_t m = uint32_t(first_mesh); m < scene.meshes.size(); ++m)
        if (!placed_by_file[m]) scene.instances.push_back({m, to_frame});
      for (const MeshInstance& m : own) scene.instances.push_back({m.mesh, to_frame * m.object_to_world});
    }
  }
}

}  // namespace

Scene read_json_scene(const std::string& text, const std::string& source) {
  json root;
  try {
    root = json::parse(text);
  } catch (const json::parse_error& e) {
    // e.byte is the 1-based index of the last character read: the error is on that one's line
    // (an unterminated string ends at the line feed that ends its line, not on the next line).
    throw SceneError(source, line_of_offset(text, e.byte > 0 ? e.byte - 1 : 0),
                     std::string("JSON syntax error: ") + e.what());
  } catch (const json::exception& e) {
    // A number too large for a double (nlohmann's out_of_range 406) carries no position.
    throw SceneError(source, 0, std::string("JSON: ") + e.what());
  }
  if (!root.is_object()) throw SceneError(source, 1, "a scene is a JSON object");
  // A misspelt section ("objects" for "shapes") would otherwise be dropped without a word,
  // leaving an empty scene that renders as the background.
  static const char* const kSections[] = {"include_nff", "include_gltf", "subdivision", "camera", "render",
                                          "background", "environment", "materials", "lights", "shapes",
                                          "instances"};
  for (const auto& [key, value] : root.items()) {
    if (std::find(std::begin(kSections), std::end(kSections), key) != std::end(kSections)) continue;
    // The schema an editor checks the file against (docs/scene.schema.json): for other tools.
    if (key == "$schema") continue;
    const size_t at = text.find("\"" + key + "\"");
    spdlog::warn("{}:{}: unknown top-level key '{}' ignored (sections: include_nff, include_gltf, subdivision, "
                 "camera, render, background, environment, materials, lights, shapes, instances)",
                 source, line_of_offset(text, at == std::string::npos ? 0 : at), key);
  }
  const fs::path base = fs::path(source).parent_path();
  Reader top(source, "scene");
  Scene scene;
  scene.source = source;

  // Geometry from an NFF file comes first, so the JSON can add to it and override its view.
  if (root.contains("include_nff")) {
    const std::string file = top.string(root, "include_nff", "");
    scene = top.included("include_nff", [&] { return read_nff_file((base / file).string()); });
    scene.source = source;
    scene.input_files.push_back((base / file).lexically_normal().string());
  }
  // A glTF file likewise: its geometry, materials, camera and lights.
  if (root.contains("include_gltf")) {
    if (root.contains("include_nff")) top.fail("include_gltf", "a scene includes one NFF or one glTF file, not both");
    const std::string file = top.string(root, "include_gltf", "");
    scene = top.included("include_gltf", [&] { return read_gltf_file((base / file).string()); });
    scene.source = source;
    // A glTF file without lights gets the default environment (io/scene_loader.h), unless
    // this scene says itself what lights it or what a ray that misses sees. Its three-light
    // rig (set exactly where default_environment_up is) stands in for lights the file lacks:
    // a "lights" list replaces it, so that "lights": [] leaves the scene to its environment.
    if (root.contains("lights") && scene.default_environment_up) scene.point_lights.clear();
    if (root.contains("lights") || root.contains("environment") || root.contains("background"))
      scene.default_environment_up.reset();
  }
  const size_t included_meshes = scene.meshes.size();
  // The scene-level "subdivision": for included glTF meshes and mesh shapes without their own.
  const SubdivisionRequest scene_subdivision = read_subdivision_request(root, source, "scene");

  // Camera-relative positions: an included NFF scene is in the frame of its own viewpoint
  // already, and the JSON's positions join it there; otherwise the frame is the JSON camera's
  // position. A glTF include keeps its file's coordinates.
  if (!root.contains("include_nff") && !root.contains("include_gltf") && root.contains("camera") &&
      root.at("camera").is_object() && root.at("camera").contains("from"))
    scene.file_origin = top.child("camera").file_point(root.at("camera").at("from"), "from");
  std::map<std::string, uint32_t> material_ids;
  if (root.contains("materials")) {
    const json& mats = root.at("materials");
    if (!mats.is_object()) top.fail("materials", "expected an object of named materials");
    for (const auto& [name, value] : mats.items()) {
      material_ids[name] = uint32_t(scene.materials.size());
      scene.materials.push_back(read_material(top.child("materials." + name), value, name));
    }
  }
  auto material_of = [&](const Reader& r, const json& j) -> uint32_t {
    const std::string name = r.string(j, "material", "");
    if (name.empty()) {
      // A shape without a material is plain white diffuse, not whichever material sorts first.
      auto it = material_ids.find("default");
      if (it != material_ids.end()) return it->second;
      Material plain;
      plain.model = MaterialModel::Phong;
      plain.name = "default";
      material_ids["default"] = uint32_t(scene.materials.size());
      scene.materials.push_back(plain);
      return material_ids["default"];
    }
    auto it = material_ids.find(name);
    if (it == material_ids.end()) r.fail("material", "unknown material '" + name + "'");
    return it->second;
  };

  if (root.contains("camera")) {
    const json& c = root.at("camera");
    const Reader r = top.child("camera");
    // Its keys are read with defaults: a camera that is no object would go unread without a word.
    if (!c.is_object()) top.fail("camera", "expected an object");
    // The defaults are positions of the file; an included NFF's view is in the scene's frame.
    const bool included_view = root.contains("include_nff");
    scene.camera.from =
        r.point(c, "from", included_view ? scene.camera.from : scene.from_file(scene.camera.from), scene);
    scene.camera.at = r.point(c, "at", included_view ? scene.camera.at : scene.from_file(scene.camera.at), scene);
    scene.camera.up = r.vec3(c, "up", scene.camera.up);
    scene.camera.fov_degrees = r.real(c, "fov", scene.camera.fov_degrees);
    scene.camera.hither = r.real(c, "hither", scene.camera.hither);
    const std::string projection = r.string(c, "projection", "perspective");
    if (projection == "perspective") scene.camera.projection = Projection::Perspective;
    else if (projection == "fisheye") scene.camera.projection = Projection::Fisheye;
    else if (projection == "equirectangular") scene.camera.projection = Projection::Equirectangular;
    else if (projection == "dome") scene.camera.projection = Projection::Dome;
    else r.fail("projection", "unknown projection '" + projection + "' (perspective, fisheye, equirectangular, dome)");
    scene.camera.aperture_radius = r.real(c, "aperture_radius", scene.camera.aperture_radius);
    scene.camera.focal_distance = r.real(c, "focal_distance", scene.camera.focal_distance);
    scene.camera.dome_tilt_degrees = r.real(c, "dome_tilt", scene.camera.dome_tilt_degrees);
    // The camera's own range (renderer/camera.cpp's camera_error), so that a scene read renders.
    const float max_fov = scene.camera.projection == Projection::Perspective ? 179.0f : 360.0f;
    if (!(scene.camera.fov_degrees > 0 && scene.camera.fov_degrees <= max_fov))
      r.fail("fov", "out of range for this projection ((0, 179] degrees perspective, (0, 360] the others)");
    if (!(scene.camera.hither >= 0)) r.fail("hither", "must not be negative");
    if (scene.camera.aperture_radius < 0) r.fail("aperture_radius", "must not be negative");
    if (!(scene.camera.focal_distance > 0)) r.fail("focal_distance", "must be positive");
    // A camera without a view direction or an up vector off it gives NaN rays.
    if (!(length(scene.camera.at - scene.camera.from) > 0)) r.fail("at", "coincides with 'from'");
    if (!(length(cross(scene.camera.at - scene.camera.from, scene.camera.up)) > 0))
      r.fail("up", "is zero or parallel to the view direction");
  }
  if (root.contains("render")) {
    const json& s = root.at("render");
    const Reader r = top.child("render");
    if (!s.is_object()) top.fail("render", "expected an object");
    RenderSettings& rs = scene.settings;
    rs.width = r.integer(s, "width", rs.width);
    rs.height = r.integer(s, "height", rs.height);
    rs.samples_per_pixel = r.integer(s, "spp", rs.samples_per_pixel);
    rs.max_depth = r.integer(s, "max_depth", rs.max_depth);
    rs.min_contribution = r.real(s, "min_contribution", rs.min_contribution);
    rs.seed = uint64_t(r.integer(s, "seed", int(rs.seed)));
    auto choice = [&](const char* key, auto parse, auto& field, const char* allowed) {
      if (!s.contains(key)) return;
      const std::string name = r.string(s, key, "");
      if (!parse(name, field)) r.fail(key, "unknown value '" + name + "' (" + allowed + ")");
    };
    choice("integrator", parse_integrator, rs.integrator, "whitted, path");
    choice("pixel_sampling", parse_pixel_sampling, rs.pixel_sampling, "uniform, adaptive-contrast, adaptive-variance");
    choice("pixel_pattern", parse_sample_pattern, rs.pixel_pattern, "regular, random, stratified, sobol");
    choice("light_sampling", parse_sample_pattern, rs.light_pattern, "regular, random, stratified");
    choice("variance_criterion", parse_variance_criterion, rs.variance_criterion, "neyman, neyman-cost, relative");
    choice("contrast_metric", parse_contrast_metric, rs.contrast_metric, "max, sum");
    choice("filter", parse_reconstruction_filter, rs.filter, "box, gaussian");
    choice("spectral", parse_spectral_mode, rs.spectral, "auto, on, off");
    rs.adaptive_penumbra = r.boolean(s, "adaptive_penumbra", rs.adaptive_penumbra);
    rs.adaptive_penumbra_level = r.integer(s, "adaptive_penumbra_level", rs.adaptive_penumbra_level);
    rs.exact_lit_subgrids = r.boolean(s, "exact_lit_subgrids", rs.exact_lit_subgrids);
    rs.light_samples = r.integer(s, "light_samples", rs.light_samples);
    rs.contrast_threshold = r.real(s, "contrast_threshold", rs.contrast_threshold);
    rs.contrast_max_depth = r.integer(s, "contrast_max_depth", rs.contrast_max_depth);
    rs.contrast_gamma = r.real(s, "contrast_gamma", rs.contrast_gamma);
    rs.variance_threshold = r.real(s, "variance_threshold", rs.variance_threshold);
    rs.variance_min_samples = r.integer(s, "variance_min_samples", rs.variance_min_samples);
    if (s.contains("crop")) {
      const json& c = s.at("crop");
      if (!c.is_array() || c.size() != 4 || !std::all_of(c.begin(), c.end(), [](const json& v) { return v.is_number_integer(); }))
        r.fail("crop", "must be [x, y, width, height] in pixels");
      rs.crop = CropWindow{c[0].get<int>(), c[1].get<int>(), c[2].get<int>(), c[3].get<int>()};
    }
    // The rules every source shares (renderer/render_settings.h), reported at their key.
    try {
      validate_render_settings(rs);
    } catch (const SettingError& e) {
      r.fail(e.key(), e.message());
    }
  }
  scene.background = top.vec3(root, "background", scene.background);
  if (root.contains("environment")) scene.environment = read_environment(top, root.at("environment"), base, scene);

  if (root.contains("lights")) {
    const json& lights = root.at("lights");
    if (!lights.is_array()) top.fail("lights", "expected an array");
    for (size_t i = 0; i < lights.size(); ++i) {
      const Reader r = top.element("lights", i);
      const json& l = lights[i];
      const std::string type = r.string(l, "type", "point");
      if (type == "quad" || type == "disk" || type == "sphere") {
        AreaLight a;
        a.radiance = r.vec3(l, "radiance", Rgb(1.0f));
        a.samples = r.integer(l, "samples", a.samples);
        a.two_sided = r.boolean(l, "two_sided", false);
        if (a.samples < 1 || a.samples > 1024) r.fail("samples", "must be in [1, 1024]");
        if (type == "quad") {
          a.shape = AreaLight::Shape::Quad;
          a.center = r.point_required(l, "corner", scene);
          a.edge_u = r.vec3_required(l, "edge_u");
          a.edge_v = r.vec3_required(l, "edge_v");
          if (!(length(cross(a.edge_u, a.edge_v)) > 0)) r.fail("edge_v", "the quad has no area");
          a.normal = normalize(cross(a.edge_u, a.edge_v));
        } else {
          a.shape = type == "disk" ? AreaLight::Shape::Disk : AreaLight::Shape::Sphere;
          a.center = r.point_required(l, "center", scene);
          a.radius = r.real_required(l, "radius");
          if (!(a.radius > 0)) r.fail("radius", "must be positive");
          if (type == "disk") {
            a.normal = r.vec3(l, "normal", Vec3(0, 0, -1));
            if (!(length(a.normal) > 0)) r.fail("normal", "must not be zero");
            a.normal = normalize(a.normal);
          }
        }
        scene.area_lights.push_back(a);
        continue;
      }
      if (type != "point" && type != "spot" && type != "directional")
        r.fail("type", "unknown light type '" + type + "' (point, spot, directional, quad, disk, sphere)");
      PointLight p;
      p.intensity = r.vec3(l, "intensity", Rgb(1.0f));
      if (type == "directional") {
        p.directional = true;
        p.direction = r.vec3_required(l, "direction");
        if (!(length(p.direction) > 0)) r.fail("direction", "must not be zero");
        p.direction = normalize(p.direction);
      } else {
        p.position = r.point_required(l, "position", scene);
        p.falloff = r.boolean(l, "falloff", type == "spot");
      }
      if (type == "spot") {
        p.spot_direction = r.vec3_required(l, "direction");
        if (!(length(p.spot_direction) > 0)) r.fail("direction", "must not be zero");
        p.spot_direction = normalize(p.spot_direction);
        const double outer = r.real(l, "outer_angle", 45.0), inner = r.real(l, "inner_angle", 0.0);
        if (!(outer > 0 && outer <= 90)) r.fail("outer_angle", "must be in (0, 90] degrees");
        if (!(inner >= 0 && inner < outer)) r.fail("inner_angle", "must be in [0, outer_angle) degrees");
        p.cos_inner = float(std::cos(inner * M_PI / 180.0));
        p.cos_outer = float(std::cos(outer * M_PI / 180.0));
      }
      scene.point_lights.push_back(p);
    }
  }

  // One shape of "shapes" (or the mesh of an "instances" entry), at JSON path `where`.
  const auto add_shape = [&](const Reader& r, const json& s, const std::string& where, size_t i) {
    if (!s.is_object()) r.fail("", "a shape is an object");
    const std::string type = r.string(s, "type", "");
    if (type == "sphere") {
      Sphere sp;
      sp.center = r.point_required(s, "center", scene);
      sp.radius = r.real_required(s, "radius");
      if (!(sp.radius > 0)) r.fail("radius", "must be positive");
      sp.material = material_of(r, s);
      sp.velocity = r.vec3(s, "velocity", Vec3(0.0f));  // motion blur: displacement over the shutter
      scene.spheres.push_back(sp);
    } else if (type == "cone" || type == "cylinder") {
      Cone c;
      c.base = r.point_required(s, "base", scene);
      c.apex = r.point_required(s, "apex", scene);
      c.base_radius = r.real_required(s, type == "cone" ? "base_radius" : "radius");
      c.apex_radius = type == "cone" ? r.real_required(s, "apex_radius") : c.base_radius;
      if (c.base_radius < 0 || c.apex_radius < 0) r.fail("", "radii must not be negative");
      if (length(c.apex - c.base) == 0) r.fail("apex", "coincides with base");
      c.material = material_of(r, s);
      scene.cones.push_back(c);
    } else if (type == "mesh" && s.contains("file")) {
      SubdivisionRequest subdivision = read_subdivision_request(s, source, where);
      if (!subdivision.present) subdivision = scene_subdivision;
      std::optional<uint32_t> material;
      if (s.contains("material")) material = material_of(r, s);
      scene.input_files.push_back((base / r.string(s, "file", "")).lexically_normal().string());
      r.included("file", [&] {
        add_mesh_file(scene, (base / r.string(s, "file", "")).string(), material, subdivision,
                      [&] { return material_of(r, json::object()); }, source);
      });
    } else if (type == "mesh") {
      TriangleMesh mesh;
      mesh.name = r.string(s, "name", "mesh" + std::to_string(i));
      if (!s.contains("positions")) r.fail("positions", "missing");
      const json& pos = s.at("positions");
      if (!pos.is_array() || pos.size() % 3 != 0) r.fail("positions", "expected a flat array of x y z triples");
      for (size_t k = 0; k < pos.size(); k += 3)
        mesh.positions.push_back(scene.from_file(r.double_value(pos[k], "positions"),
                                                 r.double_value(pos[k + 1], "positions"),
                                                 r.double_value(pos[k + 2], "positions")));
      // Motion blur: the whole mesh displaced by "velocity" over the shutter.
      const Vec3 velocity = r.vec3(s, "velocity", Vec3(0.0f));
      if (velocity != Vec3(0.0f))
        for (const Vec3& p : mesh.positions) mesh.positions_end.push_back(p + velocity);
      if (!s.contains("indices")) r.fail("indices", "missing");
      const json& idx = s.at("indices");
      if (!idx.is_array() || idx.size() % 3 != 0) r.fail("indices", "expected a flat array of index triples");
      for (const json& v : idx) {
        if (!v.is_number_unsigned() || v.get<uint64_t>() >= mesh.positions.size())
          r.fail("indices", "index " + v.dump() + " is not a vertex of this mesh");
        mesh.indices.push_back(v.get<uint32_t>());
      }
      if (s.contains("normals")) {
        const json& nrm = s.at("normals");
        if (!nrm.is_array() || nrm.size() != pos.size()) r.fail("normals", "expected one normal per vertex");
        for (size_t k = 0; k < nrm.size(); k += 3) {
          const Vec3 n(r.real_value(nrm[k], "normals"), r.real_value(nrm[k + 1], "normals"),
                       r.real_value(nrm[k + 2], "normals"));
          if (!(length(n) > 0)) r.fail("normals", "normal " + std::to_string(k / 3) + " has zero length");
          mesh.normals.push_back(normalize(n));
        }
      }
      // Zero-area triangles are never hit and have no normal: drop them, as the NFF reader does.
      size_t kept = 0;
      for (size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
        const Vec3& p0 = mesh.positions[mesh.indices[t]];
        const Vec3 e1 = mesh.positions[mesh.indices[t + 1]] - p0, e2 = mesh.positions[mesh.indices[t + 2]] - p0;
        if (!(length_squared(cross(e1, e2)) > 0)) continue;
        for (int c = 0; c < 3; ++c) mesh.indices[kept++] = mesh.indices[t + c];
      }
      if (kept < mesh.indices.size())
        spdlog::warn("{}: {}: skipped {} zero-area triangles", source, mesh.name, (mesh.indices.size() - kept) / 3);
      mesh.indices.resize(kept);
      mesh.material = material_of(r, s);
      SubdivisionRequest subdivision = read_subdivision_request(s, source, where);
      if (!subdivision.present) subdivision = scene_subdivision;
      if (subdivision.present) {
        PolygonMesh polygons = polygon_mesh_from(mesh);
        polygons.name = mesh.name;
        mesh = finish_mesh(std::move(polygons), subdivision, mesh.material, scene, source);
      }
      scene.meshes.push_back(std::move(mesh));
    } else {
      r.fail("type", "unknown shape type '" + type + "' (sphere, cone, cylinder, mesh)");
    }
  };
  if (root.contains("shapes")) {
    const json& shapes = root.at("shapes");
    if (!shapes.is_array()) top.fail("shapes", "expected an array");
    for (size_t i = 0; i < shapes.size(); ++i)
      add_shape(top.element("shapes", i), shapes[i], "scene.shapes[" + std::to_string(i) + "]", i);
  }
  if (root.contains("instances")) read_instances(top, root.at("instances"), scene, add_shape);
  subdivide_meshes(scene, 0, included_meshes, scene_subdivision, source);
  if (scene.materials.empty()) {
    Material plain;
    plain.model = MaterialModel::Phong;
    scene.materials.push_back(plain);
  }
  scene.finalize();
  return scene;
}

Scene read_json_scene_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw SceneError(path, 0, "cannot open file");
  std::stringstream ss;
  ss << in.rdbuf();
  return read_json_scene(ss.str(), path);
}

}  // namespace durer
