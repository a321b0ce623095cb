// Where a scene sits: the SPD scenes written as NFF text moved far from the origin and scaled,
// read with the file's coordinates rounded to float as they stand, and camera-relative
// (Scene::file_origin), and compared pixel by pixel with the scene at the origin.
// Header-only so that the study and its test share it.
#pragma once

#include <cstdio>
#include <sstream>
#include <string>
#include <vector>

#include "apps/stability_self_intersection.h"
#include "io/nff_reader.h"
#include "io/spd_generators.h"
#include "renderer/film.h"

namespace durer::stability {

// The NFF text `nff` with every position p replaced by scale * p + (offset, -offset, offset),
// and every length (radii, hither) scaled, computed in double and printed with 17 digits, as a
// modeller exporting the moved scene would write it.
inline std::string moved_nff(const std::string& nff, double scale, double offset) {
  const double shift[3] = {offset, -offset, offset};
  auto number = [](double v) {
    char buffer[32];
    std::snprintf(buffer, sizeof buffer, "%.17g", v);
    return std::string(buffer);
  };
  std::istringstream in(nff);
  std::ostringstream out;
  std::string line;
  int vertex_lines = 0;  // lines of polygon vertices (or cone ends) still to come
  while (std::getline(in, line)) {
    std::istringstream words(line);
    std::vector<std::string> w;
    for (std::string word; words >> word;) w.push_back(word);
    auto moved = [&](size_t first, size_t count_points, bool radius_after) {
      std::string s;
      for (size_t i = 0; i < first; ++i) s += w[i] + " ";
      size_t i = first;
      for (size_t k = 0; k < 3 * count_points; ++k, ++i) s += number(std::stod(w[i]) * scale + shift[k % 3]) + " ";
      if (radius_after) s += number(std::stod(w[i++]) * scale) + " ";
      for (; i < w.size(); ++i) s += w[i] + " ";
      s.pop_back();
      return s;
    };
    if (w.empty() || w[0][0] == '#') {
      out << line << "\n";
    } else if (vertex_lines > 0) {
      // A vertex (its normal, if any, after it, unchanged) or a cone end (its radius after it).
      out << moved(0, 1, w.size() == 4) << "\n";
      --vertex_lines;
    } else if (w[0] == "from" || w[0] == "at" || w[0] == "l") {
      out << moved(1, 1, false) << "\n";
    } else if (w[0] == "s") {
      out << moved(1, 1, true) << "\n";
    } else if (w[0] == "hither") {
      out << "hither " << number(std::stod(w[1]) * scale) << "\n";
    } else if ((w[0] == "p" || w[0] == "pp") && w.size() == 2) {
      vertex_lines = std::stoi(w[1]);
      out << line << "\n";
    } else if (w[0] == "c" && w.size() == 1) {
      vertex_lines = 2;
      out << line << "\n";
    } else {
      out << line << "\n";
    }
  }
  return out.str();
}

inline std::string spd_nff(const std::string& name, int size) {
  std::ostringstream nff;
  spd::write_spd_scene(name, size, nff);
  return nff.str();
}

// The NFF text rendered at size x size with the Whitted integrator and durer's defaults;
// `camera_relative` as read_nff takes it.
inline Film render_nff(const std::string& nff, int size, bool camera_relative) {
  std::istringstream in(nff);
  Scene scene = read_nff(in, "placement", nullptr, camera_relative);
  scene.settings.width = scene.settings.height = size;
  return render_with_offset(scene, RayOffsetPolicy{});
}

// Pixels whose value differs from the reference's in any channel by more than `tolerance`.
inline int pixels_differing(const Film& reference, const Film& test, float tolerance = 0.02f) {
  int count = 0;
  for (int y = 0; y < reference.height(); ++y)
    for (int x = 0; x < reference.width(); ++x) {
      const Rgb& t = test.at(x, y);
      if (!is_finite(t) || max_abs_component(reference.at(x, y) - t) > tolerance) ++count;
    }
  return count;
}

struct PlacementCase {
  double scale;
  double offset;  // the scene is moved by (offset, -offset, offset) after scaling
};

// Moved at scale 1 up to 1e7 away; scaled at the origin; scaled and moved together.
inline std::vector<PlacementCase> placement_cases(bool quick) {
  if (quick) return {{1, 1e3}, {1, 1e5}, {1e-3, 0}, {1e3, 1e8}};
  return {{1, 1e2}, {1, 1e3}, {1, 1e4}, {1, 1e5}, {1, 1e6}, {1, 1e7},
          {1e-3, 0}, {1e3, 0}, {1e-3, 1e2}, {1e3, 1e8}};
}

}  // namespace durer::stability
