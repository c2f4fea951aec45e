// aplod build, as a library call: load -> clean -> simplify -> measure -> atlas -> bake ->
// write. The bake lives in bake/ (which depends on this module), so it comes in as a function.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "lod/asset.h"
#include "lod/lod_chain.h"
#include "lod/mesh_io.h"

namespace aplod {

// Bakes the maps of every coarse LOD of `meshes` (lods[0] is the full mesh) into
// `temp_folder` and records them (and the skipped ones) in the manifest.
using BakeStageFn = std::function<Result<void>(const std::string& temp_folder, AssetManifest& manifest,
                                               const std::vector<Mesh>& meshes, const ProgressFn& progress)>;

struct BuildOptions {
  std::string mesh;    // the source mesh (unused when only the atlas stage runs)
  std::string output;  // NAME.aplod
  bool force = false;  // replace an existing asset
  // Where to start: from the mesh; from the asset's LOD meshes (new atlases, then the
  // bake); or from its LOD meshes and atlases (the bake alone).
  enum class Stage { Simplify, Atlas, Bake } stage = Stage::Simplify;
  LoadOptions load;
  LodOptions lod;
  int max_atlas = 4096;
  int gutter = 4;
  // The memory the build may use, in bytes (0: no limit): a mesh whose estimated needs
  // (lod/memory_budget.h) exceed it is refused before it is loaded, simplified or baked.
  // The bake stage checks its maps against its own BakeOptions::max_memory.
  uint64_t max_memory = 0;
  std::string generator;  // "aplod 0.1.0"
  BakeStageFn bake;       // none: every coarse LOD records its maps as not baked
  ProgressFn progress;
};

struct BuildReport {
  AssetManifest manifest;
  LoadReport load;
};

Result<BuildReport> buildAsset(const BuildOptions& options);

// The texel size an LOD needs at the nearest distance it serves: there one pixel spans
// 2R / D = error / tau world units (D its switch size), so level 0 needs texels no larger.
// Nor finer than a quarter of the full mesh's mean edge length: below that the maps would
// only resample the full mesh's own interpolation (this bounds the atlases of LODs that
// simplified without error, such as a piecewise planar surface).
double atlasTexelSize(double error, double pixel_error, double full_mean_edge);
// The mean length of a mesh's triangle edges (each interior edge counted twice).
double meanEdgeLength(const Mesh& mesh);

}  // namespace aplod
