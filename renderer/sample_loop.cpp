#include "renderer/sample_loop.h"

#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <unordered_map>

#include <tbb/parallel_for.h>

#include "renderer/intersector.h"
#include "renderer/scene.h"
#include "renderer/threading.h"
#include "renderer/sampling.h"

#include <algorithm>
#include <vector>

namespace durer {

namespace {

// Reports progress from its own thread, so workers never wait on the terminal.
class ProgressReporter {
 public:
  ProgressReporter(const ProgressCallback& callback, const std::atomic<uint64_t>& done, uint64_t total,
                   const std::atomic<uint64_t>& rays)
      : callback_(callback), done_(done), total_(total), rays_(rays), start_(std::chrono::steady_clock::now()) {
    if (callback_) thread_ = std::thread([this] { run(); });
  }
  ~ProgressReporter() {
    if (!thread_.joinable()) return;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      finished_ = true;
    }
    wake_.notify_all();
    thread_.join();
    callback_(1.0, rays_.load(), elapsed());
  }

 private:
  double elapsed() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }
  void run() {
    std::unique_lock<std::mutex> lock(mutex_);
    while (!wake_.wait_for(lock, std::chrono::milliseconds(200), [this] { return finished_; }))
      callback_(double(done_.load()) / double(total_), rays_.load(), elapsed());
  }
  const ProgressCallback& callback_;
  const std::atomic<uint64_t>& done_;
  uint64_t total_;
  const std::atomic<uint64_t>& rays_;
  std::chrono::steady_clock::time_point start_;
  std::mutex mutex_;
  std::condition_variable wake_;
  bool finished_ = false;
  std::thread thread_;
};

}  // namespace

namespace {

struct SampleCounts {
  RayCounters rays;
  uint64_t camera_samples = 0;
};

// Traces one camera sample by itself (the adaptive samplers, which decide as they go).
class CameraSampleTracer {
 public:
  CameraSampleTracer(const Camera& camera, const Integrator& integrator, const RenderSettings& settings, bool moving,
                     SampleCounts& counts)
      : camera_(camera), integrator_(integrator), settings_(settings), moving_(moving), counts_(counts) {}

  // The radiance at film position (fx, fy) of the stream (pixel, key), with the hero
  // wavelength's sample `wavelength_u` (negative: drawn from the stream). Non-finite results
  // are counted and returned as nullopt-like `false`.
  bool trace(uint64_t pixel, uint64_t key, float fx, float fy, Rgb& value, float wavelength_u = -1.0f) const {
    SampleContext context;
    context.rng = Pcg32::for_sample(settings_.seed, pixel, key);
    context.wavelength_u = wavelength_u;
    const float lu = context.rng.next_float(), lv = context.rng.next_float();
    context.time = moving_ ? context.rng.next_float() : 0.0f;
    Ray ray;
    ++counts_.camera_samples;
    if (!camera_.generate_ray(fx, fy, lu, lv, ray)) {
      value = Rgb(0.0f);
      return true;
    }
    ray.time = context.time;
    context.counters.primary = 1;
    value = integrator_.radiance(ray, context);
    const bool finite = is_finite(value);
    if (!finite) ++context.counters.nonfinite_samples;
    counts_.rays += context.counters;
    return finite;
  }

 private:
  const Camera& camera_;
  const Integrator& integrator_;
  const RenderSettings& settings_;
  bool moving_;
  SampleCounts& counts_;
};

// The difference between two corners' colours that adaptive-contrast sampling thresholds.
float contrast(ContrastMetric metric, const Rgb& a, const Rgb& b) {
  const Rgb d = a - b;
  if (metric == ContrastMetric::Sum) return std::abs(d.x) + std::abs(d.y) + std::abs(d.z);
  return max_abs_component(d);
}

// Whether a pixel of n samples with luminance mean `mean` and sample variance `variance` has
// enough of them.
//  Neyman: sigma / n < threshold, which ends with n proportional to the pixel's standard
//    deviation sigma: Neyman's optimal allocation over strata (J. Neyman, "On the Two
//    Different Aspects of the Representative Method", JRSS 1934), here over pixels, which
//    for a given number of samples minimises the image's summed squared error (its MSE).
//  Relative: standard error sigma / sqrt(n) < threshold * (mean + 0.01), a relative error
//    that spends samples in dark pixels.
// `rays_per_sample`: the pixel's rays so far over its samples, the cost NeymanCost weighs by.
// Rays and not time, so that the image stays the same for any thread count and load.
bool variance_converged(VarianceCriterion criterion, float threshold, double mean, double variance, int n,
                        double rays_per_sample) {
  const double sigma = std::sqrt(variance);
  if (criterion == VarianceCriterion::Neyman) return sigma / n < threshold;
  if (criterion == VarianceCriterion::NeymanCost) return sigma / (n * std::sqrt(std::max(1.0, rays_per_sample))) < threshold;
  return sigma / std::sqrt(double(n)) < threshold * (mean + 0.01);
}

// Whitted's adaptive supersampling (Whitted 1980, §4): sample the corners of a square of the
// pixel; where any two differ by more than the threshold, split it into four and sample the
// new corners, down to max_depth. Each corner sample stands for a quarter of its square's
// area. As in Whitted's paper and POV-Ray's +AM2, a corner is traced once and shared by every
// pixel (and sub-square) it belongs to: corners lie on one lattice over the whole image, of
// 2^max_depth steps per pixel, and each lattice point's random stream is keyed by the point
// alone. A flat image thus costs about one sample per pixel, not four, and a tile that traces
// a point on its border gets the same value as its neighbour, so images do not depend on the
// tile size or the thread count.
class ContrastLattice {
 public:
  ContrastLattice(const CameraSampleTracer& tracer, const RenderSettings& s, int x0, int y0, int x1, int y1)
      : tracer_(tracer),
        s_(s),
        steps_(1 << s.contrast_max_depth),
        row_(uint64_t(s.width) * uint64_t(steps_) + 1),
        x0_(x0),
        y0_(y0),
        corners_w_(x1 - x0 + 1),
        corners_(size_t(corners_w_) * size_t(y1 - y0 + 1)),
        corner_done_(corners_.size(), 0) {}

  // Adaptive supersampling of pixel (x, y); splat(fx, fy, value, weight) receives its samples.
  template <typename Splat>
  void pixel(int x, int y, Splat&& splat) {
    const int64_t gx = int64_t(x) * steps_, gy = int64_t(y) * steps_;
    const Rgb c[4] = {at(gx, gy), at(gx + steps_, gy), at(gx, gy + steps_), at(gx + steps_, gy + steps_)};
    cell(gx, gy, steps_, c, 1.0f, splat);
  }

 private:
  float film(int64_t g) const { return float(double(g) / double(steps_)); }

  // The radiance at lattice point (gx, gy), traced the first time it is asked for.
  Rgb at(int64_t gx, int64_t gy) {
    if (gx % steps_ == 0 && gy % steps_ == 0) {
      const size_t i = size_t(gy / steps_ - y0_) * size_t(corners_w_) + size_t(gx / steps_ - x0_);
      if (!corner_done_[i]) {
        corners_[i] = trace(gx, gy);
        corner_done_[i] = 1;
      }
      return corners_[i];
    }
    const uint64_t key = uint64_t(gy) * row_ + uint64_t(gx);
    const auto found = inner_.find(key);
    if (found != inner_.end()) return found->second;
    const Rgb v = trace(gx, gy);
    inner_.emplace(key, v);
    return v;
  }
  Rgb trace(int64_t gx, int64_t gy) const {
    Rgb v;
    if (!tracer_.trace(uint64_t(gy) * row_ + uint64_t(gx), 0, film(gx), film(gy), v)) v = Rgb(0.0f);
    return v;
  }

  // A colour as the contrast test sees it: c^(1/gamma) per channel (negative values kept at 0).
  Rgb encoded(const Rgb& c) const {
    if (s_.contrast_gamma == 1.0f) return c;
    const float e = 1.0f / s_.contrast_gamma;
    return Rgb(std::pow(std::max(0.0f, c.x), e), std::pow(std::max(0.0f, c.y), e), std::pow(std::max(0.0f, c.z), e));
  }

  template <typename Splat>
  void cell(int64_t gx, int64_t gy, int size, const Rgb c[4], float area, Splat& splat) {
    const Rgb e[4] = {encoded(c[0]), encoded(c[1]), encoded(c[2]), encoded(c[3])};
    float diff = 0;
    for (int i = 0; i < 4; ++i)
      for (int j = i + 1; j < 4; ++j) diff = std::max(diff, contrast(s_.contrast_metric, e[i], e[j]));
    if (size == 1 || diff <= s_.contrast_threshold) {
      const int64_t xs[4] = {gx, gx + size, gx, gx + size}, ys[4] = {gy, gy, gy + size, gy + size};
      for (int i = 0; i < 4; ++i) splat(film(xs[i]), film(ys[i]), c[i], area * 0.25f);
      return;
    }
    const int h = size / 2;
    const Rgb top = at(gx + h, gy), left = at(gx, gy + h), mid = at(gx + h, gy + h), right = at(gx + size, gy + h),
              bottom = at(gx + h, gy + size);
    const Rgb q0[4] = {c[0], top, left, mid}, q1[4] = {top, c[1], mid, right}, q2[4] = {left, mid, c[2], bottom},
              q3[4] = {mid, right, bottom, c[3]};
    cell(gx, gy, h, q0, area * 0.25f, splat);
    cell(gx + h, gy, h, q1, area * 0.25f, splat);
    cell(gx, gy + h, h, q2, area * 0.25f, splat);
    cell(gx + h, gy + h, h, q3, area * 0.25f, splat);
  }

  const CameraSampleTracer& tracer_;
  const RenderSettings& s_;
  int steps_;     // lattice steps per pixel: 2^max_depth
  uint64_t row_;  // lattice points per row of the image
  int x0_, y0_;   // the tile's first pixel
  int corners_w_;
  std::vector<Rgb> corners_;  // the tile's pixel corners, dense: every pixel needs its four
  std::vector<uint8_t> corner_done_;
  std::unordered_map<uint64_t, Rgb> inner_;  // finer points, only where a pixel subdivides
};

// The pixels of one tile: [x0, x1) x [y0, y1).
struct TileRegion {
  int x0, y0, x1, y1;
};

// Uniform sampling: spp samples per pixel laid out by the pixel pattern.
void sample_uniform(const Camera& camera, const Intersector& intersector, const Integrator& integrator,
                    const RenderSettings& settings, bool moving, const TileRegion& region, FilmTile& buffer,
                    SampleCounts& counts) {
  const int x0 = region.x0, y0 = region.y0, x1 = region.x1, y1 = region.y1;
  const int spp = settings.samples_per_pixel;
  PixelPatternSampler sampler(settings);
  // Samples go outer and pixels inner, so that each 4x4 block of camera rays can be
  // traced as one packet; every pixel still adds its samples in index order.
  // The packet's arrays are built once per tile: every entry is overwritten before use.
  Ray rays[Intersector::kPacketSize];
  SampleContext contexts[Intersector::kPacketSize];
  CameraSample samples[Intersector::kPacketSize];
  bool valid[Intersector::kPacketSize];
  int pixel_x[Intersector::kPacketSize], pixel_y[Intersector::kPacketSize];
  Hit hits[Intersector::kPacketSize];
  bool found[Intersector::kPacketSize];
  for (int s = 0; s < spp; ++s) {
    for (int by = y0; by < y1; by += 4) {
      for (int bx = x0; bx < x1; bx += 4) {
        int count = 0;
        for (int y = by; y < std::min(by + 4, y1); ++y) {
          for (int x = bx; x < std::min(bx + 4, x1); ++x) {
            SampleContext& context = contexts[count];
            context.counters = RayCounters{};
            sampler.start_pixel_sample(x, y, s, spp);
            const CameraSample c = camera_sample(sampler, x, y, moving);
            context.rng = sampler.stream();
            samples[count] = c;
            context.time = c.time;
            context.wavelength_u = c.wavelength;
            valid[count] = camera.generate_ray(c.film_x, c.film_y, c.lens_u, c.lens_v, rays[count]);
            rays[count].time = c.time;
            // A direction the projection does not cover traces nothing and is black.
            if (!valid[count]) rays[count].t_max = -1.0f;
            context.counters.primary = valid[count] ? 1 : 0;
            pixel_x[count] = x;
            pixel_y[count] = y;
            ++count;
          }
        }
        Rgb values[Intersector::kPacketSize];
        if (settings.packet_primary_rays) {
          intersector.intersect_packet(rays, count, hits, found);
          integrator.radiance_from_first_hits(rays, hits, found, valid, count, contexts, values);
        }
        for (int i = 0; i < count; ++i) {
          SampleContext& context = contexts[i];
          Rgb value(0.0f);
          if (valid[i]) value = settings.packet_primary_rays ? values[i] : integrator.radiance(rays[i], context);
          ++counts.camera_samples;
          // A non-finite sample would poison the pixel: count it and keep it out.
          if (is_finite(value))
            buffer.splat(pixel_x[i], pixel_y[i], samples[i].film_x, samples[i].film_y, value, 1.0f);
          else
            ++context.counters.nonfinite_samples;
          counts.rays += context.counters;
        }
      }
    }
  }
}

// Whitted's adaptive supersampling on the image-wide corner lattice (ContrastLattice).
void sample_adaptive_contrast(const Camera& camera, const Integrator& integrator, const RenderSettings& settings,
                              bool moving, const TileRegion& region, FilmTile& buffer, SampleCounts& counts) {
  const int x0 = region.x0, y0 = region.y0, x1 = region.x1, y1 = region.y1;
  const CameraSampleTracer tracer(camera, integrator, settings, moving, counts);
  ContrastLattice lattice(tracer, settings, x0, y0, x1, y1);
  for (int y = y0; y < y1; ++y)
    for (int x = x0; x < x1; ++x)
      lattice.pixel(x, y, [&](float fx, float fy, const Rgb& v, float w) { buffer.splat(x, y, fx, fy, v, w); });
}

// Variance-based: batches of samples until the pixel's error estimate (from the sample
// variance of its luminance) meets the criterion, or the sample cap is reached.
void sample_adaptive_variance(const Camera& camera, const Integrator& integrator, const RenderSettings& settings,
                              bool moving, const TileRegion& region, FilmTile& buffer, SampleCounts& counts) {
  const int x0 = region.x0, y0 = region.y0, x1 = region.x1, y1 = region.y1;
  const int width = settings.width, spp = settings.samples_per_pixel;
  const CameraSampleTracer tracer(camera, integrator, settings, moving, counts);
  const int batch = std::max(2, settings.variance_min_samples);
  const int cap = std::max(batch, spp);
  for (int y = y0; y < y1; ++y)
    for (int x = x0; x < x1; ++x) {
      const uint64_t pixel = uint64_t(y) * width + x;
      // Positions from the pixel's (0,2)-sequence: stratified at every sample count,
      // wherever the pixel stops.
      const uint64_t scramble = pixel_scramble(settings.seed, pixel);
      // Hero wavelengths likewise, from a scrambled radical inverse of the sample's index.
      const uint64_t wavelengths = wavelength_scramble(settings.seed, pixel);
      double sum = 0, sum2 = 0;
      int n = 0;
      const uint64_t rays_before = counts.rays.total();
      while (n < cap) {
        const int stop = std::min(cap, n + batch);
        for (; n < stop; ++n) {
          float dx, dy;
          sobol_02(uint32_t(n), scramble, dx, dy);
          Rgb v;
          const float wavelength_u =
              settings.stratified_wavelengths ? owen_scrambled_radical_inverse(uint32_t(n), wavelengths) : -1.0f;
          const bool finite = tracer.trace(pixel, uint64_t(n), float(x) + dx, float(y) + dy, v, wavelength_u);
          if (!finite) continue;
          buffer.splat(x, y, float(x) + dx, float(y) + dy, v, 1.0f);
          const double l = luminance(v);
          sum += l;
          sum2 += l * l;
        }
        const double mean = sum / n;
        const double variance = std::max(0.0, sum2 / n - mean * mean) * n / std::max(1, n - 1);
        const double rays_per_sample = double(counts.rays.total() - rays_before) / n;
        if (variance_converged(settings.variance_criterion, settings.variance_threshold, mean, variance, n,
                               rays_per_sample))
          break;
      }
    }
}

}  // namespace

Film render_image(const Scene& scene, const Intersector& intersector, const Integrator& integrator, const RenderSettings& settings, RenderStats& stats,
                  const ProgressCallback& progress, Film* sample_variance) {
  if (sample_variance)
    if (const std::string e = sample_variance_error(settings); !e.empty()) throw std::invalid_argument(e);
  const int tile = settings.tile_size > 0 ? settings.tile_size : 16;
  RgbFilm film(settings, sample_variance != nullptr);
  const int sx0 = film.sample_x0(), sy0 = film.sample_y0(), sx1 = film.sample_x1(), sy1 = film.sample_y1();
  const int tiles_x = (sx1 - sx0 + tile - 1) / tile, tiles_y = (sy1 - sy0 + tile - 1) / tile;
  film.expect_tiles(tiles_x * tiles_y);
  const Camera camera(scene.camera, settings.width, settings.height);
  const bool moving = scene.has_motion();
  std::atomic<uint64_t> samples_done{0};

  std::atomic<uint64_t> pixels_done{0}, rays_done{0};
  std::mutex counters_mutex;
  RayCounters totals;
  const auto start = std::chrono::steady_clock::now();
  const double cpu_start = process_cpu_seconds();
  {
    ProgressReporter reporter(progress, pixels_done, uint64_t(sx1 - sx0) * (sy1 - sy0), rays_done);
    tbb::parallel_for(0, tiles_x * tiles_y, [&](int tile_index) {
      enable_flush_denormals_on_this_thread();
      const int x0 = sx0 + (tile_index % tiles_x) * tile, y0 = sy0 + (tile_index / tiles_x) * tile;
      const int x1 = std::min(x0 + tile, sx1), y1 = std::min(y0 + tile, sy1);
      FilmTile buffer = film.tile(x0, y0, x1, y1);
      SampleCounts counts;
      const TileRegion region{x0, y0, x1, y1};
      switch (settings.pixel_sampling) {
        case PixelSampling::Uniform:
          sample_uniform(camera, intersector, integrator, settings, moving, region, buffer, counts);
          break;
        case PixelSampling::AdaptiveContrast:
          sample_adaptive_contrast(camera, integrator, settings, moving, region, buffer, counts);
          break;
        case PixelSampling::AdaptiveVariance:
          sample_adaptive_variance(camera, integrator, settings, moving, region, buffer, counts);
          break;
      }
      film.add_tile(tile_index, std::move(buffer));
      RayCounters& tile_counters = counts.rays;
      samples_done += counts.camera_samples;
      pixels_done += uint64_t(x1 - x0) * (y1 - y0);
      rays_done += tile_counters.total();
      std::lock_guard<std::mutex> lock(counters_mutex);
      totals += tile_counters;
    });
  }
  Film image = film.finish();
  if (sample_variance) *sample_variance = std::move(film.sample_variance());
  stats.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  stats.cpu_seconds = process_cpu_seconds() - cpu_start;
  stats.camera_samples = samples_done.load();
  stats.pixels_sampled = uint64_t(sx1 - sx0) * (sy1 - sy0);
  stats.rays = totals;
  return image;
}

std::string sample_variance_error(const RenderSettings& s) {
  if (s.filter != ReconstructionFilter::Box) return "a sample-variance image needs the box filter";
  if (s.pixel_sampling == PixelSampling::AdaptiveContrast)
    return "a sample-variance image needs uniform or adaptive-variance sampling (adaptive-contrast weights its samples "
           "by area)";
  return "";
}

NoiseSpread noise_spread(const Film& v) {
  NoiseSpread n;
  const size_t count = v.pixels().size();
  if (count == 0) return n;
  for (const Rgb& p : v.pixels()) {
    const double s2 = (double(p.x) + double(p.y) + double(p.z)) / 3.0;
    n.mean_variance += s2;
    n.mean_deviation += std::sqrt(s2);
  }
  n.mean_variance /= double(count);
  n.mean_deviation /= double(count);
  n.neyman_sample_ratio = n.mean_variance > 0 ? n.mean_deviation * n.mean_deviation / n.mean_variance : 1.0;
  // Each pixel's variance averaged over its 3 x 3 neighbourhood (clipped at the image's edges).
  const int w = v.width(), h = v.height();
  double pooled_variance = 0, pooled_deviation = 0;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      double sum = 0;
      int cells = 0;
      for (int j = std::max(0, y - 1); j <= std::min(h - 1, y + 1); ++j)
        for (int i = std::max(0, x - 1); i <= std::min(w - 1, x + 1); ++i) {
          const Rgb& p = v.pixels()[size_t(j) * size_t(w) + size_t(i)];
          sum += (double(p.x) + double(p.y) + double(p.z)) / 3.0;
          ++cells;
        }
      const double s2 = sum / double(cells);
      pooled_variance += s2;
      pooled_deviation += std::sqrt(s2);
    }
  pooled_variance /= double(count);
  pooled_deviation /= double(count);
  n.neyman_sample_ratio_pooled = pooled_variance > 0 ? pooled_deviation * pooled_deviation / pooled_variance : 1.0;
  return n;
}

}  // namespace durer
