// Which maps may be stored in half floats. Measured by tests/prefilter/variants_test.cpp
// (VariantsStorage.HalfPrecisionErrorPerMap): the worst relative change of the shading
// over the oracle direction grid when one map alone is stored in half floats, on glossy
// and near-mirror patches, with the coarse surface axis-aligned and tilted by 40 degrees.
//
//   map              worst change   stored as
//   normal_moments   2.1e-1         float: E[n n^T] - E[n] E[n]^T cancels. World-frame
//                                   normals of a tilted texel put O(1) values in every
//                                   entry, and half's 2^-11 relative rounding of them is
//                                   the size of a near-mirror lobe's alpha^2 (the 21% is a
//                                   40-degree tilted patch of 2-degree bumps, roughness 0.03;
//                                   axis-aligned, the same patch changes by 1.6e-4)
//   color            9.4e-5         half
//   color_normal     9.8e-4         float: within the tolerance, but not within half of
//                                   it (tilted near-mirror patch again)
//   horizon          2.5e-2         float: sigma^2 = E[t^2] - E[t]^2 cancels the same way
//
// Half is chosen only where the worst change is at most half of kHalfTolerance, so that
// the decision does not flip on a slightly different surface. The test fails if a
// decision here disagrees with its measurements.
#pragma once

#include "prefilter/texel_moments.h"

namespace aplod {

// The largest shading change half storage may cause: 0.1%, well below the noise floor of
// a reference render (the sweep's references reach 0.5% at best).
inline constexpr double kHalfTolerance = 1e-3;

inline bool storedAsHalf(MapKind kind) { return kind == MapKind::Color; }

}  // namespace aplod
