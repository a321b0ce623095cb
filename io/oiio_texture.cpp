#include "io/oiio_texture.h"

#include <OpenColorIO/OpenColorIO.h>
#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>
#include <OpenImageIO/imagecache.h>
#include <OpenImageIO/imageio.h>
#include <OpenImageIO/texture.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <system_error>
#include <vector>

#include "io/atomic_file.h"

namespace durer {
namespace {

namespace OCIO = OCIO_NAMESPACE;
namespace fs = std::filesystem;

// Part of every texture file's name: a change to what the conversion writes (channel layout,
// bit depth, curve) must change it, so that files an older durer wrote are not read as new ones.
constexpr const char* kTextureFileVersion = "v1";

// Rows decoded to float at a time while an image is converted: the float copy of a whole
// 2048 x 2048 RGBA image (64 MB) was what made a textured scene large.
constexpr int kStripRows = 64;

// durer's own cache and texture system (not OIIO's shared ones, which a host application
// may configure differently); they live until the process exits. A batch does not destroy
// and re-create them between scenes: with OIIO 2.4.7 that aborted at exit now and then
// ("decr_tiles: Assertion 'm_mem_used >= 0' failed"), the render threads' per-thread cache
// records outliving the cache they belonged to. Each texture file is invalidated instead.
struct TextureCache {
  TextureCache() {
    megabytes = default_texture_cache_megabytes();
    cache->attribute("max_memory_MB", float(megabytes));
  }
  OIIO::ImageCache* cache = OIIO::ImageCache::create(false);
  OIIO::TextureSystem* system = OIIO::TextureSystem::create(false, cache);
  int megabytes = 0;
};

TextureCache& texture_cache() {
  static TextureCache instance;
  return instance;
}

// A texture file open in the cache for as long as a texture samples it: the textures made
// from it own it, and the last one to go closes the file and drops the cache's tiles of it
// (a batch would otherwise keep every scene's tiles until the cache's bound evicted them).
struct TextureFile {
  explicit TextureFile(std::string path) : path(std::move(path)) {}
  ~TextureFile();
  TextureFile(const TextureFile&) = delete;
  TextureFile& operator=(const TextureFile&) = delete;
  const std::string path;
};

std::mutex registry_mutex;
std::map<std::string, std::weak_ptr<TextureFile>>& registry() {
  static std::map<std::string, std::weak_ptr<TextureFile>> files;
  return files;
}

std::shared_ptr<TextureFile> open_texture_file(const std::string& path) {
  std::lock_guard<std::mutex> lock(registry_mutex);
  std::weak_ptr<TextureFile>& slot = registry()[path];
  std::shared_ptr<TextureFile> file = slot.lock();
  if (!file) {
    file = std::make_shared<TextureFile>(path);
    slot = file;
  }
  return file;
}

TextureFile::~TextureFile() {
  {
    std::lock_guard<std::mutex> lock(registry_mutex);
    const auto it = registry().find(path);
    if (it != registry().end() && it->second.expired()) registry().erase(it);
  }
  texture_cache().cache->invalidate(OIIO::ustring(path), true);
}

// FNV-1a, 64 bits (Fowler, Noll, Vo; the offset basis and prime of the published parameters):
// names a texture file by the encoded image's bytes, so that an image that changes gets a new file.
uint64_t fnv1a(const unsigned char* data, size_t size) {
  uint64_t h = 14695981039346656037ull;
  for (size_t i = 0; i < size; ++i) {
    h ^= data[i];
    h *= 1099511628211ull;
  }
  return h;
}

// sRGB's transfer function (IEC 61966-2-1), encoded to linear: OCIO's exponent-with-linear
// transform with gamma 2.4 and offset 0.055. Alpha passes unchanged (gamma 1, offset 0).
OCIO::ConstCPUProcessorRcPtr srgb_decoder() {
  OCIO::ExponentWithLinearTransformRcPtr curve = OCIO::ExponentWithLinearTransform::Create();
  const double gamma[4] = {2.4, 2.4, 2.4, 1.0}, offset[4] = {0.055, 0.055, 0.055, 0.0};
  curve->setGamma(gamma);
  curve->setOffset(offset);
  curve->setDirection(OCIO::TRANSFORM_DIR_FORWARD);
  OCIO::ConstConfigRcPtr config = OCIO::Config::CreateRaw();
  return config->getProcessor(curve)->getDefaultCPUProcessor();
}

// What the texture file stores of each texel of an image with `spec`. Data keeps the file's
// type (8-bit stays 8-bit). sRGB colour is stored linear, so that the texture system's bilinear
// filter interpolates linear values (interpolating the encoded values and decoding after the
// lookup darkens every edge: halfway between black and white reads 0.214, not 0.5); 16 bits
// hold the linear value of every 8-bit code within 7.6e-6 (half a step of 1/65535), where
// 8 bits would lose the dark codes (sRGB's first steps are 1/3295 apart in linear).
OIIO::TypeDesc stored_type(const OIIO::ImageSpec& spec, bool srgb) {
  const OIIO::TypeDesc f = spec.format;
  if (f == OIIO::TypeDesc::UINT8) return srgb ? OIIO::TypeDesc::UINT16 : OIIO::TypeDesc::UINT8;
  if (f == OIIO::TypeDesc::UINT16 || f == OIIO::TypeDesc::HALF) return f;
  return OIIO::TypeDesc::FLOAT;
}

// The image's channels as the texture stores them: grey or RGB (further colour channels
// dropped), then the alpha channel if there is one. The lookup makes RGBA of them.
std::vector<int> stored_channels(const OIIO::ImageSpec& spec) {
  const int n = spec.nchannels;
  const int alpha = spec.alpha_channel >= 0 ? spec.alpha_channel : (n == 2 || n >= 4 ? n - 1 : -1);
  std::vector<int> order = n >= 3 ? std::vector<int>{0, 1, 2} : std::vector<int>{0};
  if (alpha >= 0 && alpha < n) order.push_back(alpha);
  return order;
}

// Decodes the image into `out` (its texels at the stored type), a strip of rows at a time:
// each strip is read as float, linearised if sRGB (the curve applied to RGBA as before, grey
// replicated to RGB), and converted to the stored type.
OIIO::ImageBuf decode(const std::string& name_hint, const unsigned char* data, size_t size, bool srgb) {
  OIIO::Filesystem::IOMemReader reader(data, size);
  std::unique_ptr<OIIO::ImageInput> in = OIIO::ImageInput::open(name_hint, nullptr, &reader);
  if (!in) {
    std::string why = OIIO::geterror();
    throw std::runtime_error("cannot decode " + name_hint + (why.empty() ? "" : ": " + why));
  }
  const OIIO::ImageSpec spec = in->spec();
  if (spec.width <= 0 || spec.height <= 0 || spec.nchannels <= 0)
    throw std::runtime_error("cannot decode " + name_hint + ": empty image");
  const std::vector<int> order = stored_channels(spec);
  const int channels = spec.nchannels, stored = int(order.size());
  OIIO::ImageSpec out_spec(spec.width, spec.height, stored, stored_type(spec, srgb));
  out_spec.alpha_channel = stored == 2 || stored == 4 ? stored - 1 : -1;
  OIIO::ImageBuf out(out_spec);
  OCIO::ConstCPUProcessorRcPtr linearise = srgb ? srgb_decoder() : nullptr;
  const size_t width = size_t(spec.width);
  std::vector<float> strip, rgba, packed;
  for (int y0 = spec.y; y0 < spec.y + spec.height; y0 += kStripRows) {
    const int y1 = std::min(y0 + kStripRows, spec.y + spec.height);
    const size_t texels = width * size_t(y1 - y0);
    strip.resize(texels * size_t(channels));
    if (!in->read_scanlines(0, 0, y0, y1, 0, 0, channels, OIIO::TypeDesc::FLOAT, strip.data()))
      throw std::runtime_error("cannot decode " + name_hint + ": " + in->geterror());
    packed.resize(texels * size_t(stored));
    if (linearise) {
      rgba.resize(texels * 4);
      for (size_t p = 0; p < texels; ++p) {
        const float* src = &strip[p * size_t(channels)];
        for (int c = 0; c < 3; ++c) rgba[p * 4 + size_t(c)] = src[order[stored >= 3 ? size_t(c) : 0]];
        rgba[p * 4 + 3] = stored == 2 || stored == 4 ? src[order.back()] : 1.0f;
      }
      OCIO::PackedImageDesc desc(rgba.data(), long(width), long(y1 - y0), 4);
      linearise->apply(desc);
      for (size_t p = 0; p < texels; ++p) {
        for (int c = 0; c < stored; ++c) {
          const bool is_alpha = c == out_spec.alpha_channel;
          packed[p * size_t(stored) + size_t(c)] = rgba[p * 4 + (is_alpha ? 3 : size_t(c))];
        }
      }
    } else {
      for (size_t p = 0; p < texels; ++p)
        for (int c = 0; c < stored; ++c)
          packed[p * size_t(stored) + size_t(c)] = strip[p * size_t(channels) + size_t(order[size_t(c)])];
    }
    const OIIO::ROI rows(spec.x, spec.x + spec.width, y0, y1, 0, 1, 0, stored);
    if (!out.set_pixels(rows, OIIO::TypeDesc::FLOAT, packed.data()))
      throw std::runtime_error("cannot decode " + name_hint + ": " + out.geterror());
  }
  return out;
}

// Writes the decoded image as a tiled, MIP-mapped TIFF at `path`, atomically (a temporary
// renamed into place, io/atomic_file.h), so that a concurrent or killed durer never leaves a
// half texture under the real name. Level 0 holds the decoded texels unchanged; the smaller
// levels are what a tiled texture file carries for a filtered lookup, which durer does not
// make (its camera rays supersample each pixel), so renders read level 0 only.
void write_texture_file(const OIIO::ImageBuf& image, const std::string& path) {
  OIIO::ImageSpec config;
  config.tile_width = 64;
  config.tile_height = 64;
  config.tile_depth = 1;
  config.format = image.spec().format;
  config.attribute("maketx:fileformatname", "tiff");
  config.attribute("planarconfig", "contig");  // one read per tile, not one per channel
  config.attribute("maketx:forcefloat", 0);    // no float copy of the whole image
  config.attribute("maketx:hash", 0);          // the file's name is already its image's hash
  config.attribute("maketx:compute_average", 0);
  PendingFile pending(path);
  std::ostringstream messages;
  if (!OIIO::ImageBufAlgo::make_texture(OIIO::ImageBufAlgo::MakeTxTexture, image, pending.path(), config,
                                        &messages)) {
    std::string why = OIIO::geterror();
    if (why.empty()) why = messages.str();
    while (!why.empty() && why.back() == '\n') why.pop_back();
    throw std::runtime_error(path + ": cannot write the texture file: " + why);
  }
  pending.commit();
}

std::mutex conversion_mutex;  // one conversion at a time: PendingFile's temporary is per process

OIIO::TextureOpt::Wrap oiio_wrap(TextureSampling::Wrap w) {
  switch (w) {
    case TextureSampling::Wrap::Clamp: return OIIO::TextureOpt::WrapClamp;
    case TextureSampling::Wrap::Mirror: return OIIO::TextureOpt::WrapMirror;
    case TextureSampling::Wrap::Repeat: break;
  }
  return OIIO::TextureOpt::WrapPeriodic;
}

// OIIO's per-thread record keeps the tile its last lookup read (its "microcache"). One record
// per thread, as get_perthread_info() gives it, is shared by all of a thread's textures, so a
// hit that reads four or five textures (glTF's base colour, normal, metal-roughness and
// emissive maps) misses it on nearly every lookup and goes to the main cache, a hash lookup
// with a clock read. Each thread here keeps a record per texture for the last few textures it
// read, so that a texture's neighbouring lookups find their tile again. The records belong to
// durer's texture system, which lives until the process exits (TextureCache above), and are
// destroyed with their thread.
OIIO::TextureSystem::Perthread* thread_info_for(OIIO::TextureSystem* system, OIIO::TextureSystem::TextureHandle* handle) {
  constexpr int kSlots = 8;
  struct Slots {
    OIIO::TextureSystem* system = nullptr;
    OIIO::TextureSystem::TextureHandle* handle[kSlots] = {};
    OIIO::TextureSystem::Perthread* info[kSlots] = {};
    uint64_t used[kSlots] = {};
    uint64_t clock = 0;
    ~Slots() {
      for (OIIO::TextureSystem::Perthread* p : info)
        if (p) system->destroy_thread_info(p);
    }
  };
  thread_local Slots slots;
  slots.system = system;
  int oldest = 0;
  for (int i = 0; i < kSlots; ++i) {
    if (slots.handle[i] == handle && slots.info[i]) {
      slots.used[i] = ++slots.clock;
      return slots.info[i];
    }
    if (slots.used[i] < slots.used[oldest]) oldest = i;
  }
  // The least recently used slot takes this texture; its record is reused as it is (a
  // record is not tied to a file: its cached tile is simply missed once).
  if (!slots.info[oldest]) slots.info[oldest] = system->create_thread_info();
  slots.handle[oldest] = handle;
  slots.used[oldest] = ++slots.clock;
  return slots.info[oldest];
}

class OiioTexture final : public Texture {
 public:
  OiioTexture(std::shared_ptr<TextureFile> file, OIIO::TextureSystem* system,
              OIIO::TextureSystem::TextureHandle* handle, int channels, const TextureSampling& s)
      : file_(std::move(file)), system_(system), handle_(handle), channels_(channels) {
    options_.swrap = oiio_wrap(s.wrap_s);
    options_.twrap = oiio_wrap(s.wrap_t);
    options_.interpmode = s.nearest ? OIIO::TextureOpt::InterpClosest : OIIO::TextureOpt::InterpBilinear;
    // Each pixel is supersampled by its camera rays, so one texel-sized lookup per ray at
    // level 0 is the filter; the file's smaller MIP levels are never read.
    options_.mipmode = OIIO::TextureOpt::MipModeNoMIP;
  }
  using Texture::lookup;
  TextureSample lookup(float s, float t) const override {
    OIIO::TextureOpt options = options_;  // texture() takes it by non-const reference
    float v[4] = {1, 1, 1, 1};
    system_->texture(handle_, thread_info_for(system_, handle_), options, s, t, 0, 0, 0, 0, channels_, v);
    switch (channels_) {
      case 1: return {Rgb(v[0], v[0], v[0]), 1.0f};
      case 2: return {Rgb(v[0], v[0], v[0]), v[1]};
      case 3: return {Rgb(v[0], v[1], v[2]), 1.0f};
      default: return {Rgb(v[0], v[1], v[2]), v[3]};
    }
  }

 private:
  std::shared_ptr<TextureFile> file_;
  OIIO::TextureSystem* system_;
  OIIO::TextureSystem::TextureHandle* handle_;
  int channels_;
  OIIO::TextureOpt options_;
};

// The texture file's spec as the cache reads it; false when the file is missing or unreadable.
bool readable_texture(const std::string& path, OIIO::ImageSpec& spec) {
  std::error_code error;
  if (!fs::is_regular_file(path, error)) return false;
  OIIO::ImageCache* cache = texture_cache().cache;
  const OIIO::ustring name(path);
  if (cache->get_imagespec(name, spec) && spec.tile_width > 0 && spec.nchannels >= 1 && spec.nchannels <= 4)
    return true;
  (void)cache->geterror();  // clear it: the file is written again
  cache->invalidate(name, true);
  return false;
}

std::string environment(const char* name) {
  const char* value = std::getenv(name);
  return value ? std::string(value) : std::string();
}

}  // namespace

std::string texture_file_folder() {
  if (std::string own = environment("DURER_TEXTURE_CACHE"); !own.empty()) return own;
  if (std::string xdg = environment("XDG_CACHE_HOME"); !xdg.empty()) return (fs::path(xdg) / "durer" / "textures").string();
  if (std::string home = environment("HOME"); !home.empty())
    return (fs::path(home) / ".cache" / "durer" / "textures").string();
  return (fs::temp_directory_path() / ("durer-textures-" + std::to_string(::getuid()))).string();
}

int default_texture_cache_megabytes() {
  const long pages = ::sysconf(_SC_PHYS_PAGES), page = ::sysconf(_SC_PAGE_SIZE);
  const long long physical_mb = pages > 0 && page > 0 ? (long long)pages * page / (1024 * 1024) : 0;
  return int(std::max<long long>(64, physical_mb / 16));
}

void set_texture_cache_megabytes(int mb) {
  if (mb < 1) throw std::invalid_argument("the texture cache must be at least 1 MB");
  TextureCache& tc = texture_cache();
  tc.megabytes = mb;
  tc.cache->attribute("max_memory_MB", float(mb));
}

int texture_cache_megabytes() { return texture_cache().megabytes; }

int64_t texture_cache_bytes_in_use() {
  long long bytes = 0;
  texture_cache().cache->getattribute("stat:cache_memory_used", OIIO::TypeDesc::INT64, &bytes);
  return int64_t(bytes);
}

std::shared_ptr<const Texture> texture_from_encoded_image(const std::string& key, const std::string& name_hint,
                                                           const unsigned char* data, size_t size, bool srgb,
                                                           const TextureSampling& sampling) {
  const std::string folder = texture_file_folder();
  char name[80];
  std::snprintf(name, sizeof name, "%016llx-%zu-%s-%s.tif", (unsigned long long)fnv1a(data, size), size,
                srgb ? "srgb" : "data", kTextureFileVersion);
  const std::string path = (fs::path(folder) / name).string();
  OIIO::ImageSpec spec;
  if (!readable_texture(path, spec)) {
    std::lock_guard<std::mutex> lock(conversion_mutex);
    if (!readable_texture(path, spec)) {
      OIIO::ImageBuf image = decode(name_hint, data, size, srgb);
      std::error_code error;
      fs::create_directories(folder, error);
      if (error)
        throw std::runtime_error("cannot create the texture folder " + folder + " (DURER_TEXTURE_CACHE): " +
                                 error.message());
      write_texture_file(image, path);
      if (!readable_texture(path, spec))
        throw std::runtime_error(path + ": the texture file just written cannot be read back");
    }
  }
  std::shared_ptr<TextureFile> file = open_texture_file(path);
  TextureCache& tc = texture_cache();
  OIIO::TextureSystem::TextureHandle* handle = tc.system->get_texture_handle(OIIO::ustring(path));
  if (!handle) throw std::runtime_error("the texture cache cannot open " + key + " (" + path + ")");
  return std::make_shared<OiioTexture>(std::move(file), tc.system, handle, spec.nchannels, sampling);
}

}  // namespace durer
