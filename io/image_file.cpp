#include "io/image_file.h"

#include <stdexcept>
#include <string>
#include <vector>

#include <OpenImageIO/filesystem.h>

#include "io/atomic_file.h"
#include "io/image_metadata.h"

namespace durer {
namespace {

// A plugin that writes the file itself may not check its writes; reading every pixel back
// shows whether what reached the disk is the whole image.
void verify_written_image(const std::string& target, const std::string& written, const OIIO::ImageSpec& spec) {
  {
    auto in = OIIO::ImageInput::open(written);
    if (!in) throw std::runtime_error(target + ": the written image cannot be read back: " + OIIO::geterror());
    const OIIO::ImageSpec& read = in->spec();
    if (read.width != spec.width || read.height != spec.height || read.nchannels != spec.nchannels)
      throw std::runtime_error(target + ": the written image reads back with another size or channel count");
  }
  if (!image_decodes_completely(written)) throw std::runtime_error(target + ": the written image is incomplete");
}

}  // namespace

void write_image_file(const std::string& path, const OIIO::ImageSpec& spec, const float* pixels) {
  auto out = OIIO::ImageOutput::create(path);
  if (!out) throw std::runtime_error(path + ": no image format for this extension (" + OIIO::geterror() + ")");
  // Encoded in memory where the plugin does that correctly. Debian 12's TIFF plugin (OIIO
  // 2.4.7) claims ioproxy support but writes a 292-byte file without its ImageLength field
  // through one, so TIFF takes the write-then-read-back path.
  const std::string format = out->format_name();
  const bool in_memory = out->supports("ioproxy") && format != "tiff";
  if (in_memory) {
    std::vector<unsigned char> bytes;
    OIIO::Filesystem::IOVecOutput memory(bytes);
    const bool encoded = out->set_ioproxy(&memory) && out->open(path, spec) &&
                         out->write_image(OIIO::TypeDesc::FLOAT, pixels) && out->close();
    if (!encoded) throw std::runtime_error(path + ": cannot encode the image: " + out->geterror());
    write_file_atomically(path, std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
    return;
  }
  PendingFile file(path);
  const bool written = out->open(file.path(), spec) && out->write_image(OIIO::TypeDesc::FLOAT, pixels) && out->close();
  if (!written) throw std::runtime_error(path + ": cannot write image: " + out->geterror());
  verify_written_image(path, file.path(), spec);
  file.commit();
}

}  // namespace durer
