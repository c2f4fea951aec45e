#include "verify/report_strips.h"

#include <algorithm>
#include <filesystem>

#include <glm/common.hpp>

#include "util/format.h"
#include "util/image_io.h"
#include "verify/image_metrics.h"

namespace aplod {

namespace {

// The 99th percentile of the covered pixels' mean channel value: what the strips map to
// near white (a mean would let a bright crescent on a dark object saturate).
double brightPercentile(const Image& image) {
  std::vector<float> values;
  for (size_t i = 0; i < image.pixelCount(); ++i)
    if (image.coverage[i] > 0) values.push_back((image.rgb[i].x + image.rgb[i].y + image.rgb[i].z) / 3);
  if (values.empty()) return 1;
  const size_t k = std::min(values.size() - 1, values.size() * 99 / 100);
  std::nth_element(values.begin(), values.begin() + static_cast<long>(k), values.end());
  return values[k];
}

// Tone mapping shared by a strip's panels: linear times the exposure, sRGB-encoded.
std::vector<float> toneMapped(const Image& image, double exposure) {
  std::vector<float> out(image.pixelCount() * 3);
  for (size_t i = 0; i < image.pixelCount(); ++i)
    for (int c = 0; c < 3; ++c) out[3 * i + c] = srgbEncode(static_cast<float>(image.rgb[i][c] * exposure));
  return out;
}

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

// Panels side by side with a 2-pixel dark gap.
Result<void> writeStrip(const std::string& path, int width, int height, const std::vector<std::vector<float>>& panels) {
  const int gap = 2, n = static_cast<int>(panels.size()), total = n * width + (n - 1) * gap;
  std::vector<float> rgb(static_cast<size_t>(total) * height * 3, 0.15f);
  for (int p = 0; p < n; ++p)
    for (int y = 0; y < height; ++y)
      for (int x = 0; x < width; ++x)
        for (int c = 0; c < 3; ++c)
          rgb[(static_cast<size_t>(y) * total + p * (width + gap) + x) * 3 + c] =
              panels[p][(static_cast<size_t>(y) * width + x) * 3 + c];
  return writePng(path, total, height, rgb);
}

}  // namespace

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
  auto written =
      writeStrip((std::filesystem::path(out_dir) / strip.file).string(), reference.width, reference.height, panels);
  if (!written) return written.error();
  return strip;
}

}  // namespace aplod
