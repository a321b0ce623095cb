#include "io/scene_loader.h"

#include <algorithm>
#include <filesystem>
#include <sstream>

#include "io/environment_image.h"
#include "io/gltf_reader.h"
#include "io/json_scene_reader.h"
#include "io/mesh_file.h"
#include "io/nff_reader.h"
#include "io/scene_error.h"
#include "io/spd_generators.h"
#include "renderer/studio_environment.h"

#include <spdlog/spdlog.h>

namespace fs = std::filesystem;

namespace durer {

namespace {

Scene read_by_type(const std::string& path, const SceneLoadOptions& options) {
  if (!fs::exists(path)) throw SceneError(path, 0, "no such file");
  if (fs::is_directory(path)) throw SceneError(path, 0, "is a folder, not a scene file");
  std::string ext = fs::path(path).extension().string();
  for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  if (ext == ".nff") return read_nff_file(path);
  if (ext == ".json") return read_json_scene_file(path);
  if (is_mesh_file(path)) return mesh_file_scene(path);
  if (is_gltf_file(path)) return read_gltf_file(path, options.ignored_extensions);
  throw SceneError(path, 0, "unknown scene type '" + ext + "' (durer reads .nff, .json, .gltf, .glb, .ply and .obj)");
}

}  // namespace

// The default rig's strength beside the default environment. The studio alone gives a white
// diffuse surface facing up a radiance of about 1.2 in `path`; the whole rig on top would
// approach 2, and 7.5% of MetalRoughSpheresNoTextures' pixels would clip (1.3% under the rig
// and a grey background). At half strength the mean over DamagedHelmet's and that model's
// pixels stays within 17% of the rig's alone in both integrators: `whitted` keeps the rig as
// its only light on diffuse surfaces, `path` adds the studio's soft light, and neither is
// blown out at exposure 1 (docs/rendering.md, "Units").
constexpr float kRigBesideEnvironment = 0.5f;

void apply_default_environment(Scene& scene, const std::string& choice) {
  if (!scene.default_environment_up || scene.environment.present() || choice == "none") return;
  const Vec3 up = *scene.default_environment_up;
  if (choice == "studio" || choice.empty()) {
    // A procedural studio, as Khronos' glTF sample viewer and Blender's material preview
    // light every asset by an environment map: metals reflect a bright sky over a darker floor
    // instead of a flat background.
    scene.environment = studio_environment(up);
  } else {
    Environment e;
    read_environment_image(choice, e);  // throws naming the file
    e.to_world = environment_rotation_for_up(up);
    scene.environment = std::move(e);
    scene.input_files.push_back(fs::path(choice).lexically_normal().string());
  }
  // The readers set default_environment_up only where the rig is all the point lights.
  for (PointLight& light : scene.point_lights) light.intensity = light.intensity * kRigBesideEnvironment;
}

Scene load_scene(const std::string& path, const SceneLoadOptions& options) {
  Scene scene = read_by_type(path, options);
  apply_default_environment(scene, options.default_environment);
  // The scene file itself first, then what it included (the readers record those).
  std::vector<std::string> inputs = {path};
  for (const std::string& f : scene.input_files)
    if (std::find(inputs.begin(), inputs.end(), f) == inputs.end()) inputs.push_back(f);
  scene.input_files = std::move(inputs);
  // The lights the scene's geometry made (Scene::finalize gathers them for every reader).
  for (const AreaLight& light : scene.area_lights)
    if (light.shape == AreaLight::Shape::Triangles && light.triangles)
      spdlog::info("{}: material '{}' emits: {} triangles ({:.4g} square units) sampled as one area light", path,
                   scene.materials[light.material].name, light.triangles->size(), light.triangles->total_area);
  return scene;
}

Scene default_scene() {
  // The sphereflake of the SPD `balls` generator at level 3 (820 spheres), re-dressed.
  std::stringstream nff;
  spd::write_spd_scene("balls", 3, nff);
  // In the generator's coordinates: the view and the spheres below are placed in them.
  Scene scene = read_nff(nff, "<default scene>", nullptr, /*camera_relative=*/false);
  scene.source = "<default scene>";

  Material flake;
  flake.name = "brass";
  flake.color = {0.8f, 0.6f, 0.3f};
  flake.kd = 0.45f;
  flake.ks = 0.45f;
  flake.shininess = 60.0f;
  flake.specular_color = {0.95f, 0.8f, 0.55f};
  const uint32_t flake_id = uint32_t(scene.materials.size());
  scene.materials.push_back(flake);
  for (Sphere& s : scene.spheres) s.material = flake_id;

  Material glass;
  glass.name = "glass";
  glass.kd = 0.0f;
  glass.ks = 0.0f;
  glass.shininess = 200.0f;
  glass.transmittance = 1.0f;
  glass.ior = 1.5f;
  const uint32_t glass_id = uint32_t(scene.materials.size());
  scene.materials.push_back(glass);

  Material mirror;
  mirror.name = "mirror";
  mirror.color = {0.9f, 0.9f, 0.9f};
  mirror.kd = 0.05f;
  mirror.ks = 0.9f;
  mirror.shininess = 500.0f;
  const uint32_t mirror_id = uint32_t(scene.materials.size());
  scene.materials.push_back(mirror);

  // The floor of `balls` lies at z = -0.5; the glass and mirror spheres rest on it.
  scene.spheres.push_back({{0.95f, -0.35f, -0.2f}, 0.3f, glass_id, false});
  scene.spheres.push_back({{-0.45f, 1.0f, -0.15f}, 0.35f, mirror_id, false});
  scene.camera.from = {2.6f, 1.2f, 1.1f};
  scene.camera.at = {0.1f, 0.1f, 0.0f};
  scene.settings.width = 640;
  scene.settings.height = 480;
  scene.finalize();
  return scene;
}

}  // namespace durer
