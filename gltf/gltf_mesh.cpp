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

// dP/du and dP/dv of a face from its corner UVs: [dp1 dp2] = [dP/du dP/dv] [duv1 duv2].
// Zero where the UVs have no area.
void faceUvDerivatives(const Mesh& mesh, size_t f, glm::dvec3& dpdu, glm::dvec3& dpdv) {
  const glm::uvec3 t = mesh.triangles[f];
  const glm::dvec3 p0 = mesh.positions[t.x], dp1 = glm::dvec3(mesh.positions[t.y]) - p0,
                   dp2 = glm::dvec3(mesh.positions[t.z]) - p0;
  const glm::dvec2 uv0 = mesh.corner_uvs[3 * f], d1 = glm::dvec2(mesh.corner_uvs[3 * f + 1]) - uv0,
                   d2 = glm::dvec2(mesh.corner_uvs[3 * f + 2]) - uv0;
  const double det = d1.x * d2.y - d2.x * d1.y;
  if (std::abs(det) < 1e-20) {
    dpdu = dpdv = glm::dvec3(0.0);
    return;
  }
  dpdu = (dp1 * d2.y - dp2 * d1.y) / det;
  dpdv = (dp2 * d1.x - dp1 * d2.x) / det;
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
  std::vector<glm::dvec3> tangent_sum;
  for (size_t f = 0; f < mesh.triangleCount(); ++f) {
    glm::dvec3 dpdu(0.0), dpdv(0.0);
    int8_t w = 1;
    if (uvs) {
      faceUvDerivatives(mesh, f, dpdu, dpdv);
      // Mirrored where dP/dv runs against n x dP/du for the face's own normal.
      const glm::dvec3 n = faceNormalTimes2Area(mesh, f);
      if (glm::dot(glm::cross(n, dpdu), dpdv) < 0) w = -1;
    }
    const double area = 0.5 * glm::length(faceNormalTimes2Area(mesh, f));
    const double du = glm::length(dpdu);
    for (int k = 0; k < 3; ++k) {
      const uint32_t v = mesh.triangles[f][k];
      const glm::vec2 uv = uvs ? mesh.corner_uvs[3 * f + k] : glm::vec2(0.0f);
      const CornerKey key{v, floatBits(uv.x), floatBits(uv.y), w};
      auto [it, added] = index.try_emplace(key, static_cast<uint32_t>(out.positions.size()));
      if (added) {
        out.positions.push_back(mesh.positions[v]);
        out.normals.push_back(normals[v]);
        if (uvs) out.uvs.emplace_back(uv.x, 1.0f - uv.y);
        if (mesh.hasColors()) out.colors.push_back(mesh.colors[v]);
        out.source_vertex.push_back(v);
        tangent_sum.emplace_back(0.0);
      }
      if (du > 0) tangent_sum[it->second] += area * dpdu / du;
      out.indices.push_back(it->second);
    }
    if (uvs) {
      for (int k = 0; k < 3; ++k) {
        const uint32_t g = out.indices[3 * f + k];
        if (out.tangents.size() <= g) out.tangents.resize(g + 1, glm::vec4(0, 0, 0, w));
        out.tangents[g].w = w;
      }
    }
  }
  if (uvs) {
    out.tangents.resize(out.positions.size(), glm::vec4(0, 0, 0, 1));
    for (size_t g = 0; g < out.positions.size(); ++g) {
      // The tangent made orthogonal to the normal; any perpendicular where none is left.
      const Frame frame = frameAbout(glm::dvec3(out.normals[g]), tangent_sum[g]);
      out.tangents[g] = glm::vec4(glm::vec3(frame.t), out.tangents[g].w);
    }
  }
  return out;
}

}  // namespace aplod
