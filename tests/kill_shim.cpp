// The kill-and-resume test's LD_PRELOAD shim (batch_kill_resume_test.cpp). With
// DURER_KILL_AT_FILE_CALL="KIND N" the process sends itself SIGKILL just before its Nth call of
// KIND, one of: write (the first write() to a file: an image written by many writes, as a
// TIFF is, counts once), fsync (fsync or fdatasync, of a file or a folder) and rename. A kill after a delay lands between the steps of writing a file only by luck (an
// image's bytes go out in one write() of microseconds); this one lands there every time.
// Calls on files opened for appending (the batch's log) are not counted, so that every kill
// point is in the writing of an output. With DURER_COUNT_FILE_CALLS=PATH, the process writes
// how many calls of each kind it made to PATH when it exits ("write W fsync F rename R").
#include <dlfcn.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <mutex>

namespace {

enum Kind { kWrite, kSync, kRename, kKinds };
const char* const kKindNames[kKinds] = {"write", "fsync", "rename"};
std::atomic<long> calls[kKinds];

struct KillPoint {
  int kind = -1;
  long n = 0;
};

const KillPoint& kill_point() {
  static const KillPoint point = [] {
    KillPoint p;
    const char* text = std::getenv("DURER_KILL_AT_FILE_CALL");
    char kind[16] = {};
    if (text && std::sscanf(text, "%15s %ld", kind, &p.n) == 2)
      for (int k = 0; k < kKinds; ++k)
        if (std::strcmp(kind, kKindNames[k]) == 0) p.kind = k;
    return p;
  }();
  return point;
}

void count(Kind kind) {
  if (++calls[kind] == kill_point().n && kill_point().kind == kind) ::kill(::getpid(), SIGKILL);
}

bool appending(int fd) {
  const int flags = ::fcntl(fd, F_GETFL);
  return flags >= 0 && (flags & O_APPEND) != 0;
}

// Whether this write() to `fd` is the first to an output file since a write to another file.
bool first_write_to_an_output(int fd) {
  struct stat st;
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode) || appending(fd)) return false;
  static std::mutex mutex;
  static dev_t last_device = 0;
  static ino_t last_inode = 0;
  std::lock_guard<std::mutex> lock(mutex);
  if (st.st_dev == last_device && st.st_ino == last_inode) return false;
  last_device = st.st_dev;
  last_inode = st.st_ino;
  return true;
}

template <class Function>
Function next(const char* name) {
  return reinterpret_cast<Function>(dlsym(RTLD_NEXT, name));
}

__attribute__((destructor)) void report_calls() {
  const char* path = std::getenv("DURER_COUNT_FILE_CALLS");
  if (!path) return;
  if (FILE* f = std::fopen(path, "w")) {
    for (int k = 0; k < kKinds; ++k) std::fprintf(f, "%s %ld\n", kKindNames[k], calls[k].load());
    std::fclose(f);
  }
}

}  // namespace

extern "C" ssize_t write(int fd, const void* bytes, size_t n) {
  static const auto real = next<ssize_t (*)(int, const void*, size_t)>("write");
  if (first_write_to_an_output(fd)) count(kWrite);
  return real(fd, bytes, n);
}

extern "C" int fsync(int fd) {
  static const auto real = next<int (*)(int)>("fsync");
  if (!appending(fd)) count(kSync);
  return real(fd);
}

extern "C" int fdatasync(int fd) {
  static const auto real = next<int (*)(int)>("fdatasync");
  if (!appending(fd)) count(kSync);
  return real(fd);
}

extern "C" int rename(const char* from, const char* to) {
  static const auto real = next<int (*)(const char*, const char*)>("rename");
  count(kRename);
  return real(from, to);
}
