#include "renderer/camera.h"

#include <algorithm>
#include <cmath>

#include "renderer/sampling.h"

namespace durer {

std::string camera_error(const CameraDesc& c) {
  auto finite = [](const Vec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); };
  if (!finite(c.from)) return "camera.from is not finite";
  if (!finite(c.at)) return "camera.at is not finite";
  if (!finite(c.up)) return "camera.up is not finite";
  // As for every number of a scene (io/scene_limits.h): Embree takes ray origins only up to
  // 1.8e18 per component, and a view from so far sees the scene as less than a pixel.
  if (!(max_abs_component(c.from) <= 1e17f)) return "camera.from is beyond 1e17";
  if (!(max_abs_component(c.at) <= 1e17f)) return "camera.at is beyond 1e17";
  const Vec3 view = c.at - c.from;
  if (!finite(view) || !(length(view) > 0)) return "camera.at coincides with camera.from";
  const Vec3 forward = normalize(view);
  const float up_length = length(c.up);
  if (!(up_length > 0) || !std::isfinite(up_length)) return "camera.up is zero";
  // Parallel to the view (to float's precision): no "up" to orient the image by.
  if (!(length(cross(forward, c.up / up_length)) > 1e-6f)) return "camera.up is parallel to the view direction";
  // The view must survive the subtraction: `from` so far out that `at - from` rounds away the
  // scene's own extent leaves a direction but no picture of it.
  if (!finite(forward) || std::fabs(length(forward) - 1.0f) > 1e-3f) return "camera.from and camera.at are too far apart";
  const float max_fov = c.projection == Projection::Perspective ? 179.0f : 360.0f;
  if (!(c.fov_degrees > 0 && c.fov_degrees <= max_fov))
    return "camera.fov must be in (0, " + std::to_string(int(max_fov)) + "] degrees for this projection";
  if (!(c.aperture_radius >= 0) || !std::isfinite(c.aperture_radius)) return "camera.aperture_radius must not be negative";
  if (!(c.focal_distance > 0) || !std::isfinite(c.focal_distance)) return "camera.focal_distance must be positive";
  if (!std::isfinite(c.hither) || c.hither < 0) return "camera.hither must not be negative";
  if (!std::isfinite(c.dome_tilt_degrees)) return "camera.dome_tilt is not finite";
  return "";
}

Camera::Camera(const CameraDesc& desc, int width, int height) : desc_(desc), width_(width), height_(height) {
  eye_ = desc.from;
  forward_ = normalize(desc.at - desc.from);
  // NFF allows an up vector that is not perpendicular to the view: keep its plane only.
  right_ = normalize(cross(forward_, desc.up));
  up_ = cross(right_, forward_);
  const float tan_half = std::tan(desc.fov_degrees * 0.5f * kPi / 180.0f);
  pixel_ = 2.0f * tan_half / float(std::min(width, height));
  half_fov_ = std::min(desc.fov_degrees, 360.0f) * 0.5f * kPi / 180.0f;
  axis_ = forward_;
  axis_up_ = up_;
  axis_right_ = right_;
  if (desc.projection == Projection::Dome) {
    const float tilt = desc.dome_tilt_degrees * kPi / 180.0f;
    axis_ = forward_ * std::cos(tilt) + up_ * std::sin(tilt);
    axis_up_ = up_ * std::cos(tilt) - forward_ * std::sin(tilt);
  }
}

Ray Camera::generate_ray(float film_x, float film_y) const {
  Ray ray;
  if (!generate_ray(film_x, film_y, 0.5f, 0.5f, ray)) ray.t_max = -1.0f;
  return ray;
}

bool Camera::generate_ray(float film_x, float film_y, float lens_u, float lens_v, Ray& ray) const {
  ray = Ray();
  ray.origin = eye_;
  switch (desc_.projection) {
    case Projection::Perspective: {
      const Vec3 d = forward_ + right_ * ((film_x - 0.5f * width_) * pixel_) - up_ * ((film_y - 0.5f * height_) * pixel_);
      ray.direction = normalize(d);
      if (desc_.aperture_radius > 0) {
        // Thin lens: every ray through the lens meets the chief ray on the plane of focus.
        const Vec3 focus = eye_ + d * desc_.focal_distance;
        float lx, ly;
        concentric_disk(lens_u, lens_v, lx, ly);
        ray.origin = eye_ + (right_ * lx + up_ * ly) * desc_.aperture_radius;
        ray.direction = normalize(focus - ray.origin);
      }
      // The hither plane is perpendicular to the view direction, so t_min grows off-axis.
      ray.t_min = desc_.hither > 0 ? desc_.hither / dot(ray.direction, forward_) : 0.0f;
      return true;
    }
    case Projection::Fisheye:
    case Projection::Dome: {
      const float half = 0.5f * float(std::min(width_, height_));
      const float nx = (film_x - 0.5f * width_) / half, ny = (0.5f * height_ - film_y) / half;
      const float r = std::sqrt(nx * nx + ny * ny);
      if (r > 1.0f) return false;
      const float theta = r * half_fov_;
      const float phi = std::atan2(ny, nx);
      ray.direction = axis_ * std::cos(theta) + (axis_right_ * std::cos(phi) + axis_up_ * std::sin(phi)) * std::sin(theta);
      return true;
    }
    case Projection::Equirectangular: {
      const float longitude = (film_x / width_ - 0.5f) * 2.0f * kPi;
      const float latitude = (0.5f - film_y / height_) * kPi;
      ray.direction = (forward_ * std::cos(longitude) + right_ * std::sin(longitude)) * std::cos(latitude) +
                      up_ * std::sin(latitude);
      return true;
    }
  }
  return false;
}

bool Camera::project(const Vec3& direction, float& film_x, float& film_y) const {
  const Vec3 w = normalize(direction);
  switch (desc_.projection) {
    case Projection::Perspective: {
      const float depth = dot(w, forward_);
      if (depth <= 0) return false;
      film_x = 0.5f * width_ + dot(w, right_) / depth / pixel_;
      film_y = 0.5f * height_ - dot(w, up_) / depth / pixel_;
      return true;
    }
    case Projection::Fisheye:
    case Projection::Dome: {
      const float theta = std::acos(std::clamp(dot(w, axis_), -1.0f, 1.0f));
      if (theta > half_fov_) return false;
      const float r = theta / half_fov_;
      const float phi = std::atan2(dot(w, axis_up_), dot(w, axis_right_));
      const float half = 0.5f * float(std::min(width_, height_));
      film_x = 0.5f * width_ + r * std::cos(phi) * half;
      film_y = 0.5f * height_ - r * std::sin(phi) * half;
      return true;
    }
    case Projection::Equirectangular: {
      const float latitude = std::asin(std::clamp(dot(w, up_), -1.0f, 1.0f));
      const float longitude = std::atan2(dot(w, right_), dot(w, forward_));
      film_x = (longitude / (2.0f * kPi) + 0.5f) * width_;
      film_y = (0.5f - latitude / kPi) * height_;
      return true;
    }
  }
  return false;
}

}  // namespace durer
