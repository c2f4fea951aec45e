#include "verify/image_metrics.h"

#include <algorithm>
#include <cmath>

namespace aplod {

ImageMetrics compareImages(const Image& reference, const Image& test) {
  ImageMetrics m;
  double sq_interior = 0, sq_silhouette = 0, ref_interior = 0, ref_silhouette = 0, signed_sum = 0;
  const size_t n = std::min(reference.pixelCount(), test.pixelCount());
  for (size_t i = 0; i < n; ++i) {
    const float ca = reference.coverage[i], cb = test.coverage[i];
    if (ca <= 0 && cb <= 0) continue;
    const bool interior = ca >= kFullCoverage && cb >= kFullCoverage;
    double sq = 0, ref = 0, diff_sum = 0;
    for (int c = 0; c < 3; ++c) {
      const double d = double(test.rgb[i][c]) - reference.rgb[i][c];
      sq += d * d;
      ref += reference.rgb[i][c];
      diff_sum += d;
      m.max_abs = std::max(m.max_abs, std::abs(d));
    }
    if (interior) {
      ++m.interior_pixels;
      sq_interior += sq;
      ref_interior += ref;
      signed_sum += diff_sum;
    } else {
      ++m.silhouette_pixels;
      sq_silhouette += sq;
      ref_silhouette += ref;
    }
  }
  auto relative = [](double sq, double ref, size_t pixels) {
    if (pixels == 0 || ref <= 0) return 0.0;
    const double values = 3.0 * pixels;
    return std::sqrt(sq / values) / (ref / values);
  };
  m.rel_rmse_interior = relative(sq_interior, ref_interior, m.interior_pixels);
  m.rel_rmse_silhouette = relative(sq_silhouette, ref_silhouette, m.silhouette_pixels);
  if (m.interior_pixels) {
    m.mean_reference = ref_interior / (3.0 * m.interior_pixels);
    m.bias = signed_sum / (3.0 * m.interior_pixels);
  }
  return m;
}

double noiseFloor(const Image& half_a, const Image& half_b) {
  return compareImages(half_a, half_b).rel_rmse_interior / std::sqrt(2.0);
}

}  // namespace aplod
