// Wavefront OBJ (+ MTL) reader: v (with the common "v x y z r g b" colour extension), vt,
// vn, f with v, v/vt, v//vn and v/vt/vn references (negative = relative), mtllib, usemtl.
// Lines, points, curves and groups are not geometry aplod uses; they are counted in a warning.
#include <filesystem>
#include <map>
#include <set>

#include "mesh/io/readers.h"
#include "prefilter/color.h"
#include "util/file_io.h"
#include "util/text_scan.h"

namespace aplod {

namespace {

namespace fs = std::filesystem;

struct MtlMaterial {
  std::optional<glm::vec3> diffuse;
  std::optional<float> roughness, metallic;         // Pr, Pm (the PBR extension of MTL)
  std::string texture;                              // resolved against the MTL's folder
  std::string normal_texture;                       // norm, map_Bump or bump, resolved likewise
  std::string roughness_texture, metallic_texture;  // map_Pr, map_Pm, resolved likewise
  float normal_scale = 1.0f;                        // its -bm
  bool normal_may_be_height = false;                // from map_Bump or bump, not norm
};

std::string lineError(size_t line, const std::string& what) { return "line " + std::to_string(line) + ": " + what; }

// map_Kd [-option args...] filename: the options are skipped by their argument counts.
std::string_view mapFileName(std::string_view rest) {
  static const std::map<std::string_view, int> kArgs = {{"-blendu", 1}, {"-blendv", 1}, {"-bm", 1},      {"-boost", 1},
                                                        {"-cc", 1},     {"-clamp", 1},  {"-imfchan", 1}, {"-mm", 2},
                                                        {"-texres", 1}, {"-o", 3},      {"-s", 3},       {"-t", 3}};
  std::string_view cursor = rest, token;
  while (true) {
    std::string_view before = cursor;
    if (!nextToken(cursor, token)) return {};
    const auto it = kArgs.find(token);
    if (it == kArgs.end()) return trim(before);
    for (int i = 0; i < it->second; ++i) {
      std::string_view peek = cursor, arg;
      if (!nextToken(peek, arg)) break;
      float unused;
      // -o/-s/-t take one to three numbers; the others take exactly their count.
      if (it->second == 3 && i > 0 && !parseNumber(arg, unused)) break;
      cursor = peek;
    }
  }
}

bool isNormalMapKeyword(std::string_view keyword) {
  return keyword == "norm" || keyword == "map_Bump" || keyword == "bump" || keyword == "map_bump";
}

// The -bm (bump multiplier) option of a map statement, if given.
std::optional<float> bumpMultiplier(std::string_view rest) {
  std::string_view token;
  while (nextToken(rest, token))
    if (token == "-bm") {
      float x;
      if (nextToken(rest, token) && parseNumber(token, x)) return x;
      return -1.0f;
    }
  return std::nullopt;
}

// What aplod does with the MTL statements it does not read, said once per keyword.
std::string mtlUnusedReason(std::string_view keyword) {
  if (keyword == "d" || keyword == "Tr" || keyword == "map_d") return "transparency is not supported";
  if (keyword == "norm" || keyword == "map_Bump" || keyword == "bump" || keyword == "map_bump")
    return "a material has one normal map: the first one named is read";
  if (keyword == "Ns" || keyword == "Ks" || keyword == "Ka" || keyword == "illum")
    return "Phong terms have no metallic-roughness equivalent (Pr and Pm, or --roughness and --metallic, set it)";
  return "not used";
}

Result<std::map<std::string, MtlMaterial>> readMtl(const std::string& path, std::vector<std::string>& warnings) {
  auto bytes = readFileBytes(path);
  if (!bytes) return bytes.error();
  const TextEncoding encoding = detectTextEncoding(bytes.value());
  if (!encoding.unsupported.empty())
    return fileError(path, "the file is " + std::string(encoding.unsupported) +
                               " text; aplod reads ASCII or UTF-8 (save it as UTF-8)");
  std::map<std::string, MtlMaterial> materials;
  std::map<std::string, size_t> unused;  // keyword -> lines
  MtlMaterial* current = nullptr;
  LineReader lines(std::string_view(bytes.value()).substr(encoding.bom_bytes));
  std::string_view line;
  while (lines.next(line)) {
    std::string_view rest = stripComment(line), keyword;
    if (!nextToken(rest, keyword)) continue;
    if (keyword == "newmtl") {
      current = &materials[std::string(trim(rest))];
    } else if (current && keyword == "Kd") {
      glm::vec3 kd;
      std::string_view r, g, b;
      if (!nextToken(rest, r) || !parseNumber(r, kd.x)) return fileError(path, lineError(lines.lineNumber(), "bad Kd"));
      // "Kd r" alone means grey.
      kd.y = kd.z = kd.x;
      if (nextToken(rest, g) && (!parseNumber(g, kd.y) || !nextToken(rest, b) || !parseNumber(b, kd.z)))
        return fileError(path, lineError(lines.lineNumber(), "bad Kd"));
      if (!(kd.x >= 0 && kd.x <= 1 && kd.y >= 0 && kd.y <= 1 && kd.z >= 0 && kd.z <= 1))
        return fileError(path, lineError(lines.lineNumber(), "Kd must be three numbers in [0, 1]"));
      current->diffuse = kd;
    } else if (current && (keyword == "Pr" || keyword == "Pm")) {
      float x;
      std::string_view token;
      if (!nextToken(rest, token) || !parseNumber(token, x) || !(x >= 0 && x <= 1))
        return fileError(path, lineError(lines.lineNumber(), std::string(keyword) + " must be a number in [0, 1]"));
      (keyword == "Pr" ? current->roughness : current->metallic) = x;
    } else if (current && (keyword == "map_Kd" || keyword == "map_Pr" || keyword == "map_Pm" ||
                           (isNormalMapKeyword(keyword) && current->normal_texture.empty()))) {
      const std::string_view name = mapFileName(rest);
      if (name.empty()) return fileError(path, lineError(lines.lineNumber(), std::string(keyword) + " names no file"));
      std::string file(name);
      for (char& c : file)
        if (c == '\\') c = '/';
      const std::string resolved = (fs::path(path).parent_path() / file).string();
      if (keyword == "map_Kd") {
        current->texture = resolved;
      } else if (keyword == "map_Pr") {
        current->roughness_texture = resolved;
      } else if (keyword == "map_Pm") {
        current->metallic_texture = resolved;
      } else {
        current->normal_texture = resolved;
        current->normal_may_be_height = keyword != "norm";
        if (auto bm = bumpMultiplier(rest)) {
          if (!(*bm > 0 && *bm <= 100))
            return fileError(path, lineError(lines.lineNumber(), "-bm must be a number in (0, 100]"));
          current->normal_scale = *bm;
        }
      }
    } else {
      ++unused[std::string(keyword)];
    }
  }
  // One warning per reason, naming each keyword once with its line count.
  std::map<std::string, std::string> by_reason;
  for (const auto& [keyword, count] : unused) {
    std::string& list = by_reason[mtlUnusedReason(keyword)];
    list += (list.empty() ? "'" : ", '") + keyword + "' (" + std::to_string(count) + ")";
  }
  for (const auto& [reason, list] : by_reason)
    warnings.push_back(fs::path(path).filename().string() + ": ignored " + list + ": " + reason);
  return materials;
}

// An OBJ reference "v", "v/vt", "v//vn" or "v/vt/vn" -> zero-based indices (-1 = absent).
bool parseRef(std::string_view ref, long long counts[3], long long out[3]) {
  for (int k = 0; k < 3; ++k) out[k] = -1;
  for (int k = 0; k < 3; ++k) {
    const size_t slash = ref.find('/');
    const std::string_view part = ref.substr(0, slash);
    if (!part.empty()) {
      long long i;
      if (!parseInteger(part, i) || i == 0) return false;
      out[k] = i > 0 ? i - 1 : counts[k] + i;
      if (out[k] < 0 || out[k] >= counts[k]) return false;
    } else if (k == 0) {
      return false;
    }
    if (slash == std::string_view::npos) return true;
    ref.remove_prefix(slash + 1);
  }
  return ref.empty();
}

// The OBJ file line by line, then its per-corner attributes and its material.
class ObjParser {
 public:
  explicit ObjParser(const std::string& path) : path_(path) { mesh_.format = "OBJ"; }

  Result<void> parseLine(std::string_view line, size_t n) {
    std::string_view rest = stripComment(line), keyword;
    if (!nextToken(rest, keyword)) return {};
    if (keyword == "v") return parseVertex(rest, n);
    if (keyword == "vt") return parseTexcoord(rest, n);
    if (keyword == "vn") return parseNormal(rest, n);
    if (keyword == "f") return parseFace(rest, n);
    if (keyword == "mtllib") {
      mtllibs_.emplace_back(trim(rest));
    } else if (keyword == "usemtl") {
      current_material_ = std::string(trim(rest));
    } else if (keyword == "o" || keyword == "g" || keyword == "s" || keyword == "mg") {
      // grouping and smoothing groups carry nothing aplod uses
    } else {
      ++ignored_[std::string(keyword)];
    }
    return {};
  }

  // After the last line: the colours, corner UVs and normals the lines gave, the material.
  Result<RawMesh> finish() {
    if (mesh_.positions.size() > kMaxElements) return fileError(path_, "too many vertices");
    for (const auto& [keyword, count] : ignored_)
      mesh_.warnings.push_back("ignored " + std::to_string(count) + " '" + keyword + "' line(s)");
    finishColors();
    finishCorners();
    if (auto ok = applyMaterials(); !ok) return ok.error();
    return std::move(mesh_);
  }

 private:
  Result<void> parseVertex(std::string_view rest, size_t n) {
    float v[7];
    int count = 0;
    std::string_view token;
    while (count < 7 && nextToken(rest, token)) {
      if (!parseNumber(token, v[count]))
        return fileError(path_, lineError(n, "bad vertex coordinate '" + std::string(token) + "'"));
      ++count;
    }
    if (count < 3 || count == 5 || count == 7)
      return fileError(path_, lineError(n, "a vertex needs x y z [w] or x y z r g b"));
    mesh_.positions.emplace_back(v[0], v[1], v[2]);
    if (count == 6) {
      colors_.resize(mesh_.positions.size(), glm::vec3(0.0f));
      colors_.back() = srgbToLinear(glm::vec3(v[3], v[4], v[5]));
      ++vertices_with_color_;
    }
    return {};
  }

  Result<void> parseTexcoord(std::string_view rest, size_t n) {
    glm::vec2 uv(0.0f);
    std::string_view u, v;
    if (!nextToken(rest, u) || !parseNumber(u, uv.x) || (nextToken(rest, v) && !parseNumber(v, uv.y)))
      return fileError(path_, lineError(n, "bad texture coordinate"));
    uv_values_.push_back(uv);
    return {};
  }

  Result<void> parseNormal(std::string_view rest, size_t n) {
    glm::vec3 nv;
    std::string_view x, y, z;
    if (!nextToken(rest, x) || !nextToken(rest, y) || !nextToken(rest, z) || !parseNumber(x, nv.x) ||
        !parseNumber(y, nv.y) || !parseNumber(z, nv.z))
      return fileError(path_, lineError(n, "a normal needs x y z"));
    mesh_.normal_values.push_back(nv);
    return {};
  }

  Result<void> parseFace(std::string_view rest, size_t n) {
    long long counts[3] = {static_cast<long long>(mesh_.positions.size()), static_cast<long long>(uv_values_.size()),
                           static_cast<long long>(mesh_.normal_values.size())};
    polygon_.clear();
    std::string_view ref;
    while (nextToken(rest, ref)) {
      long long idx[3];
      if (!parseRef(ref, counts, idx))
        return fileError(path_,
                         lineError(n, "face reference '" + std::string(ref) + "' is malformed or out of range (" +
                                          std::to_string(counts[0]) + " vertices, " + std::to_string(counts[1]) +
                                          " texture coordinates, " + std::to_string(counts[2]) + " normals so far)"));
      polygon_.push_back(static_cast<uint32_t>(idx[0]));
      uv_refs_.push_back(idx[1]);
      normal_refs_.push_back(idx[2]);
      corners_with_uv_ += idx[1] >= 0;
      corners_with_normal_ += idx[2] >= 0;
    }
    if (polygon_.size() < 3) return fileError(path_, lineError(n, "a face needs at least 3 vertices"));
    if (mesh_.corners.size() + polygon_.size() > kMaxElements) return fileError(path_, "too many face corners");
    mesh_.addPolygon(polygon_.data(), polygon_.size());
    const auto [it, added] = material_ids_.try_emplace(current_material_, uint32_t(material_ids_.size()));
    if (added) used_materials_.push_back(current_material_);
    mesh_.face_materials.push_back(it->second);
    return {};
  }

  void finishColors() {
    if (vertices_with_color_ == mesh_.positions.size() && !mesh_.positions.empty()) {
      mesh_.colors = std::move(colors_);
    } else if (vertices_with_color_ > 0) {
      mesh_.warnings.push_back("only " + std::to_string(vertices_with_color_) + " of " +
                               std::to_string(mesh_.positions.size()) + " vertices have colours; colours ignored");
    }
  }

  void finishCorners() {
    const size_t corner_count = mesh_.corners.size();
    if (corners_with_uv_ > 0) {
      if (corners_with_uv_ < corner_count)
        mesh_.warnings.push_back(std::to_string(corner_count - corners_with_uv_) +
                                 " face corners have no texture coordinate; they get (0, 0)");
      mesh_.corner_uvs.resize(corner_count, glm::vec2(0.0f));
      for (size_t i = 0; i < corner_count; ++i)
        if (uv_refs_[i] >= 0) mesh_.corner_uvs[i] = uv_values_[static_cast<size_t>(uv_refs_[i])];
    }
    if (corners_with_normal_ > 0) {
      if (corners_with_normal_ < corner_count) {
        mesh_.warnings.push_back(std::to_string(corner_count - corners_with_normal_) +
                                 " face corners have no normal; normals ignored, they are computed from the faces");
        mesh_.normal_values.clear();
      } else {
        mesh_.corner_normals.resize(corner_count);
        for (size_t i = 0; i < corner_count; ++i) mesh_.corner_normals[i] = static_cast<uint32_t>(normal_refs_[i]);
      }
    } else {
      mesh_.normal_values.clear();
    }
  }

  // Materials: every one the faces use, in the order of first use; faces before any
  // usemtl have a default material (no fields), as do faces whose material the MTL lacks.
  Result<void> applyMaterials() {
    std::map<std::string, MtlMaterial> defined;
    for (const std::string& lib : mtllibs_) {
      const std::string mtl_path = (fs::path(path_).parent_path() / lib).string();
      auto read = readMtl(mtl_path, mesh_.warnings);
      if (!read) return fileError(path_, "mtllib: " + read.error().message);
      defined.merge(read.value());
    }
    // An OBJ with no usemtl but a library of one material uses it.
    if (used_materials_.size() == 1 && used_materials_[0].empty() && defined.size() == 1)
      used_materials_[0] = defined.begin()->first;
    for (const std::string& name : used_materials_) {
      RawMaterial& m = mesh_.materials.emplace_back();
      m.name = name;
      const auto it = defined.find(name);
      if (it == defined.end()) {
        if (!name.empty() && !mtllibs_.empty())
          mesh_.warnings.push_back("material '" + name + "' is used but not defined in the MTL");
        continue;
      }
      m.diffuse = it->second.diffuse;
      m.roughness = it->second.roughness;
      m.metallic = it->second.metallic;
      m.texture_path = it->second.texture;
      m.normal_texture_path = it->second.normal_texture;
      m.normal_scale = it->second.normal_scale;
      m.normal_may_be_height = it->second.normal_may_be_height;
      m.roughness_texture_path = it->second.roughness_texture;
      m.metallic_texture_path = it->second.metallic_texture;
    }
    if (mesh_.materials.size() <= 1) mesh_.face_materials.clear();
    return {};
  }

  const std::string& path_;
  RawMesh mesh_;
  std::vector<glm::vec2> uv_values_;
  std::vector<glm::vec3> colors_;
  size_t vertices_with_color_ = 0, corners_with_uv_ = 0, corners_with_normal_ = 0;
  std::vector<std::string> mtllibs_, used_materials_;  // in the order of first use
  std::string current_material_;                       // usemtl's name; empty before the first
  std::map<std::string, uint32_t> material_ids_;
  std::map<std::string, size_t> ignored_;
  std::vector<uint32_t> polygon_;
  std::vector<long long> uv_refs_, normal_refs_;
};

}  // namespace

Result<RawMesh> readObj(const std::string& path, std::string_view bytes, const ProgressFn& progress) {
  ObjParser parser(path);
  LineReader lines(bytes);
  std::string_view line;
  size_t next_report = 1 << 20;
  while (lines.next(line)) {
    if (progress && bytes.size() - lines.rest().size() > next_report) {
      next_report += 1 << 20;
      progress(0.9 * static_cast<double>(bytes.size() - lines.rest().size()) / bytes.size());
    }
    if (auto ok = parser.parseLine(line, lines.lineNumber()); !ok) return ok.error();
  }
  auto mesh = parser.finish();
  if (mesh) reportProgress(progress, 1.0);
  return mesh;
}

}  // namespace aplod
