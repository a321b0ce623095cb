// A file mapped read-only into memory, for the readers of large binary files (PLY, glb): the
// kernel pages the bytes in as they are parsed, with no copy into a buffer of the process's
// own and no per-byte stream reads.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>

namespace durer {

class MappedFile {
 public:
  // Throws SceneError(path, 0, why) if the file cannot be opened, is not a regular file, is
  // empty or cannot be mapped.
  explicit MappedFile(const std::string& path);
  ~MappedFile();
  MappedFile(const MappedFile&) = delete;
  MappedFile& operator=(const MappedFile&) = delete;

  std::string_view bytes() const { return {static_cast<const char*>(data_), size_}; }

 private:
  void* data_ = nullptr;
  size_t size_ = 0;
};

}  // namespace durer
