// A coarse LOD's moment maps as the textures of a stock glTF 2.0 material, texel by texel
// at the maps' level-0 size: the base colour, the mean normal in the exported tangent
// frame, and the roughness (and occlusion) that stand in for V3's widened lobe
// (prefilter/gltf_material.h). Texels no chart covers are filled by push-pull (each hole
// takes the coverage-weighted mean of the nearest covered texels, coarser MIP by coarser
// MIP), so an engine's own MIP levels, made by averaging, never mix in black at chart
// borders.
#pragma once

#include <cstdint>
#include <vector>

#include "asset/asset_folder.h"
#include "gltf/gltf_mesh.h"
#include "prefilter/gltf_material.h"

namespace aplod {

// 8-bit interleaved pixels, row 0 at the top (glTF's UV origin).
struct GltfImage {
  int width = 0, height = 0, channels = 0;
  std::vector<unsigned char> pixels;
  bool empty() const { return pixels.empty(); }
  const unsigned char* texel(int x, int y) const {
    return pixels.data() + (static_cast<size_t>(y) * width + x) * channels;
  }
};

struct GltfLodTextures {
  GltfImage base_color;  // RGB, sRGB-encoded E[k]; empty without a colour map
  GltfImage normal;      // RGB, the tangent-space normal n * 0.5 + 0.5 (glTF's encoding); empty without normal moments
  // RGB as glTF's occlusion (R) and metallicRoughness (G roughness, B metalness) textures
  // read it: R the ambient visibility (255 without horizon moments), G the roughness, B
  // 255 (the metalness is the material's factor); empty without normal moments.
  GltfImage orm;
  bool occlusion = false;  // whether orm's R holds the horizon map's occlusion
};

// `lod` is the coarse mesh the maps were baked on, `gltf` its split (toGltfMesh(lod)),
// `maps` its maps (readLodMaps); the textures are made from the maps' MIP level `level`
// (0: the atlas's size; each level halves it, and its moments are those of 2 x 2 texels
// pooled, so its roughness holds their spread).
GltfLodTextures bakeGltfTextures(const Mesh& lod, const GltfMesh& gltf, const LodMaps& maps, const Material& material,
                                 IsotropicFit fit = kDefaultIsotropicFit, int level = 0);

// Fills the texels whose weight is 0 by push-pull: `values` holds `channels` floats per
// texel of a width x height image, `weight` one per texel (0: empty).
void pushPullFill(int width, int height, int channels, std::vector<float>& values, const std::vector<float>& weight);

}  // namespace aplod
