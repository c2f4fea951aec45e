#include "mesh/mesh_io.h"

#include <algorithm>
#include <cstring>
#include <filesystem>

#include "mesh/io/readers.h"
#include "mesh/texture.h"
#include "prefilter/color.h"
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

}  // namespace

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
      raw = readGltf(path, data, options.progress);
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
  const std::optional<glm::vec3> diffuse = file.diffuse;
  const std::optional<float> roughness = file.roughness, metallic = file.metallic;
  std::shared_ptr<const Texture> held_texture = options.texture.empty() ? file.texture : nullptr;
  std::string texture_path = options.texture.empty() ? file.texture_path : options.texture;

  auto cleaned = cleanMesh(std::move(file), path, &rep.clean);
  if (!cleaned) return cleaned.error();
  Mesh mesh = std::move(cleaned.value());

  if (held_texture) {
    if (mesh.hasUvs())
      mesh.texture = std::move(held_texture);
    else
      rep.warnings.push_back("texture " + held_texture->path + " ignored: the mesh has no texture coordinates");
  } else if (!texture_path.empty()) {
    if (!mesh.hasUvs()) {
      if (!options.texture.empty()) return fileError(path, "--texture given, but the mesh has no texture coordinates");
      rep.warnings.push_back("texture " + texture_path + " ignored: the mesh has no texture coordinates");
    } else {
      auto texture = loadTexture(texture_path);
      if (!texture) return fileError(path, "texture: " + texture.error().message);
      mesh.texture = std::make_shared<const Texture>(std::move(texture.value()));
    }
  }
  if (mesh.hasColors() && mesh.texture) {
    rep.warnings.push_back("the mesh has both vertex colours and a texture; the texture is used");
    mesh.colors.clear();
  }
  // An MTL's Kd is the base colour of an untextured OBJ (with a texture it is a tint aplod ignores).
  if (diffuse && !mesh.texture) mesh.material.base_color = *diffuse;
  if (roughness) mesh.material.roughness = std::clamp(*roughness, Material::kMinRoughness, 1.0f);
  if (metallic) mesh.material.metallic = *metallic;
  options.material.applyTo(mesh.material);
  reportProgress(options.progress, 1.0);
  return mesh;
}

}  // namespace aplod
