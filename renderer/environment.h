// The environment: the light arriving from infinitely far away along every direction that leaves
// the scene, as a constant colour or an equirectangular (latitude–longitude) image. Plain data
// that io fills in and shading's EnvironmentLight samples.
//
// Directions follow Mitsuba 3's `envmap` plugin, so that the same image and the same `to_world`
// give the same picture in both renderers. In the environment's own frame +Y is up; a unit
// direction d = (x, y, z) there has
//   theta = acos(y)                 (0 at the +Y pole, pi at the -Y pole)
//   phi   = atan2(x, -z) in [0, 2pi)
//   u = phi / (2 pi),  v = theta / pi
// The image's texels sit on a grid in (u, v), as in Mitsuba 3's envmap: texel (x, y) at
//   u = (x + 1/2) / width,  v = y / (height - 1)
// so the columns wrap around (column 0 follows the last) and the top row is the +Y pole itself,
// the bottom row the -Y pole. Between texels the radiance is interpolated bilinearly from the
// four around (u, v). (A one-row image is the same at every v.)
// Going the other way, d = (sin theta sin phi, cos theta, -sin theta cos phi): the image's left
// edge (u = 0) looks along -Z, u = 1/4 along +X, the centre (u = 1/2) along +Z, u = 3/4 along -X.
// Seen from inside the sphere with +Y up, the image therefore reads left to right as it does on
// screen (not mirrored).
//
// `to_world` rotates environment directions into the world: world = to_world * env. The default
// (identity) puts the image's top at world +Y. A scene whose up is +Z (camera "up": [0, 0, 1])
// wants the rotation of +90 degrees about X, which takes env +Y to world +Z and env -Z (the
// image's left edge) to world +Y; Mitsuba's <rotate x="1" angle="90"/> on the envmap is the
// same matrix.
#pragma once

#include <vector>

#include "renderer/transform.h"
#include "renderer/vector.h"

namespace durer {

struct Environment {
  Rgb constant{0, 0, 0};  // radiance in every direction, when there is no image
  float intensity = 1;    // scales either
  Affine3 to_world;       // a rotation (its translation is ignored): world <- environment
  // Equirectangular image, linear RGB, three floats per texel, rows from the top (+Y pole).
  int width = 0, height = 0;
  std::vector<float> rgb;

  bool has_image() const { return !rgb.empty() && width > 0 && height > 0; }
  // Whether the scene has an environment at all: an image, or a constant colour that is not
  // black. Without one, rays that miss see the scene's background colour.
  bool present() const { return has_image() || constant != Rgb(0.0f); }

  // The texel (x, y) of the image, not scaled by `intensity`.
  Rgb texel(int x, int y) const {
    const float* p = &rgb[(size_t(y) * size_t(width) + size_t(x)) * 3];
    return {p[0], p[1], p[2]};
  }
  // The four texels around image coordinates (u, v) in [0, 1]^2 on the grid above:
  // columns x0, x0 + 1 (wrapped) and rows y0, y1, with the weights fx, fy of the second of
  // each (bilinear interpolation: (1 - fx)(1 - fy) for (x0, y0), ...).
  struct Cell {
    int x0, x1, y0, y1;
    float fx, fy;
  };
  Cell cell_at(float u, float v) const;
  // The bilinearly interpolated texel value at (u, v), not scaled by `intensity`.
  Rgb lookup(float u, float v) const;
  // The radiance arriving along a ray that leaves the scene in unit world direction w.
  Rgb radiance(const Vec3& w) const;
};

// (u, v) of a unit direction in the environment's frame, and back (the mapping above).
void environment_direction_to_uv(const Vec3& local, float& u, float& v);
Vec3 environment_uv_to_direction(float u, float v);

// The world direction `w` in the environment's frame (to_world's transpose: it is a rotation).
inline Vec3 environment_local(const Environment& e, const Vec3& w) { return e.to_world.transposed_vector(w); }

}  // namespace durer
