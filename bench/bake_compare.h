// The bake benchmark behind `aplod bench bake`: the bake's ray throughput against Embree's
// raw throughput on the same mesh, with the same thread count and the same ray kinds, in
// one run (DESIGN 7: performance as ratios measured together).
#pragma once

#include <algorithm>
#include <memory>
#include <string>
#include <vector>

#include "bake/ray_scene.h"
#include "mesh/mesh.h"
#include "util/progress.h"
#include "util/result.h"

namespace aplod {

struct BakeBenchResult {
  std::string mesh;
  size_t triangles = 0, lod_triangles = 0;
  int width = 0, height = 0;  // LOD 1's atlas
  size_t closest_rays = 0, occlusion_rays = 0;
  // bakeLod of LOD 1 with every map (texel setup and accumulation included): the fastest of
  // 3 bakes, and each bake's time.
  double bake_seconds = 0;
  std::vector<double> bake_pass_seconds;
  // Embree alone on exactly the bake's rays: in the order the bake's threads cast them, and
  // sorted by their origins' Morton codes; each the fastest of 3 passes, taken in turns
  // with the bakes (bake, bake order, sorted; 3 times).
  double raw_bake_order_seconds = 0, raw_sorted_seconds = 0;
  size_t rays() const { return closest_rays + occlusion_rays; }
  double bakeRaysPerSecond() const { return rays() / bake_seconds; }
  double rawSeconds() const { return std::min(raw_bake_order_seconds, raw_sorted_seconds); }  // the better order
  double rawRaysPerSecond() const { return rays() / rawSeconds(); }
};

// Simplifies `full` to one LOD (1/4 of the triangles), gives it its atlas and bakes it with
// every map, recording every ray the bake asks Embree for (origin, direction, range, kind;
// RayLog); then times the bake again against replays of those rays through rtcIntersect1
// and rtcOccluded1 directly, on the same scene and threads, in the bake's order and Morton
// sorted, the three taking turns (the fastest of 3 each): the bake's cost beyond Embree's
// is what the ratio of the two times shows.
// An error where the record of the bake's rays, with what the process holds and the bake's
// maps, would take more than `max_memory` bytes (0: no limit; they are counted in a first
// bake), or where the full mesh makes no scene.
Result<BakeBenchResult> runBakeBench(const std::string& name, const Mesh& full, std::shared_ptr<EmbreeDevice> device,
                                     uint64_t max_memory, const ProgressFn& progress = {});

}  // namespace aplod
