// aplod's own simplifier: Garland-Heckbert quadric edge collapse with optimal placement,
// boundary constraint quadrics, the link condition and a fold-over guard, run in passes
// over flat arrays (meshoptimizer's structure) instead of a half-edge mesh and a global heap.
#pragma once

#include <vector>

#include "mesh/mesh.h"
#include "util/progress.h"

namespace aplod {

// A whole chain in one run: `welded` (a positionWelded mesh, lod/simplify.h) collapsed to at
// most each of the decreasing `targets` triangle counts in turn, each level continuing from
// the one before. Returns as many levels as it reached (it stops where no legal collapse is
// left); positions and triangles only. With `lock_border` no border vertex (of an edge with
// one face) moves or goes: interior vertices still collapse onto them (meshoptimizer's
// meshopt_SimplifyLockBorder).
std::vector<Mesh> simplifyQuadricChain(const Mesh& welded, const std::vector<size_t>& targets,
                                       const ProgressFn& progress = {}, bool lock_border = false);

}  // namespace aplod
