// `durer merge TILES... -o OUT.exr`: the tiles of one frame that `durer render --tile I/N`
// wrote on several machines, assembled into the image one render of the frame gives.
#pragma once

#include <string>
#include <vector>

#include <CLI/CLI.hpp>

namespace durer {

struct MergeCommandArguments {
  std::vector<std::string> tiles;
  std::string output;
  bool half_float = false;
};

CLI::App* add_merge_command(CLI::App& app, MergeCommandArguments& arguments);

// Checks that the tiles are all N tiles of one frame, each once, rendered from the same scene
// file with the same settings, then writes the output (atomically). Throws std::runtime_error
// naming the tile at fault, before anything is written.
int run_merge_command(const MergeCommandArguments& arguments);

}  // namespace durer
