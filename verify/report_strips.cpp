#include "verify/report_strips.h"

#include <algorithm>
#include <filesystem>

#include <glm/common.hpp>

#include "util/format.h"
#include "util/image_io.h"
#include "verify/image_metrics.h"

namespace aplod {

namespace {

// |test - reference| (mean over channels) relative to the mean reference, as a heat map
// whose top (white) is 50%.
std::vector<float> heatMap(const Image& reference, const Image& test, double mean_reference) {
  std::vector<float> out(reference.pixelCount() * 3);
  for (size_t i = 0; i < reference.pixelCount(); ++i) {
    const glm::vec3 d = glm::abs(test.rgb[i] - reference.rgb[i]);
    const glm::vec3 h = heatColor((d.x + d.y + d.z) / 3 / std::max(mean_reference, 1e-30) / 0.5);
    for (int c = 0; c < 3; ++c) out[3 * i + c] = h[c];
  }
  return out;
}

// Panels side by side with a 2-pixel dark gap (after magnification), each magnified
// `factor` times.
Result<void> writeStrip(const std::string& path, int width, int height, const std::vector<std::vector<float>>& panels,
                        int factor) {
  const int w = width * factor, h = height * factor;
  const int gap = 2, n = static_cast<int>(panels.size()), total = n * w + (n - 1) * gap;
  std::vector<float> rgb(static_cast<size_t>(total) * h * 3, 0.15f);
  for (int p = 0; p < n; ++p) {
    const std::vector<float> big = magnified(panels[p], width, height, factor);
    for (int y = 0; y < h; ++y)
      std::copy_n(big.begin() + static_cast<long>(static_cast<size_t>(y) * w * 3), static_cast<size_t>(w) * 3,
                  rgb.begin() + static_cast<long>((static_cast<size_t>(y) * total + p * (w + gap)) * 3));
  }
  return writePng(path, total, h, rgb);
}

}  // namespace

double brightPercentile(const Image& image) {
  std::vector<float> values;
  for (size_t i = 0; i < image.pixelCount(); ++i)
    if (image.coverage[i] > 0) values.push_back((image.rgb[i].x + image.rgb[i].y + image.rgb[i].z) / 3);
  if (values.empty()) return 1;
  const size_t k = std::min(values.size() - 1, values.size() * 99 / 100);
  std::nth_element(values.begin(), values.begin() + static_cast<long>(k), values.end());
  return values[k];
}

std::vector<float> toneMapped(const Image& image, double exposure) {
  std::vector<float> out(image.pixelCount() * 3);
  for (size_t i = 0; i < image.pixelCount(); ++i)
    for (int c = 0; c < 3; ++c) out[3 * i + c] = srgbEncode(static_cast<float>(image.rgb[i][c] * exposure));
  return out;
}

std::vector<float> magnified(const std::vector<float>& rgb, int width, int height, int factor) {
  if (factor <= 1) return rgb;
  const size_t w = static_cast<size_t>(width) * factor;
  std::vector<float> out(w * static_cast<size_t>(height) * factor * 3);
  for (size_t y = 0; y < static_cast<size_t>(height) * factor; ++y)
    for (size_t x = 0; x < w; ++x)
      std::copy_n(rgb.begin() + static_cast<long>(((y / factor) * width + x / factor) * 3), 3,
                  out.begin() + static_cast<long>((y * w + x) * 3));
  return out;
}

int magnificationFor(int height) {
  return height >= kMagnifiedHeight ? 1 : (kMagnifiedHeight + height - 1) / std::max(height, 1);
}

Result<ReportStrip> writeReportStrip(const std::string& out_dir, double size_px, const Angles& view,
                                     const Angles& light, const Image& reference,
                                     const std::vector<std::pair<Variant, Image>>& variants) {
  const ImageMetrics self = compareImages(reference, reference);
  const double exposure = 0.85 / std::max(brightPercentile(reference), 1e-30);
  std::vector<std::vector<float>> panels = {toneMapped(reference, exposure)};
  ReportStrip strip;
  strip.size_px = size_px;
  strip.view = view;
  strip.light = light;
  for (const auto& [variant, image] : variants) {
    panels.push_back(toneMapped(image, exposure));
    panels.push_back(heatMap(reference, image, self.mean_reference));
    strip.variants.push_back(variant);
  }
  strip.file = "images/strip-" + floatText(size_px) + "-v" + floatText(view.azimuth) + "_" + floatText(view.elevation) +
               "-l" + floatText(light.azimuth) + "_" + floatText(light.elevation) + ".png";
  strip.magnification = magnificationFor(reference.height);
  auto written = writeStrip((std::filesystem::path(out_dir) / strip.file).string(), reference.width, reference.height,
                            panels, strip.magnification);
  if (!written) return written.error();
  return strip;
}

}  // namespace aplod
