// When each LOD is used (DESIGN 5): level i replaces the full mesh at and below the
// projected size at which its geometric error e_i spans tau pixels (--pixel-error), and a
// renderer draws the coarsest level whose switch size is at least the object's projected
// diameter. Sizes are the bounding sphere's projected diameter in pixels, as the sweep's
// camera (asset/camera.h) defines it.
#pragma once

#include "mesh/mesh.h"

namespace aplod {

struct AssetManifest;

// The size, in pixels, of the object's projected bounding-sphere diameter at and below
// which a level with geometric error `error` projects it to at most tau pixels:
// error * D / (2 R) <= tau  <=>  D <= 2 R tau / error. 1e9 for an exact level (error 0).
inline constexpr double kExactSwitchSize = 1e9;
double switchSize(double error, const BoundingSphere& sphere, double pixel_error);

// The LOD a renderer uses for an object `size_px` across: the coarsest whose switch size is
// at least size_px (lods[0], the full mesh, when none is).
int selectLod(const AssetManifest& manifest, double size_px);

}  // namespace aplod
