#include "mesh/mesh_io.h"

#include <algorithm>
#include <cstring>
#include <filesystem>

#include "mesh/io/readers.h"
#include "mesh/texture.h"
#include "prefilter/color.h"
#include "util/file_io.h"
#include "util/sha256.h"

namespace aplod {

namespace {

namespace fs = std::filesystem;

enum class Format { Obj, Ply, Off, Stl, Unknown };

Format detectFormat(const std::string& path, std::string_view bytes) {
  std::string ext = fs::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  if (ext == ".obj") return Format::Obj;
  if (ext == ".ply") return Format::Ply;
  if (ext == ".off") return Format::Off;
  if (ext == ".stl") return Format::Stl;
  if (bytes.substr(0, 3) == "ply") return Format::Ply;
  const std::string_view head = bytes.substr(0, 16);
  if (head.find("OFF") != std::string_view::npos) return Format::Off;
  if (bytes.substr(0, 5) == "solid") return Format::Stl;
  return Format::Unknown;
}

}  // namespace

Result<Mesh> loadMesh(const std::string& path, const LoadOptions& options, LoadReport* report) {
  auto bytes = readFileBytes(path);
  if (!bytes) return bytes.error();
  const std::string_view data = bytes.value();

  Result<RawMesh> raw = Error{};
  switch (detectFormat(path, data)) {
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
    case Format::Unknown:
      return fileError(path, "unknown mesh format (expected .obj, .ply, .off or .stl)");
  }
  if (!raw) return raw.error();
  RawMesh& file = raw.value();
  LoadReport local;
  LoadReport& rep = report ? *report : local;
  rep.format = file.format;
  rep.file_bytes = data.size();
  if (options.hash) rep.sha256 = sha256Hex(data);
  rep.warnings = file.warnings;
  const std::optional<glm::vec3> diffuse = file.diffuse;
  std::string texture_path = options.texture.empty() ? file.texture_path : options.texture;

  auto cleaned = cleanMesh(std::move(file), path, &rep.clean);
  if (!cleaned) return cleaned.error();
  Mesh mesh = std::move(cleaned.value());

  if (!texture_path.empty()) {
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
  options.material.applyTo(mesh.material);
  reportProgress(options.progress, 1.0);
  return mesh;
}

}  // namespace aplod
