// An asset as glTF 2.0 binary: one GLB holding every LOD, the full mesh's node carrying
// MSFT_lod (the coarser nodes' ids, those nodes outside the scene) and the switch points as
// extras.MSFT_screencoverage; optionally one GLB per LOD besides (NAME_LOD0.glb, ...) and
// uncompressed KTX2 textures with MIP levels from the moments (gltf/ktx2_writer.h).
// docs/gltf-export.md documents what is written and why.
#pragma once

#include <string>
#include <vector>

#include "asset/asset_folder.h"
#include "gltf/gltf_textures.h"
#include "prefilter/gltf_material.h"
#include "util/result.h"

namespace aplod {

// The MIP level of a coarse LOD's maps its textures are made from. An engine minifies a
// level-0 texture by the whole of the LOD's use range, from its switch size down to the
// next level's, and its averaged MIP levels lose the spread of the normals that the
// moments' own levels keep. Auto: half the range's span in MIP levels, rounded down and at
// most 1, so that the texture sits at the range's middle once that is a whole level away
// (the last level takes the span of the one before): level 1 gave V6 lower median errors
// than level 0 for the bumpy sphere and two-tone bumps at 64 and 16 px with either filter,
// and level 2 overshot (README, The glTF export).
inline constexpr int kAutoTextureLevel = -1;
int autoTextureLevel(const AssetManifest& manifest, int index);

// How every coarse LOD's textures are made, as the export's options say it (what the sweep's
// V6 renders from too).
struct GltfTextureChoice {
  int level = kAutoTextureLevel;  // the maps' MIP level, or auto
  AnisotropyChoice anisotropy = AnisotropyChoice::Auto;
  IsotropicFit fit = kDefaultIsotropicFit;
  // Also KTX2 files of the textures with every MIP level made from the moments
  // (bakeGltfTextureLevels), NAME_LODi_base_color.ktx2, _normal, _occlusion_roughness_metallic, _anisotropy.
  bool ktx2 = false;
};
// The choice resolved for LOD `index`.
GltfTextureOptions lodTextureOptions(const AssetManifest& manifest, int index, const GltfTextureChoice& choice);

struct GltfExportOptions {
  std::string output;                             // the GLB to write; its folder must exist
  bool split = false;                             // also NAME_LOD0.glb, NAME_LOD1.glb, ... beside it
  int screen_width = 1920, screen_height = 1080;  // the frame MSFT_screencoverage is a share of
  GltfTextureChoice textures;
  std::string generator;  // asset.generator
};

struct GltfExportLevel {
  int texture_width = 0, texture_height = 0;  // 0 without textures
  bool anisotropy = false;                    // whether its material has KHR_materials_anisotropy
  double coverage = 0;  // the MSFT_screencoverage value below which the next level takes over (0 for the last)
};

struct GltfExportSummary {
  std::vector<std::string> files;  // written, the combined GLB first, then the per-LOD GLBs, then the KTX2 files
  std::vector<GltfExportLevel> levels;
  size_t bytes = 0;  // of the combined GLB
};

// MSFT_screencoverage of an object whose bounding sphere projects to `diameter_px` pixels
// on a width x height frame: the disk's share of the frame, pi d^2 / (4 width height)
// (Babylon.js's definition: projected bounding-sphere area over the screen's area).
double screenCoverage(double diameter_px, int width, int height);

// Writes the GLB (and with `split` the per-LOD ones), each through a temporary file and a
// rename; errors (an unreadable map, a missing folder) name the file and write nothing.
Result<GltfExportSummary> exportGltf(const Asset& asset, const GltfExportOptions& options);

}  // namespace aplod
