// OpenMesh's Decimater (`--simplifier openmesh`) and its multiple-choice variant
// (`openmesh-mc`, Wu and Kobbelt 2002) with boundary-constrained quadrics and a normal
// flipping guard.
#pragma once

#include <vector>

#include "mesh/mesh.h"
#include "util/progress.h"

namespace aplod {

// A chain in one run, as simplifyQuadricChain (lod/quadric_simplify.h) does it.
std::vector<Mesh> simplifyOpenMeshChain(const Mesh& welded, const std::vector<size_t>& targets, bool multiple_choice,
                                        const ProgressFn& progress = {});

}  // namespace aplod
