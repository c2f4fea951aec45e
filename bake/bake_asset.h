// The bake of an asset: every coarse LOD baked against its full mesh (lods[0]), each kept
// map written as a MIP-mapped OpenEXR file (asset/map_file.h) and freed before the next,
// every decision recorded in the manifest.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "asset/manifest.h"
#include "bake/bake_maps.h"
#include "bake/ray_scene.h"

namespace aplod {

// One line per LOD for the console: its size, what was kept and skipped, and why.
using BakeLogFn = std::function<void(const std::string& line)>;

// The manifest's record of `options`.
BakeParameters bakeParameters(const BakeOptions& options);

// The map file of LOD `lod`: "lod_<lod>_<map>.exr".
std::string mapFileName(int lod, MapKind kind);

// The coarsest a budget may make a level's texels, against the texel it needs (a pixel at its
// switch size); beyond, the level gets no maps. Measured on the Spot's LOD 1 (1,464
// triangles, used at 97.7 px and below), V5's mean relative RMSE over the sweep's default
// views and lights at 64, 32 and 16 px: 0.30, 0.25, 0.31 at its own texels; 0.42, 0.26, 0.31
// 2.4x coarser; 0.64, 0.45, 0.33 4.2x coarser; 0.75, 0.63, 0.39 6.8x coarser; 1.06, 1.00,
// 0.70 18.7x coarser; and 0.47, 0.47, 0.45 without maps (V0). Between 2.4x and 4.2x the maps
// stop beating none at the sizes just below the switch: 3x.
inline constexpr double kMaxBudgetTexelScale = 3;

// What the maps may take on a GPU (bake/map_memory.h's mapGpuBytes: every MIP level at its
// stored precision).
struct MapBudget {
  // Per LOD, indexed as lods[] ([0] unused): the most bytes of its maps; 0, or past the end:
  // no limit.
  std::vector<uint64_t> max_map_bytes;
  // Every level's mesh (AssetLod::meshGpuBytes) and maps together at most this (0: no
  // limit): the coarsest LOD is baked first, each within an equal share of what is left,
  // so that what a small LOD does not use goes to the finer ones.
  uint64_t max_asset_bytes = 0;
  int max_atlas = 4096;  // the largest side of an atlas packed again to fit
  // A level used only below this size (its switch_size_px below it) gets no maps: 0, none.
  double no_maps_below_px = 0;
};

// Bakes the maps of every coarse LOD of `meshes` (lods[0] is the full mesh, one mesh per
// lods[] entry, each coarse one with its atlas) into `folder` (an asset transaction's
// temporary folder) and records them, and the skipped ones, in `manifest`. A LOD whose kept
// maps need more than options.map_memory is an error with the figures. A LOD whose maps
// exceed its `budget` gets a coarser atlas (its mesh's UVs and its manifest entry change),
// or no maps where none fits.
Result<void> bakeAssetMaps(const std::shared_ptr<EmbreeDevice>& device, std::vector<Mesh>& meshes,
                           const BakeOptions& options, const std::string& folder, AssetManifest& manifest,
                           const MapBudget& budget = {}, const BakeLogFn& log = {});

}  // namespace aplod
