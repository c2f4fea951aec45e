#include "atlas/parameterize.h"

#include <algorithm>
#include <cmath>
#include <unordered_map>

#include <glm/geometric.hpp>

#include "mesh/mesh_graph.h"
#include "prefilter/frame.h"

namespace aplod {

namespace {

// A topological disk: one boundary loop, Euler characteristic 1, manifold, no pinched
// vertex (what LSCM and any flattening need).
bool isDisk(const Chart& c) {
  const EdgeGraph g = buildEdgeGraph(c.local);
  size_t boundary = 0;
  for (uint32_t e = 0; e < g.edgeCount(); ++e) {
    if (g.faceCount(e) > 2) return false;
    boundary += g.faceCount(e) == 1;
  }
  if (boundary == 0) return false;
  const long long chi = static_cast<long long>(c.vertices.size()) - static_cast<long long>(g.edgeCount()) +
                        static_cast<long long>(c.local.size());
  if (chi != 1) return false;
  const std::vector<uint32_t> fans = cornerFans(c.local, g, nullptr, c.vertices.size());
  if (std::any_of(fans.begin(), fans.end(), [](uint32_t f) { return f > 0; })) return false;
  DisjointSets loops(c.vertices.size());
  std::vector<bool> on(c.vertices.size(), false);
  for (uint32_t e = 0; e < g.edgeCount(); ++e)
    if (g.faceCount(e) == 1) {
      loops.unite(g.edge_vertices[e].x, g.edge_vertices[e].y);
      on[g.edge_vertices[e].x] = on[g.edge_vertices[e].y] = true;
    }
  size_t roots = 0;
  for (uint32_t v = 0; v < c.vertices.size(); ++v) roots += on[v] && loops.find(v) == v;
  return roots == 1;
}

double signedArea(glm::dvec2 a, glm::dvec2 b, glm::dvec2 c) {
  return 0.5 * ((b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x));
}

// Every triangle of positive 3D area keeps a positive UV area (no flip, no collapse).
bool validMapping(const Chart& c, const Mesh& mesh) {
  for (size_t i = 0; i < c.local.size(); ++i) {
    const glm::uvec3 t = c.local[i];
    const double a = signedArea(c.uv[t.x], c.uv[t.y], c.uv[t.z]);
    if (!std::isfinite(a)) return false;
    const double area3d = 0.5 * glm::length(faceNormalTimes2Area(mesh, c.faces[i]));
    if (area3d > 1e-12 * (1 + area3d) && !(a > 0)) return false;
  }
  return true;
}

void planarProjection(Chart& c, const Mesh& mesh) {
  glm::dvec3 normal(0.0);
  for (uint32_t f : c.faces) normal += faceNormalTimes2Area(mesh, f);
  const double len = glm::length(normal);
  const Frame frame = frameAbout(len > 0 ? normal / len : glm::dvec3(0, 0, 1), glm::dvec3(1, 0, 0));
  c.uv.resize(c.vertices.size());
  for (size_t i = 0; i < c.vertices.size(); ++i) {
    const glm::dvec3 local = frame.toLocal(glm::dvec3(mesh.positions[c.vertices[i]]));
    c.uv[i] = glm::dvec2(local.x, local.y);
  }
}

// Whether the chart's boundary in UV crosses itself. A fold-free (every triangle
// positive) map of a disk is one-to-one exactly when its boundary image is a simple curve,
// so this finds the global overlaps validMapping cannot. Boundary edges are hashed into a
// grid of about one edge per cell; pairs sharing a vertex are not crossings.
bool boundaryCrossesItself(const Chart& c) {
  const EdgeGraph g = buildEdgeGraph(c.local);
  std::vector<glm::uvec2> edges;
  for (uint32_t e = 0; e < g.edgeCount(); ++e)
    if (g.faceCount(e) == 1) edges.push_back(g.edge_vertices[e]);
  if (edges.size() < 4) return false;
  glm::dvec2 lo(INFINITY), hi(-INFINITY);
  for (const glm::uvec2& e : edges)
    for (uint32_t v : {e.x, e.y}) lo = glm::min(lo, c.uv[v]), hi = glm::max(hi, c.uv[v]);
  const int n = std::max(1, static_cast<int>(std::sqrt(double(edges.size()))));
  const glm::dvec2 cell = glm::max((hi - lo) / double(n), glm::dvec2(1e-300));
  std::vector<std::vector<uint32_t>> grid(size_t(n) * n);
  auto cellOf = [&](glm::dvec2 p) { return glm::ivec2(glm::clamp(glm::ivec2((p - lo) / cell), 0, n - 1)); };
  for (uint32_t i = 0; i < edges.size(); ++i) {
    const glm::ivec2 a = cellOf(c.uv[edges[i].x]), b = cellOf(c.uv[edges[i].y]);
    for (int y = std::min(a.y, b.y); y <= std::max(a.y, b.y); ++y)
      for (int x = std::min(a.x, b.x); x <= std::max(a.x, b.x); ++x) grid[size_t(y) * n + x].push_back(i);
  }
  auto orient = [](glm::dvec2 a, glm::dvec2 b, glm::dvec2 p) {
    return (b.x - a.x) * (p.y - a.y) - (b.y - a.y) * (p.x - a.x);
  };
  for (const std::vector<uint32_t>& bucket : grid)
    for (size_t i = 0; i < bucket.size(); ++i)
      for (size_t j = i + 1; j < bucket.size(); ++j) {
        const glm::uvec2 e = edges[bucket[i]], f = edges[bucket[j]];
        if (e.x == f.x || e.x == f.y || e.y == f.x || e.y == f.y) continue;
        const glm::dvec2 a = c.uv[e.x], b = c.uv[e.y], p = c.uv[f.x], q = c.uv[f.y];
        const double d1 = orient(a, b, p), d2 = orient(a, b, q), d3 = orient(p, q, a), d4 = orient(p, q, b);
        if (((d1 > 0) != (d2 > 0)) && ((d3 > 0) != (d4 > 0)) && d1 != 0 && d2 != 0 && d3 != 0 && d4 != 0) return true;
      }
  return false;
}

// A disk's mapping: LSCM (or its mirror image) where it is valid and one-to-one, else a
// planar projection where that is; false where neither is (or the chart is no disk).
bool flattenChart(Chart& c, const Mesh& mesh, AtlasStats& stats) {
  if (!(c.local.size() == 1 || isDisk(c))) return false;
  std::vector<glm::dvec3> positions;
  for (uint32_t v : c.vertices) positions.emplace_back(mesh.positions[v]);
  bool ok = lscmParameterize(positions, c.local, c.uv);
  if (ok && !validMapping(c, mesh)) {
    for (glm::dvec2& p : c.uv) p.x = -p.x;  // LSCM may return the mirror image
    ok = validMapping(c, mesh);
  }
  if (ok && c.local.size() > 1 && boundaryCrossesItself(c)) ok = false;
  if (!ok) {
    ++stats.lscm_fallbacks;
    planarProjection(c, mesh);
    ok = validMapping(c, mesh) && (c.local.size() == 1 || !boundaryCrossesItself(c));
  }
  return ok;
}

// Scales the chart's UV to its 3D area: one texel density for all charts.
void scaleToArea(Chart& c, const std::vector<double>& area) {
  double uv_area = 0, area3d = 0;
  for (size_t i = 0; i < c.local.size(); ++i) {
    uv_area += std::abs(signedArea(c.uv[c.local[i].x], c.uv[c.local[i].y], c.uv[c.local[i].z]));
    area3d += area[c.faces[i]];
  }
  const double scale = uv_area > 0 && area3d > 0 ? std::sqrt(area3d / uv_area) : 1.0;
  for (glm::dvec2& p : c.uv) p *= scale;
}

}  // namespace

Chart extractChart(const Mesh& mesh, std::vector<uint32_t> faces) {
  Chart c;
  c.faces = std::move(faces);
  std::unordered_map<uint32_t, uint32_t> index;
  for (uint32_t f : c.faces) {
    glm::uvec3 t;
    for (int k = 0; k < 3; ++k) {
      const uint32_t v = mesh.triangles[f][k];
      auto [it, inserted] = index.try_emplace(v, static_cast<uint32_t>(c.vertices.size()));
      if (inserted) c.vertices.push_back(v);
      t[k] = it->second;
    }
    c.local.push_back(t);
  }
  return c;
}

std::vector<Chart> flattenCharts(const Mesh& mesh, const FaceGraph& graph, std::vector<std::vector<uint32_t>> groups,
                                 AtlasStats& stats) {
  // Disks only, validly flattened: split what is not.
  std::vector<Chart> charts;
  std::vector<std::vector<uint32_t>> pending = std::move(groups);
  while (!pending.empty()) {
    std::vector<uint32_t> faces = std::move(pending.back());
    pending.pop_back();
    Chart c = extractChart(mesh, faces);
    const bool ok = flattenChart(c, mesh, stats);
    if (!ok && c.faces.size() > 1) {
      ++stats.charts_split;
      auto [a, b] = splitInTwo(c.faces, graph.neighbours);
      if (a.empty() || b.empty()) {  // disconnected chart: one face per chart
        for (uint32_t f : c.faces) pending.push_back({f});
      } else {
        pending.push_back(std::move(a));
        pending.push_back(std::move(b));
      }
      continue;
    }
    if (!ok) planarProjection(c, mesh);  // a single degenerate face: any mapping will do
    scaleToArea(c, graph.area);
    const double stretch = chartStretch(c, mesh);
    if (stretch > kMaxStretch && c.faces.size() > 1) {  // too distorted: two smaller charts
      ++stats.charts_split;
      auto [a, b] = splitInTwo(c.faces, graph.neighbours);
      if (!a.empty() && !b.empty()) {
        pending.push_back(std::move(a));
        pending.push_back(std::move(b));
        continue;
      }
    }
    stats.worst_stretch = std::max(stats.worst_stretch, stretch);
    charts.push_back(std::move(c));
  }
  return charts;
}

double chartStretch(const Chart& c, const Mesh& mesh) {
  double sum = 0, area = 0;
  for (size_t i = 0; i < c.local.size(); ++i) {
    const glm::uvec3 t = c.local[i];
    const glm::dvec3 q1(mesh.positions[c.vertices[t.x]]), q2(mesh.positions[c.vertices[t.y]]),
        q3(mesh.positions[c.vertices[t.z]]);
    const glm::dvec2 s1 = c.uv[t.x], s2 = c.uv[t.y], s3 = c.uv[t.z];
    const double a = signedArea(s1, s2, s3), a3 = 0.5 * glm::length(glm::cross(q2 - q1, q3 - q1));
    if (!(a > 1e-300) || !(a3 > 0)) continue;
    const glm::dvec3 ss = (q1 * (s2.y - s3.y) + q2 * (s3.y - s1.y) + q3 * (s1.y - s2.y)) / (2 * a);
    const glm::dvec3 st = (q1 * (s3.x - s2.x) + q2 * (s1.x - s3.x) + q3 * (s2.x - s1.x)) / (2 * a);
    sum += a3 * 0.5 * (glm::dot(ss, ss) + glm::dot(st, st));
    area += a3;
  }
  return area > 0 ? std::sqrt(sum / area) : 1.0;
}

}  // namespace aplod
