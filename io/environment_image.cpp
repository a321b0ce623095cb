#include "io/environment_image.h"

#include <OpenImageIO/imageio.h>

#include <cmath>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <vector>

namespace durer {
namespace {

// sRGB's transfer function decoded (IEC 61966-2-1).
float srgb_to_linear(float c) {
  return c <= 0.04045f ? c / 12.92f : std::pow((c + 0.055f) / 1.055f, 2.4f);
}

bool is_integer_format(const OIIO::TypeDesc& t) {
  return t.basetype == OIIO::TypeDesc::UINT8 || t.basetype == OIIO::TypeDesc::INT8 ||
         t.basetype == OIIO::TypeDesc::UINT16 || t.basetype == OIIO::TypeDesc::INT16;
}

}  // namespace

void read_environment_image(const std::string& path, Environment& environment) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw std::runtime_error("cannot open " + path + ": no such file");
  if (std::filesystem::is_directory(path, ec)) throw std::runtime_error("cannot open " + path + ": is a folder");
  std::unique_ptr<OIIO::ImageInput> in = OIIO::ImageInput::open(path);
  if (!in) {
    std::string why = OIIO::geterror();
    throw std::runtime_error("cannot read " + path + (why.empty() ? "" : ": " + why));
  }
  const OIIO::ImageSpec spec = in->spec();
  if (spec.width <= 0 || spec.height <= 0 || spec.nchannels <= 0)
    throw std::runtime_error("cannot read " + path + ": empty image");
  const double aspect = double(spec.width) / double(spec.height);
  if (std::fabs(aspect / kEquirectAspect - 1.0) > kEquirectAspectTolerance)
    throw std::runtime_error(path + ": an equirectangular image is 2:1, this one is " + std::to_string(spec.width) +
                             " x " + std::to_string(spec.height));
  const size_t texels = size_t(spec.width) * size_t(spec.height);
  if (texels > kMaxEnvironmentTexels)
    throw std::runtime_error(path + ": " + std::to_string(spec.width) + " x " + std::to_string(spec.height) +
                             " is larger than an environment may be");
  const int channels = spec.nchannels;
  std::vector<float> pixels(texels * size_t(channels));
  if (!in->read_image(0, 0, 0, channels, OIIO::TypeDesc::FLOAT, pixels.data())) {
    std::string why = in->geterror();
    throw std::runtime_error("cannot read " + path + (why.empty() ? "" : ": " + why));
  }
  const std::string space = spec.get_string_attribute("oiio:ColorSpace");
  const bool linear_named = space.find("inear") != std::string::npos;
  const bool srgb = is_integer_format(spec.format) && !linear_named;
  // Grey and grey + alpha: one channel for all three; RGB(A...): the first three.
  const bool grey = channels < 3;
  environment.width = spec.width;
  environment.height = spec.height;
  environment.rgb.assign(texels * 3, 0.0f);
  for (size_t p = 0; p < texels; ++p) {
    for (int c = 0; c < 3; ++c) {
      float value = pixels[p * size_t(channels) + size_t(grey ? 0 : c)];
      if (srgb) value = srgb_to_linear(value);
      environment.rgb[p * 3 + size_t(c)] = std::isfinite(value) && value > 0 ? value : 0.0f;
    }
  }
}

}  // namespace durer
