// durer-stability: where the classic methods fail and whether durer's choices hold, with
// numbers. Prints each section as a markdown table, writes the tables as CSV and the
// renders that show the failures as PNG into --out, then charts the CSVs with
// scripts/plot_stability.py (Debian's python3-matplotlib) when it is installed.
#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <map>

#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "apps/stability_degenerate.h"
#include "apps/stability_optics.h"
#include "apps/stability_recursion.h"
#include "apps/stability_report.h"
#include "apps/stability_scenes.h"
#include "apps/stability_placement.h"
#include "apps/stability_self_intersection.h"
#include "apps/stability_sphere_precision.h"
#include "apps/stability_watertightness.h"
#include "io/image_output.h"
#include "io/ply_reader.h"
#include "io/polygon_mesh.h"
#include "io/scene_error.h"
#include "renderer/embree/embree_intersector.h"
#include "renderer/naive/naive_intersector.h"
#include "renderer/threading.h"

namespace fs = std::filesystem;

namespace durer::stability {
namespace {

struct StudyOptions {
  std::string out = "stability";
  bool quick = false;
  int threads = 0;
  std::string dragon;       // empty: look in the usual places
  bool no_dragon = false;
  bool no_plots = false;
  bool no_images = false;
};

// Where scripts/fetch-dragon caches the Stanford dragon: $DURER_DRAGON, else
// $DURER_CACHE/dragon/dragon_vrip.ply, else ~/.cache/durer/dragon/dragon_vrip.ply. Empty if absent.
std::string find_dragon() {
  if (const char* env = std::getenv("DURER_DRAGON"); env && *env) return env;
  const char* cache = std::getenv("DURER_CACHE");
  const char* home = std::getenv("HOME");
  const fs::path path = cache && *cache ? fs::path(cache) / "dragon/dragon_vrip.ply"
                        : home && *home ? fs::path(home) / ".cache/durer/dragon/dragon_vrip.ply"
                                        : fs::path();
  return !path.empty() && fs::is_regular_file(path) ? path.string() : "";
}

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

void section(const std::string& title, const std::string& note) {
  std::cout << "## " << title << "\n\n" << note << "\n\n";
}

// ---------------------------------------------------------------- self-intersection

void run_self_intersection(const StudyOptions& opt) {
  const int size = opt.quick ? 96 : 160;
  section("Self-intersection",
          fmt::format("Bad pixels (acne + leaks) of a {0}x{0} render, against the unscaled render with durer's "
                      "error-bound offset; a pixel is bad where the reference is smooth over 5x5 pixels and any "
                      "channel differs by more than 0.02. Scale s about the origin, then moved by (d, -d, d).",
                      size));
  struct NamedScene {
    std::string name;
    Scene scene;
  };
  const std::vector<NamedScene> scenes = {{"sphereflake (balls 3)", sphereflake_scene(3, size)},
                                          {"large floor", large_floor_scene(size)}};
  const auto methods = offset_methods();
  const auto where = placements(opt.quick);
  Table csv({"scene", "scale", "offset", "method", "acne", "leaks", "bad_pixels", "nonfinite_samples"});
  std::vector<std::string> columns = {"scene", "scale s", "offset d"};
  for (const auto& m : methods) columns.push_back(m.name);
  Table table(columns);
  const bool images = !opt.no_images;
  if (images) {
    fs::create_directories(fs::path(opt.out) / "images");
    // A method that no longer fails must not leave an old run's picture behind.
    for (const auto& entry : fs::directory_iterator(fs::path(opt.out) / "images"))
      if (entry.path().filename().string().find("_worst.png") != std::string::npos) fs::remove(entry.path());
  }
  for (const NamedScene& ns : scenes) {
    const Film reference = render_with_offset(ns.scene, RayOffsetPolicy{});
    const std::string slug = ns.name.substr(0, ns.name.find(' '));
    if (images) write_image((fs::path(opt.out) / "images" / (slug + "_reference.png")).string(), reference, {});
    std::map<std::string, int> worst;
    for (const Placement& p : where) {
      const Scene moved = scaled_and_moved(ns.scene, p.scale, Vec3(p.offset, -p.offset, p.offset));
      std::vector<std::string> row = {ns.name, format_number(p.scale), format_number(p.offset)};
      for (const OffsetMethod& m : methods) {
        RenderStats stats;
        const Film film = render_with_offset(moved, m.policy, &stats);
        const PixelFaults f = count_pixel_faults(reference, film);
        csv.add({ns.name, format_number(p.scale), format_number(p.offset), m.name, std::to_string(f.acne),
                 std::to_string(f.leaks), std::to_string(f.total()), std::to_string(stats.rays.nonfinite_samples)});
        row.push_back(f.total() == 0 ? "0" : fmt::format("{} ({}+{})", f.total(), f.acne, f.leaks));
        if (images && f.total() > worst[m.name]) {
          worst[m.name] = f.total();
          std::string method_slug = m.name;
          for (char& c : method_slug)
            if (c == ' ') c = '_';
          write_image((fs::path(opt.out) / "images" / fmt::format("{}_{}_worst.png", slug, method_slug)).string(),
                      film, {});
        }
      }
      table.add(row);
    }
  }
  table.print_markdown(std::cout);
  std::cout << "Cells: bad pixels (acne + leaks): acne darker than the reference, leaks brighter.\n\n";
  csv.write_csv((fs::path(opt.out) / "self_intersection.csv").string());
}

// ---------------------------------------------------------------- ray/sphere precision

void run_sphere_precision(const StudyOptions& opt) {
  const int rays = opt.quick ? 20000 : 200000;
  section("Ray/sphere precision",
          fmt::format("{} rays per ratio from origins in [-1,1]^3 at a unit sphere, aimed at the inner half of its "
                      "silhouette; error |t - t_exact| in ulps of t (float's spacing at t) against the same float ray "
                      "solved in long double, median / max; misses: rays that hit in exact arithmetic but not by "
                      "the method.",
                      rays));
  const NaiveOptions::SphereMethod methods[] = {NaiveOptions::SphereMethod::Geometric,
                                                NaiveOptions::SphereMethod::Algebraic,
                                                NaiveOptions::SphereMethod::Stable};
  Table csv({"method", "ratio", "rays", "misses", "miss_rate", "median_ulps", "max_ulps", "max_rel_error"});
  std::vector<std::string> columns = {"distance / radius"};
  for (auto m : methods) columns.push_back(std::string(sphere_method_name(m)) + ": error (ulps), misses");
  Table table(columns);
  for (double ratio : sphere_ratios(opt.quick)) {
    std::vector<std::string> row = {format_number(ratio)};
    for (auto m : methods) {
      const SpherePrecision p = measure_sphere_precision(m, ratio, rays);
      const double miss_rate = p.rays ? double(p.misses) / double(p.rays) : 0;
      csv.add({sphere_method_name(m), fmt::format("{:g}", ratio), std::to_string(p.rays), std::to_string(p.misses),
               fmt::format("{:g}", miss_rate), fmt::format("{:g}", p.median_ulps), fmt::format("{:g}", p.max_ulps),
               fmt::format("{:g}", p.max_relative_error)});
      row.push_back(fmt::format("{} / {}, {:.3g}%", format_number(p.median_ulps), format_number(p.max_ulps),
                                100 * miss_rate));
    }
    table.add(row);
  }
  table.print_markdown(std::cout);
  csv.write_csv((fs::path(opt.out) / "sphere_precision.csv").string());
}

// ---------------------------------------------------------------- watertightness

void run_watertightness(const StudyOptions& opt) {
  const uint64_t rays_per_category = opt.quick ? 25000 : 2500000;
  section("Watertightness",
          fmt::format("{} rays per category (4 categories per mesh), aimed at random points of shared edges (5-95% "
                      "along) and at vertices, from a distance log-uniform between the local edge length and a "
                      "quarter of the mesh's diagonal: outside in front of every triangle there, inside behind "
                      "them. A leak is a ray with no hit up to just past its target. Naive Moller-Trumbore (durer's "
                      "naive backend's triangle test) and the watertight test of Woop, Benthin and Wald (JCGT "
                      "2013) are run on the triangles around the target (sharing a vertex with those that meet "
                      "there); Embree traces the whole mesh.",
                      rays_per_category));
  struct NamedMesh {
    std::string name;
    TriangleMesh mesh;
  };
  std::vector<NamedMesh> meshes;
  meshes.push_back({"icosphere (level 5, r = 1)", icosphere_mesh(5)});
  meshes.push_back({"icosphere (level 3, r = 10 at (1000, -300, 70))", icosphere_mesh(3, {1000, -300, 70}, 10)});
  std::string dragon_note;
  if (!opt.no_dragon) {
    const std::string path = opt.dragon.empty() ? find_dragon() : opt.dragon;
    if (path.empty()) {
      dragon_note = "Stanford dragon: absent (scripts/fetch-dragon caches it; or --dragon FILE.ply), skipped.";
    } else {
      try {
        meshes.push_back({"Stanford dragon (" + fs::path(path).filename().string() + ")",
                          triangulate(read_ply_file(path), 0)});
      } catch (const SceneError& e) {
        dragon_note = std::string("Stanford dragon: ") + e.what() + ", skipped.";
      }
    }
  }
  const WatertightMethod methods[] = {WatertightMethod::MollerTrumbore, WatertightMethod::Watertight,
                                      WatertightMethod::EmbreeDefault, WatertightMethod::EmbreeRobust,
                                      WatertightMethod::EmbreeWatertight};
  const std::pair<AimSide, AimTarget> categories[] = {{AimSide::Outside, AimTarget::Edge},
                                                      {AimSide::Outside, AimTarget::Vertex},
                                                      {AimSide::Inside, AimTarget::Edge},
                                                      {AimSide::Inside, AimTarget::Vertex}};
  Table csv({"mesh", "triangles", "rays_from", "method", "rays", "leaks", "leak_rate", "seconds"});
  std::vector<std::string> columns = {"mesh", "rays"};
  for (auto m : methods) columns.push_back(std::string(watertight_method_name(m)) + " leaks");
  Table table(columns);
  for (const NamedMesh& nm : meshes) {
    const MeshTopology topo = mesh_topology(nm.mesh);
    const Scene scene = mesh_scene(nm.mesh);
    EmbreeOptions fast, robust;  // Embree's own triangles, without and with RTC_SCENE_FLAG_ROBUST
    fast.robust = false;
    fast.triangles = robust.triangles = EmbreeOptions::Triangles::Embree;
    EmbreeOptions watertight;
    watertight.triangles = EmbreeOptions::Triangles::Watertight;
    const auto embree_default = make_embree_intersector(scene, fast);
    const auto embree_robust = make_embree_intersector(scene, robust);
    const auto embree_watertight = make_embree_intersector(scene, watertight);
    const std::string mesh_label = fmt::format("{}, {} triangles", nm.name, nm.mesh.triangle_count());
    std::vector<LeakCount> totals(std::size(methods));
    for (const auto& [side, target] : categories) {
      std::vector<std::string> row = {mesh_label + ", " + aim_name(side, target), ""};
      for (size_t mi = 0; mi < std::size(methods); ++mi) {
        const WatertightMethod m = methods[mi];
        const Intersector* intersector = m == WatertightMethod::EmbreeDefault  ? embree_default.get()
                                         : m == WatertightMethod::EmbreeRobust ? embree_robust.get()
                                         : m == WatertightMethod::EmbreeWatertight ? embree_watertight.get()
                                                                                   : nullptr;
        const LeakCount c = count_leaks(nm.mesh, topo, m, intersector, side, target, rays_per_category);
        csv.add({nm.name, std::to_string(nm.mesh.triangle_count()), aim_name(side, target), watertight_method_name(m),
                 std::to_string(c.rays), std::to_string(c.leaks),
                 fmt::format("{:g}", c.rays ? double(c.leaks) / double(c.rays) : 0.0),
                 fmt::format("{:.3f}", c.seconds)});
        row[1] = std::to_string(c.rays);
        row.push_back(c.leaks == 0 ? "0" : fmt::format("{} ({:.2g})", c.leaks, double(c.leaks) / double(c.rays)));
        totals[mi].rays += c.rays;
        totals[mi].leaks += c.leaks;
      }
      table.add(row);
    }
    std::vector<std::string> total_row = {"**" + mesh_label + ", all**", "**" + std::to_string(totals[0].rays) + "**"};
    for (const LeakCount& t : totals) total_row.push_back(fmt::format("**{}**", t.leaks));
    table.add(total_row);
    if (topo.skipped_edges > 0)
      std::cout << fmt::format("{}: {} edges not aimed at (boundary, non-manifold or inconsistently oriented).\n\n",
                               nm.name, topo.skipped_edges);
  }
  table.print_markdown(std::cout);
  if (!dragon_note.empty()) std::cout << dragon_note << "\n\n";
  csv.write_csv((fs::path(opt.out) / "watertightness.csv").string());
}

// ---------------------------------------------------------------- grazing and critical angles

void run_optics(const StudyOptions& opt) {
  section("Grazing and critical angles",
          "shading/optics.h at glass (n = 1.5) / air interfaces. R from fresnel_dielectric, T from the Fresnel "
          "transmission coefficients (both float); R error: against 1 - T in double. Refracted: refract() found "
          "a direction (else total internal reflection).");
  Table csv({"case", "cos_i", "eta_i", "eta_t", "R", "T", "abs_R_plus_T_minus_1", "R_error", "refracted", "finite"});
  Table table({"case", "cos i", "R", "T", "abs(R+T-1)", "R error", "refracted", "finite"});
  for (const InterfaceCase& c : interface_cases()) {
    const InterfaceResult r = check_interface(c);
    csv.add({c.name, fmt::format("{:.9g}", c.cos_i), fmt::format("{:g}", c.eta_i), fmt::format("{:g}", c.eta_t),
             fmt::format("{:.9g}", r.reflectance), fmt::format("{:.9g}", r.transmittance),
             fmt::format("{:.3g}", r.energy_error), fmt::format("{:.3g}", r.reflectance_error),
             r.refracted ? "yes" : "no", r.finite ? "yes" : "no"});
    table.add({c.name, fmt::format("{:.9g}", c.cos_i), fmt::format("{:.7g}", r.reflectance),
               fmt::format("{:.7g}", r.transmittance), fmt::format("{:.2g}", r.energy_error),
               fmt::format("{:.2g}", r.reflectance_error), r.refracted ? "yes" : "no (TIR)",
               r.finite ? "yes" : "**NO**"});
  }
  table.print_markdown(std::cout);
  const InterfaceSweep sweep = sweep_interface(opt.quick ? 100000 : 1000000);
  const GlassRays glass = trace_glass_rays(opt.quick ? 2000 : 20000);
  std::cout << fmt::format(
      "Sweep of {} cosines (evenly spaced, and every float within 10,000 steps of the critical angle, both ways): "
      "{} non-finite, max |R+T-1| = {:.2g}, max R error = {:.2g} (float's rounding of cos t near the critical "
      "angle).\n\n"
      "Whitted integrator: {} rays grazing a glass sphere's silhouette (1e-3 … 1e-7 inside it, on it, just off it) "
      "and leaving a glass block within 1e-5 rad of the critical angle ({} of them past it): {} non-finite radiance "
      "values.\n\n",
      sweep.samples, sweep.nonfinite, sweep.max_energy_error, sweep.max_reflectance_error, glass.rays,
      glass.total_internal_reflections,
      glass.nonfinite);
  csv.add({"sweep", std::to_string(sweep.samples), "", "", "", "", fmt::format("{:.3g}", sweep.max_energy_error),
           fmt::format("{:.3g}", sweep.max_reflectance_error), "", std::to_string(sweep.nonfinite) + " non-finite"});
  csv.add({"integrator glass rays", std::to_string(glass.rays), "", "", "", "", "", "", "",
           std::to_string(glass.nonfinite) + " non-finite"});
  csv.write_csv((fs::path(opt.out) / "optics.csv").string());
}

// ---------------------------------------------------------------- deep recursion

void run_recursion(const StudyOptions& opt) {
  section("Deep recursion",
          "Two parallel mirrors 2 apart, a camera between them looking straight at one (field of view 0.001 deg), "
          "depth limit 10,000, contribution threshold 0.001, 1-pixel tiles so every worker thread runs deep "
          "paths.");
  Table csv({"ks", "max_depth", "paths", "depth_reached", "seconds", "nonfinite_samples"});
  Table table({"mirror Ks", "max depth", "paths", "depth reached", "time", "non-finite samples"});
  struct Run {
    float ks;
    int size;
  };
  for (const Run r : {Run{0.9f, opt.quick ? 8 : 16}, Run{0.999f, opt.quick ? 4 : 8}, Run{1.0f, opt.quick ? 4 : 8}}) {
    const MirrorRun m = run_parallel_mirrors(r.ks, 10000, r.size);
    csv.add({fmt::format("{:g}", m.ks), std::to_string(m.max_depth), std::to_string(m.paths),
             fmt::format("{:.1f}", m.mean_depth), fmt::format("{:.3f}", m.seconds), std::to_string(m.nonfinite)});
    table.add({fmt::format("{:g}", m.ks), std::to_string(m.max_depth), std::to_string(m.paths),
               fmt::format("{:.1f}", m.mean_depth), fmt::format("{:.2f} s", m.seconds), std::to_string(m.nonfinite)});
  }
  table.print_markdown(std::cout);
  csv.write_csv((fs::path(opt.out) / "recursion.csv").string());
}

// ---------------------------------------------------------------- placement

void run_placement(const StudyOptions& opt) {
  const int size = opt.quick ? 96 : 128;
  section("Placement",
          fmt::format("Pixels of a {0}x{0} Whitted render (of {1}) that differ by more than 0.02 in any channel from "
                      "the same scene at the origin, when the NFF file moves it: every position p written as "
                      "s p + (d, -d, d) and every length as s times it, in 17 digits. \"file coordinates\": "
                      "positions rounded to float as the file gives them; \"camera-relative\": durer's reading, "
                      "in double less the viewpoint, then rounded.",
                      size, size * size));
  struct Named {
    const char* name;
    std::string nff;
  };
  const std::vector<Named> scenes = {{"sphereflake (balls 3)", spd_nff("balls", 3)},
                                     {"tetra 4", spd_nff("tetra", 4)},
                                     {"mount 4", spd_nff("mount", 4)}};
  Table csv({"scene", "scale", "offset", "reading", "pixels_differing", "pixels"});
  Table table({"scene", "scale s", "offset d", "file coordinates", "camera-relative"});
  for (const Named& scene : scenes) {
    const Film reference[2] = {render_nff(scene.nff, size, false), render_nff(scene.nff, size, true)};
    for (const PlacementCase& c : placement_cases(opt.quick)) {
      const std::string moved = moved_nff(scene.nff, c.scale, c.offset);
      std::vector<std::string> row = {scene.name, format_number(c.scale), format_number(c.offset)};
      for (int relative = 0; relative < 2; ++relative) {
        const int differing = pixels_differing(reference[relative], render_nff(moved, size, relative == 1));
        csv.add({scene.name, format_number(c.scale), format_number(c.offset),
                 relative ? "camera-relative" : "file coordinates", std::to_string(differing),
                 std::to_string(size * size)});
        row.push_back(fmt::format("{} ({:.1f}%)", differing, 100.0 * differing / (size * size)));
      }
      table.add(row);
    }
  }
  table.print_markdown(std::cout);
  csv.write_csv((fs::path(opt.out) / "placement.csv").string());
}

// ---------------------------------------------------------------- degenerate input

void run_degenerate(const StudyOptions& opt) {
  section("Degenerate input",
          "Each case is one bad primitive or parameter in a small NFF or JSON scene; what loads is rendered at "
          "24x24 (Embree) and its non-finite samples counted.");
  Table csv({"case", "format", "expected", "verdict", "message", "nonfinite_samples", "nonfinite_pixels", "ok"});
  Table table({"case", "expected", "got", "message", "non-finite samples", "ok"});
  // The readers' warnings would interleave with the table.
  const auto level = spdlog::get_level();
  spdlog::set_level(spdlog::level::err);
  for (const DegenerateCase& c : degenerate_cases()) {
    const DegenerateOutcome o = run_degenerate_case(c);
    csv.add({c.name, c.json ? "json" : "nff", verdict_name(c.expected), verdict_name(o.verdict), o.message,
             std::to_string(o.nonfinite_samples), std::to_string(o.nonfinite_pixels), o.ok(c) ? "yes" : "no"});
    std::string message = o.message;
    for (char& ch : message)
      if (ch == '|' || ch == '\n') ch = ' ';
    if (message.size() > 90) message = message.substr(0, 87) + "...";
    table.add({c.name, verdict_name(c.expected), verdict_name(o.verdict), message, std::to_string(o.nonfinite_samples),
               o.ok(c) ? "yes" : "**NO**"});
  }
  spdlog::set_level(level);
  table.print_markdown(std::cout);
  csv.write_csv((fs::path(opt.out) / "degenerate.csv").string());
}

// ---------------------------------------------------------------- charts

void plot(const StudyOptions& opt) {
  const std::string script = std::string(DURER_SOURCE_DIR) + "/scripts/plot_stability.py";
  if (std::system("/usr/bin/python3 -c 'import matplotlib' >/dev/null 2>&1") != 0) {
    std::cout << "Charts: skipped: /usr/bin/python3 has no matplotlib (apt-get install python3-matplotlib), then "
                 "run /usr/bin/python3 " << script << " " << opt.out << "\n";
    return;
  }
  const std::string command = "/usr/bin/python3 '" + script + "' '" + opt.out + "'";
  if (std::system(command.c_str()) != 0) std::cout << "Charts: " << command << " failed\n";
}

}  // namespace
}  // namespace durer::stability

int main(int argc, char** argv) {
  using namespace durer;
  using namespace durer::stability;
  StudyOptions opt;
  std::vector<std::string> only;
  CLI::App app{"durer-stability: where ray-tracing methods fail, measured, and whether durer's choices hold"};
  app.add_option("--out", opt.out, "Folder for the CSV tables, charts and images (default: stability)");
  app.add_flag("--quick", opt.quick, "Fewer scales, rays and samples: about a tenth of the time");
  app.add_option("--threads", opt.threads, "Worker threads (default 0: one per core)");
  app.add_option("--dragon", opt.dragon, "PLY file of the Stanford dragon (default: where scripts/fetch-dragon "
                                         "caches it, $DURER_DRAGON or ~/.cache/durer/dragon/dragon_vrip.ply)");
  app.add_flag("--no-dragon", opt.no_dragon, "Skip the dragon even if it is present");
  app.add_flag("--no-plots", opt.no_plots, "Write the CSV tables only");
  app.add_flag("--no-images", opt.no_images, "Do not write the self-intersection renders");
  app.add_option("--only", only, "Run only these sections: self-intersection, sphere, watertight, optics, recursion, "
                                 "placement, degenerate")
      ->check(CLI::IsMember(
          {"self-intersection", "sphere", "watertight", "optics", "recursion", "placement", "degenerate"}));
  CLI11_PARSE(app, argc, argv);
  try {
    fs::create_directories(opt.out);
    TracingThreads threads(opt.threads);
    std::cout << fmt::format("# durer stability study{}\n\n{} threads; output in {}\n\n", opt.quick ? " (quick)" : "",
                             threads.thread_count(), opt.out);
    const auto wanted = [&](const char* name) {
      return only.empty() || std::find(only.begin(), only.end(), name) != only.end();
    };
    const std::pair<const char*, void (*)(const StudyOptions&)> sections[] = {
        {"self-intersection", run_self_intersection}, {"sphere", run_sphere_precision},
        {"watertight", run_watertightness},           {"optics", run_optics},
        {"recursion", run_recursion},                 {"placement", run_placement},
        {"degenerate", run_degenerate}};
    const auto start = std::chrono::steady_clock::now();
    for (const auto& [name, run] : sections) {
      if (!wanted(name)) continue;
      const auto section_start = std::chrono::steady_clock::now();
      run(opt);
      std::cout << fmt::format("*{}: {:.1f} s*\n\n", name, seconds_since(section_start));
      std::cout.flush();
    }
    if (!opt.no_plots) plot(opt);
    std::cout << fmt::format("Total: {:.1f} s\n", seconds_since(start));
  } catch (const std::exception& e) {
    std::cerr << "durer-stability: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
