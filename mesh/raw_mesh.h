// What a mesh file says, before validation and cleaning: a polygon soup with the
// attributes each format can carry. Produced by the readers (mesh/io/readers.h), consumed
// by cleanMesh (mesh_clean.h).
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

namespace aplod {

struct Texture;

// A material as a file gives it, as far as aplod reads it; every field optional.
struct RawMaterial {
  std::string name;
  std::string texture_path;                  // base colour texture the file names (resolved path), or empty
  std::shared_ptr<const Texture> texture;    // or the texture the file holds, decoded (glTF)
  std::optional<glm::vec3> diffuse;          // linear base colour (OBJ Kd, glTF's factor)
  std::optional<float> roughness, metallic;  // OBJ Pr and Pm, glTF's factors; build flags override them
  // Tangent-space normal map: a path (OBJ norm, map_Bump) or decoded (glTF), and its scale.
  std::string normal_texture_path;
  std::shared_ptr<const Texture> normal_texture;
  float normal_scale = 1.0f;
  // The path came from MTL's map_Bump or bump, which many files use for height maps: one
  // that is not a normal map is then ignored with a warning, not refused.
  bool normal_may_be_height = false;
  // Roughness and metalness textures: paths (MTL map_Pr, map_Pm: grey) or decoded (glTF's
  // metallicRoughnessTexture: G and B of one image).
  std::string roughness_texture_path, metallic_texture_path;
  std::shared_ptr<const Texture> metallic_roughness;
};

struct RawMesh {
  std::string format;  // "OBJ", "PLY binary little-endian", "OFF", "STL ascii", ...

  std::vector<glm::vec3> positions;   // #V, as written (not yet checked for NaN)
  std::vector<glm::vec3> normals;     // empty or #V
  std::vector<glm::vec3> colors;      // empty or #V, linear RGB
  std::vector<glm::vec2> vertex_uvs;  // empty or #V

  // Polygon p has corners [face_starts[p], face_starts[p + 1]) of `corners`.
  std::vector<uint32_t> face_starts{0};
  std::vector<uint32_t> corners;         // vertex index of each corner, checked < #V
  std::vector<glm::vec2> corner_uvs;     // empty or #corners (OBJ vt, PLY texcoord lists)
  std::vector<uint32_t> corner_normals;  // empty or #corners: index into normal_values
  std::vector<glm::vec3> normal_values;  // OBJ vn

  // The materials the faces use: polygon p has materials[face_materials[p]]. Empty: no
  // material; face_materials empty: every polygon has materials[0].
  std::vector<RawMaterial> materials;
  std::vector<uint32_t> face_materials;  // empty or #polygons, each < #materials
  std::vector<std::string> warnings;     // things read but not used, or repaired

  // The material every polygon has when the file names only one (made if absent).
  RawMaterial& onlyMaterial() {
    if (materials.empty()) materials.emplace_back();
    return materials[0];
  }

  size_t polygonCount() const { return face_starts.size() - 1; }
  void addPolygon(const uint32_t* indices, size_t count) {
    corners.insert(corners.end(), indices, indices + count);
    face_starts.push_back(static_cast<uint32_t>(corners.size()));
  }
};

}  // namespace aplod
