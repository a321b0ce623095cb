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

namespace {

// The attributes at vertex v of a mesh, as triangle_surface interpolates them.
SurfaceAttributes vertex_attributes(const TriangleMesh& mesh, uint32_t v) {
  SurfaceAttributes a;
  if (!mesh.uvs.empty()) a.s[0] = mesh.uvs[2 * size_t(v)], a.t[0] = mesh.uvs[2 * size_t(v) + 1];
  for (size_t k = 0; k < mesh.extra_uv_sets.size() && k + 1 < size_t(kTexCoordSets); ++k)
    if (!mesh.extra_uv_sets[k].empty())
      a.s[k + 1] = mesh.extra_uv_sets[k][2 * size_t(v)], a.t[k + 1] = mesh.extra_uv_sets[k][2 * size_t(v) + 1];
  if (!mesh.colors.empty()) {
    const float* c = &mesh.colors[4 * size_t(v)];
    a.color = Rgb(c[0], c[1], c[2]);
    a.color_alpha = c[3];
    a.has_color = true;
  }
  return a;
}

// The mean of an emission's scale (EmissiveTriangles::scale_at, the mean of its channels)
// over a triangle, estimated at the centroids of the 16 triangles of its 4 × 4 subdivision.
float mean_emission_scale(const EmissiveTriangles& tris, const SurfaceAttributes* corners) {
  constexpr int n = 4;
  float sum = 0;
  int count = 0;
  const auto at = [&](float b1, float b2) {
    const SurfaceAttributes a = SurfaceAttributes::blend(corners, b1, b2);
    Rgb c = tris.texture ? tris.texture->lookup(a).rgb : Rgb(1.0f);
    if (tris.vertex_colored && a.has_color) c = c * a.color;
    sum += std::max(0.0f, (c.x + c.y + c.z) / 3.0f);
    ++count;
  };
  for (int i = 0; i < n; ++i)
    for (int j = 0; i + j < n; ++j) {
      at((i + 1.0f / 3) / n, (j + 1.0f / 3) / n);
      if (i + j < n - 1) at((i + 2.0f / 3) / n, (j + 2.0f / 3) / n);
    }
  return sum / float(count);
}

}  // namespace

void Scene::gather_emissive_triangles() {
  // Gathered again from scratch, so that finalize() may run more than once.
  area_lights.erase(std::remove_if(area_lights.begin(), area_lights.end(),
                                   [](const AreaLight& l) { return l.shape == AreaLight::Shape::Triangles; }),
                    area_lights.end());
  std::map<uint32_t, std::shared_ptr<EmissiveTriangles>> by_material;
  auto emissive = [&](uint32_t material) {
    return material < materials.size() && materials[material].emission != Rgb(0.0f);
  };
  // Whether a mesh has an emissive triangle, asked once per mesh: an instanced mesh is
  // collected once per instance, and 1,000 placements of a dark 871k-triangle mesh would
  // otherwise test 871 M triangles here.
  std::vector<int8_t> mesh_emits(meshes.size(), -1);
  auto emits = [&](const TriangleMesh& mesh) {
    int8_t& known = mesh_emits[size_t(&mesh - meshes.data())];
    if (known < 0) {
      known = mesh.triangle_materials.empty() && emissive(mesh.material);
      for (size_t t = 0; !known && t < mesh.triangle_materials.size(); ++t) known = emissive(mesh.triangle_materials[t]);
    }
    return known == 1;
  };
  auto collect = [&](uint32_t geometry, const TriangleMesh& mesh, const Affine3* to_world) {
    if (!emits(mesh)) return;
    for (uint32_t t = 0; t < mesh.triangle_count(); ++t) {
      const uint32_t material = mesh.material_of(t);
      if (!emissive(material)) continue;
      auto& tris = by_material[material];
      if (!tris) {
        tris = std::make_shared<EmissiveTriangles>();
        tris->texture = materials[material].emission_texture;
        // An unlit material emits its base colour, which COLOR_0 multiplies (glTF 2.0 §3.9.2).
        tris->vertex_colored = materials[material].layers.factors.unlit && materials[material].uses_vertex_color;
      }
      Vec3 p[3];
      SurfaceAttributes corners[3];
      for (int k = 0; k < 3; ++k) {
        const uint32_t v = mesh.indices[3 * size_t(t) + size_t(k)];
        p[k] = mesh.positions[v];
        if (to_world) p[k] = to_world->point(p[k]);
        if (tris->varies()) corners[k] = vertex_attributes(mesh, v);
      }
      const float scale = tris->varies() ? mean_emission_scale(*tris, corners) : 1.0f;
      if (!tris->add(p[0], p[1], p[2], scale)) continue;
      if (tris->varies()) tris->corners.insert(tris->corners.end(), corners, corners + 3);
      tris->index_of.emplace(EmissiveTriangles::key(geometry, t), uint32_t(tris->size() - 1));
    }
  };
  for (uint32_t g = 0; g < geometry_table_.size(); ++g) {
    const GeometryEntry& entry = geometry_table_[g];
    if (entry.kind == GeometryKind::Triangles) collect(g, meshes[entry.index], nullptr);
    if (entry.kind == GeometryKind::Instance)
      collect(g, meshes[instances[entry.index].mesh], &instances[entry.index].object_to_world);
  }
  for (const auto& [material, tris] : by_material) {
    if (tris->size() == 0) continue;
    AreaLight light;
    light.shape = AreaLight::Shape::Triangles;
    light.triangles = tris;
    light.radiance = materials[material].emission;
    light.two_sided = materials[material].two_sided_emission;
    // Whitted's shadow rays per shading point. Fewer than a quad light's 16: an emissive mesh
    // is usually a small part of an asset's light (screens, lamps) and is also seen by every
    // reflected ray, and pixel supersampling adds samples where its penumbrae need them.
    light.samples = 4;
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
                      const Affine3* world_to_object, const Ray& ray, Hit& hit) {
  const float time = ray.time;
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
  const auto interpolate_uv = [&](const std::vector<float>& uvs, int set) {
    const float* uv0 = &uvs[2 * size_t(idx[0])];
    const float* uv1 = &uvs[2 * size_t(idx[1])];
    const float* uv2 = &uvs[2 * size_t(idx[2])];
    hit.attributes.s[set] = uv0[0] * b0 + uv1[0] * u + uv2[0] * v;
    hit.attributes.t[set] = uv0[1] * b0 + uv1[1] * u + uv2[1] * v;
  };
  if (!mesh.uvs.empty()) interpolate_uv(mesh.uvs, 0);
  for (size_t k = 0; k < mesh.extra_uv_sets.size() && k + 1 < size_t(kTexCoordSets); ++k)
    if (!mesh.extra_uv_sets[k].empty()) interpolate_uv(mesh.extra_uv_sets[k], int(k + 1));
  if (!mesh.colors.empty()) {
    const float* c0 = &mesh.colors[4 * size_t(idx[0])];
    const float* c1 = &mesh.colors[4 * size_t(idx[1])];
    const float* c2 = &mesh.colors[4 * size_t(idx[2])];
    hit.attributes.color = Rgb(c0[0], c0[1], c0[2]) * b0 + Rgb(c1[0], c1[1], c1[2]) * u + Rgb(c2[0], c2[1], c2[2]) * v;
    hit.attributes.color_alpha = c0[3] * b0 + c1[3] * u + c2[3] * v;
    hit.attributes.has_color = true;
  }
  if (!mesh.tangents.empty()) {
    const float* t0 = &mesh.tangents[4 * size_t(idx[0])];
    const float* t1 = &mesh.tangents[4 * size_t(idx[1])];
    const float* t2 = &mesh.tangents[4 * size_t(idx[2])];
    Vec3 tangent = Vec3(t0[0], t0[1], t0[2]) * b0 + Vec3(t1[0], t1[1], t1[2]) * u + Vec3(t2[0], t2[1], t2[2]) * v;
    // The sign is constant over a triangle where the tangents were generated (MikkTSpace
    // splits vertices where it changes); the first vertex's stands for the face.
    float sign = t0[3] < 0 ? -1.0f : 1.0f;
    if (instance) {
      // Tangents are directions on the surface and move with it; a mirror reverses the
      // bitangent cross(n, t) would give, so the stored sign flips with it.
      tangent = instance->object_to_world.vector(tangent);
      if (instance->object_to_world.determinant() < 0) sign = -sign;
    }
    hit.shading_tangent = tangent;
    hit.bitangent_sign = sign;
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

// A shading normal that does not send light through the surface: the mirror reflection of
// the direction to the viewer `wo` about `n` must leave on wo's side of the geometric normal
// `ng` (both turned to wo's side). Where it does not, `n` is tilted towards `ng`, along the
// arc between them, until the reflection clears the surface by a small margin, as Cycles'
// ensure_valid_reflection does for bump and normal maps; pbrt-v4 instead lets such samples
// be rejected, which darkens the grazing edges of strong normal maps.
Vec3 valid_reflection_normal(const Vec3& ng, const Vec3& wo, const Vec3& n) {
  const float cos_o = dot(ng, wo);
  const float margin = std::min(0.9f * cos_o, 0.01f);
  const auto clears = [&](const Vec3& m) { return dot(ng, m * (2 * dot(wo, m)) - wo) >= margin; };
  if (clears(n)) return n;
  // At τ = 1 the normal is ng and the reflection leaves at cos_o ≥ margin, so the bisection
  // has a root to close in on.
  float lo = 0, hi = 1;
  for (int i = 0; i < 20; ++i) {
    const float mid = 0.5f * (lo + hi);
    if (clears(normalize(n * (1 - mid) + ng * mid))) hi = mid;
    else lo = mid;
  }
  return normalize(n * (1 - hi) + ng * hi);
}

// The shading normal of a tangent-space normal map on the interpolated normal `n` (glTF
// normalTexture, and KHR_materials_clearcoat's clearcoatNormalTexture on the same tangents):
// the texel's RGB in [0, 1] encodes a unit vector in [−1, 1]³ in the frame (tangent,
// bitangent, normal), with bitangent = cross(normal, tangent) · sign (glTF §3.7.2.1), X and Y
// scaled by the map's scale. `n` itself where the frame or the texel is degenerate.
Vec3 mapped_normal(const Texture& map, float scale, const Vec3& n, const Ray& ray, const Hit& hit) {
  Vec3 t = hit.shading_tangent - n * dot(n, hit.shading_tangent);
  const float t_len = length(t);
  if (!(t_len > 1e-12f)) return n;  // degenerate texture coordinates: no tangent frame
  t = t / t_len;
  const Vec3 b = cross(n, t) * hit.bitangent_sign;
  const Rgb texel = map.lookup(hit.attributes).rgb;
  const Vec3 local((2 * texel.x - 1) * scale, (2 * texel.y - 1) * scale, 2 * texel.z - 1);
  Vec3 mapped = t * local.x + b * local.y + n * local.z;
  const float mapped_len = length(mapped);
  if (!(mapped_len > 0) || !std::isfinite(mapped_len)) return n;
  mapped = mapped / mapped_len;
  const float d_len = length(ray.direction);
  if (!(d_len > 0)) return n;
  const Vec3 wo = ray.direction / -d_len;
  // Work on the viewer's side of the surface, where the reflection must stay.
  const bool front = dot(wo, hit.geometric_normal) >= 0;
  const Vec3 ng = front ? hit.geometric_normal : -hit.geometric_normal;
  const Vec3 fixed = valid_reflection_normal(ng, wo, front ? mapped : -mapped);
  return front ? fixed : -fixed;
}

// The normal maps of a hit with tangents: the base's onto the shading normal, and a
// clearcoat's normal (Hit::coat_normal) where it differs from that: its own map on the
// interpolated normal, or the interpolated normal itself under the base's map (the
// extension: the coat is not normal-mapped by the base's map).
void apply_normal_maps(const Material& m, const Ray& ray, Hit& hit) {
  const Vec3 interpolated = hit.shading_normal;
  if (m.normal_texture) hit.shading_normal = mapped_normal(*m.normal_texture, m.normal_scale, interpolated, ray, hit);
  if (!m.layers.factors.has_clearcoat()) return;
  const Vec3 coat = m.layers.clearcoat_normal_texture
                        ? mapped_normal(*m.layers.clearcoat_normal_texture, m.layers.clearcoat_normal_scale,
                                        interpolated, ray, hit)
                        : interpolated;
  if (coat != hit.shading_normal) hit.coat_normal = coat;
}

}  // namespace

Hit Scene::surface_at(const Ray& ray, const RawHit& raw) const {
  Hit hit;
  hit.t = raw.t;
  hit.primitive = raw.primitive;
  const GeometryEntry& entry = geometry_table_[raw.primitive.geometry];
  switch (entry.kind) {
    case GeometryKind::Triangles:
      triangle_surface(meshes[entry.index], raw.primitive.primitive, raw.u, raw.v, nullptr, nullptr, ray, hit);
      break;
    case GeometryKind::Instance: {
      const MeshInstance& instance = instances[entry.index];
      triangle_surface(meshes[instance.mesh], raw.primitive.primitive, raw.u, raw.v, &instance,
                       &world_to_object_[entry.index], ray, hit);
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
  if (hit.shading_tangent != Vec3(0.0f)) {
    const Material& m = materials[hit.material];
    if (m.normal_texture || m.layers.clearcoat_normal_texture) apply_normal_maps(m, ray, hit);
  }
  return hit;
}

}  // namespace durer
