#include "io/oiio_texture.h"

#include <OpenColorIO/OpenColorIO.h>
#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imagecache.h>
#include <OpenImageIO/imageio.h>
#include <OpenImageIO/texture.h>

#include <algorithm>
#include <cstring>
#include <map>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <vector>

namespace durer {
namespace {

namespace OCIO = OCIO_NAMESPACE;

// A decoded image, linear float RGBA, as the texture cache reads it.
struct DecodedImage {
  int width = 0, height = 0;
  std::vector<float> rgba;
};

// A decoded image in the texture cache under `name`, for as long as a texture samples it:
// the textures made from it own it, and the last one to go takes the image's pixels and the
// cache's tiles of it along (a batch kept every scene's textures for the life of the process,
// and grew by each textured scene it loaded).
struct CachedImage {
  CachedImage(std::string name, DecodedImage decoded)
      : name(std::move(name)), pixels(std::make_shared<const DecodedImage>(std::move(decoded))) {}
  ~CachedImage();
  CachedImage(const CachedImage&) = delete;
  CachedImage& operator=(const CachedImage&) = delete;

  const std::string name;
  // Shared with the cache's open MemoryImageInput, which the invalidation closes.
  const std::shared_ptr<const DecodedImage> pixels;
};

// The images by name, for the texture cache to open through MemoryImageInput; only those
// some texture still uses are found.
std::mutex registry_mutex;
std::map<std::string, std::weak_ptr<CachedImage>>& registry() {
  static std::map<std::string, std::weak_ptr<CachedImage>> images;
  return images;
}

std::shared_ptr<CachedImage> registered(const std::string& name) {
  std::lock_guard<std::mutex> lock(registry_mutex);
  const auto it = registry().find(name);
  return it == registry().end() ? nullptr : it->second.lock();
}

// OIIO's documented way to give its ImageCache an image that is not a file: a custom
// ImageInput, made by the creator passed to ImageCache::add_file, serving the decoded pixels.
class MemoryImageInput final : public OIIO::ImageInput {
 public:
  const char* format_name() const override { return "durer_memory"; }
  bool open(const std::string& name, OIIO::ImageSpec& newspec) override {
    const std::shared_ptr<CachedImage> cached = registered(name);
    if (!cached) return false;
    image_ = cached->pixels;
    m_spec = OIIO::ImageSpec(image_->width, image_->height, 4, OIIO::TypeDesc::FLOAT);
    m_spec.alpha_channel = 3;
    newspec = m_spec;
    return true;
  }
  bool close() override {
    image_.reset();
    return true;
  }
  bool read_native_scanline(int subimage, int miplevel, int y, int /*z*/, void* data) override {
    if (!image_ || subimage != 0 || miplevel != 0 || y < 0 || y >= image_->height) return false;
    std::memcpy(data, image_->rgba.data() + size_t(y) * size_t(image_->width) * 4,
                size_t(image_->width) * 4 * sizeof(float));
    return true;
  }

 private:
  std::shared_ptr<const DecodedImage> image_;
};

OIIO::ImageInput* create_memory_input() { return new MemoryImageInput; }

// durer's own cache and texture system (not OIIO's shared ones, which a host application
// may configure differently); they live until the process exits. A batch does not destroy
// and re-create them between scenes: with OIIO 2.4.7 that aborted at exit now and then
// ("decr_tiles: Assertion 'm_mem_used >= 0' failed"), the render threads' per-thread cache
// records outliving the cache they belonged to. Each image is invalidated instead.
struct TextureCache {
  TextureCache() {
    // 64 x 64 tiles of the memory images instead of one tile each: every thread's micro-cache
    // keeps its last two tiles until it next looks a texture up, which must not be whole images.
    cache->attribute("autotile", 64);
  }
  OIIO::ImageCache* cache = OIIO::ImageCache::create(false);
  OIIO::TextureSystem* system = OIIO::TextureSystem::create(false, cache);
};

TextureCache& texture_cache() {
  static TextureCache instance;
  return instance;
}

CachedImage::~CachedImage() {
  {
    std::lock_guard<std::mutex> lock(registry_mutex);
    const auto it = registry().find(name);
    if (it != registry().end() && it->second.expired()) registry().erase(it);
  }
  // Drops the cache's tiles of the image and closes its MemoryImageInput.
  texture_cache().cache->invalidate(OIIO::ustring(name), true);
}

// sRGB's transfer function (IEC 61966-2-1), encoded to linear: OCIO's exponent-with-linear
// transform with gamma 2.4 and offset 0.055. Alpha passes unchanged (gamma 1, offset 0).
void decode_srgb(DecodedImage& image) {
  OCIO::ExponentWithLinearTransformRcPtr curve = OCIO::ExponentWithLinearTransform::Create();
  const double gamma[4] = {2.4, 2.4, 2.4, 1.0}, offset[4] = {0.055, 0.055, 0.055, 0.0};
  curve->setGamma(gamma);
  curve->setOffset(offset);
  curve->setDirection(OCIO::TRANSFORM_DIR_FORWARD);
  OCIO::ConstConfigRcPtr config = OCIO::Config::CreateRaw();
  OCIO::ConstCPUProcessorRcPtr cpu = config->getProcessor(curve)->getDefaultCPUProcessor();
  OCIO::PackedImageDesc desc(image.rgba.data(), image.width, image.height, 4);
  cpu->apply(desc);
}

DecodedImage decode(const std::string& name_hint, const unsigned char* data, size_t size) {
  OIIO::Filesystem::IOMemReader reader(data, size);
  std::unique_ptr<OIIO::ImageInput> in = OIIO::ImageInput::open(name_hint, nullptr, &reader);
  if (!in) {
    std::string why = OIIO::geterror();
    throw std::runtime_error("cannot decode " + name_hint + (why.empty() ? "" : ": " + why));
  }
  const OIIO::ImageSpec& spec = in->spec();
  if (spec.width <= 0 || spec.height <= 0 || spec.nchannels <= 0)
    throw std::runtime_error("cannot decode " + name_hint + ": empty image");
  const int channels = spec.nchannels;
  std::vector<float> pixels(size_t(spec.width) * size_t(spec.height) * size_t(channels));
  if (!in->read_image(0, 0, 0, channels, OIIO::TypeDesc::FLOAT, pixels.data()))
    throw std::runtime_error("cannot decode " + name_hint + ": " + in->geterror());
  DecodedImage image;
  image.width = spec.width;
  image.height = spec.height;
  image.rgba.resize(size_t(spec.width) * size_t(spec.height) * 4);
  // Grey, grey + alpha, RGB and RGBA (further channels dropped) to RGBA.
  const int alpha = spec.alpha_channel >= 0 ? spec.alpha_channel : (channels == 2 || channels >= 4 ? channels - 1 : -1);
  for (size_t p = 0; p < size_t(spec.width) * size_t(spec.height); ++p) {
    const float* src = &pixels[p * size_t(channels)];
    float* dst = &image.rgba[p * 4];
    if (channels >= 3) {
      dst[0] = src[0], dst[1] = src[1], dst[2] = src[2];
    } else {
      dst[0] = dst[1] = dst[2] = src[0];
    }
    dst[3] = alpha >= 0 && alpha < channels ? src[alpha] : 1.0f;
  }
  return image;
}

OIIO::TextureOpt::Wrap oiio_wrap(TextureSampling::Wrap w) {
  switch (w) {
    case TextureSampling::Wrap::Clamp: return OIIO::TextureOpt::WrapClamp;
    case TextureSampling::Wrap::Mirror: return OIIO::TextureOpt::WrapMirror;
    case TextureSampling::Wrap::Repeat: break;
  }
  return OIIO::TextureOpt::WrapPeriodic;
}

class OiioTexture final : public Texture {
 public:
  OiioTexture(std::shared_ptr<CachedImage> image, OIIO::TextureSystem* system,
              OIIO::TextureSystem::TextureHandle* handle, const TextureSampling& s)
      : image_(std::move(image)), system_(system), handle_(handle) {
    options_.swrap = oiio_wrap(s.wrap_s);
    options_.twrap = oiio_wrap(s.wrap_t);
    options_.interpmode = s.nearest ? OIIO::TextureOpt::InterpClosest : OIIO::TextureOpt::InterpBilinear;
    // Each pixel is supersampled by its camera rays, so one texel-sized lookup per ray is
    // the filter; no MIP levels are needed.
    options_.mipmode = OIIO::TextureOpt::MipModeNoMIP;
  }
  using Texture::lookup;
  TextureSample lookup(float s, float t) const override {
    OIIO::TextureOpt options = options_;  // texture() takes it by non-const reference
    float rgba[4] = {1, 1, 1, 1};
    system_->texture(handle_, system_->get_perthread_info(), options, s, t, 0, 0, 0, 0, 4, rgba);
    return {Rgb(rgba[0], rgba[1], rgba[2]), rgba[3]};
  }

 private:
  std::shared_ptr<CachedImage> image_;
  OIIO::TextureSystem* system_;
  OIIO::TextureSystem::TextureHandle* handle_;
  OIIO::TextureOpt options_;
};

}  // namespace

std::shared_ptr<const Texture> texture_from_encoded_image(const std::string& key, const std::string& name_hint,
                                                           const unsigned char* data, size_t size, bool srgb,
                                                           const TextureSampling& sampling) {
  const std::string name = "durer-memory:" + key + (srgb ? ":srgb" : ":data");
  std::shared_ptr<CachedImage> image = registered(name);
  if (!image) {
    DecodedImage decoded = decode(name_hint, data, size);
    if (srgb) decode_srgb(decoded);
    image = std::make_shared<CachedImage>(name, std::move(decoded));
    std::lock_guard<std::mutex> lock(registry_mutex);
    registry()[name] = image;
  }
  TextureCache& tc = texture_cache();
  const OIIO::ustring uname(name);
  tc.cache->add_file(uname, create_memory_input);
  OIIO::TextureSystem::TextureHandle* handle = tc.system->get_texture_handle(uname);
  if (!handle) throw std::runtime_error("the texture cache cannot open " + name_hint);
  return std::make_shared<OiioTexture>(std::move(image), tc.system, handle, sampling);
}

}  // namespace durer
