// PLY reader (ASCII, binary little- and big-endian): vertex positions, normals, colours
// and UVs; faces as index lists with optional per-corner texcoord lists (as VCG/MeshLab
// write them); tristrips (with -1 restarts) expanded to triangles. Elements and properties
// aplod does not use are skipped and named in a warning. Every count is checked against
// the bytes left before anything is allocated.
#include <algorithm>
#include <cstring>
#include <filesystem>
#include <map>

#include <glm/common.hpp>

#include "mesh/io/readers.h"
#include "prefilter/color.h"
#include "util/text_scan.h"

namespace aplod {

namespace {

enum class Type { Int8, UInt8, Int16, UInt16, Int32, UInt32, Float32, Float64 };

bool parseType(std::string_view name, Type& type) {
  static const std::map<std::string_view, Type> kTypes = {
      {"char", Type::Int8},     {"int8", Type::Int8},       {"uchar", Type::UInt8},    {"uint8", Type::UInt8},
      {"short", Type::Int16},   {"int16", Type::Int16},     {"ushort", Type::UInt16},  {"uint16", Type::UInt16},
      {"int", Type::Int32},     {"int32", Type::Int32},     {"uint", Type::UInt32},    {"uint32", Type::UInt32},
      {"float", Type::Float32}, {"float32", Type::Float32}, {"double", Type::Float64}, {"float64", Type::Float64}};
  const auto it = kTypes.find(name);
  if (it == kTypes.end()) return false;
  type = it->second;
  return true;
}

size_t typeSize(Type t) {
  switch (t) {
    case Type::Int8:
    case Type::UInt8:
      return 1;
    case Type::Int16:
    case Type::UInt16:
      return 2;
    case Type::Int32:
    case Type::UInt32:
    case Type::Float32:
      return 4;
    case Type::Float64:
      return 8;
  }
  return 1;
}

bool isFloat(Type t) { return t == Type::Float32 || t == Type::Float64; }

// The value that means "full intensity" for a colour stored in this type.
double colorScale(Type t) {
  switch (t) {
    case Type::UInt16:
    case Type::Int16:
      return 65535.0;
    case Type::Float32:
    case Type::Float64:
      return 1.0;
    default:
      return 255.0;
  }
}

// What aplod does with a property.
enum class Role { None, X, Y, Z, NX, NY, NZ, R, G, B, U, V, VertexIndices, TexCoords, TexNumber };

struct Property {
  std::string name;
  Type type = Type::Float32;
  bool is_list = false;
  Type count_type = Type::UInt8;
  Role role = Role::None;
};

struct Element {
  std::string name;
  size_t count = 0;
  std::vector<Property> properties;
};

Role vertexRole(std::string_view name) {
  static const std::map<std::string_view, Role> kRoles = {{"x", Role::X},
                                                          {"y", Role::Y},
                                                          {"z", Role::Z},
                                                          {"nx", Role::NX},
                                                          {"ny", Role::NY},
                                                          {"nz", Role::NZ},
                                                          {"red", Role::R},
                                                          {"green", Role::G},
                                                          {"blue", Role::B},
                                                          {"r", Role::R},
                                                          {"g", Role::G},
                                                          {"b", Role::B},
                                                          {"diffuse_red", Role::R},
                                                          {"diffuse_green", Role::G},
                                                          {"diffuse_blue", Role::B},
                                                          {"texture_u", Role::U},
                                                          {"texture_v", Role::V},
                                                          {"texture_s", Role::U},
                                                          {"texture_t", Role::V},
                                                          {"u", Role::U},
                                                          {"v", Role::V},
                                                          {"s", Role::U},
                                                          {"t", Role::V}};
  const auto it = kRoles.find(name);
  return it == kRoles.end() ? Role::None : it->second;
}

enum class Format { Ascii, BinaryLE, BinaryBE };

// Reads one value at a time from the body, ASCII tokens or binary scalars.
class BodyReader {
 public:
  BodyReader(std::string_view body, Format format) : rest_(body), format_(format) {}

  bool read(Type type, double& value) {
    if (format_ == Format::Ascii) {
      std::string_view token;
      return nextToken(rest_, token) && parseNumber(token, value);
    }
    const size_t size = typeSize(type);
    if (rest_.size() < size) return false;
    unsigned char b[8];
    std::memcpy(b, rest_.data(), size);
    if (format_ == Format::BinaryBE) std::reverse(b, b + size);
    rest_.remove_prefix(size);
    switch (type) {
      case Type::Int8:
        value = static_cast<int8_t>(b[0]);
        break;
      case Type::UInt8:
        value = b[0];
        break;
      case Type::Int16: {
        int16_t v;
        std::memcpy(&v, b, 2);
        value = v;
        break;
      }
      case Type::UInt16: {
        uint16_t v;
        std::memcpy(&v, b, 2);
        value = v;
        break;
      }
      case Type::Int32: {
        int32_t v;
        std::memcpy(&v, b, 4);
        value = v;
        break;
      }
      case Type::UInt32: {
        uint32_t v;
        std::memcpy(&v, b, 4);
        value = v;
        break;
      }
      case Type::Float32: {
        float v;
        std::memcpy(&v, b, 4);
        value = v;
        break;
      }
      case Type::Float64: {
        std::memcpy(&value, b, 8);
        break;
      }
    }
    return true;
  }

  size_t bytesLeft() const { return rest_.size(); }

 private:
  std::string_view rest_;
  Format format_;
};

// The fewest bytes one instance of the element can take, to refuse absurd counts early.
size_t minimumBytes(const Element& e, Format format) {
  size_t bytes = 0;
  for (const Property& p : e.properties)
    bytes += format == Format::Ascii ? 2 : (p.is_list ? typeSize(p.count_type) : typeSize(p.type));
  return std::max<size_t>(bytes, 1);
}

bool isIndex(double v, size_t vertex_count) {
  return v >= 0 && v < static_cast<double>(vertex_count) && v == static_cast<double>(static_cast<uint64_t>(v));
}

struct Header {
  Format format = Format::Ascii;
  std::vector<Element> elements;
  std::vector<std::string> texture_files;  // the TextureFile comments, in order
  std::string_view body;                   // the bytes after end_header
  std::vector<std::string> warnings;       // lines outside the standard, tolerated
};

// A "property TYPE NAME" or "property list COUNT_TYPE ITEM_TYPE NAME" line, after its keyword.
Result<Property> parseProperty(const std::string& path, const std::string& where, std::string_view rest) {
  Property p;
  std::string_view type;
  if (!nextToken(rest, type)) return fileError(path, where + "property without a type");
  if (type == "list") {
    std::string_view count_type, item_type;
    if (!nextToken(rest, count_type) || !nextToken(rest, item_type) || !parseType(count_type, p.count_type) ||
        !parseType(item_type, p.type) || isFloat(p.count_type))
      return fileError(path, where + "bad list property types");
    p.is_list = true;
  } else if (!parseType(type, p.type)) {
    return fileError(path, where + "unknown property type '" + std::string(type) + "'");
  }
  std::string_view name;
  if (!nextToken(rest, name)) return fileError(path, where + "property without a name");
  p.name = std::string(name);
  return p;
}

// One header line: false at end_header.
Result<bool> parseHeaderLine(const std::string& path, const std::string& where, std::string_view line, Header& h,
                             bool& have_format) {
  std::string_view rest = line, keyword;
  if (!nextToken(rest, keyword)) return true;
  if (keyword == "format") {
    std::string_view name;
    nextToken(rest, name);
    if (name == "ascii")
      h.format = Format::Ascii;
    else if (name == "binary_little_endian")
      h.format = Format::BinaryLE;
    else if (name == "binary_big_endian")
      h.format = Format::BinaryBE;
    else
      return fileError(path, where + "unknown format '" + std::string(name) + "'");
    have_format = true;
  } else if (keyword == "comment") {
    std::string_view key;
    if (nextToken(rest, key) && key == "TextureFile") h.texture_files.emplace_back(trim(rest));
  } else if (keyword == "obj_info") {
  } else if (keyword == "element") {
    std::string_view name, count;
    long long n;
    if (!nextToken(rest, name) || !nextToken(rest, count) || !parseInteger(count, n) || n < 0)
      return fileError(path, where + "an element needs a name and a non-negative count");
    if (static_cast<unsigned long long>(n) > kMaxElements) return fileError(path, where + "element count too large");
    h.elements.push_back({std::string(name), static_cast<size_t>(n), {}});
  } else if (keyword == "property") {
    if (h.elements.empty()) return fileError(path, where + "property before any element");
    auto property = parseProperty(path, where, rest);
    if (!property) return property.error();
    h.elements.back().properties.push_back(std::move(property).value());
  } else if (keyword == "end_header") {
    return false;
  } else {
    // Outside the standard, as Blender's "Created by Blender ..." line: said, not fatal (the
    // format line, the elements and end_header are still required).
    h.warnings.push_back(where + "unknown header keyword '" + std::string(keyword) + "' ignored");
  }
  return true;
}

Result<Header> parseHeader(const std::string& path, std::string_view bytes) {
  LineReader reader(bytes);
  std::string_view line;
  if (!reader.next(line) || trim(line) != "ply") return fileError(path, "not a PLY file (no 'ply' magic line)");
  Header h;
  bool have_format = false, have_end = false;
  while (!have_end && reader.next(line)) {
    auto more =
        parseHeaderLine(path, "header line " + std::to_string(reader.lineNumber()) + ": ", line, h, have_format);
    if (!more) return more.error();
    have_end = !more.value();
  }
  if (!have_format) return fileError(path, "PLY header has no format line");
  if (!have_end) return fileError(path, "PLY header has no end_header (truncated file?)");
  h.body = reader.rest();
  return h;
}

// Gives each property of the vertex and face elements its role, and warns of the rest.
// Returns the vertex element.
Result<const Element*> assignRoles(const std::string& path, std::vector<Element>& elements,
                                   std::vector<std::string>& warnings) {
  const Element* vertex_element = nullptr;
  for (Element& e : elements) {
    const bool is_vertex = e.name == "vertex", is_face = e.name == "face" || e.name == "tristrips";
    if (is_vertex) vertex_element = &e;
    std::vector<std::string> unused;
    for (Property& p : e.properties) {
      if (is_vertex && !p.is_list) p.role = vertexRole(p.name);
      if (is_face && p.is_list && (p.name == "vertex_indices" || p.name == "vertex_index"))
        p.role = Role::VertexIndices;
      if (e.name == "face" && p.is_list && p.name == "texcoord") p.role = Role::TexCoords;
      // MeshLab's index into the TextureFile comments: the face's material.
      if (e.name == "face" && !p.is_list && p.name == "texnumber") p.role = Role::TexNumber;
      if (p.role == Role::None && (is_vertex || is_face)) unused.push_back(p.name);
    }
    if (!is_vertex && !is_face && e.count > 0)
      warnings.push_back("ignored element '" + e.name + "' (" + std::to_string(e.count) + ")");
    if (!unused.empty()) {
      std::string names;
      for (const std::string& n : unused) names += (names.empty() ? "" : ", ") + n;
      warnings.push_back("ignored " + e.name + " properties: " + names);
    }
  }
  if (!vertex_element) return fileError(path, "PLY has no vertex element");
  return vertex_element;
}

// The body, element by element, ASCII or binary (BodyReader reads either), into the mesh.
class PlyBody {
 public:
  PlyBody(const std::string& path, const Header& header, const Element& vertices, RawMesh& mesh)
      : path_(path), header_(header), vertices_(vertices), mesh_(mesh), body_(header.body, header.format) {
    auto hasRole = [&](Role r) {
      return std::any_of(vertices.properties.begin(), vertices.properties.end(),
                         [r](const Property& p) { return p.role == r; });
    };
    has_xyz_ = hasRole(Role::X) && hasRole(Role::Y) && hasRole(Role::Z);
    has_normals_ = hasRole(Role::NX) && hasRole(Role::NY) && hasRole(Role::NZ);
    has_colors_ = hasRole(Role::R) && hasRole(Role::G) && hasRole(Role::B);
    has_uvs_ = hasRole(Role::U) && hasRole(Role::V);
    for (const Element& e : header.elements)
      if (e.name == "face")
        for (const Property& p : e.properties) has_texnumber_ = has_texnumber_ || p.role == Role::TexNumber;
    // A texnumber is a material only where there are textures to choose from.
    has_texnumber_ = has_texnumber_ && header.texture_files.size() > 1;
  }

  Result<void> read(const ProgressFn& progress) {
    if (!has_xyz_) return fileError(path_, "PLY vertex element lacks x, y or z");
    size_t total = 0, done = 0;
    for (const Element& e : header_.elements) total += e.count;
    for (const Element& e : header_.elements) {
      if (e.count > body_.bytesLeft() / minimumBytes(e, header_.format) + 1)
        return fileError(path_, "declares " + std::to_string(e.count) + " " + e.name + " elements but only " +
                                    std::to_string(body_.bytesLeft()) + " bytes follow (truncated file?)");
      if (&e == &vertices_) reserveVertices(e.count);
      for (size_t i = 0; i < e.count; ++i) {
        if (progress && (++done & 0xFFFF) == 0) progress(0.9 * static_cast<double>(done) / total);
        if (auto ok = readItem(e, i); !ok) return ok;
        if (&e == &vertices_) {
          addVertex();
        } else if (e.name == "face") {
          if (auto ok = addFace(i); !ok) return ok;
        } else if (e.name == "tristrips") {
          addStrips();
        }
      }
    }
    if (clamped_colors_)
      mesh_.warnings.push_back(std::to_string(clamped_colors_) + " vertex colours outside [0, 1] were clamped");
    if (strip_degenerates_)
      mesh_.warnings.push_back("tristrips expanded; " + std::to_string(strip_degenerates_) +
                               " joining triangles dropped");
    return {};
  }

 private:
  void reserveVertices(size_t count) {
    mesh_.positions.reserve(count);
    if (has_normals_) mesh_.normals.reserve(count);
    if (has_colors_) mesh_.colors.reserve(count);
    if (has_uvs_) mesh_.vertex_uvs.reserve(count);
  }

  // Item i of element e: its scalars by role, its vertex indices and texcoords.
  Result<void> readItem(const Element& e, size_t i) {
    std::fill(std::begin(v_), std::end(v_), 0.0);
    color_scale_ = glm::dvec3(1.0);
    polygon_.clear();
    texcoords_.clear();
    const bool is_strips = e.name == "tristrips";
    for (const Property& p : e.properties) {
      auto truncated = [&] {
        return fileError(path_, "truncated or malformed at " + e.name + " " + std::to_string(i) + " of " +
                                    std::to_string(e.count) + " (property '" + p.name + "')");
      };
      if (!p.is_list) {
        double value;
        if (!body_.read(p.type, value)) return truncated();
        if (p.role != Role::None) v_[static_cast<int>(p.role)] = value;
        if (p.role == Role::R) color_scale_.x = colorScale(p.type);
        if (p.role == Role::G) color_scale_.y = colorScale(p.type);
        if (p.role == Role::B) color_scale_.z = colorScale(p.type);
        continue;
      }
      double count;
      if (!body_.read(p.count_type, count)) return truncated();
      if (!(count >= 0) || count != static_cast<double>(static_cast<uint64_t>(count)) ||
          count * (header_.format == Format::Ascii ? 2 : typeSize(p.type)) > static_cast<double>(body_.bytesLeft()) + 1)
        return truncated();
      const size_t n = static_cast<size_t>(count);
      for (size_t k = 0; k < n; ++k) {
        double item;
        if (!body_.read(p.type, item)) return truncated();
        if (p.role == Role::VertexIndices) {
          if (is_strips && item == -1) {
            polygon_.push_back(UINT32_MAX);
            continue;
          }
          if (!isIndex(item, vertices_.count))
            return fileError(path_, e.name + " " + std::to_string(i) + ": vertex index " +
                                        std::to_string(static_cast<long long>(item)) + " is out of range (" +
                                        std::to_string(vertices_.count) + " vertices)");
          polygon_.push_back(static_cast<uint32_t>(item));
        } else if (p.role == Role::TexCoords) {
          if (k % 2 == 0)
            texcoords_.emplace_back(static_cast<float>(item), 0.0f);
          else
            texcoords_.back().y = static_cast<float>(item);
        }
      }
    }
    return {};
  }

  void addVertex() {
    mesh_.positions.emplace_back(v_[int(Role::X)], v_[int(Role::Y)], v_[int(Role::Z)]);
    if (has_normals_) mesh_.normals.emplace_back(v_[int(Role::NX)], v_[int(Role::NY)], v_[int(Role::NZ)]);
    if (has_uvs_) mesh_.vertex_uvs.emplace_back(v_[int(Role::U)], v_[int(Role::V)]);
    if (has_colors_) {
      glm::dvec3 c = glm::dvec3(v_[int(Role::R)], v_[int(Role::G)], v_[int(Role::B)]) / color_scale_;
      const glm::dvec3 clamped = glm::clamp(c, 0.0, 1.0);
      clamped_colors_ += !(clamped == c);
      mesh_.colors.push_back(srgbToLinear(glm::vec3(clamped)));
    }
  }

  Result<void> addFace(size_t i) {
    if (polygon_.size() < 3)
      return fileError(path_, "face " + std::to_string(i) + " has " + std::to_string(polygon_.size()) +
                                  " vertices (needs 3 or more)");
    if (!texcoords_.empty() && texcoords_.size() != polygon_.size())
      return fileError(path_, "face " + std::to_string(i) + ": texcoord list has " +
                                  std::to_string(2 * texcoords_.size()) + " values for " +
                                  std::to_string(polygon_.size()) + " corners");
    if (mesh_.corners.size() + polygon_.size() > kMaxElements) return fileError(path_, "too many face corners");
    if (!texcoords_.empty()) {
      if (mesh_.corner_uvs.size() != mesh_.corners.size())
        return fileError(path_, "face " + std::to_string(i) + " has texcoords but earlier faces do not");
      mesh_.corner_uvs.insert(mesh_.corner_uvs.end(), texcoords_.begin(), texcoords_.end());
    } else if (!mesh_.corner_uvs.empty()) {
      return fileError(path_, "face " + std::to_string(i) + " has no texcoords but earlier faces do");
    }
    mesh_.addPolygon(polygon_.data(), polygon_.size());
    if (has_texnumber_) {
      const double t = v_[int(Role::TexNumber)];
      if (!isIndex(t, header_.texture_files.size()))
        return fileError(path_, "face " + std::to_string(i) + ": texnumber " +
                                    std::to_string(static_cast<long long>(t)) +
                                    " names no TextureFile comment (the header has " +
                                    std::to_string(header_.texture_files.size()) + ")");
      mesh_.face_materials.push_back(static_cast<uint32_t>(t));
    }
    return {};
  }

  // Triangle k of a strip is (s[k], s[k+1], s[k+2]), every other one reversed so that all
  // keep the strip's winding; -1 restarts the strip. Repeated indices are the strip's own
  // joins, not faces.
  void addStrips() {
    polygon_.push_back(UINT32_MAX);
    strip_.clear();
    for (uint32_t index : polygon_) {
      if (index != UINT32_MAX) {
        strip_.push_back(index);
        continue;
      }
      for (size_t k = 0; k + 2 < strip_.size(); ++k) {
        uint32_t tri[3] = {strip_[k], strip_[k + 1], strip_[k + 2]};
        if (k % 2 == 1) std::swap(tri[0], tri[1]);
        if (tri[0] == tri[1] || tri[1] == tri[2] || tri[0] == tri[2]) {
          ++strip_degenerates_;
          continue;
        }
        mesh_.addPolygon(tri, 3);
        if (has_texnumber_) mesh_.face_materials.push_back(0);  // strips name no material
      }
      strip_.clear();
    }
  }

  const std::string& path_;
  const Header& header_;
  const Element& vertices_;
  RawMesh& mesh_;
  BodyReader body_;
  bool has_xyz_ = false, has_normals_ = false, has_colors_ = false, has_uvs_ = false, has_texnumber_ = false;
  double v_[16] = {};  // the current item's scalars, by Role
  glm::dvec3 color_scale_{1.0};
  std::vector<uint32_t> polygon_, strip_;
  std::vector<glm::vec2> texcoords_;
  size_t clamped_colors_ = 0, strip_degenerates_ = 0;
};

}  // namespace

Result<RawMesh> readPly(const std::string& path, std::string_view bytes, const ProgressFn& progress) {
  auto header = parseHeader(path, bytes);
  if (!header) return header.error();
  Header& h = header.value();
  RawMesh mesh;
  mesh.format = h.format == Format::Ascii      ? "PLY ascii"
                : h.format == Format::BinaryLE ? "PLY binary little-endian"
                                               : "PLY binary big-endian";
  // One material per TextureFile comment (an empty one: a material without a texture, as
  // aplod writes it); the faces' texnumber picks theirs.
  for (const std::string& file : h.texture_files) {
    RawMaterial& m = mesh.materials.emplace_back();
    m.name = std::filesystem::path(file).stem().string();
    if (!file.empty()) m.texture_path = (std::filesystem::path(path).parent_path() / file).string();
  }
  mesh.warnings = h.warnings;
  auto vertices = assignRoles(path, h.elements, mesh.warnings);
  if (!vertices) return vertices.error();
  PlyBody body(path, h, *vertices.value(), mesh);
  if (auto ok = body.read(progress); !ok) return ok.error();
  reportProgress(progress, 1.0);
  return mesh;
}

}  // namespace aplod
