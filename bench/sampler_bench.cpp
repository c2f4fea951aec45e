// Map lookups per second, one thread: the LOD renderer's own in-memory sampler
// (verify/map_sampler.h: box, anisotropic and trilinear) against OpenImageIO's
// TextureSystem on the same map files (trilinear and its anisotropic mode; through texture
// handles and the thread's Perthread record, its fast path, and by file name), every map of a
// two-tone-bumps LOD (10 + 4 + 10 + 17 channels) per lookup, footprints of 1 to 8 texels,
// up to 4:1 anisotropic:
//   build/bench/sampler_bench
#include <filesystem>
#include <random>
#include <vector>

#include <OpenImageIO/texture.h>
#include <benchmark/benchmark.h>

#include "bake/bake_asset.h"
#include "gen/surfaces.h"
#include "mesh/mesh_io.h"
#include "pipeline/build.h"
#include "verify/lod_renderer.h"

namespace {

using namespace aplod;
namespace fs = std::filesystem;

struct Lookup {
  glm::dvec2 uv, dx, dy;
};

struct Setup {
  fs::path dir;
  Asset asset;
  std::unique_ptr<LodScene> scene;
  std::vector<Lookup> lookups;
  int lod = 1;
};

Setup& setup() {
  static Setup s = [] {
    Setup out;
    out.dir = fs::temp_directory_path() / "aplod-sampler-bench";
    fs::create_directories(out.dir);
    auto device = EmbreeDevice::create(2).value();
    GenOptions g;
    g.resolution = 128;
    (void)writePly(generateSurface(SurfaceKind::TwoToneBumps, g), (out.dir / "t.ply").string());
    BuildOptions o;
    o.mesh = (out.dir / "t.ply").string();
    o.output = (out.dir / "t.aplod").string();
    o.force = true;
    o.device = device;
    (void)buildAsset(o);
    out.asset = readAsset(o.output).value();
    for (int i = 1; i < static_cast<int>(out.asset.manifest.lods.size()); ++i)
      if (out.asset.manifest.lods[i].maps.size() == 4) out.lod = i;
    out.scene = std::move(LodScene::load(device, out.asset, out.lod).value());
    const AtlasStats& atlas = *out.asset.manifest.lods[out.lod].atlas;
    std::mt19937 rng(1);
    std::uniform_real_distribution<double> u(0, 1), texels(1, 8), angle(0, 6.283185307);
    for (int i = 0; i < 4096; ++i) {
      const double a = texels(rng), ratio = 1 + 3 * u(rng), phi = angle(rng);
      const glm::dvec2 major = a / atlas.width * glm::dvec2(std::cos(phi), std::sin(phi));
      const glm::dvec2 minor = a / ratio / atlas.width * glm::dvec2(-std::sin(phi), std::cos(phi));
      out.lookups.push_back({{u(rng), u(rng)}, major, minor});
    }
    return out;
  }();
  return s;
}

void ownSampler(benchmark::State& state, MapFilter filter) {
  Setup& s = setup();
  size_t i = 0;
  double sink = 0;
  for (auto _ : state) {
    const Lookup& l = s.lookups[i++ % s.lookups.size()];
    sink += s.scene->sample(l.uv, l.dx, l.dy, filter).coverage;
  }
  benchmark::DoNotOptimize(sink);
  state.SetItemsProcessed(state.iterations());
}

OIIO::TextureSystem* textureSystem() {
  static OIIO::TextureSystem* ts = [] {
    OIIO::TextureSystem* t = OIIO::TextureSystem::create(true);
    t->attribute("max_memory_MB", 1024.0f);
    return t;
  }();
  return ts;
}

OIIO::TextureOpt textureOpt(OIIO::TextureOpt::MipMode mode) {
  OIIO::TextureOpt opt;
  opt.mipmode = mode;
  opt.interpmode = OIIO::TextureOpt::InterpBilinear;
  opt.swrap = opt.twrap = OIIO::TextureOpt::WrapBlack;
  return opt;
}

// OpenImageIO's TextureSystem on the same files, every map of the LOD per lookup as for
// ours: through a TextureHandle per file and the thread's Perthread record, resolved once
// (its fast path), or by file name (a name lookup and the thread's record found on every
// call: its slow path, for comparison).
void oiioTextureSystem(benchmark::State& state, OIIO::TextureOpt::MipMode mode, bool by_name) {
  Setup& s = setup();
  OIIO::TextureSystem* ts = textureSystem();
  OIIO::TextureSystem::Perthread* thread_info = ts->get_perthread_info();
  std::vector<OIIO::ustring> files;
  std::vector<OIIO::TextureSystem::TextureHandle*> handles;
  std::vector<int> channels;
  for (const MapEntry& m : s.asset.manifest.lods[s.lod].maps) {
    files.emplace_back((fs::path(s.asset.folder) / m.file).string());
    handles.push_back(ts->get_texture_handle(files.back(), thread_info));
    channels.push_back(static_cast<int>(m.channels.size()));
  }
  const OIIO::TextureOpt opt = textureOpt(mode);
  OIIO::TextureOpt per_call = opt;  // the texture() calls may write into their options
  std::vector<float> result(32);
  size_t i = 0;
  double sink = 0;
  for (auto _ : state) {
    const Lookup& l = s.lookups[i++ % s.lookups.size()];
    // OpenImageIO's t runs down the image: t = 1 - v, and so do its derivatives.
    const float u = float(l.uv.x), t = float(1 - l.uv.y), dsdx = float(l.dx.x), dtdx = float(-l.dx.y),
                dsdy = float(l.dy.x), dtdy = float(-l.dy.y);
    for (size_t f = 0; f < files.size(); ++f) {
      per_call = opt;
      if (by_name)
        ts->texture(files[f], per_call, u, t, dsdx, dtdx, dsdy, dtdy, channels[f], result.data());
      else
        ts->texture(handles[f], thread_info, per_call, u, t, dsdx, dtdx, dsdy, dtdy, channels[f], result.data());
      sink += result[0];
    }
  }
  benchmark::DoNotOptimize(sink);
  state.SetItemsProcessed(state.iterations());
}

BENCHMARK_CAPTURE(ownSampler, box, MapFilter::Box);
BENCHMARK_CAPTURE(ownSampler, anisotropic, MapFilter::Anisotropic);
BENCHMARK_CAPTURE(ownSampler, trilinear, MapFilter::Trilinear);
BENCHMARK_CAPTURE(oiioTextureSystem, trilinear, OIIO::TextureOpt::MipModeTrilinear, false);
BENCHMARK_CAPTURE(oiioTextureSystem, anisotropic, OIIO::TextureOpt::MipModeAniso, false);
BENCHMARK_CAPTURE(oiioTextureSystem, trilinear_by_name, OIIO::TextureOpt::MipModeTrilinear, true);
BENCHMARK_CAPTURE(oiioTextureSystem, anisotropic_by_name, OIIO::TextureOpt::MipModeAniso, true);

}  // namespace

BENCHMARK_MAIN();
