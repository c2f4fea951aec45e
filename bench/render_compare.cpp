#include "bench/render_compare.h"

#include <algorithm>
#include <cmath>

#include "bake/fine_surface.h"
#include "bench/timing.h"
#include "verify/image_metrics.h"
#include "verify/lod_renderer.h"
#include "verify/reference_renderer.h"

namespace aplod {

RenderBenchView renderBenchView(const Asset& asset, double size_px) {
  return {makeCamera(asset.manifest.sphere, asset.meshes[0], 30, 45, size_px, 512), directionFromAngles(60, 50)};
}

Result<RenderBenchResult> runRenderBench(std::shared_ptr<EmbreeDevice> device, const std::string& name,
                                         const std::string& folder, double size_px, int runs) {
  auto asset = readAsset(folder);
  if (!asset) return asset.error();
  const Asset& a = asset.value();
  auto fine = FineSurface::build(device, a.meshes[0]);
  if (!fine) return fine.error();
  RenderBenchResult r;
  r.name = name;
  r.size_px = size_px;
  r.lod = selectLod(a.manifest, size_px);
  auto scene = LodScene::load(device, a, r.lod);
  if (!scene) return scene.error();
  r.lod_triangles = scene.value()->mesh().triangleCount();
  r.full_triangles = a.meshes[0].triangleCount();
  const RenderBenchView view = renderBenchView(a, size_px);
  const Camera& camera = view.camera;
  const glm::dvec3 light = view.light;
  const Material& material = a.manifest.material;

  // The truth: 64 x 64 strata per pixel, its own seed.
  r.truth_spp = 4096;
  const ReferenceRender truth = renderReference(fine.value(), material, camera, light, r.truth_spp, 99);
  for (int spp : {1, 4, 16, 64, 256}) {
    ReferenceRender ref;
    RenderBenchPoint p{"reference", spp, 0, 0, 0};
    p.ms = bestMilliseconds(runs, [&] { ref = renderReference(fine.value(), material, camera, light, spp, 1); });
    p.spp = ref.spp;
    const ImageMetrics m = compareImages(truth.image, ref.image);
    p.rel_rmse = m.rel_rmse_interior;
    p.rel_rmse_silhouette = m.rel_rmse_silhouette;
    r.points.push_back(p);
  }
  // One binary shadow ray per pixel and the coarse facet's light test (the renderer as
  // docs/figures/bench.csv measured it); then the same frame without shadow rays and with
  // the filtered shadows, so that each part's cost and what it buys in error show.
  auto lodRender = [&](const CastShadowOptions& shadows, Variant variant, Image& image) {
    return [&, shadows, variant] {
      image = scene.value()->render(camera, light, variant, {}, MapFilter::Box, nullptr, shadows);
    };
  };
  auto lodPoint = [&](const char* renderer, double ms, const Image& image) {
    RenderBenchPoint p{renderer, 1, ms, 0, 0};
    const ImageMetrics m = compareImages(truth.image, image);
    p.rel_rmse = m.rel_rmse_interior;
    p.rel_rmse_silhouette = m.rel_rmse_silhouette;
    return p;
  };
  Image image, coarse;
  const RenderBenchPoint lod =
      lodPoint("lod", bestMilliseconds(runs, lodRender(CastShadowOptions{1, false}, r.variant, image)), image);
  r.points.push_back(lod);
  // The unshadowed frame and V0's in turns: the lookups' and shading's part is their
  // difference.
  const auto unshadowed = bestMillisecondsInTurns(runs, lodRender(CastShadowOptions{0, false}, r.variant, image),
                                                  lodRender(CastShadowOptions{0, false}, Variant::Coarse, coarse));
  r.lod_unshadowed = lodPoint("lod-unshadowed", unshadowed[0], image);
  r.lod_coarse = lodPoint("lod-coarse", unshadowed[1], coarse);
  r.lod_filtered =
      lodPoint("lod-filtered-shadows", bestMilliseconds(runs, lodRender(CastShadowOptions{}, r.variant, image)), image);

  // Where the reference's error (falling with spp) crosses the LOD's, in log-log; past the
  // last point, the 1/sqrt(spp) of Monte Carlo.
  const std::vector<RenderBenchPoint> ref(r.points.begin(), r.points.end() - 1);
  const double target = std::max(lod.rel_rmse, 1e-12);
  auto logLerp = [](double x0, double y0, double x1, double y1, double y) {
    if (!(y0 > 0 && y1 > 0) || std::abs(std::log(y1 / y0)) < 1e-12) return x1;
    const double t = std::log(y / y0) / std::log(y1 / y0);
    return std::exp(std::log(x0) + t * (std::log(x1) - std::log(x0)));
  };
  if (ref.front().rel_rmse <= target) {
    r.equal_error_spp = ref.front().spp;
    r.equal_error_ms = ref.front().ms;
  } else {
    bool found = false;
    for (size_t i = 1; i < ref.size() && !found; ++i)
      if (ref[i].rel_rmse <= target) {
        r.equal_error_spp = logLerp(ref[i - 1].spp, ref[i - 1].rel_rmse, ref[i].spp, ref[i].rel_rmse, target);
        // Time between the two points, power-law in spp like the error.
        r.equal_error_ms =
            ref[i - 1].ms * std::pow(ref[i].ms / ref[i - 1].ms, std::log(r.equal_error_spp / ref[i - 1].spp) /
                                                                    std::log(double(ref[i].spp) / ref[i - 1].spp));
        found = true;
      }
    if (!found) {
      const RenderBenchPoint& last = ref.back();
      r.equal_error_spp = last.spp * std::pow(last.rel_rmse / target, 2);
      r.equal_error_ms = last.ms * r.equal_error_spp / last.spp;
    }
  }
  r.speedup = r.equal_error_ms / std::max(lod.ms, 1e-9);
  return r;
}

}  // namespace aplod
