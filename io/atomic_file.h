// Writing a file so that it is either complete under its real name or not changed at all.
// Every output durer writes (images, NFF scenes, diff reports) goes through here: the bytes go
// to a temporary beside the target, each write(), the fsync() and the close() are checked, and
// only a complete, synced temporary is renamed over the target. A failed write (a full disk,
// a file-size limit, an I/O error) is an error naming the target; the previous file stays as
// it was and the temporary is removed.
#pragma once

#include <string>
#include <string_view>

namespace durer {

// Where `target` is written before it is renamed: ".tmp-<pid>@<host>-<name>" in the target's
// folder (the same file system, so the rename is atomic; <host> is 8 hex digits hashed from the
// machine's name). The name keeps the target's extension last.
std::string temporary_path_for(const std::string& target);

// write() until every byte is out, across short writes and interrupted calls; false with errno
// set when the file system refuses.
bool write_fully(int fd, std::string_view bytes);

// Writes `bytes` to `path` as above. Throws std::runtime_error "path: ..." on failure.
void write_file_atomically(const std::string& path, std::string_view bytes);

// A temporary beside `target` for a writer that must be given a file name (an image format
// OpenImageIO cannot encode into memory). Whoever writes it checks what it wrote; commit()
// then syncs it and renames it into place. Never committed, it is removed.
class PendingFile {
 public:
  explicit PendingFile(const std::string& target);  // throws if the target's folder is missing
  ~PendingFile();
  PendingFile(const PendingFile&) = delete;
  PendingFile& operator=(const PendingFile&) = delete;

  const std::string& path() const { return temporary_; }
  void commit();  // throws std::runtime_error naming the target

 private:
  std::string target_, temporary_;
  bool committed_ = false;
};

// Removes durer's own temporaries that a killed run left in `folder`: names ".tmp-<pid>@<host>-..."
// (or ".tmp-<pid>-...") whose process no longer runs on this machine, or that are older than an
// hour (the pid may have been reused). Another machine's temporary, on a shared file system,
// goes only by its age: its pid may be running there. Other files are never touched. Runs once per folder in a process (the first write into it
// calls it); returns how many files it removed.
int remove_stale_temporaries(const std::string& folder);

}  // namespace durer
