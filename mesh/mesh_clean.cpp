#include "mesh/mesh_clean.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <unordered_map>

#include <glm/geometric.hpp>

#include "mesh/mesh_graph.h"

namespace aplod {

namespace {

// Ear clipping costs O(n^3) in the worst case; larger polygons (rare) are fanned.
constexpr size_t kMaxEarClippingCorners = 256;

std::string str(glm::vec3 v) {
  std::ostringstream s;
  s << "(" << v.x << ", " << v.y << ", " << v.z << ")";
  return s.str();
}

bool finite(glm::vec3 v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }
bool finite(glm::vec2 v) { return std::isfinite(v.x) && std::isfinite(v.y); }

double orient2d(glm::dvec2 a, glm::dvec2 b, glm::dvec2 c) {
  return (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
}

// The triangle soup being cleaned.
struct Work {
  std::vector<glm::vec3> positions, normals, colors;
  std::vector<glm::uvec3> tris;
  std::vector<glm::vec2> uvs;       // empty or 3 per triangle
  std::vector<uint32_t> materials;  // empty or 1 per triangle

  uint32_t copyVertex(uint32_t v) {
    positions.push_back(positions[v]);
    if (!normals.empty()) normals.push_back(normals[v]);
    if (!colors.empty()) colors.push_back(colors[v]);
    return static_cast<uint32_t>(positions.size() - 1);
  }

  // Keeps the triangles whose flag is set, with their corner UVs.
  void keepTriangles(const std::vector<bool>& keep) {
    size_t out = 0;
    for (size_t t = 0; t < tris.size(); ++t) {
      if (!keep[t]) continue;
      tris[out] = tris[t];
      if (!uvs.empty())
        for (int k = 0; k < 3; ++k) uvs[3 * out + k] = uvs[3 * t + k];
      if (!materials.empty()) materials[out] = materials[t];
      ++out;
    }
    tris.resize(out);
    if (!uvs.empty()) uvs.resize(3 * out);
    if (!materials.empty()) materials.resize(out);
  }
};

void mergeDuplicateVertices(Work& w, CleanStats& st) {
  const size_t words = 3 + (w.normals.empty() ? 0 : 3) + (w.colors.empty() ? 0 : 3);
  std::vector<uint32_t> keys;
  keys.reserve(words * w.positions.size());
  for (size_t i = 0; i < w.positions.size(); ++i) {
    for (int a = 0; a < 3; ++a) keys.push_back(floatKey(w.positions[i][a]));
    if (!w.normals.empty())
      for (int a = 0; a < 3; ++a) keys.push_back(floatKey(w.normals[i][a]));
    if (!w.colors.empty())
      for (int a = 0; a < 3; ++a) keys.push_back(floatKey(w.colors[i][a]));
  }
  size_t unique = 0;
  const std::vector<uint32_t> id = groupEqualKeys(keys, words, &unique);
  st.duplicate_vertices = w.positions.size() - unique;
  if (unique == w.positions.size()) return;
  Work merged;
  merged.positions.resize(unique);
  if (!w.normals.empty()) merged.normals.resize(unique);
  if (!w.colors.empty()) merged.colors.resize(unique);
  for (size_t i = 0; i < id.size(); ++i) {
    merged.positions[id[i]] = w.positions[i];
    if (!w.normals.empty()) merged.normals[id[i]] = w.normals[i];
    if (!w.colors.empty()) merged.colors[id[i]] = w.colors[i];
  }
  for (glm::uvec3& t : w.tris) t = glm::uvec3(id[t.x], id[t.y], id[t.z]);
  w.positions = std::move(merged.positions);
  w.normals = std::move(merged.normals);
  w.colors = std::move(merged.colors);
}

bool isDegenerate(const std::vector<glm::vec3>& positions, glm::uvec3 f) {
  if (f.x == f.y || f.y == f.z || f.x == f.z) return true;
  const glm::dvec3 a(positions[f.x]), b(positions[f.y]), c(positions[f.z]);
  const glm::dvec3 n = glm::cross(b - a, c - a);
  return n.x == 0 && n.y == 0 && n.z == 0;
}

// keep[t] is cleared for the faces that repeat an earlier face's three vertices.
size_t markDuplicateFaces(const std::vector<glm::uvec3>& tris, std::vector<bool>& keep) {
  std::vector<uint32_t> keys(3 * tris.size());
  for (size_t t = 0; t < tris.size(); ++t) {
    uint32_t v[3] = {tris[t].x, tris[t].y, tris[t].z};
    std::sort(v, v + 3);
    std::copy(v, v + 3, &keys[3 * t]);
  }
  size_t unique = 0, removed = 0;
  const std::vector<uint32_t> id = groupEqualKeys(keys, 3, &unique);
  std::vector<bool> seen(unique, false);
  for (size_t t = 0; t < tris.size(); ++t) {
    if (seen[id[t]] && keep[t]) keep[t] = false, ++removed;
    seen[id[t]] = true;
  }
  return removed;
}

void removeDegenerateAndDuplicateFaces(Work& w, CleanStats& st) {
  std::vector<bool> keep(w.tris.size(), true);
  for (size_t t = 0; t < w.tris.size(); ++t)
    if (isDegenerate(w.positions, w.tris[t])) {
      keep[t] = false;
      ++st.degenerate_faces;
    }
  w.keepTriangles(keep);
  keep.assign(w.tris.size(), true);
  st.duplicate_faces += markDuplicateFaces(w.tris, keep);
  w.keepTriangles(keep);
}

// Gives every vertex a single fan of faces (faces joined across manifold edges around
// it) by copying the vertex for every further fan; faces beyond the first two on an edge
// that is still shared by three or more after that get their own vertices.
void splitNonManifold(Work& w, CleanStats& st) {
  for (int pass = 0; pass < 4; ++pass) {
    EdgeGraph g = buildEdgeGraph(w.tris);
    size_t bad_edges = 0;
    std::vector<bool> detach(w.tris.size(), false);
    for (uint32_t e = 0; e < g.edgeCount(); ++e) {
      if (g.faceCount(e) <= 2) continue;
      ++bad_edges;
      if (pass > 0)
        for (uint32_t i = g.edge_start[e] + 2; i < g.edge_start[e + 1]; ++i) detach[g.edge_corners[i] / 3] = true;
    }
    if (pass == 0) st.nonmanifold_edges = bad_edges;
    if (pass > 0 && bad_edges > 0) {
      for (size_t t = 0; t < w.tris.size(); ++t)
        if (detach[t])
          for (int k = 0; k < 3; ++k) w.tris[t][k] = w.copyVertex(w.tris[t][k]);
      g = buildEdgeGraph(w.tris);
    }

    const std::vector<uint32_t> fan = cornerFans(w.tris, g, nullptr, w.positions.size());
    size_t splits = 0;
    std::unordered_map<uint64_t, uint32_t> copy_of_fan;  // (vertex, fan) -> vertex copy
    for (uint32_t c = 0; c < fan.size(); ++c) {
      if (fan[c] == 0) continue;
      uint32_t& v = w.tris[c / 3][c % 3];
      auto [it, inserted] = copy_of_fan.try_emplace((static_cast<uint64_t>(v) << 32) | fan[c], 0);
      if (inserted) it->second = w.copyVertex(v), ++splits;
      v = it->second;
    }
    st.nonmanifold_vertices += splits;
    // After detaching faces, one more pass re-checks the fans they left behind.
    if (splits == 0 && bad_edges == 0) break;
  }
}

// Orients the faces of each component consistently across its manifold edges, with the
// edges taken between positions (so that attribute seams do not stop the propagation).
void orientConsistently(Work& w, CleanStats& st) {
  size_t unique = 0;
  const std::vector<uint32_t> weld = weldPositions(w.positions, &unique);
  const EdgeGraph g = buildEdgeGraph(w.tris, &weld);
  const size_t nf = w.tris.size();
  std::vector<int8_t> flip(nf, -1);
  std::vector<uint32_t> component, queue;
  for (uint32_t seed = 0; seed < nf; ++seed) {
    if (flip[seed] != -1) continue;
    component.clear();
    queue.assign(1, seed);
    flip[seed] = 0;
    bool conflict = false, closed = true;
    while (!queue.empty()) {
      const uint32_t f = queue.back();
      queue.pop_back();
      component.push_back(f);
      for (uint32_t k = 0; k < 3; ++k) {
        const uint32_t e = g.corner_edge[3 * f + k];
        if (g.faceCount(e) != 2) {
          closed = false;
          continue;
        }
        const uint32_t a = g.edge_corners[g.edge_start[e]], b = g.edge_corners[g.edge_start[e] + 1];
        const uint32_t o = a == 3 * f + k ? b : a, h = o / 3;
        // Both slots span the same welded edge: they run the same way iff they start alike.
        const bool same_direction = weld[w.tris[f][k]] == weld[w.tris[h][o % 3]];
        const int8_t need = static_cast<int8_t>(flip[f] ^ (same_direction ? 1 : 0));
        if (flip[h] == -1) {
          flip[h] = need;
          queue.push_back(h);
        } else if (flip[h] != need) {
          conflict = true;
        }
      }
    }
    auto signedNormal = [&](uint32_t f) {
      const glm::uvec3 t = w.tris[f];
      const glm::dvec3 a(w.positions[t.x]), b(w.positions[t.y]), c(w.positions[t.z]);
      return (flip[f] ? -1.0 : 1.0) * glm::cross(b - a, c - a);
    };
    bool invert = false;
    if (!w.normals.empty()) {
      double agreement = 0;
      for (uint32_t f : component) {
        const glm::uvec3 t = w.tris[f];
        agreement += glm::dot(signedNormal(f), glm::dvec3(w.normals[t.x] + w.normals[t.y] + w.normals[t.z]));
      }
      invert = agreement < 0;
    } else if (closed && !conflict) {
      double volume = 0;
      for (uint32_t f : component) volume += glm::dot(glm::dvec3(w.positions[w.tris[f].x]), signedNormal(f));
      invert = volume < 0;
    } else {
      const size_t flipped =
          std::count_if(component.begin(), component.end(), [&](uint32_t f) { return flip[f] == 1; });
      invert = 2 * flipped > component.size();
    }
    if (invert)
      for (uint32_t f : component) flip[f] = static_cast<int8_t>(1 - flip[f]);
    st.nonorientable_components += conflict;
  }
  for (size_t f = 0; f < nf; ++f) {
    if (!flip[f]) continue;
    std::swap(w.tris[f].y, w.tris[f].z);
    if (!w.uvs.empty()) std::swap(w.uvs[3 * f + 1], w.uvs[3 * f + 2]);
    ++st.faces_flipped;
  }
}

void removeUnreferenced(Work& w, CleanStats& st) {
  std::vector<bool> used(w.positions.size(), false);
  for (const glm::uvec3& t : w.tris) used[t.x] = used[t.y] = used[t.z] = true;
  // The kept vertices keep their order, so that a clean mesh comes out as it went in.
  std::vector<uint32_t> remap(w.positions.size(), UINT32_MAX);
  uint32_t next = 0;
  for (size_t v = 0; v < used.size(); ++v)
    if (used[v]) remap[v] = next++;
  st.unreferenced_vertices = w.positions.size() - next;
  auto compact = [&](auto& values) {
    if (values.empty()) return;
    std::remove_reference_t<decltype(values)> out(next);
    for (size_t i = 0; i < remap.size(); ++i)
      if (remap[i] != UINT32_MAX) out[remap[i]] = values[i];
    values = std::move(out);
  };
  compact(w.positions);
  compact(w.normals);
  compact(w.colors);
  for (glm::uvec3& t : w.tris) t = glm::uvec3(remap[t.x], remap[t.y], remap[t.z]);
}

// Non-finite coordinates, colours or UVs in the file are errors (found here, before any use).
Result<void> checkFinite(const RawMesh& raw, const std::string& path) {
  for (size_t i = 0; i < raw.positions.size(); ++i)
    if (!finite(raw.positions[i]))
      return fileError(path, "vertex " + std::to_string(i) + " has a non-finite coordinate " + str(raw.positions[i]));
  for (size_t i = 0; i < raw.colors.size(); ++i)
    if (!finite(raw.colors[i])) return fileError(path, "vertex " + std::to_string(i) + " has a non-finite colour");
  for (size_t i = 0; i < raw.vertex_uvs.size(); ++i)
    if (!finite(raw.vertex_uvs[i]))
      return fileError(path, "vertex " + std::to_string(i) + " has a non-finite texture coordinate");
  for (size_t i = 0; i < raw.corner_uvs.size(); ++i)
    if (!finite(raw.corner_uvs[i]))
      return fileError(path, "face corner " + std::to_string(i) + " has a non-finite texture coordinate");
  return {};
}

// Each triangle of the triangulated polygons as three corner ids into raw.corners.
std::vector<uint32_t> triangulateCorners(const RawMesh& raw, CleanStats& st) {
  std::vector<uint32_t> tri_corners;
  tri_corners.reserve(3 * raw.polygonCount());
  std::vector<glm::vec3> polygon;
  for (size_t p = 0; p < raw.polygonCount(); ++p) {
    const uint32_t s = raw.face_starts[p], n = raw.face_starts[p + 1] - s;
    if (n == 3) {
      tri_corners.insert(tri_corners.end(), {s, s + 1, s + 2});
      continue;
    }
    ++st.polygons_triangulated;
    polygon.resize(n);
    for (uint32_t k = 0; k < n; ++k) polygon[k] = raw.positions[raw.corners[s + k]];
    for (uint32_t local : triangulatePolygon(polygon)) tri_corners.push_back(s + local);
  }
  return tri_corners;
}

// The working mesh of the triangles: vertex attributes moved out of `raw`, UVs per corner.
Work workMesh(RawMesh& raw, const std::vector<uint32_t>& tri_corners) {
  Work w;
  w.positions = std::move(raw.positions);
  w.colors = std::move(raw.colors);
  w.normals = std::move(raw.normals);
  w.tris.resize(tri_corners.size() / 3);
  for (size_t t = 0; t < w.tris.size(); ++t)
    for (int k = 0; k < 3; ++k) w.tris[t][k] = raw.corners[tri_corners[3 * t + k]];
  if (!raw.corner_uvs.empty()) {
    w.uvs.resize(tri_corners.size());
    for (size_t c = 0; c < tri_corners.size(); ++c) w.uvs[c] = raw.corner_uvs[tri_corners[c]];
  } else if (!raw.vertex_uvs.empty()) {
    w.uvs.resize(tri_corners.size());
    for (size_t c = 0; c < tri_corners.size(); ++c) w.uvs[c] = raw.vertex_uvs[w.tris[c / 3][c % 3]];
  }
  if (!raw.face_materials.empty()) {
    // A triangle's polygon is the one whose corners hold its first corner.
    w.materials.resize(w.tris.size());
    for (size_t t = 0; t < w.tris.size(); ++t) {
      const auto next = std::upper_bound(raw.face_starts.begin(), raw.face_starts.end(), tri_corners[3 * t]);
      w.materials[t] = raw.face_materials[static_cast<size_t>(next - raw.face_starts.begin()) - 1];
    }
  }
  return w;
}

// Per-corner normals (OBJ vn): a vertex whose corners disagree is split, one copy per
// distinct normal, which keeps hard edges hard.
void splitNormalSeams(Work& w, const RawMesh& raw, const std::vector<uint32_t>& tri_corners, CleanStats& st) {
  std::vector<uint32_t> keys(3 * raw.normal_values.size());
  for (size_t i = 0; i < raw.normal_values.size(); ++i)
    for (int a = 0; a < 3; ++a) keys[3 * i + a] = floatKey(raw.normal_values[i][a]);
  const std::vector<uint32_t> normal_id = groupEqualKeys(keys, 3, nullptr);
  const size_t nv = w.positions.size();
  w.normals.assign(nv, glm::vec3(0.0f));
  std::vector<uint32_t> first_id(nv, UINT32_MAX);
  std::unordered_map<uint64_t, uint32_t> copies;
  for (size_t c = 0; c < tri_corners.size(); ++c) {
    const uint32_t value = raw.corner_normals[tri_corners[c]], id = normal_id[value];
    uint32_t& v = w.tris[c / 3][c % 3];
    if (first_id[v] == UINT32_MAX) {
      first_id[v] = id;
      w.normals[v] = raw.normal_values[value];
    } else if (first_id[v] != id) {
      auto [it, inserted] = copies.try_emplace((static_cast<uint64_t>(v) << 32) | id, 0);
      if (inserted) {
        it->second = w.copyVertex(v);
        w.normals[it->second] = raw.normal_values[value];
        ++st.normal_seam_splits;
      }
      v = it->second;
    }
  }
}

// Unit normals everywhere: stored ones normalized (their bits kept when already unit),
// missing or zero ones replaced by area-weighted face normals.
void repairNormals(Work& w, CleanStats& st) {
  std::vector<glm::vec3> face_based;  // computed only if some normal needs it
  for (size_t i = 0; i < w.normals.size(); ++i) {
    const float len = glm::length(w.normals[i]);
    if (std::isfinite(len) && len > 1e-20f) {
      // Unit normals as stored (|len - 1| ~ 1e-7) keep their bits.
      if (std::abs(len - 1.0f) > 1e-6f) w.normals[i] /= len;
      continue;
    }
    if (face_based.empty()) face_based = computeVertexNormals(w.positions, w.tris);
    w.normals[i] = face_based[i];
    ++st.normals_repaired;
  }
}

}  // namespace

std::vector<uint32_t> triangulatePolygon(const std::vector<glm::vec3>& polygon) {
  const size_t n = polygon.size();
  std::vector<uint32_t> out;
  out.reserve(3 * (n - 2));
  auto fan = [&](const std::vector<uint32_t>& ids) {
    for (size_t k = 1; k + 1 < ids.size(); ++k) out.insert(out.end(), {ids[0], ids[k], ids[k + 1]});
  };
  std::vector<uint32_t> remaining(n);
  for (uint32_t i = 0; i < n; ++i) remaining[i] = i;
  if (n == 3) return {0, 1, 2};

  // Newell's normal of the polygon; project onto the plane that drops its largest axis,
  // with the two kept axes ordered so that the polygon runs counter-clockwise.
  glm::dvec3 normal(0.0);
  for (size_t i = 0; i < n; ++i) {
    const glm::dvec3 a(polygon[i]), b(polygon[(i + 1) % n]);
    normal += glm::dvec3((a.y - b.y) * (a.z + b.z), (a.z - b.z) * (a.x + b.x), (a.x - b.x) * (a.y + b.y));
  }
  const glm::dvec3 mag = glm::abs(normal);
  const int axis = mag.x >= mag.y && mag.x >= mag.z ? 0 : mag.y >= mag.z ? 1 : 2;
  if (mag[axis] == 0.0 || n > kMaxEarClippingCorners) {
    fan(remaining);
    return out;
  }
  int u = (axis + 1) % 3, v = (axis + 2) % 3;
  if (normal[axis] < 0) std::swap(u, v);
  std::vector<glm::dvec2> p(n);
  for (size_t i = 0; i < n; ++i) p[i] = glm::dvec2(polygon[i][u], polygon[i][v]);

  while (remaining.size() > 3) {
    const size_t m = remaining.size();
    bool clipped = false;
    for (size_t i = 0; i < m && !clipped; ++i) {
      const uint32_t a = remaining[(i + m - 1) % m], b = remaining[i], c = remaining[(i + 1) % m];
      if (orient2d(p[a], p[b], p[c]) <= 0) continue;  // reflex or flat corner: not an ear
      bool empty = true;
      for (uint32_t q : remaining) {
        if (q == a || q == b || q == c || p[q] == p[a] || p[q] == p[b] || p[q] == p[c]) continue;
        if (orient2d(p[a], p[b], p[q]) >= 0 && orient2d(p[b], p[c], p[q]) >= 0 && orient2d(p[c], p[a], p[q]) >= 0) {
          empty = false;
          break;
        }
      }
      if (!empty) continue;
      out.insert(out.end(), {a, b, c});
      remaining.erase(remaining.begin() + static_cast<std::ptrdiff_t>(i));
      clipped = true;
    }
    if (!clipped) {  // self-intersecting or degenerate: no ear left
      fan(remaining);
      return out;
    }
  }
  out.insert(out.end(), {remaining[0], remaining[1], remaining[2]});
  return out;
}

Result<Mesh> cleanMesh(RawMesh raw, const std::string& path, CleanStats* stats) {
  CleanStats st;
  st.file_vertices = raw.positions.size();
  st.file_polygons = raw.polygonCount();
  if (raw.polygonCount() == 0)
    return fileError(
        path, "no faces (" + std::to_string(raw.positions.size()) + " vertices and nothing else: a point cloud?)");
  if (auto ok = checkFinite(raw, path); !ok) return ok.error();
  const std::vector<uint32_t> tri_corners = triangulateCorners(raw, st);
  st.file_triangles = tri_corners.size() / 3;
  Work w = workMesh(raw, tri_corners);
  if (!raw.corner_normals.empty()) splitNormalSeams(w, raw, tri_corners, st);

  mergeDuplicateVertices(w, st);
  removeDegenerateAndDuplicateFaces(w, st);
  if (w.tris.empty())
    return fileError(path, "no faces left: all " + std::to_string(st.file_triangles) + " triangles are degenerate");
  splitNonManifold(w, st);
  orientConsistently(w, st);
  removeUnreferenced(w, st);
  repairNormals(w, st);

  Mesh mesh;
  mesh.positions = std::move(w.positions);
  mesh.triangles = std::move(w.tris);
  mesh.normals = std::move(w.normals);
  mesh.colors = std::move(w.colors);
  mesh.corner_uvs = std::move(w.uvs);
  mesh.face_materials = std::move(w.materials);
  mesh.source = path;
  if (stats) *stats = st;
  return mesh;
}

size_t removeDegenerateFaces(Mesh& mesh) {
  std::vector<bool> keep(mesh.triangles.size(), true);
  for (size_t t = 0; t < mesh.triangles.size(); ++t) keep[t] = !isDegenerate(mesh.positions, mesh.triangles[t]);
  // Duplicates among the faces that are left, as cleanMesh finds them.
  std::vector<glm::uvec3> left;
  std::vector<size_t> where;
  for (size_t t = 0; t < keep.size(); ++t)
    if (keep[t]) left.push_back(mesh.triangles[t]), where.push_back(t);
  std::vector<bool> keep_left(left.size(), true);
  markDuplicateFaces(left, keep_left);
  for (size_t i = 0; i < left.size(); ++i)
    if (!keep_left[i]) keep[where[i]] = false;
  size_t out = 0;
  for (size_t t = 0; t < keep.size(); ++t) {
    if (!keep[t]) continue;
    mesh.triangles[out] = mesh.triangles[t];
    if (mesh.hasUvs())
      for (int k = 0; k < 3; ++k) mesh.corner_uvs[3 * out + k] = mesh.corner_uvs[3 * t + k];
    if (mesh.hasFaceMaterials()) mesh.face_materials[out] = mesh.face_materials[t];
    ++out;
  }
  const size_t removed = mesh.triangles.size() - out;
  mesh.triangles.resize(out);
  if (mesh.hasUvs()) mesh.corner_uvs.resize(3 * out);
  if (mesh.hasFaceMaterials()) mesh.face_materials.resize(out);
  return removed;
}

}  // namespace aplod
