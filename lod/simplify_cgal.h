// CGAL's edge_collapse with Garland-Heckbert plane policies and a bounded normal change
// filter: the second simplification engine (`--simplifier cgal`).
#pragma once

#include <cstddef>

#include "mesh/mesh.h"

namespace aplod {

// One level: `welded` (a positionWelded mesh) collapsed to at most `target_triangles`, or
// as far as CGAL finds legal collapses. Positions and triangles only.
Mesh simplifyCgal(const Mesh& welded, size_t target_triangles);

}  // namespace aplod
