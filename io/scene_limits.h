// Limits every scene reader enforces on the numbers it reads.
#pragma once

#include <cstdint>

namespace durer {

// The largest magnitude of any number in a scene file. Beyond it float arithmetic loses the
// geometry anyway, and Embree takes rays only up to 1.8e18 per component (FLT_LARGE; with
// its assertions on, a larger one aborts the process): a shadow ray's direction spans the
// scene, so coordinates must stay well below half of that. Also keeps every number finite as
// a float (1e39 is finite only as a double).
inline constexpr double kMaxSceneNumber = 1e17;

// The most placements one JSON "instances" entry may make. Each is an Embree instance
// geometry of its own in the top-level scene (a few hundred bytes with durer's records), so a
// million cost a few hundred MB before any triangle; a typo in a grid's count should not.
inline constexpr int64_t kMaxInstances = 1000000;

}  // namespace durer
