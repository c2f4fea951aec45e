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
#include "util/text_scan.h"
#include "prefilter/color.h"

namespace aplod {

namespace {

enum class Type { Int8, UInt8, Int16, UInt16, Int32, UInt32, Float32, Float64 };

bool parseType(std::string_view name, Type& type) {
  static const std::map<std::string_view, Type> kTypes = {
      {"char", Type::Int8},     {"int8", Type::Int8},     {"uchar", Type::UInt8},    {"uint8", Type::UInt8},
      {"short", Type::Int16},   {"int16", Type::Int16},   {"ushort", Type::UInt16},  {"uint16", Type::UInt16},
      {"int", Type::Int32},     {"int32", Type::Int32},   {"uint", Type::UInt32},    {"uint32", Type::UInt32},
      {"float", Type::Float32}, {"float32", Type::Float32}, {"double", Type::Float64}, {"float64", Type::Float64}};
  const auto it = kTypes.find(name);
  if (it == kTypes.end()) return false;
  type = it->second;
  return true;
}

size_t typeSize(Type t) {
  switch (t) {
    case Type::Int8: case Type::UInt8: return 1;
    case Type::Int16: case Type::UInt16: return 2;
    case Type::Int32: case Type::UInt32: case Type::Float32: return 4;
    case Type::Float64: return 8;
  }
  return 1;
}

bool isFloat(Type t) { return t == Type::Float32 || t == Type::Float64; }

// The value that means "full intensity" for a colour stored in this type.
double colorScale(Type t) {
  switch (t) {
    case Type::UInt16: case Type::Int16: return 65535.0;
    case Type::Float32: case Type::Float64: return 1.0;
    default: return 255.0;
  }
}

// What aplod does with a property.
enum class Role { None, X, Y, Z, NX, NY, NZ, R, G, B, U, V, VertexIndices, TexCoords };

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
  static const std::map<std::string_view, Role> kRoles = {
      {"x", Role::X},           {"y", Role::Y},           {"z", Role::Z},           {"nx", Role::NX},
      {"ny", Role::NY},         {"nz", Role::NZ},         {"red", Role::R},         {"green", Role::G},
      {"blue", Role::B},        {"r", Role::R},           {"g", Role::G},           {"b", Role::B},
      {"diffuse_red", Role::R}, {"diffuse_green", Role::G}, {"diffuse_blue", Role::B}, {"texture_u", Role::U},
      {"texture_v", Role::V},   {"texture_s", Role::U},   {"texture_t", Role::V},   {"u", Role::U},
      {"v", Role::V},           {"s", Role::U},           {"t", Role::V}};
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
      case Type::Int8: value = static_cast<int8_t>(b[0]); break;
      case Type::UInt8: value = b[0]; break;
      case Type::Int16: { int16_t v; std::memcpy(&v, b, 2); value = v; break; }
      case Type::UInt16: { uint16_t v; std::memcpy(&v, b, 2); value = v; break; }
      case Type::Int32: { int32_t v; std::memcpy(&v, b, 4); value = v; break; }
      case Type::UInt32: { uint32_t v; std::memcpy(&v, b, 4); value = v; break; }
      case Type::Float32: { float v; std::memcpy(&v, b, 4); value = v; break; }
      case Type::Float64: { std::memcpy(&value, b, 8); break; }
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

bool isIndex(double v, size_t vertex_count) { return v >= 0 && v < static_cast<double>(vertex_count) && v == static_cast<double>(static_cast<uint64_t>(v)); }

}  // namespace

Result<RawMesh> readPly(const std::string& path, std::string_view bytes, const ProgressFn& progress) {
  RawMesh mesh;
  LineReader header(bytes);
  std::string_view line;
  if (!header.next(line) || trim(line) != "ply") return fileError(path, "not a PLY file (no 'ply' magic line)");

  Format format = Format::Ascii;
  bool have_format = false, have_end = false;
  std::vector<Element> elements;
  std::string texture_file;
  while (header.next(line)) {
    std::string_view rest = line, keyword;
    if (!nextToken(rest, keyword)) continue;
    const std::string where = "header line " + std::to_string(header.lineNumber()) + ": ";
    if (keyword == "format") {
      std::string_view name;
      nextToken(rest, name);
      if (name == "ascii") format = Format::Ascii;
      else if (name == "binary_little_endian") format = Format::BinaryLE;
      else if (name == "binary_big_endian") format = Format::BinaryBE;
      else return fileError(path, where + "unknown format '" + std::string(name) + "'");
      have_format = true;
    } else if (keyword == "comment") {
      std::string_view key;
      if (nextToken(rest, key) && key == "TextureFile") texture_file = std::string(trim(rest));
    } else if (keyword == "obj_info") {
    } else if (keyword == "element") {
      std::string_view name, count;
      long long n;
      if (!nextToken(rest, name) || !nextToken(rest, count) || !parseInteger(count, n) || n < 0)
        return fileError(path, where + "an element needs a name and a non-negative count");
      if (static_cast<unsigned long long>(n) > kMaxElements) return fileError(path, where + "element count too large");
      elements.push_back({std::string(name), static_cast<size_t>(n), {}});
    } else if (keyword == "property") {
      if (elements.empty()) return fileError(path, where + "property before any element");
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
      elements.back().properties.push_back(p);
    } else if (keyword == "end_header") {
      have_end = true;
      break;
    } else {
      return fileError(path, where + "unknown header keyword '" + std::string(keyword) + "'");
    }
  }
  if (!have_format) return fileError(path, "PLY header has no format line");
  if (!have_end) return fileError(path, "PLY header has no end_header (truncated file?)");
  mesh.format = format == Format::Ascii ? "PLY ascii" : format == Format::BinaryLE ? "PLY binary little-endian"
                                                                                   : "PLY binary big-endian";
  if (!texture_file.empty()) mesh.texture_path = (std::filesystem::path(path).parent_path() / texture_file).string();

  const Element* vertex_element = nullptr;
  for (Element& e : elements) {
    const bool is_vertex = e.name == "vertex", is_face = e.name == "face" || e.name == "tristrips";
    if (is_vertex) vertex_element = &e;
    std::vector<std::string> unused;
    for (Property& p : e.properties) {
      if (is_vertex && !p.is_list) p.role = vertexRole(p.name);
      if (is_face && p.is_list && (p.name == "vertex_indices" || p.name == "vertex_index")) p.role = Role::VertexIndices;
      if (e.name == "face" && p.is_list && p.name == "texcoord") p.role = Role::TexCoords;
      if (p.role == Role::None && (is_vertex || is_face)) unused.push_back(p.name);
    }
    if (!is_vertex && !is_face && e.count > 0)
      mesh.warnings.push_back("ignored element '" + e.name + "' (" + std::to_string(e.count) + ")");
    if (!unused.empty()) {
      std::string names;
      for (const std::string& n : unused) names += (names.empty() ? "" : ", ") + n;
      mesh.warnings.push_back("ignored " + e.name + " properties: " + names);
    }
  }
  if (!vertex_element) return fileError(path, "PLY has no vertex element");
  auto hasRole = [&](Role r) {
    return std::any_of(vertex_element->properties.begin(), vertex_element->properties.end(),
                       [r](const Property& p) { return p.role == r; });
  };
  if (!hasRole(Role::X) || !hasRole(Role::Y) || !hasRole(Role::Z))
    return fileError(path, "PLY vertex element lacks x, y or z");
  const bool has_normals = hasRole(Role::NX) && hasRole(Role::NY) && hasRole(Role::NZ);
  const bool has_colors = hasRole(Role::R) && hasRole(Role::G) && hasRole(Role::B);
  const bool has_uvs = hasRole(Role::U) && hasRole(Role::V);

  BodyReader body(header.rest(), format);
  const size_t vertex_count = vertex_element->count;
  size_t total = 0, done = 0;
  for (const Element& e : elements) total += e.count;
  size_t clamped_colors = 0, strip_degenerates = 0;
  std::vector<uint32_t> polygon, strip;
  std::vector<glm::vec2> texcoords;

  for (const Element& e : elements) {
    const bool is_vertex = &e == vertex_element, is_face = e.name == "face", is_strips = e.name == "tristrips";
    if (e.count > body.bytesLeft() / minimumBytes(e, format) + 1)
      return fileError(path, "declares " + std::to_string(e.count) + " " + e.name + " elements but only " +
                                 std::to_string(body.bytesLeft()) + " bytes follow (truncated file?)");
    if (is_vertex) {
      mesh.positions.reserve(e.count);
      if (has_normals) mesh.normals.reserve(e.count);
      if (has_colors) mesh.colors.reserve(e.count);
      if (has_uvs) mesh.vertex_uvs.reserve(e.count);
    }
    for (size_t i = 0; i < e.count; ++i) {
      if (progress && (++done & 0xFFFF) == 0) progress(0.9 * static_cast<double>(done) / total);
      double v[16] = {};  // by Role
      glm::dvec3 color_scale(1.0);
      polygon.clear();
      texcoords.clear();
      for (const Property& p : e.properties) {
        auto truncated = [&] {
          return "truncated or malformed at " + e.name + " " + std::to_string(i) + " of " + std::to_string(e.count) +
                 " (property '" + p.name + "')";
        };
        if (!p.is_list) {
          double value;
          if (!body.read(p.type, value)) return fileError(path, truncated());
          if (p.role != Role::None) v[static_cast<int>(p.role)] = value;
          if (p.role == Role::R) color_scale.x = colorScale(p.type);
          if (p.role == Role::G) color_scale.y = colorScale(p.type);
          if (p.role == Role::B) color_scale.z = colorScale(p.type);
          continue;
        }
        double count;
        if (!body.read(p.count_type, count)) return fileError(path, truncated());
        if (!(count >= 0) || count != static_cast<double>(static_cast<uint64_t>(count)) ||
            count * (format == Format::Ascii ? 2 : typeSize(p.type)) > static_cast<double>(body.bytesLeft()) + 1)
          return fileError(path, truncated());
        const size_t n = static_cast<size_t>(count);
        for (size_t k = 0; k < n; ++k) {
          double item;
          if (!body.read(p.type, item)) return fileError(path, truncated());
          if (p.role == Role::VertexIndices) {
            if (is_strips && item == -1) {
              polygon.push_back(UINT32_MAX);
              continue;
            }
            if (!isIndex(item, vertex_count))
              return fileError(path, e.name + " " + std::to_string(i) + ": vertex index " + std::to_string(static_cast<long long>(item)) +
                                         " is out of range (" + std::to_string(vertex_count) + " vertices)");
            polygon.push_back(static_cast<uint32_t>(item));
          } else if (p.role == Role::TexCoords) {
            if (k % 2 == 0) texcoords.emplace_back(static_cast<float>(item), 0.0f);
            else texcoords.back().y = static_cast<float>(item);
          }
        }
      }
      if (is_vertex) {
        mesh.positions.emplace_back(v[int(Role::X)], v[int(Role::Y)], v[int(Role::Z)]);
        if (has_normals) mesh.normals.emplace_back(v[int(Role::NX)], v[int(Role::NY)], v[int(Role::NZ)]);
        if (has_uvs) mesh.vertex_uvs.emplace_back(v[int(Role::U)], v[int(Role::V)]);
        if (has_colors) {
          glm::dvec3 c = glm::dvec3(v[int(Role::R)], v[int(Role::G)], v[int(Role::B)]) / color_scale;
          const glm::dvec3 clamped = glm::clamp(c, 0.0, 1.0);
          clamped_colors += !(clamped == c);
          mesh.colors.push_back(srgbToLinear(glm::vec3(clamped)));
        }
      } else if (is_face) {
        if (polygon.size() < 3)
          return fileError(path, "face " + std::to_string(i) + " has " + std::to_string(polygon.size()) + " vertices (needs 3 or more)");
        if (!texcoords.empty() && texcoords.size() != polygon.size())
          return fileError(path, "face " + std::to_string(i) + ": texcoord list has " + std::to_string(2 * texcoords.size()) +
                                     " values for " + std::to_string(polygon.size()) + " corners");
        if (mesh.corners.size() + polygon.size() > kMaxElements) return fileError(path, "too many face corners");
        if (!texcoords.empty()) {
          if (mesh.corner_uvs.size() != mesh.corners.size())
            return fileError(path, "face " + std::to_string(i) + " has texcoords but earlier faces do not");
          mesh.corner_uvs.insert(mesh.corner_uvs.end(), texcoords.begin(), texcoords.end());
        } else if (!mesh.corner_uvs.empty()) {
          return fileError(path, "face " + std::to_string(i) + " has no texcoords but earlier faces do");
        }
        mesh.addPolygon(polygon.data(), polygon.size());
      } else if (is_strips) {
        // Triangle k of a strip is (s[k], s[k+1], s[k+2]), every other one reversed so that
        // all keep the strip's winding; -1 restarts the strip. Repeated indices are the
        // strip's own joins, not faces.
        polygon.push_back(UINT32_MAX);
        strip.clear();
        for (uint32_t index : polygon) {
          if (index != UINT32_MAX) {
            strip.push_back(index);
            continue;
          }
          for (size_t k = 0; k + 2 < strip.size(); ++k) {
            uint32_t tri[3] = {strip[k], strip[k + 1], strip[k + 2]};
            if (k % 2 == 1) std::swap(tri[0], tri[1]);
            if (tri[0] == tri[1] || tri[1] == tri[2] || tri[0] == tri[2]) {
              ++strip_degenerates;
              continue;
            }
            mesh.addPolygon(tri, 3);
          }
          strip.clear();
        }
      }
    }
  }
  if (clamped_colors) mesh.warnings.push_back(std::to_string(clamped_colors) + " vertex colours outside [0, 1] were clamped");
  if (strip_degenerates)
    mesh.warnings.push_back("tristrips expanded; " + std::to_string(strip_degenerates) + " joining triangles dropped");
  reportProgress(progress, 1.0);
  return mesh;
}

}  // namespace aplod
