#include "lod/atlas.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <queue>
#include <unordered_map>

#include <stb_rect_pack.h>
#include <glm/geometric.hpp>

#include "lod/mesh_graph.h"
#include "prefilter/frame.h"

namespace aplod {

namespace {

using std::numbers::pi;

// Charts whose L2 stretch exceeds this are split (1 is an isometry; 2 stretches a texel by
// about 2 in some direction).
constexpr double kMaxStretch = 2.0;

// One chart in its own vertex numbering.
struct Chart {
  std::vector<uint32_t> faces;     // faces of the mesh
  std::vector<uint32_t> vertices;  // local -> mesh vertex
  std::vector<glm::uvec3> local;   // triangles in local numbering
  std::vector<glm::dvec2> uv;      // per local vertex, in world units once scaled
};

Chart extract(const Mesh& mesh, std::vector<uint32_t> faces) {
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

double signedArea(glm::dvec2 a, glm::dvec2 b, glm::dvec2 c) { return 0.5 * ((b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x)); }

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
  auto orient = [](glm::dvec2 a, glm::dvec2 b, glm::dvec2 p) { return (b.x - a.x) * (p.y - a.y) - (b.y - a.y) * (p.x - a.x); };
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

// Two halves of a chart: the faces nearer (in face-adjacency hops) to one of two faces
// far apart than to the other.
std::pair<std::vector<uint32_t>, std::vector<uint32_t>> splitInTwo(const std::vector<uint32_t>& faces,
                                                                    const std::vector<std::vector<uint32_t>>& neighbours) {
  std::unordered_map<uint32_t, int> in;
  for (uint32_t f : faces) in[f] = -1;
  auto bfs = [&](std::vector<uint32_t> seeds, std::unordered_map<uint32_t, int>& label) {
    std::queue<uint32_t> q;
    for (size_t s = 0; s < seeds.size(); ++s) label[seeds[s]] = static_cast<int>(s), q.push(seeds[s]);
    uint32_t last = seeds.front();
    while (!q.empty()) {
      last = q.front();
      q.pop();
      for (uint32_t n : neighbours[last]) {
        auto it = label.find(n);
        if (it != label.end() && it->second < 0) it->second = label[last], q.push(n);
      }
    }
    return last;
  };
  auto fresh = in;
  const uint32_t a = bfs({faces.front()}, fresh);
  fresh = in;
  const uint32_t b = bfs({a}, fresh);
  fresh = in;
  bfs({a, b}, fresh);
  std::pair<std::vector<uint32_t>, std::vector<uint32_t>> halves;
  for (uint32_t f : faces) (fresh[f] == 1 ? halves.second : halves.first).push_back(f);
  return halves;
}

// L2 stretch of a chart (Sander et al. 2001), with UV scaled to the 3D area.
double chartStretch(const Chart& c, const Mesh& mesh) {
  double sum = 0, area = 0;
  for (size_t i = 0; i < c.local.size(); ++i) {
    const glm::uvec3 t = c.local[i];
    const glm::dvec3 q1(mesh.positions[c.vertices[t.x]]), q2(mesh.positions[c.vertices[t.y]]), q3(mesh.positions[c.vertices[t.z]]);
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

// Andrew's monotone chain.
std::vector<glm::dvec2> convexHull(std::vector<glm::dvec2> p) {
  std::sort(p.begin(), p.end(), [](glm::dvec2 a, glm::dvec2 b) { return a.x != b.x ? a.x < b.x : a.y < b.y; });
  if (p.size() < 3) return p;
  std::vector<glm::dvec2> hull(2 * p.size());
  size_t k = 0;
  auto cross = [](glm::dvec2 o, glm::dvec2 a, glm::dvec2 b) { return (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x); };
  for (size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && cross(hull[k - 2], hull[k - 1], p[i]) <= 0) --k;
    hull[k++] = p[i];
  }
  for (size_t i = p.size() - 1, t = k + 1; i > 0; --i) {
    while (k >= t && cross(hull[k - 2], hull[k - 1], p[i - 1]) <= 0) --k;
    hull[k++] = p[i - 1];
  }
  hull.resize(k - 1);
  return hull;
}

// Turns the chart so that its bounding box is smallest (one side along a hull edge) and
// moves its corner to the origin; returns the box size.
glm::dvec2 orient(Chart& c) {
  const std::vector<glm::dvec2> hull = convexHull(c.uv);
  double best_area = INFINITY, best_angle = 0;
  for (size_t i = 0; i < hull.size(); ++i) {
    const glm::dvec2 e = hull[(i + 1) % hull.size()] - hull[i];
    if (glm::length(e) == 0) continue;
    const double angle = -std::atan2(e.y, e.x), cs = std::cos(angle), sn = std::sin(angle);
    glm::dvec2 lo(INFINITY), hi(-INFINITY);
    for (glm::dvec2 p : hull) {
      const glm::dvec2 r(cs * p.x - sn * p.y, sn * p.x + cs * p.y);
      lo = glm::min(lo, r), hi = glm::max(hi, r);
    }
    const double area = (hi.x - lo.x) * (hi.y - lo.y);
    if (area < best_area) best_area = area, best_angle = angle;
  }
  const double cs = std::cos(best_angle), sn = std::sin(best_angle);
  glm::dvec2 lo(INFINITY), hi(-INFINITY);
  for (glm::dvec2& p : c.uv) {
    p = glm::dvec2(cs * p.x - sn * p.y, sn * p.x + cs * p.y);
    lo = glm::min(lo, p), hi = glm::max(hi, p);
  }
  // Taller than wide packs better in stb's skyline: make every chart so.
  const bool turn = hi.x - lo.x > hi.y - lo.y;
  for (glm::dvec2& p : c.uv) {
    p -= lo;
    if (turn) p = glm::dvec2(p.y, hi.x - lo.x - p.x);
  }
  return turn ? glm::dvec2(hi.y - lo.y, hi.x - lo.x) : hi - lo;
}

}  // namespace

AtlasStats buildAtlas(Mesh& mesh, const AtlasOptions& o, std::vector<uint32_t>* chart_of_face) {
  AtlasStats stats;
  const size_t nf = mesh.triangles.size();
  mesh.corner_uvs.assign(3 * nf, glm::vec2(0.0f));
  if (nf == 0) return stats;

  // Face adjacency across edges with two faces.
  const EdgeGraph g = buildEdgeGraph(mesh.triangles);
  std::vector<std::vector<uint32_t>> neighbours(nf);
  for (uint32_t e = 0; e < g.edgeCount(); ++e)
    if (g.faceCount(e) == 2) {
      const uint32_t a = g.edge_corners[g.edge_start[e]] / 3, b = g.edge_corners[g.edge_start[e] + 1] / 3;
      neighbours[a].push_back(b);
      neighbours[b].push_back(a);
    }
  std::vector<glm::dvec3> normal(nf);
  std::vector<double> area(nf);
  for (size_t f = 0; f < nf; ++f) {
    const glm::dvec3 n = faceNormalTimes2Area(mesh, f);
    area[f] = 0.5 * glm::length(n);
    normal[f] = area[f] > 0 ? n / (2 * area[f]) : glm::dvec3(0, 0, 1);
  }

  // Region growing: from the largest unassigned face, add neighbours best aligned with
  // the chart's mean normal first, while within the cone of the seed and of the mean.
  const double cos_cone = std::cos(o.cone_deg * pi / 180);
  std::vector<int> chart_id(nf, -1), island_tag(nf, -1);
  std::vector<uint32_t> order(nf);
  for (uint32_t f = 0; f < nf; ++f) order[f] = f;
  std::stable_sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) { return area[a] > area[b]; });
  std::vector<std::vector<uint32_t>> groups;
  for (uint32_t seed : order) {
    if (chart_id[seed] >= 0) continue;
    const int id = static_cast<int>(groups.size());
    groups.emplace_back();
    glm::dvec3 sum(0.0);
    using Candidate = std::pair<double, uint32_t>;  // (-alignment, face)
    std::priority_queue<Candidate, std::vector<Candidate>, std::greater<>> queue;
    queue.push({-1.0, seed});
    while (!queue.empty()) {
      const uint32_t f = queue.top().second;
      queue.pop();
      if (chart_id[f] >= 0) continue;
      const glm::dvec3 mean = glm::length(sum) > 0 ? glm::normalize(sum) : normal[seed];
      if (f != seed && (glm::dot(normal[f], normal[seed]) < cos_cone || glm::dot(normal[f], mean) < cos_cone)) continue;
      chart_id[f] = id;
      groups[id].push_back(f);
      sum += area[f] * normal[f];
      const glm::dvec3 updated = glm::length(sum) > 0 ? glm::normalize(sum) : normal[seed];
      for (uint32_t n : neighbours[f])
        if (chart_id[n] < 0) queue.push({-glm::dot(normal[n], updated), n});
    }
    // Close the holes single outlier faces leave (a chart with a hole is no disk): an
    // unassigned face with two or more of its neighbours in the chart joins it while its
    // normal stays within 90 degrees of the chart's.
    for (bool grew = true; grew;) {
      grew = false;
      const glm::dvec3 mean = glm::normalize(sum);
      for (size_t i = 0; i < groups[id].size(); ++i)
        for (uint32_t n : neighbours[groups[id][i]]) {
          if (chart_id[n] >= 0 || glm::dot(normal[n], mean) <= 0) continue;
          int inside = 0;
          for (uint32_t m : neighbours[n]) inside += chart_id[m] == id;
          if (inside < 2) continue;
          chart_id[n] = id;
          groups[id].push_back(n);
          sum += area[n] * normal[n];
          grew = true;
        }
    }
    // Absorb the islands the chart encloses: connected unassigned faces whose every
    // neighbour is in this chart (no mesh boundary, no other chart), each at most a quarter
    // of the chart's area. A chart with holes is no disk, and cutting it around every
    // island (bumps on a wall, rivets on a plate) makes hundreds of charts too small for
    // the MIP levels that filter them; one chart with the bumps inside flattens well.
    double chart_area = 0;
    for (uint32_t f : groups[id]) chart_area += area[f];
    const size_t grown = groups[id].size();
    for (size_t i = 0; i < grown; ++i)
      for (uint32_t start : neighbours[groups[id][i]]) {
        if (chart_id[start] >= 0 || island_tag[start] >= 0) continue;
        std::vector<uint32_t> island = {start};
        island_tag[start] = id;
        bool enclosed = true;
        double island_area = 0;
        for (size_t k = 0; k < island.size(); ++k) {
          const uint32_t f = island[k];
          island_area += area[f];
          if (neighbours[f].size() < 3) enclosed = false;  // on the mesh boundary
          for (uint32_t m : neighbours[f]) {
            if (chart_id[m] >= 0) {
              if (chart_id[m] != id) enclosed = false;
            } else if (island_tag[m] < 0) {
              island_tag[m] = id;
              island.push_back(m);
            }
          }
        }
        if (!enclosed || island_area > 0.25 * chart_area) continue;
        for (uint32_t f : island) {
          chart_id[f] = id;
          groups[id].push_back(f);
          sum += area[f] * normal[f];
        }
      }
    // Faces flooded but not absorbed may seed or join later charts.
    for (uint32_t f = 0; f < nf; ++f)
      if (island_tag[f] == id && chart_id[f] < 0) island_tag[f] = -1;
  }

  // Disks only, validly flattened: split what is not.
  std::vector<Chart> charts;
  std::vector<std::vector<uint32_t>> pending = std::move(groups);
  while (!pending.empty()) {
    std::vector<uint32_t> faces = std::move(pending.back());
    pending.pop_back();
    Chart c = extract(mesh, faces);
    bool ok = c.local.size() == 1 || isDisk(c);
    if (ok) {
      ok = lscmParameterize([&] {
        std::vector<glm::dvec3> p;
        for (uint32_t v : c.vertices) p.emplace_back(mesh.positions[v]);
        return p;
      }(), c.local, c.uv);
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
    }
    if (!ok && c.faces.size() > 1) {
      ++stats.charts_split;
      auto [a, b] = splitInTwo(c.faces, neighbours);
      if (a.empty() || b.empty()) {  // disconnected chart: one face per chart
        for (uint32_t f : c.faces) pending.push_back({f});
      } else {
        pending.push_back(std::move(a));
        pending.push_back(std::move(b));
      }
      continue;
    }
    if (!ok) planarProjection(c, mesh);  // a single degenerate face: any mapping will do
    // Scale to the 3D area: one texel density for all charts.
    double uv_area = 0, area3d = 0;
    for (size_t i = 0; i < c.local.size(); ++i) {
      uv_area += std::abs(signedArea(c.uv[c.local[i].x], c.uv[c.local[i].y], c.uv[c.local[i].z]));
      area3d += area[c.faces[i]];
    }
    const double scale = uv_area > 0 && area3d > 0 ? std::sqrt(area3d / uv_area) : 1.0;
    for (glm::dvec2& p : c.uv) p *= scale;
    const double stretch = chartStretch(c, mesh);
    if (stretch > kMaxStretch && c.faces.size() > 1) {  // too distorted: two smaller charts
      ++stats.charts_split;
      auto [a, b] = splitInTwo(c.faces, neighbours);
      if (!a.empty() && !b.empty()) {
        pending.push_back(std::move(a));
        pending.push_back(std::move(b));
        continue;
      }
    }
    stats.worst_stretch = std::max(stats.worst_stretch, stretch);
    charts.push_back(std::move(c));
  }
  stats.charts = charts.size();

  // Pack at the asked texel size in the smallest power-of-two square; if even max_size is
  // too small, coarsen the texel until it fits.
  std::vector<glm::dvec2> sizes;
  double total_area = 0;
  for (Chart& c : charts) {
    sizes.push_back(orient(c));
    for (size_t i = 0; i < c.local.size(); ++i) total_area += area[c.faces[i]];
  }
  double texel = o.texel_size > 0 ? o.texel_size : std::sqrt(total_area) / 256;
  std::vector<stbrp_rect> rects(charts.size());
  // Packs every chart at `t` world units per texel into w x h; true when all fit.
  auto pack = [&](double t, int w, int h) {
    for (size_t i = 0; i < charts.size(); ++i) {
      const double rw = std::ceil(sizes[i].x / t) + 1 + 2 * o.gutter, rh = std::ceil(sizes[i].y / t) + 1 + 2 * o.gutter;
      if (!(rw <= w && rh <= h)) return false;  // also keeps stb from rects it cannot take
      rects[i].id = static_cast<int>(i);
      rects[i].w = static_cast<int>(rw);
      rects[i].h = static_cast<int>(rh);
    }
    std::vector<stbrp_node> nodes(static_cast<size_t>(w));
    stbrp_context context;
    stbrp_init_target(&context, w, h, nodes.data(), w);
    return stbrp_pack_rects(&context, rects.data(), static_cast<int>(rects.size())) == 1;
  };
  auto rectArea = [&](double t) {
    double a = 0;
    for (const glm::dvec2& size : sizes) a += (std::ceil(size.x / t) + 1 + 2 * o.gutter) * (std::ceil(size.y / t) + 1 + 2 * o.gutter);
    return a;
  };
  int width = 0, height = 0;
  // Charts alone cannot be larger than the largest atlas: start no finer than that.
  const double finest = std::sqrt(total_area) / o.max_size;
  if (texel < finest) {
    texel = finest;
    stats.capped = true;
  }
  for (int attempt = 0; attempt < 200 && width == 0; ++attempt) {
    // Power-of-two sizes in order of area: s x s/2, then s x s, then 2s x s/2 ... up to max.
    int w = 1, h = 1;
    while (double(w) * h < rectArea(texel) && w < o.max_size) (w == h ? w : h) *= 2;
    for (; w <= o.max_size && h <= o.max_size; (w == h ? w : h) *= 2)
      if (pack(texel, w, h)) {
        width = w, height = h;
        break;
      }
    if (width == 0) {
      texel *= 1.1;
      stats.capped = true;
    }
  }
  // The power-of-two size leaves room: use it for finer texels (the largest refinement,
  // up to 2x, that still fits), at no cost in memory.
  if (width > 0) {
    double lo = texel / 2, hi = texel;
    for (int i = 0; i < 10; ++i) {
      const double mid = 0.5 * (lo + hi);
      (pack(mid, width, height) ? hi : lo) = mid;
    }
    texel = hi;
    pack(texel, width, height);
  }
  stats.width = width;
  stats.height = height;
  stats.texel_size = texel;

  double chart_texels = 0;
  for (size_t i = 0; i < charts.size(); ++i) {
    const Chart& c = charts[i];
    const stbrp_rect& r = rects[i];
    const glm::dvec2 origin(r.x + o.gutter + 0.5, r.y + o.gutter + 0.5);
    for (size_t j = 0; j < c.local.size(); ++j) {
      const uint32_t f = c.faces[j];
      for (int k = 0; k < 3; ++k) {
        const glm::dvec2 texels = origin + c.uv[c.local[j][k]] / texel;
        mesh.corner_uvs[3 * f + k] = glm::vec2(texels / glm::dvec2(width, height));
      }
      chart_texels += area[f] / (texel * texel);
      if (chart_of_face) {
        chart_of_face->resize(nf);
        (*chart_of_face)[f] = static_cast<uint32_t>(i);
      }
    }
  }
  stats.packing_efficiency = width > 0 ? chart_texels / (double(width) * height) : 0;
  return stats;
}

}  // namespace aplod
