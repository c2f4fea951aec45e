// The simplification engines behind the LOD chain, one file each: aplod's own pass-based
// quadric edge collapse (lod/quadric_simplify.h), CGAL's edge_collapse with Garland-Heckbert
// plane policies (lod/simplify_cgal.h), or OpenMesh's Decimater or its multiple-choice
// variant (lod/simplify_openmesh.h). Every engine works on the position-welded mesh
// (attribute seams are not boundaries to it), preserves topology (link condition) and
// boundaries (boundary constraint quadrics), and never flips a face.
//
// Based on: Garland, Heckbert. Surface simplification using quadric error metrics. 1997.
//           Wu, Kobbelt. Fast mesh decimation by multiple-choice techniques. 2002.
#pragma once

#include <optional>
#include <string_view>
#include <vector>

#include "mesh/mesh.h"
#include "util/progress.h"

namespace aplod {

enum class Simplifier { Aplod, Cgal, OpenMesh, OpenMeshMultipleChoice };
std::string_view simplifierName(Simplifier s);  // "aplod", "cgal", "openmesh", "openmesh-mc"
std::optional<Simplifier> parseSimplifier(std::string_view name);

// Positions only, bit-identical positions merged, then cleaned like any input (degenerate
// faces dropped, non-manifold parts cut apart, orientation made consistent): the mesh the
// engines and the geometric error work on.
Mesh positionWelded(const Mesh& mesh);

// Simplifies `welded` (a positionWelded mesh) into meshes of at most each of the
// decreasing `targets` triangle counts, each level continuing from the previous one.
// Returns as many levels as the engine reached: a level that cannot get within 5% of its
// target ends the chain there (the last returned level is the one that stalled, if it
// removed anything). Positions and triangles only.
// `lock_border` (aplod's engine only): border vertices neither move nor go.
std::vector<Mesh> simplifyChain(const Mesh& welded, const std::vector<size_t>& targets, Simplifier engine,
                                const ProgressFn& progress = {}, bool lock_border = false);

}  // namespace aplod
