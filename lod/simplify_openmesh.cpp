// OpenMesh's Decimater as a simplification engine (its own translation unit: OpenMesh's
// decimater headers are heavy).
// The mesh kernel first: OpenMesh's QuadricT.hh uses its vector traits without including them.
#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>

#include <OpenMesh/Core/Geometry/QuadricT.hh>
#include <OpenMesh/Tools/Decimater/DecimaterT.hh>
#include <OpenMesh/Tools/Decimater/McDecimaterT.hh>
#include <OpenMesh/Tools/Decimater/ModBaseT.hh>
#include <OpenMesh/Tools/Decimater/ModNormalFlippingT.hh>

#include <OpenMesh/Core/System/omstream.hh>

#include "lod/simplify_openmesh.h"

namespace aplod {

namespace {

struct Traits : public OpenMesh::DefaultTraits {
  typedef OpenMesh::Vec3d Point;  // double positions: quadric errors near 1e-12 of the size stay exact
  typedef OpenMesh::Vec3d Normal;
  VertexAttributes(OpenMesh::Attributes::Status);
  EdgeAttributes(OpenMesh::Attributes::Status);
  FaceAttributes(OpenMesh::Attributes::Status | OpenMesh::Attributes::Normal);
};
using OmMesh = OpenMesh::TriMesh_ArrayKernelT<Traits>;

// Garland-Heckbert quadrics with boundary constraints: each face adds its area-weighted
// plane to its corners, each boundary edge the plane through it perpendicular to its face,
// weighted by 100 times the edge's squared length (CGAL's default discontinuity
// multiplier), so that boundaries keep their shape and corners. Halfedge collapse v0 -> v1
// costs Q(v0) + Q(v1) at p1.
template <class MeshT>
class ModBoundaryQuadricT : public OpenMesh::Decimater::ModBaseT<MeshT> {
 public:
  DECIMATING_MODULE(ModBoundaryQuadricT, MeshT, BoundaryQuadric);
  using Q = OpenMesh::Geometry::QuadricT<double>;

  explicit ModBoundaryQuadricT(MeshT& mesh) : Base(mesh, false) { mesh.add_property(quadrics_); }
  ~ModBoundaryQuadricT() override { Base::mesh().remove_property(quadrics_); }

  void initialize() override {
    MeshT& m = Base::mesh();
    for (auto v : m.vertices()) m.property(quadrics_, v).clear();
    for (auto f : m.faces()) {
      auto fv = m.fv_iter(f);
      const auto a = m.point(*fv), b = m.point(*++fv), c = m.point(*++fv);
      auto n = (b - a) % (c - a);
      const double twice_area = n.norm();
      if (!(twice_area > 0)) continue;
      n /= twice_area;
      Q q(n[0], n[1], n[2], -(n | a));
      q *= 0.5 * twice_area;
      for (auto v : m.fv_range(f)) m.property(quadrics_, v) += q;
    }
    for (auto h : m.halfedges()) {
      if (!m.is_boundary(h)) continue;
      const auto face = m.face_handle(m.opposite_halfedge_handle(h));
      const auto a = m.point(m.from_vertex_handle(h)), b = m.point(m.to_vertex_handle(h));
      auto n = (b - a) % m.normal(face);
      const double len = n.norm();
      if (!(len > 0)) continue;
      n /= len;
      Q q(n[0], n[1], n[2], -(n | a));
      q *= 100.0 * (b - a).sqrnorm();
      m.property(quadrics_, m.from_vertex_handle(h)) += q;
      m.property(quadrics_, m.to_vertex_handle(h)) += q;
    }
  }

  float collapse_priority(const CollapseInfo& ci) override {
    Q q = Base::mesh().property(quadrics_, ci.v0);
    q += Base::mesh().property(quadrics_, ci.v1);
    // Quadric errors are squared lengths; float keeps 7 digits of the relative order.
    return static_cast<float>(std::max(q(ci.p1), 0.0));
  }

  void postprocess_collapse(const CollapseInfo& ci) override {
    Base::mesh().property(quadrics_, ci.v1) += Base::mesh().property(quadrics_, ci.v0);
  }

 private:
  OpenMesh::VPropHandleT<Q> quadrics_;
};

OmMesh toOpenMesh(const Mesh& mesh) {
  OmMesh om;
  std::vector<OmMesh::VertexHandle> handles;
  handles.reserve(mesh.positions.size());
  for (const glm::vec3& p : mesh.positions) handles.push_back(om.add_vertex(OmMesh::Point(p.x, p.y, p.z)));
  for (const glm::uvec3& t : mesh.triangles) om.add_face(handles[t.x], handles[t.y], handles[t.z]);
  om.update_face_normals();
  return om;
}

Mesh fromOpenMesh(OmMesh om) {
  om.garbage_collection();
  Mesh mesh;
  mesh.positions.reserve(om.n_vertices());
  for (auto v : om.vertices()) {
    const auto p = om.point(v);
    mesh.positions.emplace_back(static_cast<float>(p[0]), static_cast<float>(p[1]), static_cast<float>(p[2]));
  }
  mesh.triangles.reserve(om.n_faces());
  for (auto f : om.faces()) {
    auto fv = om.fv_iter(f);
    const uint32_t a = fv->idx(), b = (++fv)->idx(), c = (++fv)->idx();
    mesh.triangles.emplace_back(a, b, c);
  }
  return mesh;
}

size_t liveFaces(const OmMesh& om) {
  size_t n = 0;
  for (auto f : om.faces()) n += !om.status(f).deleted();
  return n;
}

template <class Decimater>
std::vector<Mesh> openMeshChain(const Mesh& welded, const std::vector<size_t>& targets, bool multiple_choice,
                                const ProgressFn& progress) {
  OmMesh om = toOpenMesh(welded);
  Decimater decimater(om);
  typename ModBoundaryQuadricT<OmMesh>::Handle quadric;
  typename OpenMesh::Decimater::ModNormalFlippingT<OmMesh>::Handle flipping;
  decimater.add(quadric);
  decimater.add(flipping);
  decimater.module(flipping).set_max_normal_deviation(90.0);  // no face may turn over
  if constexpr (requires { decimater.set_samples(8u); }) {
    if (multiple_choice) decimater.set_samples(8);  // Wu-Kobbelt: the best of 8 random candidates
  }
  decimater.initialize();
  // McDecimater logs "no collapses performed" when it stalls; the chain reports that itself.
  const bool log_was_on = omlog().is_enabled();
  omlog().disable();
  std::vector<Mesh> levels;
  size_t faces = om.n_faces();
  for (size_t i = 0; i < targets.size(); ++i) {
    // decimate_to_faces counts from n_faces(), which still includes the faces earlier
    // levels deleted (garbage collection would reset the accumulated quadrics).
    decimater.decimate_to_faces(0, targets[i] + (om.n_faces() - faces));
    const size_t now = liveFaces(om);
    const bool removed = now < faces;
    if (removed) levels.push_back(fromOpenMesh(om));
    reportProgress(progress, double(i + 1) / targets.size());
    if (!removed || now > targets[i] + targets[i] / 20) break;
    faces = now;
  }
  if (log_was_on) omlog().enable();
  return levels;
}

}  // namespace

std::vector<Mesh> simplifyOpenMeshChain(const Mesh& welded, const std::vector<size_t>& targets, bool multiple_choice,
                                        const ProgressFn& progress) {
  if (multiple_choice) return openMeshChain<OpenMesh::Decimater::McDecimaterT<OmMesh>>(welded, targets, true, progress);
  return openMeshChain<OpenMesh::Decimater::DecimaterT<OmMesh>>(welded, targets, false, progress);
}

}  // namespace aplod
