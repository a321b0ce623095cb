// Light sources as the scene describes them: point lights (Whitted) and area lights
// (distribution ray tracing). How they are sampled is shading's (shading/light_sampling.h).
#pragma once

#include <cstdint>
#include <memory>
#include <unordered_map>
#include <vector>

#include "renderer/texture.h"
#include "renderer/vector.h"

namespace durer {

// A point light without distance fall-off, as NFF's `l` (its intensity is unspecified there;
// the NFF reader gives each of N lights 1/sqrt(N), the SPD documentation's suggestion).
// `falloff` makes it a physical point light of intensity `intensity` (W/sr), E = I cos / r^2.
struct PointLight {
  Vec3 position;
  Rgb intensity{1, 1, 1};
  bool falloff = false;
  // A spot light (glTF KHR_lights_punctual) emits within a cone about the unit
  // `spot_direction`: fully inside cos_inner, fading to nothing at cos_outer by the
  // extension's smooth profile. cos_outer < -1 (the default) emits all round.
  Vec3 spot_direction{0, 0, -1};
  float cos_inner = -2, cos_outer = -2;
  // A directional light: parallel light travelling along the unit `direction`, E = I cos
  // everywhere (`position` and `falloff` unused); its shadow rays are unbounded.
  bool directional = false;
  Vec3 direction{0, 0, -1};

  bool is_spot() const { return cos_outer >= -1.0f; }
  // The spot profile for light leaving towards unit `to_point` (1 for lights that are not spots).
  float spot_factor(const Vec3& to_point) const;
};

// Emissive triangles (the triangles of one emissive material) as one light: the triangles in
// world space, three vertices each, and the cumulative distribution of their emitted power
// for choosing one. Where the emission is textured, the radiance at a point is the light's
// radiance times the texture there, and each triangle's power is its area times the texture's
// mean over it, so that black texels neither emit nor draw samples; a triangle whose mean is
// black is left out of the light altogether.
struct EmissiveTriangles {
  std::vector<Vec3> vertices;  // 3 per triangle
  std::vector<float> areas;    // per triangle
  std::vector<float> cdf;      // cdf[i]: the summed power of triangles 0..i (relative units)
  float total_area = 0;
  float total_power = 0;
  // Varying emission: the texture, whether the vertex colour multiplies it (an unlit glTF
  // material's COLOR_0), and the surface attributes at each triangle's corners (3 per
  // triangle) they are interpolated from; null, false and empty for uniform emission.
  std::shared_ptr<const Texture> texture;
  bool vertex_colored = false;
  std::vector<SurfaceAttributes> corners;
  // Which light triangle a scene primitive is, (geometry << 32) | primitive, for the pdf of
  // a ray that hits it.
  std::unordered_map<uint64_t, uint32_t> index_of;

  // Adds a triangle of relative power `power` (its area times its mean emission scale);
  // skips triangles without area or power. Returns whether it was added.
  bool add(const Vec3& a, const Vec3& b, const Vec3& c, float mean_scale = 1.0f);
  size_t size() const { return vertices.size() / 3; }
  // The probability per unit area of sampling a point on triangle i.
  bool varies() const { return texture || vertex_colored; }
  float pdf_area(size_t i) const {
    if (!varies()) return total_area > 0 ? 1.0f / total_area : 0.0f;  // power in proportion to area
    const float power = cdf[i] - (i == 0 ? 0.0f : cdf[i - 1]);
    return total_power > 0 && areas[i] > 0 ? power / (total_power * areas[i]) : 0.0f;
  }
  // The emission's scale at barycentrics (b1, b2) of triangle i: the texture's value times
  // the vertex colour where they apply (white for uniform emission).
  Rgb scale_at(size_t i, float b1, float b2) const;
  static uint64_t key(uint32_t geometry, uint32_t primitive) { return (uint64_t(geometry) << 32) | primitive; }
};

// An emitter of uniform radiance over a shape. It is sampled by shadow rays. Quads, disks and
// spheres are not themselves visible to camera rays (as POV-Ray's area lights); emissive
// triangles are scene geometry, seen by every ray, and sampled here too. Quads, disks and
// triangles emit from their front (the side `normal`, or the triangle's winding, points to)
// unless two_sided; spheres emit outwards.
struct AreaLight {
  enum class Shape { Quad, Disk, Sphere, Triangles };
  Shape shape = Shape::Quad;
  Vec3 center;        // disk and sphere centre; quad: the corner
  Vec3 edge_u, edge_v;  // quad: the two edges from the corner (a parallelogram)
  Vec3 normal{0, 0, -1};  // disk: facing direction (unit); quad: cross(edge_u, edge_v) direction
  float radius = 1;   // disk and sphere
  Rgb radiance{1, 1, 1};
  bool two_sided = false;
  int samples = 16;   // shadow rays per shading point (N)
  std::shared_ptr<const EmissiveTriangles> triangles;  // Shape::Triangles
  uint32_t material = 0;  // Shape::Triangles: the emissive material the triangles share

  float area() const;
};

}  // namespace durer
