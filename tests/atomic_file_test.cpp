// Writing files complete or not at all (io/atomic_file.h), removing the temporaries killed
// runs left, and the batch log's escaping and line discipline (io/json_lines_log.h).
#include "io/atomic_file.h"

#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "io/json_lines_log.h"
#include "tests/test_support.h"

namespace fs = std::filesystem;

namespace {

std::string contents(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::set<std::string> files_in(const fs::path& folder) {
  std::set<std::string> names;
  for (const auto& entry : fs::directory_iterator(folder)) names.insert(entry.path().filename().string());
  return names;
}

// A pid that no longer runs: a child that has exited and been reaped.
pid_t finished_process() {
  const pid_t child = fork();
  if (child == 0) _exit(0);
  waitpid(child, nullptr, 0);
  return child;
}

class AtomicFile : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = durer::testing::temporary_folder("atomic-file"); }
  void TearDown() override {
    std::error_code ignored;
    fs::remove_all(dir_, ignored);
  }
  fs::path dir_;
};

TEST_F(AtomicFile, a_write_replaces_the_file_and_leaves_no_temporary) {
  const fs::path file = dir_ / "scene.nff";
  durer::write_file_atomically(file.string(), "old\n");
  durer::write_file_atomically(file.string(), "new\n");
  EXPECT_EQ(contents(file), "new\n");
  EXPECT_EQ(files_in(dir_), std::set<std::string>{"scene.nff"});
}

TEST_F(AtomicFile, a_write_that_does_not_fit_keeps_the_previous_file_and_names_it) {
  const fs::path file = dir_ / "scene.nff";
  durer::write_file_atomically(file.string(), "old\n");
  // In a child, since the file-size limit binds the whole process.
  int out[2];
  ASSERT_EQ(pipe(out), 0);
  const pid_t child = fork();
  if (child == 0) {
    std::signal(SIGXFSZ, SIG_IGN);
    const struct rlimit limit = {1000, 1000};
    setrlimit(RLIMIT_FSIZE, &limit);
    std::string message = "no error";
    try {
      durer::write_file_atomically(file.string(), std::string(5000, 'x'));
    } catch (const std::exception& e) {
      message = e.what();
    }
    (void)!write(out[1], message.data(), message.size());
    _exit(0);
  }
  close(out[1]);
  std::string message;
  char buffer[512];
  for (ssize_t n; (n = read(out[0], buffer, sizeof buffer)) > 0;) message.append(buffer, size_t(n));
  close(out[0]);
  waitpid(child, nullptr, 0);
  EXPECT_EQ(message, file.string() + ": cannot write: File too large");
  EXPECT_EQ(contents(file), "old\n");
  EXPECT_EQ(files_in(dir_), std::set<std::string>{"scene.nff"});
}

TEST_F(AtomicFile, a_missing_folder_is_an_error_naming_it) {
  const fs::path file = dir_ / "missing" / "scene.nff";
  try {
    durer::write_file_atomically(file.string(), "x");
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find((dir_ / "missing").string() + " does not exist"), std::string::npos)
        << e.what();
  }
}

TEST_F(AtomicFile, only_durers_own_temporaries_of_finished_or_old_processes_are_removed) {
  const std::string dead = std::to_string(finished_process()), alive = std::to_string(getpid());
  for (const std::string& name : std::vector<std::string>{".tmp-" + dead + "-a.exr", ".tmp-" + alive + "-writing.png", ".tmp-" + alive + "-old.png",
                                                          ".tmp-" + dead, ".tmp--x.png", ".tmp-12ab-x.png",
                                                          "tmp-" + dead + "-x.png", "image.png"})
    std::ofstream(dir_ / name) << "partial";
  fs::create_directory(dir_ / (".tmp-" + dead + "-folder"));
  fs::last_write_time(dir_ / (".tmp-" + alive + "-old.png"), fs::file_time_type::clock::now() - std::chrono::hours(2));
  EXPECT_EQ(durer::remove_stale_temporaries(dir_.string()), 2);
  EXPECT_EQ(files_in(dir_), (std::set<std::string>{".tmp-" + alive + "-writing.png", ".tmp-" + dead, ".tmp--x.png",
                                                   ".tmp-12ab-x.png", "tmp-" + dead + "-x.png", "image.png",
                                                   ".tmp-" + dead + "-folder"}));
}

// On a file system that several machines share, another machine's temporary is left alone
// however its pid fares here (that process may be writing it there), until it is an hour old;
// this machine's, named by its host tag, goes by its pid as before.
TEST_F(AtomicFile, another_machines_temporaries_are_removed_only_when_old) {
  const std::string dead = std::to_string(finished_process());
  const std::string mine = fs::path(durer::temporary_path_for((dir_ / "x.exr").string())).filename().string();
  const std::string tag = mine.substr(mine.find('@') + 1, 8);
  ASSERT_EQ(mine, ".tmp-" + std::to_string(getpid()) + "@" + tag + "-x.exr");
  const std::string other = tag == "00000000" ? "00000001" : "00000000";
  for (const std::string& name : {".tmp-" + dead + "@" + other + "-writing.exr", ".tmp-" + dead + "@" + other + "-old.exr",
                                  ".tmp-" + dead + "@" + tag + "-mine.exr", ".tmp-" + dead + "@xyz-bad.exr"})
    std::ofstream(dir_ / name) << "partial";
  fs::last_write_time(dir_ / (".tmp-" + dead + "@" + other + "-old.exr"),
                      fs::file_time_type::clock::now() - std::chrono::hours(2));
  EXPECT_EQ(durer::remove_stale_temporaries(dir_.string()), 2);
  EXPECT_EQ(files_in(dir_), (std::set<std::string>{".tmp-" + dead + "@" + other + "-writing.exr",
                                                   ".tmp-" + dead + "@xyz-bad.exr"}));
}

TEST(EscapeInvalidUtf8, valid_text_is_unchanged_and_each_invalid_byte_is_written_as_hex) {
  using durer::escape_invalid_utf8;
  EXPECT_EQ(escape_invalid_utf8("D\xc3\xbcrer \xe2\x86\x92 \xf0\x9f\x8e\xa8"), "D\xc3\xbcrer \xe2\x86\x92 \xf0\x9f\x8e\xa8");
  EXPECT_EQ(escape_invalid_utf8("\xff\xfe ok"), "\\xff\\xfe ok");
  EXPECT_EQ(escape_invalid_utf8("\xc3\x28"), "\\xc3(");            // a lead byte without its continuation
  EXPECT_EQ(escape_invalid_utf8("\xc0\xaf"), "\\xc0\\xaf");        // an overlong '/'
  EXPECT_EQ(escape_invalid_utf8("\xed\xa0\x80"), "\\xed\\xa0\\x80");  // a UTF-16 surrogate
  EXPECT_EQ(escape_invalid_utf8("\xf4\x90\x80\x80"), "\\xf4\\x90\\x80\\x80");  // above U+10FFFF
  EXPECT_EQ(escape_invalid_utf8("end \xe2\x86"), "end \\xe2\\x86");  // cut short
}

TEST_F(AtomicFile, the_log_appends_whole_lines_and_starts_a_new_line_after_a_cut_one) {
  const fs::path log = dir_ / "log.jsonl";
  std::ofstream(log) << "{\"job\": \"cut\", \"sta";
  {
    durer::JsonLinesLog lines(log.string());
    lines.append({{"job", "a"}, {"error", "bad byte \xff"}});
    lines.append({{"job", "b"}});
    EXPECT_EQ(lines.unwritten_records(), 0u);
  }
  EXPECT_EQ(contents(log), "{\"job\": \"cut\", \"sta\n{\"error\":\"bad byte \\\\xff\",\"job\":\"a\"}\n{\"job\":\"b\"}\n");
}

}  // namespace
