// CGAL's least-squares conformal maps for one chart (its own translation unit: CGAL).
#include <CGAL/Simple_cartesian.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/Surface_mesh_parameterization/LSCM_parameterizer_3.h>
#include <CGAL/Surface_mesh_parameterization/parameterize.h>

#include "atlas/parameterize.h"

namespace aplod {

bool lscmParameterize(const std::vector<glm::dvec3>& positions, const std::vector<glm::uvec3>& triangles,
                      std::vector<glm::dvec2>& uv) {
  using Kernel = CGAL::Simple_cartesian<double>;
  using SurfaceMesh = CGAL::Surface_mesh<Kernel::Point_3>;
  namespace SMP = CGAL::Surface_mesh_parameterization;
  SurfaceMesh sm;
  for (const glm::dvec3& p : positions) sm.add_vertex(Kernel::Point_3(p.x, p.y, p.z));
  for (const glm::uvec3& t : triangles)
    if (sm.add_face(SurfaceMesh::Vertex_index(t.x), SurfaceMesh::Vertex_index(t.y), SurfaceMesh::Vertex_index(t.z)) ==
        SurfaceMesh::null_face())
      return false;  // not a manifold disk
  SurfaceMesh::Halfedge_index border;
  bool found = false;
  for (auto h : sm.halfedges())
    if (sm.is_border(h)) {
      border = h;
      found = true;
      break;
    }
  if (!found) return false;
  auto uvmap = sm.add_property_map<SurfaceMesh::Vertex_index, Kernel::Point_2>("v:uv").first;
  if (SMP::parameterize(sm, SMP::LSCM_parameterizer_3<SurfaceMesh>(), border, uvmap) != SMP::OK) return false;
  uv.resize(positions.size());
  for (auto v : sm.vertices()) uv[v.idx()] = glm::dvec2(uvmap[v].x(), uvmap[v].y());
  return true;
}

}  // namespace aplod
