// The durer command line: render, trace, spd, diff, batch, merge, validate.
#include <csignal>
#include <filesystem>
#include <functional>
#include <fstream>
#include <iostream>
#include <new>
#include <optional>
#include <sstream>

#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <spdlog/sinks/stdout_sinks.h>
#include <spdlog/spdlog.h>

#include "apps/batch.h"
#include "apps/diff_command.h"
#include "apps/merge_command.h"
#include "apps/progress_bar.h"
#include "apps/render_assembly.h"
#include "apps/ray_tree_json.h"
#include "apps/scale_out.h"
#include "apps/validate_command.h"
#include "io/atomic_file.h"
#include "io/image_output.h"
#include "io/oiio_texture.h"
#include "io/scene_error.h"
#include "io/scene_loader.h"
#include "io/spd_generators.h"
#include "renderer/camera.h"
#include "renderer/embree/embree_intersector.h"
#include "renderer/intersector.h"
#include "renderer/naive/naive_intersector.h"
#include "renderer/sample_loop.h"
#include "renderer/threading.h"

namespace fs = std::filesystem;

namespace durer {
namespace {

constexpr const char* kVersion = kDurerVersion;

// Settings a user may override on the command line; unset ones keep the scene's.
struct SettingOverrides {
  std::optional<int> width, height, spp, max_depth, tile_size;
  std::vector<int> crop;  // x, y, width, height
  std::optional<double> min_contribution;
  std::optional<uint64_t> seed;
  int threads = 0;
  bool no_packets = false;
  BackendChoice accel;
  // Distribution ray tracing.
  std::optional<std::string> integrator, pixel_sampling, pixel_pattern, light_sampling, filter, spectral, variance_criterion,
      contrast_metric;
  bool adaptive_penumbra = false, exact_lit_subgrids = false;
  std::optional<int> light_samples;
  std::optional<double> contrast_threshold, variance_threshold, contrast_gamma;
  std::optional<int> contrast_max_depth, variance_min_samples, adaptive_penumbra_level;
  // Camera.
  std::optional<std::string> projection;
  std::optional<double> fov, aperture, focal_distance, dome_tilt;
  // The environment of a file without lights (SceneLoadOptions::default_environment).
  std::optional<std::string> environment;
  // The texture tile cache's bound (io/oiio_texture.h): a resource of the machine, not a
  // setting of the image, so neither a scene file nor a job's hash carries it.
  std::optional<int> texture_cache_mb;

  void add_to(CLI::App& app) {
    app.add_option("--width", width, "Image width in pixels (default: the scene's)");
    app.add_option("--height", height, "Image height in pixels (default: the scene's)");
    app.add_option("--crop", crop,
                   "Render only the pixels of X,Y,W,H (a W x H window whose top-left pixel is X,Y) of the "
                   "--width x --height image; the output is W x H, each pixel as the whole render gives it")
        ->expected(4)
        ->delimiter(',');
    app.add_option("--spp", spp, "Samples per pixel (default 1: one ray through each pixel centre)");
    app.add_option("--max-depth", max_depth, "Maximum recursion depth of reflected/refracted rays (default 8)");
    app.add_option("--min-contribution", min_contribution,
                   "Stop a ray branch whose weight in the pixel falls below this (default 0.001)");
    app.add_option("--seed", seed, "Seed of every sample's random stream (default 0)");
    app.add_option("--threads", threads, "Worker threads (default 0: one per core)");
    app.add_option("--tile-size", tile_size, "Tile edge in pixels (default 16); does not change the image");
    app.add_flag("--no-packets", no_packets,
                 "Trace camera rays one by one (rtcIntersect1) instead of in 4x4 packets (rtcIntersect16), and "
                 "their hits' shadow rays to point lights one by one (rtcOccluded1) instead of a packet per "
                 "light (rtcOccluded16), and an area light's shadow rays from a shading point one by one instead of "
                 "as packets of up to 16");
    app.add_option("--accel", accel.backend,
                   "Intersection backend: embree (default: Embree's BVH) or naive (brute force over every "
                   "primitive, the reference to check embree against; slow on large scenes)")
        ->check(CLI::IsMember(std::vector<std::string>{"embree", "naive"}));
    app.add_option("--sphere-method", accel.sphere_method,
                   "Ray/sphere test of --accel naive: geometric (default: the classic geometric test with early "
                   "outs), algebraic (the textbook b^2-4ac quadratic) or stable (Ray Tracing Gems ch. 7, the one "
                   "embree uses)")
        ->check(CLI::IsMember(std::vector<std::string>{"geometric", "algebraic", "stable"}));
    app.add_option("--bvh-compact", accel.bvh_compact,
                   "Embree's compact BVH (about 36 instead of 66 bytes per triangle, slower traversal): auto "
                   "(default: on above 5 M triangles), on or off")
        ->check(CLI::IsMember(std::vector<std::string>{"auto", "on", "off"}));
    app.add_option("--bvh-quality", accel.bvh_quality,
                   "Embree's BVH build quality: auto (default: high below 100 k triangles, medium to 20 M, low "
                   "beyond), low, medium or high")
        ->check(CLI::IsMember(std::vector<std::string>{"auto", "low", "medium", "high"}));
    app.add_option("--triangles", accel.triangles,
                   "Embree backend's triangle test: auto (default: watertight for meshes that bound a medium, "
                   "closed glass and liquids, where a ray slipping through would carry the wrong medium; embree "
                   "elsewhere), watertight (durer's watertight test of Woop et al. 2013 for every mesh, four "
                   "triangles at a time, in Embree's BVH; no ray passes between triangles, even exactly at a "
                   "shared vertex) or embree (Embree's own robust triangles for every mesh: about 2x faster per "
                   "ray, but about 1 in 3,000 rays aimed exactly at a vertex passes through; docs/stability.md)")
        ->check(CLI::IsMember(std::vector<std::string>{"auto", "watertight", "embree"}));
    app.add_flag_callback(
        "--watertight", [this] { accel.triangles = "watertight"; }, "Same as --triangles watertight");
    app.add_option("--integrator", integrator,
                   "How light is transported: whitted (default: Whitted recursion with the distribution effects: "
                   "area lights, glossy, depth of field, motion blur, dispersion) or path (path tracing: "
                   "global illumination with next-event estimation and MIS; --max-depth counts bounces)")
        ->check(CLI::IsMember(std::vector<std::string>{"whitted", "path"}));
    app.add_option("--pixel-sampling", pixel_sampling,
                   "Anti-aliasing: uniform (default: --spp samples laid out by --pixel-pattern), adaptive-contrast "
                   "(Whitted: sample the pixel corners, subdivide where they differ by more than "
                   "--contrast-threshold, up to --contrast-max-depth), adaptive-variance (batches of "
                   "--variance-min-samples until the pixel meets --variance-criterion; --spp is the cap)")
        ->check(CLI::IsMember(std::vector<std::string>{"uniform", "adaptive-contrast", "adaptive-variance"}));
    app.add_option("--pixel-pattern", pixel_pattern,
                   "Where uniform samples lie in the pixel: regular (grid centres), random, stratified (default: "
                   "jittered grid) or sobol (the (0,2)-sequence scrambled per pixel: stratified for any --spp)")
        ->check(CLI::IsMember(std::vector<std::string>{"regular", "random", "stratified", "sobol"}));
    app.add_option("--contrast-threshold", contrast_threshold,
                   "adaptive-contrast: largest difference between corners left unsplit, by --contrast-metric "
                   "(default 0.05)");
    app.add_option("--contrast-metric", contrast_metric,
                   "adaptive-contrast: how two corners' colours differ: max (default: the largest of |dr|, |dg|, "
                   "|db|) or sum (|dr| + |dg| + |db|, POV-Ray's antialiasing threshold: +A0.3 is "
                   "--contrast-threshold 0.3 --contrast-metric sum)")
        ->check(CLI::IsMember(std::vector<std::string>{"max", "sum"}));
    app.add_option("--contrast-gamma", contrast_gamma,
                   "adaptive-contrast: compare corners as colour^(1/gamma), so that dark edges are refined as a "
                   "display shows them (default 1: linear radiance; POV-Ray's Antialias_Gamma is 2.5)")
        ->check(CLI::PositiveNumber);
    app.add_option("--contrast-max-depth", contrast_max_depth,
                   "adaptive-contrast: deepest subdivision, 4^depth cells per pixel (default 3)");
    app.add_option("--variance-criterion", variance_criterion,
                   "adaptive-variance: when a pixel stops: neyman (default: when sigma / n < --variance-threshold, "
                   "sigma the standard deviation of its samples' luminance, so that each pixel takes samples in "
                   "proportion to its noise, which minimises the image's mean squared error), neyman-cost (when "
                   "sigma / (n sqrt(r)) < --variance-threshold, r the pixel's mean rays per sample: samples in "
                   "proportion to sigma / sqrt(cost), the least MSE for the time when samples cost unequally) or "
                   "relative (when the standard error < --variance-threshold times (mean + 0.01))")
        ->check(CLI::IsMember(std::vector<std::string>{"neyman", "neyman-cost", "relative"}));
    app.add_option("--variance-threshold", variance_threshold,
                   "adaptive-variance: the criterion's threshold (default 0.005; about 0.001-0.01 for neyman, "
                   "0.01-0.2 for relative)");
    app.add_option("--variance-min-samples", variance_min_samples, "adaptive-variance: samples per batch (default 4)");
    app.add_option("--filter", filter, "Reconstruction filter: box (default) or gaussian (radius 1.5 px, sigma 0.5)")
        ->check(CLI::IsMember(std::vector<std::string>{"box", "gaussian"}));
    app.add_option("--light-sampling", light_sampling,
                   "How an area light's N shadow rays cover it: regular, random or stratified (default)")
        ->check(CLI::IsMember(std::vector<std::string>{"regular", "random", "stratified"}));
    app.add_option("--spectral", spectral,
                   "Trace at sampled wavelengths: auto (default: only scenes with dispersive glass), on or off "
                   "(RGB; dispersive glass then uses its index at 587.56 nm)")
        ->check(CLI::IsMember(std::vector<std::string>{"auto", "on", "off"}));
    app.add_option("--light-samples", light_samples,
                   "Shadow rays per area light (N) for every light, overriding each light's own samples "
                   "(glTF emissive meshes: 16)")
        ->check(CLI::Range(1, 1024));
    app.add_flag("--adaptive-penumbra", adaptive_penumbra,
                 "Trace 4 corner shadow rays per area light first and the rest only where they disagree "
                 "(penumbrae); the summary reports the rays saved");
    app.add_option("--adaptive-penumbra-level", adaptive_penumbra_level,
                   "With --adaptive-penumbra: trace a (2^level + 1)^2 grid of shadow rays first instead of the 4 "
                   "corners, POV-Ray's \"adaptive level\" (default 0; 1 or 2 catch an occluder that hides the "
                   "middle of the light but none of its corners)");
    app.add_flag("--exact-lit-subgrids", exact_lit_subgrids,
                 "With --adaptive-penumbra, for quad lights on surfaces without a Phong highlight: a sub-grid "
                 "whose corner shadow rays all reach the light adds its cells' exact irradiance (Lambert's "
                 "polygon formula) instead of the sum of their samples, which are then not evaluated. Needs "
                 "--adaptive-penumbra");
    app.add_option("--projection", projection,
                   "Camera projection: perspective (default), fisheye (equidistant, --fov up to 360), "
                   "equirectangular (the whole sphere) or dome (an OMNIMAX-style fisheye tilted up by --dome-tilt)")
        ->check(CLI::IsMember(std::vector<std::string>{"perspective", "fisheye", "equirectangular", "dome"}));
    app.add_option("--fov", fov, "Field of view in degrees (perspective: across the shorter axis; fisheye/dome: "
                                 "across the image circle)");
    app.add_option("--aperture", aperture, "Thin-lens aperture radius for depth of field (default 0: pinhole)");
    app.add_option("--focal-distance", focal_distance, "Distance in focus along the view direction (thin lens)");
    app.add_option("--dome-tilt", dome_tilt, "Dome projection: tilt of the fisheye axis above the view, degrees "
                                             "(default 20)");
    app.add_option("--environment", environment,
                   "The environment of a glTF, PLY or OBJ file without lights, beside the three-point light "
                   "rig that lights it (Whitted lights diffuse surfaces by lights only): studio (default: a "
                   "procedural studio, bright above and dark below, with a soft box), none (rays that miss see "
                   "the background colour) or FILE (an equirectangular image, .exr or .hdr), its zenith along "
                   "the file's up (+Y). A scene with its own lights or environment keeps them")
        ->check(CLI::Validator(
            [](std::string& text) {
              if (text == "studio" || text == "none" || fs::is_regular_file(text)) return std::string();
              return "expected studio, none or an image file; no such file: " + text;
            },
            "studio|none|FILE"));
    app.add_option("--texture-cache-mb", texture_cache_mb,
                   "Memory for texture tiles, in MB (default: a sixteenth of physical memory, at least 64). "
                   "Textures are converted once into tiled, MIP-mapped files at their own bit depth, kept in "
                   "$DURER_TEXTURE_CACHE, else $XDG_CACHE_HOME/durer/textures, else ~/.cache/durer/textures; "
                   "a render reads the tiles it needs. A smaller cache gives the same image, more slowly")
        ->check(CLI::Range(1, 1 << 20));
  }

  // The overrides that change an image, in one canonical form (a JSON object, keys sorted):
  // part of every batch job's hash, so that the option order, --opt=value and the threads, tile
  // size or backend chosen do not make --resume re-render.
  std::string canonical() const {
    nlohmann::json j = nlohmann::json::object();
    auto put = [&j](const char* key, const auto& value) {
      if (value) j[key] = *value;
    };
    put("width", width);
    put("height", height);
    put("spp", spp);
    put("max_depth", max_depth);
    put("min_contribution", min_contribution);
    put("seed", seed);
    put("integrator", integrator);
    put("pixel_sampling", pixel_sampling);
    put("pixel_pattern", pixel_pattern);
    put("light_sampling", light_sampling);
    put("filter", filter);
    put("spectral", spectral);
    put("variance_criterion", variance_criterion);
    put("contrast_metric", contrast_metric);
    put("light_samples", light_samples);
    put("contrast_threshold", contrast_threshold);
    put("variance_threshold", variance_threshold);
    put("contrast_gamma", contrast_gamma);
    put("contrast_max_depth", contrast_max_depth);
    put("variance_min_samples", variance_min_samples);
    put("adaptive_penumbra_level", adaptive_penumbra_level);
    put("projection", projection);
    put("fov", fov);
    put("aperture", aperture);
    put("focal_distance", focal_distance);
    put("dome_tilt", dome_tilt);
    put("environment", environment);
    if (!crop.empty()) j["crop"] = crop;
    if (adaptive_penumbra) j["adaptive_penumbra"] = true;
    if (exact_lit_subgrids) j["exact_lit_subgrids"] = true;
    return j.dump();
  }

  SceneLoadOptions load_options(const SceneLoadOptions& base) const {
    SceneLoadOptions o = base;
    if (environment) o.default_environment = *environment;
    return o;
  }

  void apply_camera(CameraDesc& c) const {
    if (projection) {
      const std::string& p = *projection;
      c.projection = p == "fisheye" ? Projection::Fisheye
                     : p == "equirectangular" ? Projection::Equirectangular
                     : p == "dome" ? Projection::Dome
                                   : Projection::Perspective;
      if (!fov && (c.projection == Projection::Fisheye || c.projection == Projection::Dome)) c.fov_degrees = 180;
    }
    if (fov) c.fov_degrees = float(*fov);
    if (aperture) c.aperture_radius = float(*aperture);
    if (focal_distance) c.focal_distance = float(*focal_distance);
    if (dome_tilt) c.dome_tilt_degrees = float(*dome_tilt);
    const float max_fov = c.projection == Projection::Perspective ? 179.0f : 360.0f;
    if (!(c.fov_degrees > 0 && c.fov_degrees <= max_fov))
      throw std::invalid_argument(fmt::format("--fov must be in (0, {}] for this projection", max_fov));
    if (c.aperture_radius < 0) throw std::invalid_argument("--aperture must not be negative");
    if (!(c.focal_distance > 0)) throw std::invalid_argument("--focal-distance must be positive");
  }

  void apply(RenderSettings& s) const {
    if (width) s.width = *width;
    if (height) s.height = *height;
    if (spp) s.samples_per_pixel = *spp;
    if (max_depth) s.max_depth = *max_depth;
    if (tile_size) s.tile_size = *tile_size;
    if (min_contribution) s.min_contribution = float(*min_contribution);
    if (seed) s.seed = *seed;
    s.threads = threads;
    if (no_packets) s.packet_primary_rays = false;
    if (pixel_sampling) parse_pixel_sampling(*pixel_sampling, s.pixel_sampling);
    if (pixel_pattern) parse_sample_pattern(*pixel_pattern, s.pixel_pattern);
    if (light_sampling) parse_sample_pattern(*light_sampling, s.light_pattern);
    if (filter) parse_reconstruction_filter(*filter, s.filter);
    if (spectral) parse_spectral_mode(*spectral, s.spectral);
    if (adaptive_penumbra) s.adaptive_penumbra = true;
    if (adaptive_penumbra_level) s.adaptive_penumbra_level = *adaptive_penumbra_level;
    if (exact_lit_subgrids) s.exact_lit_subgrids = true;
    if (light_samples) s.light_samples = *light_samples;
    if (contrast_threshold) s.contrast_threshold = float(*contrast_threshold);
    if (variance_threshold) s.variance_threshold = float(*variance_threshold);
    if (variance_criterion) parse_variance_criterion(*variance_criterion, s.variance_criterion);
    if (contrast_metric) parse_contrast_metric(*contrast_metric, s.contrast_metric);
    if (contrast_gamma) s.contrast_gamma = float(*contrast_gamma);
    if (contrast_max_depth) s.contrast_max_depth = *contrast_max_depth;
    if (variance_min_samples) s.variance_min_samples = *variance_min_samples;
    if (!crop.empty()) s.crop = CropWindow{crop[0], crop[1], crop[2], crop[3]};
    if (integrator) parse_integrator(*integrator, s.integrator);
    // The rules every source shares (renderer/render_settings.h), named by the option here.
    try {
      validate_render_settings(s);
    } catch (const SettingError& e) {
      throw std::invalid_argument(e.option() + ": " + e.message());
    }
  }
};

// What `--ignore-extension` accepts losing, for every scene this process loads.
SceneLoadOptions scene_load_options;

Scene load_or_default(const std::string& path, const SettingOverrides& overrides) {
  return path.empty() ? default_scene() : load_scene(path, overrides.load_options(scene_load_options));
}

// What a tile records of the command line beside the metadata every render writes: the
// overrides that change an image and the backend's choices, so that `durer merge` can tell
// tiles of the same render from tiles rendered with other options.
std::string tile_settings(const SettingOverrides& overrides) {
  nlohmann::json j = nlohmann::json::parse(overrides.canonical());
  j["accel"] = overrides.accel.backend;
  if (!overrides.accel.sphere_method.empty()) j["sphere_method"] = overrides.accel.sphere_method;
  j["triangles"] = overrides.accel.triangles;
  if (overrides.no_packets) j["no_packets"] = true;
  return j.dump();
}

int run_render(const std::string& scene_path, const std::vector<std::string>& outputs_in,
               const SettingOverrides& overrides, bool half_float, const std::string& variance_path,
               const std::string& tile_spec) {
  if (!tile_spec.empty() && !variance_path.empty())
    throw std::invalid_argument("--tile does not take --variance-image (render the variance image whole)");
  Scene scene = load_or_default(scene_path, overrides);
  overrides.apply(scene.settings);
  overrides.apply_camera(scene.camera);
  // --tile I/N: the crop window of tile I, written as an EXR data window of the whole image.
  int tile_index = 0, tile_count = 0;
  PixelWindow tile_window;
  if (!tile_spec.empty()) {
    parse_index_of_count(tile_spec, tile_index, tile_count);
    RenderSettings& s = scene.settings;
    try {
      tile_window = tile_windows(s.width, s.height, tile_count)[size_t(tile_index)];
    } catch (const std::invalid_argument& e) {
      throw UsageError(fmt::format("{} ({})", e.what(), kTileUsage));
    }
    s.crop = CropWindow{tile_window.x, tile_window.y, tile_window.width, tile_window.height};
  }
  std::vector<std::string> outputs = outputs_in;
  if (outputs.empty())
    outputs = tile_count > 0 ? std::vector<std::string>{fmt::format("durer_tile{}of{}.exr", tile_index, tile_count)}
                             : std::vector<std::string>{"durer.exr", "durer.png"};
  if (tile_count > 0)
    for (const std::string& out : outputs)
      if (fs::path(out).extension() != ".exr")
        throw std::invalid_argument(out + ": a tile is written as .exr (an image with a data window); durer merge "
                                          "makes the other formats");
  if (!variance_path.empty()) {
    if (fs::path(variance_path).extension() != ".exr")
      throw std::invalid_argument("--variance-image " + variance_path + ": must be an .exr file (linear data)");
    if (const std::string e = sample_variance_error(scene.settings); !e.empty())
      throw std::invalid_argument("--variance-image: " + e);
  }
  std::vector<std::string> written = outputs;
  if (!variance_path.empty()) written.push_back(variance_path);
  for (const std::string& out : written) {
    const fs::path folder = fs::path(out).has_parent_path() ? fs::path(out).parent_path() : fs::path(".");
    if (!fs::is_directory(folder)) throw std::runtime_error(out + ": folder " + folder.string() + " does not exist");
    if (fs::is_directory(out)) throw std::runtime_error(out + ": is a folder");
  }

  for (const std::string& out : outputs)
    if (!is_linear_format(out)) check_display_transform();

  TracingThreads threads(scene.settings.threads);
  const auto intersector = make_backend(scene, overrides.accel);
  const std::string label = scene_path.empty() ? "default scene" : fs::path(scene_path).filename().string();
  RenderProvenance provenance;
  provenance.scene = scene_path.empty() ? "<default scene>" : scene_path;
  provenance.scene_hash = scene_file_hash(scene_path);
  provenance.inputs = input_files_record(scene.input_files);
  provenance.threads = threads.thread_count();
  Render render;
  {
    ProgressBar bar(label);
    render = render_scene(scene, *intersector, provenance,
                          [&bar](double f, uint64_t rays, double t) { bar.update(f, rays, t); }, !variance_path.empty());
  }
  const RenderSettings& s = scene.settings;
  const RenderStats& stats = render.stats;
  const ImageMetadata& meta = render.metadata;
  const Film& variance = render.sample_variance;
  if (tile_count > 0) {
    ImageMetadata tile_meta = meta;
    tile_meta.strings["durer:tile"] = fmt::format("{}/{}", tile_index, tile_count);
    tile_meta.strings["durer:tile_window"] = fmt::format("{},{},{},{} of {}x{}", tile_window.x, tile_window.y,
                                                         tile_window.width, tile_window.height, s.width, s.height);
    tile_meta.strings["durer:settings"] = tile_settings(overrides);
    for (const std::string& out : outputs)
      write_image(out, render.image, tile_meta, {half_float, "", "", tile_window.x, tile_window.y, s.width, s.height});
  } else {
    for (const std::string& out : outputs) write_image(out, render.image, meta, {half_float, "", ""});
  }
  NoiseSpread spread;
  if (!variance_path.empty()) {
    spread = noise_spread(variance);
    ImageMetadata vmeta = meta;
    vmeta.strings["durer:content"] = "variance of one sample, per pixel and channel (unbiased)";
    vmeta.strings["durer:neyman_sample_ratio"] = fmt::format("{:.4f}", spread.neyman_sample_ratio);
    vmeta.strings["durer:neyman_sample_ratio_pooled"] = fmt::format("{:.4f}", spread.neyman_sample_ratio_pooled);
    write_image(variance_path, variance, vmeta, {false, "", ""});
  }

  const RayCounters& r = stats.rays;
  const std::string size_label =
      tile_count > 0 ? fmt::format("{}x{} (tile {}/{}: {}x{} at {},{})", s.width, s.height, tile_index, tile_count,
                                   s.crop.width, s.crop.height, s.crop.x, s.crop.y)
      : s.crop.active() ? fmt::format("{}x{} (crop {}x{} at {},{})", s.width, s.height, s.crop.width, s.crop.height,
                                    s.crop.x, s.crop.y)
                      : fmt::format("{}x{}", s.width, s.height);
  fmt::print(stderr,
             "durer: {} {} {} spp on {} threads: {} (CPU {:.3f} s) | {} primary, {} shadow, {} secondary rays | "
             "{:.2f} Mrays/s | "
             "{:.2f} samples/pixel{} | {} non-finite samples | wrote {}\n",
             label, size_label, s.samples_per_pixel, threads.thread_count(), format_duration(stats.seconds),
             stats.cpu_seconds,
             r.primary, r.shadow, r.secondary, double(r.total()) / stats.seconds * 1e-6,
             double(stats.camera_samples) / double(std::max<uint64_t>(1, stats.pixels_sampled)),
             r.shadow_saved > 0 ? fmt::format(" | {} shadow rays saved by adaptive penumbra sampling", r.shadow_saved)
                                : std::string(),
             r.nonfinite_samples, fmt::join(outputs, ", "));
  if (!variance_path.empty())
    fmt::print(stderr,
               "durer: wrote {}: per-pixel variance of one sample, mean {:.4g}; samples drawn in proportion to each "
               "pixel's standard deviation (Neyman) would reach uniform sampling's MSE with {:.3f} of its samples "
               "at best ({:.3f} with each pixel's variance averaged over its 3x3 neighbours: the bound lies between, "
               "and the first is low where few samples have missed a pixel's rare bright paths)\n",
               variance_path, spread.mean_variance, spread.neyman_sample_ratio, spread.neyman_sample_ratio_pooled);
  return 0;
}

int run_trace(const std::string& scene_path, int px, int py, int sample, const SettingOverrides& overrides) {
  Scene scene = load_or_default(scene_path, overrides);
  overrides.apply(scene.settings);
  overrides.apply_camera(scene.camera);
  TracingThreads threads(1);
  const auto intersector = make_backend(scene, overrides.accel);
  RayTreeNode tree;
  const TracedSample traced = trace_pixel_sample(scene, *intersector, px, py, sample, tree);
  const Rgb value = traced.radiance;
  nlohmann::json out;
  out["scene"] = scene_path.empty() ? "<default scene>" : scene_path;
  out["pixel"] = {px, py};
  out["sample"] = sample;
  out["film_position"] = {traced.film_x, traced.film_y};
  out["radiance"] = {value.x, value.y, value.z};
  out["rays"] = {{"primary", 1}, {"shadow", traced.rays.shadow}, {"secondary", traced.rays.secondary}};
  // Indented for reading, except a deep tree: indentation grows with the depth, so a 10,000-deep
  // mirror path would print gigabytes of spaces. That one is written node by node.
  if (tree.height() <= 64) {
    out["tree"] = ray_tree_to_json(tree, scene);
    std::cout << out.dump(2) << "\n";
  } else {
    std::string head = out.dump();
    head.pop_back();  // the closing brace: the tree follows
    std::cout << head << ",\"tree\":";
    write_ray_tree_json(std::cout, tree, scene);
    std::cout << "}\n";
  }
  return 0;
}

int run_spd(const std::string& name, std::optional<int> size, const std::string& output) {
  const int n = size ? *size : spd::default_size(name);
  if (output.empty() || output == "-") {
    spd::write_spd_scene(name, n, std::cout);
    if (!std::cout.flush()) throw std::runtime_error("standard output: cannot write the scene");
    return 0;
  }
  std::ostringstream text;
  spd::write_spd_scene(name, n, text);
  write_file_atomically(output, text.str());
  return 0;
}

}  // namespace
}  // namespace durer

int main(int argc, char** argv) {
  using namespace durer;
  CLI::App app{"durer: an Embree-backed ray tracer: Whitted, distribution and path tracing.\n"
               "Scenes: NFF (Eric Haines' SPD format), durer's JSON format, glTF 2.0, PLY and OBJ "
               "(docs/scene-formats.md)."};
  app.set_version_flag("--version", std::string("durer ") + kVersion);
  app.require_subcommand(1);

  std::vector<std::string> scene_paths;
  std::vector<std::string> outputs;
  SettingOverrides render_overrides;
  bool half_float = false;
  CLI::App* render = app.add_subcommand("render", "Render a scene (no scene: the embedded default scene)");
  render->add_option("scene", scene_paths,
                     "Scene file(s): .nff, .json, .gltf/.glb, or a .ply/.obj mesh. Several: one image each, named "
                     "by the scene's stem (see durer batch)");
  render->add_option("-o,--output", outputs,
                     "Output image; repeat for several. .exr is linear float (or --half); .png/.jpg go through the "
                     "OpenColorIO display transform ($OCIO, else assets/ocio/config.ocio). "
                     "Default: durer.exr and durer.png")
      ->allow_extra_args(false);
  render->add_flag("--half", half_float, "Write EXR as half float instead of float");
  std::string variance_path;
  render->add_option("--variance-image", variance_path,
                     "Also write FILE.exr: each pixel's variance of one sample, per channel (unbiased; Mitsuba 3's "
                     "moment image), the variance image of durer diff --noise-aware --test-spp SPP. The summary "
                     "says what share of the samples an allocation by each pixel's noise (Neyman) would need for "
                     "the same MSE. Needs the box filter and uniform or adaptive-variance sampling");
  render_overrides.add_to(*render);
  const char* ignore_help =
      "A glTF extension the file requires that may be left out (repeatable): the scene renders without what it "
      "adds, with a warning, instead of being refused";
  render->add_option("--ignore-extension", scene_load_options.ignored_extensions, ignore_help);
  std::string tile_spec;
  render->add_option("--tile", tile_spec,
                     "I/N: render only tile I of N (0 <= I < N), a window of the image that durer chooses, and "
                     "write it as an EXR with its data window; durer merge assembles the N tiles into the image "
                     "one render gives, bit for bit. Tiles may render on different machines")
      ->excludes("--crop")
      ->check(CLI::Validator(
          [](std::string& text) {
            int index = 0, count = 1;
            try {
              parse_index_of_count(text, index, count);
            } catch (const std::invalid_argument& e) {
              return std::string(e.what()) + " (" + kTileUsage + ")";
            }
            return std::string();
          },
          "I/N"));

  std::string trace_scene;
  std::vector<int> pixel;
  int trace_sample = 0;
  SettingOverrides trace_overrides;
  CLI::App* trace = app.add_subcommand("trace", "Print the ray tree of one pixel as JSON");
  trace->add_option("scene", trace_scene, "Scene file (no scene: the default scene)");
  trace->add_option("--pixel", pixel, "Pixel column and row, from the top left")->expected(2)->required();
  trace->add_option("--sample", trace_sample, "Which of the pixel's samples (default 0)");
  trace_overrides.add_to(*trace);
  trace->add_option("--ignore-extension", scene_load_options.ignored_extensions, ignore_help);

  std::string spd_name, spd_output;
  std::optional<int> spd_size;
  CLI::App* spd = app.add_subcommand("spd", "Write an SPD-style scene as NFF (balls = sphereflake, tetra, mount)");
  spd->add_option("name", spd_name, "Generator")->required()->check(CLI::IsMember(spd::generator_names()));
  spd->add_option("--size", spd_size, "Recursion level (default: the SPD default, e.g. balls 4 = 7,381 spheres)");
  spd->add_option("-o,--output", spd_output, "Output .nff (default: standard output)");

  MergeCommandArguments merge_arguments;
  CLI::App* merge = add_merge_command(app, merge_arguments);

  DiffCommandArguments diff_arguments;
  CLI::App* diff = add_diff_command(app, diff_arguments);

  ValidateCommandArguments validate_arguments;
  CLI::App* validate = add_validate_command(app, validate_arguments);

  BatchArguments batch_arguments;
  SettingOverrides batch_overrides;
  bool batch_half_float = false;
  CLI::App* batch = add_batch_command(app, batch_arguments);
  batch->add_flag("--half", batch_half_float, "Write EXR as half float instead of float");
  batch_overrides.add_to(*batch);
  // What the command line adds to each batch job; its arguments (less those that do not
  // change an image) go into every job's hash.
  auto batch_hooks = [&](const SettingOverrides& overrides, bool half) {
    BatchHooks hooks;
    hooks.apply_overrides = [&overrides](RenderSettings& s) { overrides.apply(s); };
    hooks.make_intersector = [&overrides](const Scene& s) { return make_backend(s, overrides.accel); };
    hooks.load_options = overrides.load_options(scene_load_options);
    hooks.version = kVersion;
    hooks.half_float = half;
    hooks.overrides_fingerprint = overrides.canonical();
    return hooks;
  };

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    // `durer combine --help`: the help of a command that does not exist is an error, not the whole help.
    if (app.get_subcommands().empty() && argc > 1 && std::string(argv[1]).rfind('-', 0) != 0) {
      fmt::print(stderr, "durer: error: unknown command '{}' (render, batch, merge, trace, spd, diff, validate; see --help)\n", argv[1]);
      return 2;
    }
    // `durer --help` documents every command's options, not just the command names.
    if (app.get_subcommands().empty()) {
      std::cout << app.help("", CLI::AppFormatMode::All);
      return 0;
    }
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::string message = e.what();
    const bool known_command =
        argc > 1 && !app.get_subcommands([&](const CLI::App* c) { return c->check_name(argv[1]); }).empty();
    if (argc > 1 && std::string(argv[1]).rfind('-', 0) != 0 && !known_command)
      message = fmt::format("unknown command '{}' (render, batch, merge, trace, spd, diff, validate; see --help)", argv[1]);
    fmt::print(stderr, "durer: error: {}\n", message);
    return 2;
  }

  // Warnings and notes go to stderr: stdout carries only a command's output (trace's JSON,
  // spd's NFF), so that it can be piped.
  spdlog::set_default_logger(spdlog::stderr_logger_st("durer"));
  spdlog::set_pattern("durer: %l: %v");
  // A file-size limit (ulimit -f) then fails the write that passes it (EFBIG), which is
  // reported for that file like a full disk, instead of killing the process mid-batch.
  std::signal(SIGXFSZ, SIG_IGN);
  try {
    for (const SettingOverrides* o : {&render_overrides, &trace_overrides, &batch_overrides})
      if (o->texture_cache_mb) set_texture_cache_megabytes(*o->texture_cache_mb);
    if (*render && scene_paths.size() > 1 && !variance_path.empty())
      throw std::invalid_argument("--variance-image takes one scene");
    if (*render && scene_paths.size() > 1 && !tile_spec.empty())
      throw UsageError(std::string("--tile takes one scene (") + kTileUsage + ")");
    if (*render && scene_paths.size() > 1)
      return render_scenes(scene_paths, outputs, batch_hooks(render_overrides, half_float));
    if (*render)
      return run_render(scene_paths.empty() ? "" : scene_paths[0], outputs, render_overrides, half_float, variance_path,
                        tile_spec);
    if (*batch) return run_batch(batch_arguments, batch_hooks(batch_overrides, batch_half_float));
    if (*trace) return run_trace(trace_scene, pixel[0], pixel[1], trace_sample, trace_overrides);
    if (*spd) return run_spd(spd_name, spd_size, spd_output);
    if (*diff) return run_diff_command(diff_arguments);
    if (*merge) return run_merge_command(merge_arguments);
    if (*validate)
      return run_validate_command(validate_arguments, [](Scene& scene) {
        // What run_render checks of a loaded scene when no option overrides it.
        const SettingOverrides none;
        none.apply(scene.settings);
        none.apply_camera(scene.camera);
      });
  } catch (const UsageError& e) {
    fmt::print(stderr, "durer: error: {}\n", e.what());
    return 2;
  } catch (const std::bad_alloc&) {
    fmt::print(stderr, "durer: error: out of memory: the scene or the image needs more memory than is free\n");
    return 1;
  } catch (const std::exception& e) {
    fmt::print(stderr, "durer: error: {}\n", e.what());
    return 1;
  }
  return 0;
}
