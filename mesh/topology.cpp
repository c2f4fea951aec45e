#include "mesh/topology.h"

#include <unordered_map>

#include "mesh/mesh_graph.h"

namespace aplod {

namespace {

struct PerComponent {
  long long v = 0, e = 0, f = 0, loops = 0;
  bool manifold = true, oriented = true, boundary = false;
};

// The figures of a mesh between its welded positions, stage by stage.
struct TopologyCount {
  explicit TopologyCount(const Mesh& m) : mesh(m) {
    weld = weldPositions(mesh.positions, &unique);
    graph = buildEdgeGraph(mesh.triangles, &weld);
    topo.faces = mesh.triangles.size();
    topo.edges = graph.edgeCount();
  }

  void countVertices() {
    std::vector<uint32_t> used(unique, 0);  // vertices per welded position
    std::vector<bool> referenced(unique, false);
    for (size_t v = 0; v < mesh.positions.size(); ++v) ++used[weld[v]];
    for (const glm::uvec3& t : mesh.triangles)
      for (int k = 0; k < 3; ++k) referenced[weld[t[k]]] = true;
    for (size_t p = 0; p < unique; ++p) {
      topo.vertices += referenced[p];
      if (used[p] > 1) topo.seam_vertices += used[p];
    }
  }

  // Components through edges with two or more faces.
  void findComponents() {
    const size_t nf = mesh.triangles.size();
    DisjointSets faces(nf);
    for (uint32_t e = 0; e < graph.edgeCount(); ++e)
      for (uint32_t i = graph.edge_start[e] + 1; i < graph.edge_start[e + 1]; ++i)
        faces.unite(graph.edge_corners[graph.edge_start[e]] / 3, graph.edge_corners[i] / 3);
    std::unordered_map<uint32_t, uint32_t> component_of_root;
    component.resize(nf);
    for (uint32_t f = 0; f < nf; ++f) {
      const auto [it, inserted] =
          component_of_root.try_emplace(faces.find(f), static_cast<uint32_t>(component_of_root.size()));
      component[f] = it->second;
    }
    topo.components = component_of_root.size();
    per.resize(topo.components);
    for (uint32_t f = 0; f < nf; ++f) ++per[component[f]].f;
  }

  // Boundary, misoriented and non-manifold edges.
  void countEdges() {
    boundary = DisjointSets(unique);
    on_boundary.assign(unique, false);
    for (uint32_t e = 0; e < graph.edgeCount(); ++e) {
      PerComponent& c = per[component[graph.edge_corners[graph.edge_start[e]] / 3]];
      ++c.e;
      const uint32_t count = graph.faceCount(e);
      if (count == 1) {
        ++topo.boundary_edges;
        c.boundary = true;
        boundary.unite(graph.edge_vertices[e].x, graph.edge_vertices[e].y);
        on_boundary[graph.edge_vertices[e].x] = on_boundary[graph.edge_vertices[e].y] = true;
      } else if (count == 2) {
        const uint32_t a = graph.edge_corners[graph.edge_start[e]], b = graph.edge_corners[graph.edge_start[e] + 1];
        if (weld[mesh.triangles[a / 3][a % 3]] == weld[mesh.triangles[b / 3][b % 3]]) {
          ++topo.misoriented_edges;
          c.oriented = false;
        }
      } else {
        ++topo.nonmanifold_edges;
        c.manifold = false;
      }
    }
  }

  // Each vertex in the component of its first face; positions with more than one fan.
  void countVertexFans() {
    vertex_component.assign(unique, UINT32_MAX);
    for (uint32_t f = 0; f < mesh.triangles.size(); ++f)
      for (int k = 0; k < 3; ++k) {
        uint32_t& vc = vertex_component[weld[mesh.triangles[f][k]]];
        if (vc == UINT32_MAX) vc = component[f], ++per[component[f]].v;
      }
    const std::vector<uint32_t> fan = cornerFans(mesh.triangles, graph, &weld, unique);
    std::vector<bool> counted(unique, false);
    for (uint32_t c = 0; c < fan.size(); ++c) {
      const uint32_t p = weld[mesh.triangles[c / 3][c % 3]];
      if (fan[c] > 0 && !counted[p]) {
        counted[p] = true;
        ++topo.nonmanifold_vertices;
        per[vertex_component[p]].manifold = false;
      }
    }
  }

  void countBoundaryLoops() {
    std::vector<bool> loop_seen(unique, false);
    for (uint32_t p = 0; p < unique; ++p) {
      if (!on_boundary[p]) continue;
      const uint32_t root = boundary.find(p);
      if (loop_seen[root]) continue;
      loop_seen[root] = true;
      ++topo.boundary_loops;
      ++per[vertex_component[p]].loops;
    }
  }

  void finish() {
    for (const PerComponent& c : per) {
      topo.euler += c.v - c.e + c.f;
      topo.closed_components += c.manifold && !c.boundary;
      const long long twice_genus = 2 - (c.v - c.e + c.f) - c.loops;
      const bool defined = c.manifold && c.oriented && twice_genus >= 0 && twice_genus % 2 == 0;
      topo.genus.push_back(defined ? static_cast<int>(twice_genus / 2) : -1);
    }
  }

  const Mesh& mesh;
  size_t unique = 0;
  std::vector<uint32_t> weld;
  EdgeGraph graph;
  Topology topo;
  std::vector<uint32_t> component, vertex_component;
  std::vector<PerComponent> per;
  DisjointSets boundary{0};
  std::vector<bool> on_boundary;
};

}  // namespace

Topology analyzeTopology(const Mesh& mesh) {
  TopologyCount count(mesh);
  count.countVertices();
  count.findComponents();
  count.countEdges();
  count.countVertexFans();
  count.countBoundaryLoops();
  count.finish();
  return std::move(count.topo);
}

}  // namespace aplod
