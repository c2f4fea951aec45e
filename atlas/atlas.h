// The UV atlas of a coarse LOD (DESIGN 5): charts grown under a normal-cone bound
// (atlas/charts.h), each a topological disk, parameterized by LSCM (CGAL) and scaled to one
// uniform texel density (atlas/parameterize.h), and packed with gutters into the smallest
// rectangle (sides multiples of 4) whose texel size is what the LOD needs at the nearest
// distance it serves (atlas/pack.h).
//
// Based on: Sander et al. Texture mapping progressive meshes. 2001 (charts, L2 stretch).
//           Levy et al. Least squares conformal maps for automatic texture atlas generation. 2002.
#pragma once

#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include "mesh/mesh.h"

namespace aplod {

struct AtlasOptions {
  double texel_size = 0;  // world units per level-0 texel (the finest the LOD needs)
  int max_size = 4096;    // the largest atlas side (a power of two)
  int gutter = 4;         // empty texels around every chart, at level 0
  double cone_deg = 75;   // the largest angle between a chart's face normals and its seed's
};

struct AtlasStats {
  int width = 0, height = 0;
  double texel_size = 0;  // as used: finer than asked where rounding the sides up to
                          // multiples of 4 leaves room, coarser when the atlas was capped
  bool capped = false;    // max_size forced a coarser texel than asked
  size_t charts = 0;
  size_t charts_split = 0;        // charts cut in two because they were not disks
  size_t lscm_fallbacks = 0;      // charts LSCM could not map validly, planar-projected instead
  double packing_efficiency = 0;  // chart area / atlas area
  double worst_stretch = 1;       // largest per-chart L2 stretch (Sander 2001; 1 is isometric)
};

// The texel size an LOD needs at the nearest distance it serves: there one pixel spans
// 2R / D = error / tau world units (D its switch size), so level 0 needs texels no larger.
// Nor finer than a quarter of the full mesh's mean edge length: below that the maps would
// only resample the full mesh's own interpolation (this bounds the atlases of LODs that
// simplified without error, such as a piecewise planar surface).
double atlasTexelSize(double error, double pixel_error, double full_mean_edge);

// Fills mesh.corner_uvs (in [0, 1], v up) for a manifold mesh (position-welded, or with
// its hard edges split by splitCreaseNormals: those are chart borders then); the
// chart of each face in `chart_of_face` when given.
AtlasStats buildAtlas(Mesh& mesh, const AtlasOptions& options, std::vector<uint32_t>* chart_of_face = nullptr);

}  // namespace aplod
