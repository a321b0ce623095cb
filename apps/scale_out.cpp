#include "apps/scale_out.h"

#include <algorithm>
#include <cstdint>
#include <limits>
#include <stdexcept>

#include <fmt/format.h>

namespace durer {
namespace {

// A non-negative decimal integer below 2^31, the whole of `text`; false otherwise.
bool parse_count(const std::string& text, int& out) {
  if (text.empty() || text.size() > 10) return false;
  int64_t v = 0;
  for (char c : text) {
    if (c < '0' || c > '9') return false;
    v = v * 10 + (c - '0');
  }
  if (v > std::numeric_limits<int>::max()) return false;
  out = int(v);
  return true;
}

}  // namespace

void parse_index_of_count(const std::string& text, int& index, int& count) {
  const size_t slash = text.find('/');
  if (slash == std::string::npos || !parse_count(text.substr(0, slash), index) ||
      !parse_count(text.substr(slash + 1), count))
    throw std::invalid_argument(fmt::format("'{}' is not I/N, e.g. 0/4", text));
  if (count < 1 || index >= count) throw std::invalid_argument(fmt::format("'{}' needs 0 <= I < N", text));
}

ShardSlot shard_slot(const std::string& spec, const std::function<const char*(const char*)>& getenv) {
  ShardSlot slot;
  auto fail = [](const std::string& why) { return UsageError(fmt::format("--shard: {} ({})", why, kShardUsage)); };
  if (spec != "auto" && spec.rfind("auto/", 0) != 0) {
    try {
      parse_index_of_count(spec, slot.index, slot.count);
    } catch (const std::invalid_argument& e) {
      throw fail(e.what());
    }
    return slot;
  }
  slot.balanced = true;
  int given_count = 0;
  if (spec != "auto" && (!parse_count(spec.substr(5), given_count) || given_count < 1))
    throw fail(fmt::format("'{}' is not auto or auto/N with N >= 1", spec));
  // An environment variable that must hold a non-negative integer; nullopt-like -1 if unset.
  auto variable = [&](const char* name) {
    const char* value = getenv(name);
    if (!value) return -1;
    int v = 0;
    if (!parse_count(value, v)) throw fail(fmt::format("{}='{}' is not a non-negative integer", name, value));
    return v;
  };
  const int slurm_id = variable("SLURM_ARRAY_TASK_ID");
  if (slurm_id >= 0) {
    const int slurm_count = variable("SLURM_ARRAY_TASK_COUNT");
    const int min = std::max(0, variable("SLURM_ARRAY_TASK_MIN"));
    const int step = variable("SLURM_ARRAY_TASK_STEP");
    if (slurm_count < 0 && given_count == 0)
      throw fail("SLURM_ARRAY_TASK_ID is set but not SLURM_ARRAY_TASK_COUNT");
    if (slurm_count >= 0 && given_count > 0 && slurm_count != given_count)
      throw fail(fmt::format("the array has SLURM_ARRAY_TASK_COUNT={} tasks, not {}", slurm_count, given_count));
    slot.count = given_count > 0 ? given_count : slurm_count;
    const int stride = step > 0 ? step : 1;
    if (slurm_id < min || (slurm_id - min) % stride != 0)
      throw fail(fmt::format("SLURM_ARRAY_TASK_ID={} is not in the array {}-...:{}", slurm_id, min, stride));
    slot.index = (slurm_id - min) / stride;
    if (slot.count < 1 || slot.index >= slot.count)
      throw fail(fmt::format("SLURM_ARRAY_TASK_ID={} is task {} of an array of {} (SLURM_ARRAY_TASK_COUNT); use "
                             "--array=0-{} or a range with a step",
                             slurm_id, slot.index, slot.count, std::max(0, slot.count - 1)));
    const char* job = getenv("SLURM_ARRAY_JOB_ID");
    slot.task = job && *job ? fmt::format("{}_{}", job, slurm_id) : std::to_string(slurm_id);
    return slot;
  }
  const int k8s_index = variable("JOB_COMPLETION_INDEX");
  if (k8s_index >= 0) {
    if (given_count == 0) throw fail("JOB_COMPLETION_INDEX is set but the count is not: use --shard auto/N");
    if (k8s_index >= given_count)
      throw fail(fmt::format("JOB_COMPLETION_INDEX={} needs to be below N={}", k8s_index, given_count));
    slot.index = k8s_index;
    slot.count = given_count;
    slot.task = fmt::format("index {}", k8s_index);
    return slot;
  }
  throw fail(
      "auto needs SLURM_ARRAY_TASK_ID and SLURM_ARRAY_TASK_COUNT (a Slurm job array), or JOB_COMPLETION_INDEX with "
      "auto/N; neither is set");
}

std::vector<int> balance_shards(const std::vector<double>& costs, int count) {
  const size_t n = costs.size();
  std::vector<int> shard(n, 0);
  if (n == 0 || count <= 1) return shard;
  double largest = 0, total = 0;
  for (double c : costs) {
    largest = std::max(largest, std::max(0.0, c));
    total += std::max(0.0, c);
  }
  // How many consecutive runs, none costing more than `limit`, the tasks take at least.
  auto runs_needed = [&](double limit) {
    int runs = 1;
    double load = 0;
    for (double c : costs) {
      c = std::max(0.0, c);
      if (load > 0 && load + c > limit) {
        ++runs;
        load = 0;
      }
      load += c;
    }
    return runs;
  };
  // The least limit that `count` runs meet, by bisection between the largest task (no split
  // does better) and the whole (one run).
  double lo = largest, hi = std::max(total, largest);
  if (runs_needed(lo) <= count) hi = lo;
  for (int i = 0; i < 200 && hi - lo > 1e-12 * hi; ++i) {
    const double mid = lo + (hi - lo) / 2;
    if (runs_needed(mid) <= count)
      hi = mid;
    else
      lo = mid;
  }
  // The runs at that limit, closing a run early once there are only as many tasks left as
  // shards, so that no shard stays empty (each of those tasks alone is within the limit).
  int current = 0;
  double load = 0;
  bool empty = true;
  for (size_t i = 0; i < n; ++i) {
    const double c = std::max(0.0, costs[i]);
    const size_t tasks_left = n - i;
    const size_t shards_after = size_t(count - current - 1);
    if (!empty && current + 1 < count && (load + c > hi || tasks_left <= shards_after)) {
      ++current;
      load = 0;
    }
    shard[i] = current;
    load += c;
    empty = false;
  }
  return shard;
}

std::vector<PixelWindow> tile_windows(int width, int height, int count) {
  if (count < 1 || width < 1 || height < 1 || int64_t(width) * height < count)
    throw std::invalid_argument(fmt::format("--tile: a {}x{} image has too few pixels for {} tiles", width, height, count));
  int best_columns = 0, best_rows = 0;
  double best_edge = 0;
  for (int columns = 1; columns <= count; ++columns) {
    if (count % columns != 0) continue;
    const int rows = count / columns;
    if (columns > width || rows > height) continue;
    const double edge = double(width) / columns + double(height) / rows;
    if (best_columns == 0 || edge < best_edge) {
      best_columns = columns;
      best_rows = rows;
      best_edge = edge;
    }
  }
  if (best_columns == 0)
    throw std::invalid_argument(
        fmt::format("--tile: {} tiles make no grid of whole pixels on a {}x{} image", count, width, height));
  // Cuts at j/k of the side, moved to a multiple of 16 where the parts are at least 32 long.
  auto cuts = [](int length, int parts) {
    std::vector<int> c(size_t(parts) + 1);
    for (int j = 0; j <= parts; ++j) {
      const int exact = int(int64_t(j) * length / parts);
      c[size_t(j)] = (length / parts >= 32 && j > 0 && j < parts) ? (exact + 8) / 16 * 16 : exact;
    }
    return c;
  };
  const std::vector<int> xs = cuts(width, best_columns), ys = cuts(height, best_rows);
  std::vector<PixelWindow> windows;
  for (int r = 0; r < best_rows; ++r)
    for (int c = 0; c < best_columns; ++c)
      windows.push_back(PixelWindow{xs[size_t(c)], ys[size_t(r)], xs[size_t(c) + 1] - xs[size_t(c)],
                                    ys[size_t(r) + 1] - ys[size_t(r)]});
  return windows;
}

}  // namespace durer
