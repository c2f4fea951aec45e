// CGAL's edge collapse with Garland-Heckbert plane quadrics: the second simplification
// engine. Kept in its own translation unit (CGAL headers cost 30 s and 1.5 GB each).
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/Surface_mesh_simplification/Edge_collapse_visitor_base.h>
#include <CGAL/Surface_mesh_simplification/Policies/Edge_collapse/Bounded_normal_change_filter.h>
#include <CGAL/Surface_mesh_simplification/Policies/Edge_collapse/Count_stop_predicate.h>
#include <CGAL/Surface_mesh_simplification/Policies/Edge_collapse/GarlandHeckbert_plane_policies.h>
#include <CGAL/Surface_mesh_simplification/edge_collapse.h>

#include "lod/simplify_cgal.h"

namespace aplod {

namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using SurfaceMesh = CGAL::Surface_mesh<Kernel::Point_3>;
namespace SMS = CGAL::Surface_mesh_simplification;

// CGAL 5.5 counts edges, not faces (no Face_count_stop_predicate until 5.6): stop once
// the live faces reach the target.
struct FaceCountStop {
  size_t target;
  template <class Profile>
  bool operator()(const double&, const Profile& profile, std::size_t, std::size_t) const {
    return CGAL::num_faces(profile.surface_mesh()) - removed_faces <= target;
  }
  size_t removed_faces = 0;
};

// Counts the faces each collapse removes (two, or one next to a boundary).
struct CountRemoved : SMS::Edge_collapse_visitor_base<SurfaceMesh> {
  FaceCountStop* stop;
  void OnCollapsing(const SMS::Edge_profile<SurfaceMesh>& profile, const boost::optional<Kernel::Point_3>&) {
    stop->removed_faces += (profile.left_face_exists() ? 1 : 0) + (profile.right_face_exists() ? 1 : 0);
  }
};

}  // namespace

Mesh simplifyCgal(const Mesh& welded, size_t target_triangles) {
  SurfaceMesh sm;
  std::vector<SurfaceMesh::Vertex_index> vertices;
  vertices.reserve(welded.positions.size());
  for (const glm::vec3& p : welded.positions) vertices.push_back(sm.add_vertex(Kernel::Point_3(p.x, p.y, p.z)));
  for (const glm::uvec3& t : welded.triangles) sm.add_face(vertices[t.x], vertices[t.y], vertices[t.z]);

  SMS::GarlandHeckbert_plane_policies<SurfaceMesh, Kernel> policies(sm);
  FaceCountStop stop{target_triangles};
  CountRemoved visitor;
  visitor.stop = &stop;
  // The filter refuses collapses that turn a face by more than 90 degrees (fold-overs).
  SMS::edge_collapse(sm, std::ref(stop),
                     CGAL::parameters::get_cost(policies.get_cost())
                         .get_placement(policies.get_placement())
                         .filter(SMS::Bounded_normal_change_filter<>())
                         .visitor(visitor));
  sm.collect_garbage();

  Mesh out;
  out.positions.reserve(sm.number_of_vertices());
  for (auto v : sm.vertices()) {
    const Kernel::Point_3& p = sm.point(v);
    out.positions.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z()));
  }
  for (auto f : sm.faces()) {
    glm::uvec3 t;
    int k = 0;
    for (auto v : CGAL::vertices_around_face(sm.halfedge(f), sm)) t[k++] = static_cast<uint32_t>(v.idx());
    out.triangles.push_back(t);
  }
  return out;
}

}  // namespace aplod
