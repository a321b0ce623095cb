#include "apps/validate_command.h"

#include <iostream>
#include <new>
#include <stdexcept>

#include <fmt/format.h>

#include "renderer/camera.h"

namespace durer {
namespace {

std::string count(size_t n, const char* one, const char* many) { return fmt::format("{} {}", n, n == 1 ? one : many); }

}  // namespace

CLI::App* add_validate_command(CLI::App& app, ValidateCommandArguments& a) {
  CLI::App* validate = app.add_subcommand(
      "validate",
      "Check scene files without rendering them: each is read by durer's own reader for its format (NFF, JSON, "
      "glTF, PLY, OBJ) with every check durer render makes before it traces, and gets one line, FILE: ok with its "
      "counts, or the reader's error naming the file and the key. Exit 0 if all are valid, 1 if any is not, 2 "
      "for a usage error.\n"
      "docs/scene.schema.json describes the JSON format's rules for editors and other tools; durer itself "
      "validates with its reader, not with the schema");
  validate->add_option("scenes", a.scenes, "Scene files: .nff, .json, .gltf/.glb, .ply, .obj")->required();
  validate->add_option("--ignore-extension", a.load_options.ignored_extensions,
                       "A glTF extension the file requires that may be left out (repeatable), as for durer render");
  return validate;
}

std::string scene_summary(const Scene& scene) {
  size_t triangles = 0;
  for (const TriangleMesh& mesh : scene.meshes) triangles += mesh.triangle_count();
  std::string shapes;
  auto add = [&shapes](const std::string& part) { shapes += (shapes.empty() ? "" : ", ") + part; };
  if (!scene.spheres.empty()) add(count(scene.spheres.size(), "sphere", "spheres"));
  if (!scene.cones.empty()) add(count(scene.cones.size(), "cone or cylinder", "cones and cylinders"));
  if (!scene.meshes.empty())
    add(count(scene.meshes.size(), "mesh", "meshes") + " of " + count(triangles, "triangle", "triangles"));
  if (!scene.instances.empty()) add(count(scene.instances.size(), "instance", "instances"));
  if (shapes.empty()) shapes = "no shapes";
  const size_t lights = scene.point_lights.size() + scene.area_lights.size();
  return fmt::format("{}; {}; {}", shapes, count(lights, "light", "lights"),
                     count(scene.materials.size(), "material", "materials"));
}

int run_validate_command(const ValidateCommandArguments& a, const std::function<void(Scene&)>& render_checks) {
  int invalid = 0;
  for (const std::string& path : a.scenes) {
    std::string verdict;
    try {
      Scene scene = load_scene(path, a.load_options);
      render_checks(scene);
      if (const std::string e = camera_error(scene.camera); !e.empty()) throw std::invalid_argument(e);
      verdict = path + ": ok: " + scene_summary(scene);
    } catch (const std::bad_alloc&) {
      verdict = path + ": out of memory while reading the scene";
      ++invalid;
    } catch (const std::exception& e) {
      // The readers' errors name the file first; a check of the render's names only its subject.
      const std::string message = e.what();
      verdict = message.rfind(path + ":", 0) == 0 ? message : path + ": " + message;
      ++invalid;
    }
    std::cout << verdict << "\n" << std::flush;
  }
  return invalid == 0 ? 0 : 1;
}

}  // namespace durer
