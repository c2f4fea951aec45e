// The sweep's report: one self-contained HTML page (inline SVG plots, inline CSS, no
// script, no network), with the PNG strips beside it in images/.
#pragma once

#include <string>
#include <vector>

#include "asset/manifest.h"
#include "verify/sweep.h"

namespace aplod {

// One strip: reference | (LOD | difference) per listed variant, for one size, view, light.
struct ReportStrip {
  double size_px = 0;
  Angles view, light;
  std::vector<Variant> variants;
  std::string file;  // relative to the page
};

// A series of an SVG plot.
struct PlotSeries {
  std::string name, color;
  std::vector<std::pair<double, double>> points;  // (x, y), both > 0 (log axes); others are dropped
  bool dashed = false;
};
// A log-log plot as an inline <svg> element.
std::string svgPlot(const std::vector<PlotSeries>& series, const std::string& x_label, const std::string& y_label);

std::string sweepHtml(const AssetManifest& manifest, const std::string& asset, const std::vector<SweepRow>& rows,
                      const std::vector<ReportStrip>& strips);

// `text` with &, <, >, " escaped.
std::string htmlEscape(const std::string& text);

}  // namespace aplod
