// CGAL AABB tree queries (their own translation unit: CGAL headers are heavy).
#include "lod/surface_query.h"

#include <algorithm>

#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Simple_cartesian.h>
#include <glm/geometric.hpp>

namespace aplod {

namespace {

// Double-precision Cartesian coordinates: constructions (closest points) need no exactness.
using Kernel = CGAL::Simple_cartesian<double>;
using Triangle = Kernel::Triangle_3;
using Iterator = std::vector<Triangle>::const_iterator;
using Primitive = CGAL::AABB_triangle_primitive<Kernel, Iterator>;
using Tree = CGAL::AABB_tree<CGAL::AABB_traits<Kernel, Primitive>>;

Kernel::Point_3 point(glm::dvec3 p) { return {p.x, p.y, p.z}; }
glm::dvec3 vec(const Kernel::Point_3& p) { return {p.x(), p.y(), p.z()}; }

// Barycentric coordinates of p (on or near the plane of a, b, c), clamped into the triangle.
glm::dvec3 barycentric(glm::dvec3 p, glm::dvec3 a, glm::dvec3 b, glm::dvec3 c) {
  const glm::dvec3 e0 = b - a, e1 = c - a, d = p - a;
  const double d00 = glm::dot(e0, e0), d01 = glm::dot(e0, e1), d11 = glm::dot(e1, e1);
  const double d20 = glm::dot(d, e0), d21 = glm::dot(d, e1), den = d00 * d11 - d01 * d01;
  if (!(std::abs(den) > 0)) return {1, 0, 0};
  double v = (d11 * d20 - d01 * d21) / den, w = (d00 * d21 - d01 * d20) / den;
  v = std::clamp(v, 0.0, 1.0);
  w = std::clamp(w, 0.0, 1.0 - v);
  return {1 - v - w, v, w};
}

}  // namespace

struct SurfaceQuery::Impl {
  const Mesh* mesh = nullptr;
  std::vector<Triangle> triangles;
  Tree tree;
};

SurfaceQuery::SurfaceQuery(const Mesh& mesh) : impl_(std::make_unique<Impl>()) {
  impl_->mesh = &mesh;
  impl_->triangles.reserve(mesh.triangles.size());
  for (const glm::uvec3& t : mesh.triangles)
    impl_->triangles.emplace_back(point(glm::dvec3(mesh.positions[t.x])), point(glm::dvec3(mesh.positions[t.y])),
                                  point(glm::dvec3(mesh.positions[t.z])));
  impl_->tree.insert(impl_->triangles.begin(), impl_->triangles.end());
  impl_->tree.build();
  impl_->tree.accelerate_distance_queries();
}

SurfaceQuery::~SurfaceQuery() = default;
SurfaceQuery::SurfaceQuery(SurfaceQuery&&) noexcept = default;
SurfaceQuery& SurfaceQuery::operator=(SurfaceQuery&&) noexcept = default;

namespace {

template <class Found>
SurfaceQuery::Closest describe(const Found& found, glm::dvec3 p, const std::vector<Triangle>& triangles) {
  SurfaceQuery::Closest c;
  const auto& [q, primitive] = found;
  c.point = vec(q);
  c.face = static_cast<uint32_t>(primitive - triangles.begin());
  c.distance = glm::length(c.point - p);
  const Triangle& t = triangles[c.face];
  c.barycentric = barycentric(c.point, vec(t[0]), vec(t[1]), vec(t[2]));
  return c;
}

}  // namespace

SurfaceQuery::Closest SurfaceQuery::closest(glm::dvec3 p) const {
  if (impl_->triangles.empty()) return {};
  return describe(impl_->tree.closest_point_and_primitive(point(p)), p, impl_->triangles);
}

SurfaceQuery::Closest SurfaceQuery::closest(glm::dvec3 p, const Closest& hint) const {
  if (impl_->triangles.empty()) return {};
  if (hint.face >= impl_->triangles.size()) return closest(p);
  const Tree::Point_and_primitive_id start(point(hint.point), impl_->triangles.begin() + hint.face);
  return describe(impl_->tree.closest_point_and_primitive(point(p), start), p, impl_->triangles);
}

}  // namespace aplod
