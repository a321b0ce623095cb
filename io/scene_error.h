// The error every scene reader throws for bad input: "file:line: what is wrong", with the bytes
// a file quoted escaped (\xNN), so that a garbage token prints as one line of text.
#pragma once

#include <stdexcept>
#include <string>

#include "io/escaped_text.h"

namespace durer {

class SceneError : public std::runtime_error {
 public:
  SceneError(const std::string& file, int line, const std::string& message)
      : std::runtime_error(escape_unprintable(line > 0 ? file + ":" + std::to_string(line) + ": " + message
                                                       : file + ": " + message)),
        file_(file),
        line_(line) {}
  const std::string& file() const { return file_; }
  int line() const { return line_; }

 private:
  std::string file_;
  int line_;
};

}  // namespace durer
