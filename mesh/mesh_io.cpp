#include "mesh/mesh_io.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <map>

#include "mesh/io/readers.h"
#include "mesh/texture.h"
#include "prefilter/color.h"
#include "util/check.h"
#include "util/file_io.h"
#include "util/sha256.h"
#include "util/text_scan.h"

namespace aplod {

namespace {

namespace fs = std::filesystem;

enum class Format { Obj, Ply, Off, Stl, Gltf, Unknown };

Format detectFormat(const std::string& path, std::string_view bytes) {
  std::string ext = fs::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  if (ext == ".obj") return Format::Obj;
  if (ext == ".ply") return Format::Ply;
  if (ext == ".off") return Format::Off;
  if (ext == ".stl") return Format::Stl;
  if (ext == ".gltf" || ext == ".glb") return Format::Gltf;
  if (bytes.substr(0, 3) == "ply") return Format::Ply;
  if (bytes.substr(0, 4) == "glTF") return Format::Gltf;
  const std::string_view head = bytes.substr(0, 16);
  if (head.find("OFF") != std::string_view::npos) return Format::Off;
  if (bytes.substr(0, 5) == "solid") return Format::Stl;
  return Format::Unknown;
}

// A material's normal map from the file's (decoded already, or a path); a map_Bump that
// is a height map is ignored with a warning.
Result<void> loadNormalMap(RawMaterial& raw, SurfaceMaterial& m, bool has_uvs, const std::string& path,
                           std::vector<std::string>& warnings, TextureBudget& budget) {
  const std::string name = raw.normal_texture ? raw.normal_texture->path : raw.normal_texture_path;
  if (name.empty()) return {};
  if (!has_uvs) {
    warnings.push_back("normal map " + name + " ignored: the mesh has no texture coordinates");
    return {};
  }
  m.normal_map.scale = raw.normal_scale;
  if (raw.normal_texture) {
    m.normal_map.texture = std::move(raw.normal_texture);
    return {};
  }
  if (auto size = regularFileSize(name); !size) return fileError(path, "normal map: " + size.error().message);
  auto read = loadTexture(name, TextureData::Normal, &budget);
  if (!read && raw.normal_may_be_height) {
    warnings.push_back("bump map ignored: " + read.error().message);
    return {};
  }
  if (!read) return fileError(path, "normal map: " + read.error().message);
  m.normal_map.texture = std::make_shared<const Texture>(std::move(read.value()));
  return {};
}

// A material's roughness and metalness textures from the file's (decoded, or paths of grey
// images read as linear values); without UVs they are ignored with a warning.
Result<void> loadMaterialMaps(RawMaterial& raw, SurfaceMaterial& m, bool has_uvs, const std::string& path,
                              std::vector<std::string>& warnings, TextureBudget& budget) {
  if (!raw.metallic_roughness && raw.roughness_texture_path.empty() && raw.metallic_texture_path.empty()) return {};
  if (!has_uvs) {
    warnings.push_back("roughness and metalness textures ignored: the mesh has no texture coordinates");
    return {};
  }
  if (raw.metallic_roughness) {
    m.maps = MaterialMaps{raw.metallic_roughness, raw.metallic_roughness, 1, 2};
    return {};
  }
  auto load = [&](const std::string& file, std::shared_ptr<const Texture>& out) -> Result<void> {
    if (file.empty()) return {};
    auto read = loadTexture(file, TextureData::Linear, &budget);
    if (!read) return fileError(path, "texture: " + read.error().message);
    out = std::make_shared<const Texture>(std::move(read.value()));
    return {};
  };
  if (auto ok = load(raw.roughness_texture_path, m.maps.roughness); !ok) return ok;
  if (auto ok = load(raw.metallic_texture_path, m.maps.metallic); !ok) return ok;
  m.maps.roughness_channel = m.maps.metallic_channel = 0;  // grey images: R = G = B
  // MTL: map_Pr alone is the roughness itself (Pr, where given, its factor).
  if (m.maps.roughness && !raw.roughness) m.material.roughness = 1;
  if (m.maps.metallic && !raw.metallic) m.material.metallic = 1;
  return {};
}

// The cleaned mesh's materials from the file's (mesh.face_materials index `raws`): unused
// ones dropped, textures loaded once each, the user's fields over the file's, the main
// material (the most faces') in mesh.material and mesh.texture.
Result<void> applyMaterials(Mesh& mesh, std::vector<RawMaterial> raws, const LoadOptions& options,
                            const std::string& path, std::vector<std::string>& warnings, TextureBudget& budget) {
  if (!options.texture.empty()) {
    // --texture: one material for the whole mesh, with that texture.
    if (raws.size() > 1)
      warnings.push_back("--texture replaces the file's " + std::to_string(raws.size()) + " materials with one");
    RawMaterial one = raws.empty() ? RawMaterial{} : raws[0];
    one.texture.reset();
    one.texture_path = options.texture;
    raws = {one};
    mesh.face_materials.clear();
    if (!mesh.hasUvs()) return fileError(path, "--texture given, but the mesh has no texture coordinates");
  }
  if (raws.empty()) raws.emplace_back();
  std::vector<size_t> faces(raws.size(), 0);
  if (mesh.hasFaceMaterials())
    for (uint32_t m : mesh.face_materials) ++faces[m];
  else
    faces[0] = mesh.triangleCount();

  std::map<std::string, std::shared_ptr<const Texture>> loaded;  // by path: each file read once
  std::vector<uint32_t> remap(raws.size(), 0);
  std::vector<SurfaceMaterial> used;
  size_t main = 0;
  for (size_t i = 0; i < raws.size(); ++i) {
    if (faces[i] == 0) continue;
    RawMaterial& raw = raws[i];
    SurfaceMaterial m;
    m.name = raw.name;
    const std::string texture_name = raw.texture ? raw.texture->path : raw.texture_path;
    if (!texture_name.empty() && !mesh.hasUvs()) {
      warnings.push_back("texture " + texture_name + " ignored: the mesh has no texture coordinates");
    } else if (raw.texture) {
      m.texture = std::move(raw.texture);
    } else if (!raw.texture_path.empty()) {
      std::shared_ptr<const Texture>& texture = loaded[raw.texture_path];
      if (!texture) {
        auto read = loadTexture(raw.texture_path, TextureData::Color, &budget);
        if (!read) return fileError(path, "texture: " + read.error().message);
        texture = std::make_shared<const Texture>(std::move(read.value()));
      }
      m.texture = texture;
    }
    if (auto ok = loadNormalMap(raw, m, mesh.hasUvs(), path, warnings, budget); !ok) return ok;
    if (auto ok = loadMaterialMaps(raw, m, mesh.hasUvs(), path, warnings, budget); !ok) return ok;
    // An MTL's Kd is the base colour of an untextured material (with a texture it is a tint
    // aplod ignores; glTF's factor is already in its texels).
    if (raw.diffuse && !m.texture) m.material.base_color = *raw.diffuse;
    if (raw.roughness) m.material.roughness = std::clamp(*raw.roughness, Material::kMinRoughness, 1.0f);
    if (raw.metallic) m.material.metallic = *raw.metallic;
    options.material.applyTo(m.material);
    remap[i] = static_cast<uint32_t>(used.size());
    if (faces[i] > faces[main] || faces[main] == 0) main = i;
    used.push_back(std::move(m));
  }
  const SurfaceMaterial& chosen = used[remap[main]];
  mesh.material = chosen.material;
  mesh.texture = chosen.texture;
  mesh.normal_map = chosen.normal_map;
  mesh.material_maps = chosen.maps;
  const bool textured = std::any_of(used.begin(), used.end(), [](const SurfaceMaterial& m) { return m.texture; });
  if (used.size() > 1) {
    for (uint32_t& m : mesh.face_materials) m = remap[m];
    mesh.materials = std::move(used);
  } else {
    mesh.face_materials.clear();
  }
  if (mesh.hasColors() && textured) {
    warnings.push_back("the mesh has both vertex colours and a texture; the texture is used");
    mesh.colors.clear();
  }
  return {};
}

// The file's coordinates in aplod's frame: +Y up turned to +Z up, then scaled.
void toAplodFrame(RawMesh& raw, UpAxis up, double scale) {
  auto turn = [](glm::vec3 v) { return glm::vec3(v.x, 0.0f - v.z, v.y); };  // 0 - 0 is +0
  if (up == UpAxis::Y) {
    for (glm::vec3& p : raw.positions) p = turn(p);
    for (glm::vec3& n : raw.normals) n = turn(n);
    for (glm::vec3& n : raw.normal_values) n = turn(n);
  }
  if (scale != 1.0)
    for (glm::vec3& p : raw.positions) p = glm::vec3(glm::dvec3(p) * scale);
}

}  // namespace

std::string_view upAxisName(UpAxis up) { return up == UpAxis::Y ? "y" : "z"; }

UpAxis defaultUpAxis(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext == ".obj" || ext == ".gltf" || ext == ".glb" ? UpAxis::Y : UpAxis::Z;
}

Result<Mesh> loadMesh(const std::string& path, const LoadOptions& options, LoadReport* report) {
  auto bytes = readFileBytes(path);
  if (!bytes) return bytes.error();
  const std::string_view file_bytes = bytes.value();
  // A UTF-8 byte-order mark before a text format is skipped; UTF-16 and UTF-32 text is
  // refused by name (binary STL, whose 80-byte header may hold anything, is not asked).
  const TextEncoding encoding = detectTextEncoding(file_bytes);
  const std::string_view after_bom = file_bytes.substr(encoding.bom_bytes);
  const Format format = detectFormat(path, after_bom);
  std::string_view data = file_bytes;
  if (format == Format::Stl) {
    if (after_bom.substr(0, 5) == "solid") data = after_bom;
  } else if (format == Format::Gltf && file_bytes.substr(0, 4) == "glTF") {
    // binary glTF: its JSON chunk is read by TinyGLTF
  } else {
    if (!encoding.unsupported.empty())
      return fileError(path, "the file is " + std::string(encoding.unsupported) +
                                 " text; aplod reads ASCII or UTF-8 (save it as UTF-8)");
    data = after_bom;
  }

  // The textures' memory against --max-memory, each before it is decoded: the file's bytes
  // are held while they load.
  TextureBudget budget{options.max_memory, options.max_memory > 0 ? file_bytes.size() : 0};
  Result<RawMesh> raw = Error{};
  switch (format) {
    case Format::Obj:
      raw = readObj(path, data, options.progress);
      break;
    case Format::Ply:
      raw = readPly(path, data, options.progress);
      break;
    case Format::Off:
      raw = readOff(path, data, options.progress);
      break;
    case Format::Stl:
      raw = readStl(path, data, options.progress);
      break;
    case Format::Gltf:
      raw = readGltf(path, data, options.progress, &budget);
      break;
    case Format::Unknown:
      return fileError(path, "unknown mesh format (expected .obj, .ply, .off, .stl, .gltf or .glb)");
  }
  if (!raw) return raw.error();
  RawMesh& file = raw.value();
  LoadReport local;
  LoadReport& rep = report ? *report : local;
  rep.format = file.format;
  rep.file_bytes = file_bytes.size();
  if (options.hash) rep.sha256 = sha256Hex(file_bytes);
  rep.warnings = file.warnings;
  std::vector<RawMaterial> materials = std::move(file.materials);
  rep.up_given = options.up.has_value();
  rep.up = options.up ? *options.up : format == Format::Gltf ? UpAxis::Y : defaultUpAxis(path);
  CHECK(std::isfinite(options.scale) && options.scale > 0);  // the CLI checks its range
  toAplodFrame(file, rep.up, options.scale);

  auto cleaned = cleanMesh(std::move(file), path, &rep.clean);
  if (!cleaned) return cleaned.error();
  Mesh mesh = std::move(cleaned.value());
  if (auto ok = applyMaterials(mesh, std::move(materials), options, path, rep.warnings, budget); !ok) return ok.error();
  reportProgress(options.progress, 1.0);
  return mesh;
}

}  // namespace aplod
