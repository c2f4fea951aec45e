#include "lod/mesh_io.h"

#include <algorithm>
#include <cstring>
#include <filesystem>

#include "lod/file_io.h"
#include "lod/raw_mesh.h"
#include "lod/texture.h"
#include "prefilter/color.h"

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

void appendRaw(std::string& out, const void* data, size_t size) { out.append(static_cast<const char*>(data), size); }

}  // namespace

Result<Mesh> loadMesh(const std::string& path, const LoadOptions& options, LoadReport* report) {
  auto bytes = readFileBytes(path);
  if (!bytes) return bytes.error();
  const std::string_view data = bytes.value();

  Result<RawMesh> raw = Error{};
  switch (detectFormat(path, data)) {
    case Format::Obj: raw = readObj(path, data, options.progress); break;
    case Format::Ply: raw = readPly(path, data, options.progress); break;
    case Format::Off: raw = readOff(path, data, options.progress); break;
    case Format::Stl: raw = readStl(path, data, options.progress); break;
    case Format::Unknown: return fileError(path, "unknown mesh format (expected .obj, .ply, .off or .stl)");
  }
  if (!raw) return raw.error();
  RawMesh& file = raw.value();
  LoadReport local;
  LoadReport& rep = report ? *report : local;
  rep.format = file.format;
  rep.file_bytes = data.size();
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

Result<void> writePly(const Mesh& mesh, const std::string& path) {
  const size_t nv = mesh.positions.size(), nf = mesh.triangles.size();
  const bool normals = mesh.hasNormals(), colors = mesh.hasColors(), uvs = mesh.hasUvs();
  std::string out;
  out += "ply\nformat binary_little_endian 1.0\ncomment written by aplod\n";
  if (colors) out += "comment colours are sRGB-encoded floats in [0, 1]\n";
  if (mesh.texture && !mesh.texture->path.empty()) {
    std::error_code ec;
    const fs::path dir = fs::absolute(path).parent_path();
    fs::path rel = fs::relative(fs::absolute(mesh.texture->path), dir, ec);
    out += "comment TextureFile " + (ec || rel.empty() ? mesh.texture->path : rel.string()) + "\n";
  }
  out += "element vertex " + std::to_string(nv) + "\nproperty float x\nproperty float y\nproperty float z\n";
  if (normals) out += "property float nx\nproperty float ny\nproperty float nz\n";
  if (colors) out += "property float red\nproperty float green\nproperty float blue\n";
  const bool wide = nv > 0x7FFFFFFFu;
  out += "element face " + std::to_string(nf) + "\nproperty list uchar " + (wide ? "uint" : "int") + " vertex_indices\n";
  if (uvs) out += "property list uchar float texcoord\n";
  out += "end_header\n";

  static_assert(sizeof(glm::vec3) == 12 && sizeof(glm::vec2) == 8, "tightly packed GLM vectors");
  out.reserve(out.size() + nv * (12 + (normals ? 12 : 0) + (colors ? 12 : 0)) + nf * (13 + (uvs ? 25 : 0)));
  for (size_t v = 0; v < nv; ++v) {
    appendRaw(out, &mesh.positions[v], 12);
    if (normals) appendRaw(out, &mesh.normals[v], 12);
    if (colors) {
      const glm::vec3 encoded = linearToSrgb(mesh.colors[v]);
      appendRaw(out, &encoded, 12);
    }
  }
  for (size_t f = 0; f < nf; ++f) {
    const unsigned char three = 3, six = 6;
    appendRaw(out, &three, 1);
    appendRaw(out, &mesh.triangles[f], 12);
    if (uvs) {
      appendRaw(out, &six, 1);
      appendRaw(out, &mesh.corner_uvs[3 * f], 24);
    }
  }
  return writeFileAtomic(path, out);
}

}  // namespace aplod
