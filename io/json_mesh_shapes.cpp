#include "io/json_mesh_shapes.h"

#include <array>

#include <spdlog/spdlog.h>

#include "io/gltf_reader.h"
#include "io/mesh_file.h"
#include "io/scene_error.h"

using nlohmann::json;

namespace durer {
namespace {

// A triangle mesh as polygons with vertices merged by position: a mesh split at its uv or
// normal seams (as glTF stores them) would otherwise open cracks along them when refined.
PolygonMesh welded(const TriangleMesh& mesh) {
  PolygonMesh out = polygon_mesh_from(mesh);
  weld_positions(out);
  return out;
}

}  // namespace

SubdivisionRequest read_subdivision_request(const json& object, const std::string& source,
                                            const std::string& json_path) {
  SubdivisionRequest request;
  if (!object.is_object() || !object.contains("subdivision")) return request;
  const std::string where = json_path + ".subdivision";
  const json& j = object.at("subdivision");
  if (!j.is_object()) throw SceneError(source, 0, where + ": expected {\"scheme\": ..., \"level\": ...}");
  request.present = true;
  if (j.contains("scheme")) {
    const json& s = j.at("scheme");
    if (s == "catmull-clark") request.spec.scheme = SubdivisionSpec::Scheme::CatmullClark;
    else if (s == "loop") request.spec.scheme = SubdivisionSpec::Scheme::Loop;
    else throw SceneError(source, 0, where + ".scheme: unknown scheme " + s.dump() + " (catmull-clark, loop)");
    request.scheme_given = true;
  }
  if (j.contains("level")) {
    const json& l = j.at("level");
    if (l == "auto") {
      request.spec.auto_level = true;
    } else if (l.is_number_integer() && l.get<int64_t>() >= 0 && l.get<int64_t>() <= 15) {
      request.spec.level = l.get<int>();
    } else {
      throw SceneError(source, 0, where + ".level: expected an integer in [0, 15] or \"auto\", found " + l.dump());
    }
  }
  for (const auto& [key, value] : j.items())
    if (key != "scheme" && key != "level") throw SceneError(source, 0, where + ": unknown key '" + key + "'");
  return request;
}

TriangleMesh finish_mesh(PolygonMesh&& mesh, const SubdivisionRequest& request, uint32_t material,
                         const Scene& scene, const std::string& source, const Affine3* placement) {
  if (!request.present) return triangulate(std::move(mesh), material);
  SubdivisionSpec::Scheme scheme = request.spec.scheme;
  if (!request.scheme_given)
    scheme = mesh.all_triangles() ? SubdivisionSpec::Scheme::Loop : SubdivisionSpec::Scheme::CatmullClark;
  int level = request.spec.level;
  if (request.spec.auto_level) {
    if (placement) {
      PolygonMesh placed;
      placed.positions.reserve(mesh.positions.size());
      for (const Vec3& p : mesh.positions) placed.positions.push_back(placement->point(p));
      placed.face_sizes = mesh.face_sizes;
      placed.face_indices = mesh.face_indices;
      level = auto_subdivision_level(placed, scheme, scene.camera, scene.settings.width, scene.settings.height);
    } else {
      level = auto_subdivision_level(mesh, scheme, scene.camera, scene.settings.width, scene.settings.height);
    }
  }
  TriangleMesh out = subdivide(mesh, scheme, level, material, source);
  spdlog::info("subdivision: mesh '{}' {} level {}{}: {} faces -> {} triangles", mesh.name, scheme_name(scheme), level,
               request.spec.auto_level ? " (auto: about one pixel per edge)" : "", mesh.face_count(),
               out.triangle_count());
  mesh = PolygonMesh{};
  return out;
}

namespace {
// A mesh file's float positions moved into the scene's frame (Scene::file_origin): the
// difference is taken in double and rounded once.
void to_scene_frame(std::vector<Vec3>& positions, const Scene& scene) {
  for (Vec3& p : positions) p = scene.from_file(p);
}
}  // namespace

void add_mesh_file(Scene& scene, const std::string& path, std::optional<uint32_t> material,
                   const SubdivisionRequest& request, const std::function<uint32_t()>& default_material,
                   const std::string& source) {
  if (is_gltf_file(path)) {
    Scene file = read_gltf_file(path);
    const uint32_t material_base = uint32_t(scene.materials.size());
    const uint32_t mesh_base = uint32_t(scene.meshes.size());
    if (scene.file_origin != std::array<double, 3>{0, 0, 0}) {
      // Meshes that instances place are in object space: their instances move instead.
      std::vector<bool> instanced(file.meshes.size(), false);
      for (MeshInstance& instance : file.instances) {
        instanced[instance.mesh] = true;
        for (int r = 0; r < 3; ++r)
          instance.object_to_world.m[r][3] = float(double(instance.object_to_world.m[r][3]) - scene.file_origin[r]);
      }
      for (size_t i = 0; i < file.meshes.size(); ++i) {
        if (instanced[i]) continue;
        to_scene_frame(file.meshes[i].positions, scene);
        to_scene_frame(file.meshes[i].positions_end, scene);
      }
    }
    if (!material)
      for (Material& m : file.materials) scene.materials.push_back(std::move(m));
    for (uint32_t i = 0; i < file.meshes.size(); ++i) {
      TriangleMesh& mesh = file.meshes[i];
      if (material) {
        mesh.material = *material;
        mesh.triangle_materials.clear();
      } else {
        mesh.material += material_base;
        for (uint32_t& m : mesh.triangle_materials) m += material_base;
      }
      if (request.present) {
        const Affine3* placement = nullptr;
        for (const MeshInstance& instance : file.instances)
          if (instance.mesh == i) {
            placement = &instance.object_to_world;
            break;
          }
        const uint32_t mesh_material = mesh.material;
        mesh = finish_mesh(welded(mesh), request, mesh_material, scene, source, placement);
      }
      scene.meshes.push_back(std::move(mesh));
    }
    for (MeshInstance instance : file.instances) {
      instance.mesh += mesh_base;
      scene.instances.push_back(instance);
    }
    return;
  }
  MeshFile file = read_mesh_file(path, request.present);
  to_scene_frame(file.mesh.positions, scene);
  uint32_t mesh_material;
  if (material) {
    mesh_material = *material;
    file.mesh.face_materials.clear();
  } else if (!file.materials.empty()) {
    const uint32_t base = uint32_t(scene.materials.size());
    for (Material& m : file.materials) scene.materials.push_back(std::move(m));
    for (uint32_t& m : file.mesh.face_materials) m += base;
    mesh_material = base;
  } else {
    mesh_material = default_material();
  }
  scene.meshes.push_back(finish_mesh(std::move(file.mesh), request, mesh_material, scene, source));
}

void subdivide_meshes(Scene& scene, size_t first, size_t last, const SubdivisionRequest& request,
                      const std::string& source) {
  if (!request.present) return;
  for (size_t i = first; i < last && i < scene.meshes.size(); ++i) {
    const Affine3* placement = nullptr;
    for (const MeshInstance& instance : scene.instances)
      if (instance.mesh == i) {
        placement = &instance.object_to_world;
        break;
      }
    const uint32_t material = scene.meshes[i].material;
    scene.meshes[i] = finish_mesh(welded(scene.meshes[i]), request, material, scene, source, placement);
  }
}

}  // namespace durer
