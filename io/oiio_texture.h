// Textures for shading, decoded by OpenImageIO and looked up through its TextureSystem.
#pragma once

#include <memory>
#include <string>

#include "renderer/texture.h"

namespace durer {

struct TextureSampling {
  enum class Wrap { Repeat, Clamp, Mirror };
  Wrap wrap_s = Wrap::Repeat, wrap_t = Wrap::Repeat;
  bool nearest = false;  // closest texel instead of bilinear
};

// Decodes an encoded image (PNG, JPEG, or anything OIIO reads; `name_hint` supplies the
// extension that picks the format) and returns it as a texture. `srgb`: the image holds
// sRGB-encoded colour (glTF baseColor and emissive), which is decoded to linear before
// filtering, by OpenColorIO's sRGB curve; otherwise the values are data and are kept.
// `key` names the image for the texture cache; decoding the same key again reuses it while a
// texture made from it lives. The decoded image, and the cache's tiles of it, are freed with
// the last texture made from it.
// Throws std::runtime_error when the image cannot be decoded.
std::shared_ptr<const Texture> texture_from_encoded_image(const std::string& key, const std::string& name_hint,
                                                           const unsigned char* data, size_t size, bool srgb,
                                                           const TextureSampling& sampling);

}  // namespace durer
