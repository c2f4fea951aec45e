// The LOD chain of a mesh: the full mesh, then coarser and coarser levels, each with its
// geometric error (symmetric Hausdorff distance to the full mesh) and the projected size
// below which it may replace the full mesh (DESIGN 5).
#pragma once

#include <string>
#include <vector>

#include "lod/mesh.h"
#include "lod/progress.h"
#include "lod/simplify.h"

namespace aplod {

struct BoundingSphere {
  glm::dvec3 center{0.0};  // the centre of the bounding box
  double radius = 0;       // the largest distance of a vertex from it
};
BoundingSphere boundingSphere(const Mesh& mesh);

struct LodOptions {
  Simplifier engine = Simplifier::Aplod;
  double ratio = 0.25;          // triangles kept per level, in (0, 1)
  size_t min_triangles = 500;   // no level below this (when levels == 0)
  int levels = 0;               // coarse levels to make; 0: down to min_triangles
  double pixel_error = 0.5;     // tau: the projected error at which a level may be used
  size_t hausdorff_samples = 100000;  // area-uniform samples per surface, besides the vertices
  ProgressFn progress;
};

// The size, in pixels, of the object's projected bounding-sphere diameter at and below
// which a level with geometric error `error` projects it to at most tau pixels:
// error * D / (2 R) <= tau  <=>  D <= 2 R tau / error. 1e9 for an exact level (error 0).
inline constexpr double kExactSwitchSize = 1e9;
double switchSize(double error, const BoundingSphere& sphere, double pixel_error);

struct LodLevel {
  Mesh mesh;                 // level 0: the cleaned full mesh; others: welded, smooth normals, colours transferred
  size_t target = 0;         // the triangle count asked for (0 for level 0)
  double hausdorff = 0;      // measured symmetric Hausdorff distance to the full mesh
  double error = 0;          // the largest hausdorff of this and every finer level: what switching uses
  double switch_size_px = kExactSwitchSize;
};

struct LodChain {
  BoundingSphere sphere;
  std::vector<LodLevel> levels;  // [0] is the full mesh
  std::string stopped;           // why the chain ended (reached the floor, a level stalled, ...)
  size_t hausdorff_samples = 0;  // samples per surface, vertices included, of the last level measured
};

LodChain buildLodChain(const Mesh& full, const LodOptions& options);

}  // namespace aplod
