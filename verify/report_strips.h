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

// Writes the strip into out_dir/images/ and returns its entry for the page; the differences
// are heat maps of |LOD - reference| relative to the mean reference, white at 50%.
Result<ReportStrip> writeReportStrip(const std::string& out_dir, double size_px, const Angles& view,
                                     const Angles& light, const Image& reference,
                                     const std::vector<std::pair<Variant, Image>>& variants);

}  // namespace aplod
