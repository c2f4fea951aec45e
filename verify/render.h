// The two renderers of the distance sweep (DESIGN 7).
//
// Reference: the full mesh, stratified supersampling (n x n jittered strata per pixel),
// the base material at every hit with the fine shading normal and albedo (FineSurface, the
// same the bake uses), a shadow ray against the full mesh, box filter, linear HDR and a
// coverage channel. The strata split in two halves (a checkerboard), rendered as two
// independent images whose mean is the result and whose difference gives the noise floor.
//
// LOD: the coarse mesh with its maps, one ray per pixel centre, ray differentials for the
// pixel's footprint in UV, trilinear filtering of the premultiplied moments, shading by
// variant (prefilter/variants.h) and a shadow ray against the coarse mesh.
//
// Both shade two-sided: a hit on a face's back shades with the face and normals turned.
#pragma once

#include <array>
#include <memory>
#include <optional>
#include <vector>

#include "bake/fine_surface.h"
#include "lod/asset.h"
#include "lod/map_file.h"
#include "prefilter/variants.h"
#include "verify/camera.h"
#include "verify/image_metrics.h"

namespace aplod {

struct ReferenceRender {
  Image image;             // the mean of both halves
  double noise_floor = 0;  // noiseFloor() of the halves
  int spp = 0;             // samples per pixel (n^2)
  double ms = 0;           // wall time
};

// Samples per pixel for a mesh of `triangles` seen at `size_px`: at least 64, and about 4
// per fine triangle under a pixel (half the triangles face the camera, over the sphere's
// disc), up to 1024; always a square.
int adaptiveSpp(size_t triangles, double size_px);

// spp: rounded up to a square; at 1, a single jittered sample per pixel and no noise floor
// (there are no halves to compare).
ReferenceRender renderReference(const FineSurface& fine, const Material& material, const Camera& camera, glm::dvec3 light,
                                int spp, uint64_t seed = 1);

// How the LOD renderer filters the maps over a pixel's footprint (an ellipse in UV with
// axes from the ray differentials): Trilinear, one probe at the MIP level of the longer
// axis (blurs along the shorter one); Anisotropic, up to kMaxAnisotropy trilinear probes
// spread along the longer axis at the level of the shorter (or longer / kMaxAnisotropy).
// Either backs off to a finer MIP level where the coarser one's bilinear taps would mix
// charts (texels that are neighbours in the atlas only, not on the surface): a footprint
// near a chart border is under-filtered rather than wrong.
// Box: a grid of trilinear probes over the pixel's parallelogram (2 across the shorter
// side, 2 per minor length along the longer), each at the level of its cell: the box
// filter of the reference, at 4 to 64 probes.
enum class MapFilter { Trilinear, Anisotropic, Box };
inline constexpr int kMaxAnisotropy = 16;

// One coarse LOD, ready to render: its scene, its maps' pyramids, its faces' tangents.
class LodScene {
 public:
  // Reads the maps of asset lod `index` from the asset folder (errors name the file).
  static Result<std::unique_ptr<LodScene>> load(std::shared_ptr<EmbreeDevice> device, const Asset& asset, int index);

  const Mesh& mesh() const { return *mesh_; }
  const MapSet& maps() const { return maps_; }
  size_t mapBytes() const { return map_bytes_; }  // level-0 bytes of the maps, as stored
  int index() const { return index_; }

  // The maps filtered over a pixel's footprint at uv (derivatives in UV per pixel), as the
  // renderer does it.
  TexelMoments sample(glm::dvec2 uv, glm::dvec2 duv_dx, glm::dvec2 duv_dy, MapFilter filter = MapFilter::Box) const {
    TexelMoments m(azimuths_);
    std::vector<float> scratch;
    this->filter(filter, uv, duv_dx, duv_dy, m, scratch);
    return m;
  }

  // Renders with `variant` (which shades with the maps this LOD has of those it uses).
  Image render(const Camera& camera, glm::dvec3 light, Variant variant, const ShadingOptions& options = {},
               MapFilter filter = MapFilter::Box) const;

 private:
  LodScene(const Mesh& mesh, RayScene scene) : mesh_(&mesh), scene_(std::move(scene)) {}
  // Filtered lookup of every map into `out` at `uv` with footprint derivatives (in UV per
  // pixel); `out` gets what the maps hold (zero coverage where none).
  void filter(MapFilter filter, glm::dvec2 uv, glm::dvec2 duv_dx, glm::dvec2 duv_dy, TexelMoments& out,
              std::vector<float>& scratch) const;
  // One trilinear probe of one map at MIP level `lod` (fractional; lowered to the finest
  // level whose taps all lie in one chart), added times `weight`.
  void probe(const std::vector<MapLevel>& levels, glm::dvec2 uv, double lod, double weight, std::vector<float>& sum) const;
  // Whether the bilinear taps of level `level` at uv hold texels of one chart only.
  bool oneChart(int level, glm::dvec2 uv) const;
  // Labels every texel of every MIP level of the atlas with the chart whose triangles
  // cover it: -1 none, -2 more than one.
  void labelCharts(int width, int height, int levels);

  const Mesh* mesh_;
  RayScene scene_;
  int index_ = 0;
  MapSet maps_ = MapSet::none();
  std::array<std::vector<MapLevel>, 4> levels_;  // per MapKind, level 0 first; empty if absent
  std::vector<glm::dvec3> tangents_;             // per face: unit dP/du (zero where undefined)
  size_t map_bytes_ = 0;
  int azimuths_ = 8;
  struct ChartLevel {
    int width = 0, height = 0;
    std::vector<int32_t> id;
  };
  std::vector<ChartLevel> charts_;  // per MIP level of the maps
};

// The LOD a renderer uses for an object `size_px` across: the coarsest whose switch size is
// at least size_px (lods[0], the full mesh, when none is).
int selectLod(const AssetManifest& manifest, double size_px);

}  // namespace aplod
