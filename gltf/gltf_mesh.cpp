#include "gltf/gltf_mesh.h"

#include <cmath>
#include <cstring>
#include <unordered_map>

#include <glm/geometric.hpp>

#include "prefilter/frame.h"
#include "util/check.h"

namespace aplod {

namespace {

// The key of a glTF vertex: the mesh vertex, the corner's UV bits and its handedness.
struct CornerKey {
  uint32_t vertex;
  uint32_t u, v;
  int8_t w;
  bool operator==(const CornerKey& o) const { return vertex == o.vertex && u == o.u && v == o.v && w == o.w; }
};
struct CornerKeyHash {
  size_t operator()(const CornerKey& k) const {
    size_t h = k.vertex;
    h = h * 0x9E3779B97F4A7C15ull ^ k.u;
    h = h * 0x9E3779B97F4A7C15ull ^ k.v;
    return h * 0x9E3779B97F4A7C15ull ^ static_cast<size_t>(k.w + 1);
  }
};

uint32_t floatBits(float f) {
  uint32_t b;
  std::memcpy(&b, &f, 4);
  return b;
}

}  // namespace

GltfMesh toGltfMesh(const Mesh& mesh) {
  checkMesh(mesh);
  const std::vector<glm::vec3> normals =
      mesh.hasNormals() ? mesh.normals : computeVertexNormals(mesh.positions, mesh.triangles);
  const bool uvs = mesh.hasUvs();
  GltfMesh out;
  out.indices.reserve(3 * mesh.triangleCount());
  std::unordered_map<CornerKey, uint32_t, CornerKeyHash> index;
  // The corners that share a vertex, a UV and a handedness share a tangent (cornerTangents):
  // one glTF vertex each.
  const std::vector<glm::vec4> corner_tangents = cornerTangents(mesh);
  for (size_t f = 0; f < mesh.triangleCount(); ++f)
    for (int k = 0; k < 3; ++k) {
      const uint32_t v = mesh.triangles[f][k];
      const glm::vec2 uv = uvs ? mesh.corner_uvs[3 * f + k] : glm::vec2(0.0f);
      const glm::vec4 tangent = uvs ? corner_tangents[3 * f + k] : glm::vec4(0.0f);
      const int8_t w = tangent.w < 0 ? -1 : 1;
      const CornerKey key{v, floatBits(uv.x), floatBits(uv.y), w};
      auto [it, added] = index.try_emplace(key, static_cast<uint32_t>(out.positions.size()));
      if (added) {
        out.positions.push_back(mesh.positions[v]);
        out.normals.push_back(normals[v]);
        if (uvs) {
          out.uvs.emplace_back(uv.x, 1.0f - uv.y);
          // Orthogonal to the glTF vertex's normal; any perpendicular where the UVs give none.
          const Frame frame = frameAbout(glm::dvec3(normals[v]), glm::dvec3(glm::vec3(tangent)));
          out.tangents.emplace_back(glm::vec3(frame.t), float(w));
        }
        if (mesh.hasColors()) out.colors.push_back(mesh.colors[v]);
        out.source_vertex.push_back(v);
      }
      out.indices.push_back(it->second);
    }
  return out;
}

}  // namespace aplod
