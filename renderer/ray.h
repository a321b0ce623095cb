// Rays and the hit record that every intersection backend returns.
#pragma once

#include <cstdint>
#include <limits>

#include "renderer/texture.h"
#include "renderer/vector.h"

namespace durer {

struct Ray {
  Vec3 origin;
  Vec3 direction;  // not necessarily unit length
  float t_min = 0.0f;
  float t_max = std::numeric_limits<float>::infinity();
  float time = 0.0f;  // within the shutter interval, [0, 1]
};

// Which primitive a ray hit: the geometry it belongs to in the Scene, and its index there.
struct PrimitiveRef {
  static constexpr uint32_t kInvalid = 0xffffffffu;
  uint32_t geometry = kInvalid;
  uint32_t primitive = kInvalid;
  bool valid() const { return geometry != kInvalid; }
  friend bool operator==(PrimitiveRef a, PrimitiveRef b) { return a.geometry == b.geometry && a.primitive == b.primitive; }
};

// What a backend reports for the closest hit before the surface is evaluated: enough for
// Scene::surface_at() to rebuild the hit point accurately on the primitive itself.
struct RawHit {
  float t = std::numeric_limits<float>::infinity();
  float u = 0, v = 0;  // barycentrics for triangles, surface parameters otherwise
  PrimitiveRef primitive;
};

// The hit record shading sees. It holds no backend types.
struct Hit {
  float t = std::numeric_limits<float>::infinity();
  Vec3 point;              // on the surface, computed from the primitive (not o + t d)
  Vec3 geometric_normal;   // unit, the primitive's own orientation (outward for spheres)
  Vec3 shading_normal;     // unit, interpolated where the primitive has vertex normals
  float offset_scale = 0;  // bound on |error| of `point`, for spawning rays without acne
  SurfaceAttributes attributes;  // texture coordinates and vertex colour (meshes that have them)
  // Normal-mapped surfaces: the unit tangent and the sign of the bitangent (glTF TANGENT.w)
  // the normal map's tangent space is built on; zero elsewhere.
  Vec3 shading_tangent{0, 0, 0};
  float bitangent_sign = 1;
  // KHR_materials_clearcoat: the coat's own unit normal where it differs from
  // shading_normal, which then carries the base's normal map: the coat's normal map
  // (clearcoatNormalTexture) applied to the interpolated normal, or the interpolated normal
  // itself when only the base is normal-mapped. Zero where the coat shares shading_normal
  // (and on every surface without a coat).
  Vec3 coat_normal{0, 0, 0};
  PrimitiveRef primitive;
  uint32_t material = 0;
};

}  // namespace durer
