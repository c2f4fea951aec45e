// The bake (DESIGN 4.2, 6): for every level-0 texel of a coarse LOD's atlas, s x s
// stratified samples of the part of the texel its charts cover; each mapped to the coarse
// surface (point x, interpolated normal g, UV tangent frame t, b) and projected along g
// onto the full mesh (rays from x both ways, up to the cage D; the nearer hit wins); at
// the hit, the fine shading normal, the albedo and, for some samples, the horizon
// elevation in N azimuths of the coarse frame. Sums in double, premultiplied by coverage:
// prefilter/'s linear moments. Before the full bake, a sparse pass measures what each
// map would change and the maps below their thresholds are skipped.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "bake/fine_surface.h"
#include "bake/map_selection.h"
#include "prefilter/texel_moments.h"
#include "util/progress.h"

namespace aplod {

struct BakeOptions {
  int samples = 4;              // s: s x s stratified samples per texel
  int horizon_azimuths = 8;     // N
  int horizon_samples = 1;      // samples per texel whose horizons are traced (of the s^2)
  int horizon_steps = 6;        // bisections of the elevation range: +-90 deg / 2^steps (1.4 deg for 6)
  double cage = 2.0;            // D = cage x the LOD's error: how far from the coarse surface a hit may be
  double horizon_radius = 4.0;  // R = horizon_radius x the LOD's error: the horizon search radius
  // Texels around each chart baked from the surface continued across the chart's border
  // (bake/texel_raster.h): the atlas's gutter; 0: gutters stay empty. bakeAsset sets it
  // from each LOD's atlas unless `empty_gutters`.
  int gutter = 0;
  bool empty_gutters = false;
  enum class Selection { Auto, All, List } selection = Selection::Auto;
  MapSet list;  // the maps for Selection::List
  // The build's --max-memory in bytes (0: no limit), for messages; the build
  // (pipeline/build.h) gives each LOD's maps what the memory it holds leaves of it:
  uint64_t max_memory = 0;
  // The most bytes the kept maps of one LOD may add (bake/map_memory.h's
  // estimateMapMemory); 0: no limit. Over it, bakeLod bakes no map and says so in
  // BakedLod::refused_bytes.
  uint64_t map_memory = 0;
  // The most bytes one LOD's kept maps may take on a GPU (bake/map_memory.h's mapGpuBytes);
  // 0: no limit. Over it, bakeLod bakes no map and says so in BakedLod::over_budget_bytes:
  // bakeAssetMaps then packs the LOD's atlas at coarser texels and bakes it again.
  uint64_t max_map_bytes = 0;
  // The maps decided already (by map selection at a finer atlas of the same LOD): kept as
  // they are instead of selecting again. Empty: bakeLod decides.
  std::vector<MapDecision> decided;
  ProgressFn progress;
};

struct BakedLod {
  int width = 0, height = 0;
  std::array<std::vector<float>, kMapKindCount>
      level0;  // per MapKind: width * height * channels, row 0 at the top; empty if not baked
  MapSet kept = MapSet::none();
  std::vector<MapDecision> decisions;
  // Samples on the charts, those that found the fine surface, and those that did not (the
  // misses: coverage holes), of the full pass (of map selection's sparse pass when no map
  // was kept).
  size_t samples = 0, covered = 0, misses = 0;
  size_t rays = 0;  // closest-hit and occlusion rays cast
  double seconds = 0;
  // Non-zero when the kept maps would have needed more than BakeOptions::map_memory: their
  // estimate (nothing was allocated for them; `decisions` says which they were).
  uint64_t refused_bytes = 0;
  // Non-zero when the kept maps would have taken more than BakeOptions::max_map_bytes on a
  // GPU: their mapGpuBytes (nothing was baked beyond map selection).
  uint64_t over_budget_bytes = 0;
};

// Bakes one coarse LOD (with atlas UVs) of `fine`. `error` is the LOD's geometric error
// (it sets the cage and the horizon radius; errors below 1e-5 of the bounding-box diagonal
// count as that much).
BakedLod bakeLod(const FineSurface& fine, const Mesh& coarse, int width, int height, double error,
                 const BakeOptions& options);

}  // namespace aplod
