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

#include "asset/asset_folder.h"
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
  uint64_t max_memory = 0;  // the asset's and --source's textures are held to it (bytes; 0: no limit)
  std::string out = "aplod-sweep";
  std::string cache;   // "" : OUT/reference-cache
  bool images = true;  // write the strips and index.html
  ShadingOptions shading;
  MapFilter filter = MapFilter::Box;
  GltfTextureChoice gltf;  // V6: the export's --texture-level, --anisotropy and --ktx2
  // The floor's footprint samples per pixel: n x n (LodScene::renderFloor), fewer where the
  // window would take more than kFloorSampleBudget samples.
  int floor_samples = 16;
  int converged = 8;  // the converged columns' rays per pixel: n x n; 0: not rendered
  // The LOD's cast shadow at 1 ray per pixel, the floor's too: `shadow_samples` x
  // `shadow_samples` sub-pixel shadow rays (LodScene::ShadowOptions; 1: binary). Converged
  // renders take one per sub-pixel, as their sub-pixels filter it.
  int shadow_samples = 4;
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
  // Against the floor (the same for every variant of a size, view and light):
  // floor_rmse, the best a pre-filtered LOD of this geometry could do at 1 ray per pixel
  // (LodScene::renderFloor); the variant and the floor at converged x converged rays per
  // pixel, each ray filtering over its own sub-footprint (no 1-ray aliasing; 0 where not
  // rendered); the variant's error tone-mapped (toneMappedRmse at referenceExposure); and
  // whether the row has too few interior pixels (< kFewPixels) to weigh much.
  double floor_rmse = 0, converged_rmse = 0, floor_converged_rmse = 0, tonemapped_rmse = 0;
  int converged_rays = 0;  // n x n rays per pixel of the converged columns
  bool few_pixels = false;
};
inline constexpr size_t kFewPixels = 200;
inline constexpr double kConvergedRayBudget = 1 << 22;
inline constexpr double kFloorSampleBudget = 1 << 24;
inline constexpr int kConvergedFloorSamples = 4;  // n x n per sub-pixel of the converged floor

struct SweepReport {
  std::vector<SweepRow> rows;
  size_t references = 0, cache_hits = 0;
  size_t clamped_covariances = 0;  // over every row; the log warns once when any clamp fired
  std::string csv, html;           // the paths written ("" for html without images)
};

// The sweep's memory model (--max-memory): what it will hold at its peak, estimated before
// anything is rendered, so that a sweep too big for the machine (a window of 8192 x 8192
// pixels holds about 12 GiB) is refused with the figures instead of being killed halfway.
// A linear model of the peak resident set, measured with /usr/bin/time -f %M on the Spot
// and a 442k-triangle bumpy sphere (Release); tests/cli checks it against measured peaks:
//   kBaseBytes            the process (Embree, OpenImageIO, TBB): 140 MiB measured;
//   per full triangle     the full mesh and its Embree scene: 190 bytes measured;
//   per LOD triangle      every level's mesh as read (about 40), and the Embree scene of the
//                         level being rendered (as the full mesh's);
//   the maps              the rendered level's, twice their floats (as read and as the
//                         sampler holds them): 1.7 times measured;
//   per pixel             the reference with its two halves and the LOD's frame (43 bytes
//                         measured), 16 per variant image kept for the report strip, 24 per
//                         panel of the strip while it is written (the reference, each kept
//                         image and its difference); or, where larger, the converged
//                         columns' supersampled frame (16 bytes a ray, within
//                         kConvergedRayBudget) and its downsampled copy.
namespace sweep_memory {
inline constexpr uint64_t kBaseBytes = 160ull << 20;
inline constexpr uint64_t kBytesPerFullTriangle = 220;
inline constexpr uint64_t kBytesPerLodTriangle = 64;
inline constexpr uint64_t kMapCopies = 2;
inline constexpr uint64_t kFrameBytesPerPixel = 56;
inline constexpr uint64_t kKeptBytesPerPixel = 16;
inline constexpr uint64_t kStripBytesPerPixel = 24;
inline constexpr uint64_t kRayBytes = 16;
}  // namespace sweep_memory

// What the sweep holds at one frame, in bytes: `held` (the process, the meshes, their
// Embree scenes and textures), the rendered level's `maps`, and the `frame`'s images.
struct SweepMemory {
  uint64_t held = 0, maps = 0, frame = 0;
  int width = 0, height = 0, lod = 0;
  double size = 0;
  uint64_t total() const { return held + maps + frame; }
};
// The largest over the sweep's sizes and views, for `asset` with `full` as its full mesh
// (the asset's lods[0] or --source).
SweepMemory estimateSweepMemory(const Asset& asset, const Mesh& full, const SweepOptions& options);

// The columns of sweep.csv, in order.
const std::vector<std::string>& sweepColumns();

Result<SweepReport> runSweep(std::shared_ptr<EmbreeDevice> device, const SweepOptions& options);

}  // namespace aplod
