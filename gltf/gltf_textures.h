// A coarse LOD's moment maps as the textures of a stock glTF 2.0 material, texel by texel
// at the maps' level-0 size: the base colour, the mean normal in the exported tangent
// frame, and the roughness (and occlusion) that stand in for V3's widened lobe
// (prefilter/gltf_material.h). Texels no chart covers are filled by push-pull (each hole
// takes the coverage-weighted mean of the nearest covered texels, coarser MIP by coarser
// MIP), so an engine's own MIP levels, made by averaging, never mix in black at chart
// borders. Where the lobes are anisotropic enough, a KHR_materials_anisotropy texture
// holds their widest axis and strength.
#pragma once

#include <cstdint>
#include <optional>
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

// Whether a LOD's material carries KHR_materials_anisotropy: never, always (where it has
// normal moments), or where the lobe an engine builds from it is nearer V3's than the
// isotropic roughness's: its mean gltfLobeError over a sample of the texels below
// kAutoAnisotropyRatio times the isotropic one's. The engine's frame counts: the
// extension's directions lie in the vertex tangent plane, and where the normal map tilts
// the normal away from it by more than about alpha the anisotropic D loses its peak.
enum class AnisotropyChoice { Off, On, Auto };
inline constexpr double kAutoAnisotropyRatio = 0.8;

struct GltfTextureOptions {
  IsotropicFit fit = kDefaultIsotropicFit;  // the roughness without the extension
  int level = 0;                            // the maps' MIP level (0: the atlas's size; each level halves it, and its
                  // moments are those of 2 x 2 texels pooled, so its roughness holds their spread)
  AnisotropyChoice anisotropy = AnisotropyChoice::Auto;
  std::optional<double> anisotropy_rotation;  // the material's, given (else the texels' mean axis)
};

struct GltfLodTextures {
  GltfImage base_color;  // RGB, sRGB-encoded E[k]; empty without a colour map
  GltfImage normal;      // RGB, the tangent-space normal n * 0.5 + 0.5 (glTF's encoding); empty without normal moments
  // RGB as glTF's occlusion (R) and metallicRoughness (G roughness, B metalness) textures
  // read it: R the ambient visibility (255 without horizon moments), G the roughness, B
  // E[m] with a material map (metallicFactor 1), else 255 (the metalness is the material's
  // factor); empty without normal moments.
  GltfImage orm;
  bool occlusion = false;        // whether orm's R holds the horizon map's occlusion
  bool metallic_texels = false;  // whether orm's B holds each texel's metalness
  // RGB as KHR_materials_anisotropy reads it: RG the widest axis (x, y) in the exported
  // tangent frame turned by -anisotropy_rotation, as 0.5 d + 0.5 with x > 0 (a direction
  // and its opposite are one axis: with R >= 128 everywhere no average of texels cancels
  // to a zero vector), B the strength; G of orm is then the roughness across that axis.
  // Empty without the extension.
  GltfImage anisotropy;
  double anisotropy_rotation = 0;  // radians, the material's anisotropyRotation
  double mean_strength = 0;        // the coverage-weighted mean anisotropy strength (0 with Off)
  // With Auto: the mean gltfLobeError of the isotropic and of the engine's anisotropic texel.
  bool lobe_measured = false;
  double isotropic_error = 0, anisotropic_error = 0;
};

// `lod` is the coarse mesh the maps were baked on, `gltf` its split (toGltfMesh(lod)),
// `maps` its maps (readLodMaps).
GltfLodTextures bakeGltfTextures(const Mesh& lod, const GltfMesh& gltf, const LodMaps& maps, const Material& material,
                                 const GltfTextureOptions& options = {});

// Every MIP level of those textures made from the moments: entry k from the maps' level
// options.level + k, down to 1 x 1 (sizes max(1, w >> k), as the maps' own levels), each
// holding the spread its texels' pooled moments have; the anisotropy is decided once, at
// the first level, so that every level has the same textures.
std::vector<GltfLodTextures> bakeGltfTextureLevels(const Mesh& lod, const GltfMesh& gltf, const LodMaps& maps,
                                                   const Material& material, const GltfTextureOptions& options = {});

// Fills the texels whose weight is 0 by push-pull: `values` holds `channels` floats per
// texel of a width x height image, `weight` one per texel (0: empty).
void pushPullFill(int width, int height, int channels, std::vector<float>& values, const std::vector<float>& weight);

}  // namespace aplod
