// The batch log: one JSON object per line, appended as jobs finish. JSON must be UTF-8, but an
// error message may quote a file's raw bytes, so strings are escaped first; a line is written
// with one checked write() and synced, and a failed write is rolled back, so the log never
// holds half a line.
#pragma once

#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "io/escaped_text.h"

namespace durer {

class JsonLinesLog {
 public:
  // Opens `path` for appending (created if missing); throws std::runtime_error naming it.
  explicit JsonLinesLog(const std::string& path);
  ~JsonLinesLog();
  JsonLinesLog(const JsonLinesLog&) = delete;
  JsonLinesLog& operator=(const JsonLinesLog&) = delete;

  // Appends `record` as one line, its strings (keys too) escaped by escape_invalid_utf8. Throws
  // std::runtime_error naming the log when the line cannot be written; the log is then as it
  // was, and the line is kept and written before the next one, so a log that can be written
  // again still gets every line.
  void append(const nlohmann::json& record);

  const std::string& path() const { return path_; }
  // Records appended whose line is not in the file yet (0 once a later append got them in).
  size_t unwritten_records() const { return unwritten_; }

 private:
  std::string path_;
  int fd_ = -1;
  std::string pending_;  // lines not yet written, each ending in '\n'
  size_t unwritten_ = 0;
};

}  // namespace durer
