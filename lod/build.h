// aplod build, as a library call: load -> clean -> simplify -> measure -> atlas -> write
// (the bake joins between atlas and write in a later version).
#pragma once

#include <string>

#include "lod/asset.h"
#include "lod/lod_chain.h"
#include "lod/mesh_io.h"

namespace aplod {

struct BuildOptions {
  std::string mesh;    // the source mesh (unused when only the atlas stage runs)
  std::string output;  // NAME.aplod
  bool force = false;  // replace an existing asset
  enum class Stage { Simplify, Atlas } stage = Stage::Simplify;  // where to start
  LoadOptions load;
  LodOptions lod;
  int max_atlas = 4096;
  int gutter = 4;
  std::string generator;  // "aplod 0.1.0"
  ProgressFn progress;
};

struct BuildReport {
  AssetManifest manifest;
  LoadReport load;
};

Result<BuildReport> buildAsset(const BuildOptions& options);

// The texel size an LOD needs at the nearest distance it serves: there one pixel spans
// 2R / D = error / tau world units (D its switch size), so level 0 needs texels no larger.
double atlasTexelSize(double error, double pixel_error);

}  // namespace aplod
