#include "bench/bake_compare.h"

#include <algorithm>
#include <chrono>
#include <numeric>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <glm/geometric.hpp>

#include "atlas/atlas.h"
#include "bake/bake_maps.h"
#include "lod/lod_chain.h"
#include "pipeline/build.h"
#include "util/random.h"

namespace aplod {

namespace {

struct Ray {
  glm::vec3 origin, direction;
  float t_far;
};

// Interleaves the bits of three 10-bit coordinates.
uint32_t morton(glm::vec3 p, const Bounds& b) {
  auto spread = [](uint32_t x) {
    x = (x | (x << 16)) & 0x030000FF;
    x = (x | (x << 8)) & 0x0300F00F;
    x = (x | (x << 4)) & 0x030C30C3;
    return (x | (x << 2)) & 0x09249249;
  };
  const glm::vec3 q = (p - b.min) / glm::max(b.max - b.min, glm::vec3(1e-30f));
  const glm::uvec3 c = glm::uvec3(glm::clamp(q, 0.0f, 1.0f) * 1023.0f);
  return spread(c.x) | (spread(c.y) << 1) | (spread(c.z) << 2);
}

// Area-uniform points of a mesh with their interpolated (or face) normals.
void samplePoints(const Mesh& m, size_t count, uint64_t seed, std::vector<glm::dvec3>& points,
                  std::vector<glm::dvec3>& normals) {
  std::vector<double> cdf(m.triangleCount());
  double total = 0;
  for (size_t f = 0; f < m.triangleCount(); ++f) cdf[f] = total += glm::length(faceNormalTimes2Area(m, f));
  SplitMix64 rng{seed};
  for (size_t i = 0; i < count; ++i) {
    const size_t f =
        std::min<size_t>(std::lower_bound(cdf.begin(), cdf.end(), rng.uniform() * total) - cdf.begin(), cdf.size() - 1);
    double a = rng.uniform(), b = rng.uniform();
    if (a + b > 1) a = 1 - a, b = 1 - b;
    const glm::uvec3 t = m.triangles[f];
    points.push_back((1 - a - b) * glm::dvec3(m.positions[t.x]) + a * glm::dvec3(m.positions[t.y]) +
                     b * glm::dvec3(m.positions[t.z]));
    glm::dvec3 n = m.hasNormals() ? (1 - a - b) * glm::dvec3(m.normals[t.x]) + a * glm::dvec3(m.normals[t.y]) +
                                        b * glm::dvec3(m.normals[t.z])
                                  : faceNormalTimes2Area(m, f);
    normals.push_back(glm::length(n) > 0 ? glm::normalize(n) : glm::dvec3(0, 0, 1));
  }
}

void mortonSort(std::vector<Ray>& rays, const Bounds& b) {
  std::vector<uint32_t> keys(rays.size());
  for (size_t i = 0; i < rays.size(); ++i) keys[i] = morton(rays[i].origin, b);
  std::vector<size_t> order(rays.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t c) { return keys[a] < keys[c]; });
  std::vector<Ray> sorted;
  sorted.reserve(rays.size());
  for (size_t i : order) sorted.push_back(rays[i]);
  rays = std::move(sorted);
}

// Rays per second of `rays` through `scene`, the fastest of three passes.
template <class Query>
double throughput(const std::vector<Ray>& rays, Query&& query) {
  double best = 0;
  for (int pass = 0; pass < 3; ++pass) {
    std::atomic<size_t> hits{0};
    const auto start = std::chrono::steady_clock::now();
    tbb::parallel_for(tbb::blocked_range<size_t>(0, rays.size(), 1024), [&](const tbb::blocked_range<size_t>& r) {
      size_t local = 0;
      for (size_t i = r.begin(); i != r.end(); ++i) local += query(rays[i]) ? 1 : 0;
      hits += local;
    });
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    best = std::max(best, rays.size() / std::max(seconds, 1e-9));
  }
  return best;
}

}  // namespace

BakeBenchResult runBakeBench(const std::string& name, const Mesh& full, std::shared_ptr<EmbreeDevice> device,
                             const ProgressFn& progress) {
  BakeBenchResult r;
  r.mesh = name;
  r.triangles = full.triangleCount();
  LodOptions lod;
  lod.levels = 1;
  lod.hausdorff_samples = 50000;
  LodChain chain = buildLodChain(full, lod);
  reportProgress(progress, 0.2);
  Mesh& coarse = chain.levels.back().mesh;
  const double error = chain.levels.back().error;
  AtlasOptions atlas;
  atlas.texel_size = atlasTexelSize(error, BuildOptions{}.pixel_error, meanEdgeLength(full));
  const AtlasStats stats = buildAtlas(coarse, atlas);
  r.lod_triangles = coarse.triangleCount();
  r.width = stats.width;
  r.height = stats.height;
  auto fine = FineSurface::build(device, full);
  if (!fine) return r;

  BakeOptions options;
  options.selection = BakeOptions::Selection::All;
  const auto start = std::chrono::steady_clock::now();
  const BakedLod baked = bakeLod(fine.value(), coarse, stats.width, stats.height, error, options);
  r.bake_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  r.closest_rays = 2 * baked.samples;  // two per sample: along -g, then +g
  r.occlusion_rays = baked.rays - r.closest_rays;
  reportProgress(progress, 0.7);

  // The same kinds: cage and radius as the bake sets them.
  const double diagonal = computeBounds(coarse.positions).diagonal();
  const double e = std::max(error, 1e-5 * diagonal);
  const size_t count = std::min<size_t>(std::max<size_t>(r.closest_rays, r.occlusion_rays), 4'000'000);
  std::vector<glm::dvec3> points, normals;
  samplePoints(coarse, count / 2, 1, points, normals);
  std::vector<Ray> closest;
  for (size_t i = 0; i < points.size(); ++i)
    for (double side : {-1.0, 1.0})
      closest.push_back({glm::vec3(points[i]), glm::vec3(side * normals[i]), static_cast<float>(options.cage * e)});
  points.clear(), normals.clear();
  samplePoints(full, count, 2, points, normals);
  std::vector<Ray> occlusion;
  SplitMix64 rng{3};
  for (size_t i = 0; i < points.size(); ++i) {
    const glm::dvec3 n = normals[i];
    const glm::dvec3 t =
        glm::normalize(std::abs(n.x) < 0.9 ? glm::cross(n, glm::dvec3(1, 0, 0)) : glm::cross(n, glm::dvec3(0, 1, 0)));
    const double phi = 2 * 3.141592653589793 * rng.uniform(), z = rng.uniform(), s = std::sqrt(1 - z * z);
    const glm::dvec3 w = s * std::cos(phi) * t + s * std::sin(phi) * glm::cross(n, t) + z * n;
    occlusion.push_back(
        {glm::vec3(points[i] + 4e-7 * diagonal * n), glm::vec3(w), static_cast<float>(options.horizon_radius * e)});
  }
  const Bounds bounds = computeBounds(full.positions);
  mortonSort(closest, bounds);
  mortonSort(occlusion, bounds);
  const RayScene& scene = fine.value().scene();
  r.raw_closest_per_s = throughput(
      closest, [&](const Ray& ray) { return scene.intersect(ray.origin, ray.direction, 0.0f, ray.t_far).has_value(); });
  r.raw_occlusion_per_s =
      throughput(occlusion, [&](const Ray& ray) { return scene.occluded(ray.origin, ray.direction, 0.0f, ray.t_far); });
  reportProgress(progress, 1.0);
  return r;
}

}  // namespace aplod
