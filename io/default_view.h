// What a mesh or glTF file without a camera or lights is rendered with, as a thumbnailer
// would: a camera that frames the scene's bounds and a key/fill/back light rig.
#pragma once

#include <vector>

#include "renderer/camera.h"
#include "renderer/vector.h"
#include "renderer/light.h"

namespace durer {

// Looks along -`view_direction` (default: from the front, +z, a little above, as glTF
// models face) at the centre of `bounds`, from just far enough that the box fills the
// width x height image with a small margin. Keeps `fov_degrees` (across the shorter axis).
CameraDesc camera_framing(const Bounds3& bounds, int width, int height, float fov_degrees = 40.0f,
                          Vec3 view_direction = Vec3(0.0f, 0.25f, 1.0f));

// Three point lights without fall-off, placed from the bounds in the camera's frame: a key
// light above and to the left of the camera, a weaker fill to the right, and a back light
// behind the subject that picks out its silhouette. Their intensities sum to about 1.4.
std::vector<PointLight> thumbnail_light_rig(const Bounds3& bounds, const CameraDesc& camera);

}  // namespace durer
