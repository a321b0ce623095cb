// Reading back the metadata durer writes into its images (io/image_output.h).
#pragma once

#include <map>
#include <optional>
#include <string>

#include "renderer/film.h"

namespace durer {

// The string attribute `key` of the image at `path` (e.g. "durer:job_hash"), or nothing if
// the file is missing, unreadable or lacks the attribute.
std::optional<std::string> read_image_attribute(const std::string& path, const std::string& key);

// The metadata as the one JSON object that JPEG and TIFF files carry in their
// ImageDescription, where they have no room for named attributes.
std::string metadata_description(const std::map<std::string, std::string>& strings);

// Whether the whole image at `path` decodes: a file cut short by a full disk or a killed
// writer fails here even when its header reads.
bool image_decodes_completely(const std::string& path);

// Every string attribute of the image whose name starts with `prefix` ("durer:"), by name;
// empty if the file is missing or unreadable.
std::map<std::string, std::string> read_image_attributes(const std::string& path, const std::string& prefix);

// The first three channels of the image at `path` as a film (linear values as stored; a
// display-referred file's encoded values); throws std::runtime_error naming the file if it
// cannot be read.
Film read_film(const std::string& path);

// An image with its data window: the film is the pixels [x, x + width) x [y, y + height) of
// a full_width x full_height image (an EXR tile of a frame; a whole image has x = y = 0 and
// its own size as the full size).
struct WindowedFilm {
  Film film;
  int x = 0, y = 0, full_width = 0, full_height = 0;
  std::map<std::string, std::string> attributes;  // the string attributes starting "durer:"
};
// Throws std::runtime_error naming the file if it cannot be read whole.
WindowedFilm read_windowed_film(const std::string& path);

}  // namespace durer
