// Grazing and critical angles: shading/optics.h at the angles where its formulas divide by
// (nearly) zero, and the Whitted integrator on rays that meet glass there. R comes from
// fresnel_dielectric; T is computed independently from the Fresnel transmission
// coefficients (Born & Wolf §1.5.2), so R + T = 1 is a check, not an identity.
#pragma once

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "renderer/embree/embree_intersector.h"
#include "renderer/intersector.h"
#include "renderer/sample_loop.h"
#include "shading/optics.h"
#include "shading/whitted_integrator.h"

namespace durer::stability {

// Transmittance of unpolarised light: T = (eta_t cos_t)/(eta_i cos_i) (t_s^2 + t_p^2) / 2,
// written as 2 eta_i eta_t cos_i cos_t [1/(eta_i cos_i + eta_t cos_t)^2 +
// 1/(eta_t cos_i + eta_i cos_t)^2], which has no 0/0 at grazing incidence; 0 past the
// critical angle. In float it takes the same steps to cos_t as fresnel_dielectric, so
// R + T - 1 shows the formulas' own error; in double it is the reference.
template <typename Real>
Real fresnel_transmittance(Real cos_i, Real eta_i, Real eta_t) {
  cos_i = std::min(Real(1), std::max(Real(0), cos_i));
  const Real sin_t = eta_i / eta_t * std::sqrt(std::max(Real(0), Real(1) - cos_i * cos_i));
  if (sin_t >= Real(1)) return Real(0);
  const Real cos_t = std::sqrt(std::max(Real(0), Real(1) - sin_t * sin_t));
  const Real s = eta_i * cos_i + eta_t * cos_t, p = eta_t * cos_i + eta_i * cos_t;
  if (s == 0 || p == 0) return Real(0);
  return Real(2) * eta_i * eta_t * cos_i * cos_t * (Real(1) / (s * s) + Real(1) / (p * p));
}

struct InterfaceCase {
  std::string name;
  float cos_i;
  float eta_i, eta_t;
};

struct InterfaceResult {
  InterfaceCase c;
  float reflectance = 0;       // R, fresnel_dielectric
  float transmittance = 0;     // T, fresnel_transmittance in float
  bool refracted = false;      // refract() found a transmitted direction
  bool finite = true;          // R, T and the direction are all finite, the direction unit
  double energy_error = 0;     // |R + T - 1|
  double reflectance_error = 0;  // |R - (1 - T_double)|: float's rounding, largest near the critical angle
};

inline InterfaceResult check_interface(const InterfaceCase& c) {
  InterfaceResult r;
  r.c = c;
  r.reflectance = fresnel_dielectric(c.cos_i, c.eta_i, c.eta_t);
  r.transmittance = fresnel_transmittance<float>(c.cos_i, c.eta_i, c.eta_t);
  const float sin_i = std::sqrt(std::max(0.0f, 1.0f - c.cos_i * c.cos_i));
  const Vec3 n(0, 0, 1), d(sin_i, 0, -c.cos_i);
  Vec3 t;
  r.refracted = refract(d, n, c.eta_i / c.eta_t, t);
  r.finite = std::isfinite(r.reflectance) && std::isfinite(r.transmittance) && r.reflectance >= 0 &&
             r.reflectance <= 1;
  if (r.refracted) r.finite = r.finite && is_finite(t) && std::fabs(length(t) - 1.0f) < 1e-5f && t.z <= 0;
  r.energy_error = std::fabs(double(r.reflectance) + double(r.transmittance) - 1.0);
  r.reflectance_error =
      std::fabs(double(r.reflectance) - (1.0 - fresnel_transmittance<double>(c.cos_i, c.eta_i, c.eta_t)));
  return r;
}

// The critical angle of glass (n = 1.5) leaving into air, exactly and one float step either
// side; grazing incidence entering and leaving; a cosine so small its square underflows.
inline std::vector<InterfaceCase> interface_cases() {
  const float n = 1.5f;
  const float cos_c = std::sqrt(1.0f - 1.0f / (n * n));  // cos of asin(1/1.5) = 41.81°
  return {
      {"glass->air at the critical angle", cos_c, n, 1.0f},
      {"glass->air one float below it", std::nextafter(cos_c, 2.0f), n, 1.0f},
      {"glass->air one float beyond it", std::nextafter(cos_c, 0.0f), n, 1.0f},
      {"glass->air at grazing (cos 0)", 0.0f, n, 1.0f},
      {"air->glass at grazing (cos 0)", 0.0f, 1.0f, n},
      {"air->glass at cos 1e-7", 1e-7f, 1.0f, n},
      {"air->glass at cos 1e-30 (cos^2 underflows)", 1e-30f, 1.0f, n},
      {"air->glass at normal incidence", 1.0f, 1.0f, n},
      {"air->glass, cos a hair above 1", std::nextafter(1.0f, 2.0f), 1.0f, n},
      {"air->glass, cos a hair below 0", -1e-7f, 1.0f, n},
  };
}

struct InterfaceSweep {
  uint64_t samples = 0;
  uint64_t nonfinite = 0;
  double max_energy_error = 0;
  double max_reflectance_error = 0;
};

// Every float cosine in [0, 1] near the critical angle (10,000 steps either side) and
// `samples` evenly spaced ones, both directions of glass (n = 1.5) and air.
inline InterfaceSweep sweep_interface(int samples) {
  InterfaceSweep s;
  const float n = 1.5f;
  const float cos_c = std::sqrt(1.0f - 1.0f / (n * n));
  const auto visit = [&](float cos_i) {
    for (int dir = 0; dir < 2; ++dir) {
      const InterfaceResult r = check_interface({"", cos_i, dir ? n : 1.0f, dir ? 1.0f : n});
      ++s.samples;
      if (!r.finite) ++s.nonfinite;
      s.max_energy_error = std::max(s.max_energy_error, r.energy_error);
      s.max_reflectance_error = std::max(s.max_reflectance_error, r.reflectance_error);
    }
  };
  for (int i = 0; i <= samples; ++i) visit(float(i) / float(samples));
  float lo = cos_c, hi = cos_c;
  for (int i = 0; i < 10000; ++i) {
    visit(lo);
    visit(hi);
    lo = std::nextafter(lo, 0.0f);
    hi = std::nextafter(hi, 2.0f);
  }
  return s;
}

// A glass sphere (n = 1.5) seen by rays that graze its silhouette, and a camera inside a
// glass block looking up at its top face around the critical angle: the integrator's
// radiance along each ray must be finite.
struct GlassRays {
  uint64_t rays = 0;
  uint64_t nonfinite = 0;
  uint64_t total_internal_reflections = 0;  // rays past the critical angle (block only)
};

inline Scene glass_scene() {
  Scene scene;
  Material glass;
  glass.name = "glass";
  glass.kd = 0.0f;
  glass.ks = 0.0f;
  glass.transmittance = 1.0f;
  glass.ior = 1.5f;
  Material floor;
  floor.name = "floor";
  floor.color = {0.8f, 0.8f, 0.8f};
  scene.materials = {glass, floor};
  Sphere s;
  s.center = {0, 0, 1};
  s.radius = 1;
  s.material = 0;
  scene.spheres.push_back(s);
  // A closed glass box, 4 x 4 x 2, away from the sphere: x in [10, 14], y in [-2, 2], z in [0, 2].
  TriangleMesh box;
  box.material = 0;
  const Vec3 lo{10, -2, 0}, hi{14, 2, 2};
  for (int i = 0; i < 8; ++i) box.positions.push_back({i & 1 ? hi.x : lo.x, i & 2 ? hi.y : lo.y, i & 4 ? hi.z : lo.z});
  const uint32_t faces[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& f : faces) box.indices.insert(box.indices.end(), {f[0], f[1], f[2], f[0], f[2], f[3]});
  scene.meshes.push_back(box);
  TriangleMesh ground;
  ground.material = 1;
  ground.positions = {{-50, -50, -0.01f}, {50, -50, -0.01f}, {50, 50, -0.01f}, {-50, 50, -0.01f}};
  ground.indices = {0, 1, 2, 0, 2, 3};
  scene.meshes.push_back(ground);
  scene.point_lights.push_back({{3, -4, 8}, Rgb(1.0f), false});
  scene.background = {0.2f, 0.3f, 0.5f};
  scene.finalize();
  return scene;
}

inline GlassRays trace_glass_rays(int rays_per_case) {
  const Scene scene = glass_scene();
  const auto intersector = make_embree_intersector(scene);
  WhittedOptions options;
  options.max_depth = 16;
  WhittedIntegrator integrator(scene, *intersector, options);
  GlassRays g;
  const auto trace = [&](const Ray& ray) {
    SampleContext context;
    const Rgb value = integrator.radiance(ray, context);
    ++g.rays;
    if (!is_finite(value)) ++g.nonfinite;
  };
  // Silhouette of the sphere seen from (0, -10, 1): rays whose closest approach to the
  // centre is 1 - k ulps of the radius (grazing entry) or just beyond it (a near miss).
  for (int i = 0; i < rays_per_case; ++i) {
    const float phi = 6.2831853f * float(i) / float(rays_per_case);
    const float offsets[] = {-1e-3f, -1e-5f, -1e-7f, 0.0f, 1e-7f};
    for (float e : offsets) {
      const float rho = 1.0f + e;
      Ray ray;
      ray.origin = {0, -10, 1};
      const Vec3 target{rho * std::cos(phi), 0, 1 + rho * std::sin(phi)};
      ray.direction = normalize(target - ray.origin);
      trace(ray);
    }
  }
  // Inside the block, from (12, 0, 0.5), up at the top face (z = 2, 1.5 above) at angles
  // around the critical angle: incidence angle theta from the vertical.
  const double critical = std::asin(1.0 / 1.5);
  for (int i = 0; i < rays_per_case; ++i) {
    const double theta = critical + (double(i) / double(rays_per_case) - 0.5) * 2e-5;
    Ray ray;
    ray.origin = {12, 0, 0.5f};
    ray.direction = {float(std::sin(theta)), 0, float(std::cos(theta))};
    if (theta > critical) ++g.total_internal_reflections;
    trace(ray);
  }
  // Exactly the critical angle in float, and the float directions either side of it.
  const float sc = 1.0f / 1.5f, cc = std::sqrt(1.0f - sc * sc);
  for (int k = -50; k <= 50; ++k) {
    Ray ray;
    ray.origin = {12, 0, 0.5f};
    float x = sc;
    for (int j = 0; j < std::abs(k); ++j) x = std::nextafter(x, k < 0 ? 0.0f : 1.0f);
    ray.direction = {x, 0, cc};
    trace(ray);
  }
  return g;
}

}  // namespace durer::stability
