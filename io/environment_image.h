// Reading an equirectangular environment image (renderer/environment.h) through OpenImageIO.
#pragma once

#include <cstddef>
#include <string>

#include "renderer/environment.h"

namespace durer {

// The width:height ratio an equirectangular image must have (2:1), and how far from it one may
// stray (some panoramas are a few texels off, such as 4096 x 2049).
inline constexpr double kEquirectAspect = 2.0;
inline constexpr double kEquirectAspectTolerance = 0.02;
// The most texels an environment image may have: 16384 x 8192, 1.5 GiB as float RGB.
inline constexpr size_t kMaxEnvironmentTexels = size_t(16384) * 8192;

// Reads `path` (EXR, HDR, or anything else OpenImageIO decodes) into `environment`'s image as
// linear RGB: floating-point files are taken as linear; 8- and 16-bit integer ones (PNG, JPEG)
// as sRGB-encoded, and decoded, unless the file says it is linear. Grey images become RGB;
// alpha and further channels are dropped. Negative and non-finite values become 0, since they
// are no radiance. Throws std::runtime_error naming `path` when the file is missing, cannot be
// decoded or is not about 2:1.
void read_environment_image(const std::string& path, Environment& environment);

}  // namespace durer
