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

// Bakes the maps of every coarse LOD of `meshes` (lods[0] is the full mesh, one mesh per
// lods[] entry, each coarse one with its atlas) into `folder` (an asset transaction's
// temporary folder) and records them, and the skipped ones, in `manifest`. A LOD whose kept
// maps need more than options.map_memory is an error with the figures.
Result<void> bakeAssetMaps(const std::shared_ptr<EmbreeDevice>& device, const std::vector<Mesh>& meshes,
                           const BakeOptions& options, const std::string& folder, AssetManifest& manifest,
                           const BakeLogFn& log = {});

}  // namespace aplod
