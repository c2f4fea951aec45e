// The sweep's LOD renderer (DESIGN 7): the coarse mesh with its maps, one ray per pixel
// centre, ray differentials for the pixel's footprint in UV, the maps filtered over it
// (verify/map_sampler.h), shading by variant (prefilter/variants.h) and a shadow ray
// against the coarse mesh. It shades two-sided, as the reference does.
#pragma once

#include <memory>
#include <vector>

#include <glm/vec3.hpp>

#include "asset/asset_folder.h"
#include "asset/camera.h"
#include "bake/fine_surface.h"
#include "bake/ray_scene.h"
#include "gltf/gltf_export.h"
#include "prefilter/variants.h"
#include "util/image.h"
#include "verify/gltf_sampler.h"
#include "verify/map_sampler.h"

namespace aplod {

// The cast shadow of a pixel: the fraction of the pixel's footprint on the LOD that sees
// the light. `samples` x `samples` jittered sub-pixel rays (seeded per pixel) each find
// their own point on the LOD and cast a shadow ray from it, after a first 2 x 2 pass
// that decides alone where its four rays agree (the pixel fully lit or fully dark);
// `samples` 1 is the pixel centre's ray alone, a binary shadow. A pixel whose centre is on
// a face turned away from the light is dark (the viewer's fragment tests its face so; a
// sub-pixel point on such a face is shadowed by its own face's ray, as the shadow map
// shadows it), except, with `horizon_near`, where the variant shades with horizon maps:
// they hold the shadows within the bake's horizon radius, so there the face test is
// dropped and the shadow rays ignore the LOD within that radius (the floor's near shadows
// are the full mesh's own within it, always). Measured on the default views and lights at
// 64 and 32 px: V5's median -1 to -13% on igea, the armadillo and the bumpy sphere, the
// floor's -8 to -20%.
struct CastShadowOptions {
  int samples = 4;
  bool horizon_near = true;
};

// One coarse LOD, ready to render: its scene, its maps' pyramids, its faces' tangents.
class LodScene {
 public:
  using ShadowOptions = CastShadowOptions;

  // Asset lod `index`: its mesh's scene and its maps (errors name the file); with `gltf`,
  // also the export's textures as `aplod export` makes them with that choice, which the
  // `gltf` variant (V6) renders from.
  static Result<std::unique_ptr<LodScene>> load(std::shared_ptr<EmbreeDevice> device, const Asset& asset, int index,
                                                const GltfTextureChoice* gltf = nullptr);

  const Mesh& mesh() const { return *mesh_; }
  const MapSet& maps() const { return sampler_.maps(); }
  size_t mapBytes() const { return sampler_.mapBytes(); }  // level-0 bytes of the maps, as stored
  int index() const { return index_; }
  const RayScene& rays() const { return scene_; }  // the level's own scene (its shadows, the report's wireframe)

  // The maps filtered over a pixel's footprint at uv (derivatives in UV per pixel), as the
  // renderer does it.
  TexelMoments sample(glm::dvec2 uv, glm::dvec2 duv_dx, glm::dvec2 duv_dy, MapFilter filter = MapFilter::Box) const {
    TexelMoments m(sampler_.azimuths());
    sampler_.filter(filter, uv, duv_dx, duv_dy, m);
    return m;
  }

  // Renders with `variant` (which shades with the maps this LOD has of those it uses), the
  // shading multiplied by the pixel's cast shadow; `stats` (may be null) counts the pixels
  // whose shading clamped something.
  Image render(const Camera& camera, glm::dvec3 light, Variant variant, const ShadingOptions& options = {},
               MapFilter filter = MapFilter::Box, ShadingStats* stats = nullptr,
               const ShadowOptions& shadows = {}) const;

  // The floor: the best a pre-filtered LOD of this geometry could do at 1 ray per pixel.
  // The same primary rays and cast shadow as render(); each lit pixel shaded by exact
  // pre-filtering over its footprint (the survey's equation 4): `samples` x `samples`
  // jittered strata of the pixel (seeded per pixel; one sample is the pixel's centre unless
  // jitter_single) on the
  // plane of the hit's face, projected onto the full mesh `fine`
  // as the bake projects its samples (along -g, then +g, within `cage`; the nearer hit),
  // shaded with the base material at the fine normal and albedo, with the fine surface's
  // own masking and shadowing within `radius` (what maps can hold: the bake's horizon
  // radius; beyond it the LOD's shadow ray stands, as in render()), and averaged with the
  // parallax Jacobian: sum J V(v) f V(l) / sum J V(v), J = (n.v)+ / (n.g). A pixel none
  // of whose points finds the full mesh shades as the coarse surface (V0).
  struct FloorOptions {
    double cage = 0, radius = 0;
    int samples = 4;
    bool jitter_single = false;  // one sample per pixel jittered too (sub-pixels of a converged render)
    ShadowOptions shadows;       // the LOD's cast shadow, as render() takes it
  };
  // A converged floor (renders of parts of a pixel, downsampled) averages the parts' ratios
  // with equal weights, as each part covers as much of the screen.
  Image renderFloor(const Camera& camera, glm::dvec3 light, const FineSurface& fine, const FloorOptions& o) const;

 private:
  LodScene(const Mesh& mesh, RayScene scene, MapSampler sampler)
      : mesh_(&mesh), scene_(std::move(scene)), sampler_(std::move(sampler)) {}

  const Mesh* mesh_;
  RayScene scene_;
  MapSampler sampler_;
  GltfSampler gltf_;
  int index_ = 0;
  std::vector<glm::vec4> map_tangents_;  // the full mesh's, where it has input normal maps (cornerTangents)
  std::vector<glm::dvec3> tangents_;     // per face: unit dP/du (zero where undefined)
  double horizon_radius_ = 0;            // the bake's horizon search radius for this LOD (0: none)
};

}  // namespace aplod
