// Packing an atlas (DESIGN 5): every chart turned to its smallest bounding box, then packed
// with gutters by stb_rect_pack into the smallest rectangle (sides multiples of 4, of any
// aspect from 1:9 to 9:1) at the texel size the LOD needs, coarser only where even the
// largest atlas is too small, and finer where rounding the sides up leaves room.
#pragma once

#include <cstdint>
#include <vector>

#include "atlas/atlas.h"
#include "atlas/parameterize.h"
#include "mesh/mesh.h"

namespace aplod {

// Packs `charts` (their UV in world units, scaled to the 3D area; turned in place) and
// writes the corner UVs of their faces into mesh.corner_uvs (in [0, 1], v up); fills the
// size, texel, capping and packing figures of `stats`, and `chart_of_face` when given.
void packCharts(std::vector<Chart>& charts, const std::vector<double>& face_area, const AtlasOptions& options,
                Mesh& mesh, AtlasStats& stats, std::vector<uint32_t>* chart_of_face);

}  // namespace aplod
