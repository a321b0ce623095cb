// Crash safety of `durer batch`: a batch killed with SIGKILL at random points, then run again
// with --resume until it finishes, ends with the outputs an uninterrupted run gives, pixel for
// pixel and attribute for attribute; at no point is there a partial file under a real output
// name; no temporary is left at the end; and the last --resume skips what was already done.
//
// Half the kills come after a random delay, drawn over the time the run has left (estimated
// from the uninterrupted run's duration), so they land anywhere: loading, rendering, the checks
// of --resume, writing. The other half come from tests/kill_shim.cpp just before a random write,
// fsync or rename of an output, each kind in turn, where a delay alone would rarely land:
// writing a small image takes microseconds of a second's batch. Every kill point is a valid
// one, so how fast the machine is changes where the kills land but not whether the test
// passes. DURER_KILL_RESUME_SEED=N runs it with another seed. A second test kills a job with
// two outputs before each of its file calls in turn.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <tuple>
#include <vector>

#include <OpenImageIO/imageio.h>
#include <nlohmann/json.hpp>

#include "io/image_metadata.h"
#include "tests/test_support.h"

extern char** environ;

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr unsigned kDefaultSeed = 5489;
constexpr int kKills = 8;

const char* const kSphere =
    "v\nfrom 0 -5 0\nat 0 0 0\nup 0 0 1\nangle 40\nhither 0\nresolution 32 32\n"
    "b 0.1 0.1 0.2\n"
    "l 0 -5 5\n"
    "f 0.8 0.5 0.3 0.7 0.3 20 0 0\n"
    "s 0 0 0 1\n";
// Three spheres, one of them a mirror, on a floor.
const char* const kBalls =
    "v\nfrom 0 -6 2\nat 0 0 0.5\nup 0 0 1\nangle 45\nhither 0\nresolution 32 32\n"
    "b 0.2 0.3 0.5\n"
    "l -3 -4 6\nl 4 -2 5\n"
    "f 0.7 0.7 0.7 0.9 0 0 0 0\n"
    "p 4\n-4 -4 0\n4 -4 0\n4 4 0\n-4 4 0\n"
    "f 0.9 0.2 0.2 0.6 0.4 30 0 0\n"
    "s -1.2 0 0.6 0.6\n"
    "f 0.9 0.9 0.9 0.1 0.9 100 0 0\n"
    "s 0 0.5 0.8 0.8\n"
    "f 0.2 0.8 0.3 0.7 0.3 10 0 0\n"
    "s 1.3 -0.3 0.5 0.5\n";
const char* const kCone =
    "v\nfrom 0 -5 1\nat 0 0 0\nup 0 0 1\nangle 40\nhither 0\nresolution 32 32\n"
    "b 0.05 0.05 0.05\n"
    "l 2 -4 4\n"
    "f 0.3 0.6 0.9 0.8 0.2 15 0 0\n"
    "c\n0 0 -1 1\n0 0 1 0.2\n";

// Ten images of three scenes, in every format durer writes by a different path (EXR, PNG and
// JPEG encoded in memory, TIFF written by its plugin and read back), into two folders, with a
// frame range and a job whose two outputs lie in different folders.
const char* const kManifest = R"({"defaults": {"resolution": [64, 64], "spp": 16}, "jobs": [
  {"name": "sphere", "scene": "scenes/sphere.nff", "output": "run/exr/sphere.exr"},
  {"name": "sphere display", "scene": "scenes/sphere.nff", "output": "run/display/sphere.png", "spp": 24, "seed": 5},
  {"name": "turn", "scene": "scenes/sphere.nff", "output": "run/exr/turn_{frame:02d}.exr", "frames": [1, 3],
   "orbit": {"degrees": 90}},
  {"name": "pair", "scene": "scenes/balls.nff", "output": ["run/exr/pair.exr", "run/display/pair.png"],
   "resolution": [96, 72]},
  {"name": "balls jpeg", "scene": "scenes/balls.nff", "output": "run/display/balls.jpg", "camera": {"fov": 30}},
  {"name": "cone tiff", "scene": "scenes/cone.nff", "output": "run/display/cone.tif"},
  {"name": "cone", "scene": "scenes/cone.nff", "output": "run/exr/cone.exr", "resolution": [48, 48], "spp": 32},
  {"name": "cone wide", "scene": "scenes/cone.nff", "output": "run/exr/cone_wide.exr", "resolution": [96, 48]}
]})";

// A batch's tasks as durer names them, each with its outputs (relative to run/).
using Tasks = std::vector<std::pair<std::string, std::vector<std::string>>>;
const Tasks kTasks = {
    {"sphere", {"exr/sphere.exr"}},
    {"sphere display", {"display/sphere.png"}},
    {"turn frame 1", {"exr/turn_01.exr"}},
    {"turn frame 2", {"exr/turn_02.exr"}},
    {"turn frame 3", {"exr/turn_03.exr"}},
    {"pair", {"exr/pair.exr", "display/pair.png"}},
    {"balls jpeg", {"display/balls.jpg"}},
    {"cone tiff", {"display/cone.tif"}},
    {"cone", {"exr/cone.exr"}},
    {"cone wide", {"exr/cone_wide.exr"}},
};

// One job with two outputs in two folders, one encoded in memory and one written by its
// plugin: a kill between them leaves the first in place.
const char* const kPairManifest = R"({"jobs": [{"name": "pair", "scene": "scenes/balls.nff",
  "output": ["run/exr/pair.exr", "run/display/pair.tif"], "resolution": [64, 48], "spp": 4}]})";
const Tasks kPairTasks = {{"pair", {"exr/pair.exr", "display/pair.tif"}}};

// Every channel of every pixel as stored, decoded to float (exact for 8-bit files too).
struct Decoded {
  bool ok = false;
  int width = 0, height = 0, channels = 0;
  std::vector<float> values;
  std::string error;
};

Decoded decode(const fs::path& file) {
  Decoded d;
  auto in = OIIO::ImageInput::open(file.string());
  if (!in) {
    d.error = OIIO::geterror();
    return d;
  }
  const OIIO::ImageSpec& spec = in->spec();
  d.width = spec.width;
  d.height = spec.height;
  d.channels = spec.nchannels;
  d.values.resize(size_t(d.width) * size_t(d.height) * size_t(d.channels));
  d.ok = in->read_image(0, 0, 0, d.channels, OIIO::TypeDesc::FLOAT, d.values.data());
  if (!d.ok) d.error = in->geterror();
  in->close();
  return d;
}

// The durer: attributes, less the two that time the render. Those, and the DateTime that
// OpenImageIO writes into EXR, JPEG and TIFF files, make the files' bytes differ from one run
// to the next, so outputs are compared by their pixels and the other attributes instead.
std::map<std::string, std::string> stable_attributes(const fs::path& file) {
  auto attributes = durer::read_image_attributes(file.string(), "durer:");
  attributes.erase("durer:render_time_s");
  attributes.erase("durer:render_cpu_s");
  return attributes;
}

bool is_temporary(const fs::path& file) { return file.filename().string().rfind(".tmp-", 0) == 0; }

struct Exit {
  bool killed = false;  // by SIGKILL
  int code = -1;        // the exit code when it exited
};

ino_t inode(const fs::path& file) {
  struct stat st;
  return ::stat(file.c_str(), &st) == 0 ? st.st_ino : 0;
}

// "durer: batch: 3 ok, 7 skipped, 0 failed, in 1.2 s" as {ok, skipped, failed}.
std::vector<int> summary(const std::string& output) {
  const size_t at = output.rfind("durer: batch: ");
  int ok = -1, skipped = -1, failed = -1;
  if (at != std::string::npos)
    std::sscanf(output.c_str() + at, "durer: batch: %d ok, %d skipped, %d failed", &ok, &skipped, &failed);
  return {ok, skipped, failed};
}

class BatchKillResume : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = durer::testing::temporary_folder("kill-resume");
    fs::create_directories(dir_ / "scenes");
    std::ofstream(dir_ / "scenes" / "sphere.nff") << kSphere;
    std::ofstream(dir_ / "scenes" / "balls.nff") << kBalls;
    std::ofstream(dir_ / "scenes" / "cone.nff") << kCone;
    std::ofstream(dir_ / "jobs.json") << kManifest;
    std::ofstream(dir_ / "pair.json") << kPairManifest;
    manifest_ = dir_ / "jobs.json";
    run_ = dir_ / "run";
    reference_ = dir_ / "reference";
    make_output_folders();
  }
  void TearDown() override {
    if (!HasFailure()) {
      std::error_code ignored;
      fs::remove_all(dir_, ignored);
    } else {
      std::printf("the folders are kept in %s\n", dir_.c_str());
    }
  }
  void make_output_folders() const {
    fs::create_directories(run_ / "exr");
    fs::create_directories(run_ / "display");
  }

  // Starts the batch; with `kill_after`, kills it with SIGKILL that long after the start
  // unless it exits first. `environment` is added to this process's. Output goes to a file.
  Exit run_batch(bool resume, std::optional<std::chrono::duration<double>> kill_after,
                 const std::vector<std::string>& environment, double* seconds = nullptr) {
    std::vector<std::string> arguments = {DURER_BINARY, "batch", manifest_.string(), "--threads", "2",
                                          "--log", (run_ / "log.jsonl").string()};
    if (resume) arguments.push_back("--resume");
    std::vector<std::string> variables = environment;
    for (char** e = environ; *e; ++e) {
      const std::string variable = *e;
      const std::string name = variable.substr(0, variable.find('='));
      bool replaced = false;
      for (const std::string& v : environment) replaced |= v.rfind(name + "=", 0) == 0;
      if (!replaced) variables.push_back(variable);
    }
    std::vector<char*> argv, envp;
    for (std::string& a : arguments) argv.push_back(a.data());
    argv.push_back(nullptr);
    for (std::string& v : variables) envp.push_back(v.data());
    envp.push_back(nullptr);

    last_output_ = dir_ / ("output-" + std::to_string(runs_++) + ".txt");
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, last_output_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
    const auto start = std::chrono::steady_clock::now();
    pid_t child = -1;
    const int spawned = posix_spawn(&child, DURER_BINARY, &actions, nullptr, argv.data(), envp.data());
    posix_spawn_file_actions_destroy(&actions);
    Exit exit;
    if (spawned != 0) {
      ADD_FAILURE() << "cannot start " << DURER_BINARY << ": " << std::strerror(spawned);
      return exit;
    }
    // A batch that hangs is killed too, and fails the test.
    const auto limit = std::chrono::seconds(300);
    int status = 0;
    for (;;) {
      if (waitpid(child, &status, WNOHANG) == child) break;
      const auto elapsed = std::chrono::steady_clock::now() - start;
      if ((kill_after && elapsed >= *kill_after) || elapsed >= limit) {
        ::kill(child, SIGKILL);
        // Reaped before the next run starts: a zombie's pid still "runs", and the next run
        // would take its temporaries for a live process's.
        waitpid(child, &status, 0);
        EXPECT_LT(elapsed, limit) << "the batch did not finish in " << limit.count() << " s";
        break;
      }
      std::this_thread::sleep_for(std::chrono::microseconds(200));
    }
    if (seconds) *seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    exit.killed = WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL;
    exit.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    return exit;
  }

  std::vector<std::string> shim_environment(const std::string& variable) const {
    std::vector<std::string> e = {std::string("LD_PRELOAD=") + DURER_KILL_SHIM, variable};
    // A sanitizer build wants its runtime first among the preloaded libraries.
    const char* asan = std::getenv("ASAN_OPTIONS");
    e.push_back(std::string("ASAN_OPTIONS=") + (asan ? asan : "") + ":verify_asan_link_order=0");
    return e;
  }

  std::string last_output() const {
    std::ifstream in(last_output_);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  }

  // Renders the uninterrupted reference in run/ and moves it to reference/ (the outputs'
  // absolute paths are part of the job hash in their metadata, which then matches); returns
  // its writes, fsyncs and renames of outputs, by the shim's count.
  std::map<std::string, long> render_reference(double* seconds) {
    const int task_count = int(tasks_.size());
    const fs::path calls_file = dir_ / "file-calls.txt";
    const Exit reference =
        run_batch(false, std::nullopt, shim_environment("DURER_COUNT_FILE_CALLS=" + calls_file.string()), seconds);
    std::map<std::string, long> file_calls;
    EXPECT_EQ(reference.code, 0) << last_output();
    EXPECT_EQ(summary(last_output()), (std::vector<int>{task_count, 0, 0})) << last_output();
    std::ifstream counts(calls_file);
    for (std::string kind; counts >> kind;) counts >> file_calls[kind];
    for (const char* kind : {"write", "fsync", "rename"})
      EXPECT_GE(file_calls[kind], task_count) << "the shim counted too few calls of " << kind;
    fs::remove_all(reference_);
    fs::rename(run_, reference_);
    make_output_folders();
    return file_calls;
  }

  // The last --resume, to the end: it renders what is missing and skips what is complete,
  // and leaves the uninterrupted run's outputs and no temporary.
  void resume_to_the_end(const std::string& when) {
    const int task_count = int(tasks_.size());
    const std::set<std::string> done = complete_tasks();
    std::map<std::string, ino_t> done_inodes;
    for (const auto& [task, files] : tasks_)
      if (done.count(task))
        for (const std::string& f : files) done_inodes[f] = inode(run_ / f);
    const fs::path log = run_ / "log.jsonl";
    const auto log_start = fs::exists(log) ? fs::file_size(log) : 0;
    const Exit last = run_batch(true, std::nullopt, {});
    ASSERT_EQ(last.code, 0) << when << "\n" << last_output();
    EXPECT_EQ(summary(last_output()), (std::vector<int>{task_count - int(done.size()), int(done.size()), 0}))
        << when << "\n" << last_output();
    std::ifstream in(log);
    in.seekg(std::streamoff(log_start));
    std::map<std::string, std::string> status;
    for (std::string line; std::getline(in, line);) {
      if (line.empty()) continue;  // the break before a record after a line a kill cut short
      const json record = json::parse(line, nullptr, false);
      ASSERT_TRUE(record.is_object()) << when << ": the last run's log line does not parse: " << line;
      EXPECT_TRUE(status.emplace(record["job"].get<std::string>(), record["status"].get<std::string>()).second)
          << when << ": two lines for " << record["job"];
    }
    std::map<std::string, std::string> expected;
    for (const auto& [task, files] : tasks_) expected[task] = done.count(task) ? "skipped" : "ok";
    EXPECT_EQ(status, expected) << when;
    for (const auto& [file, before] : done_inodes)
      EXPECT_EQ(inode(run_ / file), before) << when << ": " << file << " was complete and was written again";

    for (const auto& [task, files] : tasks_)
      for (const std::string& f : files) {
        ASSERT_TRUE(fs::exists(run_ / f)) << when << ": " << f << " is missing";
        expect_same_image(run_ / f, reference_ / f, when);
      }
    EXPECT_EQ(expect_only_complete_outputs(when), 0) << when << ": temporaries are left";
  }

  // Every file in run/ under a real output name decodes whole and is the reference's image;
  // anything else there is the log or a temporary. Returns how many temporaries there are.
  int expect_only_complete_outputs(const std::string& when) const {
    std::set<std::string> outputs;
    for (const auto& [task, files] : tasks_) outputs.insert(files.begin(), files.end());
    int temporaries = 0;
    for (const auto& entry : fs::recursive_directory_iterator(run_)) {
      if (!entry.is_regular_file()) continue;
      const fs::path file = entry.path();
      const std::string name = file.lexically_relative(run_).string();
      if (is_temporary(file)) {
        ++temporaries;
        continue;
      }
      if (name == "log.jsonl") continue;
      if (!outputs.count(name)) {
        ADD_FAILURE() << when << ": a file that is no output: " << name;
        continue;
      }
      EXPECT_TRUE(durer::image_decodes_completely(file.string())) << when << ": " << name << " is partial";
      expect_same_image(file, reference_ / name, when);
    }
    return temporaries;
  }

  void expect_same_image(const fs::path& file, const fs::path& reference, const std::string& when) const {
    const Decoded got = decode(file), want = decode(reference);
    ASSERT_TRUE(want.ok) << reference << ": " << want.error;
    ASSERT_TRUE(got.ok) << when << ": " << file << " does not decode: " << got.error;
    ASSERT_EQ(std::make_tuple(got.width, got.height, got.channels), std::make_tuple(want.width, want.height, want.channels))
        << when << ": " << file;
    EXPECT_EQ(std::memcmp(got.values.data(), want.values.data(), got.values.size() * sizeof(float)), 0)
        << when << ": " << file << " differs from the uninterrupted run's pixels";
    EXPECT_EQ(stable_attributes(file), stable_attributes(reference)) << when << ": " << file;
  }

  // The tasks whose outputs are all in run/ now.
  std::set<std::string> complete_tasks() const {
    std::set<std::string> done;
    for (const auto& [task, files] : tasks_) {
      bool all = true;
      for (const std::string& f : files) all &= fs::exists(run_ / f);
      if (all) done.insert(task);
    }
    return done;
  }

  fs::path dir_;
  fs::path manifest_;
  Tasks tasks_ = kTasks;  // the manifest's
  fs::path run_;        // where every run writes
  fs::path reference_;  // the uninterrupted run's outputs
  fs::path last_output_;
  int runs_ = 0;
};

TEST_F(BatchKillResume, random_kills_then_resume_give_the_uninterrupted_outputs) {
  const char* seed_variable = std::getenv("DURER_KILL_RESUME_SEED");
  const unsigned seed = seed_variable ? unsigned(std::strtoul(seed_variable, nullptr, 10)) : kDefaultSeed;
  SCOPED_TRACE("seed " + std::to_string(seed) + " (DURER_KILL_RESUME_SEED=" + std::to_string(seed) + " repeats it)");
  std::mt19937 random(seed);
  const int task_count = int(tasks_.size());

  double uninterrupted_s = 0;
  std::map<std::string, long> file_calls = render_reference(&uninterrupted_s);
  if (HasFatalFailure()) return;
  // How long durer takes to start and stop with nothing to do: a resumed run lasts about
  // that plus its share of the rendering.
  std::ofstream(dir_ / "none.json") << R"({"jobs": []})";
  const auto start = std::chrono::steady_clock::now();
  ASSERT_EQ(durer::testing::run_durer("batch '" + (dir_ / "none.json").string() + "'").exit_code, 0);
  const double startup_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("uninterrupted: %.2f s, %ld writes, %ld fsyncs, %ld renames; start and stop: %.2f s\n",
              uninterrupted_s, file_calls["write"], file_calls["fsync"], file_calls["rename"], startup_s);

  int killed = 0;
  for (int k = 0; k < kKills; ++k) {
    int remaining = task_count - int(complete_tasks().size());
    if (remaining == 0) {
      // A run finished before its kill: the next kills start over, so that they land in
      // unfinished work.
      fs::remove_all(run_);
      make_output_folders();
      remaining = task_count;
      std::printf("the batch is complete: starting over\n");
    }
    std::string how;
    Exit exit;
    // Each kill is drawn over what this run has left to do, so that the kills are spread over
    // the whole batch rather than spent on one that is already complete.
    if (k % 2 == 0) {
      const double left = startup_s + std::max(0.0, uninterrupted_s - startup_s) * remaining / task_count;
      const double delay = std::uniform_real_distribution<double>(0, left)(random);
      how = "SIGKILL after " + std::to_string(int(delay * 1000)) + " ms";
      exit = run_batch(k > 0, std::chrono::duration<double>(delay), {});
    } else {
      // Each kind in turn: a kill before a write leaves an empty temporary (or, were outputs
      // written in place, an empty output), before an fsync a full one not yet renamed, and
      // before a rename one output of a job in place and the next one not.
      const std::string kind = std::vector<std::string>{"write", "fsync", "rename"}[size_t(k / 2) % 3];
      const long left = file_calls[kind] * remaining / task_count;
      const long at = std::uniform_int_distribution<long>(1, std::max(1L, left))(random);
      how = "SIGKILL before " + kind + " " + std::to_string(at) + " of about " + std::to_string(left);
      exit = run_batch(k > 0, std::nullopt,
                       shim_environment("DURER_KILL_AT_FILE_CALL=" + kind + " " + std::to_string(at)));
    }
    killed += exit.killed;
    const std::string when = "run " + std::to_string(k + 1) + " (" + how + (exit.killed ? "" : ", finished first") + ")";
    if (!exit.killed) {
      EXPECT_EQ(exit.code, 0) << when << "\n" << last_output();
    }
    const int temporaries = expect_only_complete_outputs(when);
    std::printf("%s: %zu of %d tasks complete, %d temporaries\n", when.c_str(), complete_tasks().size(), task_count,
                temporaries);
    if (HasFatalFailure()) return;
  }
  std::printf("%d of %d runs killed\n", killed, kKills);

  resume_to_the_end("after the last --resume");
  if (HasFatalFailure()) return;

  // And another --resume has nothing to do.
  const Exit again = run_batch(true, std::nullopt, {});
  EXPECT_EQ(again.code, 0) << last_output();
  EXPECT_EQ(summary(last_output()), (std::vector<int>{0, task_count, 0})) << last_output();
}

// Every kill point among the file calls of a job with two outputs in two folders, each in a
// fresh folder and followed by one --resume: before the first output's write, fsync or rename
// nothing is in place; between the two, the first output is and the second not; after the
// last rename both are.
TEST_F(BatchKillResume, a_kill_before_each_file_call_of_a_two_output_job_then_resume_give_the_uninterrupted_outputs) {
  manifest_ = dir_ / "pair.json";
  tasks_ = kPairTasks;
  const std::map<std::string, long> file_calls = render_reference(nullptr);
  if (HasFailure()) return;
  int points = 0;
  for (const char* kind : {"write", "fsync", "rename"})
    for (long n = 1; n <= file_calls.at(kind); ++n) {
      fs::remove_all(run_);
      make_output_folders();
      const std::string when = std::string("SIGKILL before ") + kind + " " + std::to_string(n);
      const Exit exit = run_batch(false, std::nullopt,
                                  shim_environment("DURER_KILL_AT_FILE_CALL=" + std::string(kind) + " " + std::to_string(n)));
      EXPECT_TRUE(exit.killed) << when << ": the run was not killed\n" << last_output();
      expect_only_complete_outputs(when);
      resume_to_the_end(when);
      if (HasFatalFailure()) return;
      ++points;
    }
  std::printf("%d kill points\n", points);
}

}  // namespace
