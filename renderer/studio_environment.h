// A procedural environment that needs no file: a studio's soft gradient, bright above, a
// neutral horizon and a darker floor, with one broad soft box. The environment of scenes that
// bring no light of their own (a glTF or mesh file without lights; io/scene_loader.h).
#pragma once

#include "renderer/environment.h"

namespace durer {

// An equirectangular image of `width` x width/2 texels (renderer/environment.h's mapping)
// whose top is the world direction `up` (unit length not needed), scaled by `intensity`.
// Radiance: about 1 at the zenith, 0.6 at the horizon, 0.15 at the nadir, and a soft box that
// adds up to 4 within 25 degrees of its centre, 45 degrees above the horizon at u = 3/8.
Environment studio_environment(const Vec3& up = Vec3(0, 0, 1), float intensity = 1.0f, int width = 256);

// The rotation that takes the environment's +Y to the unit direction `up`, turning about the
// axis perpendicular to both (about X when up is -Y).
Affine3 environment_rotation_for_up(const Vec3& up);

}  // namespace durer
