#include "atlas/atlas.h"

#include <algorithm>

#include "atlas/charts.h"
#include "atlas/pack.h"
#include "atlas/parameterize.h"
#include "util/check.h"

namespace aplod {

double atlasTexelSize(double error, double pixel_error, double full_mean_edge) {
  return std::max(error > 0 ? error / pixel_error : 0.0, 0.25 * full_mean_edge);
}

AtlasStats buildAtlas(Mesh& mesh, const AtlasOptions& o, std::vector<uint32_t>* chart_of_face) {
  checkMesh(mesh);
  CHECK_GT(o.max_size, 0);
  CHECK_GE(o.gutter, 0);
  AtlasStats stats;
  mesh.corner_uvs.assign(3 * mesh.triangles.size(), glm::vec2(0.0f));
  if (mesh.triangles.empty()) return stats;
  const FaceGraph graph = faceGraph(mesh);
  std::vector<Chart> charts = flattenCharts(mesh, graph, growCharts(graph, o.cone_deg), stats);
  stats.charts = charts.size();
  packCharts(charts, graph.area, o, mesh, stats, chart_of_face);
  return stats;
}

}  // namespace aplod
