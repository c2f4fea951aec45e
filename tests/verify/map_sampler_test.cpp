// The LOD renderer's map sampler (verify/map_sampler.h) against a direct evaluation of its
// probes: every map of a built LOD as readLodMaps gives it, each probe's trilinear taps
// summed map by map in double, texel after texel, with no merging of shared texels and no
// interleaving of the maps. The LOD is one chart, where no probe backs off from a chart's
// border, so the oracle needs no chart labels.
#include <cmath>
#include <random>
#include <string>

#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include "gen/surfaces.h"
#include "mesh/mesh_io.h"
#include "pipeline/build.h"
#include "tests/embree_support.h"
#include "tests/test_support.h"
#include "verify/lod_renderer.h"

namespace aplod {
namespace {

// Every map's channels at the footprint, as the sampler should find them: per kind, the
// probes' bilinear taps at their two levels, each weight times the texel, in double.
std::array<std::vector<double>, kMapKindCount> directFilter(const LodMaps& maps, MapFilter filter, glm::dvec2 uv,
                                                            glm::dvec2 dx, glm::dvec2 dy) {
  std::array<std::vector<double>, kMapKindCount> sums;
  const std::vector<MapLevel>* shape = nullptr;
  for (MapKind kind : kMapKinds)
    if (!maps.of(kind).empty()) {
      sums[static_cast<size_t>(kind)].assign(static_cast<size_t>(maps.of(kind)[0].channels), 0.0);
      if (!shape) shape = &maps.of(kind);
    }
  std::vector<FilterProbe> probes;
  footprintProbes(filter, uv, dx, dy, glm::dvec2((*shape)[0].width, (*shape)[0].height), probes);
  const int top = static_cast<int>(shape->size()) - 1;
  for (const FilterProbe& p : probes) {
    const double lod = std::clamp(p.level, 0.0, double(top));
    const int l0 = static_cast<int>(std::floor(lod)), l1 = std::min(l0 + 1, top);
    for (const auto& [level, w_level] : {std::pair{l0, 1 - (lod - l0)}, std::pair{l1, lod - l0}}) {
      const MapLevel& m = (*shape)[static_cast<size_t>(level)];
      const double tx = p.uv.x * m.width - 0.5, ty = (1 - p.uv.y) * m.height - 0.5;
      const int ix = static_cast<int>(std::floor(tx)), iy = static_cast<int>(std::floor(ty));
      for (int dy_ = 0; dy_ < 2; ++dy_)
        for (int dx_ = 0; dx_ < 2; ++dx_) {
          const int x = ix + dx_, y = iy + dy_;
          if (x < 0 || y < 0 || x >= m.width || y >= m.height) continue;
          const double w = p.weight * w_level * (dx_ ? tx - ix : 1 - (tx - ix)) * (dy_ ? ty - iy : 1 - (ty - iy));
          for (MapKind kind : kMapKinds) {
            std::vector<double>& sum = sums[static_cast<size_t>(kind)];
            if (sum.empty()) continue;
            const float* t = maps.of(kind)[static_cast<size_t>(level)].texel(x, y);
            for (size_t c = 0; c < sum.size(); ++c) sum[c] += w * t[c];
          }
        }
    }
  }
  return sums;
}

// One coarse level of `mesh` (a PLY in `dir`) with every map, its channels side by side.
Result<Asset> buildWithEveryMap(const test::TempDir& dir, const std::string& mesh) {
  BuildOptions o;
  o.mesh = dir.file(mesh);
  o.output = dir.file(mesh + ".aplod");
  o.device = test::embreeDevice();
  o.bake.selection = BakeOptions::Selection::All;
  o.lod.levels = 1;
  o.lod.hausdorff_samples = 5000;
  if (auto built = buildAsset(o); !built) return built.error();
  return readAsset(o.output);
}

// Every map's channels of `got` against `want` (per kind, in double) within `tolerance`,
// the lookup named in a failure.
void expectChannels(const TexelMoments& got, const std::array<std::vector<double>, kMapKindCount>& want,
                    double tolerance, const std::string& lookup) {
  for (MapKind kind : kMapKinds) {
    const std::vector<double>& w = want[static_cast<size_t>(kind)];
    std::vector<float> g_channels(w.size());
    got.writeChannels(kind, g_channels.data());
    for (size_t c = 0; c < w.size(); ++c)
      ASSERT_NEAR(g_channels[c], w[c], tolerance) << lookup << " map " << mapName(kind) << " channel " << c;
  }
}

TEST(MapSampler, EveryFilterIsTheSumOfItsProbesTapsOverEveryMap) {
  test::TempDir dir;
  // A flat square (its LODs are one chart) whose vertex normals and colours vary, so that
  // every map's texels do: a tap with a wrong weight, or a map's channels read from
  // another's place, shows.
  Mesh fine;
  constexpr int n = 40;
  for (int y = 0; y <= n; ++y)
    for (int x = 0; x <= n; ++x) {
      const float s = float(x) / n, t = float(y) / n;
      fine.positions.emplace_back(s, t, 0.0f);
      fine.normals.push_back(glm::normalize(glm::vec3(0.4f * std::sin(9 * s + 2 * t), 0.3f * std::cos(7 * t), 1)));
      fine.colors.emplace_back(0.5f + 0.4f * std::sin(11 * s), 0.5f + 0.4f * std::cos(13 * t), 0.3f + 0.2f * s * t);
    }
  for (uint32_t y = 0; y < n; ++y)
    for (uint32_t x = 0; x < n; ++x) {
      const uint32_t v = y * (n + 1) + x;
      fine.triangles.emplace_back(v, v + 1, v + n + 2);
      fine.triangles.emplace_back(v, v + n + 2, v + n + 1);
    }
  ASSERT_TRUE(writePly(fine, dir.file("t.ply")));
  auto asset = buildWithEveryMap(dir, "t.ply");
  ASSERT_TRUE(asset) << asset.error().message;
  ASSERT_EQ(asset.value().manifest.lods.size(), 2u);
  ASSERT_EQ(asset.value().manifest.lods[1].atlas->charts, 1u) << "the oracle assumes one chart";
  auto maps = readLodMaps(asset.value(), 1);
  ASSERT_TRUE(maps) << maps.error().message;
  for (MapKind kind : kMapKinds) ASSERT_TRUE(maps.value().maps.has(kind)) << mapName(kind);
  auto scene = LodScene::load(test::embreeDevice(), asset.value(), 1);
  ASSERT_TRUE(scene) << scene.error().message;
  const double width = asset.value().manifest.lods[1].atlas->width;

  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0, 1), angle(0, 6.283185307179586);
  for (MapFilter filter : {MapFilter::Box, MapFilter::Anisotropic, MapFilter::Trilinear})
    for (int i = 0; i < 300; ++i) {
      // From a third of a texel to 40 (every MIP level), up to 20:1.
      const double major = std::exp(std::log(0.3) + u(rng) * std::log(40 / 0.3)) / width;
      const double minor = major / (1 + 19 * u(rng) * u(rng)), phi = angle(rng);
      const glm::dvec2 dx = major * glm::dvec2(std::cos(phi), std::sin(phi)),
                       dy = minor * glm::dvec2(-std::sin(phi), std::cos(phi));
      const glm::dvec2 uv(u(rng), u(rng));
      const TexelMoments got = scene.value()->sample(uv, dx, dy, filter);
      const auto want = directFilter(maps.value(), filter, uv, dx, dy);
      // Float texels summed in float over at most 64 probes' taps (weights summing to 1): a
      // few float roundings of the largest channel (|v| <= 1) apart.
      ASSERT_NO_FATAL_FAILURE(
          expectChannels(got, want, 2e-6, std::to_string(int(filter)) + " lookup " + std::to_string(i)));
    }
}

// Over several charts, where probes back off from the charts' borders (MapSampler's chart
// labels, which the oracle above lacks): a lookup of many probes, whose taps the sampler
// merges texel by texel in windows (or reads one by one where they would not fit), is the
// weighted sum of its probes' own lookups, each a single trilinear probe at the probe's uv
// and level. Footprints are centred on the charts' triangles, many of them at a border.
TEST(MapSampler, AFootprintIsTheSumOfItsProbesOwnLookupsAcrossChartBorders) {
  test::TempDir dir;
  GenOptions g;
  g.resolution = 24;
  ASSERT_TRUE(writePly(generateSurface(SurfaceKind::BumpySphere, g), dir.file("s.ply")));
  auto asset = buildWithEveryMap(dir, "s.ply");
  ASSERT_TRUE(asset) << asset.error().message;
  ASSERT_GE(asset.value().manifest.lods[1].atlas->charts, 2u) << "the test is of chart borders";
  auto scene = LodScene::load(test::embreeDevice(), asset.value(), 1);
  ASSERT_TRUE(scene) << scene.error().message;
  const Mesh& mesh = scene.value()->mesh();
  const glm::dvec2 size(asset.value().manifest.lods[1].atlas->width, asset.value().manifest.lods[1].atlas->height);

  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(0, 1), angle(0, 6.283185307179586);
  std::vector<FilterProbe> probes;
  for (MapFilter filter : {MapFilter::Box, MapFilter::Anisotropic})
    for (int i = 0; i < 800; ++i) {
      const size_t face = std::uniform_int_distribution<size_t>(0, mesh.triangleCount() - 1)(rng);
      double b1 = u(rng), b2 = u(rng);
      if (b1 + b2 > 1) b1 = 1 - b1, b2 = 1 - b2;
      const glm::dvec2 uv = (1 - b1 - b2) * glm::dvec2(mesh.corner_uvs[3 * face]) +
                            b1 * glm::dvec2(mesh.corner_uvs[3 * face + 1]) +
                            b2 * glm::dvec2(mesh.corner_uvs[3 * face + 2]);
      // From a third of a texel to 200 (up to 30:1): past the windows' room where probes back off.
      const double major = std::exp(std::log(0.3) + u(rng) * std::log(200 / 0.3)) / size.x;
      const double minor = major / (1 + 29 * u(rng) * u(rng)), phi = angle(rng);
      const glm::dvec2 dx = major * glm::dvec2(std::cos(phi), std::sin(phi)),
                       dy = minor * glm::dvec2(-std::sin(phi), std::cos(phi));
      const TexelMoments got = scene.value()->sample(uv, dx, dy, filter);
      footprintProbes(filter, uv, dx, dy, size, probes);
      std::array<std::vector<double>, kMapKindCount> want;
      for (const FilterProbe& p : probes) {
        // One probe at p's level: an isotropic footprint 2^level texels across.
        const double across = std::exp2(p.level);
        const TexelMoments one = scene.value()->sample(p.uv, glm::dvec2(across / size.x, 0),
                                                       glm::dvec2(0, 0.5 * across / size.y), MapFilter::Trilinear);
        for (MapKind kind : kMapKinds) {
          std::vector<float> channels(
              static_cast<size_t>(channelCount(kind, static_cast<int>(got.horizon.size() / 2))));
          one.writeChannels(kind, channels.data());
          std::vector<double>& sum = want[static_cast<size_t>(kind)];
          sum.resize(channels.size(), 0.0);
          for (size_t c = 0; c < channels.size(); ++c) sum[c] += p.weight * channels[c];
        }
      }
      // Float sums of the same taps in another order (weights summing to 1, |v| <= 1).
      ASSERT_NO_FATAL_FAILURE(
          expectChannels(got, want, 4e-6, std::to_string(int(filter)) + " lookup " + std::to_string(i)));
    }
}

}  // namespace
}  // namespace aplod
