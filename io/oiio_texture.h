// Textures for shading, converted once into tiled, MIP-mapped texture files at the image's own
// bit depth, and looked up through OpenImageIO's TextureSystem with a bounded tile cache.
#pragma once

#include <cstdint>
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
//
// The first time an image is seen (by the hash of its bytes), it is converted into a tiled
// (64 x 64), MIP-mapped TIFF in texture_file_folder(), written atomically; later loads, in
// this process or another, open that file. Data textures keep the file's bit depth (8-bit PNG
// and JPEG stay 8-bit); sRGB colour of 8 or 16 bits is stored as 16-bit linear, so that the
// bilinear filter interpolates linear values, as the float decode did, within 7.6e-6. Only the
// tiles a lookup touches are read into the cache, whose size texture_cache_megabytes() bounds;
// a scene with more texture data than the cache renders the same image, only slower.
// The cache's tiles of a texture, and its open file, are dropped with the last texture made
// from the file. `key` names the image in errors.
// Throws std::runtime_error when the image cannot be decoded or its texture file written.
std::shared_ptr<const Texture> texture_from_encoded_image(const std::string& key, const std::string& name_hint,
                                                           const unsigned char* data, size_t size, bool srgb,
                                                           const TextureSampling& sampling);

// The texture tile cache's bound, in MB (OIIO's max_memory_MB). The default is a sixteenth of
// the machine's physical memory, at least 64 MB. Throws std::invalid_argument unless mb >= 1.
void set_texture_cache_megabytes(int mb);
int texture_cache_megabytes();
int default_texture_cache_megabytes();

// The bytes of texture tiles the cache holds now (OIIO's stat:cache_memory_used).
int64_t texture_cache_bytes_in_use();

// Where the texture files are kept: $DURER_TEXTURE_CACHE, else $XDG_CACHE_HOME/durer/textures,
// else $HOME/.cache/durer/textures (the XDG base directory specification's user cache),
// else the system's temporary folder. Created when first needed.
std::string texture_file_folder();

}  // namespace durer
