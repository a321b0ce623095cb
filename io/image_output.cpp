#include "io/image_output.h"

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <mutex>
#include <stdexcept>

#include <OpenColorIO/OpenColorIO.h>
#include <OpenImageIO/imageio.h>

#include "io/asset_paths.h"
#include "io/image_file.h"
#include "io/image_metadata.h"

namespace OCIO = OCIO_NAMESPACE;
namespace fs = std::filesystem;

namespace durer {

std::string color_config_path() {
  if (const char* env = std::getenv("OCIO"); env && *env) return env;
  return asset_path("ocio/config.ocio");
}

namespace {

std::string lower_extension(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

OCIO::ConstConfigRcPtr load_config() {
  static std::once_flag once;
  static OCIO::ConstConfigRcPtr config;
  static std::string error;
  std::call_once(once, [] {
    const std::string path = color_config_path();
    try {
      config = OCIO::Config::CreateFromFile(path.c_str());
      config->validate();
    } catch (const OCIO::Exception& e) {
      config.reset();
      error = path + ": " + e.what();
    }
  });
  if (!config) throw std::runtime_error("OpenColorIO config " + error);
  return config;
}

}  // namespace

bool is_linear_format(const std::string& path) {
  const std::string ext = lower_extension(path);
  return ext == ".exr" || ext == ".hdr" || ext == ".pfm";
}

std::vector<float> display_encode(const Film& film, const ImageOutputOptions& options) {
  OCIO::ConstConfigRcPtr config = load_config();
  const std::string display = options.display.empty() ? config->getDefaultDisplay() : options.display;
  const std::string view = options.view.empty() ? config->getDefaultView(display.c_str()) : options.view;
  OCIO::DisplayViewTransformRcPtr transform = OCIO::DisplayViewTransform::Create();
  transform->setSrc(OCIO::ROLE_SCENE_LINEAR);
  transform->setDisplay(display.c_str());
  transform->setView(view.c_str());
  std::vector<float> rgb(size_t(film.width()) * film.height() * 3);
  for (size_t i = 0; i < film.pixels().size(); ++i) {
    rgb[3 * i + 0] = film.pixels()[i].x;
    rgb[3 * i + 1] = film.pixels()[i].y;
    rgb[3 * i + 2] = film.pixels()[i].z;
  }
  try {
    OCIO::ConstProcessorRcPtr processor = config->getProcessor(transform);
    OCIO::ConstCPUProcessorRcPtr cpu = processor->getDefaultCPUProcessor();
    OCIO::PackedImageDesc desc(rgb.data(), film.width(), film.height(), 3);
    cpu->apply(desc);
  } catch (const OCIO::Exception& e) {
    throw std::runtime_error(std::string("OpenColorIO display transform ") + display + "/" + view + ": " + e.what());
  }
  for (float& v : rgb) v = std::min(1.0f, std::max(0.0f, v));
  return rgb;
}

void check_display_transform(const ImageOutputOptions& options) { display_encode(Film(1, 1), options); }

void write_image(const std::string& path, const Film& film, const ImageMetadata& metadata,
                 const ImageOutputOptions& options) {
  const bool linear = is_linear_format(path);
  const OIIO::TypeDesc type = linear ? (options.half_float ? OIIO::TypeDesc::HALF : OIIO::TypeDesc::FLOAT)
                                     : OIIO::TypeDesc::UINT8;
  OIIO::ImageSpec spec(film.width(), film.height(), 3, type);
  if (options.full_width > 0 && options.full_height > 0) {
    if (lower_extension(path) != ".exr")
      throw std::runtime_error(path + ": an image tile (a data window) is written as .exr only");
    spec.x = options.data_x;
    spec.y = options.data_y;
    spec.full_x = 0;
    spec.full_y = 0;
    spec.full_width = options.full_width;
    spec.full_height = options.full_height;
  }
  for (const auto& [key, value] : metadata.strings) spec.attribute(key, value);
  // JPEG and TIFF keep no attributes of their own naming: the metadata rides in their
  // ImageDescription (JPEG's comment, TIFF's tag) as one JSON object, which
  // read_image_attribute reads back (io/image_metadata.h).
  const std::string ext = lower_extension(path);
  if (ext == ".jpg" || ext == ".jpeg" || ext == ".tif" || ext == ".tiff")
    spec.attribute("ImageDescription", metadata_description(metadata.strings));
  spec.attribute("Software", "durer");
  if (linear) {
    spec.attribute("compression", "zip");
    spec.attribute("oiio:ColorSpace", "Linear Rec.709 (sRGB)");
  } else {
    spec.attribute("oiio:ColorSpace", "sRGB");
  }

  std::vector<float> pixels;
  if (linear) {
    pixels.resize(size_t(film.width()) * film.height() * 3);
    for (size_t i = 0; i < film.pixels().size(); ++i) {
      pixels[3 * i + 0] = film.pixels()[i].x;
      pixels[3 * i + 1] = film.pixels()[i].y;
      pixels[3 * i + 2] = film.pixels()[i].z;
    }
  } else {
    pixels = display_encode(film, options);
  }
  write_image_file(path, spec, pixels.data());
}

}  // namespace durer
