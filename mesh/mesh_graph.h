// Connectivity helpers shared by cleaning (mesh_clean.h), topology (topology.h) and the
// readers: grouping of bit-identical keys (vertex welding) and the undirected edge graph of
// a triangle mesh.
#pragma once

#include <cstdint>
#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

namespace aplod {

// Bits of a float with -0 mapped to +0, so that equal values give equal keys.
uint32_t floatKey(float value);

// keys holds `words` uint32 per item. Returns for each item the id of its group of
// identical keys, ids numbered in order of first appearance; *group_count gets their count.
std::vector<uint32_t> groupEqualKeys(const std::vector<uint32_t>& keys, size_t words, size_t* group_count);

// Id per vertex such that vertices at bit-identical positions share an id.
std::vector<uint32_t> weldPositions(const std::vector<glm::vec3>& positions, size_t* unique_count);

// Undirected edges of a triangle mesh. Edge k of face f joins its corners k and (k + 1) % 3;
// the corner 3 f + k "owns" that edge slot.
struct EdgeGraph {
  std::vector<uint32_t> corner_edge;      // 3 #F: edge id of each corner's edge slot
  std::vector<uint32_t> edge_start;       // #E + 1: CSR offsets into edge_corners
  std::vector<uint32_t> edge_corners;     // 3 #F: corner slots around each edge
  std::vector<glm::uvec2> edge_vertices;  // #E: (smaller, larger) vertex id

  size_t edgeCount() const { return edge_vertices.size(); }
  uint32_t faceCount(uint32_t edge) const { return edge_start[edge + 1] - edge_start[edge]; }
};

// Vertex ids are mapped through vertex_map first when it is given (e.g. weldPositions).
EdgeGraph buildEdgeGraph(const std::vector<glm::uvec3>& triangles, const std::vector<uint32_t>* vertex_map = nullptr);

// The fans around each vertex: faces that share the vertex and are joined across edges
// with exactly two faces. Returns for each corner (3 f + k) the index of its fan among the
// fans of its vertex, 0 for the fan of the vertex's first corner; a vertex with any corner
// in fan 1 or above is non-manifold. Vertex ids go through vertex_map when it is given, as
// for the graph, which must have been built with the same map.
std::vector<uint32_t> cornerFans(const std::vector<glm::uvec3>& triangles, const EdgeGraph& graph,
                                 const std::vector<uint32_t>* vertex_map, size_t vertex_count);

// Minimal union-find with path halving.
class DisjointSets {
 public:
  explicit DisjointSets(size_t n);
  uint32_t find(uint32_t x);
  void unite(uint32_t a, uint32_t b);

 private:
  std::vector<uint32_t> parent_;
};

}  // namespace aplod
