#include "io/default_view.h"

#include <algorithm>
#include <cmath>

namespace durer {

CameraDesc camera_framing(const Bounds3& bounds_in, int width, int height, float fov_degrees, Vec3 view_direction) {
  Bounds3 bounds = bounds_in;
  if (bounds.empty()) bounds = {Vec3(-1.0f), Vec3(1.0f)};
  CameraDesc camera;
  camera.fov_degrees = fov_degrees;
  const Vec3 center = bounds.center();
  const Vec3 back = normalize(view_direction);  // from the subject towards the eye
  const Vec3 world_up = std::fabs(back.y) > 0.99f ? Vec3(0, 0, -1) : Vec3(0, 1, 0);
  const Vec3 right = normalize(cross(world_up, back));
  const Vec3 up = cross(back, right);
  // Half-angles of the view: fov spans the shorter axis.
  const float tan_short = std::tan(fov_degrees * 0.5f * float(M_PI) / 180.0f);
  const float aspect = float(std::max(width, 1)) / float(std::max(height, 1));
  const float tan_x = aspect >= 1 ? tan_short * aspect : tan_short;
  const float tan_y = aspect >= 1 ? tan_short : tan_short / aspect;
  // Each corner at lateral offsets (x, y) and depth z towards the eye needs the eye at
  // distance d >= z + |x| / tan_x and >= z + |y| / tan_y from the centre.
  float distance = 0;
  for (int corner = 0; corner < 8; ++corner) {
    const Vec3 p = Vec3(corner & 1 ? bounds.upper.x : bounds.lower.x, corner & 2 ? bounds.upper.y : bounds.lower.y,
                        corner & 4 ? bounds.upper.z : bounds.lower.z) -
                   center;
    const float z = dot(p, back);
    distance = std::max({distance, z + std::fabs(dot(p, right)) / tan_x, z + std::fabs(dot(p, up)) / tan_y});
  }
  const float radius = 0.5f * length(bounds.diagonal());
  distance = std::max(distance * 1.08f, radius * 1e-3f + 1e-6f);
  camera.from = center + back * distance;
  camera.at = center;
  camera.up = up;
  return camera;
}

std::vector<PointLight> thumbnail_light_rig(const Bounds3& bounds_in, const CameraDesc& camera) {
  Bounds3 bounds = bounds_in;
  if (bounds.empty()) bounds = {Vec3(-1.0f), Vec3(1.0f)};
  const Vec3 center = bounds.center();
  const float radius = std::max(0.5f * length(bounds.diagonal()), 1e-6f);
  const Vec3 forward = normalize(camera.at - camera.from);
  const Vec3 right = normalize(cross(forward, camera.up));
  const Vec3 up = cross(right, forward);
  const float reach = 3.0f * radius;
  auto place = [&](float r, float u, float f) { return center + normalize(right * r + up * u + forward * f) * reach; };
  PointLight key, fill, back;
  // Irradiances (the rig's lights have no fall-off) of pi times a white surface's exitance:
  // glTF and mesh files are in physical units (Lambert rho / pi), and a white diffuse surface
  // facing the key light has radiance 0.75.
  constexpr float kPi = 3.14159265358979323846f;
  key.position = place(-1.0f, 1.2f, -1.0f);  // upper left, on the camera's side
  key.intensity = Rgb(0.75f * kPi);
  fill.position = place(1.2f, 0.2f, -0.8f);  // right, lower, also in front
  fill.intensity = Rgb(0.3f * kPi);
  back.position = place(0.3f, 1.0f, 1.3f);  // above and behind the subject
  back.intensity = Rgb(0.35f * kPi);
  return {key, fill, back};
}

}  // namespace durer
