// libFuzzer target for the PLY reader (io/ply_reader.h): any bytes either parse into a mesh
// whose face indices all name vertices (tests/fuzz/fuzz_targets.h), or fail with a
// SceneError. Anything else (a crash, a sanitizer report, another exception, an allocation
// the input cannot justify) is a bug.
#include <cstdint>
#include <cstdio>
#include <cstdlib>

#include "tests/fuzz/fuzz_targets.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string problem = durer::fuzz::replay_ply_reader({reinterpret_cast<const char*>(data), size});
  if (!problem.empty()) {
    std::fprintf(stderr, "fuzz_ply_reader: the reader returned a broken mesh: %s\n", problem.c_str());
    std::abort();
  }
  return 0;
}
