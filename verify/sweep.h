// The distance sweep (DESIGN 7): for each projected size, view and light, a reference of
// the full mesh and, for each variant, a render of the LOD the manifest selects for that
// size, compared pixel by pixel. Writes DIR/sweep.csv, DIR/index.html and its PNG strips.
// References are cached in DIR/reference-cache (or --cache), keyed by everything they
// depend on, so a second sweep of a rebuilt asset renders only the LODs.
#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "asset/manifest.h"
#include "bake/ray_scene.h"
#include "prefilter/variants.h"
#include "util/progress.h"
#include "verify/lod_renderer.h"

namespace aplod {

struct SweepOptions {
  std::string asset;    // the asset folder
  std::string source;   // another full mesh than the asset's lods[0]; "" for that
  std::string texture;  // with `source`: a texture to use instead of the one it names
  std::vector<double> sizes = {1024, 512, 256, 128, 64, 32, 16, 8};
  std::vector<Angles> views = {{30, 60}, {150, 35}, {270, 12}};  // the last grazes
  std::vector<Angles> lights = {{60, 50}, {0, 12}};              // the last grazes
  std::vector<Variant> variants;                                 // empty: every variant
  int spp = 0;                                                   // reference samples per pixel; 0: adaptiveSpp
  int max_res = 512;
  std::string out = "aplod-sweep";
  std::string cache;   // "" : OUT/reference-cache
  bool images = true;  // write the strips and index.html
  ShadingOptions shading;
  MapFilter filter = MapFilter::Box;
  GltfTextureChoice gltf;                       // V6: the export's --texture-level and --anisotropy
  std::function<void(const std::string&)> log;  // one line per reference and per size
  ProgressFn progress;
};

// One sweep.csv row; the first 17 columns are those of the issue, in order.
struct SweepRow {
  double size_px = 0;
  Angles view, light;
  Variant variant = Variant::Coarse;
  int lod = 0;
  size_t triangles = 0, map_bytes = 0, interior_pixels = 0;
  double rel_rmse_interior = 0, rel_rmse_silhouette = 0, max_abs = 0, bias = 0, noise_floor = 0;
  double frame_ms = 0, ref_ms = 0;
  // Extra columns.
  int spp = 0;
  size_t silhouette_pixels = 0;
  bool reference_cached = false;
  // Pixels whose slope covariance had a negative eigenvalue beyond rounding (half-float
  // storage or filtering rounding) and was clamped to positive semi-definite.
  size_t clamped_covariances = 0;
};

struct SweepReport {
  std::vector<SweepRow> rows;
  size_t references = 0, cache_hits = 0;
  size_t clamped_covariances = 0;  // over every row; the log warns once when any clamp fired
  std::string csv, html;           // the paths written ("" for html without images)
};

// The columns of sweep.csv, in order.
const std::vector<std::string>& sweepColumns();

Result<SweepReport> runSweep(std::shared_ptr<EmbreeDevice> device, const SweepOptions& options);

}  // namespace aplod
