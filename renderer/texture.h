// Textures as shading sees them: a colour and a coverage looked up by surface texture
// coordinates. shading knows only this interface; io implements it on OpenImageIO's
// TextureSystem, so that no image library reaches the shading code.
#pragma once

#include <cmath>
#include <memory>

#include "renderer/vector.h"

namespace durer {

struct TextureSample {
  Rgb rgb{1, 1, 1};  // linear (colour textures are decoded from sRGB before filtering)
  float alpha = 1.0f;
};

// How many texture-coordinate sets (glTF TEXCOORD_0 … TEXCOORD_3) a surface carries.
inline constexpr int kTexCoordSets = 4;

// What a surface point offers its textures: the interpolated coordinates of every set and the
// vertex colour (glTF COLOR_0, which multiplies the base colour; white where there is none).
struct SurfaceAttributes {
  float s[kTexCoordSets] = {0, 0, 0, 0};
  float t[kTexCoordSets] = {0, 0, 0, 0};
  Rgb color{1, 1, 1};
  float color_alpha = 1.0f;
  bool has_color = false;

  static SurfaceAttributes at(float s0, float t0) {
    SurfaceAttributes a;
    a.s[0] = s0;
    a.t[0] = t0;
    return a;
  }
  // The attributes at barycentrics (b1, b2) of a triangle whose corners have `c`: texture
  // coordinates, and the vertex colour where the corners have one.
  static SurfaceAttributes blend(const SurfaceAttributes c[3], float b1, float b2) {
    const float b0 = 1.0f - b1 - b2;
    SurfaceAttributes a;
    for (int k = 0; k < kTexCoordSets; ++k) {
      a.s[k] = c[0].s[k] * b0 + c[1].s[k] * b1 + c[2].s[k] * b2;
      a.t[k] = c[0].t[k] * b0 + c[1].t[k] * b1 + c[2].t[k] * b2;
    }
    if (c[0].has_color) {
      a.color = c[0].color * b0 + c[1].color * b1 + c[2].color * b2;
      a.color_alpha = c[0].color_alpha * b0 + c[1].color_alpha * b1 + c[2].color_alpha * b2;
      a.has_color = true;
    }
    return a;
  }
};

// KHR_texture_transform's affine map of texture coordinates, T · R · S (offset, rotation
// about the origin, scale), as the extension's README writes it:
//   s' =  cos r · sx · s + sin r · sy · t + ox
//   t' = −sin r · sx · s + cos r · sy · t + oy
struct UvTransform {
  float m00 = 1, m01 = 0, m02 = 0;
  float m10 = 0, m11 = 1, m12 = 0;

  static UvTransform from(float offset_s, float offset_t, float rotation, float scale_s, float scale_t) {
    const float c = std::cos(rotation), sn = std::sin(rotation);
    return {c * scale_s, sn * scale_t, offset_s, -sn * scale_s, c * scale_t, offset_t};
  }
  bool identity() const { return m00 == 1 && m01 == 0 && m02 == 0 && m10 == 0 && m11 == 1 && m12 == 0; }
  void apply(float& s, float& t) const {
    const float s2 = m00 * s + m01 * t + m02;
    t = m10 * s + m11 * t + m12;
    s = s2;
  }
};

class Texture {
 public:
  virtual ~Texture() = default;
  // (s, t) as glTF gives them: s across, t down from the image's top row; the wrap modes
  // decide what lies outside [0, 1].
  virtual TextureSample lookup(float s, float t) const = 0;
  // The texture at a surface point: the image at its first coordinate set, unless the
  // texture is mapped (MappedTexture) onto another set or through a transform.
  virtual TextureSample lookup(const SurfaceAttributes& a) const { return lookup(a.s[0], a.t[0]); }
};

// A texture read through coordinate set `set` and a KHR_texture_transform: the same image
// can be mapped differently by each material slot that uses it.
class MappedTexture final : public Texture {
 public:
  MappedTexture(std::shared_ptr<const Texture> image, int set, const UvTransform& transform)
      : image_(std::move(image)), set_(set), transform_(transform) {}
  TextureSample lookup(float s, float t) const override {
    transform_.apply(s, t);
    return image_->lookup(s, t);
  }
  TextureSample lookup(const SurfaceAttributes& a) const override { return lookup(a.s[set_], a.t[set_]); }
  int set() const { return set_; }

 private:
  std::shared_ptr<const Texture> image_;
  int set_;
  UvTransform transform_;
};

}  // namespace durer
