#include "io/atomic_file.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cctype>
#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <mutex>
#include <set>
#include <stdexcept>

namespace fs = std::filesystem;

namespace durer {
namespace {

constexpr const char* kTemporaryPrefix = ".tmp-";
// A temporary of a live process is at most seconds old (images are encoded in memory first),
// so one older than this belongs to a process whose pid has been reused.
constexpr std::chrono::hours kStaleAge{1};

fs::path folder_of(const fs::path& target) { return target.has_parent_path() ? target.parent_path() : fs::path("."); }

std::string system_error_text(int error) { return std::strerror(error); }

void require_folder(const std::string& target) {
  const fs::path folder = folder_of(target);
  std::error_code ec;
  if (!fs::is_directory(folder, ec))
    throw std::runtime_error(target + ": folder " + folder.string() + " does not exist");
}

int open_temporary(const std::string& target, const std::string& temporary) {
  // O_NOFOLLOW: a link planted under the temporary's name is not followed out of the folder.
  const int fd = ::open(temporary.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC | O_NOFOLLOW, 0666);
  if (fd < 0) {
    const int error = errno;
    throw std::runtime_error(target + ": cannot create " + temporary + ": " + system_error_text(error));
  }
  return fd;
}

// fsync and close, both checked: a file system may report a failed write only here (NFS, quotas).
void sync_and_close(int fd, const std::string& target) {
  if (::fsync(fd) != 0) {
    const int error = errno;
    ::close(fd);
    throw std::runtime_error(target + ": cannot write: " + system_error_text(error));
  }
  if (::close(fd) != 0) {
    const int error = errno;
    throw std::runtime_error(target + ": cannot write: " + system_error_text(error));
  }
}

void rename_into_place(const std::string& temporary, const std::string& target) {
  // errno is read before the message is built: the string operations may change it.
  if (::rename(temporary.c_str(), target.c_str()) != 0) {
    const int error = errno;
    throw std::runtime_error(target + ": cannot move the finished file into place: " + system_error_text(error));
  }
  // Sync the folder so that the new name, not only the bytes, survives a crash. A file system
  // that cannot sync a folder still holds the complete file, so a failure here is not an error.
  const int dir = ::open(folder_of(target).c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dir >= 0) {
    (void)::fsync(dir);
    ::close(dir);
  }
}

bool process_is_running(long pid) {
  if (pid <= 0 || pid != long(pid_t(pid))) return false;
  return ::kill(pid_t(pid), 0) == 0 || errno == EPERM;
}

// This machine's tag in its temporaries' names: 8 hex digits of the FNV-1a hash of its host
// name. On a file system that several machines share (a render farm's), a pid says whether
// a process runs only on the machine that wrote the temporary.
const std::string& host_tag() {
  static const std::string tag = [] {
    char name[256] = {};
    if (::gethostname(name, sizeof name - 1) != 0) name[0] = '\0';
    uint32_t h = 2166136261u;
    for (const char* c = name; *c; ++c) h = (h ^ uint8_t(*c)) * 16777619u;
    char hex[9];
    std::snprintf(hex, sizeof hex, "%08x", h);
    return std::string(hex);
  }();
  return tag;
}

// Whose temporary a name is: ".tmp-<pid>@<host tag>-<name>" (or, as older versions wrote it,
// ".tmp-<pid>-<name>", with no host). pid -1 when the name is not one of durer's temporaries.
struct TemporaryOwner {
  long pid = -1;
  std::string host;  // empty: not said
};
TemporaryOwner temporary_owner(const std::string& name) {
  const size_t prefix = std::strlen(kTemporaryPrefix);
  if (name.compare(0, prefix, kTemporaryPrefix) != 0) return {};
  size_t end = prefix;
  while (end < name.size() && end - prefix < 10 && name[end] >= '0' && name[end] <= '9') ++end;
  if (end == prefix || end + 1 >= name.size()) return {};
  TemporaryOwner owner;
  if (name[end] == '@') {
    const size_t tag_end = end + 1 + 8;
    if (tag_end + 1 >= name.size() || name[tag_end] != '-') return {};
    for (size_t i = end + 1; i < tag_end; ++i)
      if (!std::isxdigit(static_cast<unsigned char>(name[i]))) return {};
    owner.host = name.substr(end + 1, 8);
  } else if (name[end] != '-') {
    return {};
  }
  owner.pid = std::stol(name.substr(prefix, end - prefix));
  return owner;
}

void clean_folder_once(const fs::path& folder) {
  static std::mutex mutex;
  static std::set<std::string> cleaned;
  std::error_code ec;
  const std::string key = fs::weakly_canonical(folder, ec).string();
  {
    std::lock_guard<std::mutex> lock(mutex);
    if (!cleaned.insert(ec ? folder.string() : key).second) return;
  }
  remove_stale_temporaries(folder.string());
}

}  // namespace

bool write_fully(int fd, std::string_view bytes) {
  while (!bytes.empty()) {
    const ssize_t n = ::write(fd, bytes.data(), bytes.size());
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) return false;
    if (n == 0) {
      errno = EIO;
      return false;
    }
    bytes.remove_prefix(size_t(n));
  }
  return true;
}

std::string temporary_path_for(const std::string& target) {
  const fs::path path(target);
  return (folder_of(path) /
          (kTemporaryPrefix + std::to_string(::getpid()) + "@" + host_tag() + "-" + path.filename().string()))
      .string();
}

void write_file_atomically(const std::string& path, std::string_view bytes) {
  require_folder(path);
  clean_folder_once(folder_of(path));
  const std::string temporary = temporary_path_for(path);
  const int fd = open_temporary(path, temporary);
  try {
    if (!write_fully(fd, bytes)) {
      const int error = errno;
      ::close(fd);
      throw std::runtime_error(path + ": cannot write: " + system_error_text(error));
    }
    sync_and_close(fd, path);
    rename_into_place(temporary, path);
  } catch (...) {
    ::unlink(temporary.c_str());
    throw;
  }
}

PendingFile::PendingFile(const std::string& target) : target_(target), temporary_(temporary_path_for(target)) {
  require_folder(target);
  clean_folder_once(folder_of(target));
}

PendingFile::~PendingFile() {
  if (!committed_) ::unlink(temporary_.c_str());
}

void PendingFile::commit() {
  const int fd = ::open(temporary_.c_str(), O_RDONLY | O_CLOEXEC | O_NOFOLLOW);
  if (fd < 0) {
    const int error = errno;
    throw std::runtime_error(target_ + ": cannot write: " + system_error_text(error));
  }
  sync_and_close(fd, target_);
  rename_into_place(temporary_, target_);
  committed_ = true;
}

int remove_stale_temporaries(const std::string& folder) {
  int removed = 0;
  std::error_code ec;
  const auto now = fs::file_time_type::clock::now();
  for (fs::directory_iterator it(folder, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    const TemporaryOwner owner = temporary_owner(name);
    const long pid = owner.pid;
    if (pid < 0) continue;
    std::error_code file_ec;
    if (!it->is_regular_file(file_ec) || file_ec) continue;
    const auto written = fs::last_write_time(it->path(), file_ec);
    if (file_ec) continue;
    const bool old = now - written > kStaleAge;
    // Another machine's (its pid says nothing here), or this process's own, being written.
    const bool elsewhere = !owner.host.empty() && owner.host != host_tag();
    if ((elsewhere || pid == long(::getpid())) && !old) continue;
    if (old || !process_is_running(pid)) removed += fs::remove(it->path(), file_ec) ? 1 : 0;
  }
  return removed;
}

}  // namespace durer
