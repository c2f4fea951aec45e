#include "mesh/mesh_graph.h"

#include <algorithm>
#include <cstring>
#include <numeric>

namespace aplod {

uint32_t floatKey(float value) {
  if (value == 0.0f) value = 0.0f;
  uint32_t bits;
  std::memcpy(&bits, &value, 4);
  return bits;
}

std::vector<uint32_t> groupEqualKeys(const std::vector<uint32_t>& keys, size_t words, size_t* group_count) {
  const size_t n = words ? keys.size() / words : 0;
  // Open addressing on a hash of the key words; ids are handed out in item order, so the
  // result does not depend on the hash.
  size_t capacity = 16;
  while (capacity < 2 * n) capacity *= 2;
  std::vector<uint32_t> slot_item(capacity, UINT32_MAX);
  std::vector<uint32_t> id(n);
  uint32_t next = 0;
  for (size_t i = 0; i < n; ++i) {
    const uint32_t* key = &keys[i * words];
    uint64_t h = 0x9E3779B97F4A7C15ull;
    for (size_t w = 0; w < words; ++w) h = (h ^ key[w]) * 0xBF58476D1CE4E5B9ull, h ^= h >> 29;
    for (size_t slot = h & (capacity - 1);; slot = (slot + 1) & (capacity - 1)) {
      const uint32_t item = slot_item[slot];
      if (item == UINT32_MAX) {
        slot_item[slot] = static_cast<uint32_t>(i);
        id[i] = next++;
        break;
      }
      if (std::memcmp(&keys[size_t(item) * words], key, words * 4) == 0) {
        id[i] = id[item];
        break;
      }
    }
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
  std::vector<glm::uvec2> ends(corners);  // (smaller, larger) vertex of each corner's edge slot
  uint32_t vertex_count = 0;
  for (size_t f = 0; f < triangles.size(); ++f)
    for (int k = 0; k < 3; ++k) {
      uint32_t a = triangles[f][k], b = triangles[f][(k + 1) % 3];
      if (vertex_map) a = (*vertex_map)[a], b = (*vertex_map)[b];
      ends[3 * f + k] = glm::uvec2(std::min(a, b), std::max(a, b));
      vertex_count = std::max(vertex_count, std::max(a, b) + 1);
    }
  // Bucket the slots by their smaller vertex (counting sort), then order each small bucket
  // by the larger vertex and the slot: edges come out sorted, in linear time.
  std::vector<uint32_t> bucket(vertex_count + 1, 0), slots(corners);
  for (const glm::uvec2& e : ends) ++bucket[e.x + 1];
  for (uint32_t v = 0; v < vertex_count; ++v) bucket[v + 1] += bucket[v];
  std::vector<uint32_t> fill(bucket.begin(), bucket.end() - 1);
  for (uint32_t c = 0; c < corners; ++c) slots[fill[ends[c].x]++] = c;
  g.corner_edge.resize(corners);
  g.edge_corners.resize(corners);
  g.edge_start.reserve(corners / 2 + 2);
  g.edge_vertices.reserve(corners / 2 + 1);
  for (uint32_t v = 0; v < vertex_count; ++v) {
    auto first = slots.begin() + bucket[v], last = slots.begin() + bucket[v + 1];
    std::sort(first, last,
              [&](uint32_t x, uint32_t y) { return ends[x].y != ends[y].y ? ends[x].y < ends[y].y : x < y; });
    for (auto it = first; it != last; ++it) {
      const size_t i = static_cast<size_t>(it - slots.begin());
      if (it == first || ends[*it].y != ends[*(it - 1)].y) {
        g.edge_start.push_back(static_cast<uint32_t>(i));
        g.edge_vertices.push_back(ends[*it]);
      }
      g.edge_corners[i] = *it;
      g.corner_edge[*it] = static_cast<uint32_t>(g.edge_vertices.size() - 1);
    }
  }
  g.edge_start.push_back(static_cast<uint32_t>(corners));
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
  // Per vertex: the place of each face in the vertex's list (valid where stamped with the
  // vertex), a union-find over those places, and the fan number of each root.
  std::vector<uint32_t> local(triangles.size()), stamp(triangles.size(), UINT32_MAX);
  std::vector<uint32_t> parent, fan_of_root;
  auto find = [&](uint32_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  for (uint32_t v = 0; v < vertex_count; ++v) {
    const uint32_t begin = start[v], count = start[v + 1] - begin;
    if (count < 2) continue;
    parent.resize(count);
    for (uint32_t i = 0; i < count; ++i) {
      const uint32_t f = around[begin + i] / 3;
      local[f] = i;
      stamp[f] = v;
      parent[i] = i;
    }
    for (uint32_t i = 0; i < count; ++i) {
      const uint32_t c = around[begin + i], f = c / 3, k = c % 3;
      // The two edge slots of face f that contain the vertex: k (to the next corner) and
      // k + 2 (from the previous one).
      for (uint32_t slot : {3 * f + k, 3 * f + (k + 2) % 3}) {
        const uint32_t e = graph.corner_edge[slot];
        if (graph.faceCount(e) != 2) continue;
        const uint32_t a = graph.edge_corners[graph.edge_start[e]], b = graph.edge_corners[graph.edge_start[e] + 1];
        const uint32_t other = (a == slot ? b : a) / 3;
        if (stamp[other] != v) continue;
        const uint32_t ra = find(i), rb = find(local[other]);
        if (ra != rb) parent[std::max(ra, rb)] = std::min(ra, rb);
      }
    }
    fan_of_root.assign(count, UINT32_MAX);
    uint32_t fans = 0;
    for (uint32_t i = 0; i < count; ++i) {
      uint32_t& number = fan_of_root[find(i)];
      if (number == UINT32_MAX) number = fans++;
      fan[around[begin + i]] = number;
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
