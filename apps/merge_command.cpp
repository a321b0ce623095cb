#include "apps/merge_command.h"

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <set>
#include <stdexcept>

#include <fmt/format.h>

#include "apps/scale_out.h"
#include "io/image_metadata.h"
#include "io/image_output.h"

namespace fs = std::filesystem;

namespace durer {
namespace {

// Keys that a tile has and a whole render has not, or that differ from tile to tile without
// changing a pixel: left out of the comparison, and of the merged image (whose times are the
// tiles' sums).
const std::set<std::string>& per_tile_keys() {
  static const std::set<std::string> keys = {"durer:tile", "durer:tile_window", "durer:crop", "durer:settings",
                                             "durer:render_time_s", "durer:render_cpu_s", "durer:threads",
                                             "durer:scene"};
  return keys;
}

}  // namespace

CLI::App* add_merge_command(CLI::App& app, MergeCommandArguments& a) {
  CLI::App* merge = app.add_subcommand(
      "merge",
      "Assemble the tiles of one frame (durer render SCENE --tile I/N, on several machines) into the image one render "
      "gives, bit for bit; checks that they are every tile once, of the same scene file and settings");
  merge->add_option("tiles", a.tiles, "Tile images (.exr with a data window), in any order")->required();
  merge->add_option("-o,--output", a.output, "Output image (.exr linear; .png/.jpg through the display transform)")
      ->required();
  merge->add_flag("--half", a.half_float, "Write EXR as half float instead of float");
  return merge;
}

int run_merge_command(const MergeCommandArguments& a) {
  const fs::path folder = fs::path(a.output).has_parent_path() ? fs::path(a.output).parent_path() : fs::path(".");
  if (!fs::is_directory(folder)) throw std::runtime_error(a.output + ": folder " + folder.string() + " does not exist");
  if (fs::is_directory(a.output)) throw std::runtime_error(a.output + ": is a folder");
  if (!is_linear_format(a.output)) check_display_transform();

  struct Tile {
    std::string path;
    WindowedFilm image;
    int index = 0;
  };
  std::vector<Tile> tiles;
  int count = 0;
  std::map<int, std::string> by_index;
  for (const std::string& path : a.tiles) {
    Tile t{path, read_windowed_film(path), 0};
    const auto& attrs = t.image.attributes;
    const auto tile_key = attrs.find("durer:tile");
    if (tile_key == attrs.end())
      throw std::runtime_error(path + ": durer:tile is missing: not a tile of durer render --tile I/N");
    int n = 0;
    try {
      parse_index_of_count(tile_key->second, t.index, n);
    } catch (const std::invalid_argument& e) {
      throw std::runtime_error(path + ": durer:tile " + e.what());
    }
    if (tiles.empty()) count = n;
    const Tile* first = tiles.empty() ? nullptr : &tiles.front();
    if (first) {
      if (n != count)
        throw std::runtime_error(fmt::format("{}: durer:tile is {} of {} tiles, {} is of {}", path, tile_key->second, n,
                                             first->path, count));
      if (t.image.full_width != first->image.full_width || t.image.full_height != first->image.full_height)
        throw std::runtime_error(fmt::format("{}: a {}x{} image, {} is {}x{}", path, t.image.full_width,
                                             t.image.full_height, first->path, first->image.full_width,
                                             first->image.full_height));
      // Every key that determines the pixels must agree: scene hash, inputs, settings, version.
      // The scene's hash first: the likeliest difference, and the plainest to name.
      std::vector<std::string> keys = {"durer:scene_hash"};
      for (const auto& [k, v] : attrs) keys.push_back(k);
      for (const auto& [k, v] : first->image.attributes) keys.push_back(k);
      for (const std::string& k : keys) {
        if (per_tile_keys().count(k)) continue;
        const auto mine = attrs.find(k), theirs = first->image.attributes.find(k);
        const std::string m = mine == attrs.end() ? "(none)" : mine->second;
        const std::string f = theirs == first->image.attributes.end() ? "(none)" : theirs->second;
        if (m != f)
          throw std::runtime_error(
              fmt::format("{}: {} is {}, {} has {}: not a tile of the same render", path, k, m, first->path, f));
      }
      const auto s1 = attrs.find("durer:settings"), s0 = first->image.attributes.find("durer:settings");
      const std::string m = s1 == attrs.end() ? "(none)" : s1->second;
      const std::string f = s0 == first->image.attributes.end() ? "(none)" : s0->second;
      if (m != f)
        throw std::runtime_error(fmt::format("{}: rendered with the options {}, {} with {}: not a tile of the same render",
                                             path, m, first->path, f));
    }
    if (const auto seen = by_index.find(t.index); seen != by_index.end())
      throw std::runtime_error(fmt::format("{}: tile {}/{} overlaps {}, the same tile", path, t.index, count, seen->second));
    by_index[t.index] = path;
    tiles.push_back(std::move(t));
  }
  const int width = tiles.front().image.full_width, height = tiles.front().image.full_height;
  const std::vector<PixelWindow> windows = tile_windows(width, height, count);
  // Each tile's data window is the one its index names, so that distinct indices cover the
  // image exactly once.
  for (const Tile& t : tiles) {
    const PixelWindow& w = windows[size_t(t.index)];
    const PixelWindow got{t.image.x, t.image.y, t.image.film.width(), t.image.film.height()};
    if (!(got == w))
      throw std::runtime_error(fmt::format(
          "{}: its data window {},{} {}x{} is not tile {}/{}'s ({},{} {}x{}): it overlaps another tile or leaves "
          "pixels out",
          t.path, got.x, got.y, got.width, got.height, t.index, count, w.x, w.y, w.width, w.height));
  }
  for (int i = 0; i < count; ++i)
    if (!by_index.count(i))
      throw std::runtime_error(fmt::format("tile {}/{} (pixels {},{} {}x{} of {}x{}) is missing; merged no image", i,
                                           count, windows[size_t(i)].x, windows[size_t(i)].y, windows[size_t(i)].width,
                                           windows[size_t(i)].height, width, height));

  Film image(width, height);
  std::vector<uint8_t> covered(size_t(width) * height, 0);
  double seconds = 0, cpu_seconds = 0;
  for (const Tile& t : tiles) {
    const Film& f = t.image.film;
    for (int y = 0; y < f.height(); ++y)
      for (int x = 0; x < f.width(); ++x) {
        const size_t i = size_t(t.image.y + y) * width + size_t(t.image.x + x);
        if (covered[i]++) throw std::runtime_error(fmt::format("{}: pixel ({}, {}) is in another tile too", t.path,
                                                                t.image.x + x, t.image.y + y));
        image.at(t.image.x + x, t.image.y + y) = f.at(x, y);
      }
    const auto& attrs = t.image.attributes;
    if (auto it = attrs.find("durer:render_time_s"); it != attrs.end()) seconds += std::strtod(it->second.c_str(), nullptr);
    if (auto it = attrs.find("durer:render_cpu_s"); it != attrs.end()) cpu_seconds += std::strtod(it->second.c_str(), nullptr);
  }
  for (size_t i = 0; i < covered.size(); ++i)
    if (!covered[i])
      throw std::runtime_error(fmt::format("pixel ({}, {}) is in no tile; merged no image", i % size_t(width),
                                           i / size_t(width)));

  // The metadata of one render of the frame: tile 0's, less what is the tile's own, with the
  // tiles' render times summed.
  ImageMetadata meta;
  const Tile& zero = *std::find_if(tiles.begin(), tiles.end(), [](const Tile& t) { return t.index == 0; });
  for (const auto& [k, v] : zero.image.attributes)
    if (!per_tile_keys().count(k)) meta.strings[k] = v;
  if (auto it = zero.image.attributes.find("durer:scene"); it != zero.image.attributes.end())
    meta.strings["durer:scene"] = it->second;
  if (auto it = zero.image.attributes.find("durer:threads"); it != zero.image.attributes.end())
    meta.strings["durer:threads"] = it->second;
  meta.strings["durer:render_time_s"] = fmt::format("{:.3f}", seconds);
  meta.strings["durer:render_cpu_s"] = fmt::format("{:.3f}", cpu_seconds);
  meta.strings["durer:merged_tiles"] = std::to_string(count);
  write_image(a.output, image, meta, {a.half_float, "", "", 0, 0, 0, 0});
  fmt::print(stderr, "durer: merged {} tiles of {}x{} into {}\n", count, width, height, a.output);
  return 0;
}

}  // namespace durer
