#include "io/draco_mesh.h"

#include <algorithm>
#include <memory>
#include <stdexcept>

#include <draco/compression/decode.h>
#include <draco/core/decoder_buffer.h>
#include <draco/mesh/mesh.h>

namespace durer {

namespace {

// The largest value of an integer Draco type, for normalisation (0 for other types).
double integer_max(draco::DataType type) {
  switch (type) {
    case draco::DT_INT8: return 127.0;
    case draco::DT_UINT8: return 255.0;
    case draco::DT_INT16: return 32767.0;
    case draco::DT_UINT16: return 65535.0;
    case draco::DT_INT32: return 2147483647.0;
    case draco::DT_UINT32: return 4294967295.0;
    default: return 0.0;
  }
}

bool is_signed(draco::DataType type) {
  return type == draco::DT_INT8 || type == draco::DT_INT16 || type == draco::DT_INT32;
}

}  // namespace

DracoPrimitive decode_draco_primitive(const unsigned char* data, size_t size,
                                      const std::map<std::string, DracoAttributeRequest>& requests) {
  draco::DecoderBuffer buffer;
  buffer.Init(reinterpret_cast<const char*>(data), size);
  draco::Decoder decoder;
  auto decoded = decoder.DecodeMeshFromBuffer(&buffer);
  if (!decoded.ok()) throw std::runtime_error("Draco: " + decoded.status().error_msg_string());
  const std::unique_ptr<draco::Mesh> mesh = std::move(decoded).value();
  if (!mesh) throw std::runtime_error("Draco: the stream holds no mesh");

  DracoPrimitive out;
  out.vertices = mesh->num_points();
  out.indices.reserve(3 * size_t(mesh->num_faces()));
  for (draco::FaceIndex f(0); f < mesh->num_faces(); ++f) {
    const draco::Mesh::Face& face = mesh->face(f);
    for (int k = 0; k < 3; ++k) out.indices.push_back(face[k].value());
  }
  for (const auto& [name, request] : requests) {
    const draco::PointAttribute* attribute = mesh->GetAttributeByUniqueId(uint32_t(request.unique_id));
    if (request.unique_id < 0 || !attribute)
      throw std::runtime_error("Draco: the stream has no attribute " + std::to_string(request.unique_id) + " for " +
                               name);
    if (attribute->num_components() < request.components)
      throw std::runtime_error("Draco: attribute " + name + " has " + std::to_string(attribute->num_components()) +
                               " components, the accessor " + std::to_string(request.components));
    const int n = request.components;
    std::vector<float> values(out.vertices * size_t(n), 0.0f);
    const double max = integer_max(attribute->data_type());
    const bool normalize = request.normalized && max > 0;
    for (draco::PointIndex p(0); p < mesh->num_points(); ++p) {
      const draco::AttributeValueIndex index = attribute->mapped_index(p);
      float* dst = &values[size_t(p.value()) * size_t(n)];
      if (normalize) {
        int64_t raw[4] = {0, 0, 0, 0};
        if (!attribute->ConvertValue<int64_t>(index, int8_t(n), raw))
          throw std::runtime_error("Draco: attribute " + name + " cannot be read");
        for (int c = 0; c < n; ++c) {
          const double v = double(raw[c]) / max;
          dst[c] = float(is_signed(attribute->data_type()) ? std::max(v, -1.0) : v);
        }
      } else if (!attribute->ConvertValue<float>(index, int8_t(n), dst)) {
        throw std::runtime_error("Draco: attribute " + name + " cannot be read");
      }
    }
    out.attributes.emplace(name, std::move(values));
  }
  return out;
}

}  // namespace durer
