#include "atlas/charts.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <queue>
#include <unordered_map>

#include <glm/geometric.hpp>

#include "mesh/mesh_graph.h"

namespace aplod {

namespace {

using std::numbers::pi;

// Grows one chart after another over the faces, each face in the first chart that takes it.
struct ChartGrower {
  explicit ChartGrower(const FaceGraph& graph)
      : neighbours(graph.neighbours),
        normal(graph.normal),
        area(graph.area),
        chart_id(graph.area.size(), -1),
        island_tag(graph.area.size(), -1) {}

  std::vector<std::vector<uint32_t>> grow(double cone_deg) {
    const size_t nf = area.size();
    const double cos_cone = std::cos(cone_deg * pi / 180);
    std::vector<uint32_t> order(nf);
    for (uint32_t f = 0; f < nf; ++f) order[f] = f;
    std::stable_sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) { return area[a] > area[b]; });
    for (uint32_t seed : order) {
      if (chart_id[seed] >= 0) continue;
      const int id = static_cast<int>(groups.size());
      groups.emplace_back();
      glm::dvec3 sum = growRegion(id, seed, cos_cone);
      closeHoles(id, sum);
      absorbIslands(id, sum);
      // Faces flooded but not absorbed may seed or join later charts.
      for (uint32_t f = 0; f < nf; ++f)
        if (island_tag[f] == id && chart_id[f] < 0) island_tag[f] = -1;
    }
    return std::move(groups);
  }

  // Adds face f to chart id, whose area-weighted normal sum is `sum`.
  void join(int id, uint32_t f, glm::dvec3& sum) {
    chart_id[f] = id;
    groups[id].push_back(f);
    sum += area[f] * normal[f];
  }

  // The region from `seed`, best-aligned neighbours first; returns its area-weighted normal sum.
  glm::dvec3 growRegion(int id, uint32_t seed, double cos_cone) {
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
      join(id, f, sum);
      const glm::dvec3 updated = glm::length(sum) > 0 ? glm::normalize(sum) : normal[seed];
      for (uint32_t n : neighbours[f])
        if (chart_id[n] < 0) queue.push({-glm::dot(normal[n], updated), n});
    }
    return sum;
  }

  // Closes the holes single outlier faces leave (a chart with a hole is no disk): an
  // unassigned face with two or more of its neighbours in the chart joins it while its
  // normal stays within 90 degrees of the chart's.
  void closeHoles(int id, glm::dvec3& sum) {
    for (bool grew = true; grew;) {
      grew = false;
      const glm::dvec3 mean = glm::normalize(sum);
      for (size_t i = 0; i < groups[id].size(); ++i)
        for (uint32_t n : neighbours[groups[id][i]]) {
          if (chart_id[n] >= 0 || glm::dot(normal[n], mean) <= 0) continue;
          int inside = 0;
          for (uint32_t m : neighbours[n]) inside += chart_id[m] == id;
          if (inside < 2) continue;
          join(id, n, sum);
          grew = true;
        }
    }
  }

  // Absorbs the islands the chart encloses: connected unassigned faces whose every
  // neighbour is in this chart (no mesh boundary, no other chart), each at most a quarter
  // of the chart's area. A chart with holes is no disk, and cutting it around every
  // island (bumps on a wall, rivets on a plate) makes hundreds of charts too small for
  // the MIP levels that filter them; one chart with the bumps inside flattens well.
  void absorbIslands(int id, glm::dvec3& sum) {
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
        for (uint32_t f : island) join(id, f, sum);
      }
  }

  const std::vector<std::vector<uint32_t>>& neighbours;
  const std::vector<glm::dvec3>& normal;
  const std::vector<double>& area;
  std::vector<int> chart_id, island_tag;
  std::vector<std::vector<uint32_t>> groups;
};

}  // namespace

FaceGraph faceGraph(const Mesh& mesh) {
  const size_t nf = mesh.triangles.size();
  FaceGraph graph;
  std::vector<std::vector<uint32_t>>& neighbours = graph.neighbours;
  std::vector<glm::dvec3>& normal = graph.normal;
  std::vector<double>& area = graph.area;
  neighbours.resize(nf);
  normal.resize(nf);
  area.resize(nf);
  // Face adjacency across edges with two faces.
  const EdgeGraph g = buildEdgeGraph(mesh.triangles);
  for (uint32_t e = 0; e < g.edgeCount(); ++e)
    if (g.faceCount(e) == 2) {
      const uint32_t a = g.edge_corners[g.edge_start[e]] / 3, b = g.edge_corners[g.edge_start[e] + 1] / 3;
      neighbours[a].push_back(b);
      neighbours[b].push_back(a);
    }
  for (size_t f = 0; f < nf; ++f) {
    const glm::dvec3 n = faceNormalTimes2Area(mesh, f);
    area[f] = 0.5 * glm::length(n);
    normal[f] = area[f] > 0 ? n / (2 * area[f]) : glm::dvec3(0, 0, 1);
  }

  return graph;
}

std::vector<std::vector<uint32_t>> growCharts(const FaceGraph& graph, double cone_deg) {
  return ChartGrower(graph).grow(cone_deg);
}

std::pair<std::vector<uint32_t>, std::vector<uint32_t>> splitInTwo(
    const std::vector<uint32_t>& faces, const std::vector<std::vector<uint32_t>>& neighbours) {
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

}  // namespace aplod
