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
  // `inner`, raised in a file that `including_file` includes at `key`, named by both
  // ("scene.json: scene.shapes[2].file: mesh.ply:5: ..."); file() and line() stay the inner one's.
  SceneError(const std::string& including_file, const std::string& key, const SceneError& inner)
      : std::runtime_error(escape_unprintable(including_file + ": " + key + ": ") + inner.what()),
        file_(inner.file()),
        line_(inner.line()) {}
  const std::string& file() const { return file_; }
  int line() const { return line_; }

 private:
  std::string file_;
  int line_;
};

}  // namespace durer
