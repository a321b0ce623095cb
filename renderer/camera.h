// Cameras: a description read from the scene, and the projections built from it.
#pragma once

#include <string>

#include "renderer/ray.h"
#include "renderer/vector.h"

namespace durer {

enum class Projection {
  Perspective,      // pinhole, or a thin lens when aperture_radius > 0
  Fisheye,          // equidistant: angle from the axis proportional to image radius
  Equirectangular,  // longitude across, latitude down: the whole sphere of directions
  Dome,             // an OMNIMAX-style dome master: an equidistant fisheye, its axis tilted up
};

struct CameraDesc {
  Projection projection = Projection::Perspective;
  Vec3 from{0, 0, 5};
  Vec3 at{0, 0, 0};
  Vec3 up{0, 1, 0};
  // Perspective: full field of view across the shorter image axis, edge to edge (pbrt's
  // convention). Fisheye and dome: the full angle across the image circle, up to 360.
  float fov_degrees = 45.0f;
  float hither = 0.0f;          // near clipping distance along the view direction
  float aperture_radius = 0.0f;  // thin lens (Perspective only); 0: a pinhole
  float focal_distance = 1.0f;   // distance along the view direction that is in focus
  float dome_tilt_degrees = 20.0f;  // Dome: how far the fisheye axis is tilted above `at`
};

// Why a camera cannot form an image ("" when it can), naming the key at fault: `from` and
// `at` coinciding, `up` zero or along the view, a field of view outside the projection's
// range, a lens that is not one, numbers that are not finite. The one check every source's
// camera passes (scene files, a batch job's "camera", the command line, a mesh's default view).
std::string camera_error(const CameraDesc& desc);

// Film coordinates run over [0, width] x [0, height], y down, so pixel (i, j) covers
// [i, i+1] x [j, j+1] and its centre is (i + 0.5, j + 0.5).
class Camera {
 public:
  Camera(const CameraDesc& desc, int width, int height);
  // The ray through a film position; (lens_u, lens_v) in [0,1)^2 pick the point on a thin
  // lens. False where the projection covers no direction (outside a fisheye's circle).
  bool generate_ray(float film_x, float film_y, float lens_u, float lens_v, Ray& ray) const;
  // The ray through a film position from the lens centre.
  Ray generate_ray(float film_x, float film_y) const;
  // The film position a world direction from the eye projects to; false if it does not.
  bool project(const Vec3& direction, float& film_x, float& film_y) const;
  const CameraDesc& desc() const { return desc_; }

 private:
  CameraDesc desc_;
  int width_, height_;
  Vec3 eye_, forward_, right_, up_;  // unit basis of the view
  Vec3 axis_, axis_right_, axis_up_;  // fisheye / dome axis basis (tilted for the dome)
  float pixel_ = 0;                  // perspective: one pixel at unit distance
  float half_fov_ = 0;               // fisheye / dome: half the angle, radians
};

using PinholeCamera = Camera;

}  // namespace durer
