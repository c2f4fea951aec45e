// The asset's manifest.json: what the asset holds (source, material, LODs with their errors,
// switch sizes, atlases and maps, and why other maps were skipped) as a struct and as JSON.
// The schema is documented in docs/asset-format.md; asset/asset_folder.h reads and writes
// the folder around it.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "asset/lod_selection.h"
#include "atlas/atlas.h"
#include "mesh/mesh.h"
#include "mesh/mesh_io.h"
#include "prefilter/storage.h"
#include "util/result.h"

namespace aplod {

inline constexpr int kAssetVersion = 1;

struct MapEntry {
  std::string name;                           // normal_moments, color, color_normal, horizon
  std::string file;                           // relative to the asset folder
  std::vector<std::string> channels;          // in file order
  std::vector<Precision> precision;           // per channel (prefilter/storage.h)
  int levels = 0;                             // MIP levels in the file, level 0 first, down to 1 x 1
  std::optional<double> measured, threshold;  // what map selection measured, when it ran
};

struct SkippedMap {
  std::string map;
  std::string reason;
  std::optional<double> measured, threshold;  // the figure the decision rests on, when there is one
};

// What the bake of one coarse LOD did.
struct BakeStats {
  size_t samples = 0;  // samples that fell on the LOD's charts
  size_t misses = 0;   // of those, samples whose rays found no fine surface within the cage (coverage holes)
  size_t rays = 0;     // closest-hit and occlusion rays cast, map selection included
  double seconds = 0;
};

// The bake's settings, as recorded in the manifest (bake/bake_maps.h explains each).
struct BakeParameters {
  int samples = 0;  // s: s x s per texel
  int horizon_azimuths = 0, horizon_samples = 0, horizon_steps = 0;
  double cage = 0, horizon_radius = 0;  // multiples of each LOD's error
  std::string selection;                // "auto", "all" or the list of maps asked for
  double threshold = 0;                 // of --maps auto
};

// The length an LOD's bake scales its cage and horizon radius by: the LOD's error, at least
// 1e-5 of its diagonal (an LOD whose error is near zero still needs a cage wider than the
// float rounding of its coordinates).
inline double lodErrorScale(double error, double diagonal) {
  return error > 1e-5 * diagonal ? error : 1e-5 * (diagonal > 1e-30 ? diagonal : 1e-30);
}

struct AssetManifest;
// The cage and the horizon radius the bake of LOD `lod` used (BakeParameters' multiples
// times lodErrorScale of its error; `diagonal` the LOD's bounding-box diagonal); zeros
// where the manifest has no bake record.
struct LodBakeReach {
  double cage = 0, horizon_radius = 0;
};
LodBakeReach lodBakeReach(const AssetManifest& manifest, size_t lod, double diagonal);

struct AssetLod {
  int index = 0;
  std::string mesh;  // file name, relative to the asset folder
  size_t triangles = 0, vertices = 0, target = 0;
  double hausdorff = 0, error = 0, switch_size_px = kExactSwitchSize;
  std::optional<AtlasStats> atlas;  // none for the full mesh
  int gutter = 0;
  std::vector<MapEntry> maps;
  std::vector<SkippedMap> skipped;
  std::optional<BakeStats> bake;  // none for the full mesh, and where no bake ran
  // The bytes its maps were held to on a GPU (mapGpuBytes; 0: no limit), and how much coarser
  // than first packed that made its atlas's texels (1: not at all).
  uint64_t max_map_bytes = 0;
  double budget_texel_scale = 1;

  // Bytes per level-0 texel of all this LOD's maps together (4 per float channel, 2 per half,
  // 1 per 8-bit one).
  size_t bytesPerTexel() const;
  // What a GPU holds for this LOD: its maps with every MIP level they store, at their
  // precision; its mesh as vertex and index buffers of 32-bit floats (position, normal and
  // UV: 32 bytes a vertex) and 32-bit indices (12 bytes a triangle).
  uint64_t mapGpuBytes() const;
  // Its maps as 4-byte floats, every channel and MIP level: what a reader decodes them to
  // (readLodMaps), for the sweep's and the viewer's memory models.
  uint64_t mapFloatBytes() const;
  uint64_t meshGpuBytes() const { return 32 * uint64_t(vertices) + 12 * uint64_t(triangles); }
};

struct AssetManifest {
  int version = kAssetVersion;
  std::string generator;
  // The build's options that shape the asset, as `aplod build` was given them, canonical
  // ("--name=value", sorted; where the output goes, --force, --threads and --timings left
  // out): with the source's SHA-256 and the generator, what tells `aplod batch` whether an
  // asset is up to date. Empty in assets written before it, or made by a library call.
  std::vector<std::string> build_options;
  struct Source {
    std::string path;  // absolute
    std::string sha256;
    size_t triangles = 0, vertices = 0;
    // How it was read (LoadOptions): its up axis, turned to aplod's +Z, and the scale
    // applied; the sweep reads a --source with the same.
    UpAxis up = UpAxis::Z;
    double scale = 1.0;
  } source;
  Material material;  // the main one (Mesh::material): every LOD's, and the full mesh's where it has one
  // A normal map of the full mesh's, copied into the asset (lod_0_normal.png, ...).
  struct NormalMapFile {
    std::string file;  // a file name inside the asset
    float scale = 1.0f;
  };
  std::optional<NormalMapFile> normal_map;  // the main material's, on the full mesh
  // A roughness or metalness texture of the full mesh's, copied into the asset, and the
  // channel that holds it (glTF's G and B of one image, MTL's grey ones: 0).
  struct TextureChannel {
    std::string file;
    int channel = 0;
  };
  struct MaterialMapFiles {
    std::optional<TextureChannel> roughness, metallic;
  };
  MaterialMapFiles material_maps;  // the main material's
  // The full mesh's materials where its faces have several, in the order of lod_0.ply's
  // face property texnumber (and its TextureFile comments); empty where it has one.
  struct FaceMaterial {
    std::string name;
    Material material;
    std::optional<NormalMapFile> normal_map;
    MaterialMapFiles maps;
  };
  std::vector<FaceMaterial> materials;
  BoundingSphere sphere;
  double pixel_error = 0.25;
  bool switch_sizes_given = false;  // the levels' switch sizes were given (--switch-sizes), not measured
  std::string simplifier;
  size_t hausdorff_samples = 0;
  std::string chain_stopped;
  std::optional<BakeParameters> bake;  // none where no bake ran
  // Every file of the asset but the manifest, with its size and SHA-256 as written
  // ("files": {"NAME": {"bytes", "sha256"}}), so that a reader can tell a torn or changed
  // asset from a whole one (asset/asset_dir.h). Empty in assets written before it.
  struct FileRecord {
    uint64_t bytes = 0;
    std::string sha256;
  };
  std::map<std::string, FileRecord> files;
  std::vector<AssetLod> lods;
};

// The largest atlas side an asset may have (--max-atlas's upper bound).
inline constexpr int kMaxAtlasSide = 16384;

std::string manifestToJson(const AssetManifest& manifest);
// What is wrong with a manifest, empty when nothing is: every value in the range the
// command line and the build give it, the levels in order (the full mesh first, then
// triangles that do not grow, errors that do not decrease and switch sizes that do not
// increase), each map a known one with its own channels and the MIP levels of its atlas,
// no file named twice. manifestFromJson applies it, so every reader (info, sweep, view,
// export) refuses the same manifests; readLodMaps checks the map files against it.
std::string manifestProblem(const AssetManifest& manifest);
// Errors name the file and the key that is missing or wrong.
Result<AssetManifest> manifestFromJson(const std::string& text, const std::string& path);

}  // namespace aplod
