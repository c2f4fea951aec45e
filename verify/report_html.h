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
  std::string file;       // relative to the page
  int magnification = 1;  // nearest-neighbour, in the file
  int lod = 0;            // the level drawn (0: the full mesh itself, at 1 ray per pixel)
};

// One level's panel (verify/report_panels.h writes its pictures).
struct LodPanel {
  int lod = 0;
  size_t triangles = 0;
  uint64_t mesh_bytes = 0, map_bytes = 0;  // on a GPU: AssetLod::meshGpuBytes, mapGpuBytes
  double used_above = 0, used_to = 0;      // drawn at projected sizes in (used_above, used_to] px
  int magnification = 1;                   // of its renders, nearest-neighbour
  struct Picture {
    std::string file, caption;  // file relative to the page
  };
  std::vector<Picture> pictures;  // the full mesh, the level, its wireframe, its atlas, its maps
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
                      const std::vector<ReportStrip>& strips, const std::vector<LodPanel>& panels = {});

// `text` with &, <, >, " escaped.
std::string htmlEscape(const std::string& text);

}  // namespace aplod
