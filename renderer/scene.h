// The Scene: everything io reads from a scene file, handed to the renderer as plain data.
// Geometry lives here; materials and lights are shading's types, held here by value.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "renderer/camera.h"
#include "renderer/environment.h"
#include "renderer/ray.h"
#include "renderer/render_settings.h"
#include "renderer/transform.h"
#include "renderer/vector.h"
#include "renderer/light.h"
#include "renderer/material.h"

namespace durer {

// Triangles sharing vertex (and optionally normal) buffers. The buffers are handed to Embree
// as they are (rtcSetSharedGeometryBuffer), so the layout here is Embree's FLOAT3 / UINT3.
struct TriangleMesh {
  std::vector<Vec3> positions;
  std::vector<uint32_t> indices;            // three per triangle
  std::vector<Vec3> normals;                // per vertex, or empty for flat shading
  std::vector<uint32_t> triangle_materials; // per triangle, or empty: every triangle uses `material`
  // Motion blur: vertex positions at the shutter's close (time 1), or empty for a static
  // mesh; in between they move linearly (Embree's two time steps).
  std::vector<Vec3> positions_end;
  std::vector<float> uvs;                   // two per vertex (u, v), or empty
  // glTF's further sets, TEXCOORD_1 …: two per vertex each (empty where a set is absent).
  std::vector<std::vector<float>> extra_uv_sets;
  std::vector<float> tangents;  // four per vertex (unit tangent, bitangent sign), or empty
  std::vector<float> colors;    // four per vertex (linear RGBA, glTF COLOR_0), or empty
  uint32_t material = 0;
  std::string name;

  size_t triangle_count() const { return indices.size() / 3; }
  uint32_t material_of(size_t triangle) const {
    return triangle_materials.empty() ? material : triangle_materials[triangle];
  }
  Bounds3 bounds() const;
};

struct Sphere {
  Vec3 center;
  float radius = 1;
  uint32_t material = 0;
  bool inside_only = false;  // NFF: a negative radius shows only the inside
  Vec3 velocity{0, 0, 0};    // motion blur: the centre at shutter time t in [0,1] is center + t velocity

  Vec3 center_at(float time) const { return center + velocity * time; }
  bool moves() const { return velocity != Vec3(0.0f); }
};

// A truncated cone without caps, or a cylinder when both radii are equal (NFF `c`).
struct Cone {
  Vec3 base;
  float base_radius = 1;
  Vec3 apex;
  float apex_radius = 0;
  uint32_t material = 0;
  bool inside_only = false;  // NFF: both radii negative
};

// A mesh placed in the world by a transform, sharing the mesh's buffers with every other
// placement of it (a glTF mesh used by several nodes). A mesh that any instance names is
// drawn only through its instances; its positions stay in object space.
struct MeshInstance {
  uint32_t mesh = 0;
  Affine3 object_to_world;
};

enum class GeometryKind : uint8_t { Triangles, Spheres, Cones, Instance };

// One entry per geometry id. Triangle meshes come first, one id each (except meshes drawn
// through instances); all spheres share one id and all cones another; then one id per
// instance. A PrimitiveRef is (geometry id, index within it): for an instance, the triangle
// of its mesh.
struct GeometryEntry {
  GeometryKind kind;
  uint32_t index;  // mesh index for triangles, instance index for instances, unused otherwise
};

class Scene {
 public:
  std::vector<TriangleMesh> meshes;
  std::vector<Sphere> spheres;
  std::vector<Cone> cones;
  std::vector<MeshInstance> instances;
  std::vector<Material> materials;
  std::vector<PointLight> point_lights;
  std::vector<AreaLight> area_lights;
  Rgb background{0, 0, 0};
  // Light from infinitely far away; when present, rays that miss see it instead of `background`.
  Environment environment;
  // Set by the readers of files that bring no lights of their own (a glTF, PLY or OBJ file
  // lit by the default light rig): the file's up direction, along which load_scene turns the
  // default environment's zenith. Unset for a scene that chose its own lights or environment.
  std::optional<Vec3> default_environment_up;
  CameraDesc camera;
  RenderSettings settings;
  std::string source;  // where the scene came from, for messages and metadata
  // Every file the scene was read from: the scene file and what it includes (NFF or glTF
  // includes, mesh files, glTF buffers and images). A batch records their contents' hashes
  // so that --resume re-renders a job when any of them changes.
  std::vector<std::string> input_files;
  // Where the scene's origin lies in its file's coordinates. Scene files are decimal text:
  // their readers subtract this point (the camera's position) in double from every position
  // before rounding it to float, so that float's 24 bits are spent near the viewer and a
  // scene renders the same wherever its file places it (camera-relative rendering: pbrt-v4's
  // default "camera-world" rendering space). Zero where the scene keeps its file's
  // coordinates.
  std::array<double, 3> file_origin{0, 0, 0};
  // A position given in the file's coordinates, in the scene's.
  Vec3 from_file(double x, double y, double z) const {
    return {float(x - file_origin[0]), float(y - file_origin[1]), float(z - file_origin[2])};
  }
  Vec3 from_file(const Vec3& p) const { return from_file(double(p.x), double(p.y), double(p.z)); }
  // A position of the scene in its file's coordinates (what a user reads in `durer trace`).
  std::array<double, 3> to_file(const Vec3& p) const {
    return {double(p.x) + file_origin[0], double(p.y) + file_origin[1], double(p.z) + file_origin[2]};
  }

  // Builds the geometry table, prepares buffers for sharing and gathers the lights that
  // geometry makes (gather_emissive_triangles), whichever reader filled the scene in. Call
  // after filling in the geometry and before building an intersector; it may run again.
  void finalize();

  const std::vector<GeometryEntry>& geometry_table() const { return geometry_table_; }
  uint32_t sphere_geometry_id() const { return sphere_geometry_id_; }
  uint32_t cone_geometry_id() const { return cone_geometry_id_; }
  // True for a mesh that instances place (and so has no geometry id of its own).
  bool is_instanced(uint32_t mesh) const { return mesh < instanced_.size() && instanced_[mesh]; }
  // The inverse of instances[i].object_to_world, computed by finalize().
  const Affine3& world_to_object(uint32_t instance) const { return world_to_object_[instance]; }
  Bounds3 bounds() const;
  size_t primitive_count() const;
  // True if anything moves during the shutter: only then do camera rays carry a time.
  bool has_motion() const;

  // Rebuilds the surface at a backend's raw hit: the point from the primitive itself (so its
  // error does not grow with the ray's length), normals, material and the error bound that
  // spawn_ray_origin() needs.
  Hit surface_at(const Ray& ray, const RawHit& raw) const;

 private:
  // The triangles of each emissive material, in world space (instances included), become one
  // area light sampled by area (as Mitsuba 3's Scene gathers emitters from emissive shapes):
  // an emissive mesh lights the scene whether it came from glTF, JSON, PLY or OBJ. Emissive
  // textures modulate what rays see, not the light.
  void gather_emissive_triangles();

  std::vector<GeometryEntry> geometry_table_;
  std::vector<bool> instanced_;
  std::vector<Affine3> world_to_object_;
  uint32_t sphere_geometry_id_ = PrimitiveRef::kInvalid;
  uint32_t cone_geometry_id_ = PrimitiveRef::kInvalid;
};

}  // namespace durer
