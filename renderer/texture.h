// Textures as shading sees them: a colour and a coverage looked up by surface texture
// coordinates. shading knows only this interface; io implements it on OpenImageIO's
// TextureSystem, so that no image library reaches the shading code.
#pragma once

#include "renderer/vector.h"

namespace durer {

struct TextureSample {
  Rgb rgb{1, 1, 1};  // linear (colour textures are decoded from sRGB before filtering)
  float alpha = 1.0f;
};

class Texture {
 public:
  virtual ~Texture() = default;
  // (s, t) as glTF gives them: s across, t down from the image's top row; the wrap modes
  // decide what lies outside [0, 1].
  virtual TextureSample lookup(float s, float t) const = 0;
};

}  // namespace durer
