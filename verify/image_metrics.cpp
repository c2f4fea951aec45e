#include "verify/image_metrics.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include <glm/vec3.hpp>

#include "prefilter/color.h"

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

double referenceExposure(const Image& reference) {
  std::vector<float> peaks;
  for (size_t i = 0; i < reference.pixelCount(); ++i)
    if (reference.coverage[i] >= kFullCoverage)
      peaks.push_back(std::max({reference.rgb[i].r, reference.rgb[i].g, reference.rgb[i].b}));
  if (peaks.empty()) return 1;
  const size_t k = std::min(peaks.size() - 1, static_cast<size_t>(0.99 * double(peaks.size())));
  std::nth_element(peaks.begin(), peaks.begin() + static_cast<std::ptrdiff_t>(k), peaks.end());
  const double p99 = peaks[k];
  return p99 > 0 && std::isfinite(p99) ? 1 / p99 : 1.0;
}

double toneMappedRmse(const Image& reference, const Image& test, double exposure) {
  double sq = 0, ref = 0;
  size_t pixels = 0;
  const size_t n = std::min(reference.pixelCount(), test.pixelCount());
  auto display = [&](float x) { return double(linearToSrgb(std::clamp(float(exposure * x), 0.0f, 1.0f))); };
  for (size_t i = 0; i < n; ++i) {
    if (reference.coverage[i] < kFullCoverage || test.coverage[i] < kFullCoverage) continue;
    ++pixels;
    for (int c = 0; c < 3; ++c) {
      const double a = display(reference.rgb[i][c]), b = display(test.rgb[i][c]);
      sq += (b - a) * (b - a);
      ref += a;
    }
  }
  if (pixels == 0 || ref <= 0) return 0;
  const double values = 3.0 * pixels;
  return std::sqrt(sq / values) / (ref / values);
}

Image downsample(const Image& image, int n) {
  const int w = image.width / n, h = image.height / n;
  Image out(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      glm::dvec3 rgb(0.0);
      double coverage = 0, weight = 0;
      for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
          const size_t k = static_cast<size_t>(y * n + j) * image.width + (x * n + i);
          const double wk = image.coverage[k];
          rgb += wk * glm::dvec3(image.rgb[k]);
          weight += wk;
          coverage += image.coverage[k];
        }
      const size_t o = static_cast<size_t>(y) * w + x;
      out.coverage[o] = static_cast<float>(coverage / (n * n));
      out.rgb[o] = weight > 0 ? glm::vec3(rgb / weight) : glm::vec3(0.0f);
    }
  return out;
}

double noiseFloor(const Image& half_a, const Image& half_b) {
  return compareImages(half_a, half_b).rel_rmse_interior / std::sqrt(2.0);
}

}  // namespace aplod
