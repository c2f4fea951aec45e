// STL reader, binary and ASCII. STL stores each triangle's corners separately; corners at
// bit-identical positions are merged into one vertex (as every STL consumer must). The
// facet normals and binary attribute bytes are not used: shading takes face normals.
#include <cstring>

#include "mesh/io/readers.h"
#include "mesh/mesh_graph.h"
#include "util/text_scan.h"

namespace aplod {

namespace {

static_assert(sizeof(glm::vec3) == 12, "binary STL records are read straight into glm::vec3");

// Corners at equal coordinates (+0 and -0 alike) become one vertex, numbered in order of
// first appearance.
void weldCorners(const std::vector<glm::vec3>& corners, RawMesh& mesh) {
  size_t vertex_count = 0;
  mesh.corners = weldPositions(corners, &vertex_count);
  mesh.positions.resize(vertex_count);
  for (size_t c = 0; c < corners.size(); ++c) mesh.positions[mesh.corners[c]] = corners[c];
  mesh.face_starts.resize(corners.size() / 3 + 1);
  for (size_t f = 0; f < mesh.face_starts.size(); ++f) mesh.face_starts[f] = static_cast<uint32_t>(3 * f);
}

bool startsWithSolid(std::string_view bytes) {
  std::string_view rest = bytes, token;
  return nextToken(rest, token) && token == "solid";
}

Result<RawMesh> readAscii(const std::string& path, std::string_view bytes, const ProgressFn& progress) {
  RawMesh mesh;
  mesh.format = "STL ascii";
  std::vector<glm::vec3> corners;
  LineReader lines(bytes);
  std::string_view line;
  size_t in_loop = 0;
  size_t next_report = 1 << 20;
  while (lines.next(line)) {
    std::string_view rest = line, keyword;
    if (!nextToken(rest, keyword)) continue;
    const std::string where = "line " + std::to_string(lines.lineNumber()) + ": ";
    if (keyword == "vertex") {
      glm::vec3 p;
      std::string_view x, y, z;
      if (!nextToken(rest, x) || !nextToken(rest, y) || !nextToken(rest, z) || !parseNumber(x, p.x) ||
          !parseNumber(y, p.y) || !parseNumber(z, p.z))
        return fileError(path, where + "a vertex needs x y z");
      corners.push_back(p);
      ++in_loop;
    } else if (keyword == "outer") {
      in_loop = 0;
    } else if (keyword == "endloop") {
      if (in_loop != 3)
        return fileError(path, where + "a facet needs exactly 3 vertices, found " + std::to_string(in_loop));
    } else if (keyword != "solid" && keyword != "facet" && keyword != "endfacet" && keyword != "endsolid") {
      return fileError(path, where + "unexpected '" + std::string(keyword) + "' in ASCII STL");
    }
    if (progress && bytes.size() - lines.rest().size() > next_report) {
      next_report += 1 << 20;
      progress(0.8 * static_cast<double>(bytes.size() - lines.rest().size()) / bytes.size());
    }
  }
  if (corners.size() % 3 != 0) return fileError(path, "truncated ASCII STL (the last facet is incomplete)");
  if (corners.size() > kMaxElements) return fileError(path, "too many triangles");
  weldCorners(corners, mesh);
  return mesh;
}

}  // namespace

Result<RawMesh> readStl(const std::string& path, std::string_view bytes, const ProgressFn& progress) {
  if (bytes.size() >= 84) {
    uint32_t count;
    std::memcpy(&count, bytes.data() + 80, 4);
    // A binary STL is exactly 84 + 50 n bytes; many begin with "solid" all the same.
    if (bytes.size() == 84 + 50 * static_cast<uint64_t>(count)) {
      RawMesh mesh;
      mesh.format = "STL binary";
      std::vector<glm::vec3> corners(3 * static_cast<size_t>(count));
      for (size_t t = 0; t < count; ++t) {
        const char* record = bytes.data() + 84 + 50 * t;
        std::memcpy(&corners[3 * t], record + 12, 36);  // after the 12-byte facet normal
      }
      reportProgress(progress, 0.5);
      weldCorners(corners, mesh);
      reportProgress(progress, 1.0);
      return mesh;
    }
    if (!startsWithSolid(bytes))
      return fileError(path, "binary STL declares " + std::to_string(count) + " triangles (" +
                                 std::to_string(84 + 50 * static_cast<uint64_t>(count)) + " bytes) but the file has " +
                                 std::to_string(bytes.size()) + " bytes (truncated?)");
  }
  if (!startsWithSolid(bytes)) return fileError(path, "not an STL file (too short for binary, no 'solid' for ASCII)");
  return readAscii(path, bytes, progress);
}

}  // namespace aplod
