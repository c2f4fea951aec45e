// The geometric error of a level: the symmetric Hausdorff distance between two surfaces,
// estimated from seeded samples of both and closest-point queries (lod/surface_query.h).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include <glm/vec3.hpp>

#include "lod/surface_query.h"
#include "mesh/mesh.h"

namespace aplod {

// Points on the surface: every vertex, then `count` points uniform in area (seeded).
std::vector<glm::dvec3> surfaceSamples(const Mesh& mesh, size_t count, uint64_t seed);

struct HausdorffResult {
  double a_to_b = 0;  // max over samples of a of the distance to b
  double b_to_a = 0;
  size_t samples_a = 0, samples_b = 0;
  double value() const { return a_to_b > b_to_a ? a_to_b : b_to_a; }
};

// Symmetric Hausdorff distance estimated from surfaceSamples(count) of each mesh (seeds
// `seed` and `seed` + 1), queries in parallel. An estimate from below: the true maximum may
// fall between samples.
HausdorffResult hausdorffDistance(const Mesh& a, const SurfaceQuery& query_a, const Mesh& b,
                                  const SurfaceQuery& query_b, size_t count, uint64_t seed = 1);

// The same with a's samples taken once for many meshes b (the levels of a chain against the
// full mesh): HausdorffSamples(a, count, seed), then the distances to and from each b.
struct HausdorffSamples {
  HausdorffSamples(const Mesh& mesh, size_t count, uint64_t seed = 1);
  std::vector<glm::dvec3> points;  // surfaceSamples, in the order the queries take them
  size_t count = 0;
  uint64_t seed = 1;
};
HausdorffResult hausdorffDistance(const HausdorffSamples& a, const SurfaceQuery& query_a, const Mesh& b,
                                  const SurfaceQuery& query_b);

}  // namespace aplod
