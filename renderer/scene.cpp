#include "renderer/scene.h"

#include <algorithm>
#include <map>
#include <memory>

#include <cmath>

#include "renderer/ray_offset.h"
#include "renderer/shapes.h"

namespace durer {

Bounds3 TriangleMesh::bounds() const {
  Bounds3 b;
  for (const Vec3& p : positions) b.extend(p);
  return b;
}

void Scene::finalize() {
  geometry_table_.clear();
  instanced_.assign(meshes.size(), false);
  for (const MeshInstance& instance : instances) instanced_.at(instance.mesh) = true;
  for (uint32_t i = 0; i < meshes.size(); ++i) {
    if (!instanced_[i]) geometry_table_.push_back({GeometryKind::Triangles, i});
    // Embree reads vertex buffers with 16-byte loads: the last vertex needs 4 readable bytes
    // beyond it, which a spare element of capacity provides without changing the data.
    meshes[i].positions.reserve(meshes[i].positions.size() + 1);
    if (!meshes[i].positions_end.empty()) meshes[i].positions_end.reserve(meshes[i].positions_end.size() + 1);
  }
  sphere_geometry_id_ = cone_geometry_id_ = PrimitiveRef::kInvalid;
  if (!spheres.empty()) {
    sphere_geometry_id_ = uint32_t(geometry_table_.size());
    geometry_table_.push_back({GeometryKind::Spheres, 0});
  }
  if (!cones.empty()) {
    cone_geometry_id_ = uint32_t(geometry_table_.size());
    geometry_table_.push_back({GeometryKind::Cones, 0});
  }
  world_to_object_.clear();
  for (uint32_t i = 0; i < instances.size(); ++i) {
    geometry_table_.push_back({GeometryKind::Instance, i});
    world_to_object_.push_back(instances[i].object_to_world.inverse());
  }
  gather_emissive_triangles();
}

void Scene::gather_emissive_triangles() {
  // Gathered again from scratch, so that finalize() may run more than once.
  area_lights.erase(std::remove_if(area_lights.begin(), area_lights.end(),
                                   [](const AreaLight& l) { return l.shape == AreaLight::Shape::Triangles; }),
                    area_lights.end());
  std::map<uint32_t, std::shared_ptr<EmissiveTriangles>> by_material;
  auto emissive = [&](uint32_t material) {
    return material < materials.size() && materials[material].emission != Rgb(0.0f);
  };
  auto collect = [&](const TriangleMesh& mesh, const Affine3* to_world) {
    for (uint32_t t = 0; t < mesh.triangle_count(); ++t) {
      const uint32_t material = mesh.material_of(t);
      if (!emissive(material)) continue;
      auto& tris = by_material[material];
      if (!tris) tris = std::make_shared<EmissiveTriangles>();
      Vec3 p[3];
      for (int k = 0; k < 3; ++k) {
        p[k] = mesh.positions[mesh.indices[3 * size_t(t) + size_t(k)]];
        if (to_world) p[k] = to_world->point(p[k]);
      }
      tris->add(p[0], p[1], p[2]);
    }
  };
  for (size_t i = 0; i < meshes.size(); ++i)
    if (!is_instanced(uint32_t(i))) collect(meshes[i], nullptr);
  for (const MeshInstance& instance : instances) collect(meshes[instance.mesh], &instance.object_to_world);
  for (const auto& [material, tris] : by_material) {
    if (tris->size() == 0) continue;
    AreaLight light;
    light.shape = AreaLight::Shape::Triangles;
    light.triangles = tris;
    light.radiance = materials[material].emission;
    light.two_sided = materials[material].two_sided_emission;
    light.samples = 16;
    light.material = material;
    area_lights.push_back(light);
  }
}

Bounds3 Scene::bounds() const {
  Bounds3 b;
  for (uint32_t i = 0; i < meshes.size(); ++i)
    if (!is_instanced(i)) b.extend(meshes[i].bounds());
  for (const MeshInstance& instance : instances) {
    const Bounds3 local = meshes[instance.mesh].bounds();
    if (local.empty()) continue;
    for (int corner = 0; corner < 8; ++corner)
      b.extend(instance.object_to_world.point({corner & 1 ? local.upper.x : local.lower.x,
                                               corner & 2 ? local.upper.y : local.lower.y,
                                               corner & 4 ? local.upper.z : local.lower.z}));
  }
  for (const Sphere& s : spheres) {
    b.extend(s.center - Vec3(std::fabs(s.radius)));
    b.extend(s.center + Vec3(std::fabs(s.radius)));
  }
  for (const Cone& c : cones) {
    const float r = std::max(std::fabs(c.base_radius), std::fabs(c.apex_radius));
    b.extend(min(c.base, c.apex) - Vec3(r));
    b.extend(max(c.base, c.apex) + Vec3(r));
  }
  return b;
}

bool Scene::has_motion() const {
  for (const Sphere& s : spheres)
    if (s.moves()) return true;
  for (const TriangleMesh& m : meshes)
    if (!m.positions_end.empty()) return true;
  return false;
}

size_t Scene::primitive_count() const {
  size_t n = spheres.size() + cones.size();
  for (uint32_t i = 0; i < meshes.size(); ++i)
    if (!is_instanced(i)) n += meshes[i].triangle_count();
  for (const MeshInstance& instance : instances) n += meshes[instance.mesh].triangle_count();
  return n;
}

namespace {

// The surface of triangle `triangle` of `mesh` at barycentrics (u, v), in the mesh's own
// space, or in the world when `instance` places it there (with `world_to_object` its
// inverse).
void triangle_surface(const TriangleMesh& mesh, uint32_t triangle, float u, float v, const MeshInstance* instance,
                      const Affine3* world_to_object, float time, Hit& hit) {
  const uint32_t* idx = &mesh.indices[3 * size_t(triangle)];
  Vec3 p0 = mesh.positions[idx[0]], p1 = mesh.positions[idx[1]], p2 = mesh.positions[idx[2]];
  if (!mesh.positions_end.empty()) {
    // Moving vertices, linear between the shutter's open and close as Embree interpolates.
    p0 = p0 * (1 - time) + mesh.positions_end[idx[0]] * time;
    p1 = p1 * (1 - time) + mesh.positions_end[idx[1]] * time;
    p2 = p2 * (1 - time) + mesh.positions_end[idx[2]] * time;
  }
  const float b0 = 1.0f - u - v;
  // The point from barycentrics lies on the triangle's plane up to a few ulps of the
  // vertices, however long the ray (pbrt-v4 §6.8.4).
  const Vec3 local = p0 * b0 + p1 * u + p2 * v;
  Vec3 ng = cross(p1 - p0, p2 - p0);
  float magnitude = std::max({max_abs_component(p0), max_abs_component(p1), max_abs_component(p2)});
  if (instance) {
    // Points by the transform; normals by its inverse transpose, which keeps them
    // perpendicular to the surface under non-uniform scale and flips them with a mirror.
    const Affine3& m = instance->object_to_world;
    hit.point = m.point(local);
    ng = world_to_object->transposed_vector(ng);
    // The world point carries the object-space error scaled by |L|, plus the rounding of
    // L p + t itself: a bound in world units, as spawn_ray_origin() needs.
    magnitude = m.linear_norm() * magnitude + max_abs_component(m.translation_part()) + max_abs_component(hit.point);
  } else {
    hit.point = local;
  }
  const float len = length(ng);
  ng = len > 0 ? ng / len : Vec3(0, 0, 1);
  hit.offset_scale = kRelativeOffset * magnitude;
  hit.material = mesh.material_of(triangle);
  if (!mesh.uvs.empty()) {
    const float* uv0 = &mesh.uvs[2 * size_t(idx[0])];
    const float* uv1 = &mesh.uvs[2 * size_t(idx[1])];
    const float* uv2 = &mesh.uvs[2 * size_t(idx[2])];
    hit.tex_s = uv0[0] * b0 + uv1[0] * u + uv2[0] * v;
    hit.tex_t = uv0[1] * b0 + uv1[1] * u + uv2[1] * v;
  }
  if (!mesh.normals.empty()) {
    Vec3 ns = mesh.normals[idx[0]] * b0 + mesh.normals[idx[1]] * u + mesh.normals[idx[2]] * v;
    if (instance) ns = world_to_object->transposed_vector(ns);
    const float ns_len = length(ns);
    ns = ns_len > 0 ? ns / ns_len : ng;
    // Orient the geometric normal with the given vertex normals, which define the front.
    if (dot(ng, ns) < 0) ng = -ng;
    hit.shading_normal = ns;
  } else {
    hit.shading_normal = ng;
  }
  hit.geometric_normal = ng;
}

}  // namespace

Hit Scene::surface_at(const Ray& ray, const RawHit& raw) const {
  Hit hit;
  hit.t = raw.t;
  hit.primitive = raw.primitive;
  const GeometryEntry& entry = geometry_table_[raw.primitive.geometry];
  switch (entry.kind) {
    case GeometryKind::Triangles:
      triangle_surface(meshes[entry.index], raw.primitive.primitive, raw.u, raw.v, nullptr, nullptr, ray.time, hit);
      break;
    case GeometryKind::Instance: {
      const MeshInstance& instance = instances[entry.index];
      triangle_surface(meshes[instance.mesh], raw.primitive.primitive, raw.u, raw.v, &instance,
                       &world_to_object_[entry.index], ray.time, hit);
      break;
    }
    case GeometryKind::Spheres: {
      const Sphere& s = spheres[raw.primitive.primitive];
      const Vec3 center = s.center_at(ray.time);
      const Vec3 p = ray.origin + ray.direction * raw.t;
      const Vec3 radial = normalize(p - center);
      // Re-project onto the sphere: the error then scales with |centre| + r, not with t.
      hit.point = center + radial * s.radius;
      hit.geometric_normal = hit.shading_normal = radial;
      hit.offset_scale = kRelativeOffset * (max_abs_component(center) + s.radius);
      hit.material = s.material;
      break;
    }
    case GeometryKind::Cones: {
      const Cone& c = cones[raw.primitive.primitive];
      const Vec3 p = ray.origin + ray.direction * raw.t;
      hit.point = p;
      hit.geometric_normal = hit.shading_normal = cone_normal(c, p);
      const float magnitude = std::max(max_abs_component(c.base), max_abs_component(c.apex)) +
                              std::max(std::fabs(c.base_radius), std::fabs(c.apex_radius));
      // o + t d is not re-projected, so its error grows with the ray's length too.
      hit.offset_scale = kRelativeOffset * (magnitude + max_abs_component(ray.origin) +
                                            raw.t * max_abs_component(ray.direction));
      hit.material = c.material;
      break;
    }
  }
  return hit;
}

}  // namespace durer
