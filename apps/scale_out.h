// Rendering past one machine: which share of a batch a scheduler's task renders (`durer batch
// --shard`), and how one frame is cut into tiles for several machines (`durer render --tile`,
// `durer merge`). Pure arithmetic on the command line's and the environment's values: every
// task of an array computes the same split from the same inputs, without talking to the others.
#pragma once

#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

namespace durer {

// A value of --shard or --tile (or what the scheduler's environment says) that cannot be used:
// bad usage, exit 2, with the option's usage line in the message.
class UsageError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

inline constexpr const char* kShardUsage = "usage: durer batch MANIFEST --shard I/N|auto|auto/N";
inline constexpr const char* kTileUsage = "usage: durer render SCENE --tile I/N -o TILE.exr";

// "I/N" with 0 <= I < N: throws std::invalid_argument "'TEXT' is not I/N, e.g. 0/4" or
// "'TEXT' needs 0 <= I < N".
void parse_index_of_count(const std::string& text, int& index, int& count);

// Which shard this process renders, and where that came from.
struct ShardSlot {
  int index = 0, count = 1;
  bool balanced = false;  // by estimated cost (auto) rather than index modulo count (I/N)
  std::string task;       // the scheduler's name of this task ("1234_3", "k8s 3"); empty: none
};

// The shard that `--shard SPEC` names, SPEC being "I/N" (index modulo N), "auto" (Slurm's
// SLURM_ARRAY_TASK_ID and SLURM_ARRAY_TASK_COUNT, with SLURM_ARRAY_TASK_MIN and
// SLURM_ARRAY_TASK_STEP for an array that does not start at 0 or steps) or "auto/N" (N tasks:
// Slurm's array task id, else Kubernetes Indexed Jobs' JOB_COMPLETION_INDEX). `getenv` reads
// the environment (std::getenv in the command; a map in tests). Throws std::invalid_argument
// naming the variable for a missing or malformed one, or an index out of range.
ShardSlot shard_slot(const std::string& spec, const std::function<const char*(const char*)>& getenv);

// Splits tasks with these estimated costs (in manifest order) into `count` shards: consecutive
// runs of tasks (so that a shard loads each of its scenes once, as the tasks of one scene lie
// together), chosen to make the most expensive shard as cheap as it can be, and with every shard
// given at least one task while there are tasks enough. Returns the shard of each task.
// Deterministic: the same costs give the same split on every machine.
std::vector<int> balance_shards(const std::vector<double>& costs, int count);

// A rectangle of pixels of a width x height image: [x, x + width) x [y, y + height).
struct PixelWindow {
  int x = 0, y = 0, width = 0, height = 0;
  bool operator==(const PixelWindow& o) const {
    return x == o.x && y == o.y && width == o.width && height == o.height;
  }
};

// The `count` tiles of a width x height image, in order (rows of columns, from the top left):
// a grid of columns x rows = count chosen for the shortest tile edges (the least work a wide
// filter's margin repeats), cut at multiples of 16 pixels where tiles are at least 32 wide.
// They cover the image exactly once. Throws std::invalid_argument when the image has too few
// pixels for `count` tiles.
std::vector<PixelWindow> tile_windows(int width, int height, int count);

}  // namespace durer
