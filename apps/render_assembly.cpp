#include "apps/render_assembly.h"

#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include "renderer/camera.h"
#include "renderer/naive/naive_intersector.h"
#include "renderer/threading.h"
#include "shading/integrators.h"

namespace durer {

namespace {
constexpr const char* kVersion = kDurerVersion;

// The camera as the scene, the job or the command line left it: an error names the scene.
void validate_camera(const Scene& scene) {
  if (const std::string e = camera_error(scene.camera); !e.empty())
    throw std::invalid_argument((scene.source.empty() ? std::string() : scene.source + ": ") + e);
}
}  // namespace

std::unique_ptr<Intersector> make_backend(const Scene& scene, const BackendChoice& choice) {
  if (choice.backend == "naive") {
    NaiveOptions options;
    if (choice.sphere_method == "algebraic") options.sphere_method = NaiveOptions::SphereMethod::Algebraic;
    if (choice.sphere_method == "stable") options.sphere_method = NaiveOptions::SphereMethod::Stable;
    return make_naive_intersector(scene, options);
  }
  if (choice.backend != "embree") throw std::invalid_argument("unknown backend '" + choice.backend + "' (embree, naive)");
  if (!choice.sphere_method.empty()) spdlog::warn("--sphere-method applies to --accel naive only; ignored");
  EmbreeOptions options;
  if (choice.bvh_compact == "on") options.compact = EmbreeOptions::Compact::On;
  if (choice.bvh_compact == "off") options.compact = EmbreeOptions::Compact::Off;
  if (choice.bvh_quality == "low") options.build_quality = EmbreeOptions::BuildQuality::Low;
  if (choice.bvh_quality == "medium") options.build_quality = EmbreeOptions::BuildQuality::Medium;
  if (choice.bvh_quality == "high") options.build_quality = EmbreeOptions::BuildQuality::High;
  if (choice.triangles == "watertight") options.triangles = EmbreeOptions::Triangles::Watertight;
  if (choice.triangles == "embree") options.triangles = EmbreeOptions::Triangles::Embree;
  options.build_stats = choice.build_stats;
  return make_embree_intersector(scene, options);
}

std::string scene_file_hash(const std::string& path) {
  uint64_t h = 1469598103934665603ull;
  auto feed = [&](const char* data, size_t n) {
    for (size_t i = 0; i < n; ++i) h = (h ^ uint8_t(data[i])) * 1099511628211ull;
  };
  if (path.empty()) {
    const std::string tag = std::string("default-scene-") + kVersion;
    feed(tag.data(), tag.size());
  } else {
    std::ifstream in(path, std::ios::binary);
    if (!in) return "";
    char buffer[1 << 16];
    while (in.read(buffer, sizeof buffer) || in.gcount() > 0) feed(buffer, size_t(in.gcount()));
  }
  return fmt::format("{:016x}", h);
}

std::string input_files_record(const std::vector<std::string>& files) {
  nlohmann::json record = nlohmann::json::object();
  // Absolute, so that a resume from another working folder finds the same files.
  for (const std::string& f : files) {
    std::error_code ec;
    const std::filesystem::path absolute = std::filesystem::absolute(f, ec).lexically_normal();
    record[ec ? f : absolute.string()] = scene_file_hash(f);
  }
  return record.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

bool input_files_unchanged(const std::string& record) {
  const nlohmann::json j = nlohmann::json::parse(record, nullptr, false);
  if (!j.is_object()) return false;
  for (const auto& [path, hash] : j.items())
    if (!hash.is_string() || hash.get<std::string>().empty() || scene_file_hash(path) != hash.get<std::string>())
      return false;
  return true;
}

ImageMetadata render_metadata(const RenderSettings& s, const Intersector& backend, const RenderStats& stats,
                              const RenderProvenance& provenance, bool spectral) {
  ImageMetadata meta;
  auto& m = meta.strings;
  m["durer:version"] = kVersion;
  m["durer:scene"] = provenance.scene;
  m["durer:scene_hash"] = provenance.scene_hash;
  if (!provenance.job.empty()) m["durer:job"] = provenance.job;
  if (!provenance.job_hash.empty()) m["durer:job_hash"] = provenance.job_hash;
  if (!provenance.frame.empty()) m["durer:frame"] = provenance.frame;
  m["durer:inputs"] = provenance.inputs.empty() ? "{}" : provenance.inputs;
  m["durer:integrator"] = integrator_name(s.integrator);
  m["durer:spp"] = std::to_string(s.samples_per_pixel);
  m["durer:seed"] = std::to_string(s.seed);
  m["durer:max_depth"] = std::to_string(s.max_depth);
  m["durer:min_contribution"] = fmt::format("{}", s.min_contribution);
  m["durer:accel"] = backend.name();
  m["durer:render_time_s"] = fmt::format("{:.3f}", stats.seconds);
  m["durer:render_cpu_s"] = fmt::format("{:.3f}", stats.cpu_seconds);
  m["durer:threads"] = std::to_string(provenance.threads);
  m["durer:pixel_sampling"] = pixel_sampling_name(s.pixel_sampling);
  m["durer:pixel_pattern"] = sample_pattern_name(s.pixel_pattern);
  if (s.pixel_sampling == PixelSampling::AdaptiveVariance)
    m["durer:variance_criterion"] = fmt::format("{} {}", variance_criterion_name(s.variance_criterion), s.variance_threshold);
  if (s.pixel_sampling == PixelSampling::AdaptiveContrast)
    m["durer:contrast"] = fmt::format("{} {} depth {} gamma {}", contrast_metric_name(s.contrast_metric),
                                      s.contrast_threshold, s.contrast_max_depth, s.contrast_gamma);
  m["durer:light_sampling"] = sample_pattern_name(s.light_pattern);
  m["durer:adaptive_penumbra"] =
      s.adaptive_penumbra
          ? fmt::format("on, level {}{}", s.adaptive_penumbra_level, s.exact_lit_subgrids ? ", exact lit sub-grids" : "")
          : "off";
  if (s.light_samples > 0) m["durer:light_samples"] = std::to_string(s.light_samples);
  m["durer:filter"] = reconstruction_filter_name(s.filter);
  if (s.crop.active())
    m["durer:crop"] = fmt::format("{},{},{},{} of {}x{}", s.crop.x, s.crop.y, s.crop.width, s.crop.height, s.width, s.height);
  m["durer:spectral"] = spectral ? "on" : "off";
  return meta;
}

namespace {

// What the sample loop holds for the film (renderer/sample_loop.cpp): the image (3 floats a
// pixel), the tile buffers that together cover it (4 int64 sums a pixel) and, with a sample-
// variance image, that image and the tiles' squared sums (3 doubles a pixel).
double film_bytes(const RenderSettings& s, bool with_sample_variance) {
  const double pixels = s.crop.active() ? double(s.crop.width) * s.crop.height : double(s.width) * s.height;
  double per_pixel = 3 * sizeof(float) + 4 * sizeof(int64_t);
  if (with_sample_variance) per_pixel += 3 * sizeof(float) + 3 * sizeof(double);
  return pixels * per_pixel;
}

double physical_memory_bytes() {
  const long pages = ::sysconf(_SC_PHYS_PAGES), page = ::sysconf(_SC_PAGESIZE);
  return pages > 0 && page > 0 ? double(pages) * double(page) : 0.0;
}

// A film larger than the machine fails with std::bad_alloc mid-render; refuse it first, naming the keys.
void check_film_memory(const RenderSettings& s, bool with_sample_variance, const std::string& scene) {
  const double needed = film_bytes(s, with_sample_variance), available = physical_memory_bytes();
  if (available <= 0 || needed <= available) return;
  const int w = s.crop.active() ? s.crop.width : s.width, h = s.crop.active() ? s.crop.height : s.height;
  throw std::runtime_error(fmt::format("{}{}render.width x render.height: a {}x{} film needs {:.1f} GB, more than "
                                       "this machine's {:.1f} GB",
                                       scene, scene.empty() ? "" : ": ", w, h, needed / 1e9, available / 1e9));
}

}  // namespace

Render render_scene(const Scene& scene, const RenderSettings& settings, const Intersector& backend,
                    const RenderProvenance& provenance, const ProgressCallback& progress, bool with_sample_variance) {
  validate_render_settings(settings);
  validate_camera(scene);
  check_film_memory(settings, with_sample_variance, provenance.scene);
  const std::unique_ptr<Integrator> integrator = make_integrator(scene, backend, settings);
  Render r;
  r.spectral = renders_spectrally(scene, settings);
  // An RGB render never reads a hero wavelength: the sample loop need not make one per sample.
  RenderSettings loop_settings = settings;
  loop_settings.stratified_wavelengths = settings.stratified_wavelengths && r.spectral;
  r.image = render_image(scene, backend, *integrator, loop_settings, r.stats, progress,
                         with_sample_variance ? &r.sample_variance : nullptr);
  r.metadata = render_metadata(settings, backend, r.stats, provenance, r.spectral);
  return r;
}

TracedSample trace_pixel_sample(const Scene& scene, const Intersector& backend, int px, int py, int sample,
                                RayTreeNode& tree) {
  const RenderSettings& s = scene.settings;
  validate_render_settings(s);
  validate_camera(scene);
  if (px < 0 || py < 0 || px >= s.width || py >= s.height)
    throw std::invalid_argument(fmt::format("pixel ({}, {}) is outside the {}x{} image", px, py, s.width, s.height));
  if (sample < 0 || sample >= s.samples_per_pixel)
    throw std::invalid_argument(fmt::format("--sample must be in [0, {})", s.samples_per_pixel));
  if (s.pixel_sampling != PixelSampling::Uniform)
    spdlog::warn("durer trace follows the uniform sample loop's sample {}; {} sampling places its samples otherwise",
                 sample, pixel_sampling_name(s.pixel_sampling));
  const std::unique_ptr<Integrator> integrator = make_integrator(scene, backend, s);
  const Camera camera(scene.camera, s.width, s.height);
  // The stream and the camera sample the uniform sample loop uses for this pixel and sample.
  SampleContext context;
  PixelPatternSampler sampler(s);
  sampler.start_pixel_sample(px, py, sample, s.samples_per_pixel);
  const CameraSample c = camera_sample(sampler, px, py, scene.has_motion());
  context.rng = sampler.stream();
  Ray ray;
  if (!camera.generate_ray(c.film_x, c.film_y, c.lens_u, c.lens_v, ray))
    throw std::invalid_argument(fmt::format("pixel ({}, {}) lies outside the camera's image circle", px, py));
  ray.time = c.time;
  context.time = c.time;
  context.wavelength_u = c.wavelength;
  context.counters.primary = 1;
  TracedSample out;
  tree.kind = RayKind::Primary;
  out.radiance = integrator->radiance_with_tree(ray, context, tree);
  out.film_x = c.film_x;
  out.film_y = c.film_y;
  out.rays = context.counters;
  return out;
}

}  // namespace durer
