#include "io/obj_reader.h"

#include <algorithm>
#include <filesystem>
#include <unordered_map>

#include <spdlog/spdlog.h>
#include <tiny_obj_loader.h>

#include "io/scene_error.h"

namespace fs = std::filesystem;

namespace durer {
namespace {

Material material_from_mtl(const tinyobj::material_t& m) {
  Material out;
  out.model = MaterialModel::Phong;  // MTL's Kd is an albedo, in physical units
  out.name = m.name;
  out.color = {m.diffuse[0], m.diffuse[1], m.diffuse[2]};
  out.kd = 1.0f;
  const float ks = std::max({m.specular[0], m.specular[1], m.specular[2]});
  if (ks > 0) {
    out.ks = ks;
    out.specular_color = {m.specular[0] / ks, m.specular[1] / ks, m.specular[2] / ks};
  }
  out.shininess = std::max(0.0f, float(m.shininess));
  // d (dissolve) < 1 is how OBJ says "see-through"; durer takes it as a dielectric.
  if (m.dissolve < 1.0f) out.transmittance = std::clamp(1.0f - float(m.dissolve), 0.0f, 1.0f);
  if (m.ior > 0) out.ior = float(m.ior);
  return out;
}

struct CornerKey {
  int v, n, t;
  bool operator==(const CornerKey& o) const { return v == o.v && n == o.n && t == o.t; }
};
struct CornerHash {
  size_t operator()(const CornerKey& k) const {
    return (size_t(uint32_t(k.v)) * 0x9E3779B97F4A7C15ull) ^ (size_t(uint32_t(k.n)) * 0xC2B2AE3D27D4EB4Full) ^
           size_t(uint32_t(k.t));
  }
};

}  // namespace

namespace {

ObjModel model_from_reader(const tinyobj::ObjReader& reader, const std::string& path, bool positions_only);

void report_parse(const tinyobj::ObjReader& reader, bool ok, const std::string& path) {
  if (!ok) {
    std::string error = reader.Error();
    while (!error.empty() && error.back() == '\n') error.pop_back();
    throw SceneError(path, 0, "OBJ: " + (error.empty() ? std::string("cannot read the file") : error));
  }
  if (!reader.Warning().empty()) {
    std::string warning = reader.Warning();
    while (!warning.empty() && warning.back() == '\n') warning.pop_back();
    spdlog::warn("{}: {}", path, warning);
  }
}

}  // namespace

ObjModel read_obj_file(const std::string& path, bool positions_only) {
  tinyobj::ObjReaderConfig config;
  config.triangulate = false;
  config.vertex_color = false;
  config.mtl_search_path = fs::path(path).parent_path().string();
  tinyobj::ObjReader reader;
  report_parse(reader, reader.ParseFromFile(path, config), path);
  return model_from_reader(reader, path, positions_only);
}

ObjModel read_obj_string(std::string_view obj, std::string_view mtl, const std::string& name, bool positions_only) {
  tinyobj::ObjReaderConfig config;
  config.triangulate = false;
  config.vertex_color = false;
  tinyobj::ObjReader reader;
  report_parse(reader, reader.ParseFromString(std::string(obj), std::string(mtl), config), name);
  return model_from_reader(reader, name, positions_only);
}

namespace {

ObjModel model_from_reader(const tinyobj::ObjReader& reader, const std::string& path, bool positions_only) {
  const tinyobj::attrib_t& attrib = reader.GetAttrib();
  ObjModel model;
  for (const tinyobj::material_t& m : reader.GetMaterials()) model.materials.push_back(material_from_mtl(m));
  PolygonMesh& mesh = model.mesh;
  mesh.name = fs::path(path).stem().string();
  const size_t vertex_count = attrib.vertices.size() / 3;

  bool any_normal = false, any_uv = false;
  if (!positions_only)
    for (const tinyobj::shape_t& shape : reader.GetShapes())
      for (const tinyobj::index_t& i : shape.mesh.indices) {
        any_normal |= i.normal_index >= 0;
        any_uv |= i.texcoord_index >= 0;
      }
  const bool weld = !any_normal && !any_uv;
  if (weld) {
    mesh.positions.resize(vertex_count);
    for (size_t i = 0; i < vertex_count; ++i)
      mesh.positions[i] = {attrib.vertices[3 * i], attrib.vertices[3 * i + 1], attrib.vertices[3 * i + 2]};
  }
  std::unordered_map<CornerKey, uint32_t, CornerHash> corners;
  bool all_triangles = true;
  bool any_material = false;
  for (const tinyobj::shape_t& shape : reader.GetShapes()) {
    size_t first = 0;
    for (size_t f = 0; f < shape.mesh.num_face_vertices.size(); ++f) {
      const unsigned n = shape.mesh.num_face_vertices[f];
      if (n < 3) {
        first += n;
        continue;
      }
      for (unsigned k = 0; k < n; ++k) {
        const tinyobj::index_t& c = shape.mesh.indices[first + k];
        if (c.vertex_index < 0 || size_t(c.vertex_index) >= vertex_count)
          throw SceneError(path, 0, "a face refers to a vertex that does not exist");
        if (weld) {
          mesh.face_indices.push_back(uint32_t(c.vertex_index));
          continue;
        }
        const CornerKey key{c.vertex_index, any_normal ? c.normal_index : -1, any_uv ? c.texcoord_index : -1};
        auto [it, inserted] = corners.try_emplace(key, uint32_t(mesh.positions.size()));
        if (inserted) {
          const size_t v = size_t(c.vertex_index);
          mesh.positions.push_back({attrib.vertices[3 * v], attrib.vertices[3 * v + 1], attrib.vertices[3 * v + 2]});
          if (any_normal) {
            Vec3 normal(0, 0, 0);
            if (c.normal_index >= 0 && size_t(c.normal_index) * 3 + 2 < attrib.normals.size()) {
              const size_t ni = size_t(c.normal_index);
              normal = {attrib.normals[3 * ni], attrib.normals[3 * ni + 1], attrib.normals[3 * ni + 2]};
            }
            mesh.normals.push_back(normal);
          }
          if (any_uv) {
            float u = 0, v2 = 0;
            if (c.texcoord_index >= 0 && size_t(c.texcoord_index) * 2 + 1 < attrib.texcoords.size()) {
              u = attrib.texcoords[2 * size_t(c.texcoord_index)];
              v2 = attrib.texcoords[2 * size_t(c.texcoord_index) + 1];
            }
            mesh.uvs.insert(mesh.uvs.end(), {u, v2});
          }
        }
        mesh.face_indices.push_back(it->second);
      }
      if (n != 3 && all_triangles) {
        all_triangles = false;
        mesh.face_sizes.assign((mesh.face_indices.size() - n) / 3, 3u);
      }
      if (!all_triangles) mesh.face_sizes.push_back(n);
      const int material = f < shape.mesh.material_ids.size() ? shape.mesh.material_ids[f] : -1;
      any_material |= material >= 0 && size_t(material) < model.materials.size();
      mesh.face_materials.push_back(material >= 0 && size_t(material) < model.materials.size() ? uint32_t(material)
                                                                                                : uint32_t(-1));
      first += n;
    }
  }
  if (!any_material) {
    mesh.face_materials.clear();
  } else {
    // Faces without a material get a plain white one, appended.
    const uint32_t plain = uint32_t(model.materials.size());
    bool needed = false;
    for (uint32_t& m : mesh.face_materials)
      if (m == uint32_t(-1)) {
        m = plain;
        needed = true;
      }
    if (needed) {
      Material plain;
      plain.model = MaterialModel::Phong;
      model.materials.push_back(plain);
    }
  }
  if (any_normal)
    for (Vec3& n : mesh.normals) {
      const float len = length(n);
      n = len > 0 ? n / len : Vec3(0, 0, 1);
    }
  if (mesh.face_indices.empty()) throw SceneError(path, 0, "OBJ: no faces");
  return model;
}

}  // namespace

}  // namespace durer
