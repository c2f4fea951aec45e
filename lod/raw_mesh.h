// What a mesh file says, before validation and cleaning: a polygon soup with the
// attributes each format can carry. Produced by the readers (read_obj.cpp, read_ply.cpp,
// read_off.cpp, read_stl.cpp), consumed by cleanMesh (mesh_clean.h).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include "lod/progress.h"
#include "lod/result.h"

namespace aplod {

struct RawMesh {
  std::string format;  // "OBJ", "PLY binary little-endian", "OFF", "STL ascii", ...

  std::vector<glm::vec3> positions;   // #V, as written (not yet checked for NaN)
  std::vector<glm::vec3> normals;     // empty or #V
  std::vector<glm::vec3> colors;      // empty or #V, linear RGB
  std::vector<glm::vec2> vertex_uvs;  // empty or #V

  // Polygon p has corners [face_starts[p], face_starts[p + 1]) of `corners`.
  std::vector<uint32_t> face_starts{0};
  std::vector<uint32_t> corners;          // vertex index of each corner, checked < #V
  std::vector<glm::vec2> corner_uvs;      // empty or #corners (OBJ vt, PLY texcoord lists)
  std::vector<uint32_t> corner_normals;   // empty or #corners: index into normal_values
  std::vector<glm::vec3> normal_values;   // OBJ vn

  std::string texture_path;            // diffuse texture the file names (resolved path), or empty
  std::optional<glm::vec3> diffuse;    // linear diffuse colour the file names (OBJ Kd)
  std::vector<std::string> warnings;   // things read but not used, or repaired

  size_t polygonCount() const { return face_starts.size() - 1; }
  void addPolygon(const uint32_t* indices, size_t count) {
    corners.insert(corners.end(), indices, indices + count);
    face_starts.push_back(static_cast<uint32_t>(corners.size()));
  }
};

Result<RawMesh> readObj(const std::string& path, std::string_view bytes, const ProgressFn& progress);
Result<RawMesh> readPly(const std::string& path, std::string_view bytes, const ProgressFn& progress);
Result<RawMesh> readOff(const std::string& path, std::string_view bytes, const ProgressFn& progress);
Result<RawMesh> readStl(const std::string& path, std::string_view bytes, const ProgressFn& progress);

// Vertex indices are 32-bit; a file that declares more vertices or corners is refused.
inline constexpr size_t kMaxElements = 0xFFFFFFF0u;

}  // namespace aplod
