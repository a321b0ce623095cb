#include "io/json_lines_log.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

#include <fmt/format.h>

#include "io/atomic_file.h"

using nlohmann::json;

namespace durer {
namespace {

json escaped(const json& value) {
  if (value.is_string()) return escape_invalid_utf8(value.get_ref<const std::string&>());
  if (value.is_array()) {
    json out = json::array();
    for (const json& element : value) out.push_back(escaped(element));
    return out;
  }
  if (value.is_object()) {
    json out = json::object();
    for (const auto& [key, element] : value.items()) out[escape_invalid_utf8(key)] = escaped(element);
    return out;
  }
  return value;
}

std::string error_text(int error) { return std::strerror(error); }

}  // namespace

JsonLinesLog::JsonLinesLog(const std::string& path) : path_(path) {
  fd_ = ::open(path.c_str(), O_RDWR | O_APPEND | O_CREAT | O_CLOEXEC, 0666);
  if (fd_ < 0) throw std::runtime_error(path + ": cannot open the log: " + error_text(errno));
  // A log whose last line was cut short (by an older durer, or a crash) gets a line break
  // first, so that the next record starts a line of its own.
  struct stat st;
  char last = '\n';
  if (::fstat(fd_, &st) == 0 && st.st_size > 0 && ::pread(fd_, &last, 1, st.st_size - 1) == 1 && last != '\n')
    pending_ = "\n";
}

JsonLinesLog::~JsonLinesLog() {
  if (fd_ >= 0) ::close(fd_);
}

void JsonLinesLog::append(const json& record) {
  pending_ += escaped(record).dump() + "\n";
  ++unwritten_;
  struct stat st;
  if (::fstat(fd_, &st) != 0) throw std::runtime_error(path_ + ": cannot write the log: " + error_text(errno));
  if (!write_fully(fd_, pending_) || ::fsync(fd_) != 0) {
    const int error = errno;
    // Cut off what did get written, so that the log holds whole lines only.
    (void)::ftruncate(fd_, st.st_size);
    throw std::runtime_error(path_ + ": cannot write the log: " + error_text(error));
  }
  pending_.clear();
  unwritten_ = 0;
}

}  // namespace durer
