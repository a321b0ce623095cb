// Reader for Eric Haines' Neutral File Format (NFF, SPD 3.9): v/from/at/up/angle/hither/
// resolution, b, l, f, c, s, p, pp and # comments.
#pragma once

#include <istream>
#include <string>

#include "renderer/scene.h"

namespace durer {

struct NffReadReport {
  int skipped_degenerate = 0;  // zero-area polygons, zero-radius spheres and cones
};

// Throws SceneError naming the file and line for malformed input. `camera_relative`: the
// scene in the frame of its viewpoint (Scene::file_origin); false keeps the file's coordinates,
// for the stability study's comparison.
Scene read_nff(std::istream& in, const std::string& source_name, NffReadReport* report = nullptr,
               bool camera_relative = true);
Scene read_nff_file(const std::string& path, NffReadReport* report = nullptr);

// NFF's `angle` is the full field of view from the centre of the top pixel row to the centre
// of the bottom row at `resolution`; durer's cameras take it edge to edge.
float nff_angle_to_edge_fov(float angle_degrees, int resolution);

}  // namespace durer
