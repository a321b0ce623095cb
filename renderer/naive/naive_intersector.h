// The naive backend: every ray tested against every primitive, with no acceleration
// structure. It is the reference the Embree backend is checked against, and the place to
// compare ray/primitive formulations side by side. Build it with make_naive_intersector();
// the per-primitive tests are declared here so they can be tested.
#pragma once

#include "renderer/intersector.h"
#include "renderer/scene.h"

namespace durer {

struct NaiveOptions {
  // Which ray/sphere formulation the naive backend uses (renderer/naive/naive_intersector.h):
  // the geometric one with early outs, the textbook b^2 - 4ac quadratic, or durer's stable
  // intersect_sphere (the one the Embree backend uses).
  enum class SphereMethod { Geometric, Algebraic, Stable };
  SphereMethod sphere_method = SphereMethod::Geometric;
};

// Brute force over every primitive, no acceleration structure: the reference backend. The
// scene must outlive the intersector.
std::unique_ptr<Intersector> make_naive_intersector(const Scene& scene, const NaiveOptions& options = {});

// Möller and Trumbore, "Fast, Minimum Storage Ray/Triangle Intersection", JGT 2(1), 1997.
// On a hit in (t_min, t_max) sets t and the barycentrics (u, v) of p1 and p2, Embree's
// convention: p = (1 - u - v) p0 + u p1 + v p2. Edges count as inside. `cull_back` rejects
// hits on the back, where the ray runs along the winding normal cross(p1 − p0, p2 − p0).
bool intersect_triangle_moller_trumbore(const Vec3& origin, const Vec3& direction, const Vec3& p0, const Vec3& p1,
                                        const Vec3& p2, float t_min, float t_max, float& t, float& u, float& v,
                                        bool cull_back = false);

// The geometric ray/sphere test as it is taught (Haines, "Essential Ray Tracing Algorithms",
// in Glassner (ed.), An Introduction to Ray Tracing, 1989, §2.2): project the centre onto
// the ray (t_ca), miss early if the origin is outside and the centre behind, or if the
// squared distance d^2 = |L|^2 - t_ca^2 of the centre from the ray exceeds r^2. Closest root
// in (t_min, t_max); honours Sphere::inside_only (only the exiting root counts).
bool intersect_sphere_geometric(const Vec3& origin, const Vec3& direction, const Sphere& sphere, float t_min,
                                float t_max, float& t_hit);

// The textbook quadratic a t^2 + b t + c = 0 with discriminant b^2 - 4ac and roots
// (-b -+ sqrt(disc)) / 2a. Loses precision for spheres small or far relative to the
// distance (Ray Tracing Gems ch. 7); kept as the formulation to compare against.
bool intersect_sphere_algebraic(const Vec3& origin, const Vec3& direction, const Sphere& sphere, float t_min,
                                float t_max, float& t_hit);

// The ray/sphere test that `method` names; Stable is durer's intersect_sphere (shapes.h).
bool intersect_sphere_by(NaiveOptions::SphereMethod method, const Vec3& origin, const Vec3& direction,
                         const Sphere& sphere, float t_min, float t_max, float& t_hit);

}  // namespace durer
