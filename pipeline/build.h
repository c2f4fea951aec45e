// aplod build, as a library call: load -> clean -> simplify -> measure -> atlas -> bake ->
// write, each stage's memory checked against --max-memory before it allocates
// (pipeline/memory_model.h).
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "asset/manifest.h"
#include "bake/bake_asset.h"
#include "lod/lod_chain.h"
#include "mesh/mesh_io.h"
#include "util/memory.h"

namespace aplod {

struct BuildOptions {
  std::string mesh;    // the source mesh (unused when only the atlas stage runs)
  std::string output;  // NAME.aplod
  bool force = false;  // replace an existing asset
  // With force: also delete the entries of the old asset's folder that are not part of it
  // (else such a folder is not replaced). --stage atlas and bake keep them instead.
  bool force_delete_extra = false;
  // Where to start: from the mesh; from the asset's LOD meshes (new atlases, then the
  // bake); or from its LOD meshes and atlases (the bake alone).
  enum class Stage { Simplify, Atlas, Bake } stage = Stage::Simplify;
  LoadOptions load;
  LodOptions lod;
  // tau: the projected error at which a level may be used. 0.25, measured by the sweep at
  // every switch (the README's chain section): at 0.5 every switch from one coarse level to
  // the next made V5 worse on the shared scans and the Spot (by up to 51%); at 0.25 three of
  // five never do and the rest less (up to 30%), and the maps take 3-4x fewer bytes.
  double pixel_error = 0.25;
  // The coarse levels' switch sizes in pixels (--switch-sizes), decreasing, instead of
  // those their errors give; a level's atlas is then as fine as a pixel at its size.
  std::vector<double> switch_sizes;
  int max_atlas = 4096;
  int gutter = 4;
  // Each coarse level's texels per world unit at level 0 (--texel-density), instead of a
  // pixel at its switch size: one value for every level, or one per level (the last for
  // the levels after it). Empty: from the switch sizes.
  std::vector<double> texel_density;
  // Each coarse level's maps on a GPU at most (--max-map-bytes): a size, or a share of the
  // full mesh's vertex and index buffers; one for every level, or one per level (the last
  // for the levels after it). Both zero, or none given: no limit.
  struct MapBytes {
    uint64_t bytes = 0;
    double of_full_mesh = 0;
  };
  std::vector<MapBytes> max_map_bytes;
  uint64_t max_asset_bytes = 0;  // every level's mesh and maps together (--max-asset-bytes); 0: no limit
  double no_maps_below_px = 0;   // a level used only below this size gets no maps (--no-maps-below); 0: none
  // The memory the build may use, in bytes (0: no limit): a mesh whose estimated needs
  // exceed it is refused before it is loaded, simplified or baked.
  uint64_t max_memory = 0;
  std::string generator;  // "aplod 0.1.0"
  // The options that shape the asset, canonical (AssetManifest::build_options), recorded in
  // its manifest.
  std::vector<std::string> build_options;
  // The bake (its max_memory, map_memory and progress are the build's) and the Embree
  // device it traces with; without a device no bake runs and every coarse LOD records its
  // maps as not baked.
  BakeOptions bake;
  std::shared_ptr<EmbreeDevice> device;
  BakeLogFn bake_log;  // one line per baked LOD
  ProgressFn progress;
};

struct BuildReport {
  AssetManifest manifest;
  LoadReport load;
  // Wall time and peak memory per stage, in order: load, simplify (the chain and its
  // Hausdorff distances), atlas, bake (map selection, the maps and their files), write (the
  // meshes and the commit); --stage atlas and bake begin with read (the asset's files).
  std::vector<StageClock::Stage> stages;
};

Result<BuildReport> buildAsset(const BuildOptions& options);

}  // namespace aplod
