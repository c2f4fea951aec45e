// The asset folder NAME.aplod/: manifest.json, lod_I.ply meshes (with the full mesh's
// texture copied in) and the maps. Reading it, and writing it as one transaction: the folder
// is built under a temporary name next to the target and renamed (or exchanged) into place,
// so a reader finds the previous asset or the new one, never a mix, and a killed build
// leaves only a temporary folder that the next write removes.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "asset/manifest.h"
#include "asset/map_file.h"
#include "mesh/mesh.h"
#include "prefilter/texel_moments.h"
#include "util/result.h"

namespace aplod {

class AssetDir;

struct Asset {
  std::string folder;
  AssetManifest manifest;
  std::vector<Mesh> meshes;  // one per lods[] entry
  // The folder as readAsset opened it: readLodMaps reads the maps from it, so that they are
  // the files of the same asset as the manifest (asset/asset_dir.h). Null for an Asset
  // made in memory, whose maps are read by path.
  std::shared_ptr<const AssetDir> dir;
};

// Whether `folder` holds an aplod asset (a manifest.json with "format": "aplod").
bool isAssetFolder(const std::string& folder);
// The names of the files an asset consists of: manifest.json, every file the manifest names
// (meshes, maps, the full mesh's normal, roughness and metalness maps) and the textures its
// meshes name (a PLY's "comment TextureFile"). An error where the manifest does not pass
// its full check.
Result<std::vector<std::string>> assetFileNames(const std::string& folder);
// What a write does with entries of an existing asset folder that are not part of the asset
// (a sweep written into it, notes): refuse to replace the folder (the default), delete them
// with it (--force-delete-extra), or keep them in the new folder (--stage atlas and bake,
// which rewrite an asset in place).
enum class ExtraFiles { Refuse, Delete, Keep };
// Reads the manifest and every LOD mesh, from the folder opened once (asset/asset_dir.h);
// the full mesh's textures are held to `max_memory` (bytes; 0: no limit) before they are
// decoded.
Result<Asset> readAsset(const std::string& folder, uint64_t max_memory = 0);

// The maps of one LOD in memory, every MIP level as floats, per MapKind (empty where the
// LOD has no such map); maps of a later version's kinds are ignored.
struct LodMaps {
  MapSet maps = MapSet::none();
  int azimuths = kDefaultHorizonAzimuths;                   // of the horizon map: the bake's count
  std::array<std::vector<MapLevel>, kMapKindCount> levels;  // level 0 first
  size_t bytes = 0;                                         // level-0 bytes as stored
  const std::vector<MapLevel>& of(MapKind kind) const { return levels[static_cast<size_t>(kind)]; }
};
// Reads asset LOD `index`'s maps; errors name the file (a wrong channel count, no level)
// or the asset (maps of different sizes).
Result<LodMaps> readLodMaps(const Asset& asset, int index);

// One write of an asset folder: begin() makes the temporary folder, the writer puts the
// meshes (writeMeshes) and any other files (the maps: temporaryFolder()) into it, and
// commit() writes the manifest last and moves the folder into place. Abandoned (destroyed
// without a commit), the temporary folder is removed.
class AssetTransaction {
 public:
  // An existing `folder` is replaced only when `replace` is set and it is an aplod asset
  // itself, by the full check of its manifest; anything else there is an error, and so are
  // files in it that are not part of the asset unless `extra` says otherwise. Temporary
  // folders left by killed builds are removed first.
  static Result<AssetTransaction> begin(const std::string& folder, bool replace, ExtraFiles extra = ExtraFiles::Refuse);
  AssetTransaction(AssetTransaction&& other) noexcept;
  AssetTransaction& operator=(AssetTransaction&&) = delete;
  AssetTransaction(const AssetTransaction&) = delete;
  ~AssetTransaction();

  // The folder the files go into until commit().
  const std::string& temporaryFolder() const { return temp_; }
  // Writes one mesh per lods[] entry of `manifest`, in order, under its file name; the
  // texture of a mesh that has one is copied in beside it, and the full mesh's normal maps
  // too (lod_0_normal.EXT, lod_0_normal_K.EXT for material K), named in `manifest`'s
  // normal_map fields.
  Result<void> writeMeshes(AssetManifest& manifest, const std::vector<Mesh>& meshes);
  // Writes manifest.json and moves the folder into place.
  Result<void> commit(const AssetManifest& manifest);

 private:
  AssetTransaction(std::string folder, std::string folder_text, std::string temp, bool exists,
                   std::vector<std::string> kept)
      : folder_(std::move(folder)),
        folder_text_(std::move(folder_text)),
        temp_(std::move(temp)),
        kept_(std::move(kept)),
        exists_(exists) {}
  std::string folder_;       // absolute
  std::string folder_text_;  // as given, for messages
  std::string temp_;
  std::vector<std::string> kept_;  // the old folder's extra entries, to carry into the new one
  bool exists_ = false;
  bool done_ = false;
};

// An asset without maps in one transaction: the meshes, then the manifest.
Result<void> writeAsset(const std::string& folder, const AssetManifest& manifest, const std::vector<Mesh>& meshes,
                        bool replace);

}  // namespace aplod
