#include "io/image_metadata.h"

#include <stdexcept>
#include <vector>

#include <nlohmann/json.hpp>
#include <OpenImageIO/imageio.h>

namespace durer {

std::string metadata_description(const std::map<std::string, std::string>& strings) {
  return nlohmann::json(strings).dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

namespace {
// The metadata a JPEG or TIFF carries in its ImageDescription, if it is durer's JSON object.
std::map<std::string, std::string> described(const OIIO::ImageSpec& spec) {
  std::map<std::string, std::string> out;
  const std::string text = spec.get_string_attribute("ImageDescription");
  if (text.empty() || text.front() != '{') return out;
  const nlohmann::json j = nlohmann::json::parse(text, nullptr, false);
  if (!j.is_object()) return out;
  for (const auto& [k, v] : j.items())
    if (v.is_string()) out[k] = v.get<std::string>();
  return out;
}
}  // namespace

std::optional<std::string> read_image_attribute(const std::string& path, const std::string& key) {
  auto in = OIIO::ImageInput::open(path);
  if (!in) {
    (void)OIIO::geterror();  // clear OIIO's pending error message
    return std::nullopt;
  }
  const OIIO::ParamValue* value = in->spec().find_attribute(key, OIIO::TypeDesc::STRING);
  std::optional<std::string> result;
  if (value) {
    result = value->get_string();
  } else {
    const auto d = described(in->spec());
    if (const auto it = d.find(key); it != d.end()) result = it->second;
  }
  in->close();
  return result;
}

bool image_decodes_completely(const std::string& path) {
  auto in = OIIO::ImageInput::open(path);
  if (!in) {
    (void)OIIO::geterror();
    return false;
  }
  const OIIO::ImageSpec& spec = in->spec();
  std::vector<float> pixels(size_t(spec.width) * size_t(spec.height) * size_t(std::max(1, spec.nchannels)));
  const bool ok = in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, pixels.data());
  if (!ok) (void)in->geterror();
  in->close();
  return ok;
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
  for (const auto& [k, v] : described(in->spec()))
    if (k.rfind(prefix, 0) == 0) found.emplace(k, v);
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

WindowedFilm read_windowed_film(const std::string& path) {
  auto in = OIIO::ImageInput::open(path);
  if (!in) throw std::runtime_error(path + ": cannot read image: " + OIIO::geterror());
  const OIIO::ImageSpec& spec = in->spec();
  if (spec.nchannels < 3) throw std::runtime_error(path + ": has fewer than 3 channels");
  WindowedFilm out;
  out.x = spec.x - spec.full_x;
  out.y = spec.y - spec.full_y;
  out.full_width = spec.full_width;
  out.full_height = spec.full_height;
  std::vector<float> pixels(size_t(spec.width) * size_t(spec.height) * 3);
  if (!in->read_image(0, 0, 0, 3, OIIO::TypeDesc::FLOAT, pixels.data()))
    throw std::runtime_error(path + ": cannot read image: " + in->geterror());
  out.film = Film(spec.width, spec.height);
  for (size_t i = 0; i < out.film.pixels().size(); ++i)
    out.film.pixels()[i] = Rgb(pixels[3 * i], pixels[3 * i + 1], pixels[3 * i + 2]);
  for (const OIIO::ParamValue& p : spec.extra_attribs)
    if (p.type() == OIIO::TypeDesc::STRING && p.name().string().rfind("durer:", 0) == 0)
      out.attributes[p.name().string()] = p.get_string();
  in->close();
  return out;
}

}  // namespace durer
