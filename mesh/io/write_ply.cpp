#include <filesystem>
#include <string>

#include "mesh/mesh_io.h"
#include "prefilter/color.h"
#include "util/file_io.h"

namespace aplod {

namespace {

namespace fs = std::filesystem;

void appendRaw(std::string& out, const void* data, size_t size) { out.append(static_cast<const char*>(data), size); }

}  // namespace

Result<void> writePly(const Mesh& mesh, const std::string& path) {
  const size_t nv = mesh.positions.size(), nf = mesh.triangles.size();
  const bool normals = mesh.hasNormals(), colors = mesh.hasColors(), uvs = mesh.hasUvs();
  std::string out;
  out += "ply\nformat binary_little_endian 1.0\ncomment written by aplod\n";
  if (colors) out += "comment colours are sRGB-encoded floats in [0, 1]\n";
  auto textureFile = [&](const Texture* texture) {
    if (!texture || texture->path.empty()) return std::string();
    std::error_code ec;
    const fs::path dir = fs::absolute(path).parent_path();
    fs::path rel = fs::relative(fs::absolute(texture->path), dir, ec);
    return ec || rel.empty() ? texture->path : rel.string();
  };
  // Several materials: one TextureFile comment each (empty for one without a texture), and
  // the faces' texnumber picks theirs, as MeshLab writes them.
  const bool several = mesh.hasFaceMaterials();
  if (several)
    for (const SurfaceMaterial& m : mesh.materials) out += "comment TextureFile " + textureFile(m.texture.get()) + "\n";
  else if (const std::string file = textureFile(mesh.texture.get()); !file.empty())
    out += "comment TextureFile " + file + "\n";
  out += "element vertex " + std::to_string(nv) + "\nproperty float x\nproperty float y\nproperty float z\n";
  if (normals) out += "property float nx\nproperty float ny\nproperty float nz\n";
  if (colors) out += "property float red\nproperty float green\nproperty float blue\n";
  const bool wide = nv > 0x7FFFFFFFu;
  out +=
      "element face " + std::to_string(nf) + "\nproperty list uchar " + (wide ? "uint" : "int") + " vertex_indices\n";
  if (uvs) out += "property list uchar float texcoord\n";
  if (several) out += "property int texnumber\n";
  out += "end_header\n";

  static_assert(sizeof(glm::vec3) == 12 && sizeof(glm::vec2) == 8, "tightly packed GLM vectors");
  out.reserve(out.size() + nv * (12 + (normals ? 12 : 0) + (colors ? 12 : 0)) +
              nf * (13 + (uvs ? 25 : 0) + (several ? 4 : 0)));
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
    if (several) {
      const int32_t material = static_cast<int32_t>(mesh.face_materials[f]);
      appendRaw(out, &material, 4);
    }
  }
  return writeFileAtomic(path, out);
}

}  // namespace aplod
