#include "mesh/mesh.h"

#include <algorithm>
#include <cmath>
#include <tuple>

#include <glm/common.hpp>
#include <glm/geometric.hpp>

#include "mesh/mesh_graph.h"
#include "util/check.h"
#include "util/format.h"

namespace aplod {

glm::vec3 Texture::sample(glm::vec2 uv) const {
  if (width <= 0 || height <= 0 || texels.empty()) return glm::vec3(0.0f);
  // Continuous texel coordinates with centres at integers; v = 1 is the top row.
  const double x = static_cast<double>(uv.x) * width - 0.5;
  const double y = (1.0 - static_cast<double>(uv.y)) * height - 0.5;
  const double x0 = std::floor(x), y0 = std::floor(y);
  const float fx = static_cast<float>(x - x0), fy = static_cast<float>(y - y0);
  auto wrap = [](double i, int n) {
    const long long m = static_cast<long long>(i) % n;
    return static_cast<int>(m < 0 ? m + n : m);
  };
  const int ix0 = wrap(x0, width), ix1 = wrap(x0 + 1, width);
  const int iy0 = wrap(y0, height), iy1 = wrap(y0 + 1, height);
  auto at = [&](int ix, int iy) { return texels[static_cast<size_t>(iy) * width + ix]; };
  const glm::vec3 top = (1.0f - fx) * at(ix0, iy0) + fx * at(ix1, iy0);
  const glm::vec3 bottom = (1.0f - fx) * at(ix0, iy1) + fx * at(ix1, iy1);
  return (1.0f - fy) * top + fy * bottom;
}

void checkMesh(const Mesh& mesh) {
  const size_t nv = mesh.vertexCount();
  for (const glm::uvec3& t : mesh.triangles) {
    CHECK_LT(t.x, nv);
    CHECK_LT(t.y, nv);
    CHECK_LT(t.z, nv);
  }
  for (const glm::vec3& p : mesh.positions) CHECK(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z));
  if (mesh.hasNormals()) CHECK_EQ(mesh.normals.size(), nv);
  if (mesh.hasColors()) CHECK_EQ(mesh.colors.size(), nv);
  if (mesh.hasUvs()) CHECK_EQ(mesh.corner_uvs.size(), 3 * mesh.triangleCount());
  if (mesh.texture) CHECK(mesh.hasUvs());
  if (mesh.normal_map || mesh.material_maps.any()) CHECK(mesh.hasUvs());
  CHECK_EQ(mesh.materials.empty(), mesh.face_materials.empty());
  if (mesh.hasFaceMaterials()) {
    CHECK_EQ(mesh.face_materials.size(), mesh.triangleCount());
    for (uint32_t m : mesh.face_materials) CHECK_LT(m, mesh.materials.size());
    for (const SurfaceMaterial& m : mesh.materials)
      if (m.texture || m.normal_map || m.maps.any()) CHECK(mesh.hasUvs());
  }
}

// In double: the float squares overflow for coordinates beyond about 1e19.
float Bounds::diagonal() const { return static_cast<float>(glm::length(glm::dvec3(max) - glm::dvec3(min))); }

Bounds computeBounds(const std::vector<glm::vec3>& positions) {
  if (positions.empty()) return {};
  Bounds b{positions[0], positions[0]};
  for (const glm::vec3& p : positions) {
    b.min = glm::min(b.min, p);
    b.max = glm::max(b.max, p);
  }
  return b;
}

BoundingSphere boundingSphere(const Mesh& mesh) {
  const Bounds b = computeBounds(mesh.positions);
  BoundingSphere s;
  s.center = 0.5 * (glm::dvec3(b.min) + glm::dvec3(b.max));
  for (const glm::vec3& p : mesh.positions) s.radius = std::max(s.radius, glm::length(glm::dvec3(p) - s.center));
  return s;
}

std::string describeSphere(const BoundingSphere& s) {
  return "centre (" + floatText(s.center.x) + ", " + floatText(s.center.y) + ", " + floatText(s.center.z) +
         "), radius " + floatText(s.radius);
}

glm::dvec3 faceNormalTimes2Area(const Mesh& mesh, size_t face) {
  const glm::uvec3 t = mesh.triangles[face];
  const glm::dvec3 a(mesh.positions[t.x]), b(mesh.positions[t.y]), c(mesh.positions[t.z]);
  return glm::cross(b - a, c - a);
}

namespace {

// dP/du and dP/dv of a face from its corner UVs, [dp1 dp2] = [dP/du dP/dv] [duv1 duv2];
// false where the UVs have no area.
bool faceUvDerivatives(const Mesh& mesh, size_t face, glm::dvec3& dpdu, glm::dvec3& dpdv) {
  const glm::uvec3 t = mesh.triangles[face];
  const glm::dvec3 p0(mesh.positions[t.x]), dp1 = glm::dvec3(mesh.positions[t.y]) - p0,
                                            dp2 = glm::dvec3(mesh.positions[t.z]) - p0;
  const glm::dvec2 uv0(mesh.corner_uvs[3 * face]), duv1 = glm::dvec2(mesh.corner_uvs[3 * face + 1]) - uv0,
                                                   duv2 = glm::dvec2(mesh.corner_uvs[3 * face + 2]) - uv0;
  const double det = duv1.x * duv2.y - duv1.y * duv2.x;
  if (!(std::abs(det) > 0) || !std::isfinite(det)) return false;
  dpdu = (dp1 * duv2.y - dp2 * duv1.y) / det, dpdv = (dp2 * duv1.x - dp1 * duv2.x) / det;
  return true;
}

}  // namespace

glm::dvec3 faceUvTangent(const Mesh& mesh, size_t face) {
  glm::dvec3 dpdu, dpdv;
  if (!mesh.hasUvs() || !faceUvDerivatives(mesh, face, dpdu, dpdv)) return glm::dvec3(0.0);
  const double len = glm::length(dpdu);
  return len > 0 && std::isfinite(len) ? dpdu / len : glm::dvec3(0.0);
}

bool Mesh::hasNormalMaps() const {
  if (normal_map) return true;
  return std::any_of(materials.begin(), materials.end(), [](const SurfaceMaterial& m) { return bool(m.normal_map); });
}

Material materialAt(const Mesh& mesh, uint32_t face, glm::vec2 uv, const Material& base) {
  Material m = mesh.hasFaceMaterials() ? mesh.faceMaterial(face) : base;
  const MaterialMaps& maps = mesh.faceMaterialMaps(face);
  if (!maps.any() || !mesh.hasUvs()) return m;
  const float w = 1 - uv.x - uv.y;
  const glm::vec2* c = &mesh.corner_uvs[3 * size_t(face)];
  const glm::vec2 texcoord = w * c[0] + uv.x * c[1] + uv.y * c[2];
  if (maps.roughness)
    m.roughness = std::clamp(m.roughness * maps.roughness->sample(texcoord)[maps.roughness_channel],
                             Material::kMinRoughness, 1.0f);
  if (maps.metallic)
    m.metallic = std::clamp(m.metallic * maps.metallic->sample(texcoord)[maps.metallic_channel], 0.0f, 1.0f);
  return m;
}

std::vector<glm::vec4> cornerTangents(const Mesh& mesh) {
  if (!mesh.hasUvs()) return {};
  const size_t nf = mesh.triangleCount();
  std::vector<glm::dvec3> face_tangent(nf);
  std::vector<float> face_sign(nf, 0.0f);
  for (size_t f = 0; f < nf; ++f) {
    glm::dvec3 dpdu, dpdv;
    if (!faceUvDerivatives(mesh, f, dpdu, dpdv)) continue;
    const double len = glm::length(dpdu);
    if (!(len > 0) || !std::isfinite(len)) continue;
    face_tangent[f] = dpdu / len;
    // Handedness: whether (dP/du, dP/dv) turns the face's way (a mirrored UV island does not).
    face_sign[f] = glm::dot(glm::cross(dpdu, dpdv), faceNormalTimes2Area(mesh, f)) < 0 ? -1.0f : 1.0f;
  }
  // Corners that share a vertex, a UV and a handedness share one tangent.
  std::vector<uint32_t> corners(3 * nf);
  for (uint32_t c = 0; c < corners.size(); ++c) corners[c] = c;
  auto key = [&](uint32_t c) {
    const glm::vec2 uv = mesh.corner_uvs[c];
    return std::make_tuple(mesh.triangles[c / 3][c % 3], uv.x, uv.y, face_sign[c / 3]);
  };
  std::sort(corners.begin(), corners.end(), [&](uint32_t a, uint32_t b) { return key(a) < key(b); });
  std::vector<glm::vec4> tangents(3 * nf, glm::vec4(0.0f));
  for (size_t begin = 0; begin < corners.size();) {
    size_t end = begin + 1;
    while (end < corners.size() && key(corners[end]) == key(corners[begin])) ++end;
    glm::dvec3 sum(0.0);
    for (size_t i = begin; i < end; ++i) {
      const uint32_t c = corners[i], f = c / 3;
      const glm::uvec3 t = mesh.triangles[f];
      const int k = static_cast<int>(c % 3);
      const glm::dvec3 p(mesh.positions[t[k]]), a = glm::dvec3(mesh.positions[t[(k + 1) % 3]]) - p,
                                                b = glm::dvec3(mesh.positions[t[(k + 2) % 3]]) - p;
      const double la = glm::length(a), lb = glm::length(b);
      const double angle = la > 0 && lb > 0 ? std::acos(std::clamp(glm::dot(a, b) / (la * lb), -1.0, 1.0)) : 0.0;
      sum += angle * face_tangent[f];
    }
    const uint32_t first = corners[begin];
    const uint32_t vertex = mesh.triangles[first / 3][first % 3];
    glm::dvec3 n = mesh.hasNormals() ? glm::dvec3(mesh.normals[vertex]) : faceNormalTimes2Area(mesh, first / 3);
    const double nl = glm::length(n);
    n = nl > 0 ? n / nl : glm::dvec3(0, 0, 1);
    const glm::dvec3 along = sum - n * glm::dot(n, sum);
    const double len = glm::length(along);
    if (len > 1e-12 && face_sign[first / 3] != 0) {
      const glm::vec4 tangent(glm::vec3(along / len), face_sign[first / 3]);
      for (size_t i = begin; i < end; ++i) tangents[corners[i]] = tangent;
    }
    begin = end;
  }
  return tangents;
}

glm::dvec3 normalMappedBy(const Mesh& mesh, const std::vector<glm::vec4>& corner_tangents, uint32_t face, glm::vec2 uv,
                          glm::dvec3 n) {
  const NormalMap& map = mesh.faceNormalMap(face);
  if (!map) return n;
  const glm::vec4* t4 = &corner_tangents[3 * size_t(face)];
  if (t4[0].w == 0 || t4[1].w == 0 || t4[2].w == 0) return n;  // UVs without area: no frame
  const double w = 1.0 - uv.x - uv.y;
  glm::dvec3 t = w * glm::dvec3(t4[0]) + double(uv.x) * glm::dvec3(t4[1]) + double(uv.y) * glm::dvec3(t4[2]);
  t -= n * glm::dot(n, t);
  const double len = glm::length(t);
  if (!(len > 1e-12)) return n;
  t /= len;
  const glm::dvec3 b = double(t4[0].w) * glm::cross(n, t);
  const glm::vec2* c = &mesh.corner_uvs[3 * size_t(face)];
  const glm::dvec3 m(map.texture->sample(float(w) * c[0] + uv.x * c[1] + uv.y * c[2]));
  const glm::dvec3 turned = map.scale * m.x * t + map.scale * m.y * b + m.z * n;
  const double turned_len = glm::length(turned);
  return turned_len > 1e-12 && std::isfinite(turned_len) ? turned / turned_len : n;
}

double meanEdgeLength(const Mesh& mesh) {
  double sum = 0;
  for (const glm::uvec3& t : mesh.triangles) {
    const glm::dvec3 a(mesh.positions[t.x]), b(mesh.positions[t.y]), c(mesh.positions[t.z]);
    sum += glm::length(b - a) + glm::length(c - b) + glm::length(a - c);
  }
  return mesh.triangles.empty() ? 0.0 : sum / (3.0 * mesh.triangles.size());
}

size_t splitCreaseNormals(Mesh& mesh, double crease_deg) {
  checkMesh(mesh);
  const size_t nf = mesh.triangleCount(), nv = mesh.vertexCount();
  std::vector<glm::dvec3> area_normal(nf);
  for (size_t f = 0; f < nf; ++f) area_normal[f] = faceNormalTimes2Area(mesh, f);
  const double cos_crease = std::cos(crease_deg * 3.14159265358979323846 / 180.0);
  // Corners of one vertex joined across smooth edges share a set.
  DisjointSets fans(3 * nf);
  const EdgeGraph graph = buildEdgeGraph(mesh.triangles);
  auto cornerOf = [&](uint32_t f, uint32_t v) {
    const glm::uvec3 t = mesh.triangles[f];
    return 3 * f + (t.x == v ? 0 : t.y == v ? 1 : 2);
  };
  for (uint32_t e = 0; e < graph.edgeCount(); ++e) {
    if (graph.faceCount(e) != 2) continue;
    const uint32_t f0 = graph.edge_corners[graph.edge_start[e]] / 3,
                   f1 = graph.edge_corners[graph.edge_start[e] + 1] / 3;
    const double l0 = glm::length(area_normal[f0]), l1 = glm::length(area_normal[f1]);
    // A face without area has no direction to crease against.
    if (l0 > 0 && l1 > 0 && glm::dot(area_normal[f0], area_normal[f1]) < cos_crease * l0 * l1) continue;
    for (uint32_t v : {graph.edge_vertices[e].x, graph.edge_vertices[e].y})
      fans.unite(cornerOf(f0, v), cornerOf(f1, v));
  }
  // Each vertex's first fan keeps it; every other fan gets a copy.
  std::vector<std::vector<std::pair<uint32_t, uint32_t>>> roots(nv);  // per vertex: (fan root, vertex)
  size_t copies = 0;
  for (size_t c = 0; c < 3 * nf; ++c) {
    const uint32_t v = mesh.triangles[c / 3][c % 3], root = fans.find(static_cast<uint32_t>(c));
    auto& list = roots[v];
    auto it = std::find_if(list.begin(), list.end(), [&](const auto& r) { return r.first == root; });
    uint32_t target = v;
    if (it != list.end()) {
      target = it->second;
    } else if (!list.empty()) {
      target = static_cast<uint32_t>(mesh.positions.size());
      mesh.positions.push_back(mesh.positions[v]);
      if (mesh.hasColors()) mesh.colors.push_back(mesh.colors[v]);
      ++copies;
    }
    if (it == list.end()) list.emplace_back(root, target);
    mesh.triangles[c / 3][c % 3] = target;
  }
  std::vector<glm::dvec3> sum(mesh.positions.size(), glm::dvec3(0.0));
  for (size_t f = 0; f < nf; ++f)
    for (int k = 0; k < 3; ++k) sum[mesh.triangles[f][k]] += area_normal[f];
  mesh.normals.resize(mesh.positions.size());
  for (size_t v = 0; v < sum.size(); ++v) {
    const double len = glm::length(sum[v]);
    mesh.normals[v] = len > 0 ? glm::vec3(sum[v] / len) : glm::vec3(0, 0, 1);
  }
  return copies;
}

std::vector<glm::vec3> computeVertexNormals(const std::vector<glm::vec3>& positions,
                                            const std::vector<glm::uvec3>& triangles) {
  std::vector<glm::dvec3> sum(positions.size(), glm::dvec3(0.0));
  for (const glm::uvec3& t : triangles) {
    const glm::dvec3 a(positions[t.x]), b(positions[t.y]), c(positions[t.z]);
    const glm::dvec3 n = glm::cross(b - a, c - a);
    sum[t.x] += n;
    sum[t.y] += n;
    sum[t.z] += n;
  }
  std::vector<glm::vec3> normals(positions.size());
  for (size_t i = 0; i < sum.size(); ++i) {
    const double len = glm::length(sum[i]);
    normals[i] = len > 0.0 && std::isfinite(len) ? glm::vec3(sum[i] / len) : glm::vec3(0, 0, 1);
  }
  return normals;
}

}  // namespace aplod
