// The sweep's `gltf` variant (V6): a coarse LOD as a stock glTF 2.0 engine draws the
// export, from the export's own 8-bit textures (gltf/gltf_textures.h): decoded per texel
// (sRGB base colour to linear, the normal map as 2 b / 255 - 1, roughness b / 255), MIP
// levels made by 2x2 averaging as engines' generateMipmap does, clamped to the edge, with
// no regard for chart borders (an engine's MIP levels mix neighbouring charts where the
// gutters run out), and the normal decoded in the interpolated vertex frame (three.js:
// normalize(T x + B y + N z), B from each vertex's cross(n, t) w), and the anisotropy
// texture's direction likewise (T x + B y, B x - T y after normalizing the filtered RG, its
// strength the filtered B), as three.js does. The footprint is
// filtered as the sweep filters every variant (MapFilter): Trilinear is OpenGL's isotropic
// rule at the longer axis, three.js's default; Anisotropic and Box take more probes.
#pragma once

#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include "asset/map_file.h"
#include "gltf/gltf_mesh.h"
#include "gltf/gltf_textures.h"
#include "prefilter/gltf_material.h"
#include "verify/map_sampler.h"

namespace aplod {

class GltfSampler {
 public:
  GltfSampler() = default;
  // The export of `lod` (its maps `maps`), exactly as aplod export writes it with `options`
  // (gltf/gltf_export.h, lodTextureOptions); with `moment_levels`, the MIP levels are those
  // of the KTX2 files (bakeGltfTextureLevels) instead of 2x2 averages.
  GltfSampler(const Mesh& lod, const LodMaps& maps, const Material& material, const GltfTextureOptions& options,
              bool moment_levels = false);

  bool textured() const { return !normal_.empty() || !base_color_.empty(); }
  bool anisotropic() const { return !anisotropy_.empty(); }
  // What the engine shades with at barycentrics `bary` of face `face` (a front face), at uv
  // (aplod's convention) with its pixel footprint; `coarse` gives the normal and colour
  // where the export has no texture for them.
  GltfTexel texel(MapFilter filter, uint32_t face, glm::dvec3 bary, glm::dvec2 uv, glm::dvec2 duv_dx, glm::dvec2 duv_dy,
                  const CoarsePoint& coarse, const Material& material) const;

  // A pyramid filtered over the footprint at glTF uv (derivatives in uv per pixel).
  static glm::dvec3 filtered(const std::vector<MapLevel>& levels, MapFilter filter, glm::dvec2 uv, glm::dvec2 duv_dx,
                             glm::dvec2 duv_dy);

 private:
  GltfMesh mesh_;
  std::vector<MapLevel> base_color_, normal_, orm_, anisotropy_;  // 3 channels each; empty without that texture
  bool metallic_texels_ = false;          // orm_'s B holds each texel's metalness (a material map)
  glm::dvec2 anisotropy_rotation_{1, 0};  // cos and sin of the material's anisotropyRotation
};

}  // namespace aplod
