// Writing an image file through OpenImageIO without ever leaving a partial one (io/atomic_file.h).
// Internal to io/: it speaks OpenImageIO's types.
#pragma once

#include <string>

#include <OpenImageIO/imageio.h>

namespace durer {

// Writes `pixels` (floats, spec.nchannels per pixel, rows from the top) as the format of
// `path`'s extension. Formats whose OpenImageIO plugin supports an I/O proxy (exr, png, jpg,
// tif in OIIO 2.4) are encoded into memory and the bytes written by write_file_atomically,
// so no library ever writes, or fails to check a write of, the file itself (libjpeg exit()s
// on a failed write). Others are written to a temporary by the plugin and read back whole
// before they are renamed into place. Throws std::runtime_error naming `path`.
void write_image_file(const std::string& path, const OIIO::ImageSpec& spec, const float* pixels);

}  // namespace durer
