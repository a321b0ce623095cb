// Writing the film: EXR stays linear (float or half) with metadata; PNG, JPEG and other
// display formats go through an OpenColorIO display transform. Every file is written to a
// temporary name, checked and synced, and renamed (io/atomic_file.h), so no half-written image
// is ever left behind and a failed write leaves the previous file as it was.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "renderer/film.h"

namespace durer {

struct ImageMetadata {
  std::map<std::string, std::string> strings;  // written as EXR/PNG attributes
};

struct ImageOutputOptions {
  bool half_float = false;       // EXR: half instead of float
  std::string display;           // OCIO display; empty: the config's default
  std::string view;              // OCIO view; empty: the display's default
  // EXR: the film is the data window at (data_x, data_y) of a full_width x full_height image
  // (its display window), as a tile of a larger frame is; 0 x 0: the film is the whole image.
  int data_x = 0, data_y = 0, full_width = 0, full_height = 0;
};

// True for extensions written linear (EXR, HDR, TIFF with float), false for display-referred.
bool is_linear_format(const std::string& path);

// Throws std::runtime_error with the path on failure; `path` is then as it was.
void write_image(const std::string& path, const Film& film, const ImageMetadata& metadata,
                 const ImageOutputOptions& options = {});

// The linear film mapped through the display transform, as RGB floats in [0, 1].
std::vector<float> display_encode(const Film& film, const ImageOutputOptions& options = {});

// Loads the OpenColorIO config and builds the display transform now, so that a bad config
// stops a render before it starts rather than after the first image is written.
void check_display_transform(const ImageOutputOptions& options = {});

// Which OpenColorIO config is in use: $OCIO when set, else the one shipped in assets/.
std::string color_config_path();

}  // namespace durer
