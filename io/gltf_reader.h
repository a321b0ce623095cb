// glTF 2.0 (.gltf with its buffers, or .glb) through tinygltf, into durer's Scene.
//
// Geometry: every triangle primitive (TRIANGLES, strips and fans) with POSITION, NORMAL and
// TEXCOORD_0 of any component type (float, or normalised/unnormalised integers), indices of
// u8/u16/u32 or none, sparse accessors. The node hierarchy's transforms (matrix or TRS) are
// applied: a mesh used by one node is transformed into world space; a mesh used by several
// nodes stays in object space and each node becomes a MeshInstance (an Embree instance).
// The first perspective camera in the node tree becomes the camera; KHR_lights_punctual
// point, spot and directional lights become durer's point lights, and the triangles of each
// emissive material an area light. Without a camera, or without punctual lights, the
// default view of io/default_view.h is used.
//
// Materials and their textures are mapped onto durer's Phong/Whitted model as docs/scene-formats.md's
// "glTF materials" table documents (shading/material.cpp pbr_to_phong does the mapping);
// textures are decoded and looked up by io/oiio_texture.h. What is not mapped is warned
// about once per process.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "renderer/scene.h"

namespace durer {

// Throws SceneError: for unreadable files, malformed accessors, and any extension in
// extensionsRequired that durer does not support. The camera's yfov is converted for the
// scene's image size (durer's fov spans the shorter axis); a camera with an aspectRatio sets
// the image height from its width.
// `ignored_extensions`: required extensions to load without (each named in a warning) instead of
// refusing the file.
Scene read_gltf_file(const std::string& path, const std::vector<std::string>& ignored_extensions = {});

// The same from bytes in memory (a .glb when they start with its magic "glTF", else glTF
// JSON), named `name` in messages. It never touches the file system: a buffer or image
// given by a file URI is an error. The fuzz target reads through this.
Scene read_gltf_memory(std::string_view bytes, const std::string& name);

}  // namespace durer
