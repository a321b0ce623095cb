// The bodies of the libFuzzer targets, shared with tests/fuzz_regressions_test.cpp so that
// the normal test suite replays every input the fuzzers kept exactly as they ran it. Each
// returns "" when the reader either built a sound Scene or threw SceneError, and what is
// wrong when it built a broken one; any other exception, crash or sanitizer report is a
// bug by itself.
#pragma once

#include <sstream>
#include <string>
#include <string_view>

#include "io/gltf_reader.h"
#include "io/json_scene_reader.h"
#include "io/obj_reader.h"
#include "io/nff_reader.h"
#include "io/ply_reader.h"
#include "io/scene_error.h"
#include "tests/fuzz/scene_invariants.h"

namespace durer::fuzz {

inline std::string replay_nff_reader(std::string_view data) {
  std::istringstream in{std::string(data)};
  try {
    return scene_problem(read_nff(in, "<fuzz>"));
  } catch (const SceneError&) {
    return "";
  }
}

// Inputs that name other files (include_nff, include_gltf, mesh "file") make the reader open
// them: that is the file system, not the parser, and a path such as /dev/zero would only
// measure it. They are skipped; the NFF, PLY and OBJ readers have targets of their own.
inline bool names_other_files(std::string_view data) {
  return data.find("include_") != std::string_view::npos || data.find("\"file\"") != std::string_view::npos;
}

inline std::string replay_json_scene_reader(std::string_view data) {
  if (names_other_files(data)) return "";
  try {
    return scene_problem(read_json_scene(std::string(data), "<fuzz>.json"));
  } catch (const SceneError&) {
    return "";
  }
}

// What is wrong with a polygon mesh a reader returned ("" when nothing).
inline std::string polygon_mesh_problem(const PolygonMesh& mesh) {
  for (uint32_t index : mesh.face_indices)
    if (index >= mesh.positions.size()) return "face index out of range";
  if (!mesh.normals.empty() && mesh.normals.size() != mesh.positions.size()) return "normals and positions differ";
  if (!mesh.uvs.empty() && mesh.uvs.size() != 2 * mesh.positions.size()) return "uvs and positions differ";
  size_t corners = 0;
  for (uint32_t n : mesh.face_sizes) corners += n;
  if (!mesh.face_sizes.empty() && corners != mesh.face_indices.size()) return "face sizes do not add up";
  if (mesh.face_sizes.empty() && mesh.face_indices.size() % 3 != 0) return "triangle indices not a multiple of 3";
  return "";
}

inline std::string replay_ply_reader(std::string_view data) {
  try {
    return polygon_mesh_problem(read_ply(data, "<fuzz>"));
  } catch (const SceneError&) {
    return "";
  }
}

// glTF JSON or .glb bytes, read from memory (no file system): buffers, accessors, the node
// tree, materials and their embedded textures (decoded by OpenImageIO), lights, cameras.
inline std::string replay_gltf_reader(std::string_view data) {
  try {
    return scene_problem(read_gltf_memory(data, "<fuzz>.gltf"));
  } catch (const SceneError&) {
    return "";
  }
}

// An OBJ, then optionally "\n#mtl\n" and the text of its .mtl (what `mtllib` reads).
inline std::string replay_obj_reader(std::string_view data) {
  const size_t split = data.find("\n#mtl\n");
  const std::string_view obj = data.substr(0, split);
  const std::string_view mtl = split == std::string_view::npos ? std::string_view() : data.substr(split + 6);
  try {
    const ObjModel model = read_obj_string(obj, mtl, "<fuzz>.obj");
    for (uint32_t m : model.mesh.face_materials)
      if (m >= model.materials.size()) return "face material out of range";
    return polygon_mesh_problem(model.mesh);
  } catch (const SceneError&) {
    return "";
  }
}

// The replay function of target `name` (the fuzz_*.cpp file's name), or null.
using Replay = std::string (*)(std::string_view);
inline Replay replay_of(const std::string& name) {
  if (name == "fuzz_nff_reader") return replay_nff_reader;
  if (name == "fuzz_json_scene_reader") return replay_json_scene_reader;
  if (name == "fuzz_ply_reader") return replay_ply_reader;
  if (name == "fuzz_gltf_reader") return replay_gltf_reader;
  if (name == "fuzz_obj_reader") return replay_obj_reader;
  return nullptr;
}

}  // namespace durer::fuzz
