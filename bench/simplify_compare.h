// The simplification benchmark behind `aplod bench simplify`: each engine against
// meshoptimizer on the same meshes, at the same target triangle counts, in one run.
#pragma once

#include <string>
#include <vector>

#include "mesh/mesh.h"
#include "util/progress.h"

namespace aplod {

struct SimplifyBenchInput {
  std::string name;
  Mesh mesh;  // as loaded
};

struct SimplifyBenchRow {
  std::string mesh, engine;  // engine: aplod, cgal, openmesh, openmesh-mc, meshoptimizer (last of each mesh)
  size_t input_triangles = 0, target = 0, triangles = 0;
  double seconds = 0;           // the fastest of the runs, simplification alone (single thread)
  double seconds_threaded = 0;  // aplod only: the same on `threads` threads (0: not timed)
  double hausdorff = 0;         // symmetric, to the full mesh, absolute units
  double diagonal = 0;          // of the full mesh's bounding box
};

// Simplifies every input to target_fraction of its triangles with each of `engines` (names
// of lod/simplify.h's engines) and then meshoptimizer, each timed on one thread as the
// fastest of `runs` runs (the engines take turns run by run); aplod is timed on `threads`
// threads too. Hausdorff distances from
// `samples` samples per surface.
std::vector<SimplifyBenchRow> runSimplifyBench(const std::vector<SimplifyBenchInput>& inputs, double target_fraction,
                                               const std::vector<std::string>& engines, int runs, int threads,
                                               size_t samples, const ProgressFn& progress = {});

// meshoptimizer 0.18's meshopt_simplify to target triangles (default options, no error
// bound), on a position-welded mesh; returns the compacted result.
Mesh simplifyMeshoptimizer(const Mesh& welded, size_t target_triangles);

}  // namespace aplod
