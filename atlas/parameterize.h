// Flattening the charts of an atlas (DESIGN 5): each chart must be a topological disk,
// mapped without folds or overlaps by LSCM (CGAL), else by a planar projection, and split in
// two where neither works or where its L2 stretch exceeds kMaxStretch; then scaled to the 3D
// area, so that every chart has one texel density.
//
// Based on: Levy et al. Least squares conformal maps for automatic texture atlas generation. 2002.
//           Sander et al. Texture mapping progressive meshes. 2001 (L2 stretch).
#pragma once

#include <cstdint>
#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include "atlas/atlas.h"
#include "atlas/charts.h"
#include "mesh/mesh.h"

namespace aplod {

// Charts whose L2 stretch exceeds this are split (1 is an isometry; 2 stretches a texel by
// about 2 in some direction).
inline constexpr double kMaxStretch = 2.0;

// One chart in its own vertex numbering.
struct Chart {
  std::vector<uint32_t> faces;     // faces of the mesh
  std::vector<uint32_t> vertices;  // local -> mesh vertex
  std::vector<glm::uvec3> local;   // triangles in local numbering
  std::vector<glm::dvec2> uv;      // per local vertex, in world units once scaled
};

// The chart of `faces`, with its vertices numbered in order of first use.
Chart extractChart(const Mesh& mesh, std::vector<uint32_t> faces);

// LSCM of one disk-shaped chart (in its own vertex numbering); false when CGAL refuses it.
bool lscmParameterize(const std::vector<glm::dvec3>& positions, const std::vector<glm::uvec3>& triangles,
                      std::vector<glm::dvec2>& uv);

// Every group of faces as one or more flattened charts, scaled to their 3D area; counts the
// LSCM fallbacks, the splits and the worst stretch in `stats`.
std::vector<Chart> flattenCharts(const Mesh& mesh, const FaceGraph& graph, std::vector<std::vector<uint32_t>> groups,
                                 AtlasStats& stats);

// L2 stretch of a chart (Sander et al. 2001), with its UV scaled to the 3D area.
double chartStretch(const Chart& chart, const Mesh& mesh);

}  // namespace aplod
