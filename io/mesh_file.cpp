#include "io/mesh_file.h"

#include <filesystem>

#include "io/default_view.h"
#include "io/obj_reader.h"
#include "io/ply_reader.h"
#include "io/scene_error.h"
#include "io/scene_limits.h"

namespace fs = std::filesystem;

namespace durer {
namespace {

std::string lower_extension(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

}  // namespace

bool is_mesh_file(const std::string& path) {
  const std::string ext = lower_extension(path);
  return ext == ".ply" || ext == ".obj";
}

bool is_gltf_file(const std::string& path) {
  const std::string ext = lower_extension(path);
  return ext == ".gltf" || ext == ".glb";
}

MeshFile read_mesh_file(const std::string& path, bool positions_only) {
  MeshFile file;
  if (lower_extension(path) == ".ply") {
    file.mesh = read_ply_file(path);
    file.mesh.name = fs::path(path).stem().string();
    if (positions_only) {
      file.mesh.normals.clear();
      file.mesh.uvs.clear();
    }
  } else if (lower_extension(path) == ".obj") {
    ObjModel obj = read_obj_file(path, positions_only);
    file.mesh = std::move(obj.mesh);
    file.materials = std::move(obj.materials);
  } else {
    throw SceneError(path, 0, "not a mesh file (durer reads .ply and .obj meshes)");
  }
  if (file.mesh.face_indices.empty()) throw SceneError(path, 0, "the mesh has no faces");
  return file;
}

Scene mesh_file_scene(const std::string& path) {
  MeshFile file = read_mesh_file(path);
  Scene scene;
  scene.source = path;
  scene.background = Rgb(0.5f);
  uint32_t material = 0;
  if (file.materials.empty()) {
    Material plain;
    plain.model = MaterialModel::Phong;
    plain.name = "default";
    scene.materials.push_back(plain);
  } else {
    scene.materials = std::move(file.materials);
  }
  scene.meshes.push_back(triangulate(std::move(file.mesh), material));
  scene.finalize();
  const Bounds3 bounds = scene.bounds();
  // The readers' limit on every number (io/scene_limits.h): beyond it the default view's
  // arithmetic overflows and its rays are not finite.
  if (!bounds.empty() && !(max_abs_component(bounds.lower) <= kMaxSceneNumber &&
                           max_abs_component(bounds.upper) <= kMaxSceneNumber))
    throw SceneError(path, 0, "vertex coordinates reach beyond 1e17 (or are not finite)");
  scene.camera = camera_framing(bounds, scene.settings.width, scene.settings.height);
  scene.point_lights = thumbnail_light_rig(bounds, scene.camera);
  // The default environment too, its zenith at +Y: the up of camera_framing's view, and of
  // most PLY and OBJ files (the Stanford scans, exports from Blender's and glTF's +Y up).
  scene.default_environment_up = Vec3(0, 1, 0);
  return scene;
}

}  // namespace durer
