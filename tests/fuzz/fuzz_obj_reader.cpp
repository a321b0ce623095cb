// libFuzzer target for the OBJ reader (io/obj_reader.h, read_obj_string; tinyobjloader underneath): an OBJ and its .mtl
// either read into a sound result (tests/fuzz/fuzz_targets.h) or fail with a SceneError.
#include <cstdint>
#include <cstdio>
#include <cstdlib>

#include <spdlog/spdlog.h>

#include "tests/fuzz/fuzz_targets.h"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  spdlog::set_level(spdlog::level::off);  // warnings about unmapped features on every input
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string problem = durer::fuzz::replay_obj_reader({reinterpret_cast<const char*>(data), size});
  if (!problem.empty()) {
    std::fprintf(stderr, "fuzz_obj_reader: the reader returned a broken result: %s\n", problem.c_str());
    std::abort();
  }
  return 0;
}
