// KHR_draco_mesh_compression: a primitive's attributes and indices decoded from a Draco
// bitstream by Google's Draco library (Debian's libdraco).
#pragma once

#include <cstddef>
#include <map>
#include <string>
#include <vector>

namespace durer {

struct DracoAttributeRequest {
  int unique_id = -1;    // the attribute's id in the Draco stream (the extension's attributes)
  int components = 0;    // per vertex, as the glTF accessor's type has them
  // The accessor's normalisation: integer values then map onto [0, 1] (unsigned) or
  // [−1, 1] (signed), as glTF §3.11 maps them.
  bool normalized = false;
};

struct DracoPrimitive {
  std::map<std::string, std::vector<float>> attributes;  // by glTF attribute name
  std::vector<uint32_t> indices;                          // three per triangle
  size_t vertices = 0;
};

// Decodes the Draco mesh in data[0, size) and reads the requested attributes of every point.
// Throws std::runtime_error naming what failed (not a mesh, a missing attribute id).
DracoPrimitive decode_draco_primitive(const unsigned char* data, size_t size,
                                      const std::map<std::string, DracoAttributeRequest>& requests);

}  // namespace durer
