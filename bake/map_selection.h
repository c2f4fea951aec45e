// Map selection (DESIGN 6, "skip what a scene doesn't need"): before the full bake, a sparse
// pass bakes a subset of the texels with every map, and each map's effect on the shading is
// measured there; the maps below their thresholds are skipped, and every decision and its
// figure go to the manifest and the console.
#pragma once

#include <array>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include "bake/texel_raster.h"
#include "prefilter/material.h"
#include "prefilter/texel_moments.h"

namespace aplod {

// What map selection measured for one map, and what it decided.
struct MapDecision {
  MapKind kind;
  bool keep = false;
  double measured = 0, threshold = 0;
  std::string what;  // what `measured` is, for the manifest and the console
  // Kept by selection, then dropped because no atlas of the LOD holds it within
  // BakeOptions::max_map_bytes: `what` says so then.
  bool over_budget = false;
};

// Thresholds of Selection::Auto (each the figure below which a map changes the shading by
// less than about 2%):
//   normal_moments: the largest relative change of the specular lobe's width, sqrt(1 + 2
//     lambda / alpha^2) - 1 with lambda the largest tangential second moment of the normals
//     about g (alpha the main material's, or where materials vary under the texel its
//     narrowest base lobe's, baseLobes), or of the diffuse cosine, 1 - E[n].g, over the texels;
//   horizon: the largest fraction of the LOD's area in cast shadow, over light elevations
//     5, 10, ..., 90 degrees in every stored azimuth: the light is above the fine tangent
//     plane (else the diffuse clamp already darkens the point: an attached shadow, which
//     the normal moments carry), below the fine horizon (within the search radius), and
//     above the coarse mesh's own horizon at x (traced against the LOD at any distance:
//     the renderer's shadow rays against the LOD darken those points already), so that an
//     LOD that kept its relief needs no horizon map;
//   color: the largest difference between a texel's mean albedo and the coarse surface's
//     own colour there (its vertex colours, else the material's), relative to the brighter
//     of the two (at least 0.05), in any channel;
//   color_normal: |E[k_c n] - E[k_c] E[n]| / (E[k_c] max(|E[n]|, 0.1)), the largest over
//     the channels with E[k_c] >= 1e-3; its 99th percentile over the texels by area (a
//     covariance from s^2 samples per texel: the very largest values are sampling noise);
//   material: the largest |sqrt(E[alpha^2]) / alpha - 1| (the base lobe's relative change
//     of width) or |E[m] - m| against the main material's alpha and metalness (what the
//     coarse LOD shades with without it): zero where every face has one material.
// Map selection bakes one texel in 16 with every map (4 x 4 blocks, one in every 16 x 16
// texels; every texel of atlases smaller than 64 texels a side) and measures the per-texel
// figures there at MIP levels 0, 1 and 2 of the blocks: an LOD is seen at level 0 at its
// switch distance and at coarser levels farther away.
// color_normal needs color (it shades with E[k_c]): keeping it keeps color.
inline constexpr double kSelectionThreshold = 0.02;

// The sparse pass bakes blocks of kSelectionBlock^2 texels, one block in kSelectionStride^2
// (every block where the atlas is smaller than 4 kSelectionBlock kSelectionStride texels a
// side).
inline constexpr int kSelectionBlock = 4;
inline constexpr int kSelectionStride = 4;

// What map selection keeps of each traced sample's horizons: f.g, then per azimuth i the
// fine horizon, f.d_i and the coarse mesh's own horizon at x at any distance (f the fine
// facet's normal, d_i the azimuth's tangent direction, g the coarse normal): whether a light
// there is above the facet's plane (where only other geometry can shadow it), and whether
// the renderer's shadow rays against the LOD already darken it.
inline size_t horizonRecordSize(int azimuths) { return 1 + 3 * static_cast<size_t>(azimuths); }

// What map selection keeps of a baked texel: sums, so that texels add up into MIP texels.
struct SelectionTexel {
  TexelMoments moments;                          // premultiplied: texels average into the MIP level above
  glm::dvec3 g_sum{0.0}, coarse_color_sum{0.0};  // over the covered samples
  int covered = 0;
  std::vector<double> horizons;  // horizonRecordSize() per traced sample
  explicit SelectionTexel(int azimuths) : moments(azimuths) {}
};

// The sparse pass's texels of a width x height atlas.
class SelectionBlocks {
 public:
  SelectionBlocks(int width, int height, int azimuths);

  // The texels the sparse pass bakes.
  TexelMask mask() const { return {stride_, kSelectionBlock}; }
  // Texel (x, y), which mask() covers.
  SelectionTexel& at(int x, int y);

  // The figures of kSelectionThreshold's comment, measured at MIP levels 0, 1 and 2 of the
  // blocks (an LOD is seen at level 0 at its switch distance and at coarser levels beyond);
  // `margin` is the horizon bisection's largest error, by which a horizon must clear the
  // light. Every decision comes back with keep = false: the caller compares.
  std::array<MapDecision, kMapKindCount> measure(double margin, const Material& material) const;

 private:
  int azimuths_, stride_, sparse_x_ = 0;
  std::vector<std::vector<SelectionTexel>> blocks_;  // kSelectionBlock^2 texels each, row by row
};

}  // namespace aplod
