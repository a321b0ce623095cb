#include "renderer/naive/naive_intersector.h"

#include <cmath>
#include <vector>

#include "renderer/shapes.h"

namespace durer {

bool intersect_triangle_moller_trumbore(const Vec3& origin, const Vec3& direction, const Vec3& p0, const Vec3& p1,
                                        const Vec3& p2, float t_min, float t_max, float& t, float& u, float& v,
                                        bool cull_back) {
  const Vec3 e1 = p1 - p0, e2 = p2 - p0;
  // Cramer's rule on  O + t D = p0 + u e1 + v e2, with the determinant as a triple product:
  // det = e1 · (D × e2) = −D · (e1 × e2), negative where the ray meets the back.
  const Vec3 pvec = cross(direction, e2);
  const float det = dot(e1, pvec);
  // Only an exact zero is parallel: the paper's absolute epsilon on det would depend on the
  // scene's scale (det grows with |D| |e|^2). A near-zero det gives huge u or v, rejected below.
  if (det == 0 || (cull_back && det < 0)) return false;
  const float inv_det = 1.0f / det;
  const Vec3 tvec = origin - p0;
  const float bu = dot(tvec, pvec) * inv_det;
  // Comparisons written so that a NaN (from an infinite inv_det) fails them.
  if (!(bu >= 0 && bu <= 1)) return false;
  const Vec3 qvec = cross(tvec, e1);
  const float bv = dot(direction, qvec) * inv_det;
  if (!(bv >= 0 && bu + bv <= 1)) return false;
  const float bt = dot(e2, qvec) * inv_det;
  if (!(bt > t_min && bt < t_max)) return false;
  t = bt;
  u = bu;
  v = bv;
  return true;
}

namespace {

// The closest of the two roots t0 <= t1 in (t_min, t_max); t0 is where the ray enters, t1
// where it leaves. An inside-only sphere is seen only from within, so only t1 counts there.
bool closest_sphere_root(float t0, float t1, bool inside_only, float t_min, float t_max, float& t_hit) {
  if (!inside_only && t0 > t_min && t0 < t_max) {
    t_hit = t0;
    return true;
  }
  if (t1 > t_min && t1 < t_max) {
    t_hit = t1;
    return true;
  }
  return false;
}

}  // namespace

bool intersect_sphere_geometric(const Vec3& origin, const Vec3& direction, const Sphere& sphere, float t_min,
                                float t_max, float& t_hit) {
  // The method works in distances along a unit direction; t = s / |D| converts back.
  const float len = length(direction);
  if (!(len > 0)) return false;
  const Vec3 dir = direction / len;
  const Vec3 l = sphere.center - origin;
  const float l2 = dot(l, l);
  const float r2 = sphere.radius * sphere.radius;
  const float tca = dot(l, dir);
  const bool outside = l2 > r2;
  // Origin outside and the centre behind it: both roots are negative. (Valid for t_min >= 0.)
  if (outside && tca < 0 && t_min >= 0) return false;
  const float d2 = l2 - tca * tca;  // squared distance from the centre to the ray's line
  if (d2 > r2) return false;
  const float thc = std::sqrt(r2 - d2);
  return closest_sphere_root((tca - thc) / len, (tca + thc) / len, sphere.inside_only, t_min, t_max, t_hit);
}

bool intersect_sphere_algebraic(const Vec3& origin, const Vec3& direction, const Sphere& sphere, float t_min,
                                float t_max, float& t_hit) {
  const Vec3 oc = origin - sphere.center;
  const float a = dot(direction, direction);
  const float b = 2.0f * dot(direction, oc);
  const float c = dot(oc, oc) - sphere.radius * sphere.radius;
  const float discriminant = b * b - 4.0f * a * c;
  if (!(discriminant >= 0) || !(a > 0)) return false;
  const float root = std::sqrt(discriminant);
  return closest_sphere_root((-b - root) / (2.0f * a), (-b + root) / (2.0f * a), sphere.inside_only, t_min, t_max,
                             t_hit);
}

bool intersect_sphere_by(NaiveOptions::SphereMethod method, const Vec3& origin, const Vec3& direction,
                         const Sphere& sphere, float t_min, float t_max, float& t_hit) {
  switch (method) {
    case NaiveOptions::SphereMethod::Geometric:
      return intersect_sphere_geometric(origin, direction, sphere, t_min, t_max, t_hit);
    case NaiveOptions::SphereMethod::Algebraic:
      return intersect_sphere_algebraic(origin, direction, sphere, t_min, t_max, t_hit);
    case NaiveOptions::SphereMethod::Stable:
      return intersect_sphere(origin, direction, sphere, t_min, t_max, t_hit);
  }
  return false;
}

namespace {

class NaiveIntersector final : public Intersector {
 public:
  NaiveIntersector(const Scene& scene, const NaiveOptions& options) : scene_(scene), options_(options) {
    for (const Material& m : scene.materials) culled_.push_back(m.cull_back_faces);
  }

  bool intersect(const Ray& ray, Hit& hit) const override {
    RawHit raw;
    if (!find_hit<false>(ray, raw)) return false;
    hit = scene_.surface_at(ray, raw);
    return true;
  }

  bool occluded(const Ray& ray) const override {
    RawHit raw;
    return find_hit<true>(ray, raw);
  }

  std::string name() const override { return "naive"; }

 private:
  // The closest hit among the triangles of `mesh` in (t_min, t_max), shrinking t_max to it.
  // Culled triangles are not hit from behind; for an instance, `o` and `d` are in the mesh's
  // own space, where the winding defines the front however the instance mirrors it (glTF's
  // reversed winding under a negative determinant).
  template <bool any_hit>
  bool mesh_hit(const TriangleMesh& mesh, uint32_t id, const Vec3& o, const Vec3& d, float t_min, float& t_max,
                RawHit& raw, bool& found, float time = 0.0f) const {
    bool hit = false;
    const size_t count = mesh.triangle_count();
    const bool moving = !mesh.positions_end.empty();
    for (size_t i = 0; i < count; ++i) {
      const uint32_t* idx = &mesh.indices[3 * i];
      float t, u, v;
      Vec3 p[3] = {mesh.positions[idx[0]], mesh.positions[idx[1]], mesh.positions[idx[2]]};
      if (moving)
        for (int k = 0; k < 3; ++k) p[k] = p[k] * (1 - time) + mesh.positions_end[idx[k]] * time;
      const uint32_t material = mesh.material_of(i);
      const bool cull = material < culled_.size() && culled_[material];
      if (!intersect_triangle_moller_trumbore(o, d, p[0], p[1], p[2], t_min, t_max, t, u, v, cull)) continue;
      hit = found = true;
      if (any_hit) return true;
      raw = {t, u, v, {id, uint32_t(i)}};
      t_max = t;
    }
    return hit;
  }

  // Every primitive in turn, the interval shrinking to the closest hit so far; with
  // `any_hit`, the first hit ends the search (shadow rays need no closest one).
  template <bool any_hit>
  bool find_hit(const Ray& ray, RawHit& raw) const {
    const Vec3& o = ray.origin;
    const Vec3& d = ray.direction;
    float t_max = ray.t_max;
    bool found = false;
    const auto& table = scene_.geometry_table();
    for (uint32_t id = 0; id < table.size(); ++id) {
      switch (table[id].kind) {
        case GeometryKind::Triangles:
          if (mesh_hit<any_hit>(scene_.meshes[table[id].index], id, o, d, ray.t_min, t_max, raw, found, ray.time) && any_hit)
            return true;
          break;
        case GeometryKind::Instance: {
          // The ray into the mesh's own space; an affine map keeps the parameter t, so hits
          // compare with the others as they are.
          const Affine3& to_object = scene_.world_to_object(table[id].index);
          const TriangleMesh& mesh = scene_.meshes[scene_.instances[table[id].index].mesh];
          if (mesh_hit<any_hit>(mesh, id, to_object.point(o), to_object.vector(d), ray.t_min, t_max, raw, found) &&
              any_hit)
            return true;
          break;
        }
        case GeometryKind::Spheres:
          for (size_t i = 0; i < scene_.spheres.size(); ++i) {
            float t;
            Sphere sphere = scene_.spheres[i];
            sphere.center = sphere.center_at(ray.time);
            if (!intersect_sphere_by(options_.sphere_method, o, d, sphere, ray.t_min, t_max, t)) continue;
            if (any_hit) return true;
            raw = {t, 0, 0, {id, uint32_t(i)}};
            t_max = t;
            found = true;
          }
          break;
        case GeometryKind::Cones:
          for (size_t i = 0; i < scene_.cones.size(); ++i) {
            float t;
            if (!intersect_cone(o, d, scene_.cones[i], ray.t_min, t_max, t)) continue;
            if (any_hit) return true;
            raw = {t, 0, 0, {id, uint32_t(i)}};
            t_max = t;
            found = true;
          }
          break;
      }
    }
    return found;
  }

  const Scene& scene_;
  NaiveOptions options_;
  std::vector<bool> culled_;  // per material: Material::cull_back_faces
};

}  // namespace

std::unique_ptr<Intersector> make_naive_intersector(const Scene& scene, const NaiveOptions& options) {
  return std::make_unique<NaiveIntersector>(scene, options);
}

}  // namespace durer
