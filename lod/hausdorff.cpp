#include "lod/hausdorff.h"

#include <algorithm>

#include <tbb/blocked_range.h>
#include <tbb/parallel_reduce.h>

#include <glm/geometric.hpp>
#include "util/random.h"

namespace aplod {

std::vector<glm::dvec3> surfaceSamples(const Mesh& mesh, size_t count, uint64_t seed) {
  std::vector<glm::dvec3> samples(mesh.positions.begin(), mesh.positions.end());
  if (mesh.triangles.empty()) return samples;
  std::vector<double> cumulative(mesh.triangles.size());
  double total = 0;
  for (size_t f = 0; f < mesh.triangles.size(); ++f)
    cumulative[f] = total += 0.5 * glm::length(faceNormalTimes2Area(mesh, f));
  // Platform-independent numbers (util/random.h): the same samples, hence the same errors
  // and switch sizes, on every machine.
  SplitMix64 rng{seed};
  // The area pick and the point in the triangle (square-root warping: pdf 1 / area).
  for (size_t i = 0; i < count; ++i) {
    const size_t f = std::min<size_t>(
        std::lower_bound(cumulative.begin(), cumulative.end(), rng.uniform() * total) - cumulative.begin(),
        mesh.triangles.size() - 1);
    const double s = std::sqrt(rng.uniform()), r = rng.uniform();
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

HausdorffResult hausdorffDistance(const Mesh& a, const SurfaceQuery& query_a, const Mesh& b,
                                  const SurfaceQuery& query_b, size_t count, uint64_t seed) {
  const std::vector<glm::dvec3> on_a = surfaceSamples(a, count, seed), on_b = surfaceSamples(b, count, seed + 1);
  HausdorffResult h;
  h.samples_a = on_a.size();
  h.samples_b = on_b.size();
  h.a_to_b = maxDistance(on_a, query_b);
  h.b_to_a = maxDistance(on_b, query_a);
  return h;
}

}  // namespace aplod
