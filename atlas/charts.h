// Charts of a coarse LOD's atlas (DESIGN 5): faces grouped by region growing under a
// normal-cone bound, with single-face holes closed and enclosed islands absorbed, so that
// each group can flatten as one disk.
//
// Based on: Sander et al. Texture mapping progressive meshes. 2001.
#pragma once

#include <cstdint>
#include <utility>
#include <vector>

#include <glm/vec3.hpp>

#include "mesh/mesh.h"

namespace aplod {

// The faces as the atlas groups them: neighbours across edges with exactly two faces, unit
// normals (+z for faces without area) and areas.
struct FaceGraph {
  std::vector<std::vector<uint32_t>> neighbours;
  std::vector<glm::dvec3> normal;
  std::vector<double> area;
};
FaceGraph faceGraph(const Mesh& mesh);

// Region growing: from the largest unassigned face, neighbours best aligned with the
// chart's mean normal first, while within `cone_deg` of the seed's and of the mean normal;
// then the holes single outlier faces leave are closed and the islands the chart encloses
// absorbed. Every face is in exactly one group.
std::vector<std::vector<uint32_t>> growCharts(const FaceGraph& graph, double cone_deg);

// Two halves of a chart: the faces nearer (in face-adjacency hops) to one of two faces far
// apart than to the other. One half is empty where the faces are not connected.
std::pair<std::vector<uint32_t>, std::vector<uint32_t>> splitInTwo(
    const std::vector<uint32_t>& faces, const std::vector<std::vector<uint32_t>>& neighbours);

}  // namespace aplod
