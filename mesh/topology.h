// Topological figures of a mesh, taken between positions: vertices at the same position
// count as one, so attribute seams (split normals, colour edges) do not show up as holes.
#pragma once

#include <cstddef>
#include <vector>

#include "mesh/mesh.h"

namespace aplod {

struct Topology {
  size_t vertices = 0;  // distinct positions used by faces
  size_t edges = 0;
  size_t faces = 0;
  size_t boundary_edges = 0;        // edges with one face
  size_t boundary_loops = 0;        // connected chains of boundary edges
  size_t nonmanifold_edges = 0;     // edges with three or more faces
  size_t nonmanifold_vertices = 0;  // positions whose faces form more than one fan
  size_t seam_vertices = 0;         // vertices that share their position with another vertex
  size_t components = 0;            // connected through shared edges
  size_t closed_components = 0;     // manifold, no boundary
  size_t misoriented_edges = 0;     // two-face edges whose faces run it the same way
  long long euler = 0;              // V - E + F
  // Per component in order of their first face: (2 - chi - boundary loops) / 2 for
  // orientable manifold components, -1 where the genus is not defined.
  std::vector<int> genus;

  bool manifold() const { return nonmanifold_edges == 0 && nonmanifold_vertices == 0; }
  bool closed() const { return manifold() && boundary_edges == 0; }
  bool oriented() const { return misoriented_edges == 0; }
};

Topology analyzeTopology(const Mesh& mesh);

}  // namespace aplod
