#include "lod/lod_chain.h"

#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>

#include "lod/mesh_clean.h"
#include "lod/surface_query.h"

namespace aplod {

BoundingSphere boundingSphere(const Mesh& mesh) {
  const Bounds b = computeBounds(mesh.positions);
  BoundingSphere s;
  s.center = 0.5 * (glm::dvec3(b.min) + glm::dvec3(b.max));
  for (const glm::vec3& p : mesh.positions) s.radius = std::max(s.radius, glm::length(glm::dvec3(p) - s.center));
  return s;
}

double switchSize(double error, const BoundingSphere& sphere, double pixel_error) {
  if (!(error > 0)) return kExactSwitchSize;
  return std::min(kExactSwitchSize, 2 * sphere.radius * pixel_error / error);
}

LodChain buildLodChain(const Mesh& full, const LodOptions& o) {
  LodChain chain;
  chain.sphere = boundingSphere(full);
  chain.levels.push_back(LodLevel{full, 0, 0, 0, kExactSwitchSize});

  std::vector<size_t> targets;
  for (double t = full.triangleCount() * o.ratio;; t *= o.ratio) {
    const size_t target = static_cast<size_t>(std::llround(t));
    if (o.levels > 0 ? static_cast<int>(targets.size()) >= o.levels : target < o.min_triangles) break;
    if (target < 4) break;  // a closed surface needs four
    targets.push_back(target);
  }
  if (targets.empty()) {
    chain.stopped = "the mesh has too few triangles for a coarser level";
    return chain;
  }
  const Mesh welded = positionWelded(full);
  auto progress = [&](double f) { reportProgress(o.progress, 0.7 * f); };
  std::vector<Mesh> meshes = simplifyChain(welded, targets, o.engine, progress);

  const SurfaceQuery full_query(welded), attribute_query(full);
  double error = 0;
  for (size_t i = 0; i < meshes.size(); ++i) {
    LodLevel level;
    level.mesh = std::move(meshes[i]);
    level.mesh.source = full.source;
    removeDegenerateFaces(level.mesh);  // collapses can leave exact slivers; readers drop them
    level.target = targets[i];
    const SurfaceQuery query(level.mesh);
    const HausdorffResult h = hausdorffDistance(welded, full_query, level.mesh, query, o.hausdorff_samples);
    chain.hausdorff_samples = std::max(h.samples_a, h.samples_b);
    level.hausdorff = h.value();
    error = std::max(error, level.hausdorff);
    level.error = error;
    level.switch_size_px = switchSize(error, chain.sphere, o.pixel_error);
    transferAttributes(level.mesh, full, attribute_query);
    chain.levels.push_back(std::move(level));
    reportProgress(o.progress, 0.7 + 0.3 * double(i + 1) / meshes.size());
  }
  const size_t last = chain.levels.back().mesh.triangleCount();
  if (meshes.size() < targets.size() || (!meshes.empty() && last > targets[meshes.size() - 1] + targets[meshes.size() - 1] / 20))
    chain.stopped = "level " + std::to_string(chain.levels.size() - (meshes.empty() ? 0 : 1)) + " could not reach " +
                    std::to_string(targets[std::min(meshes.size(), targets.size() - 1)]) + " triangles (the " +
                    std::string(simplifierName(o.engine)) + " simplifier found no more legal collapses)";
  else
    chain.stopped = o.levels > 0 ? "made the " + std::to_string(o.levels) + " levels asked for"
                                 : "the next level would have fewer than " + std::to_string(o.min_triangles) + " triangles";
  return chain;
}

}  // namespace aplod
