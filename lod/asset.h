// The asset: a folder NAME.aplod/ with manifest.json, lod_I.ply meshes and (once the bake
// exists) the maps. The schema is documented in docs/asset-format.md. Writes are atomic: the
// folder is built under a temporary name and renamed (or exchanged) into place, so a
// reader finds the previous asset or the new one, never a mix.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "lod/atlas.h"
#include "lod/lod_chain.h"
#include "lod/mesh.h"

namespace aplod {

inline constexpr int kAssetVersion = 1;

struct MapEntry {
  std::string name;                   // normal_moments, color, color_normal, horizon
  std::string file;                   // relative to the asset folder
  std::vector<std::string> channels;  // in file order
  std::string precision;              // "half" or "float"
};

struct SkippedMap {
  std::string map;
  std::string reason;
  std::optional<double> measured, threshold;  // the figure the decision rests on, when there is one
};

struct AssetLod {
  int index = 0;
  std::string mesh;  // file name, relative to the asset folder
  size_t triangles = 0, vertices = 0, target = 0;
  double hausdorff = 0, error = 0, switch_size_px = kExactSwitchSize;
  std::optional<AtlasStats> atlas;  // none for the full mesh
  int gutter = 0;
  std::vector<MapEntry> maps;
  std::vector<SkippedMap> skipped;
};

struct AssetManifest {
  int version = kAssetVersion;
  std::string generator;
  struct Source {
    std::string path;  // absolute
    std::string sha256;
    size_t triangles = 0, vertices = 0;
  } source;
  Material material;
  BoundingSphere sphere;
  double pixel_error = 0.5;
  std::string simplifier;
  size_t hausdorff_samples = 0;
  std::string chain_stopped;
  std::vector<AssetLod> lods;
};

std::string manifestToJson(const AssetManifest& manifest);
// Errors name the file and the key that is missing or wrong.
Result<AssetManifest> manifestFromJson(const std::string& text, const std::string& path);

struct Asset {
  std::string folder;
  AssetManifest manifest;
  std::vector<Mesh> meshes;  // one per lods[] entry
};

// Whether `folder` holds an aplod asset (a manifest.json with "format": "aplod").
bool isAssetFolder(const std::string& folder);
// Reads the manifest and every LOD mesh.
Result<Asset> readAsset(const std::string& folder);

// Writes the manifest and the meshes (one per lods[] entry, in order; the full mesh's
// texture, if any, is copied in) as `folder`. An existing folder is replaced only when
// `replace` is set and it is an aplod asset itself; anything else there is an error.
// Temporary folders left by killed builds are removed first.
Result<void> writeAsset(const std::string& folder, const AssetManifest& manifest, const std::vector<Mesh>& meshes, bool replace);

}  // namespace aplod
