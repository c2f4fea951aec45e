// The bake benchmark behind `aplod bench bake`: the bake's ray throughput against Embree's
// raw throughput on the same mesh, with the same thread count and the same ray kinds, in
// one run (DESIGN 7: performance as ratios measured together).
#pragma once

#include <memory>
#include <string>

#include "bake/ray_scene.h"
#include "mesh/mesh.h"
#include "util/progress.h"

namespace aplod {

struct BakeBenchResult {
  std::string mesh;
  size_t triangles = 0, lod_triangles = 0;
  int width = 0, height = 0;  // LOD 1's atlas
  size_t closest_rays = 0, occlusion_rays = 0;
  double bake_seconds = 0;  // bakeLod of LOD 1 with every map (texel setup and accumulation included)
  double raw_closest_per_s = 0, raw_occlusion_per_s = 0;  // Embree alone, same kinds
  double bakeRaysPerSecond() const { return (closest_rays + occlusion_rays) / bake_seconds; }
  // What Embree alone would take for the bake's rays, kind by kind.
  double rawSeconds() const { return closest_rays / raw_closest_per_s + occlusion_rays / raw_occlusion_per_s; }
  double rawRaysPerSecond() const { return (closest_rays + occlusion_rays) / rawSeconds(); }
};

// Simplifies `full` to one LOD (1/4 of the triangles), gives it its atlas, bakes it with
// every map and times it; then casts the same numbers of rays of each kind in a tight
// parallel loop: closest-hit rays along +-g from points of the LOD within the cage, and
// occlusion rays from points of the full mesh into its upper hemisphere within the horizon
// radius, their origins in Morton order (as coherent as the bake's tiles).
BakeBenchResult runBakeBench(const std::string& name, const Mesh& full, std::shared_ptr<EmbreeDevice> device,
                             const ProgressFn& progress = {});

}  // namespace aplod
