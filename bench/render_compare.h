// `aplod bench render`: run time against error. For one view of an asset, a converged
// reference (the truth), then the reference renderer at 1, 4, 16, 64 and 256 samples per
// pixel and the LOD renderer (one ray and one binary shadow ray per pixel, the asset's
// best variant), each timed and compared with the truth; the equal-error speedup is how
// many times faster the LOD is than the reference at the samples it needs to reach the
// LOD's error over the interior pixels (the silhouette's error is reported beside it: at 1 ray per pixel the LOD's
// silhouette is aliased, and its coarse outline differs, where the reference's is
// box-filtered).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "asset/asset_folder.h"
#include "asset/camera.h"
#include "asset/manifest.h"
#include "bake/ray_scene.h"
#include "prefilter/variants.h"
#include "util/result.h"

namespace aplod {

struct RenderBenchPoint {
  std::string renderer;  // "reference" or "lod"
  int spp = 1;
  double ms = 0;                   // best of the runs
  double rel_rmse = 0;             // against the truth, over the interior pixels (both images cover them fully)
  double rel_rmse_silhouette = 0;  // the same over the silhouette pixels (the rest of either's coverage)
};

struct RenderBenchResult {
  std::string name;
  double size_px = 0;
  int lod = 0, truth_spp = 0;
  size_t lod_triangles = 0, full_triangles = 0;
  Variant variant = Variant::Full;
  std::vector<RenderBenchPoint> points;  // the reference's, by spp, then the LOD's (one binary shadow ray)
  // The LOD's frame in parts: without shadow rays (its primary rays, map lookups and
  // shading: set against the reference's 1-spp frame), the same as the coarse variant V0
  // (the primary rays, their hits and a base-material shade, no footprint and no lookup:
  // what the unshadowed frame costs beyond it is its lookups and shading), and with the
  // filtered shadows (CastShadowOptions' default: 2 x 2 sub-pixel rays, then 4 x 4 where
  // they disagree).
  RenderBenchPoint lod_unshadowed, lod_coarse, lod_filtered;
  double equal_error_spp =
      0;  // samples the reference needs for the LOD's error (interpolated in log-log, or extrapolated as 1/sqrt(spp))
  double equal_error_ms = 0;  // the reference's time at those samples
  double speedup = 0;         // equal_error_ms / LOD ms
};

// The benchmark's view of `asset` at `size_px` (from azimuth 30, elevation 45) and its light
// (60, 50): what runRenderBench and build/bench/render_bench render.
struct RenderBenchView {
  Camera camera;
  glm::dvec3 light{0.0};
};
RenderBenchView renderBenchView(const Asset& asset, double size_px);

// `asset`: a built asset folder. Renders at `size_px` from renderBenchView.
// The LOD's frames are V5 (Variant::Full, with the maps the LOD has), box filtered.
Result<RenderBenchResult> runRenderBench(std::shared_ptr<EmbreeDevice> device, const std::string& name,
                                         const std::string& asset, double size_px, int runs);

}  // namespace aplod
