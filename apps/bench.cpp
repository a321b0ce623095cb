// durer-bench: Embree against the naive backend over a ladder of scene sizes, the limit of
// what Embree alone does with the rays a render traced, and the memory of the largest
// sphereflake. Writes bench.csv, bench.json and, through scripts/plot_bench.py,
// a log-log chart of time per ray against primitive count.
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "apps/bench_scenes.h"
#include "apps/render_assembly.h"
#include "io/nff_reader.h"
#include "io/scene_loader.h"
#include "renderer/embree/embree_intersector.h"
#include "renderer/embree/embree_replay.h"
#include "renderer/intersector.h"
#include "renderer/naive/naive_intersector.h"
#include "renderer/recording_intersector.h"
#include "renderer/sample_loop.h"
#include "renderer/threading.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace durer::bench {
namespace {

struct BenchOptions {
  std::string out_dir = "bench-results";
  bool quick = false;
  double naive_budget_s = 60;  // per ladder series
  int threads = 2;
  int ladder_size = 128;
  int limit_size = 1024;
  // The Embree/naive ratios of the targets' rungs, on the rays of an image this size: a band of
  // `band_rows` full rows across its middle (a crop window), which naive can afford.
  int band_size = 1024;
  int band_rows = 32;
  bool run_band = true;
  std::string limit_scene;  // empty: balls.nff from the shared folder
  int probe_level = 7;
  int probe_size = 1024;
  std::vector<std::string> series;  // empty: every series of the ladder
  bool run_ladder = true, run_limit = true, run_probe = true, plot = true;
  bool run_naive = true;  // false: Embree only, every naive rung extrapolated (or absent)
  std::string triangles = "embree";  // Embree's triangle test (durer's --triangles); see --help

  EmbreeOptions embree_options() const {
    EmbreeOptions options;
    if (triangles == "watertight") options.triangles = EmbreeOptions::Triangles::Watertight;
    if (triangles == "embree") options.triangles = EmbreeOptions::Triangles::Embree;
    return options;
  }
};

// ---------------------------------------------------------------------------------------
// Rendering and timing

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

// One render, with the CPU time it took beside the wall-clock time in its stats: on cores
// that other processes share, CPU time hardly moves while wall-clock time does.
struct TimedRender {
  RenderStats stats;
  double cpu_s = 0;
};

TimedRender render_once(const Scene& scene, const Intersector& intersector, const RenderSettings& settings) {
  TimedRender r;
  const double cpu_start = process_cpu_seconds();
  r.stats = render_scene(scene, settings, intersector, RenderProvenance{}).stats;
  r.cpu_s = process_cpu_seconds() - cpu_start;
  return r;
}

// Wall-clock and CPU seconds of repeated renders.
struct RenderTimes {
  std::vector<double> wall, cpu;
  void add(const TimedRender& r) {
    wall.push_back(r.stats.seconds);
    cpu.push_back(r.cpu_s);
  }
  double total_wall() const {
    double t = 0;
    for (double w : wall) t += w;
    return t;
  }
};

RenderSettings bench_settings(const Scene& scene, int size, int threads) {
  RenderSettings s = scene.settings;
  s.width = s.height = size;
  s.samples_per_pixel = 1;
  s.threads = threads;
  s.packet_primary_rays = true;
  return s;
}

// Bytes of the geometry the scene itself holds (and shares with Embree).
int64_t scene_geometry_bytes(const Scene& scene) {
  int64_t bytes = int64_t(scene.spheres.size() * sizeof(Sphere) + scene.cones.size() * sizeof(Cone));
  for (const TriangleMesh& m : scene.meshes)
    bytes += int64_t(m.positions.size() * sizeof(Vec3) + m.indices.size() * sizeof(uint32_t) +
                     m.normals.size() * sizeof(Vec3) + m.triangle_materials.size() * sizeof(uint32_t) +
                     m.uvs.size() * sizeof(float));
  return bytes;
}

int64_t peak_rss_bytes() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return int64_t(usage.ru_maxrss) * 1024;  // Linux reports kilobytes
}

// One backend on one rung of the ladder.
struct Measurement {
  bool present = false;       // measured, or extrapolated
  bool extrapolated = false;  // from the linear fit, not run
  int builds = 0;
  double build_s = 0;      // wall-clock, median over `builds`
  double build_cpu_s = 0;  // CPU time of all the build's threads, median over `builds`
  // The textbook Embree build of the same meshes (bare_embree_triangle_build), each run right
  // after one of durer's, medians; 0 where the scene is not triangles alone.
  double bare_build_s = 0, bare_build_cpu_s = 0;
  int64_t embree_bytes = 0, embree_peak_bytes = 0;
  uint64_t rays = 0;   // rays one render traces
  int renders = 0;
  double render_s = 0;      // wall-clock, median over `renders`
  double cpu_render_s = 0;  // CPU time of all threads, median over `renders`
  double ns_per_ray = 0;      // wall-clock
  double cpu_ns_per_ray = 0;  // CPU (thread-nanoseconds per ray: about threads x wall when alone)

  void set_medians(const RenderTimes& t) {
    renders = int(t.wall.size());
    render_s = median(t.wall);
    cpu_render_s = median(t.cpu);
    ns_per_ray = rays ? render_s * 1e9 / double(rays) : 0;
    cpu_ns_per_ray = rays ? cpu_render_s * 1e9 / double(rays) : 0;
  }
};

// Renders until at least `min_renders` renders and `min_seconds` of them have been timed.
void time_renders(const Scene& scene, const Intersector& intersector, const RenderSettings& settings,
                  RenderTimes& times, size_t min_renders, double min_seconds) {
  const size_t start = times.wall.size();
  double total = 0;
  while (times.wall.size() - start < min_renders || (total < min_seconds && times.wall.size() - start < 25)) {
    const TimedRender r = render_once(scene, intersector, settings);
    times.add(r);
    total += r.stats.seconds;
  }
}

// Builds the BVH (up to three times while builds are short, for a median), then renders
// until at least three renders and half a second of them have been timed. Returns the
// intersector, for more renders to be timed around naive's.
std::unique_ptr<Intersector> measure_embree(const Scene& scene, const RenderSettings& settings,
                                            const BenchOptions& opt, Measurement& m, RenderTimes& times) {
  m.present = true;
  std::vector<double> builds, build_cpu, bare, bare_cpu;
  std::unique_ptr<Intersector> intersector;
  // Embree's own triangles on a mesh-only scene: a bare build can be paired with each of ours.
  const bool pair_bare = !any_watertight_mesh(scene, opt.embree_options().triangles) && scene.spheres.empty() &&
                         scene.cones.empty() && scene.instances.empty() && !scene.has_motion();
  for (int i = 0; i < 3; ++i) {
    intersector.reset();
    EmbreeBuildStats stats;
    EmbreeOptions options = opt.embree_options();
    options.build_stats = &stats;
    intersector = make_embree_intersector(scene, options);
    builds.push_back(stats.build_seconds);
    build_cpu.push_back(stats.cpu_seconds);
    m.embree_bytes = stats.bytes;
    m.embree_peak_bytes = stats.peak_bytes;
    if (pair_bare) {
      const BareBuild b = bare_embree_triangle_build(scene, opt.embree_options());
      bare.push_back(b.seconds);
      bare_cpu.push_back(b.cpu_seconds);
    }
    if (stats.build_seconds > 0.5) break;
  }
  m.builds = int(builds.size());
  m.build_s = median(builds);
  m.build_cpu_s = median(build_cpu);
  m.bare_build_s = median(bare);
  m.bare_build_cpu_s = median(bare_cpu);
  m.present = true;
  m.rays = render_once(scene, *intersector, settings).stats.rays.total();  // warm-up
  time_renders(scene, *intersector, settings, times, 3, 0.5);
  m.set_medians(times);
  return intersector;
}

// One render (three when renders are short), median.
Measurement measure_naive(const Scene& scene, const RenderSettings& settings) {
  Measurement m;
  m.present = true;
  const auto intersector = make_naive_intersector(scene);
  RenderTimes times;
  const TimedRender first = render_once(scene, *intersector, settings);
  m.rays = first.stats.rays.total();
  times.add(first);
  while (times.wall.size() < 3 && first.stats.seconds < 0.3) times.add(render_once(scene, *intersector, settings));
  m.set_medians(times);
  return m;
}

// ---------------------------------------------------------------------------------------
// The ladder

struct Rung {
  std::string series, label;
  size_t primitives = 0;
  int64_t scene_bytes = 0;
  std::string bvh;  // the build quality and flags that EmbreeOptions' Auto chose
  Measurement embree, naive;
};

struct LadderStep {
  std::string label;
  std::function<Scene()> make;
  bool naive_required = false;  // run naive here whatever the budget says (a target's rung)
};

struct Series {
  std::string name;
  std::vector<LadderStep> steps;
};

// Naive's time per ray grows as a * n: a from the largest measured rungs (the geometric
// mean of ns_per_ray / n over the last two), the constant part being negligible there.
double naive_slope(const std::vector<Rung>& rungs, bool cpu = false) {
  std::vector<double> slopes;
  for (const Rung& r : rungs)
    if (r.naive.present && !r.naive.extrapolated)
      slopes.push_back((cpu ? r.naive.cpu_ns_per_ray : r.naive.ns_per_ray) / double(r.primitives));
  if (slopes.empty()) return 0;
  if (slopes.size() == 1) return slopes.back();
  return std::sqrt(slopes[slopes.size() - 1] * slopes[slopes.size() - 2]);
}

// What make_embree_intersector's default options build for a scene of `primitives`.
std::string bvh_choice(size_t primitives) {
  const EmbreeOptions defaults;
  std::string quality;
  switch (choose_build_quality(defaults.build_quality, primitives)) {
    case EmbreeOptions::BuildQuality::Low:
      quality = "low";
      break;
    case EmbreeOptions::BuildQuality::High:
      quality = "high";
      break;
    default:
      quality = "medium";
      break;
  }
  return quality + (choose_compact(defaults.compact, primitives) ? "+compact" : "");
}

std::string fmt_count(size_t n) {
  std::string digits = std::to_string(n), out;
  for (size_t i = 0; i < digits.size(); ++i) {
    if (i > 0 && (digits.size() - i) % 3 == 0) out += ',';
    out += digits[i];
  }
  return out;
}

std::vector<Rung> run_series(const Series& series, const BenchOptions& opt) {
  std::vector<Rung> rungs;
  double budget_left = opt.naive_budget_s;
  bool naive_stopped = false;
  for (const LadderStep& step : series.steps) {
    Rung rung;
    rung.series = series.name;
    rung.label = step.label;
    {
      const Scene scene = step.make();
      rung.primitives = scene.primitive_count();
      rung.scene_bytes = scene_geometry_bytes(scene);
      rung.bvh = bvh_choice(rung.primitives);
      const RenderSettings settings = bench_settings(scene, opt.ladder_size, opt.threads);
      RenderTimes embree_times;
      const auto embree = measure_embree(scene, settings, opt, rung.embree, embree_times);
      // Run naive only while the budget is predicted to allow it.
      const double predicted_s = naive_slope(rungs) * double(rung.primitives) * double(rung.embree.rays) * 1e-9;
      if (opt.run_naive && (step.naive_required || (!naive_stopped && predicted_s <= budget_left))) {
        rung.naive = measure_naive(scene, settings);
        budget_left -= rung.naive.render_s * rung.naive.renders;
        // As many Embree renders again after naive's, so that both medians span the same
        // stretch of a shared machine's load.
        time_renders(scene, *embree, settings, embree_times, embree_times.wall.size(), 0);
        rung.embree.set_medians(embree_times);
      } else {
        naive_stopped = true;  // and the larger rungs after it, but for required ones
      }
    }
    std::cerr << fmt::format("  {:<16} {:>12} prims  embree: build {:.4f} s, {:.1f} B/prim, {:.0f} ns/ray",
                             series.name + " " + step.label, fmt_count(rung.primitives), rung.embree.build_s,
                             double(rung.embree.embree_bytes + rung.scene_bytes) / double(rung.primitives),
                             rung.embree.ns_per_ray);
    if (rung.naive.present)
      std::cerr << fmt::format("  naive: {:.0f} ns/ray ({:.0f}x)", rung.naive.ns_per_ray,
                               rung.naive.ns_per_ray / rung.embree.ns_per_ray);
    std::cerr << std::endl;
    rungs.push_back(rung);
  }
  const double slope = naive_slope(rungs), cpu_slope = naive_slope(rungs, true);
  for (Rung& r : rungs) {
    if (r.naive.present || slope <= 0) continue;  // nothing measured: nothing to extrapolate
    r.naive.present = r.naive.extrapolated = true;
    r.naive.rays = r.embree.rays;
    r.naive.ns_per_ray = slope * double(r.primitives);
    r.naive.cpu_ns_per_ray = cpu_slope * double(r.primitives);
    r.naive.render_s = r.naive.ns_per_ray * double(r.naive.rays) * 1e-9;
    r.naive.cpu_render_s = r.naive.cpu_ns_per_ray * double(r.naive.rays) * 1e-9;
  }
  return rungs;
}

std::vector<Series> ladder(const BenchOptions& opt) {
  std::vector<Series> all;
  std::vector<size_t> triangles = {100, 1000, 4096, 10000, 65536, 100000, 1000000, 10000000};
  if (opt.quick) triangles = {100, 1000, 4096, 10000, 65536};
  // The sphere is REFERENCE.md's workload; the height field is harder on a BVH (shadow
  // rays graze the surface) and easier on brute force (occluded shadow rays stop early).
  Series sphere{"sphere-mesh", {}}, field{"height-field", {}};
  for (size_t n : triangles) {
    // 4 k and 64 k triangles are where the issue sets Embree/naive targets: measure naive there.
    const bool target = n == 4096 || n == 65536;
    sphere.steps.push_back({fmt_count(n), [n] { return uv_sphere(n); }, target});
    field.steps.push_back({fmt_count(n), [n] { return height_field(n); }, target});
  }
  all.push_back(sphere);
  all.push_back(field);

  Series flake{"sphereflake", {}};
  for (int level = 1; level <= (opt.quick ? 3 : 7); ++level)
    flake.steps.push_back({"level " + std::to_string(level), [level] { return sphereflake(level); }});
  all.push_back(flake);

  // An icosphere of 80 triangles per sphere: level 5 is 5.3 M triangles, level 6 would
  // be 48 M (about 5 GB of BVH), past what the run's time allows.
  Series flake_mesh{"sphereflake-mesh", {}};
  for (int level = 1; level <= (opt.quick ? 2 : 5); ++level)
    flake_mesh.steps.push_back(
        {"level " + std::to_string(level), [level] { return tessellate_spheres(sphereflake(level), 1); }});
  all.push_back(flake_mesh);
  return all;
}

// ---------------------------------------------------------------------------------------
// The targets' ratios on the rays of a large image

// Embree against naive on the same rays of a band_size^2 render: a band of full rows across
// the image's middle, rendered as a crop window by both backends. Embree's time per ray falls
// as the image grows (neighbouring rays share more of the BVH in cache) and naive's does not,
// so the ratio depends on the image; REFERENCE.md's raw 360x and 3,900x are measured on 1024^2
// rays. Embree also renders the whole image, to show how far the band is from its average.
json measure_band(const std::string& series, size_t triangles, const BenchOptions& opt) {
  const Scene scene = series == "height-field" ? height_field(triangles) : uv_sphere(triangles);
  RenderSettings whole = bench_settings(scene, opt.band_size, opt.threads);
  RenderSettings band = whole;
  const int rows = std::min(opt.band_rows, opt.band_size);
  band.crop = CropWindow{0, (opt.band_size - rows) / 2, opt.band_size, rows};
  const auto embree = make_embree_intersector(scene, opt.embree_options());
  Measurement e, w;
  RenderTimes embree_band, embree_whole;
  e.rays = render_once(scene, *embree, band).stats.rays.total();  // warm-up, and the ray count
  time_renders(scene, *embree, band, embree_band, 3, 0.5);
  const Measurement n = measure_naive(scene, band);
  // As many Embree renders again after naive's, so that both medians span the same stretch
  // of a shared machine's load.
  time_renders(scene, *embree, band, embree_band, embree_band.wall.size(), 0);
  e.set_medians(embree_band);
  w.rays = render_once(scene, *embree, whole).stats.rays.total();
  time_renders(scene, *embree, whole, embree_whole, 2, 0);
  w.set_medians(embree_whole);
  const json j = {{"series", series},
                  {"triangles", triangles},
                  {"image", opt.band_size},
                  {"band", {{"x", band.crop.x}, {"y", band.crop.y}, {"width", band.crop.width}, {"height", band.crop.height}}},
                  {"band_rays", e.rays},
                  {"embree_ns_per_ray", e.ns_per_ray},
                  {"embree_cpu_ns_per_ray", e.cpu_ns_per_ray},
                  {"embree_renders", e.renders},
                  {"naive_ns_per_ray", n.ns_per_ray},
                  {"naive_cpu_ns_per_ray", n.cpu_ns_per_ray},
                  {"naive_renders", n.renders},
                  {"ratio", n.ns_per_ray / e.ns_per_ray},
                  {"ratio_cpu", n.cpu_ns_per_ray / e.cpu_ns_per_ray},
                  {"whole_image_rays", w.rays},
                  {"embree_whole_image_ns_per_ray", w.ns_per_ray},
                  {"embree_whole_image_cpu_ns_per_ray", w.cpu_ns_per_ray}};
  std::cerr << fmt::format("  {} of {} triangles, band of {} rows of {}^2 ({} rays): embree {:.0f} CPU-ns/ray (whole "
                           "image {:.0f}), naive {:.0f}: {:.0f}x by CPU time, {:.0f}x by wall-clock\n",
                           series, fmt_count(triangles), rows, opt.band_size, fmt_count(e.rays), e.cpu_ns_per_ray,
                           w.cpu_ns_per_ray, n.cpu_ns_per_ray, n.cpu_ns_per_ray / e.cpu_ns_per_ray,
                           n.ns_per_ray / e.ns_per_ray);
  return j;
}

json measurement_json(const Measurement& m, const Rung& r, bool embree) {
  json j = {{"extrapolated", m.extrapolated}, {"rays", m.rays},         {"render_s", m.render_s},
            {"cpu_render_s", m.cpu_render_s}, {"renders", m.renders}, {"ns_per_ray", m.ns_per_ray},
            {"cpu_ns_per_ray", m.cpu_ns_per_ray}};
  if (embree) {
    j["build_s"] = m.build_s;
    j["build_cpu_s"] = m.build_cpu_s;
    j["builds"] = m.builds;
    if (m.bare_build_s > 0) {
      j["bare_embree_build_s"] = m.bare_build_s;
      j["bare_embree_build_cpu_s"] = m.bare_build_cpu_s;
    }
    j["embree_bytes"] = m.embree_bytes;
    j["embree_peak_bytes"] = m.embree_peak_bytes;
    j["bytes_per_prim_embree"] = double(m.embree_bytes) / double(r.primitives);
    j["bytes_per_prim_all"] = double(m.embree_bytes + r.scene_bytes) / double(r.primitives);
  } else {
    j["bytes_per_prim_all"] = double(r.scene_bytes) / double(r.primitives);
  }
  return j;
}

// ---------------------------------------------------------------------------------------
// The limit: renderer against a bare-Embree replay of the rays it traced

std::string find_shared_dir() {
  if (const char* env = std::getenv("DURER_SHARED_DIR"); env && *env) return env;
  for (fs::path start : {fs::current_path(), fs::path(DURER_SOURCE_DIR)}) {
    for (fs::path dir = fs::absolute(start); !dir.empty(); dir = dir.parent_path()) {
      if (fs::is_directory(dir / "shared" / "spd")) return (dir / "shared").string();
      if (dir == dir.root_path()) break;
    }
  }
  return "";
}

std::string limit_scene_path(const BenchOptions& opt) {
  if (!opt.limit_scene.empty()) return opt.limit_scene;
  const std::string shared = find_shared_dir();
  if (shared.empty()) throw std::runtime_error("balls.nff not found: set DURER_SHARED_DIR or pass --limit-scene");
  return (fs::path(shared) / "spd" / "balls.nff").string();
}

// The renderer's rays/s (with and without packets) against a bare-Embree replay of the
// rays it traced. Rounds of (render with packets, render without, replay) are interleaved
// and each ratio is the median of the rounds' own ratios, so that a neighbour's load on
// the shared cores weighs on both sides of a ratio alike.
json measure_limit(const Scene& scene, const std::string& label, const BenchOptions& opt) {
  const RenderSettings packets = bench_settings(scene, opt.limit_size, opt.threads);
  RenderSettings one_by_one = packets;
  one_by_one.packet_primary_rays = false;

  const auto intersector = make_embree_intersector(scene, opt.embree_options());
  const RenderStats stats = render_once(scene, *intersector, packets).stats;  // warm-up, and the ray counts
  RecordedRays rays;
  {
    RecordingIntersector recorder(*intersector);
    render_once(scene, recorder, packets);
    rays = recorder.take_recording();
  }
  if (rays.total() != stats.rays.total() || rays.shadow_ray_count() != stats.rays.shadow)
    throw std::runtime_error(fmt::format("the recording holds {} rays ({} shadow), the render counted {} ({})",
                                         rays.total(), rays.shadow_ray_count(), stats.rays.total(), stats.rays.shadow));

  struct Round {
    TimedRender packets, one_by_one;
    BareEmbreeReplay bare;
  };
  std::vector<Round> rounds;
  for (int i = 0; i < 5; ++i) {
    Round r;
    r.packets = render_once(scene, *intersector, packets);
    r.one_by_one = render_once(scene, *intersector, one_by_one);
    r.bare = replay_with_bare_embree(scene, rays, opt.embree_options(), 1);
    rounds.push_back(r);
  }
  auto median_of = [&](auto value) {
    std::vector<double> v;
    for (const Round& r : rounds) v.push_back(value(r));
    return median(v);
  };
  const double n = double(stats.rays.total());
  auto pass = [&](auto which) {
    const ReplayPass& first = which(rounds.front().bare);
    const double wall = median_of([&](const Round& r) { return which(r.bare).seconds; });
    const double cpu = median_of([&](const Round& r) { return which(r.bare).cpu_seconds; });
    return json{{"rays", first.rays},
                {"seconds", wall},
                {"cpu_seconds", cpu},
                {"rays_per_s", double(first.rays) / wall},
                {"hits", first.hits},
                {"disagreements", first.disagreements}};
  };
  json j = {
      {"scene", label},
      {"image", opt.limit_size},
      {"threads", opt.threads},
      {"rounds", rounds.size()},
      {"primitives", scene.primitive_count()},
      {"rays", stats.rays.total()},
      {"rays_primary", stats.rays.primary},
      {"rays_shadow", stats.rays.shadow},
      {"rays_secondary", stats.rays.secondary},
      {"renderer_s", median_of([](const Round& r) { return r.packets.stats.seconds; })},
      {"renderer_cpu_s", median_of([](const Round& r) { return r.packets.cpu_s; })},
      {"renderer_rays_per_s", n / median_of([](const Round& r) { return r.packets.stats.seconds; })},
      {"renderer_no_packets_s", median_of([](const Round& r) { return r.one_by_one.stats.seconds; })},
      {"renderer_packet_speedup",
       median_of([](const Round& r) { return r.one_by_one.stats.seconds / r.packets.stats.seconds; })},
      {"renderer_packet_speedup_cpu", median_of([](const Round& r) { return r.one_by_one.cpu_s / r.packets.cpu_s; })},
      {"bare_s", median_of([](const Round& r) { return r.bare.seconds(); })},
      {"bare_cpu_s", median_of([](const Round& r) { return r.bare.cpu_seconds(); })},
      {"bare_rays_per_s", n / median_of([](const Round& r) { return r.bare.seconds(); })},
      {"renderer_over_bare", median_of([](const Round& r) { return r.bare.seconds() / r.packets.stats.seconds; })},
      {"renderer_over_bare_cpu", median_of([](const Round& r) { return r.bare.cpu_seconds() / r.packets.cpu_s; })},
      {"bare_closest", pass([](const BareEmbreeReplay& b) -> const ReplayPass& { return b.closest; })},
      {"bare_shadow", pass([](const BareEmbreeReplay& b) -> const ReplayPass& { return b.shadow; })},
      {"bare_shadow_packets", pass([](const BareEmbreeReplay& b) -> const ReplayPass& { return b.shadow_packets; })},
      {"bare_primary_packets", pass([](const BareEmbreeReplay& b) -> const ReplayPass& { return b.primary_packets; })},
      {"bare_primary_single", pass([](const BareEmbreeReplay& b) -> const ReplayPass& { return b.primary_single; })},
      {"primary_packet_speedup", median_of([](const Round& r) {
         return r.bare.primary_single.seconds / r.bare.primary_packets.seconds;
       })},
      {"primary_packet_speedup_cpu", median_of([](const Round& r) {
         return r.bare.primary_single.cpu_seconds / r.bare.primary_packets.cpu_seconds;
       })},
      {"recorded_bytes", int64_t(rays.closest.size() * sizeof(Ray) + rays.shadow.size() * sizeof(Ray) +
                                 (rays.packets.size() + rays.shadow_packets.size()) * sizeof(RecordedPacket))}};
  return j;
}

// ---------------------------------------------------------------------------------------
// The memory probe: the sphereflake at `level` rendered in a process of its own, so that
// its peak RSS is its own.

json probe_sphereflake_memory(int level, int size, int threads) {
  const auto start = std::chrono::steady_clock::now();
  const Scene scene = sphereflake(level);
  const double load_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const int64_t rss_scene = peak_rss_bytes();
  EmbreeBuildStats build;
  EmbreeOptions options;
  options.build_stats = &build;
  const auto intersector = make_embree_intersector(scene, options);
  const RenderStats stats = render_once(scene, *intersector, bench_settings(scene, size, threads)).stats;
  return {{"level", level},
          {"image", size},
          {"spheres", scene.spheres.size()},
          {"primitives", scene.primitive_count()},
          {"scene_bytes", scene_geometry_bytes(scene)},
          {"load_s", load_s},
          {"peak_rss_after_load_bytes", rss_scene},
          {"build_s", build.build_seconds},
          {"embree_bytes", build.bytes},
          {"embree_peak_bytes", build.peak_bytes},
          {"render_s", stats.seconds},
          {"rays", stats.rays.total()},
          {"peak_rss_bytes", peak_rss_bytes()}};
}

json run_probe_child(const BenchOptions& opt) {
  const std::string exe = fs::read_symlink("/proc/self/exe").string();
  const std::string command = fmt::format("'{}' --memory-probe {} --probe-size {} --threads {}", exe,
                                          opt.probe_level, opt.probe_size, opt.threads);
  FILE* pipe = popen(command.c_str(), "r");
  if (!pipe) throw std::runtime_error("cannot start " + command);
  std::string output;
  char buffer[4096];
  while (size_t n = fread(buffer, 1, sizeof buffer, pipe)) output.append(buffer, n);
  const int status = pclose(pipe);
  if (status != 0) return {{"level", opt.probe_level}, {"failed", true}, {"status", status}, {"output", output}};
  return json::parse(output);
}

// ---------------------------------------------------------------------------------------
// Machine, summary, files

json machine_json(int threads) {
  json j;
  std::ifstream cpuinfo("/proc/cpuinfo");
  std::string line, model, flags;
  int cpus = 0;
  while (std::getline(cpuinfo, line)) {
    if (line.rfind("model name", 0) == 0) {
      ++cpus;
      if (model.empty()) model = line.substr(line.find(':') + 2);
    }
    if (line.rfind("flags", 0) == 0 && flags.empty()) flags = line;
  }
  std::ifstream meminfo("/proc/meminfo");
  int64_t mem_kb = 0;
  while (std::getline(meminfo, line))
    if (line.rfind("MemTotal:", 0) == 0) mem_kb = std::stoll(line.substr(9));
  std::string isa = "SSE4.2";
  if (flags.find(" avx2") != std::string::npos) isa += ", AVX2";
  if (flags.find(" avx512f") != std::string::npos) isa += ", AVX-512";
  j["cpu"] = model;
  j["logical_cpus"] = cpus;
  j["isa"] = isa;
  j["memory_bytes"] = mem_kb * 1024;
  j["embree"] = embree_version();
  j["threads"] = threads;
  return j;
}

// /proc/loadavg's first three figures: how busy the shared cores were.
std::string load_average() {
  std::ifstream in("/proc/loadavg");
  std::string one, five, fifteen;
  in >> one >> five >> fifteen;
  return one + " " + five + " " + fifteen;
}

const Rung* find_rung(const std::vector<Rung>& rungs, const std::string& series, size_t primitives) {
  for (const Rung& r : rungs)
    if (r.series == series && r.primitives == primitives) return &r;
  return nullptr;
}

void write_csv(const std::vector<Rung>& rungs, const fs::path& path) {
  std::ofstream out(path);
  out << "series,label,primitives,bvh,backend,extrapolated,build_s,build_cpu_s,embree_bytes,embree_peak_bytes,"
         "bytes_per_prim_embree,bytes_per_prim_all,rays,render_s,ns_per_ray,cpu_ns_per_ray\n";
  for (const Rung& r : rungs) {
    const double n = double(r.primitives);
    out << fmt::format("{},\"{}\",{},{},embree,0,{:.6f},{:.6f},{},{},{:.2f},{:.2f},{},{:.6f},{:.2f},{:.2f}\n",
                       r.series, r.label, r.primitives, r.bvh, r.embree.build_s, r.embree.build_cpu_s,
                       r.embree.embree_bytes, r.embree.embree_peak_bytes,
                       double(r.embree.embree_bytes) / n, double(r.embree.embree_bytes + r.scene_bytes) / n,
                       r.embree.rays, r.embree.render_s, r.embree.ns_per_ray, r.embree.cpu_ns_per_ray);
    out << fmt::format("{},\"{}\",{},{},naive,{},0,0,0,0,0,{:.2f},{},{:.6f},{:.2f},{:.2f}\n", r.series, r.label,
                       r.primitives, r.bvh, r.naive.extrapolated ? 1 : 0, double(r.scene_bytes) / n, r.naive.rays,
                       r.naive.render_s, r.naive.ns_per_ray, r.naive.cpu_ns_per_ray);
  }
}

// The targets, each with its value by wall-clock time and by CPU time. The verdict
// goes by CPU time where both sides of a ratio are timed apart (Embree and naive), since
// the cores are shared; renderer/bare is paired round by round and goes by wall-clock.
json targets_and_figures(const std::vector<Rung>& rungs, const json& report) {
  json targets = json::array();
  auto target = [&](const std::string& name, double value, double value_cpu, const std::string& goal, bool met) {
    targets.push_back({{"name", name}, {"value", value}, {"value_cpu", value_cpu}, {"goal", goal}, {"met", met}});
  };
  for (const char* series : {"sphere-mesh", "height-field"})
    for (auto [n, goal] : {std::pair<size_t, double>{4096, 300}, {65536, 3000}}) {
      const Rung* r = find_rung(rungs, series, n);
      if (!r || !r->naive.present) continue;
      const double ratio = r->naive.ns_per_ray / r->embree.ns_per_ray;
      const double ratio_cpu = r->naive.cpu_ns_per_ray / r->embree.cpu_ns_per_ray;
      target(fmt::format("Embree/naive speed-up in the renderer, {} of {} triangles, the {}^2 ladder{}", series,
                         fmt_count(n), report["settings"].value("ladder_image", 0),
                         r->naive.extrapolated ? " (naive extrapolated)" : ""),
             ratio, ratio_cpu, fmt::format(">= {}", goal), ratio_cpu >= goal);
    }
  for (const json& b : report.value("bands", json::array())) {
    const size_t n = b["triangles"].get<size_t>();
    const double goal = n == 4096 ? 300 : 3000;
    target(fmt::format("Embree/naive speed-up in the renderer, {} of {} triangles, on a band of {} rows of a {}^2 image",
                       b["series"].get<std::string>(), fmt_count(n), b["band"]["height"].get<int>(),
                       b["image"].get<int>()),
           b["ratio"].get<double>(), b["ratio_cpu"].get<double>(), fmt::format(">= {}", goal),
           b["ratio_cpu"].get<double>() >= goal);
  }
  for (const char* series : {"sphere-mesh", "height-field"})
  for (size_t n : {size_t(1000000), size_t(10000000)}) {
    const Rung* r = find_rung(rungs, series, n);
    if (!r) continue;
    // ~0.2 s/M on two threads of an idle machine is REFERENCE.md's 0.35 s/M on one: about
    // 0.4 CPU-seconds per million, which the shared cores cannot inflate as they do wall-clock.
    const double per_million = r->embree.build_s / (double(n) / 1e6);
    const double cpu_per_million = r->embree.build_cpu_s / (double(n) / 1e6);
    target(fmt::format("build s per million triangles, {} of {} triangles ({})", series, fmt_count(n), r->bvh),
           per_million, cpu_per_million, "~0.2 wall on 2 idle threads, i.e. <= 0.45 CPU-s",
           cpu_per_million <= 0.45);
    // "In Embree's range": durer's build against the textbook Embree build of the same mesh,
    // run alternately in the same minutes, so that the machine's load weighs on both alike.
    if (r->embree.bare_build_s > 0)
      target(fmt::format("build time / bare Embree build of the same mesh, {} of {} triangles", series, fmt_count(n)),
             r->embree.build_s / r->embree.bare_build_s, r->embree.build_cpu_s / r->embree.bare_build_cpu_s,
             "<= 1.10 by CPU time", r->embree.build_cpu_s / r->embree.bare_build_cpu_s <= 1.10);
    const double all = double(r->embree.embree_bytes + r->scene_bytes) / double(n);
    target(fmt::format("bytes per triangle all told, {} of {} triangles", series, fmt_count(n)), all, all, "< 100",
           all < 100);
  }
  bool first_limit = true;
  for (const json& l : report.value("limits", json::array())) {
    const std::string scene = l["scene"].get<std::string>();
    const double ratio = l["renderer_over_bare"].get<double>(), ratio_cpu = l["renderer_over_bare_cpu"].get<double>();
    // The goal is set on the limit scene (balls.nff); the triangle scenes after it are shown
    // for what they tell, against no goal.
    if (first_limit) target("renderer rays/s / bare-Embree rays/s, " + scene, ratio, ratio_cpu, ">= 0.60", ratio >= 0.60);
    first_limit = false;
    const double speedup = l["primary_packet_speedup"].get<double>();
    target("primary rays rtcIntersect16 / rtcIntersect1, " + scene, speedup,
           l["primary_packet_speedup_cpu"].get<double>(), ">= 1.5", speedup >= 1.5);
  }
  if (report.contains("memory_probe") && !report["memory_probe"].contains("failed")) {
    const json& p = report["memory_probe"];
    const double gib = p["peak_rss_bytes"].get<double>() / double(1ull << 30);
    target(fmt::format("sphereflake level {} at {}^2: peak RSS GiB", p["level"].get<int>(), p["image"].get<int>()),
           gib, gib, "fits the 24 GB machine", gib < 22.0);
  }
  return targets;
}

void print_summary(const std::vector<Rung>& rungs, const json& report) {
  if (!rungs.empty()) {
    std::cout << "\n"
              << fmt::format("{:<17} {:>8} {:>11} {:>15} {:>9} {:>9} {:>8} {:>8} {:>10} {:>13} {:>9} {:>9}\n",
                             "series", "rung", "primitives", "BVH", "build s", "build CPU", "B/prim E", "B/prim",
                             "embree ns", "naive ns", "ratio",
                             "ratio CPU");
    for (const Rung& r : rungs) {
      const double n = double(r.primitives);
      std::cout << fmt::format(
          "{:<17} {:>8} {:>11} {:>15} {:>9.4f} {:>9.4f} {:>8.1f} {:>8.1f} {:>10.0f} {:>12.0f}{} {:>9.0f} {:>9.0f}\n",
          r.series, r.label, fmt_count(r.primitives), r.bvh, r.embree.build_s, r.embree.build_cpu_s,
                               double(r.embree.embree_bytes) / n, double(r.embree.embree_bytes + r.scene_bytes) / n,
                               r.embree.ns_per_ray, r.naive.ns_per_ray, r.naive.extrapolated ? "*" : " ",
                               r.naive.ns_per_ray / r.embree.ns_per_ray,
                               r.naive.cpu_ns_per_ray / r.embree.cpu_ns_per_ray);
    }
    std::cout << "(ns: wall-clock per ray; * naive extrapolated from its linear cost; B/prim E: Embree's own)\n";
  }
  for (const json& l : report.value("limits", json::array())) {
    std::cout << fmt::format(
        "\nlimit, {} at {}^2, {} threads: {} rays\n"
        "  renderer {:.2f} Mrays/s, bare Embree {:.2f} Mrays/s: renderer / bare = {:.1f}% (CPU time: {:.1f}%)\n"
        "  bare: closest {:.2f} Mrays/s, shadow {:.2f} Mrays/s, primary rtcIntersect16 {:.2f} / rtcIntersect1 "
        "{:.2f} Mrays/s = {:.2f}x\n"
        "  renderer with packets {:.3f} s, --no-packets {:.3f} s: {:.2f}x\n",
        l["scene"].get<std::string>(), l["image"].get<int>(), l["threads"].get<int>(),
        fmt_count(l["rays"].get<uint64_t>()), l["renderer_rays_per_s"].get<double>() / 1e6,
        l["bare_rays_per_s"].get<double>() / 1e6, 100 * l["renderer_over_bare"].get<double>(),
        100 * l["renderer_over_bare_cpu"].get<double>(), l["bare_closest"]["rays_per_s"].get<double>() / 1e6,
        l["bare_shadow"]["rays_per_s"].get<double>() / 1e6,
        l["bare_primary_packets"]["rays_per_s"].get<double>() / 1e6,
        l["bare_primary_single"]["rays_per_s"].get<double>() / 1e6, l["primary_packet_speedup"].get<double>(),
        l["renderer_s"].get<double>(), l["renderer_no_packets_s"].get<double>(),
        l["renderer_packet_speedup"].get<double>());
  }
  if (report.contains("memory_probe")) {
    const json& p = report["memory_probe"];
    if (p.contains("failed")) {
      std::cout << "\nmemory probe failed: " << p.dump() << "\n";
    } else {
      std::cout << fmt::format(
          "\nsphereflake level {} ({} spheres) at {}^2: load {:.1f} s, build {:.2f} s, render {:.2f} s, "
          "Embree {:.0f} MiB, peak RSS {:.2f} GiB\n",
          p["level"].get<int>(), fmt_count(p["spheres"].get<size_t>()), p["image"].get<int>(),
          p["load_s"].get<double>(), p["build_s"].get<double>(), p["render_s"].get<double>(),
          p["embree_bytes"].get<double>() / double(1 << 20), p["peak_rss_bytes"].get<double>() / double(1ull << 30));
    }
  }
  std::cout << "\ntargets (value by wall-clock / by CPU time):\n";
  for (const json& t : report["targets"])
    std::cout << fmt::format("  [{}] {}: {:.3g} / {:.3g} (goal {})\n", t["met"].get<bool>() ? "met " : "MISS",
                             t["name"].get<std::string>(), t["value"].get<double>(), t["value_cpu"].get<double>(),
                             t["goal"].get<std::string>());
}

void plot(const fs::path& json_path, const fs::path& png_path) {
  const fs::path script = fs::path(DURER_SOURCE_DIR) / "scripts" / "plot_bench.py";
  const std::string command = fmt::format("/usr/bin/python3 '{}' '{}' '{}'", script.string(), json_path.string(),
                                          png_path.string());
  if (!fs::exists(script) || !fs::exists("/usr/bin/python3")) {
    std::cout << "chart: run  " << command << "  (needs Debian's python3-matplotlib)\n";
    return;
  }
  if (std::system(command.c_str()) != 0)
    std::cout << "chart: the plot failed; install python3-matplotlib and run  " << command << "\n";
  else
    std::cout << "chart: " << png_path.string() << "\n";
}

int run(const BenchOptions& opt) {
  const fs::path out = opt.out_dir;
  fs::create_directories(out);
  TracingThreads tracing(opt.threads);
  json report;
  report["machine"] = machine_json(tracing.thread_count());
  report["load_average_at_start"] = load_average();
  report["settings"] = {{"quick", opt.quick},
                        {"ladder_image", opt.ladder_size},
                        {"naive_budget_s_per_series", opt.naive_budget_s},
                        {"limit_image", opt.limit_size},
                        {"band_image", opt.band_size},
                        {"band_rows", opt.band_rows},
                        {"triangles", opt.triangles},
                        {"probe_level", opt.probe_level},
                        {"probe_image", opt.probe_size},
                        {"sphereflake_mesh_triangles_per_sphere", icosphere_triangle_count(1)}};
  std::vector<Rung> rungs;
  if (opt.run_ladder) {
    for (const Series& series : ladder(opt)) {
      if (!opt.series.empty() && std::find(opt.series.begin(), opt.series.end(), series.name) == opt.series.end())
        continue;
      std::cerr << "series " << series.name << " (" << opt.ladder_size << "^2, naive budget " << opt.naive_budget_s
                << " s)\n";
      for (Rung& r : run_series(series, opt)) rungs.push_back(std::move(r));
    }
    json list = json::array();
    for (const Rung& r : rungs)
      list.push_back({{"series", r.series},
                      {"label", r.label},
                      {"primitives", r.primitives},
                      {"scene_bytes", r.scene_bytes},
                      {"bvh", r.bvh},
                      {"embree", measurement_json(r.embree, r, true)},
                      {"naive", measurement_json(r.naive, r, false)}});
    report["rungs"] = list;
    write_csv(rungs, out / "bench.csv");
  }
  if (opt.run_band && opt.run_naive) {
    std::cerr << "Embree against naive on a band of " << opt.band_rows << " rows of a " << opt.band_size << "^2 image\n";
    json bands = json::array();
    for (const char* series : {"sphere-mesh", "height-field"}) {
      if (!opt.series.empty() && std::find(opt.series.begin(), opt.series.end(), series) == opt.series.end()) continue;
      for (size_t n : {size_t(4096), size_t(65536)}) bands.push_back(measure_band(series, n, opt));
    }
    report["bands"] = bands;
  }
  if (opt.run_limit) {
    std::cerr << "limit: renderer against bare Embree at " << opt.limit_size << "^2\n";
    json limits = json::array();
    {
      const std::string path = limit_scene_path(opt);
      Scene scene = load_scene(path);  // .nff, .json, glTF or a mesh
      scene.finalize();
      limits.push_back(measure_limit(scene, fs::path(path).filename().string(), opt));
    }
    // The same on triangles, where Embree's own intersection is fast and the rest shows:
    // the height field, and the UV sphere of the 4 k rung where the Embree/naive target is.
    limits.push_back(measure_limit(height_field(65536), "height field of 65,536 triangles", opt));
    limits.push_back(measure_limit(uv_sphere(4096), "UV sphere of 4,096 triangles", opt));
    report["limits"] = limits;
  }
  if (opt.run_probe) {
    std::cerr << "memory: sphereflake level " << opt.probe_level << " at " << opt.probe_size << "^2\n";
    report["memory_probe"] = run_probe_child(opt);
  }
  report["load_average_at_end"] = load_average();
  report["targets"] = targets_and_figures(rungs, report);
  std::ofstream(out / "bench.json") << report.dump(2) << "\n";
  print_summary(rungs, report);
  std::cout << "\ndata: " << (out / "bench.csv").string() << ", " << (out / "bench.json").string() << "\n";
  if (opt.plot && opt.run_ladder) plot(out / "bench.json", out / "bench_embree_vs_naive.png");
  return 0;
}

}  // namespace
}  // namespace durer::bench

int main(int argc, char** argv) {
  using namespace durer::bench;
  BenchOptions opt;
  int memory_probe = 0;
  bool no_ladder = false, no_naive = false, no_limit = false, no_probe = false, no_plot = false, no_band = false;
  CLI::App app{"durer-bench: Embree against the naive backend, from 10 to 10^7 primitives"};
  app.add_option("--out", opt.out_dir, "Folder for bench.csv, bench.json and the chart (default bench-results)");
  app.add_flag("--quick", opt.quick, "A small ladder, the limit at 256^2 and the memory probe at level 4");
  app.add_option("--naive-budget-s", opt.naive_budget_s,
                 "Seconds of naive rendering allowed per ladder series (default 60); beyond, naive is "
                 "extrapolated from its linear cost");
  app.add_option("--threads", opt.threads, "Worker threads (default 2)");
  app.add_option("--ladder-size", opt.ladder_size, "Image edge of the ladder's renders (default 128)");
  app.add_option("--limit-size", opt.limit_size, "Image edge of the renderer/bare-Embree comparison (default 1024)");
  app.add_option("--limit-scene", opt.limit_scene, "Scene of that comparison (default: balls.nff of ../shared/spd)");
  app.add_option("--band-size", opt.band_size,
                 "Image edge for the Embree/naive targets' ratios (default 1024, the rays of REFERENCE.md's raw "
                 "figures): both backends render a band of --band-rows full rows across its middle");
  app.add_option("--band-rows", opt.band_rows, "Rows of that band (default 32)");
  app.add_flag("--no-band", no_band, "Skip the band (the targets' ratios are then only the ladder's)");
  app.add_option("--probe-level", opt.probe_level, "Sphereflake level of the memory probe (default 7)");
  app.add_option("--probe-size", opt.probe_size, "Image edge of the memory probe (default 1024)");
  app.add_flag("--no-ladder", no_ladder, "Skip the ladder");
  app.add_option("--series", opt.series,
                 "Ladder series to run: sphere-mesh, height-field, sphereflake, sphereflake-mesh (default all)");
  app.add_flag("--no-naive", no_naive, "Ladder with Embree alone (build, memory and time per ray; no naive column)");
  app.add_flag("--no-limit", no_limit, "Skip the renderer/bare-Embree comparison");
  app.add_flag("--no-probe", no_probe, "Skip the memory probe");
  app.add_flag("--no-plot", no_plot, "Do not call scripts/plot_bench.py");
  app.add_option("--triangles", opt.triangles,
                 "Triangle test in the renderer and the bare replay, as durer's --triangles: embree (default "
                 "here: Embree's own robust triangles, the Embree the naive backend is compared with) or "
                 "watertight (its watertight test in Embree's traversal, durer's choice for meshes that bound a "
                 "medium) or auto (durer's default: watertight only for those)")
      ->check(CLI::IsMember(std::vector<std::string>{"watertight", "embree", "auto"}));
  app.add_option("--memory-probe", memory_probe, "(internal) render the sphereflake at this level, print JSON")
      ->group("");
  CLI11_PARSE(app, argc, argv);
  try {
    if (memory_probe > 0) {
      durer::TracingThreads tracing(opt.threads);
      std::cout << probe_sphereflake_memory(memory_probe, opt.probe_size, opt.threads).dump() << std::endl;
      return 0;
    }
    if (opt.quick) {
      if (!app.count("--limit-size")) opt.limit_size = 256;
      if (!app.count("--band-size")) opt.band_size = 256;
      if (!app.count("--band-rows")) opt.band_rows = 16;
      if (!app.count("--probe-level")) opt.probe_level = 4;
      if (!app.count("--probe-size")) opt.probe_size = 256;
    }
    opt.run_ladder = !no_ladder;
    opt.run_limit = !no_limit;
    opt.run_band = !no_band;
    if (opt.band_size < 16 || opt.band_rows < 1) throw std::invalid_argument("--band-size must be >= 16 and --band-rows >= 1");
    opt.run_naive = !no_naive;
    opt.run_probe = !no_probe;
    opt.plot = !no_plot;
    return run(opt);
  } catch (const std::exception& e) {
    std::cerr << "durer-bench: " << e.what() << "\n";
    return 1;
  }
}
