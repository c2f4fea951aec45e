// Orthonormal frames about a unit normal.
#pragma once

#include <cmath>

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

namespace aplod {

struct Frame {
  glm::dvec3 t, b, n;  // right-handed: t x b = n
  glm::dvec3 toLocal(glm::dvec3 w) const { return {glm::dot(w, t), glm::dot(w, b), glm::dot(w, n)}; }
  glm::dvec3 toWorld(glm::dvec3 w) const { return w.x * t + w.y * b + w.z * n; }
};

// A frame about n whose tangent is the given hint projected onto n's plane (so that frames
// about nearby normals line up, which keeps anisotropic lobes stable); where the hint is
// (nearly) parallel to n, any perpendicular direction (Duff et al. 2017, "Building an
// orthonormal basis, revisited").
inline Frame frameAbout(glm::dvec3 n, glm::dvec3 tangent_hint) {
  glm::dvec3 t = tangent_hint - glm::dot(tangent_hint, n) * n;
  const double len = glm::length(t);
  if (len > 1e-6) {
    t /= len;
  } else {
    const double sign = std::copysign(1.0, n.z);
    const double a = -1.0 / (sign + n.z), c = n.x * n.y * a;
    t = glm::dvec3(1 + sign * n.x * n.x * a, sign * c, -sign * n.x);
  }
  return {t, glm::cross(n, t), n};
}

}  // namespace aplod
