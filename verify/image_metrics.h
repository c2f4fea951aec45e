// Error between a reference render and an LOD render of the same view (DESIGN section 7):
// the figures of every sweep.csv row.
#pragma once

#include <cstddef>
#include <vector>

#include "util/image.h"

namespace aplod {

// A pixel is interior when both images cover it fully, silhouette when either covers it
// at all but it is not interior.
inline constexpr float kFullCoverage = 1.0f - 1e-6f;

struct ImageMetrics {
  size_t interior_pixels = 0;
  size_t silhouette_pixels = 0;
  double mean_reference = 0;       // mean reference value over interior pixels and channels
  double rel_rmse_interior = 0;    // RMSE / mean reference value, over interior pixels and channels
  double rel_rmse_silhouette = 0;  // the same over silhouette pixels
  double max_abs = 0;              // largest |test - reference| over every covered pixel and channel
  double bias = 0;                 // mean of (test - reference) over interior pixels and channels
};

// Both images must have the same size. A region with no pixels, or whose reference mean
// is 0, gets a relative RMSE of 0 (and its pixel count says so): never NaN.
ImageMetrics compareImages(const Image& reference, const Image& test);

// The exposure a view is judged at once tone-mapped: 1 over the 99th percentile of the
// reference's largest channel over its fully covered pixels (1 where it has none or that
// is 0), so that a few bright pixels (a back-lit rim) do not set the scale.
double referenceExposure(const Image& reference);

// The relative RMSE over interior pixels (as compareImages counts them) of the displayed
// values, sRGB(clamp(exposure x value, 0, 1)) per channel, over the reference's mean
// displayed value: an error as a viewer sees it, where a rim 10x brighter than the rest
// weighs no more than a white pixel. 0 without interior pixels.
double toneMappedRmse(const Image& reference, const Image& test, double exposure);

// The image averaged over n x n blocks of pixels (rgb weighted by coverage, coverage the
// block's mean): a render at n x n rays per pixel brought back to its window.
Image downsample(const Image& image, int n);

// The noise floor of a Monte Carlo reference from two renders with independent halves of
// its samples: the relative RMSE between them over pixels both cover fully, divided by
// sqrt 2, which is the relative RMSE of one half-sample render against the true image.
// (The full render, averaging both, is sqrt 2 better still: the floor is conservative.)
double noiseFloor(const Image& half_a, const Image& half_b);

}  // namespace aplod
