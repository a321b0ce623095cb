// libFuzzer target for the glTF reader (io/gltf_reader.h, read_gltf_memory): glTF JSON or .glb bytes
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
  const std::string problem = durer::fuzz::replay_gltf_reader({reinterpret_cast<const char*>(data), size});
  if (!problem.empty()) {
    std::fprintf(stderr, "fuzz_gltf_reader: the reader returned a broken result: %s\n", problem.c_str());
    std::abort();
  }
  return 0;
}
