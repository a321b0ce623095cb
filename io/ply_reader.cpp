#include "io/ply_reader.h"


#include <charconv>
#include <cmath>
#include <cstring>
#include <limits>
#include <type_traits>

#include <spdlog/spdlog.h>

#include "io/escaped_text.h"
#include "io/mapped_file.h"
#include "io/scene_error.h"

namespace durer {
namespace {

// Types as the PLY header names them; both the 1994 names (uchar) and the sized ones (uint8).
enum class PlyType : uint8_t { Int8, UInt8, Int16, UInt16, Int32, UInt32, Float32, Float64 };

size_t type_size(PlyType t) {
  switch (t) {
    case PlyType::Int8:
    case PlyType::UInt8:
      return 1;
    case PlyType::Int16:
    case PlyType::UInt16:
      return 2;
    case PlyType::Int32:
    case PlyType::UInt32:
    case PlyType::Float32:
      return 4;
    case PlyType::Float64:
      return 8;
  }
  return 1;
}

bool parse_type(std::string_view name, PlyType& t) {
  struct Named {
    const char* name;
    PlyType type;
  };
  static const Named kTypes[] = {
      {"char", PlyType::Int8},     {"int8", PlyType::Int8},       {"uchar", PlyType::UInt8},
      {"uint8", PlyType::UInt8},   {"short", PlyType::Int16},     {"int16", PlyType::Int16},
      {"ushort", PlyType::UInt16}, {"uint16", PlyType::UInt16},   {"int", PlyType::Int32},
      {"int32", PlyType::Int32},   {"uint", PlyType::UInt32},     {"uint32", PlyType::UInt32},
      {"float", PlyType::Float32}, {"float32", PlyType::Float32}, {"double", PlyType::Float64},
      {"float64", PlyType::Float64}};
  for (const Named& n : kTypes)
    if (name == n.name) {
      t = n.type;
      return true;
    }
  return false;
}

bool is_integer(PlyType t) { return t != PlyType::Float32 && t != PlyType::Float64; }

// What a vertex property means to durer.
enum class Role : uint8_t { None, X, Y, Z, NX, NY, NZ, U, V };

Role vertex_role(const std::string& name) {
  if (name == "x") return Role::X;
  if (name == "y") return Role::Y;
  if (name == "z") return Role::Z;
  if (name == "nx") return Role::NX;
  if (name == "ny") return Role::NY;
  if (name == "nz") return Role::NZ;
  if (name == "u" || name == "s" || name == "texture_u" || name == "texture_s") return Role::U;
  if (name == "v" || name == "t" || name == "texture_v" || name == "texture_t") return Role::V;
  return Role::None;
}

struct Property {
  std::string name;
  PlyType type = PlyType::Float32;
  bool is_list = false;
  PlyType count_type = PlyType::UInt8;
};

struct Element {
  std::string name;
  uint64_t count = 0;
  std::vector<Property> properties;
  int line = 0;
};

enum class Format { Ascii, BinaryLittleEndian, BinaryBigEndian };

struct Header {
  Format format = Format::Ascii;
  std::vector<Element> elements;
  size_t body_offset = 0;
};

std::vector<std::string_view> split_words(std::string_view line) {
  std::vector<std::string_view> words;
  size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
    const size_t start = i;
    while (i < line.size() && line[i] != ' ' && line[i] != '\t') ++i;
    if (i > start) words.push_back(line.substr(start, i - start));
  }
  return words;
}

Header parse_header(std::string_view data, const std::string& source) {
  Header header;
  size_t pos = 0;
  int line_number = 0;
  bool have_format = false;
  auto fail = [&](const std::string& message) { throw SceneError(source, line_number, message); };
  while (true) {
    const size_t eol = pos < data.size() ? data.find('\n', pos) : std::string_view::npos;
    if (eol == std::string_view::npos) {
      const bool started = line_number >= 1;
      line_number = 0;
      fail(started ? "the header has no end_header" : "not a PLY file (no header line 'ply')");
    }
    std::string_view line = data.substr(pos, eol - pos);
    pos = eol + 1;
    ++line_number;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    if (line_number == 1) {
      if (line != "ply") fail("not a PLY file (the first line is not 'ply')");
      continue;
    }
    const auto words = split_words(line);
    if (words.empty()) continue;
    const std::string_view key = words[0];
    if (key == "comment" || key == "obj_info") continue;
    if (key == "end_header") break;
    if (key == "format") {
      if (words.size() != 3) fail("expected 'format TYPE 1.0'");
      if (words[1] == "ascii") header.format = Format::Ascii;
      else if (words[1] == "binary_little_endian") header.format = Format::BinaryLittleEndian;
      else if (words[1] == "binary_big_endian") header.format = Format::BinaryBigEndian;
      else fail("unknown format '" + std::string(words[1]) + "'");
      if (words[2] != "1.0") fail("unsupported PLY version " + std::string(words[2]));
      have_format = true;
    } else if (key == "element") {
      if (words.size() != 3) fail("expected 'element NAME COUNT'");
      Element e;
      e.name = std::string(words[1]);
      e.line = line_number;
      const auto [end, ec] = std::from_chars(words[2].data(), words[2].data() + words[2].size(), e.count);
      if (ec != std::errc() || end != words[2].data() + words[2].size())
        fail("element count '" + std::string(words[2]) + "' is not a non-negative integer");
      header.elements.push_back(std::move(e));
    } else if (key == "property") {
      if (header.elements.empty()) fail("a property before any element");
      Property p;
      if (words.size() == 5 && words[1] == "list") {
        p.is_list = true;
        if (!parse_type(words[2], p.count_type)) fail("unknown type '" + std::string(words[2]) + "'");
        if (!parse_type(words[3], p.type)) fail("unknown type '" + std::string(words[3]) + "'");
        if (!is_integer(p.count_type)) fail("a list's count must have an integer type");
        p.name = std::string(words[4]);
      } else if (words.size() == 3) {
        if (!parse_type(words[1], p.type)) fail("unknown type '" + std::string(words[1]) + "'");
        p.name = std::string(words[2]);
      } else {
        fail("expected 'property TYPE NAME' or 'property list COUNT_TYPE TYPE NAME'");
      }
      header.elements.back().properties.push_back(std::move(p));
    } else {
      // Some writers put free text in the header without 'comment' (Blender 2.47: "Created by
      // Blender3D 247 ..."); assimp reads such a line as a comment, and so does durer, aloud.
      spdlog::warn("{}:{}: header line '{}' starts with no PLY keyword; read as a comment", source, line_number,
                   escape_unprintable(line));
    }
  }
  if (!have_format) throw SceneError(source, 2, "the header has no format line");
  header.body_offset = pos;
  return header;
}

// Sequential reads from the body, in either binary byte order or as ASCII tokens.
class BinaryCursor {
 public:
  BinaryCursor(const char* begin, const char* end, bool swap, const std::string& source)
      : p_(begin), end_(end), swap_(swap), source_(source) {}

  size_t remaining() const { return size_t(end_ - p_); }
  void need(size_t n) const {
    if (remaining() < n) throw SceneError(source_, 0, "the file ends in the middle of its data (truncated?)");
  }
  void skip(size_t n) {
    need(n);
    p_ += n;
  }
  // Callers check need() first.
  double real(PlyType t) { return load<double>(t); }
  int64_t integer(PlyType t) { return load<int64_t>(t); }

 private:
  template <typename T>
  T raw() {
    unsigned char bytes[sizeof(T)];
    std::memcpy(bytes, p_, sizeof(T));
    p_ += sizeof(T);
    if (swap_)
      for (size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(bytes[i], bytes[sizeof(T) - 1 - i]);
    T v;
    std::memcpy(&v, bytes, sizeof(T));
    return v;
  }
  template <typename Out>
  Out load(PlyType t) {
    switch (t) {
      case PlyType::Int8: return Out(raw<int8_t>());
      case PlyType::UInt8: return Out(raw<uint8_t>());
      case PlyType::Int16: return Out(raw<int16_t>());
      case PlyType::UInt16: return Out(raw<uint16_t>());
      case PlyType::Int32: return Out(raw<int32_t>());
      case PlyType::UInt32: return Out(raw<uint32_t>());
      case PlyType::Float32: {
        const float f = raw<float>();
        // A float index would be a malformed file; keep the cast defined.
        if constexpr (std::is_integral_v<Out>) return std::isfinite(f) && std::fabs(f) < 9e18f ? Out(f) : Out(-1);
        return Out(f);
      }
      case PlyType::Float64: {
        const double d = raw<double>();
        if constexpr (std::is_integral_v<Out>) return std::isfinite(d) && std::fabs(d) < 9e18 ? Out(d) : Out(-1);
        return Out(d);
      }
    }
    return Out(0);
  }

  const char* p_;
  const char* end_;
  bool swap_;
  const std::string& source_;
};

class AsciiCursor {
 public:
  AsciiCursor(const char* begin, const char* end, int first_line, const std::string& source)
      : p_(begin), end_(end), line_(first_line), source_(source) {}

  size_t remaining() const { return size_t(end_ - p_); }
  [[noreturn]] void fail(const std::string& message) const { throw SceneError(source_, line_, message); }

  std::string_view token() {
    while (p_ < end_ && (*p_ == ' ' || *p_ == '\t' || *p_ == '\r' || *p_ == '\n')) {
      if (*p_ == '\n') ++line_;
      ++p_;
    }
    if (p_ == end_) fail("the file ends in the middle of its data (truncated?)");
    const char* start = p_;
    while (p_ < end_ && *p_ != ' ' && *p_ != '\t' && *p_ != '\r' && *p_ != '\n') ++p_;
    return {start, size_t(p_ - start)};
  }
  double real() {
    std::string_view t = token();
    if (!t.empty() && t[0] == '+') t.remove_prefix(1);  // from_chars does not take a '+'
    double v;
    const auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
    if (ec != std::errc() || end != t.data() + t.size()) fail("'" + std::string(t) + "' is not a number");
    return v;
  }
  int64_t integer() {
    std::string_view t = token();
    if (!t.empty() && t[0] == '+') t.remove_prefix(1);
    int64_t v;
    const auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
    if (ec != std::errc() || end != t.data() + t.size()) fail("'" + std::string(t) + "' is not an integer");
    return v;
  }
  void skip() { token(); }
  int line() const { return line_; }

 private:
  const char* p_;
  const char* end_;
  int line_;
  const std::string& source_;
};

// A reservation no larger than the data could hold, so a header that claims billions of
// records fails on the data rather than on an allocation.
size_t plausible(uint64_t count, size_t remaining_bytes, size_t min_bytes_per_record) {
  return size_t(std::min<uint64_t>(count, remaining_bytes / std::max<size_t>(min_bytes_per_record, 1)));
}

struct Builder {
  PolygonMesh mesh;
  uint64_t vertex_count = 0;
  bool have_normals = false, have_uvs = false;
  uint64_t max_index = 0;
  bool any_index = false;
  size_t dropped_faces = 0;

  // After the face's n indices are stored.
  void add_face_size(uint32_t n) {
    if (n != 3 && mesh.face_sizes.empty()) {
      // The first face that is not a triangle: from here on, sizes are kept for every face.
      mesh.face_sizes.assign((mesh.face_indices.size() - n) / 3, 3u);
      mesh.face_sizes.push_back(n);
    } else if (!mesh.face_sizes.empty()) {
      mesh.face_sizes.push_back(n);
    }
  }
};

struct VertexLayout {
  std::vector<Role> roles;
  bool has_x = false, has_y = false, has_z = false, normals = false, uvs = false;
};

VertexLayout vertex_layout(const Element& e, const std::string& source) {
  VertexLayout layout;
  bool nx = false, ny = false, nz = false, u = false, v = false;
  for (const Property& p : e.properties) {
    const Role r = p.is_list ? Role::None : vertex_role(p.name);
    layout.roles.push_back(r);
    layout.has_x |= r == Role::X;
    layout.has_y |= r == Role::Y;
    layout.has_z |= r == Role::Z;
    nx |= r == Role::NX;
    ny |= r == Role::NY;
    nz |= r == Role::NZ;
    u |= r == Role::U;
    v |= r == Role::V;
  }
  if (!(layout.has_x && layout.has_y && layout.has_z))
    throw SceneError(source, e.line, "element vertex lacks one of the properties x, y, z");
  layout.normals = nx && ny && nz;
  layout.uvs = u && v;
  return layout;
}

void store_vertex_value(Role role, double value, Vec3& p, Vec3& n, float uv[2]) {
  switch (role) {
    case Role::X: p.x = float(value); break;
    case Role::Y: p.y = float(value); break;
    case Role::Z: p.z = float(value); break;
    case Role::NX: n.x = float(value); break;
    case Role::NY: n.y = float(value); break;
    case Role::NZ: n.z = float(value); break;
    case Role::U: uv[0] = float(value); break;
    case Role::V: uv[1] = float(value); break;
    case Role::None: break;
  }
}

void finish_vertex(Builder& b, const VertexLayout& layout, const Vec3& p, const Vec3& n, const float uv[2],
                   const std::string& source, int line) {
  if (!is_finite(p))
    throw SceneError(source, line, "vertex " + std::to_string(b.mesh.positions.size()) + " has a non-finite coordinate");
  b.mesh.positions.push_back(p);
  if (layout.normals) b.mesh.normals.push_back(n);
  if (layout.uvs) b.mesh.uvs.insert(b.mesh.uvs.end(), {uv[0], uv[1]});
}

int face_list_property(const Element& e) {
  for (size_t i = 0; i < e.properties.size(); ++i)
    if (e.properties[i].is_list && (e.properties[i].name == "vertex_indices" || e.properties[i].name == "vertex_index"))
      return int(i);
  return -1;
}

void add_face_index(Builder& b, int64_t index, const std::string& source, int line) {
  if (index < 0 || uint64_t(index) > std::numeric_limits<uint32_t>::max())
    throw SceneError(source, line, "face index " + std::to_string(index) + " is out of range");
  b.max_index = std::max(b.max_index, uint64_t(index));
  b.any_index = true;
  b.mesh.face_indices.push_back(uint32_t(index));
}

void read_binary_body(const Header& header, std::string_view data, const std::string& source, Builder& b) {
  const bool host_little = [] {
    const uint16_t one = 1;
    unsigned char c;
    std::memcpy(&c, &one, 1);
    return c == 1;
  }();
  const bool file_little = header.format == Format::BinaryLittleEndian;
  BinaryCursor in(data.data() + header.body_offset, data.data() + data.size(), host_little != file_little, source);
  for (const Element& e : header.elements) {
    size_t fixed_bytes = 0;  // bytes of the scalar properties, plus one count per list
    bool has_list = false;
    for (const Property& p : e.properties) {
      fixed_bytes += p.is_list ? type_size(p.count_type) : type_size(p.type);
      has_list |= p.is_list;
    }
    if (e.name == "vertex") {
      const VertexLayout layout = vertex_layout(e, source);
      const size_t n = plausible(e.count, in.remaining(), fixed_bytes);
      b.mesh.positions.reserve(n);
      if (layout.normals) b.mesh.normals.reserve(n);
      if (layout.uvs) b.mesh.uvs.reserve(2 * n);
      for (uint64_t i = 0; i < e.count; ++i) {
        Vec3 p, nrm;
        float uv[2] = {0, 0};
        if (!has_list) in.need(fixed_bytes);
        for (size_t k = 0; k < e.properties.size(); ++k) {
          const Property& prop = e.properties[k];
          if (prop.is_list) {
            in.need(type_size(prop.count_type));
            const int64_t count = in.integer(prop.count_type);
            if (count < 0) throw SceneError(source, 0, "negative list length in element vertex");
            in.skip(size_t(count) * type_size(prop.type));
            continue;
          }
          if (has_list) in.need(type_size(prop.type));
          store_vertex_value(layout.roles[k], in.real(prop.type), p, nrm, uv);
        }
        finish_vertex(b, layout, p, nrm, uv, source, 0);
      }
      b.vertex_count += e.count;
      b.have_normals = layout.normals;
      b.have_uvs = layout.uvs;
    } else if (e.name == "face" && face_list_property(e) >= 0) {
      const int list = face_list_property(e);
      const Property& lp = e.properties[size_t(list)];
      const size_t n = plausible(e.count, in.remaining(), fixed_bytes);
      b.mesh.face_indices.reserve(3 * n);
      for (uint64_t i = 0; i < e.count; ++i) {
        for (size_t k = 0; k < e.properties.size(); ++k) {
          const Property& prop = e.properties[k];
          if (!prop.is_list) {
            in.skip(type_size(prop.type));
            continue;
          }
          in.need(type_size(prop.count_type));
          const int64_t count = in.integer(prop.count_type);
          if (count < 0) throw SceneError(source, 0, "negative list length in element face");
          if (int(k) != list) {
            in.skip(size_t(count) * type_size(prop.type));
            continue;
          }
          in.need(size_t(count) * type_size(lp.type));
          if (count < 3) {
            in.skip(size_t(count) * type_size(lp.type));
            ++b.dropped_faces;
            continue;
          }
          for (int64_t j = 0; j < count; ++j) add_face_index(b, in.integer(lp.type), source, 0);
          b.add_face_size(uint32_t(count));
        }
      }
    } else if (e.properties.empty()) {
      continue;
    } else if (!has_list) {
      if (e.count > in.remaining() / fixed_bytes) in.need(std::numeric_limits<size_t>::max());
      in.skip(size_t(e.count) * fixed_bytes);
    } else {
      for (uint64_t i = 0; i < e.count; ++i)
        for (const Property& prop : e.properties) {
          if (!prop.is_list) {
            in.skip(type_size(prop.type));
            continue;
          }
          in.need(type_size(prop.count_type));
          const int64_t count = in.integer(prop.count_type);
          if (count < 0) throw SceneError(source, 0, "negative list length in element " + e.name);
          in.skip(size_t(count) * type_size(prop.type));
        }
    }
  }
}

void read_ascii_body(const Header& header, std::string_view data, const std::string& source, Builder& b,
                     int first_line) {
  AsciiCursor in(data.data() + header.body_offset, data.data() + data.size(), first_line, source);
  for (const Element& e : header.elements) {
    // Every value takes at least two characters ("0 ").
    const size_t min_chars = 2 * std::max<size_t>(e.properties.size(), 1);
    if (e.properties.empty()) continue;
    if (e.name == "vertex") {
      const VertexLayout layout = vertex_layout(e, source);
      const size_t n = plausible(e.count, in.remaining(), min_chars);
      b.mesh.positions.reserve(n);
      if (layout.normals) b.mesh.normals.reserve(n);
      if (layout.uvs) b.mesh.uvs.reserve(2 * n);
      for (uint64_t i = 0; i < e.count; ++i) {
        Vec3 p, nrm;
        float uv[2] = {0, 0};
        for (size_t k = 0; k < e.properties.size(); ++k) {
          const Property& prop = e.properties[k];
          if (prop.is_list) {
            const int64_t count = in.integer();
            if (count < 0) in.fail("negative list length");
            for (int64_t j = 0; j < count; ++j) in.skip();
          } else if (layout.roles[k] == Role::None) {
            in.skip();
          } else {
            store_vertex_value(layout.roles[k], in.real(), p, nrm, uv);
          }
        }
        finish_vertex(b, layout, p, nrm, uv, source, in.line());
      }
      b.vertex_count += e.count;
      b.have_normals = layout.normals;
      b.have_uvs = layout.uvs;
    } else if (e.name == "face" && face_list_property(e) >= 0) {
      const int list = face_list_property(e);
      b.mesh.face_indices.reserve(3 * plausible(e.count, in.remaining(), min_chars + 6));
      for (uint64_t i = 0; i < e.count; ++i) {
        for (size_t k = 0; k < e.properties.size(); ++k) {
          const Property& prop = e.properties[k];
          if (!prop.is_list) {
            in.skip();
            continue;
          }
          const int64_t count = in.integer();
          if (count < 0) in.fail("negative list length");
          if (int(k) != list || count < 3) {
            for (int64_t j = 0; j < count; ++j) in.skip();
            if (int(k) == list) ++b.dropped_faces;
            continue;
          }
          if (uint64_t(count) > in.remaining()) in.fail("a face list longer than the rest of the file");
          for (int64_t j = 0; j < count; ++j) add_face_index(b, in.integer(), source, in.line());
          b.add_face_size(uint32_t(count));
        }
      }
    } else {
      for (uint64_t i = 0; i < e.count; ++i)
        for (const Property& prop : e.properties) {
          if (!prop.is_list) {
            in.skip();
            continue;
          }
          const int64_t count = in.integer();
          if (count < 0) in.fail("negative list length");
          if (uint64_t(count) > in.remaining()) in.fail("a list longer than the rest of the file");
          for (int64_t j = 0; j < count; ++j) in.skip();
        }
    }
  }
}

int count_lines(std::string_view text) {
  int n = 0;
  for (char c : text) n += c == '\n';
  return n;
}

}  // namespace

PolygonMesh read_ply(std::string_view data, const std::string& source) {
  const Header header = parse_header(data, source);
  int vertex_elements = 0;
  for (const Element& e : header.elements) {
    if (e.name == "vertex") ++vertex_elements;
    if (e.name == "vertex" && e.count > std::numeric_limits<uint32_t>::max())
      throw SceneError(source, e.line, "more than 2^32 vertices");
  }
  if (vertex_elements != 1) throw SceneError(source, 0, "expected one element vertex");
  Builder b;
  if (header.format == Format::Ascii)
    read_ascii_body(header, data, source, b, count_lines(data.substr(0, header.body_offset)) + 1);
  else
    read_binary_body(header, data, source, b);
  if (b.any_index && b.max_index >= b.vertex_count)
    throw SceneError(source, 0,
                     "a face refers to vertex " + std::to_string(b.max_index) + " of " + std::to_string(b.vertex_count));
  return std::move(b.mesh);
}

PolygonMesh read_ply_file(const std::string& path) {
  const MappedFile file(path);
  return read_ply(file.bytes(), path);
}

}  // namespace durer
