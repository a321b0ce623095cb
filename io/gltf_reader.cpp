#include "io/gltf_reader.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <filesystem>
#include <functional>
#include <map>
#include <mutex>
#include <optional>
#include <set>

#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>
#include <tiny_gltf.h>

#include "io/default_view.h"
#include "io/draco_mesh.h"
#include "io/mapped_file.h"
#include "io/mikktspace.h"
#include "io/oiio_texture.h"
#include "io/scene_error.h"
#include "io/scene_limits.h"

namespace fs = std::filesystem;

namespace durer {
namespace {

// Warns about `what` once per process, however many files or batch jobs meet it.
void warn_once(const std::string& what) {
  static std::mutex mutex;
  static std::set<std::string> warned;
  std::lock_guard<std::mutex> lock(mutex);
  if (warned.insert(what).second) spdlog::warn("glTF: {}", what);
}

// Extensions durer reads (fully or in part) and so may accept in extensionsRequired.
const std::set<std::string>& readable_extensions() {
  static const std::set<std::string> kReadable = {
      "KHR_lights_punctual",     "KHR_materials_transmission", "KHR_materials_ior",
      "KHR_materials_volume",    "KHR_materials_dispersion",   "KHR_materials_emissive_strength",
      "KHR_mesh_quantization",   "KHR_texture_transform",      "KHR_draco_mesh_compression", "KHR_xmp",                    "KHR_xmp_json_ld",
      "KHR_materials_clearcoat", "KHR_materials_sheen",        "KHR_materials_specular",
      "KHR_materials_iridescence", "KHR_materials_unlit"};
  return kReadable;
}

// Extensions that change nothing durer would draw differently, or that it maps in full.
const std::set<std::string>& mapped_extensions() {
  static const std::set<std::string> kMapped = {"KHR_lights_punctual", "KHR_materials_transmission",
                                                "KHR_materials_ior", "KHR_materials_volume", "KHR_materials_dispersion",
                                                "KHR_materials_emissive_strength", "KHR_mesh_quantization", "KHR_texture_transform", "KHR_draco_mesh_compression", "KHR_xmp",
                                                "KHR_xmp_json_ld", "KHR_materials_clearcoat", "KHR_materials_sheen",
                                                "KHR_materials_specular", "KHR_materials_iridescence",
                                                "KHR_materials_unlit"};
  return kMapped;
}

// Why an extension durer does not read cannot be read, where there is more to say.
std::string unsupported_reason(const std::string& extension) {
  if (extension == "KHR_texture_basisu")
    return " (KTX2/Basis Universal textures: Debian packages no decoder for them)";
  if (extension == "EXT_meshopt_compression" || extension == "KHR_meshopt_compression")
    return " (meshoptimizer compression: Debian packages no decoder for it)";
  return "";
}

void check_extensions(const tinygltf::Model& model, const std::string& path, const std::vector<std::string>& ignored) {
  std::vector<std::string> unsupported;
  for (const std::string& e : model.extensionsRequired) {
    if (readable_extensions().count(e)) continue;
    if (std::find(ignored.begin(), ignored.end(), e) != ignored.end()) {
      warn_once("required extension " + e + " is ignored (--ignore-extension): what it adds is not rendered");
      continue;
    }
    unsupported.push_back(e);
  }
  if (!unsupported.empty()) {
    std::string list;
    for (const std::string& e : unsupported) list += (list.empty() ? "" : ", ") + e + unsupported_reason(e);
    throw SceneError(path, 0, "requires glTF extension(s) durer does not support: " + list +
                                  "; --ignore-extension NAME renders without one");
  }
  for (const std::string& e : model.extensionsUsed) {
    if (mapped_extensions().count(e)) continue;
    if (readable_extensions().count(e))
      warn_once(e + " is read, but durer does not render it yet");
    else
      warn_once("extension " + e + " is not supported; ignored");
  }
}

class AccessorReader {
 public:
  AccessorReader(const tinygltf::Model& model, const std::string& path) : model_(model), path_(path) {}

  [[noreturn]] void fail(int accessor, const std::string& message) const {
    throw SceneError(path_, 0, "accessor " + std::to_string(accessor) + ": " + message);
  }

  // `components` values per element as floats; integer types normalised when the accessor
  // says so (KHR_mesh_quantization), else converted as they are.
  std::vector<float> floats(int index, int components) const {
    const tinygltf::Accessor& a = accessor(index);
    if (tinygltf::GetNumComponentsInType(uint32_t(a.type)) != components)
      fail(index, "has " + std::to_string(tinygltf::GetNumComponentsInType(uint32_t(a.type))) +
                      " components, expected " + std::to_string(components));
    std::vector<float> out(a.count * size_t(components), 0.0f);
    auto store = [&](size_t element, const unsigned char* src) {
      for (int c = 0; c < components; ++c)
        out[element * components + c] = component_as_float(src + c * component_size(index), a.componentType,
                                                            a.normalized, index);
    };
    if (a.bufferView >= 0) for_each_element(index, a.bufferView, a.byteOffset, a.count, store);
    apply_sparse(index, store);
    return out;
  }

  std::vector<uint32_t> indices(int index) const {
    const tinygltf::Accessor& a = accessor(index);
    if (a.type != TINYGLTF_TYPE_SCALAR) fail(index, "indices must be scalars");
    if (a.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE &&
        a.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
        a.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT)
      fail(index, "indices must be unsigned bytes, shorts or ints");
    std::vector<uint32_t> out(a.count, 0);
    auto store = [&](size_t element, const unsigned char* src) { out[element] = unsigned_at(src, a.componentType); };
    if (a.bufferView >= 0) for_each_element(index, a.bufferView, a.byteOffset, a.count, store);
    apply_sparse(index, store);
    return out;
  }

  size_t count(int index) const { return accessor(index).count; }
  int components(int index) const { return tinygltf::GetNumComponentsInType(uint32_t(accessor(index).type)); }
  const std::string& path() const { return path_; }

 private:
  const tinygltf::Accessor& accessor(int index) const {
    if (index < 0 || size_t(index) >= model_.accessors.size())
      throw SceneError(path_, 0, "accessor " + std::to_string(index) + " does not exist");
    return model_.accessors[size_t(index)];
  }
  size_t component_size(int index) const {
    const int size = tinygltf::GetComponentSizeInBytes(uint32_t(accessor(index).componentType));
    if (size <= 0) fail(index, "unknown component type");
    return size_t(size);
  }
  static uint32_t unsigned_at(const unsigned char* p, int type) {
    switch (type) {
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return p[0];
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
        uint16_t v;
        std::memcpy(&v, p, 2);
        return v;
      }
      default: {
        uint32_t v;
        std::memcpy(&v, p, 4);
        return v;
      }
    }
  }
  float component_as_float(const unsigned char* p, int type, bool normalized, int index) const {
    // glTF 2.0 §3.11: normalised signed values map to max(c / (2^(n-1) - 1), -1).
    switch (type) {
      case TINYGLTF_COMPONENT_TYPE_FLOAT: {
        float v;
        std::memcpy(&v, p, 4);
        return v;
      }
      case TINYGLTF_COMPONENT_TYPE_BYTE: {
        const int8_t v = int8_t(p[0]);
        return normalized ? std::max(float(v) / 127.0f, -1.0f) : float(v);
      }
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return normalized ? float(p[0]) / 255.0f : float(p[0]);
      case TINYGLTF_COMPONENT_TYPE_SHORT: {
        int16_t v;
        std::memcpy(&v, p, 2);
        return normalized ? std::max(float(v) / 32767.0f, -1.0f) : float(v);
      }
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
        const float v = float(unsigned_at(p, type));
        return normalized ? v / 65535.0f : v;
      }
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: return float(unsigned_at(p, type));
      default: fail(index, "component type " + std::to_string(type) + " is not allowed here");
    }
  }

  // Calls store(i, bytes) for each element of a view, after checking it lies in the buffer.
  template <typename Store>
  void for_each_element(int index, int view_index, size_t offset, size_t count, Store&& store) const {
    if (view_index < 0 || size_t(view_index) >= model_.bufferViews.size()) fail(index, "bad bufferView");
    const tinygltf::BufferView& view = model_.bufferViews[size_t(view_index)];
    if (view.buffer < 0 || size_t(view.buffer) >= model_.buffers.size()) fail(index, "bad buffer");
    const tinygltf::Buffer& buffer = model_.buffers[size_t(view.buffer)];
    const tinygltf::Accessor& a = accessor(index);
    const size_t element = component_size(index) * size_t(tinygltf::GetNumComponentsInType(uint32_t(a.type)));
    const size_t stride = view.byteStride ? view.byteStride : element;
    if (count == 0) return;
    if (view.byteOffset + view.byteLength > buffer.data.size() || offset + stride * (count - 1) + element > view.byteLength)
      fail(index, "reaches past the end of its buffer");
    const unsigned char* base = buffer.data.data() + view.byteOffset + offset;
    for (size_t i = 0; i < count; ++i) store(i, base + i * stride);
  }

  template <typename Store>
  void apply_sparse(int index, Store&& store) const {
    const tinygltf::Accessor& a = accessor(index);
    if (!a.sparse.isSparse) return;
    const int n = a.sparse.count;
    if (n <= 0) return;
    std::vector<uint32_t> targets(static_cast<size_t>(n), 0u);
    // The sparse indices and values are read through accessor-like views of their own.
    const int index_type = a.sparse.indices.componentType;
    const int index_size = tinygltf::GetComponentSizeInBytes(uint32_t(index_type));
    if (index_size <= 0) fail(index, "bad sparse index type");
    read_view(index, a.sparse.indices.bufferView, size_t(a.sparse.indices.byteOffset), size_t(index_size), size_t(n),
              [&](size_t i, const unsigned char* p) {
                const uint32_t t = unsigned_at(p, index_type);
                if (t >= a.count) fail(index, "sparse index out of range");
                targets[i] = t;
              });
    const size_t element = component_size(index) * size_t(tinygltf::GetNumComponentsInType(uint32_t(a.type)));
    read_view(index, a.sparse.values.bufferView, size_t(a.sparse.values.byteOffset), element, size_t(n),
              [&](size_t i, const unsigned char* p) { store(targets[i], p); });
  }

  template <typename Store>
  void read_view(int index, int view_index, size_t offset, size_t element, size_t count, Store&& store) const {
    if (view_index < 0 || size_t(view_index) >= model_.bufferViews.size()) fail(index, "bad sparse bufferView");
    const tinygltf::BufferView& view = model_.bufferViews[size_t(view_index)];
    if (view.buffer < 0 || size_t(view.buffer) >= model_.buffers.size()) fail(index, "bad buffer");
    const tinygltf::Buffer& buffer = model_.buffers[size_t(view.buffer)];
    if (view.byteOffset + view.byteLength > buffer.data.size() || offset + element * count > view.byteLength)
      fail(index, "sparse data reaches past the end of its buffer");
    const unsigned char* base = buffer.data.data() + view.byteOffset + offset;
    for (size_t i = 0; i < count; ++i) store(i, base + i * element);
  }

  const tinygltf::Model& model_;
  const std::string& path_;
};

double number(const tinygltf::Value& object, const char* key, double fallback) {
  if (!object.IsObject() || !object.Has(key)) return fallback;
  const tinygltf::Value& v = object.Get(key);
  return v.IsNumber() ? v.GetNumberAsDouble() : fallback;
}

const tinygltf::Value* extension(const tinygltf::ExtensionMap& extensions, const char* name) {
  const auto it = extensions.find(name);
  return it == extensions.end() ? nullptr : &it->second;
}

// The encoded bytes of each image, by image index, as tinygltf hands them over: durer
// decodes them itself through OpenImageIO (only the textures a material uses).
struct EncodedImages {
  const tinygltf::Model* model = nullptr;  // the model being loaded (its buffers come first)
  std::map<int, std::vector<unsigned char>> bytes;
};

bool keep_encoded_image(tinygltf::Image* image, const int index, std::string* error, std::string*, int, int,
                        const unsigned char* data, int size, void* user) {
  auto* images = static_cast<EncodedImages*>(user);
  if (image && image->bufferView >= 0 && images->model) {
    // tinygltf hands over an image's bufferView without checking that it lies inside its
    // buffer (found by fuzz_gltf_reader): check before reading a byte of it.
    const tinygltf::Model& model = *images->model;
    const size_t v = size_t(image->bufferView);
    const bool inside = v < model.bufferViews.size() && size_t(model.bufferViews[v].buffer) < model.buffers.size() &&
                        model.bufferViews[v].byteOffset <= model.buffers[size_t(model.bufferViews[v].buffer)].data.size() &&
                        model.bufferViews[v].byteLength <=
                            model.buffers[size_t(model.bufferViews[v].buffer)].data.size() - model.bufferViews[v].byteOffset &&
                        model.bufferViews[v].byteLength <= size_t(std::numeric_limits<int>::max());
    if (!inside) {
      if (error) *error += "image " + std::to_string(index) + ": its bufferView reaches past the end of its buffer\n";
      return false;
    }
  }
  if (data && size > 0) images->bytes[index].assign(data, data + size);
  return true;
}

TextureSampling::Wrap sampler_wrap(int mode) {
  if (mode == TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE) return TextureSampling::Wrap::Clamp;
  if (mode == TINYGLTF_TEXTURE_WRAP_MIRRORED_REPEAT) return TextureSampling::Wrap::Mirror;
  return TextureSampling::Wrap::Repeat;
}

// Reads glTF materials, and the textures they use, into durer's.
class MaterialReader {
 public:
  MaterialReader(const tinygltf::Model& model, const EncodedImages& images, const std::string& path)
      : model_(model), images_(images), path_(path) {}

  Material read(const tinygltf::Material& g) {
    Material m;
    m.model = MaterialModel::Gltf;
    m.name = g.name;
    m.from_pbr = true;
    const auto& pbr = g.pbrMetallicRoughness;
    MetallicRoughness& p = m.pbr;
    float alpha = 1.0f;
    if (pbr.baseColorFactor.size() >= 3)
      p.base_color = {float(pbr.baseColorFactor[0]), float(pbr.baseColorFactor[1]), float(pbr.baseColorFactor[2])};
    if (pbr.baseColorFactor.size() >= 4) alpha = float(pbr.baseColorFactor[3]);
    p.metallic = std::clamp(float(pbr.metallicFactor), 0.0f, 1.0f);
    p.roughness = std::clamp(float(pbr.roughnessFactor), 0.0f, 1.0f);
    if (const tinygltf::Value* t = extension(g.extensions, "KHR_materials_transmission")) {
      p.transmission = std::clamp(float(number(*t, "transmissionFactor", 0.0)), 0.0f, 1.0f);
      m.transmission_texture = texture_info(*t, "transmissionTexture", false, m.name);
    }
    m.color_texture = texture(pbr.baseColorTexture.index, pbr.baseColorTexture.texCoord,
                              pbr.baseColorTexture.extensions, true, m.name, "baseColorTexture");
    m.metallic_roughness_texture = texture(pbr.metallicRoughnessTexture.index, pbr.metallicRoughnessTexture.texCoord,
                                           pbr.metallicRoughnessTexture.extensions, false, m.name,
                                           "metallicRoughnessTexture");
    m.normal_texture = texture(g.normalTexture.index, g.normalTexture.texCoord, g.normalTexture.extensions, false,
                               m.name, "normalTexture");
    m.normal_scale = float(g.normalTexture.scale);
    if (!std::isfinite(m.normal_scale))
      throw SceneError(path_, 0, "material '" + m.name + "' normalTexture scale is not finite");
    // The occlusion map is read past: it darkens the ambient light that rasterisers add in
    // place of indirect light, which durer's integrators trace (the path tracer's indirect
    // light already carries the occlusion the map bakes, and Whitted's model has no ambient
    // term to scale).
    (void)g.occlusionTexture;
    // glTF §3.9.6: a material that is not double-sided is culled from behind.
    m.cull_back_faces = !g.doubleSided;
    pbr_to_phong(p, m);

    m.ior = 1.5f;  // glTF's default index for the dielectric base
    if (const tinygltf::Value* e = extension(g.extensions, "KHR_materials_ior")) {
      const float ior = float(number(*e, "ior", 1.5));
      if (ior >= 1.0f) m.ior = ior;
    }
    // Transmission without KHR_materials_volume is a thin wall: refraction at an infinitely
    // thin surface, the ray going on undeviated (KHR_materials_transmission).
    m.thin_walled = true;
    if (const tinygltf::Value* v = extension(g.extensions, "KHR_materials_volume")) {
      const float thickness = float(number(*v, "thicknessFactor", 0.0));
      m.thin_walled = !(thickness > 0);
      // Beer–Lambert from the extension's attenuation colour c at distance d: σ = −ln(c) / d.
      const float distance = float(number(*v, "attenuationDistance", INFINITY));
      Rgb c(1.0f);
      if (v->Has("attenuationColor") && v->Get("attenuationColor").IsArray() &&
          v->Get("attenuationColor").ArrayLen() >= 3)
        for (int i = 0; i < 3; ++i) c[i] = float(v->Get("attenuationColor").Get(i).GetNumberAsDouble());
      if (std::isfinite(distance) && distance > 0)
        for (int i = 0; i < 3; ++i) m.absorption[i] = -std::log(std::clamp(c[i], 1e-6f, 1.0f)) / distance;
      if (!m.thin_walled && v->Has("thicknessTexture"))
        warn_once("KHR_materials_volume thickness textures are ignored (durer traces the real thickness)");
    }
    if (const tinygltf::Value* e = extension(g.extensions, "KHR_materials_dispersion")) {
      // The extension's dispersion is 20 / V_d (its README).
      const float dispersion = float(number(*e, "dispersion", 0.0));
      if (dispersion > 0) {
        m.dispersion.kind = Dispersion::Kind::Abbe;
        m.dispersion.abbe = 20.0f / dispersion;
      }
    }
    // The volume, the thin wall and dispersion matter wherever the material transmits. Its
    // factors alone do not say where that is: a metallic-roughness texture multiplies the
    // metallic factor (1 by default), so a texel of blue 0 makes a metallic-1 material glass.
    const bool can_transmit = p.transmission > 0 && (p.metallic < 1.0f || m.metallic_roughness_texture);
    if (!can_transmit) {
      m.thin_walled = false;
      m.absorption = Rgb(0.0f);
      m.dispersion = Dispersion{};
    }

    if (g.emissiveFactor.size() >= 3) {
      float strength = 1.0f;
      if (const tinygltf::Value* e = extension(g.extensions, "KHR_materials_emissive_strength"))
        strength = float(number(*e, "emissiveStrength", 1.0));
      m.emission = Rgb(float(g.emissiveFactor[0]), float(g.emissiveFactor[1]), float(g.emissiveFactor[2])) * strength;
      m.two_sided_emission = g.doubleSided;
      if (m.emission != Rgb(0.0f))
        m.emission_texture = texture(g.emissiveTexture.index, g.emissiveTexture.texCoord,
                                     g.emissiveTexture.extensions, true, m.name, "emissiveTexture");
    }

    // The material extensions layered over the base (GltfLayers). A value of the wrong type
    // or out of its range is an error naming the material and the key.
    GltfLayers& layers = m.layers;
    GltfLayers::Factors& lf = layers.factors;
    const auto bad = [&](const std::string& extension, const char* key, const std::string& what) {
      throw SceneError(path_, 0, "material '" + m.name + "': " + extension + "." + key + " must be " + what);
    };
    const auto scalar = [&](const tinygltf::Value& e, const std::string& extension, const char* key, float fallback,
                            float lo, float hi) {
      if (!e.Has(key)) return fallback;
      const tinygltf::Value& v = e.Get(key);
      const double x = v.IsNumber() ? v.GetNumberAsDouble() : NAN;
      if (!(x >= lo && x <= hi))
        bad(extension, key, fmt::format("a number in [{:g}, {:g}]", lo, hi));
      return float(x);
    };
    const auto colour = [&](const tinygltf::Value& e, const std::string& extension, const char* key, Rgb fallback) {
      if (!e.Has(key)) return fallback;
      const tinygltf::Value& v = e.Get(key);
      Rgb c;
      if (!v.IsArray() || v.ArrayLen() != 3) bad(extension, key, "an array of 3 numbers in [0, 1]");
      for (int i = 0; i < 3; ++i) {
        const double x = v.Get(i).IsNumber() ? v.Get(i).GetNumberAsDouble() : NAN;
        if (!(x >= 0 && x <= 1)) bad(extension, key, "an array of 3 numbers in [0, 1]");
        c[i] = float(x);
      }
      return c;
    };
    if (const tinygltf::Value* e = extension(g.extensions, "KHR_materials_clearcoat")) {
      const std::string x = "KHR_materials_clearcoat";
      lf.clearcoat = scalar(*e, x, "clearcoatFactor", 0.0f, 0.0f, 1.0f);
      lf.clearcoat_roughness = scalar(*e, x, "clearcoatRoughnessFactor", 0.0f, 0.0f, 1.0f);
      layers.clearcoat_texture = texture_info(*e, "clearcoatTexture", false, m.name);
      layers.clearcoat_roughness_texture = texture_info(*e, "clearcoatRoughnessTexture", false, m.name);
      // The coat's own normal map, on the base's tangents (the extension); without one the
      // coat keeps the normal the base's map starts from.
      layers.clearcoat_normal_texture = texture_info(*e, "clearcoatNormalTexture", false, m.name);
      if (e->Has("clearcoatNormalTexture")) {
        const tinygltf::Value& info = e->Get("clearcoatNormalTexture");
        if (info.Has("scale")) {
          const tinygltf::Value& v = info.Get("scale");
          const double scale = v.IsNumber() ? v.GetNumberAsDouble() : NAN;
          if (!std::isfinite(scale) || !std::isfinite(float(scale))) bad(x, "clearcoatNormalTexture.scale", "a finite number");
          layers.clearcoat_normal_scale = float(scale);
        }
      }
    }
    if (const tinygltf::Value* e = extension(g.extensions, "KHR_materials_sheen")) {
      const std::string x = "KHR_materials_sheen";
      lf.sheen_color = colour(*e, x, "sheenColorFactor", Rgb(0.0f));
      lf.sheen_roughness = scalar(*e, x, "sheenRoughnessFactor", 0.0f, 0.0f, 1.0f);
      layers.sheen_color_texture = texture_info(*e, "sheenColorTexture", true, m.name);
      layers.sheen_roughness_texture = texture_info(*e, "sheenRoughnessTexture", false, m.name);
    }
    if (const tinygltf::Value* e = extension(g.extensions, "KHR_materials_specular")) {
      const std::string x = "KHR_materials_specular";
      lf.specular = scalar(*e, x, "specularFactor", 1.0f, 0.0f, 1.0f);
      // The colour may exceed 1 (F0 = min(f0(ior) · colour, 1)); it must not be negative.
      if (e->Has("specularColorFactor")) {
        const tinygltf::Value& v = e->Get("specularColorFactor");
        if (!v.IsArray() || v.ArrayLen() != 3) bad(x, "specularColorFactor", "an array of 3 numbers >= 0");
        for (int i = 0; i < 3; ++i) {
          const double c = v.Get(i).IsNumber() ? v.Get(i).GetNumberAsDouble() : NAN;
          if (!(c >= 0 && std::isfinite(c))) bad(x, "specularColorFactor", "an array of 3 numbers >= 0");
          lf.specular_color[i] = float(c);
        }
      }
      layers.specular_texture = texture_info(*e, "specularTexture", false, m.name);
      layers.specular_color_texture = texture_info(*e, "specularColorTexture", true, m.name);
    }
    if (const tinygltf::Value* e = extension(g.extensions, "KHR_materials_iridescence")) {
      const std::string x = "KHR_materials_iridescence";
      lf.iridescence = scalar(*e, x, "iridescenceFactor", 0.0f, 0.0f, 1.0f);
      lf.iridescence_ior = scalar(*e, x, "iridescenceIor", 1.3f, 1.0f, 10.0f);
      lf.iridescence_thickness_min = scalar(*e, x, "iridescenceThicknessMinimum", 100.0f, 0.0f, 1e5f);
      lf.iridescence_thickness_max = scalar(*e, x, "iridescenceThicknessMaximum", 400.0f, 0.0f, 1e5f);
      lf.iridescence_thickness = lf.iridescence_thickness_max;
      layers.iridescence_texture = texture_info(*e, "iridescenceTexture", false, m.name);
      layers.iridescence_thickness_texture = texture_info(*e, "iridescenceThicknessTexture", false, m.name);
    }
    if (extension(g.extensions, "KHR_materials_unlit")) {
      // Unlit: the surface shows its base colour (times its texture) and scatters no light. It
      // is emission of that colour, seen by every ray, on both sides where double-sided.
      lf.unlit = true;
      m.emission = p.base_color;
      m.emission_texture = m.color_texture;
      m.two_sided_emission = g.doubleSided;
      unlit_phong(m);
    }

    if (g.alphaMode == "MASK") {
      m.alpha_mode = AlphaMode::Mask;
      m.alpha_cutoff = float(g.alphaCutoff);
    } else if (g.alphaMode == "BLEND") {
      m.alpha_mode = AlphaMode::Blend;
    }
    m.alpha = alpha;
    // A volume is entered through its front and left through its back, so its boundary is
    // never culled: KHR_materials_volume makes doubleSided irrelevant to it.
    if (m.pbr.transmission > 0 && !m.thin_walled) m.cull_back_faces = false;
    const auto finite = [](float x) { return std::isfinite(x); };
    if (!is_finite(m.color) || !is_finite(m.specular_color) || !is_finite(m.emission) || !is_finite(m.absorption) ||
        !is_finite(m.transmission_color) || !finite(m.kd) || !finite(m.ks) || !finite(m.shininess) ||
        !finite(m.transmittance) || !finite(m.ior) || !finite(m.alpha) || !finite(m.alpha_cutoff) ||
        (m.dispersion.dispersive() && !finite(m.dispersion.abbe)))
      throw SceneError(path_, 0, "material '" + m.name + "' has a value that is not finite as a float");
    return m;
  }

 private:
  std::shared_ptr<const Texture> texture_info(const tinygltf::Value& object, const char* key, bool srgb,
                                              const std::string& material) {
    if (!object.Has(key)) return nullptr;
    const tinygltf::Value& info = object.Get(key);
    const int index = int(number(info, "index", -1));
    const int tex_coord = int(number(info, "texCoord", 0));
    const tinygltf::Value* transform = nullptr;
    if (info.Has("extensions") && info.Get("extensions").Has("KHR_texture_transform"))
      transform = &info.Get("extensions").Get("KHR_texture_transform");
    return mapped(texture(index, srgb, material), tex_coord, transform, material, key);
  }

  std::shared_ptr<const Texture> texture(int index, int tex_coord, const tinygltf::ExtensionMap& extensions,
                                         bool srgb, const std::string& material, const char* slot) {
    return mapped(texture(index, srgb, material), tex_coord, extension(extensions, "KHR_texture_transform"), material,
                  slot);
  }

  // The image texture as a material slot reads it: through coordinate set `tex_coord` and
  // KHR_texture_transform (which may override the set), where either differs from the
  // plain image.
  std::shared_ptr<const Texture> mapped(std::shared_ptr<const Texture> image, int tex_coord,
                                        const tinygltf::Value* transform, const std::string& material,
                                        const char* slot) {
    if (!image) return nullptr;
    const std::string where = "material '" + material + "' " + slot;
    UvTransform uv;
    if (transform) {
      const auto pair = [&](const char* key, float fallback, float out[2]) {
        out[0] = out[1] = fallback;
        if (!transform->Has(key)) return;
        const tinygltf::Value& v = transform->Get(key);
        if (!v.IsArray() || v.ArrayLen() != 2 || !v.Get(0).IsNumber() || !v.Get(1).IsNumber())
          throw SceneError(path_, 0, where + " KHR_texture_transform " + key + " must be an array of two numbers");
        out[0] = float(v.Get(0).GetNumberAsDouble());
        out[1] = float(v.Get(1).GetNumberAsDouble());
      };
      float offset[2], scale[2];
      pair("offset", 0.0f, offset);
      pair("scale", 1.0f, scale);
      float rotation = 0.0f;
      if (transform->Has("rotation")) {
        if (!transform->Get("rotation").IsNumber())
          throw SceneError(path_, 0, where + " KHR_texture_transform rotation must be a number");
        rotation = float(transform->Get("rotation").GetNumberAsDouble());
      }
      if (transform->Has("texCoord")) {
        if (!transform->Get("texCoord").IsInt() || transform->Get("texCoord").GetNumberAsInt() < 0)
          throw SceneError(path_, 0, where + " KHR_texture_transform texCoord must be a non-negative integer");
        tex_coord = transform->Get("texCoord").GetNumberAsInt();
      }
      if (!std::isfinite(offset[0]) || !std::isfinite(offset[1]) || !std::isfinite(scale[0]) ||
          !std::isfinite(scale[1]) || !std::isfinite(rotation))
        throw SceneError(path_, 0, where + " KHR_texture_transform has a value that is not finite");
      uv = UvTransform::from(offset[0], offset[1], rotation, scale[0], scale[1]);
    }
    if (tex_coord < 0) throw SceneError(path_, 0, where + " texCoord must be a non-negative integer");
    if (tex_coord >= kTexCoordSets) {
      warn_once("textures on TEXCOORD_" + std::to_string(kTexCoordSets) + " and above use TEXCOORD_0 instead");
      tex_coord = 0;
    }
    if (tex_coord == 0 && uv.identity()) return image;
    return std::make_shared<MappedTexture>(std::move(image), tex_coord, uv);
  }

  std::shared_ptr<const Texture> texture(int index, bool srgb, const std::string& material) {
    if (index < 0) return nullptr;
    if (size_t(index) >= model_.textures.size())
      throw SceneError(path_, 0, "material '" + material + "' uses texture " + std::to_string(index) +
                                     ", which does not exist");
    const tinygltf::Texture& t = model_.textures[size_t(index)];
    if (t.source < 0 || size_t(t.source) >= model_.images.size()) {
      warn_once("a texture without a supported image source is ignored");
      return nullptr;
    }
    TextureSampling sampling;
    if (t.sampler >= 0 && size_t(t.sampler) < model_.samplers.size()) {
      const tinygltf::Sampler& sampler = model_.samplers[size_t(t.sampler)];
      sampling.wrap_s = sampler_wrap(sampler.wrapS);
      sampling.wrap_t = sampler_wrap(sampler.wrapT);
      sampling.nearest = sampler.magFilter == TINYGLTF_TEXTURE_FILTER_NEAREST;
    }
    const std::string key = path_ + "#" + std::to_string(t.source) + "/" + std::to_string(int(sampling.wrap_s)) +
                            std::to_string(int(sampling.wrap_t)) + (sampling.nearest ? "n" : "l");
    const auto cached = cache_.find(key + (srgb ? "s" : "d"));
    if (cached != cache_.end()) return cached->second;
    const tinygltf::Image& image = model_.images[size_t(t.source)];
    const std::string label = image.uri.empty() ? "image " + std::to_string(t.source) : image.uri;
    const auto bytes = images_.bytes.find(t.source);
    if (bytes == images_.bytes.end() || bytes->second.empty())
      throw SceneError(path_, 0, "texture image " + label + " has no data");
    std::string hint = "image.png";
    if (image.mimeType == "image/jpeg") hint = "image.jpg";
    else if (!image.uri.empty() && image.uri.find("data:") != 0) hint = fs::path(image.uri).filename().string();
    else if (image.uri.find("data:image/jpeg") == 0) hint = "image.jpg";
    std::shared_ptr<const Texture> result;
    try {
      result = texture_from_encoded_image(path_ + "#" + std::to_string(t.source), hint, bytes->second.data(),
                                          bytes->second.size(), srgb, sampling);
    } catch (const std::exception& e) {
      throw SceneError(path_, 0, "texture image " + label + ": " + e.what());
    }
    cache_.emplace(key + (srgb ? "s" : "d"), result);
    return result;
  }

  const tinygltf::Model& model_;
  const EncodedImages& images_;
  const std::string& path_;
  std::map<std::string, std::shared_ptr<const Texture>> cache_;
};

Affine3 node_transform(const tinygltf::Node& node) {
  if (node.matrix.size() == 16) {
    Affine3 a;
    // glTF matrices are column-major.
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 4; ++c) a.m[r][c] = float(node.matrix[size_t(c) * 4 + size_t(r)]);
    return a;
  }
  Affine3 t, r, s;
  if (node.translation.size() == 3)
    t = Affine3::translation({float(node.translation[0]), float(node.translation[1]), float(node.translation[2])});
  if (node.rotation.size() == 4) {
    double x = node.rotation[0], y = node.rotation[1], z = node.rotation[2], w = node.rotation[3];
    const double len = std::sqrt(x * x + y * y + z * z + w * w);
    if (len > 0) x /= len, y /= len, z /= len, w /= len;
    r = Affine3::rotation(float(x), float(y), float(z), float(w));
  }
  if (node.scale.size() == 3) s = Affine3::scaling({float(node.scale[0]), float(node.scale[1]), float(node.scale[2])});
  return t * r * s;
}

// The primitive's KHR_draco_mesh_compression stream, decoded: each attribute the extension
// names, with the component count and normalisation of the primitive's accessor for it.
DracoPrimitive read_draco(const tinygltf::Model& model, const AccessorReader& reader, const tinygltf::Primitive& prim,
                          const tinygltf::Value& ext, const std::string& mesh_name) {
  const std::string where = "mesh '" + mesh_name + "' KHR_draco_mesh_compression";
  if (!ext.Has("bufferView") || !ext.Get("bufferView").IsInt())
    throw SceneError(reader.path(), 0, where + " bufferView must be an integer");
  const int view_index = ext.Get("bufferView").GetNumberAsInt();
  if (view_index < 0 || size_t(view_index) >= model.bufferViews.size())
    throw SceneError(reader.path(), 0, where + " bufferView " + std::to_string(view_index) + " does not exist");
  const tinygltf::BufferView& view = model.bufferViews[size_t(view_index)];
  if (view.buffer < 0 || size_t(view.buffer) >= model.buffers.size() ||
      view.byteOffset + view.byteLength > model.buffers[size_t(view.buffer)].data.size())
    throw SceneError(reader.path(), 0, where + " bufferView reaches past the end of its buffer");
  if (!ext.Has("attributes") || !ext.Get("attributes").IsObject())
    throw SceneError(reader.path(), 0, where + " attributes must be an object");
  const tinygltf::Value& ids = ext.Get("attributes");
  std::map<std::string, DracoAttributeRequest> requests;
  for (const auto& [name, accessor] : prim.attributes) {
    if (!ids.Has(name)) continue;
    if (!ids.Get(name).IsInt()) throw SceneError(reader.path(), 0, where + " attributes." + name + " must be an integer");
    const int components = reader.components(accessor);  // also checks that the accessor exists
    requests[name] = {ids.Get(name).GetNumberAsInt(), components, model.accessors[size_t(accessor)].normalized};
  }
  if (!requests.count("POSITION")) throw SceneError(reader.path(), 0, where + " does not compress POSITION");
  try {
    return decode_draco_primitive(model.buffers[size_t(view.buffer)].data.data() + view.byteOffset, view.byteLength,
                                  requests);
  } catch (const std::exception& e) {
    throw SceneError(reader.path(), 0, where + ": " + e.what());
  }
}

// One glTF mesh (all its triangle primitives) as one TriangleMesh in object space, with a
// material per triangle where its primitives differ. `tangent_set(material)` is the
// texture-coordinate set of the material's normal map, or −1 where it has none: those
// triangles need tangents, the file's or MikkTSpace's.
TriangleMesh read_mesh(const tinygltf::Model& model, int mesh_index, const AccessorReader& reader,
                       uint32_t default_material, uint32_t material_base,
                       const std::function<int(uint32_t)>& tangent_set) {
  const tinygltf::Mesh& gm = model.meshes[size_t(mesh_index)];
  TriangleMesh mesh;
  mesh.name = gm.name.empty() ? "mesh" + std::to_string(mesh_index) : gm.name;
  // The per-vertex channels a primitive may carry, and the value a primitive without one
  // gives its vertices beside primitives that have it.
  struct Part {
    std::vector<float> positions, normals, tangents, colors;
    std::vector<float> uvs[kTexCoordSets];
    std::vector<uint32_t> indices;
    uint32_t material;
  };
  std::vector<Part> parts;
  bool any_normals = false, any_tangents = false, all_tangents = true, any_colors = false;
  bool any_uvs[kTexCoordSets] = {};
  for (const tinygltf::Primitive& prim : gm.primitives) {
    const int mode = prim.mode < 0 ? TINYGLTF_MODE_TRIANGLES : prim.mode;
    if (mode != TINYGLTF_MODE_TRIANGLES && mode != TINYGLTF_MODE_TRIANGLE_STRIP && mode != TINYGLTF_MODE_TRIANGLE_FAN) {
      warn_once("points and lines are not rendered");
      continue;
    }
    const auto pos = prim.attributes.find("POSITION");
    if (pos == prim.attributes.end()) continue;
    if (!prim.targets.empty()) warn_once("morph targets are ignored (the base shape is drawn)");
    Part part;
    // KHR_draco_mesh_compression: the attributes it lists, and the indices, come from its
    // Draco stream; any others from their accessors.
    std::optional<DracoPrimitive> draco;
    if (const tinygltf::Value* d = extension(prim.extensions, "KHR_draco_mesh_compression"))
      draco = read_draco(model, reader, prim, *d, mesh.name);
    const auto attribute = [&](const std::string& name, int components) {
      if (draco) {
        const auto found = draco->attributes.find(name);
        if (found != draco->attributes.end()) return found->second;
      }
      return reader.floats(prim.attributes.at(name), components);
    };
    part.positions = attribute("POSITION", 3);
    const size_t vertices = part.positions.size() / 3;
    const auto channel = [&](const std::string& name, int components, std::vector<float>& out) {
      const auto a = prim.attributes.find(name);
      if (a == prim.attributes.end()) return;
      out = attribute(name, components);
      if (out.size() != size_t(components) * vertices) reader.fail(a->second, name + " and POSITION counts differ");
    };
    channel("NORMAL", 3, part.normals);
    channel("TANGENT", 4, part.tangents);
    for (int k = 0; k < kTexCoordSets; ++k) channel("TEXCOORD_" + std::to_string(k), 2, part.uvs[k]);
    if (prim.attributes.count("TEXCOORD_" + std::to_string(kTexCoordSets)))
      warn_once("only TEXCOORD_0 to TEXCOORD_" + std::to_string(kTexCoordSets - 1) + " are read");
    if (const auto c = prim.attributes.find("COLOR_0"); c != prim.attributes.end()) {
      // VEC3 or VEC4, float or normalised unsigned integers (glTF §3.7.2.1); RGB is opaque.
      const int components = reader.components(c->second);
      if (components != 3 && components != 4) reader.fail(c->second, "COLOR_0 must be VEC3 or VEC4");
      const std::vector<float> values = attribute("COLOR_0", components);
      if (values.size() != size_t(components) * vertices) reader.fail(c->second, "COLOR_0 and POSITION counts differ");
      part.colors.assign(4 * vertices, 1.0f);
      for (size_t v = 0; v < vertices; ++v)
        for (int k = 0; k < components; ++k) part.colors[4 * v + k] = values[size_t(components) * v + k];
    }
    std::vector<uint32_t> order;
    if (draco) {
      order = std::move(draco->indices);
      for (uint32_t i : order)
        if (i >= vertices) throw SceneError(reader.path(), 0, "mesh '" + mesh.name + "': a Draco index is not a vertex");
    } else if (prim.indices >= 0) {
      order = reader.indices(prim.indices);
      for (uint32_t i : order)
        if (i >= vertices) reader.fail(prim.indices, "index " + std::to_string(i) + " is not a vertex");
    } else {
      order.resize(vertices);
      for (size_t i = 0; i < vertices; ++i) order[i] = uint32_t(i);
    }
    if (mode == TINYGLTF_MODE_TRIANGLES) {
      order.resize(order.size() / 3 * 3);
      part.indices = std::move(order);
    } else {
      for (size_t i = 2; i < order.size(); ++i) {
        if (mode == TINYGLTF_MODE_TRIANGLE_FAN)
          part.indices.insert(part.indices.end(), {order[0], order[i - 1], order[i]});
        else if (i % 2 == 0)
          part.indices.insert(part.indices.end(), {order[i - 2], order[i - 1], order[i]});
        else
          part.indices.insert(part.indices.end(), {order[i - 1], order[i - 2], order[i]});
      }
    }
    part.material = prim.material >= 0 && size_t(prim.material) < model.materials.size()
                        ? material_base + uint32_t(prim.material)
                        : default_material;
    any_normals |= !part.normals.empty();
    // The file's tangents count only where there are normals for them to be relative to.
    if (part.normals.empty()) part.tangents.clear();
    any_tangents |= !part.tangents.empty();
    all_tangents &= !part.tangents.empty();
    any_colors |= !part.colors.empty();
    for (int k = 0; k < kTexCoordSets; ++k) any_uvs[k] |= !part.uvs[k].empty();
    parts.push_back(std::move(part));
  }
  bool uniform_material = true;
  for (const Part& p : parts) uniform_material &= p.material == parts.front().material;
  mesh.material = parts.empty() ? default_material : parts.front().material;
  int last_set = -1;
  for (int k = 0; k < kTexCoordSets; ++k)
    if (any_uvs[k]) last_set = k;
  if (last_set > 0) mesh.extra_uv_sets.resize(size_t(last_set));
  const auto uv_channel = [&](int k) -> std::vector<float>& { return k == 0 ? mesh.uvs : mesh.extra_uv_sets[size_t(k - 1)]; };
  // Appends vertex v of `part`, with normal `n` (or its own), to the mesh.
  const auto append_vertex = [&](const Part& part, size_t v, const Vec3* n) {
    mesh.positions.push_back({part.positions[3 * v], part.positions[3 * v + 1], part.positions[3 * v + 2]});
    if (any_normals) {
      if (n) {
        mesh.normals.push_back(*n);
      } else {
        const Vec3 given(part.normals[3 * v], part.normals[3 * v + 1], part.normals[3 * v + 2]);
        const float len = length(given);
        mesh.normals.push_back(len > 0 && std::isfinite(len) ? given / len : Vec3(0, 0, 1));
      }
    }
    for (int k = 0; k <= last_set; ++k) {
      if (!any_uvs[k]) continue;
      std::vector<float>& out = uv_channel(k);
      if (part.uvs[k].empty()) out.insert(out.end(), {0.0f, 0.0f});
      else out.insert(out.end(), {part.uvs[k][2 * v], part.uvs[k][2 * v + 1]});
    }
    if (any_tangents && all_tangents)
      mesh.tangents.insert(mesh.tangents.end(), part.tangents.begin() + 4 * v, part.tangents.begin() + 4 * v + 4);
    if (any_colors) {
      if (part.colors.empty()) mesh.colors.insert(mesh.colors.end(), {1.0f, 1.0f, 1.0f, 1.0f});
      else mesh.colors.insert(mesh.colors.end(), part.colors.begin() + 4 * v, part.colors.begin() + 4 * v + 4);
    }
  };
  for (Part& part : parts) {
    const uint32_t base = uint32_t(mesh.positions.size());
    const size_t vertices = part.positions.size() / 3;
    if (any_normals && part.normals.empty()) {
      // glTF: a primitive without normals is flat-shaded. Beside smooth primitives in one
      // mesh, give each of its triangles its own three vertices with the face normal.
      for (size_t t = 0; t + 2 < part.indices.size(); t += 3) {
        Vec3 p[3];
        for (int k = 0; k < 3; ++k) {
          const size_t v = part.indices[t + k];
          p[k] = {part.positions[3 * v], part.positions[3 * v + 1], part.positions[3 * v + 2]};
        }
        Vec3 n = cross(p[1] - p[0], p[2] - p[0]);
        n = length(n) > 0 ? normalize(n) : Vec3(0, 0, 1);
        for (int k = 0; k < 3; ++k) {
          mesh.indices.push_back(uint32_t(mesh.positions.size()));
          append_vertex(part, part.indices[t + k], &n);
        }
      }
    } else {
      for (size_t v = 0; v < vertices; ++v) append_vertex(part, v, nullptr);
      for (uint32_t i : part.indices) mesh.indices.push_back(base + i);
    }
    if (!uniform_material)
      mesh.triangle_materials.insert(mesh.triangle_materials.end(),
                                     (mesh.indices.size() / 3) - mesh.triangle_materials.size(), part.material);
  }
  for (const Vec3& p : mesh.positions)
    if (!is_finite(p)) throw SceneError("", 0, "mesh '" + mesh.name + "' has a non-finite vertex position");
  for (float& t : mesh.tangents)
    if (!std::isfinite(t)) t = 0;  // a broken tangent leaves its triangle's normal map off
  // Tangents where a normal map needs them and the file has none (glTF §3.7.2.1: MikkTSpace).
  if (mesh.tangents.empty()) {
    int set = -1;
    for (size_t t = 0; t < mesh.triangle_count() && set < 0; ++t) set = tangent_set(mesh.material_of(t));
    if (set >= 0) {
      if (set > last_set || !any_uvs[set])
        warn_once("a normal map on a texture-coordinate set the mesh does not have is not applied");
      else
        generate_mikktspace_tangents(mesh, set);
    }
  }
  return mesh;
}

// The mesh moved into world space by `m`: points by m, normals by its inverse transpose,
// and the winding reversed where m mirrors, so that the front stays the front (glTF §3.7.4).
void transform_mesh(TriangleMesh& mesh, const Affine3& m) {
  for (Vec3& p : mesh.positions) p = m.point(p);
  if (!mesh.normals.empty()) {
    const Affine3 inverse = m.inverse();
    for (Vec3& n : mesh.normals) {
      const Vec3 t = inverse.transposed_vector(n);
      const float len = length(t);
      n = len > 0 && std::isfinite(len) ? t / len : n;
    }
  }
  // Tangents move with the surface; under a mirror, cross(n, t) turns round, and so does the
  // bitangent sign that corrects it.
  const bool mirrors = m.determinant() < 0;
  for (size_t v = 0; 4 * v + 3 < mesh.tangents.size(); ++v) {
    float* t = &mesh.tangents[4 * v];
    const Vec3 moved = m.vector({t[0], t[1], t[2]});
    const float len = length(moved);
    const Vec3 unit = len > 0 && std::isfinite(len) ? moved / len : Vec3(0.0f);
    t[0] = unit.x, t[1] = unit.y, t[2] = unit.z;
    if (mirrors) t[3] = -t[3];
  }
  if (mirrors)
    for (size_t t = 0; t + 2 < mesh.indices.size(); t += 3) std::swap(mesh.indices[t + 1], mesh.indices[t + 2]);
}

struct Placement {
  int index;  // mesh, camera or light
  Affine3 world;
};

struct NodeWalk {
  std::vector<Placement> meshes, cameras, lights;
};

// Deeper than any modelling tool nests, shallow enough for the recursion's stack.
constexpr int kMaxNodeDepth = 1000;

// on_path: the nodes from the root to this one; meeting one of them again is a cycle, while
// a node reached twice by different paths (an instance) is not.
void walk(const tinygltf::Model& model, int node_index, const Affine3& parent, int depth, NodeWalk& out,
          const std::string& path, std::vector<char>& on_path) {
  if (node_index < 0 || size_t(node_index) >= model.nodes.size())
    throw SceneError(path, 0, "node " + std::to_string(node_index) + " does not exist");
  if (on_path[size_t(node_index)])
    throw SceneError(path, 0, "the node hierarchy has a cycle (node " + std::to_string(node_index) + " is its own ancestor)");
  if (depth > kMaxNodeDepth)
    throw SceneError(path, 0, "node hierarchy deeper than " + std::to_string(kMaxNodeDepth) + " levels");
  on_path[size_t(node_index)] = 1;
  const tinygltf::Node& node = model.nodes[size_t(node_index)];
  const Affine3 world = parent * node_transform(node);
  if (node.mesh >= 0) {
    if (size_t(node.mesh) >= model.meshes.size()) throw SceneError(path, 0, "node refers to a missing mesh");
    if (node.skin >= 0) warn_once("skins are ignored (meshes are drawn in their bind pose)");
    out.meshes.push_back({node.mesh, world});
  }
  if (node.camera >= 0 && size_t(node.camera) < model.cameras.size()) out.cameras.push_back({node.camera, world});
  if (const tinygltf::Value* l = extension(node.extensions, "KHR_lights_punctual")) {
    const int light = int(number(*l, "light", -1));
    if (light >= 0 && size_t(light) < model.lights.size()) out.lights.push_back({light, world});
  }
  for (int child : node.children) walk(model, child, world, depth + 1, out, path, on_path);
  on_path[size_t(node_index)] = 0;
}

// Returns false, with a warning, for a camera durer cannot use (the scene is framed instead).
bool set_camera(const tinygltf::Camera& gc, const Affine3& world, Scene& scene, const std::string& path) {
  const tinygltf::PerspectiveCamera& p = gc.perspective;
  // glTF's yfov spans the image height and must lie in (0, pi); durer's fov spans the
  // shorter axis. An aspect ratio sets the height from the width, within durer's limits.
  if (!(p.yfov > 0 && p.yfov < M_PI)) throw SceneError(path, 0, "camera yfov must be in (0, pi) radians");
  RenderSettings& s = scene.settings;
  int height = s.height;
  if (p.aspectRatio > 0) {
    const double h = std::round(double(s.width) / p.aspectRatio);
    if (!(h >= 1 && h <= 65536)) throw SceneError(path, 0, "camera aspectRatio gives an image height outside [1, 65536]");
    height = int(h);
  }
  // The camera looks down its local -z with +y up.
  const Vec3 from = world.point({0, 0, 0}), forward = world.vector({0, 0, -1}), up = world.vector({0, 1, 0});
  if (!is_finite(from) || !(length(forward) > 0) || !is_finite(forward) || !(length(cross(forward, up)) > 0) ||
      !is_finite(up)) {
    warn_once("a camera whose node transform leaves it no view direction is ignored (the scene is framed instead)");
    return false;
  }
  s.height = height;
  double fov = p.yfov;
  if (s.width < s.height) fov = 2.0 * std::atan(std::tan(p.yfov * 0.5) * double(s.width) / double(s.height));
  scene.camera.fov_degrees = float(fov * 180.0 / M_PI);
  scene.camera.from = from;
  scene.camera.at = from + normalize(forward);
  scene.camera.up = normalize(up);
  scene.camera.hither = float(std::isfinite(p.znear) ? std::max(0.0, p.znear) : 0.0);
  return true;
}

void add_light(const tinygltf::Light& gl, const Affine3& world, Scene& scene) {
  Rgb color(1.0f);
  if (gl.color.size() >= 3) color = {float(gl.color[0]), float(gl.color[1]), float(gl.color[2])};
  const float intensity = float(gl.intensity);
  PointLight light;
  light.intensity = color * intensity;
  if (gl.type == "directional") {
    // Lux: E = I cos(theta), the same everywhere; the light travels down the node's -z.
    light.directional = true;
    light.direction = normalize(world.vector({0, 0, -1}));
  } else {
    // Candela (lm/sr): E = I cos(theta) / r^2 from the node's origin.
    light.position = world.point({0, 0, 0});
    light.falloff = true;
    if (gl.type == "spot") {
      light.spot_direction = normalize(world.vector({0, 0, -1}));
      light.cos_inner = float(std::cos(gl.spot.innerConeAngle));
      light.cos_outer = float(std::cos(gl.spot.outerConeAngle));
    }
  }
  if (!is_finite(light.intensity) || !(max_abs_component(light.position) <= kMaxSceneNumber) ||
      !is_finite(light.direction) || !is_finite(light.spot_direction) || !std::isfinite(light.cos_inner) ||
      !std::isfinite(light.cos_outer)) {
    warn_once("a light that is not finite (its values or its node transform) is skipped");
    return;
  }
  scene.point_lights.push_back(light);
}

// Positions must be finite and within kMaxSceneNumber after the node transforms (the fuzz
// target found NaN and overflowing ones); vertex normals that are not finite are dropped.
void check_geometry(Scene& scene, const std::string& path) {
  for (TriangleMesh& mesh : scene.meshes) {
    for (const Vec3& p : mesh.positions)
      if (!(max_abs_component(p) <= kMaxSceneNumber))
        throw SceneError(path, 0, "mesh '" + mesh.name + "' has a vertex that is not finite or beyond 1e17");
    for (const Vec3& n : mesh.normals)
      if (!is_finite(n)) {
        warn_once("vertex normals that are not finite are dropped (the mesh is flat-shaded)");
        mesh.normals.clear();
        break;
      }
  }
  for (const MeshInstance& instance : scene.instances)
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 4; ++c)
        if (!(std::fabs(instance.object_to_world.m[r][c]) <= kMaxSceneNumber))
          throw SceneError(path, 0, "a node transform is not finite or beyond 1e17");
}

// File-system callbacks for read_gltf_file: the glTF itself and the files inside its folder.
// tinygltf opens a buffer or image as its folder (GetBaseDir: up to the last '/'), a '/' and
// the URI (tiny_gltf.h FindFile, JoinPath); a URI that is absolute or has a '..' component
// is refused here, before anything is opened, and kept for the error message.
struct GltfFolder {
  std::string gltf;     // the glTF file, as given
  std::string folder;   // its folder, as tinygltf joins it; empty: the working folder
  std::string refused;  // the first URI refused
};

bool inside_gltf_folder(const std::string& path, GltfFolder& files) {
  if (path == files.gltf) return true;
  std::string uri = path;
  if (!files.folder.empty()) {
    const std::string prefix = files.folder.back() == '/' ? files.folder : files.folder + "/";
    uri = path.rfind(prefix, 0) == 0 ? path.substr(prefix.size()) : path;
  }
  bool escapes = uri.empty() || uri.front() == '/';
  for (const fs::path& part : fs::path(uri)) escapes = escapes || part == "..";
  if (escapes && files.refused.empty()) files.refused = uri;
  return !escapes;
}

bool folder_file_exists(const std::string& path, void* files) {
  return inside_gltf_folder(path, *static_cast<GltfFolder*>(files)) && tinygltf::FileExists(path, nullptr);
}

bool folder_file_read(std::vector<unsigned char>* out, std::string* error, const std::string& path, void* files) {
  if (!inside_gltf_folder(path, *static_cast<GltfFolder*>(files))) {
    if (error) *error += "'" + path + "' is outside the glTF's folder\n";
    return false;
  }
  return tinygltf::ReadWholeFile(out, error, path, nullptr);
}

// File-system callbacks for read_gltf_memory: nothing exists, nothing can be read.
bool no_file_exists(const std::string&, void*) { return false; }
std::string unexpanded_path(const std::string& path, void*) { return path; }
bool no_file_read(std::vector<unsigned char>*, std::string* error, const std::string& path, void*) {
  if (error) *error += "cannot read '" + path + "': this glTF is read from memory\n";
  return false;
}
bool no_file_written(std::string* error, const std::string&, const std::vector<unsigned char>&, void*) {
  if (error) *error += "writing is not supported\n";
  return false;
}

Scene scene_from_model(tinygltf::Model& model, const EncodedImages& images, const std::string& path,
                       const std::vector<std::string>& ignored_extensions);

void report_load(bool ok, std::string error, std::string warning, const std::string& path) {
  while (!error.empty() && (error.back() == '\n' || error.back() == ' ')) error.pop_back();
  if (!ok) throw SceneError(path, 0, "glTF: " + (error.empty() ? std::string("cannot read the file") : error));
  if (!warning.empty()) {
    while (!warning.empty() && warning.back() == '\n') warning.pop_back();
    spdlog::warn("{}: {}", path, warning);
  }
}

}  // namespace

namespace {

// tinygltf is packaged without Draco, and refuses a primitive whose `indices` accessor has no
// bufferView, which is how KHR_draco_mesh_compression files declare the indices the Draco
// stream holds. The JSON is handed over with those `indices` removed (read_mesh takes the
// indices from the stream). Returns false when the file uses no Draco.
bool strip_draco_indices(std::string& json) {
  if (json.find("KHR_draco_mesh_compression") == std::string::npos) return false;
  nlohmann::json doc = nlohmann::json::parse(json, nullptr, false);
  if (doc.is_discarded() || !doc.is_object() || !doc.contains("meshes") || !doc["meshes"].is_array()) return false;
  bool changed = false;
  for (auto& mesh : doc["meshes"]) {
    if (!mesh.is_object() || !mesh.contains("primitives") || !mesh["primitives"].is_array()) continue;
    for (auto& prim : mesh["primitives"]) {
      if (!prim.is_object() || !prim.contains("extensions") || !prim["extensions"].is_object() ||
          !prim["extensions"].contains("KHR_draco_mesh_compression") || !prim.contains("indices"))
        continue;
      prim.erase("indices");
      changed = true;
    }
  }
  if (changed) json = doc.dump();
  return changed;
}

// The same for a .glb: its JSON chunk rewritten, the chunks after it kept as they are.
bool strip_draco_indices_glb(std::string& glb) {
  const auto u32 = [&](size_t at) {
    uint32_t v = 0;
    std::memcpy(&v, glb.data() + at, 4);
    return v;
  };
  if (glb.size() < 20 || glb.compare(0, 4, "glTF") != 0 || u32(16) != 0x4E4F534Au) return false;  // "JSON"
  const size_t length = u32(12);
  if (20 + length > glb.size()) return false;
  std::string json = glb.substr(20, length);
  if (!strip_draco_indices(json)) return false;
  while (json.size() % 4) json.push_back(' ');  // chunks are 4-byte aligned, JSON padded with spaces
  std::string out = glb.substr(0, 12);
  const uint32_t json_length = uint32_t(json.size()), json_type = 0x4E4F534Au;
  out.append(reinterpret_cast<const char*>(&json_length), 4);
  out.append(reinterpret_cast<const char*>(&json_type), 4);
  out += json;
  out += glb.substr(20 + length);
  const uint32_t total = uint32_t(out.size());
  std::memcpy(out.data() + 8, &total, 4);
  glb = std::move(out);
  return true;
}

}  // namespace

Scene read_gltf_file(const std::string& path, const std::vector<std::string>& ignored_extensions) {
  tinygltf::Model model;
  tinygltf::TinyGLTF loader;
  EncodedImages images;
  images.model = &model;
  loader.SetImageLoader(keep_encoded_image, &images);
  // Paths are not expanded (tinygltf's default expands ~ and $VARIABLES) and stay in the folder.
  GltfFolder files{path, path.find_last_of('/') == std::string::npos ? "" : path.substr(0, path.find_last_of('/')), ""};
  loader.SetFsCallbacks({folder_file_exists, unexpanded_path, folder_file_read, no_file_written, &files});
  std::string error, warning;
  std::string ext = fs::path(path).extension().string();
  for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  bool ok;
  const bool binary = ext == ".glb";
  // The file is mapped, not read: tinygltf copies a glb's binary chunk into its buffer once,
  // and nothing else copies the bytes. Where it cannot be mapped, tinygltf's own loader
  // opens it and says why it cannot.
  std::optional<MappedFile> mapped;
  try {
    mapped.emplace(path);
  } catch (const SceneError&) {
  }
  if (mapped) {
    std::string_view bytes = mapped->bytes();
    // A copy to edit only where Draco primitives may need their placeholder indices removed.
    std::string stripped;
    if (bytes.find("KHR_draco_mesh_compression") != std::string_view::npos) {
      stripped.assign(bytes);
      if (binary ? strip_draco_indices_glb(stripped) : strip_draco_indices(stripped)) bytes = stripped;
    }
    if (bytes.size() > std::numeric_limits<unsigned int>::max()) throw SceneError(path, 0, "glTF: too large");
    ok = binary ? loader.LoadBinaryFromMemory(&model, &error, &warning, reinterpret_cast<const unsigned char*>(bytes.data()),
                                              unsigned(bytes.size()), files.folder)
                : loader.LoadASCIIFromString(&model, &error, &warning, bytes.data(), unsigned(bytes.size()), files.folder);
    mapped.reset();
  } else {
    ok = binary ? loader.LoadBinaryFromFile(&model, &error, &warning, path)
                : loader.LoadASCIIFromFile(&model, &error, &warning, path);
  }
  if (!files.refused.empty())
    throw SceneError(path, 0, "URI '" + files.refused + "' leaves the glTF's folder (an absolute path or '..'); " +
                                  "buffers and images must lie in the folder or below it");
  report_load(ok, error, warning, path);
  Scene scene = scene_from_model(model, images, path, ignored_extensions);
  // The files beside the glTF that it loaded: external buffers and images.
  scene.input_files.push_back(path);
  const fs::path folder = fs::path(path).parent_path();
  for (const tinygltf::Buffer& b : model.buffers)
    if (!b.uri.empty() && b.uri.rfind("data:", 0) != 0) scene.input_files.push_back((folder / b.uri).lexically_normal().string());
  for (const tinygltf::Image& i : model.images)
    if (!i.uri.empty() && i.uri.rfind("data:", 0) != 0) scene.input_files.push_back((folder / i.uri).lexically_normal().string());
  return scene;
}

Scene read_gltf_memory(std::string_view bytes, const std::string& name) {
  if (bytes.size() > std::numeric_limits<unsigned int>::max()) throw SceneError(name, 0, "glTF: too large");
  tinygltf::Model model;
  tinygltf::TinyGLTF loader;
  EncodedImages images;
  images.model = &model;
  loader.SetImageLoader(keep_encoded_image, &images);
  loader.SetFsCallbacks({no_file_exists, unexpanded_path, no_file_read, no_file_written, nullptr});
  std::string error, warning;
  const bool binary = bytes.size() >= 4 && bytes.substr(0, 4) == "glTF";
  const bool ok =
      binary ? loader.LoadBinaryFromMemory(&model, &error, &warning, reinterpret_cast<const unsigned char*>(bytes.data()),
                                           unsigned(bytes.size()), "")
             : loader.LoadASCIIFromString(&model, &error, &warning, bytes.data(), unsigned(bytes.size()), "");
  report_load(ok, error, warning, name);
  return scene_from_model(model, images, name, {});
}

namespace {

Scene scene_from_model(tinygltf::Model& model, const EncodedImages& images, const std::string& path,
                       const std::vector<std::string>& ignored_extensions) {
  check_extensions(model, path, ignored_extensions);
  if (!model.animations.empty()) warn_once("animations are ignored (the rest pose is drawn)");

  Scene scene;
  scene.source = path;
  scene.background = Rgb(0.5f);  // the sample viewer's neutral grey, not black: glass shows against it
  MaterialReader materials(model, images, path);
  for (const tinygltf::Material& m : model.materials) scene.materials.push_back(materials.read(m));
  const uint32_t default_material = uint32_t(scene.materials.size());
  {
    Material plain;  // glTF's default material: white, rough, not metallic
    plain.model = MaterialModel::Gltf;
    plain.from_pbr = true;
    plain.pbr.metallic = 0.0f;
    plain.pbr.roughness = 1.0f;
    pbr_to_phong(plain.pbr, plain);
    plain.name = "default";
    plain.shininess = 0;
    scene.materials.push_back(plain);
  }

  NodeWalk nodes;
  std::vector<int> roots;
  if (!model.scenes.empty()) {
    const size_t which = model.defaultScene >= 0 && size_t(model.defaultScene) < model.scenes.size()
                             ? size_t(model.defaultScene)
                             : 0;
    roots = model.scenes[which].nodes;
  } else {
    // No scene: every node that is nobody's child is a root.
    std::vector<bool> is_child(model.nodes.size(), false);
    for (const tinygltf::Node& n : model.nodes)
      for (int c : n.children)
        if (c >= 0 && size_t(c) < is_child.size()) is_child[size_t(c)] = true;
    for (size_t i = 0; i < model.nodes.size(); ++i)
      if (!is_child[i]) roots.push_back(int(i));
  }
  std::vector<char> on_path(model.nodes.size(), 0);
  for (int root : roots) walk(model, root, Affine3::identity(), 0, nodes, path, on_path);

  const AccessorReader reader(model, path);
  // The base's normal map, else the clearcoat's, decides the set: the coat's map shares the
  // base's tangents (KHR_materials_clearcoat).
  const auto set_of = [](const Texture* map) {
    const auto* mapped = dynamic_cast<const MappedTexture*>(map);
    return mapped ? mapped->set() : 0;
  };
  const auto tangent_set = [&scene, &set_of](uint32_t material) {
    const Material& m = scene.materials[material];
    const Texture* map = m.normal_texture.get();
    const Texture* coat = m.layers.factors.has_clearcoat() ? m.layers.clearcoat_normal_texture.get() : nullptr;
    // One tangent frame per vertex: a coat map on another coordinate set is read on it, in the
    // base's tangents.
    if (map && coat && set_of(map) != set_of(coat))
      warn_once("a clearcoat normal map on another TEXCOORD set than the base's normal map uses the base's tangents");
    if (!map) map = coat;
    if (!map) return -1;
    return set_of(map);
  };
  // COLOR_0 multiplies the base colour of the materials of the meshes that have it.
  const auto mark_vertex_colors = [&scene](const TriangleMesh& mesh) {
    if (mesh.colors.empty()) return;
    scene.materials[mesh.material].uses_vertex_color = true;
    for (uint32_t m : mesh.triangle_materials) scene.materials[m].uses_vertex_color = true;
  };
  std::vector<int> uses(model.meshes.size(), 0);
  for (const Placement& p : nodes.meshes) ++uses[size_t(p.index)];
  std::vector<int> prototype(model.meshes.size(), -1);  // scene mesh of an instanced glTF mesh
  for (const Placement& p : nodes.meshes) {
    if (uses[size_t(p.index)] == 1) {
      // The common case pays nothing for instancing: one use, one mesh in world space.
      TriangleMesh mesh = read_mesh(model, p.index, reader, default_material, 0, tangent_set);
      if (mesh.indices.empty()) continue;
      mark_vertex_colors(mesh);
      transform_mesh(mesh, p.world);
      scene.meshes.push_back(std::move(mesh));
      continue;
    }
    int& proto = prototype[size_t(p.index)];
    if (proto < 0) {
      TriangleMesh mesh = read_mesh(model, p.index, reader, default_material, 0, tangent_set);
      if (mesh.indices.empty()) {
        uses[size_t(p.index)] = 0;
        continue;
      }
      mark_vertex_colors(mesh);
      proto = int(scene.meshes.size());
      scene.meshes.push_back(std::move(mesh));
    }
    if (!(std::fabs(p.world.determinant()) > 0)) continue;  // a zero scale hides the node
    scene.instances.push_back({uint32_t(proto), p.world});
  }
  check_geometry(scene, path);
  scene.finalize();
  const Bounds3 bounds = scene.bounds();
  if (!bounds.empty() && !(max_abs_component(bounds.lower) <= kMaxSceneNumber &&
                           max_abs_component(bounds.upper) <= kMaxSceneNumber))
    throw SceneError(path, 0, "the scene reaches beyond 1e17 (or is not finite) after its node transforms");

  bool have_camera = false;
  for (const Placement& c : nodes.cameras) {
    const tinygltf::Camera& gc = model.cameras[size_t(c.index)];
    if (gc.type != "perspective") {
      warn_once("orthographic cameras are not supported (the scene is framed instead)");
      continue;
    }
    if (!set_camera(gc, c.world, scene, path)) continue;
    have_camera = true;
    break;
  }
  if (!have_camera) scene.camera = camera_framing(bounds, scene.settings.width, scene.settings.height);
  for (const Placement& l : nodes.lights) add_light(model.lights[size_t(l.index)], l.world, scene);
  if (scene.point_lights.empty()) {
    scene.point_lights = thumbnail_light_rig(bounds, scene.camera);
    // And the default environment, as Khronos' sample viewer lights every asset by an
    // environment map: emissive meshes do not prevent it, since most are details (a
    // helmet's lamps) that light little. glTF's up is +Y.
    scene.default_environment_up = Vec3(0, 1, 0);
  }
  return scene;
}

}  // namespace

}  // namespace durer
