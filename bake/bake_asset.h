// The bake stage of `aplod build`: every coarse LOD of an asset baked against its full
// mesh (lods[0]), each kept map written as a MIP-mapped OpenEXR file (lod/map_file.h) and
// freed before the next, every decision recorded in the manifest.
#pragma once

#include <functional>
#include <memory>
#include <string>

#include "bake/bake_maps.h"
#include "bake/ray_scene.h"
#include "lod/build.h"

namespace aplod {

// One line per LOD for the console: its size, what was kept and skipped, and why.
using BakeLogFn = std::function<void(const std::string& line)>;

// The manifest's record of `options`.
BakeParameters bakeParameters(const BakeOptions& options);

// The map file of LOD `lod`: "lod_<lod>_<map>.exr".
std::string mapFileName(int lod, MapKind kind);

// A BuildOptions::bake for `device` and `options` (options.progress is replaced).
BakeStageFn makeBakeStage(std::shared_ptr<EmbreeDevice> device, BakeOptions options, BakeLogFn log = {});

}  // namespace aplod
