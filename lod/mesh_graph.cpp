#include "lod/mesh_graph.h"

#include <algorithm>
#include <cstring>
#include <numeric>
#include <unordered_map>

namespace aplod {

uint32_t floatKey(float value) {
  if (value == 0.0f) value = 0.0f;
  uint32_t bits;
  std::memcpy(&bits, &value, 4);
  return bits;
}

std::vector<uint32_t> groupEqualKeys(const std::vector<uint32_t>& keys, size_t words, size_t* group_count) {
  const size_t n = words ? keys.size() / words : 0;
  std::vector<uint32_t> order(n);
  std::iota(order.begin(), order.end(), 0u);
  auto less = [&](uint32_t a, uint32_t b) {
    const int c = std::memcmp(&keys[a * words], &keys[b * words], words * 4);
    return c != 0 ? c < 0 : a < b;
  };
  auto equal = [&](uint32_t a, uint32_t b) { return std::memcmp(&keys[a * words], &keys[b * words], words * 4) == 0; };
  std::sort(order.begin(), order.end(), less);
  // Each sorted run of equal keys starts with its smallest item: the group's first appearance.
  std::vector<uint32_t> first(n);
  for (size_t i = 0; i < n;) {
    size_t j = i;
    while (j < n && equal(order[j], order[i])) first[order[j++]] = order[i];
    i = j;
  }
  std::vector<uint32_t> id(n), id_of_first(n, UINT32_MAX);
  uint32_t next = 0;
  for (size_t i = 0; i < n; ++i) {
    uint32_t& g = id_of_first[first[i]];
    if (g == UINT32_MAX) g = next++;
    id[i] = g;
  }
  if (group_count) *group_count = next;
  return id;
}

std::vector<uint32_t> weldPositions(const std::vector<glm::vec3>& positions, size_t* unique_count) {
  std::vector<uint32_t> keys(3 * positions.size());
  for (size_t i = 0; i < positions.size(); ++i)
    for (int a = 0; a < 3; ++a) keys[3 * i + a] = floatKey(positions[i][a]);
  return groupEqualKeys(keys, 3, unique_count);
}

EdgeGraph buildEdgeGraph(const std::vector<glm::uvec3>& triangles, const std::vector<uint32_t>* vertex_map) {
  EdgeGraph g;
  const size_t corners = 3 * triangles.size();
  struct Slot {
    uint32_t a, b, corner;
  };
  std::vector<Slot> slots(corners);
  for (size_t f = 0; f < triangles.size(); ++f) {
    for (int k = 0; k < 3; ++k) {
      uint32_t a = triangles[f][k], b = triangles[f][(k + 1) % 3];
      if (vertex_map) a = (*vertex_map)[a], b = (*vertex_map)[b];
      if (a > b) std::swap(a, b);
      slots[3 * f + k] = {a, b, static_cast<uint32_t>(3 * f + k)};
    }
  }
  std::sort(slots.begin(), slots.end(), [](const Slot& x, const Slot& y) {
    return x.a != y.a ? x.a < y.a : x.b != y.b ? x.b < y.b : x.corner < y.corner;
  });
  g.corner_edge.resize(corners);
  g.edge_corners.resize(corners);
  g.edge_start.push_back(0);
  for (size_t i = 0; i < corners; ++i) {
    if (i > 0 && (slots[i].a != slots[i - 1].a || slots[i].b != slots[i - 1].b)) g.edge_start.push_back(static_cast<uint32_t>(i));
    if (i == 0 || g.edge_vertices.size() < g.edge_start.size()) g.edge_vertices.emplace_back(slots[i].a, slots[i].b);
    g.edge_corners[i] = slots[i].corner;
    g.corner_edge[slots[i].corner] = static_cast<uint32_t>(g.edge_vertices.size() - 1);
  }
  g.edge_start.push_back(static_cast<uint32_t>(corners));
  if (corners == 0) g.edge_start = {0};
  return g;
}

std::vector<uint32_t> cornerFans(const std::vector<glm::uvec3>& triangles, const EdgeGraph& graph,
                                 const std::vector<uint32_t>* vertex_map, size_t vertex_count) {
  auto vertexOf = [&](uint32_t corner) {
    const uint32_t v = triangles[corner / 3][corner % 3];
    return vertex_map ? (*vertex_map)[v] : v;
  };
  const size_t corners = 3 * triangles.size();
  std::vector<uint32_t> start(vertex_count + 1, 0), around(corners);
  for (uint32_t c = 0; c < corners; ++c) ++start[vertexOf(c) + 1];
  for (size_t v = 0; v < vertex_count; ++v) start[v + 1] += start[v];
  std::vector<uint32_t> fill(start.begin(), start.end() - 1);
  for (uint32_t c = 0; c < corners; ++c) around[fill[vertexOf(c)]++] = c;

  std::vector<uint32_t> fan(corners, 0);
  std::unordered_map<uint32_t, uint32_t> local;  // face -> its place around the vertex
  std::unordered_map<uint32_t, uint32_t> fan_of_root;
  for (size_t v = 0; v < vertex_count; ++v) {
    const uint32_t begin = start[v], count = start[v + 1] - begin;
    if (count < 2) continue;
    local.clear();
    for (uint32_t i = 0; i < count; ++i) local[around[begin + i] / 3] = i;
    DisjointSets sets(count);
    for (uint32_t i = 0; i < count; ++i) {
      const uint32_t c = around[begin + i], f = c / 3, k = c % 3;
      // The two edge slots of face f that contain the vertex: k (to the next corner) and
      // k + 2 (from the previous one).
      for (uint32_t slot : {3 * f + k, 3 * f + (k + 2) % 3}) {
        const uint32_t e = graph.corner_edge[slot];
        if (graph.faceCount(e) != 2) continue;
        const uint32_t a = graph.edge_corners[graph.edge_start[e]], b = graph.edge_corners[graph.edge_start[e] + 1];
        const auto it = local.find((a == slot ? b : a) / 3);
        if (it != local.end()) sets.unite(i, it->second);
      }
    }
    fan_of_root.clear();
    for (uint32_t i = 0; i < count; ++i) {
      const auto [it, inserted] = fan_of_root.try_emplace(sets.find(i), static_cast<uint32_t>(fan_of_root.size()));
      fan[around[begin + i]] = it->second;
    }
  }
  return fan;
}

DisjointSets::DisjointSets(size_t n) : parent_(n) { std::iota(parent_.begin(), parent_.end(), 0u); }

uint32_t DisjointSets::find(uint32_t x) {
  while (parent_[x] != x) x = parent_[x] = parent_[parent_[x]];
  return x;
}

void DisjointSets::unite(uint32_t a, uint32_t b) {
  a = find(a), b = find(b);
  if (a != b) parent_[std::max(a, b)] = std::min(a, b);
}

}  // namespace aplod
