#include "io/image_metadata.h"

#include <stdexcept>
#include <vector>

#include <OpenImageIO/imageio.h>

namespace durer {

std::optional<std::string> read_image_attribute(const std::string& path, const std::string& key) {
  auto in = OIIO::ImageInput::open(path);
  if (!in) {
    (void)OIIO::geterror();  // clear OIIO's pending error message
    return std::nullopt;
  }
  const OIIO::ParamValue* value = in->spec().find_attribute(key, OIIO::TypeDesc::STRING);
  std::optional<std::string> result;
  if (value) result = value->get_string();
  in->close();
  return result;
}

std::map<std::string, std::string> read_image_attributes(const std::string& path, const std::string& prefix) {
  std::map<std::string, std::string> found;
  auto in = OIIO::ImageInput::open(path);
  if (!in) {
    (void)OIIO::geterror();
    return found;
  }
  for (const OIIO::ParamValue& p : in->spec().extra_attribs)
    if (p.type() == OIIO::TypeDesc::STRING && p.name().string().rfind(prefix, 0) == 0)
      found[p.name().string()] = p.get_string();
  in->close();
  return found;
}

Film read_film(const std::string& path) {
  auto in = OIIO::ImageInput::open(path);
  if (!in) throw std::runtime_error(path + ": cannot read image: " + OIIO::geterror());
  const OIIO::ImageSpec& spec = in->spec();
  if (spec.nchannels < 3) throw std::runtime_error(path + ": has fewer than 3 channels");
  std::vector<float> pixels(size_t(spec.width) * size_t(spec.height) * 3);
  if (!in->read_image(0, 0, 0, 3, OIIO::TypeDesc::FLOAT, pixels.data()))
    throw std::runtime_error(path + ": cannot read image: " + in->geterror());
  Film film(spec.width, spec.height);
  for (size_t i = 0; i < film.pixels().size(); ++i) film.pixels()[i] = Rgb(pixels[3 * i], pixels[3 * i + 1], pixels[3 * i + 2]);
  return film;
}

}  // namespace durer
