// Wavefront OBJ through tinyobjloader (Debian's libtinyobjloader-dev): positions, normals,
// texture coordinates, polygons of any size, and the Kd/Ks/Ns/d/Ni of its .mtl materials.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "io/polygon_mesh.h"
#include "renderer/material.h"

namespace durer {

struct ObjModel {
  PolygonMesh mesh;                // every group of the file in one mesh
  std::vector<Material> materials; // what mesh.face_materials index; empty without .mtl
};

// OBJ indexes positions, normals and texture coordinates separately; durer's buffers share
// one index, so each distinct (position, normal, uv) triple becomes a vertex. With
// `positions_only`, normals and uvs are dropped and vertices are the file's positions, as
// subdivision needs (a seam in the uvs must not split the surface). Throws SceneError.
ObjModel read_obj_file(const std::string& path, bool positions_only = false);

// The same from text in memory: the OBJ and the text of its .mtl (empty for none); a
// `mtllib` names nothing on disk. The fuzz target reads through this.
ObjModel read_obj_string(std::string_view obj, std::string_view mtl, const std::string& name,
                         bool positions_only = false);

}  // namespace durer
