// The LOD chain of a mesh: the full mesh, then coarser and coarser levels, each with its
// geometric error (symmetric Hausdorff distance to the full mesh, made non-decreasing along
// the chain). The projected size below which a level may replace the full mesh follows from
// its error (asset/lod_selection.h).
#pragma once

#include <string>
#include <vector>

#include "lod/simplify.h"
#include "lod/surface_query.h"
#include "mesh/mesh.h"
#include "util/progress.h"

namespace aplod {

struct LodOptions {
  Simplifier engine = Simplifier::Aplod;
  double ratio = 0.25;         // triangles kept per level, in (0, 1)
  size_t min_triangles = 500;  // no level below this (when levels == 0)
  int levels = 0;              // coarse levels to make; 0: down to min_triangles
  // Explicit levels instead of ratio, min_triangles and levels: each level's triangle count
  // (--triangles), or its share of the full mesh's (--ratios); decreasing. Levels not below
  // the full mesh's count are left out (the chain's `stopped` says so).
  std::vector<size_t> triangles;
  std::vector<double> ratios;
  // Or each level's largest error (--target-error): the fewest triangles whose measured
  // symmetric Hausdorff distance to the full mesh is at most this, in world units or as a
  // share of the bounding sphere's diameter; increasing. Found by a search over triangle
  // counts, each candidate simplified from the level before and measured.
  struct TargetError {
    double value = 0;
    bool of_diameter = false;  // value is a share of the diameter (--target-error 1%)
  };
  std::vector<TargetError> target_errors;
  bool lock_border = false;  // border vertices neither move nor go (Simplifier::Aplod only)
  // Coarse levels' normals split where faces meet at more than this angle (degrees;
  // 0: smooth everywhere), so that hard edges stay hard (splitCreaseNormals).
  double keep_creases_deg = 0;
  size_t hausdorff_samples = 100000;  // area-uniform samples per surface, besides the vertices
  ProgressFn progress;
};

struct LodLevel {
  Mesh mesh;             // level 0: the cleaned full mesh; others: welded, smooth normals, colours transferred
  size_t target = 0;     // the triangle count asked for (0 for level 0)
  double hausdorff = 0;  // measured symmetric Hausdorff distance to the full mesh
  double error = 0;      // the largest hausdorff of this and every finer level: what switching uses
};

struct LodChain {
  BoundingSphere sphere;
  std::vector<LodLevel> levels;  // [0] is the full mesh
  std::string stopped;           // why the chain ended (reached the floor, a level stalled, ...)
  size_t hausdorff_samples = 0;  // samples per surface, vertices included, of the last level measured
};

LodChain buildLodChain(const Mesh& full, const LodOptions& options);

// Vertex colours for `coarse` from the closest points of `fine` (its vertex colours
// interpolated, or each face's texture at its corner UVs, or its material's base colour;
// none when fine has one material and neither), and area-weighted vertex normals of the
// coarse faces: smooth, or split at creases sharper than `crease_deg` (when above 0).
void transferAttributes(Mesh& coarse, const Mesh& fine, const SurfaceQuery& fine_query, double crease_deg = 0);

}  // namespace aplod
