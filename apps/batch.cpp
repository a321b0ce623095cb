#include "apps/batch.h"

#include <malloc.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <set>
#include <sstream>

#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "apps/progress_bar.h"
#include "apps/render_assembly.h"
#include "apps/scale_out.h"
#include "io/image_metadata.h"
#include "io/image_output.h"
#include "io/json_lines_log.h"
#include "io/scene_loader.h"
#include "renderer/embree/embree_intersector.h"
#include "renderer/sample_loop.h"
#include "renderer/threading.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace durer {
namespace {

// One image to render: a job, or one frame of a job's range.
struct Task {
  std::string name;   // the job's name, with the frame where there is one
  std::string scene;  // path as given, resolved against the manifest's folder
  std::optional<int> frame;
  int first_frame = 0, frame_count = 1;
  json job = json::object();  // the job's settings, defaults merged in
  std::vector<std::string> outputs;
  std::string error;  // set when the job could not even be read: it fails without rendering
  std::string hash;
};

enum class Status { Ok, Skipped, Failed };

struct Outcome {
  Status status = Status::Failed;
  std::string error;
  double seconds = 0;
  uint64_t rays = 0;
};

uint64_t fnv1a(const std::string& text, uint64_t h = 1469598103934665603ull) {
  for (unsigned char c : text) h = (h ^ c) * 1099511628211ull;
  return h;
}

double peak_rss_megabytes() {
  struct rusage usage;
  if (getrusage(RUSAGE_SELF, &usage) != 0) return 0;
  return double(usage.ru_maxrss) / 1024.0;  // Linux reports kilobytes
}

// The memory the process holds now (VmRSS), which shows what a job kept after it finished,
// where the peak shows only the worst moment so far. 0 where /proc is missing.
double resident_megabytes() {
  std::ifstream status("/proc/self/status");
  for (std::string line; std::getline(status, line);)
    if (line.rfind("VmRSS:", 0) == 0) return std::strtod(line.c_str() + 6, nullptr) / 1024.0;  // kB
  return 0;
}

// Hands the memory a finished scene freed back to the system before the next one loads:
// glibc keeps freed heap memory in its arenas (one per thread that allocated) for reuse, and
// the next scene's allocations reuse only part of it. Five glTF scenes at 64^2, smallest
// first, peaked at 591 MB without this and 568 MB with it (the largest alone: 532 MB).
void release_freed_memory() {
#ifdef __GLIBC__
  malloc_trim(0);
#endif
}

// A job's frame range: [first, last] or {"start", "end"}.
bool read_frames(const json& j, int& first, int& last) {
  if (j.is_array() && j.size() == 2 && j[0].is_number_integer() && j[1].is_number_integer()) {
    first = j[0].get<int>();
    last = j[1].get<int>();
  } else if (j.is_object() && j.contains("start") && j.contains("end") && j["start"].is_number_integer() &&
             j["end"].is_number_integer()) {
    first = j["start"].get<int>();
    last = j["end"].get<int>();
  } else {
    return false;
  }
  return last >= first && last - first < 1000000;
}

const std::set<std::string>& job_keys() {
  static const std::set<std::string> kKeys = {"name",   "scene",     "output", "width",  "height",
                                              "resolution", "spp",   "seed",   "max_depth", "min_contribution",
                                              "camera", "frames",    "orbit"};
  return kKeys;
}

// An output name may hold only {scene}, {job} and {frame} (with a format spec, {frame:04d}).
// fmt prints any other field in its own way ({nope} came out as a memory address, a new name
// every run), so that --resume never finds the file again.
void check_placeholders(const std::string& pattern) {
  for (size_t i = 0; i < pattern.size(); ++i) {
    if (pattern[i] != '{') continue;
    if (i + 1 < pattern.size() && pattern[i + 1] == '{') {  // "{{" is a literal brace
      ++i;
      continue;
    }
    const size_t end = pattern.find('}', i);
    const std::string field = pattern.substr(i + 1, end == std::string::npos ? std::string::npos : end - i - 1);
    const std::string name = field.substr(0, field.find_first_of(":!"));
    if (end == std::string::npos || field.find('{') != std::string::npos ||
        (name != "scene" && name != "job" && name != "frame"))
      throw std::invalid_argument(fmt::format(
          "output pattern '{}': unknown placeholder {{{}}} (use {{scene}}, {{job}} or {{frame}}, e.g. {{frame:04d}})",
          pattern, end == std::string::npos ? field : field.substr(0, field.find('{'))));
    i = end;
  }
}

std::string expand_output(const std::string& pattern, const std::string& scene_stem, const std::string& job,
                          std::optional<int> frame) {
  if (pattern.find('{') == std::string::npos) return pattern;
  check_placeholders(pattern);
  if (!frame && pattern.find("{frame") != std::string::npos)
    throw std::invalid_argument("output '" + pattern + "' uses {frame} but the job has no frames");
  try {
    return fmt::format(fmt::runtime(pattern), fmt::arg("frame", frame.value_or(0)), fmt::arg("scene", scene_stem),
                       fmt::arg("job", job));
  } catch (const fmt::format_error& e) {
    throw std::invalid_argument("output pattern '" + pattern + "': " + e.what());
  }
}

// The manifest's jobs as tasks, frames expanded, in manifest order.
std::vector<Task> read_manifest(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open the manifest");
  json root;
  try {
    root = json::parse(in);
  } catch (const json::exception& e) {
    throw std::runtime_error(path + ": " + e.what());
  }
  if (!root.is_object() || !root.contains("jobs") || !root["jobs"].is_array())
    throw std::runtime_error(path + ": a manifest is an object with an array \"jobs\"");
  const json defaults = root.value("defaults", json::object());
  if (!defaults.is_object()) throw std::runtime_error(path + ": \"defaults\" must be an object");
  const fs::path base = fs::path(path).parent_path();
  auto resolve = [&](const std::string& p) { return fs::path(p).is_absolute() ? p : (base / p).lexically_normal().string(); };

  std::vector<Task> tasks;
  const json& jobs = root["jobs"];
  for (size_t i = 0; i < jobs.size(); ++i) {
    Task task;
    task.name = "job " + std::to_string(i);
    try {
      if (!jobs[i].is_object()) throw std::invalid_argument("a job is an object");
      json job = defaults;
      for (const auto& [key, value] : jobs[i].items()) {
        if (key == "camera" && job.contains("camera") && job["camera"].is_object() && value.is_object())
          job["camera"].update(value);  // a job's camera keys refine the defaults' camera
        else
          job[key] = value;
      }
      for (const auto& [key, value] : job.items())
        if (!job_keys().count(key)) throw std::invalid_argument("unknown key '" + key + "'");
      if (job.contains("name")) {
        if (!job["name"].is_string()) throw std::invalid_argument("\"name\" must be a string");
        task.name = job["name"].get<std::string>();
      }
      if (!job.contains("scene") || !job["scene"].is_string()) throw std::invalid_argument("\"scene\" is missing");
      task.scene = resolve(job["scene"].get<std::string>());
      std::vector<std::string> patterns;
      if (job.contains("output") && job["output"].is_string()) {
        patterns.push_back(job["output"].get<std::string>());
      } else if (job.contains("output") && job["output"].is_array()) {
        for (const json& o : job["output"]) {
          if (!o.is_string()) throw std::invalid_argument("\"output\" must hold paths");
          patterns.push_back(o.get<std::string>());
        }
      }
      if (patterns.empty()) throw std::invalid_argument("\"output\" is missing");
      task.job = job;
      const std::string stem = fs::path(task.scene).stem().string();
      int first = 0, last = 0;
      const bool has_frames = job.contains("frames");
      if (has_frames && !read_frames(job["frames"], first, last))
        throw std::invalid_argument("\"frames\" must be [first, last] with first <= last");
      if (has_frames)
        for (const std::string& p : patterns)
          if (p.find("{frame") == std::string::npos)
            throw std::invalid_argument("output '" + p + "' needs {frame} (e.g. out_{frame:04d}.exr) for a frame range");
      for (int f = first; f <= last; ++f) {
        Task t = task;
        if (has_frames) {
          t.frame = f;
          t.first_frame = first;
          t.frame_count = last - first + 1;
          t.name = task.name + " frame " + std::to_string(f);
        }
        for (const std::string& p : patterns) t.outputs.push_back(resolve(expand_output(p, stem, task.name, t.frame)));
        tasks.push_back(std::move(t));
      }
    } catch (const std::exception& e) {
      task.error = e.what();
      tasks.push_back(std::move(task));
    }
  }
  return tasks;
}

// Positive integer job keys into the settings.
void apply_job_settings(const json& job, RenderSettings& s) {
  auto integer = [&](const char* key, int& field, int minimum) {
    if (!job.contains(key)) return;
    if (!job[key].is_number_integer() || job[key].get<int64_t>() < minimum || job[key].get<int64_t>() > 1 << 30)
      throw std::invalid_argument(fmt::format("\"{}\" must be an integer >= {}", key, minimum));
    field = job[key].get<int>();
  };
  if (job.contains("resolution")) {
    const json& r = job["resolution"];
    if (!r.is_array() || r.size() != 2 || !r[0].is_number_integer() || !r[1].is_number_integer() ||
        r[0].get<int64_t>() <= 0 || r[1].get<int64_t>() <= 0 || r[0].get<int64_t>() > 1 << 16 ||
        r[1].get<int64_t>() > 1 << 16)
      throw std::invalid_argument("\"resolution\" must be [width, height], positive");
    s.width = r[0].get<int>();
    s.height = r[1].get<int>();
  }
  integer("width", s.width, 1);
  integer("height", s.height, 1);
  integer("spp", s.samples_per_pixel, 1);
  integer("max_depth", s.max_depth, 0);
  if (job.contains("seed")) {
    if (!job["seed"].is_number_unsigned()) throw std::invalid_argument("\"seed\" must be a non-negative integer");
    s.seed = job["seed"].get<uint64_t>();
  }
  if (job.contains("min_contribution")) {
    if (!job["min_contribution"].is_number() || job["min_contribution"].get<double>() < 0)
      throw std::invalid_argument("\"min_contribution\" must be a non-negative number");
    s.min_contribution = job["min_contribution"].get<float>();
  }
  // The rules every source shares (renderer/render_settings.h): "max_depth: must be in ...".
  validate_render_settings(s);
}

Vec3 vec3_of(const json& j, const char* key) {
  const json& v = j[key];
  if (!v.is_array() || v.size() != 3 || !v[0].is_number() || !v[1].is_number() || !v[2].is_number())
    throw std::invalid_argument(fmt::format("camera \"{}\" must be [x, y, z]", key));
  return {v[0].get<float>(), v[1].get<float>(), v[2].get<float>()};
}

// A job's camera position, given in the scene file's coordinates, in the scene's frame
// (Scene::file_origin).
Vec3 point_of(const json& j, const char* key, const Scene& scene) {
  vec3_of(j, key);  // the same checks
  const json& v = j[key];
  return scene.from_file(v[0].get<double>(), v[1].get<double>(), v[2].get<double>());
}

// Rodrigues' rotation of v about the unit axis k by `radians`.
Vec3 rotate(const Vec3& v, const Vec3& k, float radians) {
  const float c = std::cos(radians), s = std::sin(radians);
  return v * c + cross(k, v) * s + k * (dot(k, v) * (1 - c));
}

CameraDesc task_camera(const Task& task, CameraDesc camera, const Scene& scene) {
  const json& job = task.job;
  if (job.contains("camera")) {
    const json& c = job["camera"];
    if (!c.is_object()) throw std::invalid_argument("\"camera\" must be an object");
    for (const auto& [key, value] : c.items()) {
      if (key == "from") camera.from = point_of(c, "from", scene);
      else if (key == "at") camera.at = point_of(c, "at", scene);
      else if (key == "up") camera.up = vec3_of(c, "up");
      else if (key == "fov") {
        if (!value.is_number() || !(value.get<double>() > 0 && value.get<double>() < 180))
          throw std::invalid_argument("camera \"fov\" must be in (0, 180)");
        camera.fov_degrees = value.get<float>();
      } else {
        throw std::invalid_argument("unknown camera key '" + key + "' (from, at, up, fov)");
      }
    }
  }
  if (job.contains("orbit")) {
    const json& o = job["orbit"];
    if (!o.is_object()) throw std::invalid_argument("\"orbit\" must be an object like {\"degrees\": 360}");
    const double degrees = o.value("degrees", 360.0);
    // Frames share the turn evenly, so that 360 degrees loops without a repeated frame.
    const int step = task.frame ? *task.frame - task.first_frame : 0;
    const float angle = float(degrees * M_PI / 180.0 * step / std::max(task.frame_count, 1));
    const Vec3 axis = normalize(camera.up);
    camera.from = camera.at + rotate(camera.from - camera.at, axis, angle);
  }
  return camera;
}

// What determines a job's images, in canonical form: the scene file's contents (what it
// includes is checked through durer:inputs), the job's keys (JSON objects keep their keys
// sorted), the command line's settings as SettingOverrides::canonical writes them (not as
// typed: option order, --opt=v and ./paths do not matter), the frame and where the outputs go.
std::string task_hash(const Task& task, const std::string& scene_hash, const BatchHooks& hooks) {
  std::string text = "durer " + hooks.version + "\nscene " + scene_hash + "\njob " + task.job.dump() + "\nframe " +
                     (task.frame ? std::to_string(*task.frame) : "-") + "\nsettings " + hooks.overrides_fingerprint +
                     "\nhalf " + (hooks.half_float ? "1" : "0");
  for (const std::string& o : task.outputs) text += "\noutput " + fs::absolute(o).lexically_normal().string();
  return fmt::format("{:016x}", fnv1a(text));
}

// Up to date: every output is there, decodes to its last pixel, was made by this job's hash,
// and the files its scene was read from have not changed since.
bool already_rendered(const Task& task) {
  for (const std::string& o : task.outputs) {
    if (!fs::exists(o)) return false;
    const auto stored = read_image_attribute(o, "durer:job_hash");
    if (!stored || *stored != task.hash) return false;
    const auto inputs = read_image_attribute(o, "durer:inputs");
    if (!inputs || !input_files_unchanged(*inputs)) return false;
    if (!image_decodes_completely(o)) return false;
  }
  return !task.outputs.empty();
}

// One status line for the whole batch: the job in progress, its progress, and the batch's
// share done with its time left. Drawn only on a terminal; finished jobs are printed as lines.
class BatchProgress {
 public:
  explicit BatchProgress(double total_work)
      : total_work_(std::max(total_work, 1.0)), start_(std::chrono::steady_clock::now()),
        enabled_(isatty(STDERR_FILENO) == 1) {}

  void begin(int index, int count, const std::string& label, double work) {
    index_ = index;
    count_ = count;
    label_ = label;
    work_ = work;
  }
  void update(double fraction) {
    if (!enabled_) return;
    const double done = (done_work_ + fraction * work_) / total_work_;
    const double elapsed = seconds();
    const double eta = done > 0 ? elapsed * (1 - done) / done : NAN;
    constexpr int kWidth = 20;
    std::string bar(size_t(std::clamp(fraction, 0.0, 1.0) * kWidth + 0.5), '=');
    bar.resize(kWidth, ' ');
    fmt::print(stderr, "\r\033[K[{}/{}] {} [{}] {:3.0f}%  | batch {:3.0f}%, ETA {}", index_ + 1, count_, label_, bar,
               100 * fraction, 100 * done, format_duration(eta));
    std::fflush(stderr);
  }
  void end(double work) { done_work_ += work; }
  void line(const std::string& text) {
    if (enabled_) fmt::print(stderr, "\r\033[K");
    fmt::print(stderr, "{}\n", text);
    std::fflush(stderr);
  }
  double seconds() const { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count(); }

 private:
  double total_work_, done_work_ = 0, work_ = 0;
  std::chrono::steady_clock::time_point start_;
  bool enabled_;
  int index_ = 0, count_ = 0;
  std::string label_;
};

// Which shard of which scheduler's task this process is, for every log line (set once by
// run_batch): the lines of all the array's tasks can then be put in one file.
struct LogShard {
  std::string shard, task, restart;
};
LogShard& log_shard() {
  static LogShard s;
  return s;
}

void log_task(JsonLinesLog* log, const Task& task, const Outcome& outcome) {
  if (!log) return;
  json line;
  if (!log_shard().task.empty()) line["task"] = log_shard().task;
  if (!log_shard().shard.empty()) line["shard"] = log_shard().shard;
  if (!log_shard().restart.empty()) line["restart"] = log_shard().restart;
  line["job"] = task.name;
  line["scene"] = task.scene;
  line["frame"] = task.frame ? json(*task.frame) : json(nullptr);
  line["status"] = outcome.status == Status::Ok ? "ok" : (outcome.status == Status::Skipped ? "skipped" : "failed");
  if (!outcome.error.empty()) line["error"] = outcome.error;
  line["wall_s"] = std::round(outcome.seconds * 1000) / 1000;
  line["rays"] = outcome.rays;
  line["peak_rss_mb"] = std::round(peak_rss_megabytes() * 10) / 10;
  line["rss_mb"] = std::round(resident_megabytes() * 10) / 10;
  line["output"] = task.outputs.empty() ? json(nullptr) : json(task.outputs.front());
  line["outputs"] = task.outputs;
  line["job_hash"] = task.hash;
  log->append(line);
}

// Renders one task on a loaded scene whose BVH is built; throws on failure.
uint64_t render_task(const Task& task, Scene& scene, const RenderSettings& scene_settings, const CameraDesc& scene_camera,
                     const Intersector& intersector, const BatchHooks& hooks, BatchProgress& progress,
                     const std::string& scene_hash, const std::string& inputs, int threads) {
  RenderSettings settings = scene_settings;
  apply_job_settings(task.job, settings);
  if (hooks.apply_overrides) hooks.apply_overrides(settings);
  scene.settings = settings;
  scene.camera = task_camera(task, scene_camera, scene);
  for (const std::string& out : task.outputs) {
    const fs::path folder = fs::path(out).has_parent_path() ? fs::path(out).parent_path() : fs::path(".");
    if (!fs::is_directory(folder)) throw std::runtime_error(out + ": folder " + folder.string() + " does not exist");
    if (fs::is_directory(out)) throw std::runtime_error(out + ": is a folder");
    if (!is_linear_format(out)) check_display_transform();
  }
  RenderProvenance provenance;
  provenance.scene = task.scene;
  provenance.scene_hash = scene_hash;
  provenance.job = task.name;
  provenance.job_hash = task.hash;
  if (task.frame) provenance.frame = std::to_string(*task.frame);
  provenance.inputs = inputs;
  provenance.threads = threads;
  const Render render =
      render_scene(scene, intersector, provenance, [&progress](double f, uint64_t, double) { progress.update(f); });
  const Film& film = render.image;
  const ImageMetadata& meta = render.metadata;
  const RenderStats& stats = render.stats;
  for (const std::string& out : task.outputs) write_image(out, film, meta, {hooks.half_float, "", ""});
  return stats.rays.total();
}

int run_tasks(std::vector<Task>& tasks, const BatchHooks& hooks, bool resume, JsonLinesLog* log) {
  RenderSettings probe;
  if (hooks.apply_overrides) hooks.apply_overrides(probe);
  TracingThreads threads(probe.threads);

  // Hashes, duplicate outputs and --resume, before any scene is loaded.
  std::map<std::string, std::string> scene_hashes;
  std::set<std::string> claimed;
  std::vector<Outcome> outcomes(tasks.size());
  std::vector<bool> pending(tasks.size(), false);
  for (size_t i = 0; i < tasks.size(); ++i) {
    Task& t = tasks[i];
    if (!t.error.empty()) continue;
    if (!scene_hashes.count(t.scene)) scene_hashes[t.scene] = scene_file_hash(t.scene);
    t.hash = task_hash(t, scene_hashes[t.scene], hooks);
    for (const std::string& o : t.outputs)
      if (!claimed.insert(fs::absolute(o).lexically_normal().string()).second)
        t.error = "output " + o + " is also written by an earlier job";
    if (!t.error.empty()) continue;
    if (resume && already_rendered(t)) {
      outcomes[i].status = Status::Skipped;
      continue;
    }
    pending[i] = true;
  }

  double total_work = 0;
  for (size_t i = 0; i < tasks.size(); ++i)
    if (pending[i]) {
      RenderSettings s;
      try {
        apply_job_settings(tasks[i].job, s);
      } catch (const std::exception&) {
      }
      total_work += double(s.width) * s.height * s.samples_per_pixel;
    }
  BatchProgress progress(total_work);
  const int count = int(tasks.size());
  auto report = [&](size_t i) {
    const Task& t = tasks[i];
    const Outcome& o = outcomes[i];
    if (o.status == Status::Ok)
      progress.line(fmt::format("durer: [{}/{}] ok       {} -> {} ({})", i + 1, count, t.name, fmt::join(t.outputs, ", "),
                                format_duration(o.seconds)));
    else if (o.status == Status::Skipped)
      progress.line(fmt::format("durer: [{}/{}] skipped  {} (up to date: {})", i + 1, count, t.name,
                                fmt::join(t.outputs, ", ")));
    else
      progress.line(fmt::format("durer: [{}/{}] FAILED   {}: {}", i + 1, count, t.name, o.error));
    // A line that cannot be written stays pending in the log and goes in with the next one.
    try {
      log_task(log, t, o);
    } catch (const std::exception& e) {
      progress.line(fmt::format("durer: error: {}", e.what()));
    }
  };

  // Failures known before rendering, and skips, are reported first.
  for (size_t i = 0; i < tasks.size(); ++i) {
    if (!tasks[i].error.empty()) outcomes[i] = {Status::Failed, tasks[i].error, 0, 0};
    if (!pending[i]) report(i);
  }

  // Scenes in the order they first appear; each loaded, and its BVH built, once.
  std::vector<std::string> scene_order;
  for (size_t i = 0; i < tasks.size(); ++i)
    if (pending[i] && std::find(scene_order.begin(), scene_order.end(), tasks[i].scene) == scene_order.end())
      scene_order.push_back(tasks[i].scene);
  for (const std::string& scene_path : scene_order) {
    std::vector<size_t> group;
    for (size_t i = 0; i < tasks.size(); ++i)
      if (pending[i] && tasks[i].scene == scene_path) group.push_back(i);
    const auto load_start = std::chrono::steady_clock::now();
    std::unique_ptr<Scene> scene;
    std::unique_ptr<Intersector> intersector;
    std::string load_error;
    try {
      scene = std::make_unique<Scene>(load_scene(scene_path, hooks.load_options));
      intersector = hooks.make_intersector ? hooks.make_intersector(*scene) : make_backend(*scene, BackendChoice{});
    } catch (const std::exception& e) {
      load_error = e.what();
    }
    const double load_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - load_start).count();
    const RenderSettings scene_settings = scene ? scene->settings : RenderSettings{};
    // The scene's files and their hashes, once for all its jobs (durer:inputs).
    const std::string inputs = scene ? input_files_record(scene->input_files) : std::string();
    const CameraDesc scene_camera = scene ? scene->camera : CameraDesc{};
    for (size_t k = 0; k < group.size(); ++k) {
      const size_t i = group[k];
      Task& t = tasks[i];
      Outcome& o = outcomes[i];
      RenderSettings s;
      try {
        apply_job_settings(t.job, s);
      } catch (const std::exception&) {
      }
      const double work = double(s.width) * s.height * s.samples_per_pixel;
      progress.begin(int(i), count, t.name, work);
      const auto start = std::chrono::steady_clock::now();
      if (!load_error.empty()) {
        o = {Status::Failed, load_error, 0, 0};
      } else {
        try {
          o.rays = render_task(t, *scene, scene_settings, scene_camera, *intersector, hooks, progress,
                               scene_hashes[t.scene], inputs, threads.thread_count());
          o.status = Status::Ok;
        } catch (const std::exception& e) {
          o = {Status::Failed, e.what(), 0, 0};
        }
      }
      // The first job of a scene carries its load and BVH build time.
      o.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() +
                  (k == 0 ? load_seconds : 0);
      progress.end(work);
      report(i);
    }
    intersector.reset();
    scene.reset();
    release_freed_memory();
  }

  int ok = 0, skipped = 0, failed = 0;
  for (const Outcome& o : outcomes) {
    ok += o.status == Status::Ok;
    skipped += o.status == Status::Skipped;
    failed += o.status == Status::Failed;
  }
  progress.line(fmt::format("durer: batch: {} ok, {} skipped, {} failed, in {}", ok, skipped, failed,
                            format_duration(progress.seconds())));
  if (failed > 0) {
    for (size_t i = 0; i < tasks.size(); ++i)
      if (outcomes[i].status == Status::Failed)
        progress.line(fmt::format("  failed: {}: {}", tasks[i].name, outcomes[i].error));
  }
  const size_t unlogged = log ? log->unwritten_records() : 0;
  if (unlogged > 0) progress.line(fmt::format("  the log {} lacks the last {} lines", log->path(), unlogged));
  return failed > 0 || unlogged > 0 ? 1 : 0;
}

// A task's estimated cost for --shard auto: its pixels times samples (the job's keys and the
// command line's, on the defaults where neither says; the scene file's own "render" block is
// not read, so that no scene is loaded to split the batch).
double estimated_cost(const Task& task, const BatchHooks& hooks) {
  if (!task.error.empty()) return 0;
  RenderSettings s;
  try {
    apply_job_settings(task.job, s);
    if (hooks.apply_overrides) hooks.apply_overrides(s);
  } catch (const std::exception&) {
    return 0;
  }
  const double pixels = s.crop.active() ? double(s.crop.width) * s.crop.height : double(s.width) * s.height;
  return pixels * s.samples_per_pixel;
}

// Each task's cost: its wall_s in a previous run's log where it rendered ("ok"), else its
// estimate scaled to seconds by the logged tasks' ratio of seconds to estimate.
std::vector<double> task_costs(const std::vector<Task>& tasks, const BatchHooks& hooks, const std::string& log_path) {
  std::vector<double> costs;
  for (const Task& t : tasks) costs.push_back(estimated_cost(t, hooks));
  if (log_path.empty()) return costs;
  std::ifstream in(log_path);
  if (!in) throw std::runtime_error(log_path + ": cannot open the --shard-costs log");
  std::map<std::string, double> seconds;
  for (std::string text; std::getline(in, text);) {
    const json line = json::parse(text, nullptr, false);
    if (!line.is_object() || line.value("status", "") != "ok" || !line.contains("job") || !line["job"].is_string() ||
        !line.contains("wall_s") || !line["wall_s"].is_number())
      continue;
    seconds[line["job"].get<std::string>()] = line["wall_s"].get<double>();
  }
  double logged_seconds = 0, logged_estimate = 0;
  for (size_t i = 0; i < tasks.size(); ++i)
    if (const auto it = seconds.find(tasks[i].name); it != seconds.end()) {
      logged_seconds += it->second;
      logged_estimate += costs[i];
    }
  const double per_unit = logged_estimate > 0 ? logged_seconds / logged_estimate : 1.0;
  for (size_t i = 0; i < tasks.size(); ++i) {
    const auto it = seconds.find(tasks[i].name);
    costs[i] = it != seconds.end() ? it->second : costs[i] * per_unit;
  }
  return costs;
}

}  // namespace

CLI::App* add_batch_command(CLI::App& app, BatchArguments& arguments) {
  CLI::App* batch = app.add_subcommand(
      "batch",
      "Render the jobs of a manifest (JSON: {\"defaults\": {...}, \"jobs\": [{\"scene\", \"output\", \"frames\", "
      "\"camera\", \"resolution\", \"spp\", ...}]}); each scene is loaded once for all its jobs");
  batch->add_option("manifest", arguments.manifest, "Manifest file (.json)")->required();
  batch->add_flag("--resume", arguments.resume,
                  "Skip jobs whose outputs exist with the same job hash (durer:job_hash in the image metadata)");
  batch->add_option("--log", arguments.log_path,
                    "Append one JSON line per job: status, wall time, rays, peak memory, output");
  batch->add_option("--shard", arguments.shard,
                    "I/N: render only the jobs (frames count as jobs) whose index i has i % N == I, 0 <= I < N. "
                    "auto: this Slurm array task's share (SLURM_ARRAY_TASK_ID of SLURM_ARRAY_TASK_COUNT); auto/N: "
                    "of N tasks (Slurm's, or Kubernetes' JOB_COMPLETION_INDEX). auto splits the jobs into runs of "
                    "consecutive jobs of about equal cost (pixels x samples, or --shard-costs), not by index")
      // Checked while the command line is parsed, so that a malformed shard is bad usage (exit 2).
      ->check(CLI::Validator(
          [](std::string& text) {
            if (text == "auto") return std::string();
            try {
              if (text.rfind("auto/", 0) == 0) {
                int count = 0, index = 0;
                try {
                  parse_index_of_count("0" + text.substr(4), index, count);
                } catch (const std::invalid_argument&) {
                  throw std::invalid_argument(fmt::format("'{}' is not auto/N with N >= 1", text));
                }
              } else {
                int index = 0, count = 1;
                parse_index_of_count(text, index, count);
              }
            } catch (const std::invalid_argument& e) {
              return std::string(e.what()) + " (" + kShardUsage + ")";
            }
            return std::string();
          },
          "I/N|auto|auto/N"));
  batch->add_option("--shard-costs", arguments.shard_costs,
                    "With --shard auto: a previous run's --log; each job's wall_s there is its cost (others are "
                    "estimated from pixels x samples, scaled alike). Not the log this run appends to: every task "
                    "must split the jobs alike")
      ->check(CLI::ExistingFile);
  return batch;
}

int run_batch(const BatchArguments& arguments, const BatchHooks& hooks) {
  ShardSlot slot;
  if (!arguments.shard.empty()) slot = shard_slot(arguments.shard, [](const char* name) { return std::getenv(name); });
  if (!arguments.shard_costs.empty() && !slot.balanced)
    throw UsageError(std::string("--shard-costs: needs --shard auto or auto/N (") + kShardUsage + ")");
  if (!arguments.shard_costs.empty() && !arguments.log_path.empty() && fs::exists(arguments.log_path) &&
      fs::equivalent(arguments.shard_costs, arguments.log_path))
    throw UsageError("--shard-costs " + arguments.shard_costs +
                     ": is this run's --log; tasks that start later would read more lines and split the jobs "
                     "otherwise (give a copy of a finished run's log)");
  const int shard_index = slot.index, shard_count = slot.count;
  std::vector<Task> all = read_manifest(arguments.manifest);
  std::vector<int> shard_of(all.size(), 0);
  if (slot.balanced) {
    shard_of = balance_shards(task_costs(all, hooks, arguments.shard_costs), shard_count);
  } else {
    for (size_t i = 0; i < all.size(); ++i) shard_of[i] = int(i % size_t(shard_count));
  }
  std::vector<Task> tasks;
  for (size_t i = 0; i < all.size(); ++i)
    if (shard_of[i] == shard_index) tasks.push_back(std::move(all[i]));
  if (!arguments.shard.empty()) {
    log_shard().shard = fmt::format("{}/{}", shard_index, shard_count);
    log_shard().task = slot.task;
    if (const char* restart = std::getenv("SLURM_RESTART_COUNT")) log_shard().restart = restart;
  }
  std::unique_ptr<JsonLinesLog> log;
  if (!arguments.log_path.empty()) log = std::make_unique<JsonLinesLog>(arguments.log_path);
  if (tasks.empty()) {
    fmt::print(stderr, "durer: batch: no jobs{}\n", shard_count > 1 ? " in this shard" : "");
    return 0;
  }
  return run_tasks(tasks, hooks, arguments.resume, log.get());
}

int render_scenes(const std::vector<std::string>& scenes, const std::vector<std::string>& outputs_in,
                  const BatchHooks& hooks) {
  std::vector<std::string> patterns = outputs_in;
  if (patterns.empty()) patterns = {"{scene}.exr", "{scene}.png"};
  for (const std::string& p : patterns)
    if (p.find("{scene}") == std::string::npos)
      throw std::invalid_argument("with several scenes, each -o needs {scene} in its name (e.g. out/{scene}.exr)");
  std::vector<Task> tasks;
  for (const std::string& scene : scenes) {
    Task t;
    t.scene = scene;
    t.name = fs::path(scene).filename().string();
    t.job = {{"scene", scene}};
    try {
      for (const std::string& p : patterns)
        t.outputs.push_back(expand_output(p, fs::path(scene).stem().string(), t.name, std::nullopt));
    } catch (const std::exception& e) {
      t.error = e.what();
    }
    tasks.push_back(std::move(t));
  }
  return run_tasks(tasks, hooks, false, nullptr);
}

}  // namespace durer
