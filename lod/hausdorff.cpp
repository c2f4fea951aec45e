#include "lod/hausdorff.h"

#include <algorithm>
#include <limits>
#include <utility>

#include <tbb/blocked_range.h>
#include <tbb/parallel_invoke.h>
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

// The points in Morton order of a 2^10 grid over their bounds.
std::vector<glm::dvec3> mortonOrdered(const std::vector<glm::dvec3>& points) {
  glm::dvec3 lo(std::numeric_limits<double>::max()), hi(-std::numeric_limits<double>::max());
  for (const glm::dvec3& p : points) lo = glm::min(lo, p), hi = glm::max(hi, p);
  auto spread = [](uint64_t x) {
    x = (x | (x << 16)) & 0x030000FF;
    x = (x | (x << 8)) & 0x0300F00F;
    x = (x | (x << 4)) & 0x030C30C3;
    return (x | (x << 2)) & 0x09249249;
  };
  const glm::dvec3 extent = glm::max(hi - lo, glm::dvec3(1e-300));
  std::vector<std::pair<uint64_t, uint32_t>> keys(points.size());
  for (size_t i = 0; i < points.size(); ++i) {
    const glm::dvec3 q = glm::clamp((points[i] - lo) / extent, 0.0, 1.0) * 1023.0;
    keys[i] = {spread(uint64_t(q.x)) | spread(uint64_t(q.y)) << 1 | spread(uint64_t(q.z)) << 2, uint32_t(i)};
  }
  std::sort(keys.begin(), keys.end());
  std::vector<glm::dvec3> ordered;
  ordered.reserve(points.size());
  for (const auto& [key, i] : keys) ordered.push_back(points[i]);
  return ordered;
}

// The largest distance from the points (in Morton order) to the surface: each query
// started from the one before's answer (exact either way; the hint is near, so the search
// is short).
double maxDistance(const std::vector<glm::dvec3>& points, const SurfaceQuery& query) {
  return tbb::parallel_reduce(
      tbb::blocked_range<size_t>(0, points.size(), 1024), 0.0,
      [&](const tbb::blocked_range<size_t>& r, double best) {
        SurfaceQuery::Closest last = query.closest(points[r.begin()]);
        best = std::max(best, last.distance);
        for (size_t i = r.begin() + 1; i < r.end(); ++i) {
          last = query.closest(points[i], last);
          best = std::max(best, last.distance);
        }
        return best;
      },
      [](double a, double b) { return std::max(a, b); });
}

}  // namespace

HausdorffSamples::HausdorffSamples(const Mesh& mesh, size_t count_, uint64_t seed_)
    : points(mortonOrdered(surfaceSamples(mesh, count_, seed_))), count(count_), seed(seed_) {}

HausdorffResult hausdorffDistance(const HausdorffSamples& a, const SurfaceQuery& query_a, const Mesh& b,
                                  const SurfaceQuery& query_b) {
  HausdorffResult h;
  h.samples_a = a.points.size();
  // b's samples are taken while a's are queried.
  std::vector<glm::dvec3> on_b;
  tbb::parallel_invoke([&] { h.a_to_b = maxDistance(a.points, query_b); },
                       [&] { on_b = mortonOrdered(surfaceSamples(b, a.count, a.seed + 1)); });
  h.samples_b = on_b.size();
  h.b_to_a = maxDistance(on_b, query_a);
  return h;
}

HausdorffResult hausdorffDistance(const Mesh& a, const SurfaceQuery& query_a, const Mesh& b,
                                  const SurfaceQuery& query_b, size_t count, uint64_t seed) {
  return hausdorffDistance(HausdorffSamples(a, count, seed), query_a, b, query_b);
}

}  // namespace aplod
