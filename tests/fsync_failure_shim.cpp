// The fault-injection tests' LD_PRELOAD shim (fault_injection_test.cpp). With DURER_FAIL_FSYNC
// set, fsync() and fdatasync() of regular files fail with ENOSPC, as they do on a full disk
// whose file system allocates blocks only when it writes the cache back (ext4's and XFS's
// delayed allocation): every write() was accepted, and the data cannot be stored.
#include <dlfcn.h>
#include <sys/stat.h>

#include <cerrno>
#include <cstdlib>

namespace {

using SyncFunction = int (*)(int);

bool sync_fails(int fd) {
  struct stat st;
  return std::getenv("DURER_FAIL_FSYNC") != nullptr && fstat(fd, &st) == 0 && S_ISREG(st.st_mode);
}

int sync_or_fail(int fd, const char* name) {
  if (sync_fails(fd)) {
    errno = ENOSPC;
    return -1;
  }
  const auto real = reinterpret_cast<SyncFunction>(dlsym(RTLD_NEXT, name));
  return real ? real(fd) : 0;
}

}  // namespace

extern "C" int fsync(int fd) { return sync_or_fail(fd, "fsync"); }
extern "C" int fdatasync(int fd) { return sync_or_fail(fd, "fdatasync"); }
