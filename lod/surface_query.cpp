// CGAL AABB tree queries (one translation unit: CGAL headers are heavy).
#include "lod/surface_query.h"

#include <algorithm>
#include <random>

#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Simple_cartesian.h>
#include <glm/geometric.hpp>
#include <tbb/blocked_range.h>
#include <tbb/parallel_reduce.h>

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

SurfaceQuery::Closest SurfaceQuery::closest(glm::dvec3 p) const {
  Closest c;
  if (impl_->triangles.empty()) return c;
  const auto [q, primitive] = impl_->tree.closest_point_and_primitive(point(p));
  c.point = vec(q);
  c.face = static_cast<uint32_t>(primitive - impl_->triangles.begin());
  c.distance = glm::length(c.point - p);
  const Triangle& t = impl_->triangles[c.face];
  c.barycentric = barycentric(c.point, vec(t[0]), vec(t[1]), vec(t[2]));
  return c;
}

std::vector<glm::dvec3> surfaceSamples(const Mesh& mesh, size_t count, uint64_t seed) {
  std::vector<glm::dvec3> samples(mesh.positions.begin(), mesh.positions.end());
  if (mesh.triangles.empty()) return samples;
  std::vector<double> cumulative(mesh.triangles.size());
  double total = 0;
  for (size_t f = 0; f < mesh.triangles.size(); ++f) cumulative[f] = total += 0.5 * glm::length(faceNormalTimes2Area(mesh, f));
  std::mt19937_64 rng(seed);
  // The area pick and the point in the triangle (square-root warping: pdf 1 / area).
  std::uniform_real_distribution<double> u(0, 1);
  for (size_t i = 0; i < count; ++i) {
    const size_t f = std::min<size_t>(std::lower_bound(cumulative.begin(), cumulative.end(), u(rng) * total) - cumulative.begin(),
                                      mesh.triangles.size() - 1);
    const double s = std::sqrt(u(rng)), r = u(rng);
    const glm::uvec3 t = mesh.triangles[f];
    samples.push_back((1 - s) * glm::dvec3(mesh.positions[t.x]) + s * (1 - r) * glm::dvec3(mesh.positions[t.y]) +
                      s * r * glm::dvec3(mesh.positions[t.z]));
  }
  return samples;
}

namespace {

double maxDistance(const std::vector<glm::dvec3>& points, const SurfaceQuery& query) {
  return tbb::parallel_reduce(
      tbb::blocked_range<size_t>(0, points.size(), 1024), 0.0,
      [&](const tbb::blocked_range<size_t>& r, double best) {
        for (size_t i = r.begin(); i < r.end(); ++i) best = std::max(best, query.closest(points[i]).distance);
        return best;
      },
      [](double a, double b) { return std::max(a, b); });
}

}  // namespace

HausdorffResult hausdorffDistance(const Mesh& a, const SurfaceQuery& query_a, const Mesh& b, const SurfaceQuery& query_b,
                                  size_t count, uint64_t seed) {
  const std::vector<glm::dvec3> on_a = surfaceSamples(a, count, seed), on_b = surfaceSamples(b, count, seed + 1);
  HausdorffResult h;
  h.samples_a = on_a.size();
  h.samples_b = on_b.size();
  h.a_to_b = maxDistance(on_a, query_b);
  h.b_to_a = maxDistance(on_b, query_a);
  return h;
}

void transferAttributes(Mesh& coarse, const Mesh& fine, const SurfaceQuery& fine_query) {
  coarse.normals = computeVertexNormals(coarse.positions, coarse.triangles);
  coarse.colors.clear();
  coarse.material = fine.material;
  if (!fine.hasColors() && !(fine.texture && fine.hasUvs())) return;
  coarse.colors.resize(coarse.positions.size());
  for (size_t v = 0; v < coarse.positions.size(); ++v) {
    const SurfaceQuery::Closest c = fine_query.closest(glm::dvec3(coarse.positions[v]));
    const glm::uvec3 t = fine.triangles[c.face];
    if (fine.hasColors()) {
      coarse.colors[v] = glm::vec3(c.barycentric.x * glm::dvec3(fine.colors[t.x]) + c.barycentric.y * glm::dvec3(fine.colors[t.y]) +
                                   c.barycentric.z * glm::dvec3(fine.colors[t.z]));
    } else {
      const glm::vec2 uv = float(c.barycentric.x) * fine.corner_uvs[3 * c.face] + float(c.barycentric.y) * fine.corner_uvs[3 * c.face + 1] +
                           float(c.barycentric.z) * fine.corner_uvs[3 * c.face + 2];
      coarse.colors[v] = fine.texture->sample(uv);
    }
  }
}

}  // namespace aplod
