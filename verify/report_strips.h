// The report's image strips: per size, view and light, the reference | (the LOD | its
// difference) per variant, tone mapped together (one exposure for the strip), written as an
// 8-bit sRGB PNG beside the page.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "util/image.h"
#include "verify/report_html.h"

namespace aplod {

// The 99th percentile of the covered pixels' mean channel value: what the report's pictures
// map to near white (a mean would let a bright crescent on a dark object saturate).
double brightPercentile(const Image& image);
// Linear times `exposure`, sRGB-encoded: 3 floats a pixel.
std::vector<float> toneMapped(const Image& image, double exposure);
// `rgb` (width x height, 3 floats a pixel) magnified `factor` times with nearest-neighbour.
std::vector<float> magnified(const std::vector<float>& rgb, int width, int height, int factor);
// The magnification the report gives a picture `height` pixels tall: the least whole factor
// that makes it at least kMagnifiedHeight tall (1 for a picture already that tall).
inline constexpr int kMagnifiedHeight = 256;
int magnificationFor(int height);

// Writes the strip into out_dir/images/ and returns its entry for the page; the differences
// are heat maps of |LOD - reference| relative to the mean reference, white at 50%. The strip
// is magnified by magnificationFor(its height) (ReportStrip::magnification).
Result<ReportStrip> writeReportStrip(const std::string& out_dir, double size_px, const Angles& view,
                                     const Angles& light, const Image& reference,
                                     const std::vector<std::pair<Variant, Image>>& variants);

}  // namespace aplod
