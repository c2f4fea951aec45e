// Closest-point queries on a triangle mesh (a CGAL AABB tree): what the geometric error
// (lod/hausdorff.h) and the transfer of attributes onto coarse levels measure with.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include <glm/vec3.hpp>

#include "mesh/mesh.h"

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
  // The same, the search starting from `hint` (a point on the mesh and its face, such as a
  // nearby query's answer): exact whatever the hint, and fast where it is near the answer.
  Closest closest(glm::dvec3 p, const Closest& hint) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace aplod
