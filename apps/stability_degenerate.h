// Degenerate input: each kind of bad primitive or parameter in a small NFF or JSON scene.
// Each must be skipped with a warning (NFF's report counts it) or rejected with a SceneError
// that names it, and whatever loads must render without a single non-finite sample.
#pragma once

#include <sstream>
#include <string>
#include <vector>

#include "io/json_scene_reader.h"
#include "io/nff_reader.h"
#include "io/scene_error.h"
#include "renderer/embree/embree_intersector.h"
#include "renderer/intersector.h"
#include "renderer/sample_loop.h"
#include "shading/whitted_integrator.h"

namespace durer::stability {

enum class Verdict { Accepted, Skipped, Rejected };

inline const char* verdict_name(Verdict v) {
  switch (v) {
    case Verdict::Accepted:
      return "accepted";
    case Verdict::Skipped:
      return "skipped with a warning";
    case Verdict::Rejected:
      return "rejected with an error";
  }
  return "?";
}

struct DegenerateCase {
  std::string name;
  bool json = false;           // JSON scene, else NFF
  std::string text;
  size_t input_primitives = 0; // primitives the text describes (to tell a skip for JSON)
  Verdict expected = Verdict::Rejected;
};

struct DegenerateOutcome {
  Verdict verdict = Verdict::Accepted;
  std::string message;          // the error, or what was skipped
  uint64_t nonfinite_samples = 0;
  uint64_t nonfinite_pixels = 0;
  bool ok(const DegenerateCase& c) const {
    return verdict == c.expected && nonfinite_samples == 0 && nonfinite_pixels == 0;
  }
};

// A lit 24 x 24 view of one good sphere; `record` adds the degenerate part.
inline std::string nff_with(const std::string& record, const std::string& view_from = "0 -6 1") {
  return "v\nfrom " + view_from +
         "\nat 0 0 0.5\nup 0 0 1\nangle 40\nhither 0.01\nresolution 24 24\n"
         "l 3 -4 6\nf 0.8 0.6 0.4 0.7 0.3 20 0 1\ns 0 0 0.5 0.5\n" +
         record + "\n";
}

inline std::string json_with(const std::string& shape, const std::string& material = R"({"kd": 0.7, "ks": 0.3})",
                             const std::string& camera = R"("from": [0, -6, 1], "at": [0, 0, 0.5], "up": [0, 0, 1])") {
  return R"({"camera": {)" + camera + R"(, "fov": 40}, "render": {"width": 24, "height": 24},
  "lights": [{"position": [3, -4, 6]}], "materials": {"m": )" +
         material + R"(},
  "shapes": [{"type": "sphere", "center": [0, 0, 0.5], "radius": 0.5, "material": "m"})" +
         (shape.empty() ? "" : ", " + shape) + "]}";
}

inline std::vector<DegenerateCase> degenerate_cases() {
  const std::string glass_ior = R"({"transmittance": 1, "kd": 0, "ior": )";
  return {
      {"NFF zero-area triangle (collinear)", false, nff_with("p 3\n0 0 0\n1 0 0\n2 0 0"), 2, Verdict::Skipped},
      {"NFF zero-area polygon (one point)", false, nff_with("p 4\n1 1 1\n1 1 1\n1 1 1\n1 1 1"), 2, Verdict::Skipped},
      {"JSON zero-area triangle (repeated vertex)", true,
       json_with(R"({"type": "mesh", "positions": [0,0,0, 1,0,0, 0,1,0], "indices": [0,1,2, 0,0,1], "material": "m"})"),
       3, Verdict::Skipped},
      {"NFF zero-radius sphere", false, nff_with("s 1 1 1 0"), 2, Verdict::Skipped},
      {"JSON zero-radius sphere", true, json_with(R"({"type": "sphere", "center": [1, 1, 1], "radius": 0})"), 2,
       Verdict::Rejected},
      {"NFF zero-length cone axis", false, nff_with("c 1 1 1 0.5 1 1 1 0.2"), 2, Verdict::Skipped},
      {"JSON zero-length cone axis", true,
       json_with(R"({"type": "cylinder", "base": [1, 1, 1], "apex": [1, 1, 1], "radius": 0.5})"), 2, Verdict::Rejected},
      {"NFF zero-length vertex normals (face normal used)", false,
       nff_with("pp 3\n-1 0 0 0 0 0\n1 0 0 0 0 0\n0 0 1 0 0 0"), 2, Verdict::Accepted},
      {"JSON zero-length vertex normal", true,
       json_with(R"({"type": "mesh", "positions": [-1,0,0, 1,0,0, 0,0,1], "indices": [0,1,2],)"
                 R"( "normals": [0,0,0, 0,-1,0, 0,-1,0]})"),
       2, Verdict::Rejected},
      {"NFF NaN coordinate", false, nff_with("s nan 0 0 1"), 2, Verdict::Rejected},
      {"NFF Inf coordinate", false, nff_with("s 0 inf 0 1"), 2, Verdict::Rejected},
      {"NFF coordinate beyond float range (1e39)", false, nff_with("s 0 0 1e39 1"), 2, Verdict::Rejected},
      {"JSON NaN coordinate (not JSON)", true,
       json_with(R"({"type": "sphere", "center": [NaN, 0, 0], "radius": 1})"), 2, Verdict::Rejected},
      {"JSON coordinate beyond double range (1e400)", true,
       json_with(R"({"type": "sphere", "center": [1e400, 0, 0], "radius": 1})"), 2, Verdict::Rejected},
      {"JSON coordinate beyond float range (1e39)", true,
       json_with(R"({"type": "sphere", "center": [1e39, 0, 0], "radius": 1})"), 2, Verdict::Rejected},
      {"NFF sphere and light at 1e30 (beyond Embree's rays, 1.8e18)", false,
       nff_with("l 1e30 1e30 1e30\ns 1e30 0 0 1e29"), 2, Verdict::Rejected},
      {"NFF sphere and light at 1e16 (within the limit of 1e17)", false,
       nff_with("l -1e16 1e16 1e16\ns 1e16 0 0 1e15"), 2, Verdict::Accepted},
      {"NFF glass with ior 0", false, nff_with("f 1 1 1 0 0 0 1 0\ns 1 1 1 0.3"), 2, Verdict::Rejected},
      {"NFF glass with ior -1.5", false, nff_with("f 1 1 1 0 0 0 1 -1.5\ns 1 1 1 0.3"), 2, Verdict::Rejected},
      {"JSON ior 0", true, json_with("", glass_ior + "0}"), 1, Verdict::Rejected},
      {"JSON ior -1.5", true, json_with("", glass_ior + "-1.5}"), 1, Verdict::Rejected},
      {"NFF negative sphere radius (inside only: NFF's meaning)", false, nff_with("s 0 0 0.5 -3"), 2,
       Verdict::Accepted},
      {"NFF cone radii of mixed sign", false, nff_with("c 1 1 0 0.5 1 1 1 -0.2"), 2, Verdict::Rejected},
      {"JSON negative sphere radius", true, json_with(R"({"type": "sphere", "center": [1, 1, 1], "radius": -1})"), 2,
       Verdict::Rejected},
      {"JSON negative cone radius", true,
       json_with(R"({"type": "cone", "base": [1, 1, 0], "apex": [1, 1, 1], "base_radius": -0.5, "apex_radius": 0})"), 2,
       Verdict::Rejected},
      {"NFF camera with from = at", false, nff_with("", "0 0 0.5"), 1, Verdict::Rejected},
      {"JSON camera with from = at", true, json_with("", R"({"kd": 0.7})", R"("from": [0, 0, 0.5], "at": [0, 0, 0.5])"),
       1, Verdict::Rejected},
      {"JSON camera with up along the view", true,
       json_with("", R"({"kd": 0.7})", R"("from": [0, 0, 5], "at": [0, 0, 0.5], "up": [0, 0, 1])"), 1,
       Verdict::Rejected},
  };
}

// Reads the case; renders what loads with the Embree backend at the scene's 24 x 24 and
// counts non-finite samples (the sample loop keeps them out of the film) and non-finite
// pixels. The caller sets up TracingThreads.
inline DegenerateOutcome run_degenerate_case(const DegenerateCase& c) {
  DegenerateOutcome out;
  Scene scene;
  try {
    if (c.json) {
      scene = read_json_scene(c.text, "case.json");
    } else {
      std::istringstream in(c.text);
      NffReadReport report;
      scene = read_nff(in, "case.nff", &report);
      if (report.skipped_degenerate > 0) {
        out.verdict = Verdict::Skipped;
        out.message = std::to_string(report.skipped_degenerate) + " skipped";
      }
    }
  } catch (const SceneError& e) {
    out.verdict = Verdict::Rejected;
    out.message = e.what();
    return out;
  }
  if (c.json && scene.primitive_count() < c.input_primitives) {
    out.verdict = Verdict::Skipped;
    out.message = std::to_string(c.input_primitives - scene.primitive_count()) + " skipped";
  }
  const auto intersector = make_embree_intersector(scene);
  WhittedOptions options;
  options.max_depth = scene.settings.max_depth;
  WhittedIntegrator integrator(scene, *intersector, options);
  RenderStats stats;
  const Film film = render_image(scene, *intersector, integrator, scene.settings, stats);
  out.nonfinite_samples = stats.rays.nonfinite_samples;
  for (const Rgb& p : film.pixels())
    if (!is_finite(p)) ++out.nonfinite_pixels;
  return out;
}

}  // namespace durer::stability
