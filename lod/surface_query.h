// Closest-point queries on a triangle mesh (a CGAL AABB tree), and what they measure: the
// symmetric Hausdorff distance between two surfaces by sampling both, and the transfer of
// vertex attributes from a fine mesh onto a coarse one.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include <glm/vec3.hpp>

#include "lod/mesh.h"

namespace aplod {

class SurfaceQuery {
 public:
  // The mesh must outlive the query.
  explicit SurfaceQuery(const Mesh& mesh);
  ~SurfaceQuery();
  SurfaceQuery(SurfaceQuery&&) noexcept;
  SurfaceQuery& operator=(SurfaceQuery&&) noexcept;

  struct Closest {
    glm::dvec3 point{0.0};
    uint32_t face = 0;
    glm::dvec3 barycentric{1, 0, 0};  // of `point` in triangle `face`
    double distance = 0;
  };
  // Thread-safe.
  Closest closest(glm::dvec3 p) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Points on the surface: every vertex, then `count` points uniform in area (seeded).
std::vector<glm::dvec3> surfaceSamples(const Mesh& mesh, size_t count, uint64_t seed);

struct HausdorffResult {
  double a_to_b = 0;  // max over samples of a of the distance to b
  double b_to_a = 0;
  size_t samples_a = 0, samples_b = 0;
  double value() const { return a_to_b > b_to_a ? a_to_b : b_to_a; }
};

// Symmetric Hausdorff distance estimated from surfaceSamples(count) of each mesh, queries
// in parallel. An estimate from below: the true maximum may fall between samples.
HausdorffResult hausdorffDistance(const Mesh& a, const SurfaceQuery& query_a, const Mesh& b, const SurfaceQuery& query_b,
                                  size_t count, uint64_t seed = 1);

// Vertex colours for `coarse` from the closest points of `fine` (its vertex colours
// interpolated, or its texture at its corner UVs; none when fine has neither), and smooth
// area-weighted vertex normals of the coarse faces.
void transferAttributes(Mesh& coarse, const Mesh& fine, const SurfaceQuery& fine_query);

}  // namespace aplod
