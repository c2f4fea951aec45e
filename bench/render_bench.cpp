// The sweep's frames, one at a time, on 2 threads (the machine's cores): the LOD renderer's
// frame without shadow rays (primary rays, box-filtered map lookups of every map, the best
// variant's shading) against the reference's 1-spp frame of the full mesh, as
// `aplod bench render` sets them against each other, for profiling either alone:
//   build/bench/render_bench [--benchmark_filter=lod]
// The asset is built once per run from APLOD_BENCH_MESH, else the shared igea scan (as `aplod
// bench` finds it), else a 256-cell bumpy sphere; APLOD_BENCH_PX sets the object's size on
// screen (default 256). The view and light are aplod bench render's (renderBenchView).
#include <cstdlib>
#include <filesystem>

#include <benchmark/benchmark.h>

#include "asset/lod_selection.h"
#include "bake/fine_surface.h"
#include "bench/bench_report.h"
#include "bench/render_compare.h"
#include "gen/surfaces.h"
#include "mesh/mesh_io.h"
#include "pipeline/build.h"
#include "verify/lod_renderer.h"
#include "verify/reference_renderer.h"

namespace {

using namespace aplod;
namespace fs = std::filesystem;

struct Setup {
  fs::path dir;
  Asset asset;
  std::unique_ptr<FineSurface> fine;
  std::unique_ptr<LodScene> scene;
  RenderBenchView view;
};

Setup& setup() {
  static Setup s = [] {
    Setup out;
    out.dir = fs::temp_directory_path() / "aplod-render-bench";
    fs::create_directories(out.dir);
    auto device = EmbreeDevice::create(0).value();
    std::string mesh;
    if (const char* env = std::getenv("APLOD_BENCH_MESH")) mesh = env;
    if (const auto shared = sharedMeshes(); mesh.empty() && shared && fs::exists(*shared / "scans/igea.ply"))
      mesh = (*shared / "scans/igea.ply").string();
    if (mesh.empty()) {
      GenOptions g;
      g.resolution = 256;
      mesh = (out.dir / "sphere.ply").string();
      (void)writePly(generateSurface(SurfaceKind::BumpySphere, g), mesh);
    }
    BuildOptions o;
    o.mesh = mesh;
    o.output = (out.dir / "asset.aplod").string();
    o.force = true;
    o.device = device;
    if (auto built = buildAsset(o); !built) {
      fprintf(stderr, "render_bench: %s\n", built.error().message.c_str());
      std::exit(1);
    }
    out.asset = readAsset(o.output).value();
    const double size_px = std::getenv("APLOD_BENCH_PX") ? std::atof(std::getenv("APLOD_BENCH_PX")) : 256;
    out.fine = std::make_unique<FineSurface>(FineSurface::build(device, out.asset.meshes[0]).value());
    out.scene = LodScene::load(device, out.asset, selectLod(out.asset.manifest, size_px)).value();
    out.view = renderBenchView(out.asset, size_px);
    return out;
  }();
  return s;
}

// The LOD's frame by variant (the argument): V5 (full) is what aplod bench render times;
// V0 (coarse, no map lookups) and V1 (normal-map: the lookups, a single GGX lobe) split its
// cost into the rays, the lookups and the shading.
void BM_LodFrameUnshadowed(benchmark::State& state) {
  Setup& s = setup();
  const Variant variant = static_cast<Variant>(state.range(0));
  state.SetLabel(std::string(variantName(variant)));
  Image image;
  for (auto _ : state) {
    image =
        s.scene->render(s.view.camera, s.view.light, variant, {}, MapFilter::Box, nullptr, CastShadowOptions{0, false});
    benchmark::DoNotOptimize(image);
  }
  double covered = 0;
  for (float c : image.coverage) covered += c;
  state.counters["pixels"] = covered;
  state.counters["ns_per_pixel"] =
      benchmark::Counter(covered, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

void BM_ReferenceFrame1spp(benchmark::State& state) {
  Setup& s = setup();
  for (auto _ : state)
    benchmark::DoNotOptimize(renderReference(*s.fine, s.asset.manifest.material, s.view.camera, s.view.light, 1, 1));
}

BENCHMARK(BM_LodFrameUnshadowed)
    ->Arg(static_cast<int>(Variant::Full))
    ->Arg(static_cast<int>(Variant::NormalMap))
    ->Arg(static_cast<int>(Variant::Coarse))
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_ReferenceFrame1spp)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
