#include "verify/report_html.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>
#include <sstream>

#include "util/format.h"
#include "util/image_io.h"
#include "util/memory.h"
#include "verify/report_panels.h"

namespace aplod {

namespace {

std::string num(double v, const char* format = "%.3g") {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, format, std::isfinite(v) ? v : 0.0);
  return buffer;
}

const char* kColors[] = {"#7f7f7f", "#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2"};

std::string variantColor(Variant v) { return kColors[static_cast<int>(v) % 7 + 1]; }

// Per (variant, size) over the views and lights: the median error (one backlit or
// grazing pair, whose mean reference is small, would dominate a mean), the worst, and
// the means of the rest.
struct Cell {
  std::vector<double> errors, ratios, floors, converged, floors_converged;
  double error = 0, worst = 0, floor = 0, ms = 0, ref_ms = 0;
  // Medians: error / floor_rmse per row, floor_rmse, the converged errors (0 where not rendered).
  double ratio = 0, floor_rmse = 0, converged_rmse = 0, floor_converged_rmse = 0;
  int below = 0, count = 0, converged_rays = 0;
};

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// The rows summarized per variant and size.
struct SweepTable {
  std::map<std::pair<int, double>, Cell> cells;  // (variant, size)
  std::set<double, std::greater<>> sizes;
  std::set<int> variants;
  std::map<double, int> lod;  // the level drawn at each size
};

SweepTable summarize(const std::vector<SweepRow>& rows) {
  SweepTable t;
  for (const SweepRow& r : rows) {
    Cell& c = t.cells[{static_cast<int>(r.variant), r.size_px}];
    c.errors.push_back(r.rel_rmse_interior), c.floor += r.noise_floor, c.ms += r.frame_ms, c.ref_ms += r.ref_ms;
    c.below += r.rel_rmse_interior <= r.noise_floor ? 1 : 0;
    ++c.count;
    if (r.floor_rmse > 0) c.ratios.push_back(r.rel_rmse_interior / r.floor_rmse), c.floors.push_back(r.floor_rmse);
    if (r.converged_rays > 0) {
      c.converged.push_back(r.converged_rmse), c.floors_converged.push_back(r.floor_converged_rmse);
      c.converged_rays = std::max(c.converged_rays, r.converged_rays);
    }
    t.sizes.insert(r.size_px);
    t.variants.insert(static_cast<int>(r.variant));
    t.lod[r.size_px] = r.lod;
  }
  for (auto& [key, c] : t.cells) {
    c.error = median(c.errors);
    c.worst = *std::max_element(c.errors.begin(), c.errors.end());
    c.floor /= c.count, c.ms /= c.count, c.ref_ms /= c.count;
    c.ratio = median(c.ratios), c.floor_rmse = median(c.floors);
    c.converged_rmse = median(c.converged), c.floor_converged_rmse = median(c.floors_converged);
  }
  return t;
}

void writeHead(std::ostringstream& h, const AssetManifest& manifest, const std::string& asset) {
  h << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>aplod sweep: " << htmlEscape(asset)
    << "</title>\n"
    << "<style>body{font:14px/1.4 "
       "sans-serif;margin:24px;max-width:1400px;color:#222}table{border-collapse:collapse;margin:8px 0}"
       "td,th{border:1px solid #ccc;padding:3px 8px;text-align:right}th{background:#f3f3f3}td.l,th.l{text-align:left}"
       ".below{background:#e6f4e6}.full{color:#777}.plot text{font:11px sans-serif}.strip{overflow-x:auto;margin:12px "
       "0}"
       ".strip img,.panel img{image-rendering:pixelated;border:1px solid #ccc}.note{color:#2a6e2a}"
       ".panel figure{display:inline-block;vertical-align:top;margin:4px 8px 8px 0;max-width:530px}"
       ".panel figcaption,.strip figcaption{font-size:13px;color:#444}.mag{font-weight:bold}"
       ".verdicts li{margin:4px 0}</style></head><body>\n";
  h << "<h1>Distance sweep of " << htmlEscape(asset) << "</h1>\n";
  h << "<p>Full mesh: " << htmlEscape(manifest.source.path) << " (" << manifest.source.triangles
    << " triangles). Material: base colour (" << num(manifest.material.base_color.r) << ", "
    << num(manifest.material.base_color.g) << ", " << num(manifest.material.base_color.b) << "), roughness "
    << num(manifest.material.roughness) << ", metallic " << num(manifest.material.metallic)
    << ". Error: relative RMSE over the pixels both images cover fully; plots and the first table give the median over "
       "the "
       "views and lights, the second table the worst (sweep.csv has every row). The noise floor is the reference's own "
       "(two "
       "independent half-sample renders), its mean over the views and lights.</p>\n";
  h << "<p><b>How to read it.</b> Each size is how large the object appears on screen (its bounding sphere's "
       "diameter in pixels). At each size a renderer draws the level the manifest selects; this page compares that "
       "level, shaded each way aplod knows (the variants V0-V6), with the full mesh rendered with many rays per pixel "
       "(the reference: what the object should look like). The verdicts below say per size how close the level "
       "comes; the panels show each level, what it costs, and its maps as pictures.</p>\n";
}

// The levels: triangles, errors, switch sizes, atlases, maps and what was skipped.
void writeLevels(std::ostringstream& h, const AssetManifest& manifest) {
  h << "<h2 id=\"lods\">Levels</h2>\n<table class=\"lods\"><tr><th>LOD</th><th>triangles</th><th>error</th><th>used at "
       "px and below</th>"
       "<th>atlas</th><th class=\"l\">maps</th><th>bytes per texel</th><th class=\"l\">skipped</th></tr>\n";
  for (const AssetLod& l : manifest.lods) {
    h << "<tr><td>" << l.index << "</td><td>" << l.triangles << "</td><td>" << num(l.error) << "</td><td>"
      << (l.switch_size_px >= kExactSwitchSize ? std::string("any") : num(l.switch_size_px, "%.1f")) << "</td><td>"
      << (l.atlas ? std::to_string(l.atlas->width) + "x" + std::to_string(l.atlas->height) : std::string("-"))
      << "</td><td class=\"l\">";
    for (size_t i = 0; i < l.maps.size(); ++i) h << (i ? ", " : "") << htmlEscape(l.maps[i].name);
    if (l.maps.empty()) h << "none";
    h << "</td><td>" << l.bytesPerTexel() << "</td><td class=\"l\">";
    for (size_t i = 0; i < l.skipped.size(); ++i) {
      const SkippedMap& s = l.skipped[i];
      h << (i ? "<br>" : "") << htmlEscape(s.map) << ": " << htmlEscape(s.reason);
      if (s.measured && s.threshold) h << " (" << num(*s.measured) << " &lt; " << num(*s.threshold) << ")";
    }
    h << "</td></tr>\n";
  }
  h << "</table>\n";
}

// The bytes a GPU holds for level `lod`: its mesh and its maps (AssetLod).
uint64_t levelBytes(const AssetManifest& manifest, int lod) {
  const AssetLod& l = manifest.lods.at(static_cast<size_t>(lod));
  return l.meshGpuBytes() + l.mapGpuBytes();
}

// Error against size, against what a raster engine pays for the level drawn (its triangles;
// its mesh and map bytes), and against the sweep's CPU frame time: one series per variant.
void writePlots(std::ostringstream& h, SweepTable& t, const AssetManifest& manifest) {
  std::vector<PlotSeries> by_size, by_triangles, by_bytes, by_time;
  PlotSeries floor{"noise floor", "#000000", {}, true}, reference{"reference", "#000000", {}, false};
  for (int v : t.variants) {
    PlotSeries a{std::string(variantId(Variant(v))) + " " + std::string(variantName(Variant(v))),
                 variantColor(Variant(v)),
                 {},
                 false};
    PlotSeries triangles = a, bytes = a, time = a;
    for (double size : t.sizes) {
      const Cell& c = t.cells[{v, size}];
      const AssetLod& l = manifest.lods.at(static_cast<size_t>(t.lod[size]));
      a.points.emplace_back(size, c.error);
      triangles.points.emplace_back(double(l.triangles), c.error);
      bytes.points.emplace_back(double(levelBytes(manifest, t.lod[size])) / (1 << 20), c.error);
      time.points.emplace_back(c.ms, c.error);
    }
    by_size.push_back(a);
    by_triangles.push_back(triangles);
    by_bytes.push_back(bytes);
    by_time.push_back(time);
  }
  if (!t.variants.empty())
    for (double size : t.sizes) {
      const Cell& c = t.cells[{*t.variants.begin(), size}];
      floor.points.emplace_back(size, c.floor);
      reference.points.emplace_back(c.ref_ms, c.floor);
    }
  by_size.push_back(floor);
  by_time.push_back(reference);
  h << "<h2 id=\"error-size\">Error against size</h2>\n"
    << svgPlot(by_size, "projected diameter (px)", "relative RMSE") << "\n";
  h << "<h2 id=\"error-cost\">Error against what a raster engine pays</h2>\n<p>Each point is one size, at the "
       "triangles and the GPU bytes (vertex and index buffers, and every map with its MIP levels at its stored "
       "precision) of the level drawn there: the cost of the level in a game engine, not of this sweep.</p>\n"
    << svgPlot(by_triangles, "triangles of the level drawn", "relative RMSE") << "\n"
    << svgPlot(by_bytes, "GPU MiB of the level drawn (mesh + maps)", "relative RMSE") << "\n";
  h << "<h3 id=\"error-time\">Error against the sweep's CPU time</h3>\n<p>Each point is one size; the time is this "
       "sweep's CPU ray tracing of one frame (not what a raster engine pays); the reference's error is its noise "
       "floor.</p>\n"
    << svgPlot(by_time, "CPU frame time of the sweep (ms)", "relative RMSE") << "\n";
}

// The median and worst error tables, with the cells below the noise floor marked.
void writeErrorTables(std::ostringstream& h, SweepTable& t) {
  h << "<h2 id=\"table\">Relative RMSE (interior) per size: median over the views and lights</h2>\n<table "
       "class=\"errors\"><tr><th>size (px)</th><th class=\"l\">drawn</th>";
  for (int v : t.variants) h << "<th>" << variantId(Variant(v)) << " " << variantName(Variant(v)) << "</th>";
  h << "<th>noise floor</th></tr>\n";
  std::vector<std::string> notes;
  bool full_rows = false;
  for (double size : t.sizes) {
    const int lod = t.lod[size];
    full_rows = full_rows || lod == 0;
    h << "<tr" << (lod == 0 ? " class=\"full\"" : "") << "><td>" << num(size, "%g") << "</td><td class=\"l\">"
      << (lod == 0 ? std::string("full mesh") : "LOD " + std::to_string(lod)) << "</td>";
    double f = 0;
    for (int v : t.variants) {
      const Cell& c = t.cells[{v, size}];
      f = c.floor;
      h << "<td" << (c.below == c.count ? " class=\"below\"" : "") << ">" << num(c.error, "%.4f") << "</td>";
      if (c.below > 0)
        notes.push_back(std::string(variantId(Variant(v))) + " at " + num(size, "%g") +
                        " px: below the noise floor in " + std::to_string(c.below) + " of " + std::to_string(c.count) +
                        " views and lights");
    }
    h << "<td>" << num(f, "%.4f") << "</td></tr>\n";
  }
  h << "</table>\n";
  if (full_rows)
    h << "<p class=\"full\">Rows drawn by the <b>full mesh</b>: no LOD is used at these sizes. They compare the full "
         "mesh at one ray per pixel with its own supersampled reference: the aliasing of the full mesh itself, the "
         "baseline every renderer has at that size, not an LOD result (every variant shades the full mesh "
         "alike).</p>\n";
  h << "<h3 id=\"worst\">Worst over the views and lights</h3>\n<table class=\"errors\"><tr><th>size (px)</th>";
  for (int v : t.variants) h << "<th>" << variantId(Variant(v)) << "</th>";
  h << "</tr>\n";
  for (double size : t.sizes) {
    h << "<tr><td>" << num(size, "%g") << "</td>";
    for (int v : t.variants) h << "<td>" << num(t.cells[{v, size}].worst, "%.4f") << "</td>";
    h << "</tr>\n";
  }
  h << "</table>\n";
  if (!notes.empty()) {
    h << "<ul class=\"notes\">";
    for (const std::string& n : notes)
      h << "<li class=\"note\">" << htmlEscape(n) << ": the difference cannot be told from the reference's noise</li>";
    h << "</ul>\n";
  }
}

// A table with a row per size and a column per variant, `cell(variant, size)`, then a last
// column `last_name` of `last(size)`.
template <class CellFn, class LastFn>
void sizeTable(std::ostringstream& h, const SweepTable& t, const char* last_name, CellFn&& cell, LastFn&& last) {
  h << "<table class=\"errors\"><tr><th>size (px)</th>";
  for (int v : t.variants) h << "<th>" << variantId(Variant(v)) << " " << variantName(Variant(v)) << "</th>";
  h << "<th>" << last_name << "</th></tr>\n";
  for (double size : t.sizes) {
    h << "<tr><td>" << num(size, "%g") << "</td>";
    for (int v : t.variants) h << "<td>" << cell(v, size) << "</td>";
    h << "<td>" << last(size) << "</td></tr>\n";
  }
  h << "</table>\n";
}

// Each variant against the floor, the best a pre-filtered LOD of this geometry could do at
// 1 ray per pixel (sweep.h, floor_rmse): the median of error / floor per size, with the
// floor itself; then the same at n x n rays per pixel; then in words, per size.
void writeFloorTables(std::ostringstream& h, SweepTable& t) {
  if (t.variants.empty() || t.cells[{*t.variants.begin(), *t.sizes.begin()}].ratios.empty()) return;
  h << "<h2 id=\"floor\">Against the floor</h2>\n<p>The floor is the same LOD pixels (the same primary rays and "
       "shadow rays) shaded by exact pre-filtering: the pixel's footprint projected onto the full mesh as the bake "
       "projects it, shaded with the base material and averaged. It is the best any pre-filtered LOD of this "
       "geometry could score at one ray per pixel. Each cell: the median over the views and lights of the variant's "
       "error divided by the floor's (1.0x: as good as pre-filtering can be).</p>\n";
  const int first_variant = *t.variants.begin();
  sizeTable(
      h, t, "floor",
      [&](int v, double size) {
        return num(t.cells[{v, size}].ratio, "%.2f") + "x";
      },
      [&](double size) {
        return num(t.cells[{first_variant, size}].floor_rmse, "%.4f");
      });
  const Cell& first = t.cells[{first_variant, *t.sizes.begin()}];
  if (first.converged_rays > 0) {
    h << "<h3 id=\"converged\">Converged: up to " << first.converged_rays
      << " rays per pixel, each filtering over its own part of the pixel</h3>\n<p>The appearance error without "
         "one-ray aliasing (median relative RMSE; sweep.csv's converged_rays gives each row's count).</p>\n";
    sizeTable(
        h, t, "floor",
        [&](int v, double size) {
          return num(t.cells[{v, size}].converged_rmse, "%.4f");
        },
        [&](double size) {
          return num(t.cells[{first_variant, size}].floor_converged_rmse, "%.4f");
        });
  }
}

// What the figures mean, per size, in plain words: the level drawn and what it costs, how
// close the best variant comes to the best a pre-filtered LOD could do (the floor, where the
// sweep measured it) and how the plain normal map (V1) compares.
void writeVerdicts(std::ostringstream& h, SweepTable& t, const AssetManifest& manifest) {
  if (t.variants.empty()) return;
  const bool floors = !t.cells[{*t.variants.begin(), *t.sizes.begin()}].ratios.empty();
  const int v1 = static_cast<int>(Variant::NormalMap);
  h << "<h2 id=\"verdicts\">Verdicts</h2>\n<ul class=\"verdicts\">";
  for (double size : t.sizes) {
    const int lod = t.lod[size];
    const AssetLod& l = manifest.lods.at(static_cast<size_t>(lod));
    int best = *t.variants.begin();
    for (int v : t.variants)  // of equal ones the later variant (V5 over V3: the one aplod ships)
      if ((floors ? t.cells[{v, size}].ratio : t.cells[{v, size}].error) <=
          (floors ? t.cells[{best, size}].ratio : t.cells[{best, size}].error))
        best = v;
    const Cell& b = t.cells[{best, size}];
    const std::string name = std::string(variantId(Variant(best))) + " " + std::string(variantName(Variant(best)));
    h << "<li>At <b>" << num(size, "%g") << " px</b> ";
    if (lod == 0) {
      h << "no LOD is used: the full mesh is drawn (" << withCommas(l.triangles)
        << " triangles). Its error at one ray per pixel, " << num(b.error, "%.3f")
        << ", is the aliasing of the full mesh itself, the baseline every renderer has at this "
           "size, not a loss of any LOD's.</li>";
      continue;
    }
    h << "LOD " << lod << " is drawn (" << withCommas(l.triangles) << " triangles, "
      << htmlEscape(num(double(levelBytes(manifest, lod)) / (1 << 20), "%.2f")) << " MiB with its maps). ";
    if (floors) {
      const char* words = b.ratio < 1       ? "as good as pre-filtering gets here (below 1x: the floor's own one-ray "
                                              "noise is larger than the difference)"
                          : b.ratio <= 1.25 ? "as good as pre-filtering gets here"
                          : b.ratio <= 2    ? "close to the best a pre-filtered LOD could do"
                                            : "well above the best a pre-filtered LOD could do: a finer level or "
                                              "finer maps (a smaller --pixel-error) would show";
      h << name << " is within " << num(b.ratio, "%.2f") << "x of the best a pre-filtered LOD could do (error "
        << num(b.error, "%.3f") << " against the floor's " << num(b.floor_rmse, "%.3f") << "): " << words << ".";
      if (t.variants.count(v1) && best != v1)
        h << " The plain normal map (V1) is " << num(t.cells[{v1, size}].ratio, "%.2f") << "x the floor.";
    } else {
      h << name << " comes closest, error " << num(b.error, "%.3f") << ".";
      if (t.variants.count(v1) && best != v1 && b.error > 0)
        h << " The plain normal map (V1) is " << num(t.cells[{v1, size}].error / b.error, "%.2f") << "x that.";
    }
    h << "</li>";
  }
  h << "</ul>\n";
}

// The heat maps' colour scale, as a labelled bar.
std::string heatLegend() {
  std::ostringstream s;
  const int width = 300, height = 14;
  s << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << width + 60 << "\" height=\"" << height + 20
    << "\" class=\"plot\"><defs><linearGradient id=\"heat\">";
  for (int i = 0; i <= 10; ++i) {
    const glm::vec3 c = heatColor(i / 10.0);
    char colour[16];
    std::snprintf(colour, sizeof colour, "#%02x%02x%02x", int(std::lround(255 * std::clamp(c.r, 0.0f, 1.0f))),
                  int(std::lround(255 * std::clamp(c.g, 0.0f, 1.0f))),
                  int(std::lround(255 * std::clamp(c.b, 0.0f, 1.0f))));
    s << "<stop offset=\"" << i * 10 << "%\" stop-color=\"" << colour << "\"/>";
  }
  s << "</linearGradient></defs><rect x=\"10\" y=\"0\" width=\"" << width << "\" height=\"" << height
    << "\" fill=\"url(#heat)\" stroke=\"#999\"/>";
  for (int i = 0; i <= 4; ++i)
    s << "<text x=\"" << 10 + width * i / 4 << "\" y=\"" << height + 14 << "\" text-anchor=\"middle\">"
      << num(12.5 * i, "%g") << "%</text>";
  s << "</svg>";
  return s.str();
}

void writeStrips(std::ostringstream& h, const std::vector<ReportStrip>& strips) {
  h << "<h2 id=\"strips\">Images</h2>\n<p>Each strip: the reference | then, per variant shown, the level | its "
       "difference from the reference. The reference and the levels share one exposure per strip; each strip is "
       "magnified with nearest-neighbour (the factor is in its caption) so that its pixels show. Differences: "
       "|level - reference| as a share of the mean reference, on this scale:</p>\n"
    << heatLegend() << "\n";
  for (const ReportStrip& s : strips) {
    h << "<figure class=\"strip\"><img src=\"" << htmlEscape(s.file) << "\" alt=\"strip\"><figcaption><span "
      << "class=\"mag\">&times;" << s.magnification << "</span> " << num(s.size_px, "%g") << " px, view "
      << num(s.view.azimuth, "%g") << ":" << num(s.view.elevation, "%g") << ", light " << num(s.light.azimuth, "%g")
      << ":" << num(s.light.elevation, "%g") << ": reference";
    for (Variant v : s.variants) h << " | " << variantId(v) << " | difference";
    if (s.lod == 0)
      h << ". <span class=\"full\">The full mesh is drawn at this size (no LOD): these panels show its own "
           "one-ray aliasing, the baseline every renderer has here, not an LOD result.</span>";
    else
      h << ". LOD " << s.lod << " drawn.";
    h << "</figcaption></figure>\n";
  }
}

// A panel per level: its pictures, triangles, bytes and the sizes at which it is drawn.
void writePanels(std::ostringstream& h, const std::vector<LodPanel>& panels) {
  if (panels.empty()) return;
  h << "<h2 id=\"panels\">The levels side by side</h2>\n<p>Each level seen from the first view under the first "
       "light at "
    << num(kPanelSizePx, "%g")
    << " px, magnified with nearest-neighbour, beside the full mesh; "
       "its wireframe, its atlas and its maps as pictures.</p>\n";
  for (const LodPanel& p : panels) {
    h << "<section class=\"panel\" id=\"lod-" << p.lod << "\"><h3>"
      << (p.lod == 0 ? "LOD 0, the full mesh" : "LOD " + std::to_string(p.lod)) << ": " << withCommas(p.triangles)
      << " triangles, mesh " << memoryText(p.mesh_bytes) << ", "
      << (p.map_bytes > 0 ? "maps " + memoryText(p.map_bytes) : std::string("no maps")) << " (on a GPU); drawn ";
    if (p.used_to >= kExactSwitchSize)
      h << "above " << num(p.used_above, "%.1f") << " px";
    else if (p.used_above > 0)
      h << "from " << num(p.used_above, "%.1f") << " to " << num(p.used_to, "%.1f") << " px";
    else
      h << "at " << num(p.used_to, "%.1f") << " px and below";
    h << "</h3>\n";
    for (const LodPanel::Picture& picture : p.pictures)
      h << "<figure><img src=\"" << htmlEscape(picture.file) << "\" alt=\"" << htmlEscape(picture.caption)
        << "\"><figcaption>" << htmlEscape(picture.caption) << "</figcaption></figure>";
    h << "\n</section>\n";
  }
}

}  // namespace

std::string htmlEscape(const std::string& text) {
  std::string out;
  for (char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string svgPlot(const std::vector<PlotSeries>& series, const std::string& x_label, const std::string& y_label) {
  const double W = 600, H = 340, left = 64, right = 190, top = 14, bottom = 44;
  double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
  for (const PlotSeries& s : series)
    for (const auto& [x, y] : s.points)
      if (x > 0 && y > 0 && std::isfinite(x) && std::isfinite(y)) {
        x0 = std::min(x0, std::log10(x)), x1 = std::max(x1, std::log10(x));
        y0 = std::min(y0, std::log10(y)), y1 = std::max(y1, std::log10(y));
      }
  std::ostringstream s;
  s << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << W << "\" height=\"" << H << "\" viewBox=\"0 0 " << W
    << ' ' << H << "\" class=\"plot\">";
  if (x0 > x1) {
    s << "<text x=\"20\" y=\"40\">no data</text></svg>";
    return s.str();
  }
  x0 = std::floor(x0 * 2) / 2, x1 = std::max(x0 + 0.5, std::ceil(x1 * 2) / 2);
  y0 = std::floor(y0), y1 = std::max(y0 + 1, std::ceil(y1));
  auto px = [&](double x) { return left + (std::log10(x) - x0) / (x1 - x0) * (W - left - right); };
  auto py = [&](double y) { return H - bottom - (std::log10(y) - y0) / (y1 - y0) * (H - top - bottom); };
  s << "<rect x=\"" << left << "\" y=\"" << top << "\" width=\"" << W - left - right << "\" height=\""
    << H - top - bottom << "\" fill=\"none\" stroke=\"#999\"/>";
  for (double e = std::ceil(x0); e <= x1 + 1e-9; e += 1) {
    const double x = px(std::pow(10, e));
    s << "<line x1=\"" << x << "\" y1=\"" << top << "\" x2=\"" << x << "\" y2=\"" << H - bottom
      << "\" stroke=\"#ddd\"/>"
      << "<text x=\"" << x << "\" y=\"" << H - bottom + 16 << "\" text-anchor=\"middle\">" << num(std::pow(10, e), "%g")
      << "</text>";
  }
  for (double e = y0; e <= y1 + 1e-9; e += 1) {
    const double y = py(std::pow(10, e));
    s << "<line x1=\"" << left << "\" y1=\"" << y << "\" x2=\"" << W - right << "\" y2=\"" << y
      << "\" stroke=\"#ddd\"/>"
      << "<text x=\"" << left - 6 << "\" y=\"" << y + 4 << "\" text-anchor=\"end\">" << num(std::pow(10, e), "%g")
      << "</text>";
  }
  s << "<text x=\"" << (left + W - right) / 2 << "\" y=\"" << H - 8 << "\" text-anchor=\"middle\">"
    << htmlEscape(x_label) << "</text>"
    << "<text transform=\"translate(14," << (top + H - bottom) / 2 << ") rotate(-90)\" text-anchor=\"middle\">"
    << htmlEscape(y_label) << "</text>";
  int legend = 0;
  for (const PlotSeries& series_i : series) {
    std::vector<std::pair<double, double>> pts;
    for (const auto& p : series_i.points)
      if (p.first > 0 && p.second > 0 && std::isfinite(p.first) && std::isfinite(p.second)) pts.push_back(p);
    if (pts.empty()) continue;
    std::sort(pts.begin(), pts.end());
    s << "<polyline fill=\"none\" stroke=\"" << series_i.color << "\" stroke-width=\"2\""
      << (series_i.dashed ? " stroke-dasharray=\"5,4\"" : "") << " points=\"";
    for (const auto& [x, y] : pts) s << num(px(x), "%.1f") << ',' << num(py(y), "%.1f") << ' ';
    s << "\"/>";
    for (const auto& [x, y] : pts)
      s << "<circle cx=\"" << num(px(x), "%.1f") << "\" cy=\"" << num(py(y), "%.1f") << "\" r=\"3\" fill=\""
        << series_i.color << "\"/>";
    const double ly = top + 14 + 18 * legend++;
    s << "<line x1=\"" << W - right + 10 << "\" y1=\"" << ly - 4 << "\" x2=\"" << W - right + 30 << "\" y2=\"" << ly - 4
      << "\" stroke=\"" << series_i.color << "\" stroke-width=\"2\""
      << (series_i.dashed ? " stroke-dasharray=\"5,4\"" : "") << "/>"
      << "<text x=\"" << W - right + 36 << "\" y=\"" << ly << "\">" << htmlEscape(series_i.name) << "</text>";
  }
  s << "</svg>";
  return s.str();
}

std::string sweepHtml(const AssetManifest& manifest, const std::string& asset, const std::vector<SweepRow>& rows,
                      const std::vector<ReportStrip>& strips, const std::vector<LodPanel>& panels) {
  SweepTable table = summarize(rows);
  std::ostringstream h;
  writeHead(h, manifest, asset);
  writeLevels(h, manifest);
  writePlots(h, table, manifest);
  writeErrorTables(h, table);
  writeFloorTables(h, table);
  writeVerdicts(h, table, manifest);
  writePanels(h, panels);
  writeStrips(h, strips);
  h << "</body></html>\n";
  return h.str();
}

}  // namespace aplod
