// Mesh files (.ply, .obj) as polygons with their materials, and as a scene of their own.
#pragma once

#include <string>
#include <vector>

#include "io/polygon_mesh.h"
#include "renderer/scene.h"

namespace durer {

// True for the extensions read_mesh_file() reads: .ply and .obj (any case).
bool is_mesh_file(const std::string& path);
// True for .gltf and .glb.
bool is_gltf_file(const std::string& path);

struct MeshFile {
  PolygonMesh mesh;
  std::vector<Material> materials;  // what mesh.face_materials index (OBJ's .mtl); may be empty
};

// `positions_only` drops normals and uvs where they would split vertices (for subdivision).
MeshFile read_mesh_file(const std::string& path, bool positions_only = false);

// The mesh file alone, white diffuse (or its .mtl materials), framed by a default camera
// and lit by the default light rig (io/default_view.h), on a grey background; load_scene
// adds the default environment (io/scene_loader.h).
Scene mesh_file_scene(const std::string& path);

}  // namespace durer
