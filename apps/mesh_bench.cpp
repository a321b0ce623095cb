// durer-mesh-bench: the large-mesh figures, as figures rather than timed tests.
//   durer-mesh-bench load FILE            load time and ingest MB/s (.ply, .obj, .gltf, .glb),
//                                         BVH build time, bytes per triangle
//   durer-mesh-bench grid TRIANGLES       a generated bumpy sphere of about that many
//                                         triangles, rendered at --size² within peak RSS
//   durer-mesh-bench instances FILE N     the mesh placed N times on a cubic grid (one BVH, N
//                                         Embree instances): build time, bytes, peak RSS and
//                                         rays per second of a --size² render
// --triangles picks the triangle test (auto, watertight, embree) for load --render, grid and
// instances, so that the three can be compared per ray on the same mesh.
//   durer-mesh-bench textures SCENE       a textured scene rendered at --size² with the texture
//                                         cache bounded by --texture-cache-mb (default: the
//                                         machine's): peak RSS and the cache's bytes; one
//                                         process per bound, since peak RSS is the process's
// Prints one JSON object per run on standard output.
#include <sys/resource.h>

#include <chrono>
#include <filesystem>
#include <cmath>
#include <iostream>

#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "apps/render_assembly.h"
#include "io/default_view.h"
#include "io/gltf_reader.h"
#include "io/mesh_file.h"
#include "io/oiio_texture.h"
#include "io/scene_loader.h"
#include "renderer/embree/embree_intersector.h"
#include "renderer/intersector.h"
#include "renderer/sample_loop.h"
#include "renderer/threading.h"

namespace {

using namespace durer;
using Clock = std::chrono::steady_clock;

double since(Clock::time_point start) { return std::chrono::duration<double>(Clock::now() - start).count(); }

double peak_rss_mb() {
  struct rusage usage;
  getrusage(RUSAGE_SELF, &usage);
  return double(usage.ru_maxrss) / 1024.0;
}

// A sphere with ridges, rows x columns quads as triangles: a stand-in for a scanned mesh of
// that size with smooth vertex normals.
TriangleMesh bumpy_sphere(size_t triangles) {
  const size_t rows = std::max<size_t>(2, size_t(std::sqrt(double(triangles) / 4.0)));
  const size_t cols = std::max<size_t>(3, triangles / (2 * rows));
  TriangleMesh mesh;
  mesh.name = "bumpy sphere";
  mesh.positions.reserve((rows + 1) * cols);
  mesh.normals.reserve((rows + 1) * cols);
  for (size_t r = 0; r <= rows; ++r) {
    const float theta = float(M_PI) * float(r) / float(rows);
    for (size_t c = 0; c < cols; ++c) {
      const float phi = 2.0f * float(M_PI) * float(c) / float(cols);
      const Vec3 n(std::sin(theta) * std::cos(phi), std::cos(theta), std::sin(theta) * std::sin(phi));
      const float radius = 1.0f + 0.05f * std::sin(12 * theta) * std::sin(16 * phi);
      mesh.positions.push_back(n * radius);
      mesh.normals.push_back(n);
    }
  }
  mesh.indices.reserve(rows * cols * 6);
  for (size_t r = 0; r < rows; ++r)
    for (size_t c = 0; c < cols; ++c) {
      const uint32_t a = uint32_t(r * cols + c), b = uint32_t(r * cols + (c + 1) % cols);
      const uint32_t d = uint32_t((r + 1) * cols + c), e = uint32_t((r + 1) * cols + (c + 1) % cols);
      mesh.indices.insert(mesh.indices.end(), {a, d, b, b, d, e});
    }
  return mesh;
}

size_t buffer_bytes(const Scene& scene) {
  size_t bytes = 0;
  for (const TriangleMesh& m : scene.meshes)
    bytes += m.positions.size() * sizeof(Vec3) + m.indices.size() * sizeof(uint32_t) + m.normals.size() * sizeof(Vec3) +
             m.uvs.size() * sizeof(float) + m.triangle_materials.size() * sizeof(uint32_t);
  return bytes;
}

// The texture report: what a textured scene costs with the cache bounded at `cache_mb`
// (0: durer's default), loaded and rendered as `durer render` would, at size² and spp.
int report_textures(const std::string& path, int cache_mb, int size, int spp) {
  if (cache_mb > 0) set_texture_cache_megabytes(cache_mb);
  nlohmann::json out;
  out["scene"] = path;
  out["texture_cache_mb"] = texture_cache_megabytes();
  const auto load_start = Clock::now();
  Scene scene = load_scene(path);
  out["load_s"] = since(load_start);
  out["peak_rss_mb_after_load"] = peak_rss_mb();
  scene.settings.width = scene.settings.height = size;
  scene.settings.samples_per_pixel = spp;
  const auto backend = make_backend(scene, BackendChoice{});
  const RenderStats stats = render_scene(scene, *backend, RenderProvenance{}).stats;
  out["render_size"] = size;
  out["render_s"] = stats.seconds;
  out["texture_cache_bytes_after_render"] = texture_cache_bytes_in_use();
  out["peak_rss_mb"] = peak_rss_mb();
  std::cout << out.dump(2) << std::endl;
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"durer-mesh-bench: load, BVH build, memory and render figures for large meshes"};
  app.require_subcommand(1);
  int threads = 2, size = 1024, spp = 1;
  std::string compact = "auto";
  app.add_option("--threads", threads, "Threads (default 2, the figures' setting)");
  app.add_option("--size", size, "Image edge for the render (default 1024)");
  app.add_option("--spp", spp, "Samples per pixel (default 1)");
  app.add_option("--bvh-compact", compact, "auto, on or off")->check(CLI::IsMember({"auto", "on", "off"}));
  std::string triangle_test = "auto";
  app.add_option("--triangles", triangle_test,
                 "Triangle test, as durer's --triangles: auto (default: watertight only for meshes that bound a medium), "
                 "watertight or embree (Embree's own)")
      ->check(CLI::IsMember({"auto", "watertight", "embree"}));
  std::string file;
  CLI::App* load = app.add_subcommand("load", "Load a mesh file and build its BVH");
  load->add_option("file", file, ".ply, .obj, .gltf or .glb")->required();
  bool render_loaded = false;
  load->add_flag("--render", render_loaded, "Render it too");
  size_t triangles = 10'000'000;
  CLI::App* grid = app.add_subcommand("grid", "Generate a mesh, build its BVH and render it");
  grid->add_option("triangles", triangles, "About how many triangles (default 10 M)");
  std::string textured_scene;
  int texture_cache_mb = 0;
  CLI::App* textures = app.add_subcommand("textures", "Render a textured scene with the texture cache bounded");
  textures->add_option("scene", textured_scene, "Scene file (e.g. a .glb)")->required();
  textures->add_option("--texture-cache-mb", texture_cache_mb, "The texture cache's bound (default: durer's)")
      ->check(CLI::Range(1, 1 << 20));
  size_t placements = 1000;
  CLI::App* instances = app.add_subcommand("instances", "Place a mesh file N times, build and render");
  instances->add_option("file", file, ".ply or .obj")->required();
  instances->add_option("count", placements, "How many placements (default 1000)")->check(CLI::Range(1, 1000000));
  bool copies = false;
  instances->add_flag("--copies", copies, "Copy the mesh instead (N meshes moved into place), for comparison");
  CLI11_PARSE(app, argc, argv);

  TracingThreads tracing(threads);
  if (*textures) return report_textures(textured_scene, texture_cache_mb, size, spp);
  nlohmann::json out;
  out["threads"] = tracing.thread_count();
  Scene scene;
  const auto load_start = Clock::now();
  if (*load && is_gltf_file(file)) {
    // A glTF file's meshes, with its materials and instances (its camera and lights unused).
    scene = read_gltf_file(file);
    out["mesh"] = file;
  } else if (*load || *instances) {
    MeshFile mesh = read_mesh_file(file);
    scene.meshes.push_back(triangulate(std::move(mesh.mesh), 0));
    out["mesh"] = file;
  } else {
    scene.meshes.push_back(bumpy_sphere(triangles));
    out["mesh"] = "generated bumpy sphere";
  }
  if (scene.materials.empty()) scene.materials.push_back(Material{});
  if (*instances) {
    // A cubic grid of placements, 1.25 mesh extents apart, filled row by row.
    const Bounds3 b = scene.meshes[0].bounds();
    const Vec3 extent = b.upper - b.lower;
    const float pitch = 1.25f * std::max({extent.x, extent.y, extent.z});
    const size_t side = size_t(std::ceil(std::cbrt(double(placements)) - 1e-9));
    if (copies) scene.meshes.reserve(placements);
    for (size_t i = 0; i < placements; ++i) {
      const Affine3 place = Affine3::translation(Vec3(float(i % side), float(i / side % side), float(i / (side * side))) * pitch);
      if (!copies) {
        scene.instances.push_back({0, place});
        continue;
      }
      TriangleMesh& copy = i == 0 ? scene.meshes[0] : scene.meshes.emplace_back(scene.meshes[0]);
      for (Vec3& p : copy.positions) p = place.point(p);
    }
    out["placements"] = placements;
    out["copies"] = copies;
    out["triangles_placed"] = double(placements) * double(scene.meshes[0].triangle_count());
  }
  scene.finalize();
  const double load_seconds = since(load_start);
  EmbreeBuildStats build;
  EmbreeOptions options;
  options.build_stats = &build;
  if (compact == "on") options.compact = EmbreeOptions::Compact::On;
  if (compact == "off") options.compact = EmbreeOptions::Compact::Off;
  if (triangle_test == "watertight") options.triangles = EmbreeOptions::Triangles::Watertight;
  if (triangle_test == "embree") options.triangles = EmbreeOptions::Triangles::Embree;
  out["triangle_test"] = triangle_test;
  const auto intersector = make_embree_intersector(scene, options);
  size_t n = 0, vertices = 0;
  for (const TriangleMesh& m : scene.meshes) n += m.triangle_count(), vertices += m.positions.size();
  out["triangles"] = n;
  out["vertices"] = vertices;
  out["compact"] = choose_compact(options.compact, scene.primitive_count());  // placed triangles decide
  out["load_s"] = load_seconds;
  if (*load) {
    // Ingest speed: the file's bytes over the load (parse, triangulation and Scene::finalize).
    const double mb = double(std::filesystem::file_size(file)) / (1024.0 * 1024.0);
    out["file_mb"] = mb;
    out["ingest_mb_per_s"] = mb / load_seconds;
  }
  out["bvh_build_s"] = build.build_seconds;
  out["bvh_build_cpu_s"] = build.cpu_seconds;  // all threads' CPU time: steadier on shared cores
  out["load_plus_build_s"] = load_seconds + build.build_seconds;
  out["buffer_bytes_per_triangle"] = double(buffer_bytes(scene)) / double(n);
  out["bvh_bytes_per_triangle"] = double(build.bytes) / double(n);
  out["bvh_peak_bytes_per_triangle"] = double(build.peak_bytes) / double(n);
  out["peak_rss_mb_after_build"] = peak_rss_mb();

  if (*grid || render_loaded || *instances) {
    const Bounds3 bounds = scene.bounds();
    scene.settings.width = scene.settings.height = size;
    scene.settings.samples_per_pixel = spp;
    scene.camera = camera_framing(bounds, size, size);
    scene.point_lights = thumbnail_light_rig(bounds, scene.camera);
    const double cpu_start = process_cpu_seconds();
    const RenderStats stats = render_scene(scene, *intersector, RenderProvenance{}).stats;
    const double render_cpu = process_cpu_seconds() - cpu_start;
    out["render_size"] = size;
    out["render_s"] = stats.seconds;
    out["render_cpu_s"] = render_cpu;  // all threads: steadier than wall-clock on shared cores
    out["rays"] = stats.rays.total();
    out["cpu_ns_per_ray"] = render_cpu / double(stats.rays.total()) * 1e9;
    out["mrays_per_s"] = double(stats.rays.total()) / stats.seconds * 1e-6;
    out["nonfinite_samples"] = stats.rays.nonfinite_samples;
  }
  out["peak_rss_mb"] = peak_rss_mb();
  std::cout << out.dump(2) << std::endl;
  return 0;
}
