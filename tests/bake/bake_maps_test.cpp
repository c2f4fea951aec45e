// The bake against closed forms and quadrature: a fine height field
//   z = A (sin(kx x) + sin(ky y))
// under a flat coarse quad z = 0 whose UVs map it onto a rectangle of the atlas. Along -g
// = -z the bake's samples project straight down, so a texel's moments are plain averages
// over its rectangle of the xy-plane: E[n] and E[n n^T] by Gauss-Legendre quadrature of
// the analytic normal, horizon angles by marching the analytic height.
#include "bake/bake_maps.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include "asset/map_file.h"
#include "bake/texel_raster.h"
#include "prefilter/texel_moments.h"
#include "tests/embree_support.h"

namespace aplod {
namespace {

using std::numbers::pi;

std::shared_ptr<EmbreeDevice> device() { return test::embreeDevice(); }

// The height field and its analytic normal.
struct Waves {
  double a = 0.02, kx = 2 * pi * 3, ky = 2 * pi * 2;  // slopes up to 0.38 and 0.25 (21 and 14 degrees)
  double height(double x, double y) const { return a * (std::sin(kx * x) + std::sin(ky * y)); }
  glm::dvec3 normal(double x, double y) const {
    return glm::normalize(glm::dvec3(-a * kx * std::cos(kx * x), -a * ky * std::cos(ky * y), 1.0));
  }
};

// The fine mesh: the height field on [-0.75, 0.75]^2 (wider than the quad, so that horizon
// rays near the quad's edge still find it), `cells` per unit, with analytic vertex normals.
Mesh fineWaves(const Waves& w, int cells) {
  Mesh m;
  const int n = static_cast<int>(1.5 * cells);
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) {
      const double x = -0.75 + 1.5 * i / n, y = -0.75 + 1.5 * j / n;
      m.positions.emplace_back(x, y, w.height(x, y));
      m.normals.emplace_back(w.normal(x, y));
    }
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const uint32_t v = j * (n + 1) + i;
      m.triangles.emplace_back(v, v + 1, v + n + 2);
      m.triangles.emplace_back(v, v + n + 2, v + n + 1);
    }
  m.material.roughness = 0.3f;
  return m;
}

// The coarse quad [-0.5, 0.5]^2 at z = 0, mapped onto [u0, u1] x [v0, v1] of the atlas.
struct Chart {
  double u0 = 0, u1 = 1, v0 = 0, v1 = 1;
  // The xy-rectangle of texel (i, j) of a W x H level (row 0 at the top), clipped to the quad.
  bool texelRect(int i, int j, int W, int H, glm::dvec2& lo, glm::dvec2& hi) const {
    const double ua = double(i) / W, ub = double(i + 1) / W, va = 1 - double(j + 1) / H, vb = 1 - double(j) / H;
    lo = {(std::max(ua, u0) - u0) / (u1 - u0) - 0.5, (std::max(va, v0) - v0) / (v1 - v0) - 0.5};
    hi = {(std::min(ub, u1) - u0) / (u1 - u0) - 0.5, (std::min(vb, v1) - v0) / (v1 - v0) - 0.5};
    return hi.x > lo.x && hi.y > lo.y;
  }
  // The fraction of texel (i, j) the quad covers.
  double coverage(int i, int j, int W, int H) const {
    glm::dvec2 lo, hi;
    if (!texelRect(i, j, W, H, lo, hi)) return 0;
    return (hi.x - lo.x) * (u1 - u0) * W * (hi.y - lo.y) * (v1 - v0) * H;
  }
};

Mesh coarseQuad(const Chart& c) {
  Mesh m;
  m.positions = {{-0.5f, -0.5f, 0.0f}, {0.5f, -0.5f, 0.0f}, {0.5f, 0.5f, 0.0f}, {-0.5f, 0.5f, 0.0f}};
  m.normals.assign(4, glm::vec3(0, 0, 1));
  m.triangles = {{0, 1, 2}, {0, 2, 3}};
  const glm::vec2 uv[4] = {{c.u0, c.v0}, {c.u1, c.v0}, {c.u1, c.v1}, {c.u0, c.v1}};
  for (const glm::uvec3& t : m.triangles)
    for (uint32_t v : {t.x, t.y, t.z}) m.corner_uvs.push_back(uv[v]);
  m.material.roughness = 0.3f;
  return m;
}

// 8-point Gauss-Legendre on [lo, hi]^2 of f(x, y): exact for polynomials of degree 15 per
// axis, far below the bake's sampling error for these smooth, low-frequency integrands.
template <class F>
auto quadrature(glm::dvec2 lo, glm::dvec2 hi, F&& f) {
  static const double x[8] = {-0.9602898564975363, -0.7966664774136267, -0.5255324099163290, -0.1834346424956498,
                              0.1834346424956498,  0.5255324099163290,  0.7966664774136267,  0.9602898564975363};
  static const double w[8] = {0.1012285362903763, 0.2223810344533745, 0.3137066458778873, 0.3626837833783620,
                              0.3626837833783620, 0.3137066458778873, 0.2223810344533745, 0.1012285362903763};
  decltype(f(0.0, 0.0)) sum{};
  for (int a = 0; a < 8; ++a)
    for (int b = 0; b < 8; ++b) {
      const double px = lo.x + (hi.x - lo.x) * (x[a] + 1) / 2, py = lo.y + (hi.y - lo.y) * (x[b] + 1) / 2;
      sum += (w[a] * w[b] / 4) * f(px, py);
    }
  return sum;
}

// The horizon elevation of the height field at (x, y) in azimuth phi within radius r: the
// highest elevation of the surface, marched with geometric steps from 1e-5 r.
double horizonAt(const Waves& w, double x, double y, double phi, double r) {
  const double z0 = w.height(x, y);
  double best = -pi / 2;
  constexpr int kSteps = 600;
  const double ratio = std::pow(1e5, 1.0 / (kSteps - 1));
  double t = 1e-5 * r;
  for (int i = 0; i < kSteps; ++i, t *= ratio)
    best = std::max(best, std::atan2(w.height(x + t * std::cos(phi), y + t * std::sin(phi)) - z0, t));
  return best;
}

struct WaveBake {
  Waves waves;
  Mesh fine, coarse;
  Chart chart;
  int size = 64;
  BakedLod baked;
};

WaveBake bakeWaves(const Chart& chart, BakeOptions options, int size = 64) {
  WaveBake b;
  b.chart = chart;
  b.size = size;
  b.fine = fineWaves(b.waves, 512);
  b.coarse = coarseQuad(chart);
  auto fine = FineSurface::build(device(), b.fine);
  EXPECT_TRUE(fine) << (fine ? "" : fine.error().message);
  // Error 2a: the cage (2 x) holds the whole relief, the horizon radius is 8a = 0.16.
  b.baked = bakeLod(fine.value(), b.coarse, size, size, 2 * b.waves.a, options);
  return b;
}

BakeOptions allMaps() {
  BakeOptions o;
  o.selection = BakeOptions::Selection::All;
  return o;
}

std::vector<MapLevel> pyramid(const WaveBake& b, MapKind kind) {
  return mipChain(MapLevel{b.size, b.size, channelCount(kind), b.baked.level0[static_cast<size_t>(kind)]});
}

TEST(BakeMaps, NormalMomentsMatchQuadratureAtLevel0AndCoarseLevels) {
  const WaveBake b = bakeWaves(Chart{}, allMaps());
  ASSERT_EQ(b.baked.misses, 0u);
  const std::vector<MapLevel> levels = pyramid(b, MapKind::NormalMoments);
  ASSERT_EQ(levels.size(), 7u);  // 64 .. 1
  for (int level : {0, 2, 4}) {
    const MapLevel& m = levels[level];
    double worst = 0, sum_sq = 0;
    int count = 0;
    for (int j = 0; j < m.height; ++j)
      for (int i = 0; i < m.width; ++i) {
        glm::dvec2 lo, hi;
        ASSERT_TRUE(b.chart.texelRect(i, j, m.width, m.height, lo, hi));
        const glm::dvec3 mean = quadrature(lo, hi, [&](double x, double y) { return b.waves.normal(x, y); });
        const glm::dmat3 second = quadrature(lo, hi, [&](double x, double y) {
          const glm::dvec3 n = b.waves.normal(x, y);
          return glm::outerProduct(n, n);
        });
        TexelMoments t;
        t.readChannels(MapKind::NormalMoments, m.texel(i, j));
        EXPECT_NEAR(t.coverage, 1.0, 1e-6) << level << " " << i << " " << j;
        const Footprint f = normalizeMoments(t, MapSet{});
        const double errors[] = {glm::length(f.mean_normal - mean), std::abs(f.second_moment[0][0] - second[0][0]),
                                 std::abs(f.second_moment[1][1] - second[1][1]),
                                 std::abs(f.second_moment[0][1] - second[0][1]),
                                 std::abs(f.second_moment[0][2] - second[0][2])};
        for (double e : errors) {
          worst = std::max(worst, e);
          sum_sq += e * e;
          ++count;
        }
      }
    // The jittered-stratified estimate of a texel's mean errs by about L w / sqrt(12 s^2)
    // per component (L <= a kx^2 = 7.1 per unit: the normal's largest derivative; w the
    // stratum width, 1/256 at level 0): 2e-3 at level 0, halving with every level (four
    // times the samples). Worst case: L w, every stratum off the same way by its width.
    const double stratum = 1.0 / (64 * 4), lipschitz = b.waves.a * b.waves.kx * b.waves.kx;
    EXPECT_LT(worst, lipschitz * stratum) << "level " << level;
    EXPECT_LT(std::sqrt(sum_sq / count), 0.25 * lipschitz * stratum / std::pow(2.0, level)) << "level " << level;
  }
}

// A flat fine surface whose normal map holds the same analytic normals: the bake's fine
// normal is the map's, turned into the plane's tangent frame, so the moments must match the
// same quadrature as the height field's (DESIGN 4: an input normal map is fine detail).
// The plane lies a little below the quad (a hit at t = 0 is no test of the projection); its
// UVs map [-0.75, 0.75]^2 onto the 1536^2 map, whose bilinear interpolation of the normal
// errs by h^2 |n''| / 8 ~ 2e-5, far below the sampling bounds.
TEST(BakeMaps, NormalMapMomentsMatchQuadrature) {
  const Waves waves;
  Mesh fine;
  fine.positions = {
      {-0.75f, -0.75f, -0.001f}, {0.75f, -0.75f, -0.001f}, {0.75f, 0.75f, -0.001f}, {-0.75f, 0.75f, -0.001f}};
  fine.normals.assign(4, glm::vec3(0, 0, 1));
  fine.triangles = {{0, 1, 2}, {0, 2, 3}};
  for (const glm::uvec3& t : fine.triangles)
    for (uint32_t v : {t.x, t.y, t.z}) fine.corner_uvs.push_back((glm::vec2(fine.positions[v]) + 0.75f) / 1.5f);
  auto map = std::make_shared<Texture>();
  map->width = map->height = 1536;
  for (int j = 0; j < map->height; ++j)  // row 0 at the top: v = 1 - (j + 0.5) / H
    for (int i = 0; i < map->width; ++i)
      map->texels.emplace_back(
          waves.normal(-0.75 + 1.5 * (i + 0.5) / map->width, 0.75 - 1.5 * (j + 0.5) / map->height));
  fine.normal_map = NormalMap{map, 1.0f};
  const Mesh coarse = coarseQuad(Chart{});
  auto surface = FineSurface::build(device(), fine);
  ASSERT_TRUE(surface) << surface.error().message;
  const BakedLod baked = bakeLod(surface.value(), coarse, 64, 64, 2 * waves.a, allMaps());
  ASSERT_EQ(baked.misses, 0u);
  const std::vector<MapLevel> levels = mipChain(MapLevel{64, 64, channelCount(MapKind::NormalMoments),
                                                         baked.level0[static_cast<size_t>(MapKind::NormalMoments)]});
  const Chart chart;
  for (int level : {0, 2, 4}) {
    const MapLevel& m = levels[level];
    double worst = 0;
    for (int j = 0; j < m.height; ++j)
      for (int i = 0; i < m.width; ++i) {
        glm::dvec2 lo, hi;
        ASSERT_TRUE(chart.texelRect(i, j, m.width, m.height, lo, hi));
        const glm::dvec3 mean = quadrature(lo, hi, [&](double x, double y) { return waves.normal(x, y); });
        const glm::dmat3 second = quadrature(lo, hi, [&](double x, double y) {
          const glm::dvec3 n = waves.normal(x, y);
          return glm::outerProduct(n, n);
        });
        TexelMoments t;
        t.readChannels(MapKind::NormalMoments, m.texel(i, j));
        const Footprint f = normalizeMoments(t, MapSet{});
        worst =
            std::max({worst, glm::length(f.mean_normal - mean), std::abs(f.second_moment[0][0] - second[0][0]),
                      std::abs(f.second_moment[1][1] - second[1][1]), std::abs(f.second_moment[0][1] - second[0][1])});
      }
    // The height field's bound (NormalMomentsMatchQuadratureAtLevel0AndCoarseLevels).
    EXPECT_LT(worst, waves.a * waves.kx * waves.kx / (64 * 4)) << "level " << level;
  }
}

// A flat fine surface of two materials, x < 0 and x > 0 (DESIGN 4, the material map): every
// texel's E[alpha^2], E[alpha^4], E[alpha^6], E[m] and E[m k] are the area shares of the two
// materials' values (each texel's rectangle is split at x = 0), at level 0 and at coarse
// levels; the stratified samples err by their stratum's share of the dividing line.
TEST(BakeMaps, MaterialMomentsAreTheAreaSharesOfEachMaterial) {
  Mesh fine;
  fine.positions = {{-0.75f, -0.75f, -0.001f}, {0.0f, -0.75f, -0.001f},  {0.0f, 0.75f, -0.001f},
                    {-0.75f, 0.75f, -0.001f},  {0.75f, -0.75f, -0.001f}, {0.75f, 0.75f, -0.001f}};
  fine.normals.assign(6, glm::vec3(0, 0, 1));
  fine.triangles = {{0, 1, 2}, {0, 2, 3}, {1, 4, 5}, {1, 5, 2}};
  SurfaceMaterial paint, metal;
  paint.name = "paint", paint.material.roughness = 0.2f, paint.material.metallic = 0,
  paint.material.base_color = {0.1f, 0.2f, 0.7f};
  metal.name = "metal", metal.material.roughness = 0.7f, metal.material.metallic = 1,
  metal.material.base_color = {1.0f, 0.78f, 0.34f};
  fine.materials = {paint, metal};
  fine.face_materials = {0, 0, 1, 1};
  fine.material = paint.material;
  // x = 0 falls at u = 0.525, 0.4 of the way into texel 8 of 16: its strata straddle it.
  const Chart chart{0.1, 0.95, 0, 1};
  const Mesh coarse = coarseQuad(chart);
  auto surface = FineSurface::build(device(), fine);
  ASSERT_TRUE(surface) << surface.error().message;
  const BakedLod baked = bakeLod(surface.value(), coarse, 16, 16, 0.01, allMaps());
  ASSERT_EQ(baked.misses, 0u);
  const std::vector<MapLevel> levels =
      mipChain(MapLevel{16, 16, channelCount(MapKind::Material), baked.level0[static_cast<size_t>(MapKind::Material)]});
  auto share = [](const Material& m) {
    const double a2 = std::pow(double(m.roughness), 4);
    return std::array<double, 5>{a2, a2 * a2, a2 * a2 * a2, m.metallic, m.metallic * m.base_color.r};
  };
  const std::array<double, 5> left = share(paint.material), right = share(metal.material);
  for (int level : {0, 2, 4}) {
    const MapLevel& m = levels[level];
    double worst = 0, worst_whole = 0;
    for (int j = 0; j < m.height; ++j)
      for (int i = 0; i < m.width; ++i) {
        glm::dvec2 lo, hi;
        if (!chart.texelRect(i, j, m.width, m.height, lo, hi)) continue;  // outside the chart
        const double right_share = std::clamp(hi.x, 0.0, 1.0) - std::clamp(lo.x, 0.0, 1.0);
        const double w = right_share / (hi.x - lo.x);
        const bool whole = w == 0 || w == 1;
        TexelMoments t;
        t.readChannels(MapKind::Material, m.texel(i, j));
        const Footprint f = normalizeMoments(t, MapSet{});
        const double got[5] = {f.alpha2, f.alpha4, f.alpha6, f.metallic, f.metallic_albedo.r};
        for (int k = 0; k < 5; ++k) {
          const double want = (1 - w) * left[k] + w * right[k];
          const double e = std::abs(got[k] - want) / std::max(right[k], left[k]);
          (whole ? worst_whole : worst) = std::max(whole ? worst_whole : worst, e);
        }
      }
    // One material under the texel: its values, to float rounding.
    EXPECT_LT(worst_whole, 1e-6) << "level " << level;
    // Two: the line at x = 0 cuts one column of the 4 x 4 jittered strata, whose samples
    // fall on either side: a quarter of the texel's share at most, less at coarser levels.
    EXPECT_LT(worst, 0.25) << "level " << level;
    EXPECT_GT(worst, 0.0) << "level " << level << ": no texel straddles the two materials";
  }
  // The whole patch: half of each, but for the straddling column's jitter (a quarter of one
  // of 13.6 texel columns at most: 1.8%; measured 0.06%).
  TexelMoments all;
  all.readChannels(MapKind::Material, levels.back().texel(0, 0));
  EXPECT_NEAR(all.a2 / all.coverage, 0.5 * (left[0] + right[0]), 0.018 * right[0]);
  EXPECT_NEAR(all.m / all.coverage, 0.5, 0.018);
}

TEST(BakeMaps, HorizonAnglesMatchMarchingTheHeightField) {
  BakeOptions o = allMaps();
  o.horizon_samples = 16;  // every sample, so that texel means are of the same 16 points' worth
  o.horizon_steps = 10;    // +-0.09 degrees
  const WaveBake b = bakeWaves(Chart{}, o, 32);
  const std::vector<MapLevel> levels = pyramid(b, MapKind::Horizon);
  const double radius = o.horizon_radius * 2 * b.waves.a;
  // Level 2: 8 x 8 texels of 256 samples; the oracle on a 12 x 12 grid of each.
  const MapLevel& m = levels[2];
  double worst = 0;
  for (int j = 0; j < m.height; ++j)
    for (int i = 0; i < m.width; ++i) {
      glm::dvec2 lo, hi;
      ASSERT_TRUE(b.chart.texelRect(i, j, m.width, m.height, lo, hi));
      std::vector<double> mean(8, 0.0);
      constexpr int kGrid = 12;
      for (int gy = 0; gy < kGrid; ++gy)
        for (int gx = 0; gx < kGrid; ++gx) {
          const double x = lo.x + (hi.x - lo.x) * (gx + 0.5) / kGrid, y = lo.y + (hi.y - lo.y) * (gy + 0.5) / kGrid;
          for (int a = 0; a < 8; ++a) mean[a] += horizonAt(b.waves, x, y, 2 * pi * a / 8, radius) / (kGrid * kGrid);
        }
      TexelMoments t;
      t.readChannels(MapKind::Horizon, m.texel(i, j));
      for (int a = 0; a < 8; ++a) worst = std::max(worst, std::abs(t.horizon[2 * a] / t.coverage - mean[a]));
    }
  // Where the surface is convex its horizon is its own tangent plane, and the mesh's
  // facets are chords: their slopes differ from the waves' by up to |z''| h / 2 = 0.4
  // degrees (h = 1/512), mostly cancelling over a cell; the two means are estimated from
  // 256 and 144 points of a function with kinks. Measured: 0.24 degrees at worst.
  EXPECT_LT(worst, 0.5 * pi / 180) << worst * 180 / pi << " degrees";
}

TEST(BakeMaps, CoverageIsOneInsideTheChartAndZeroOutside) {
  // Edges at 0.2 and 0.7 of a 64-texel atlas: 12.8 and 44.8 texels, inside texels.
  const Chart chart{0.2, 0.7, 0.25, 0.75};
  const WaveBake b = bakeWaves(chart, allMaps());
  const MapLevel m{64, 64, 10, b.baked.level0[0]};
  for (int j = 0; j < 64; ++j)
    for (int i = 0; i < 64; ++i) {
      const double expected = chart.coverage(i, j, 64, 64);
      const double c = m.texel(i, j)[0];
      if (expected == 0 || expected == 1)
        EXPECT_EQ(c, expected) << i << " " << j;
      else  // a border texel: its s strata cut by the edge each hold one jittered sample
        EXPECT_NEAR(c, expected, 1.0 / 4) << i << " " << j;
      for (MapKind kind : kMapKinds) {
        const MapLevel other{64, 64, channelCount(kind), b.baked.level0[static_cast<size_t>(kind)]};
        EXPECT_EQ(other.texel(i, j)[0], c) << "every map carries the same coverage";
      }
    }
}

// A hinge: face A (z = 0, x in [-0.5, 0]) and face B folded up by 40 degrees about their
// shared edge x = 0, each its own chart of a 64 x 32 atlas. The fine surface is the hinge
// itself with flat faces (and A's plane a little past A's far border), so a sample's normal
// says which face it found: A's gutter beyond
// the shared edge holds B's surface continued (B's normal, fully covered), its gutter at
// its other borders A's own plane continued, and texels beyond the gutter stay empty.
TEST(BakeMaps, GuttersHoldTheSurfaceContinuedAcrossTheSeam) {
  const double fold = 40 * pi / 180;
  Mesh coarse;
  coarse.positions = {{-0.5f, -0.5f, 0.0f},
                      {0.0f, -0.5f, 0.0f},
                      {0.0f, 0.5f, 0.0f},
                      {-0.5f, 0.5f, 0.0f},
                      {float(0.5 * std::cos(fold)), -0.5f, float(0.5 * std::sin(fold))},
                      {float(0.5 * std::cos(fold)), 0.5f, float(0.5 * std::sin(fold))}};
  coarse.triangles = {{0, 1, 2}, {0, 2, 3}, {1, 4, 5}, {1, 5, 2}};
  // A on u in [0.1, 0.4], B on u in [0.6, 0.9], both on v in [0.1, 0.9]: 19.2 x 25.6 texels.
  const glm::vec2 uv[6] = {{0.1f, 0.1f}, {0.4f, 0.1f}, {0.4f, 0.9f}, {0.1f, 0.9f}, {0.9f, 0.1f}, {0.9f, 0.9f}};
  const glm::vec2 uv_b[6] = {{0, 0}, {0.6f, 0.1f}, {0.6f, 0.9f}, {0, 0}, {0.9f, 0.1f}, {0.9f, 0.9f}};
  for (size_t f = 0; f < coarse.triangles.size(); ++f)
    for (int k = 0; k < 3; ++k) coarse.corner_uvs.push_back((f < 2 ? uv : uv_b)[coarse.triangles[f][k]]);
  coarse.material.roughness = 0.3f;
  Mesh fine = coarse;  // flat faces: no vertex normals; A's plane goes on past its border
  fine.corner_uvs.clear();
  fine.positions.insert(fine.positions.end(), {{-0.7f, -0.5f, 0.0f}, {-0.7f, 0.5f, 0.0f}});
  fine.triangles.insert(fine.triangles.end(), {{6, 0, 3}, {6, 3, 7}});
  auto surface = FineSurface::build(device(), fine);
  ASSERT_TRUE(surface) << surface.error().message;
  BakeOptions o = allMaps();
  o.gutter = 4;
  const int W = 64, H = 32;
  const BakedLod baked = bakeLod(surface.value(), coarse, W, H, 0.02, o);
  const MapLevel m{W, H, channelCount(MapKind::NormalMoments), baked.level0[0]};
  const glm::dvec3 n_a(0, 0, 1), n_b(-std::sin(fold), 0, std::cos(fold));
  auto normalAt = [&](int i, int j) {
    const float* t = m.texel(i, j);
    return glm::dvec3(t[1], t[2], t[3]) / double(t[0]);
  };
  // Row 16 is inside both charts' v range. A's chart ends at u = 0.4 (texel 25.6): texels
  // 26-29 are its gutter across the seam, 30 and on lie beyond it; A's left border at 6.4:
  // texels 2-5 are the gutter of its own plane.
  for (int i = 26; i <= 28; ++i) {
    EXPECT_EQ(m.texel(i, 16)[0], 1.0f) << i;
    EXPECT_GT(glm::dot(normalAt(i, 16), n_b), 0.999) << i << ": B's surface across the seam";
  }
  for (int i = 3; i <= 5; ++i) {
    EXPECT_EQ(m.texel(i, 16)[0], 1.0f) << i;
    EXPECT_GT(glm::dot(normalAt(i, 16), n_a), 0.999) << i << ": A's own plane at the mesh's border";
  }
  for (int i = 31; i <= 33; ++i) EXPECT_EQ(m.texel(i, 16)[0], 0.0f) << i << ": beyond the gutter";
  // B's gutter left of u = 0.6 (texel 38.4) across the seam holds A's surface.
  for (int i = 35; i <= 37; ++i) EXPECT_GT(glm::dot(normalAt(i, 16), n_a), 0.999) << i;
  // Without a gutter the same texels are empty, as before.
  o.gutter = 0;
  const BakedLod bare = bakeLod(surface.value(), coarse, W, H, 0.02, o);
  EXPECT_EQ(MapLevel(W, H, m.channels, bare.level0[0]).texel(27, 16)[0], 0.0f);
  EXPECT_EQ(bare.samples, baked.samples) << "gutter samples are not counted as the charts'";
}

TEST(BakeMaps, GuttersReachIntoTilesWithNoTriangleOfTheirOwn) {
  // One flat quad whose chart ends at texel 29.6, 2.4 texels before the first tile's edge
  // (kTile = 32): the last texels of its 4-texel gutter lie in the next tile, which no
  // triangle touches. The fine plane goes on past the quad's border, as its own plane does.
  ASSERT_EQ(kTile, 32);
  Mesh coarse;
  coarse.positions = {{-0.5f, -0.5f, 0.0f}, {0.5f, -0.5f, 0.0f}, {0.5f, 0.5f, 0.0f}, {-0.5f, 0.5f, 0.0f}};
  coarse.triangles = {{0, 1, 2}, {0, 2, 3}};
  const int W = 64, H = 32;
  const float u0 = 10.0f / W, u1 = 29.6f / W;
  const glm::vec2 uv[4] = {{u0, 0.1f}, {u1, 0.1f}, {u1, 0.9f}, {u0, 0.9f}};
  for (const glm::uvec3& t : coarse.triangles)
    for (int k = 0; k < 3; ++k) coarse.corner_uvs.push_back(uv[t[k]]);
  Mesh fine;
  fine.positions = {{-1.0f, -1.0f, 0.0f}, {1.0f, -1.0f, 0.0f}, {1.0f, 1.0f, 0.0f}, {-1.0f, 1.0f, 0.0f}};
  fine.triangles = coarse.triangles;
  auto surface = FineSurface::build(device(), fine);
  ASSERT_TRUE(surface) << surface.error().message;
  BakeOptions o = allMaps();
  o.gutter = 4;
  const BakedLod baked = bakeLod(surface.value(), coarse, W, H, 0.02, o);
  const MapLevel m{W, H, channelCount(MapKind::NormalMoments), baked.level0[0]};
  // Row 16: the chart's last texel 29, its gutter 30-32 whole (33 in part), 34 beyond.
  for (int i = 29; i <= 32; ++i) EXPECT_EQ(m.texel(i, 16)[0], 1.0f) << "texel " << i;
  EXPECT_GT(m.texel(33, 16)[0], 0.0f);
  EXPECT_LT(m.texel(33, 16)[0], 1.0f);
  EXPECT_EQ(m.texel(34, 16)[0], 0.0f);
}

TEST(BakeMaps, BorderTexelsAtCoarseLevelsHoldTheCoveredPartOnly) {
  // Chart edges on level-0 texel edges (every level-0 texel wholly in or out, so coverage
  // is exact) but inside the texels of levels 1 to 3 (21 / 2, 21 / 4, 21 / 8 texels):
  // there coarse texels average covered texels with empty ones. Divided by their coverage
  // they must give the moments of the covered part, not a mix with the empty texels' zeros.
  const Chart chart{21.0 / 64, 53.0 / 64, 19.0 / 64, 51.0 / 64};
  const WaveBake b = bakeWaves(chart, allMaps());
  const std::vector<MapLevel> levels = pyramid(b, MapKind::NormalMoments);
  // Stratified sampling error (see above) with strata 1/128 wide on this half-size chart.
  const double tolerance = b.waves.a * b.waves.kx * b.waves.kx / 128;
  for (int level : {1, 2, 3}) {
    const MapLevel& m = levels[level];
    int border = 0;
    for (int j = 0; j < m.height; ++j)
      for (int i = 0; i < m.width; ++i) {
        const double expected = chart.coverage(i, j, m.width, m.height);
        TexelMoments t;
        t.readChannels(MapKind::NormalMoments, m.texel(i, j));
        EXPECT_NEAR(t.coverage, expected, 1e-6) << level << " " << i << " " << j;
        if (expected == 0 || expected == 1) continue;
        ++border;
        glm::dvec2 lo, hi;
        ASSERT_TRUE(chart.texelRect(i, j, m.width, m.height, lo, hi));
        const glm::dvec3 mean = quadrature(lo, hi, [&](double x, double y) { return b.waves.normal(x, y); });
        const Footprint f = normalizeMoments(t, MapSet{});
        // Polluted by the zeros, E[n] would shrink by the coverage (to 3/4 at most here).
        EXPECT_LT(glm::length(f.mean_normal - mean), tolerance) << level << " " << i << " " << j;
      }
    EXPECT_GT(border, 4) << "level " << level;
  }
}

TEST(BakeMaps, ColorAndColorNormalAreTheAlbedoMoments) {
  // Albedo that follows the slope: bright where the surface faces +x.
  Waves w;
  Mesh fine = fineWaves(w, 512);
  for (const glm::vec3& n : fine.normals) fine.colors.emplace_back(0.5f + n.x, 0.5f, 0.2f);
  const Chart chart;
  auto surface = FineSurface::build(device(), fine);
  ASSERT_TRUE(surface);
  const BakedLod baked = bakeLod(surface.value(), coarseQuad(chart), 64, 64, 2 * w.a, allMaps());
  const MapLevel color{64, 64, 4, baked.level0[1]}, cn{64, 64, 10, baked.level0[2]};
  // As for the normals: k_r = 0.5 + n_x has the normal's derivative bound.
  const double lipschitz_stratum = w.a * w.kx * w.kx / 256;
  double sum_sq = 0;
  for (int j = 0; j < 64; ++j)
    for (int i = 0; i < 64; ++i) {
      glm::dvec2 lo, hi;
      ASSERT_TRUE(chart.texelRect(i, j, 64, 64, lo, hi));
      const glm::dvec3 k =
          quadrature(lo, hi, [&](double x, double y) { return glm::dvec3(0.5 + w.normal(x, y).x, 0.5, 0.2); });
      const glm::dmat3 kn = quadrature(lo, hi, [&](double x, double y) {
        const glm::dvec3 n = w.normal(x, y);
        return glm::outerProduct(n, glm::dvec3(0.5 + n.x, 0.5, 0.2));  // column c: k_c n
      });
      TexelMoments t;
      t.readChannels(MapKind::Color, color.texel(i, j));
      t.readChannels(MapKind::ColorNormal, cn.texel(i, j));
      const Footprint f = normalizeMoments(t, MapSet{});
      EXPECT_LT(glm::length(f.color - k), lipschitz_stratum) << i << " " << j;
      for (int c = 0; c < 3; ++c)
        EXPECT_LT(glm::length(f.color_normal[c] - kn[c]), 2 * lipschitz_stratum) << i << " " << j << " " << c;
      sum_sq += glm::dot(f.color - k, f.color - k);
    }
  EXPECT_LT(std::sqrt(sum_sq / (64 * 64)), 0.25 * lipschitz_stratum);
}

// A mesh whose faces have two materials: the colour map holds each hit's own albedo, so a
// texel's E[k] is the area-weighted mix of the two (Simplygon's material merging). Faces
// left of x = 6/512 have an untextured red; the others a one-texel blue texture, which is
// also the main material's: the red faces must not sample it.
TEST(BakeMaps, ColorMergesEveryFacesOwnMaterial) {
  Waves w;
  Mesh fine = fineWaves(w, 512);
  auto blue = std::make_shared<Texture>();
  blue->width = blue->height = 1;
  blue->texels = {glm::vec3(0.1f, 0.2f, 0.9f)};
  const glm::vec3 red(0.9f, 0.1f, 0.1f);
  const double split = 6.0 / 512;  // a grid line of the fine mesh, 3/4 of the way into texel 32
  fine.materials.resize(2);
  fine.materials[0].material.base_color = red;
  fine.materials[1].texture = blue;
  fine.texture = blue;
  for (size_t f = 0; f < fine.triangleCount(); ++f) {
    const glm::uvec3 t = fine.triangles[f];
    const double x = (fine.positions[t.x].x + fine.positions[t.y].x + fine.positions[t.z].x) / 3.0;
    fine.face_materials.push_back(x < split ? 0 : 1);
    for (uint32_t v : {t.x, t.y, t.z})
      fine.corner_uvs.emplace_back((fine.positions[v].x + 0.75f) / 1.5f, (fine.positions[v].y + 0.75f) / 1.5f);
  }
  checkMesh(fine);
  const Chart chart;
  auto surface = FineSurface::build(device(), fine);
  ASSERT_TRUE(surface);
  const BakedLod baked = bakeLod(surface.value(), coarseQuad(chart), 64, 64, 2 * w.a, allMaps());
  const MapLevel color{64, 64, 4, baked.level0[1]};
  for (int j = 0; j < 64; ++j)
    for (int i = 0; i < 64; ++i) {
      glm::dvec2 lo, hi;
      ASSERT_TRUE(chart.texelRect(i, j, 64, 64, lo, hi));
      // The closed form: the share of the texel left of the split.
      const double red_share = std::clamp((split - lo.x) / (hi.x - lo.x), 0.0, 1.0);
      const glm::dvec3 expected = red_share * glm::dvec3(red) + (1 - red_share) * glm::dvec3(blue->texels[0]);
      TexelMoments t;
      t.readChannels(MapKind::Color, color.texel(i, j));
      const glm::dvec3 k = normalizeMoments(t, MapSet{}).color;
      // Whole texels are exact to float storage; the split texel's 4 x 4 strata put 3 of 4
      // columns on the red side, within one column (1/4) of its share.
      const double tolerance =
          red_share > 0 && red_share < 1 ? 0.25 * glm::length(glm::dvec3(red - blue->texels[0])) : 1e-6;
      EXPECT_LT(glm::length(k - expected), tolerance) << i << " " << j;
    }
}

TEST(BakeMaps, MissesAreCountedAndLeaveCoverageHoles) {
  // The fine surface has a square hole under the middle of the quad.
  Waves w;
  w.a = 0.002;
  Mesh fine = fineWaves(w, 64);
  std::vector<glm::uvec3> kept;
  for (const glm::uvec3& t : fine.triangles) {
    const glm::vec3 c = (fine.positions[t.x] + fine.positions[t.y] + fine.positions[t.z]) / 3.0f;
    if (std::abs(c.x) > 0.1f || std::abs(c.y) > 0.1f) kept.push_back(t);
  }
  fine.triangles = kept;
  auto surface = FineSurface::build(device(), fine);
  ASSERT_TRUE(surface);
  const BakedLod baked = bakeLod(surface.value(), coarseQuad(Chart{}), 32, 32, 2 * w.a, allMaps());
  // The hole is 0.2 x 0.2 of the unit quad: 4% of the samples, give or take its jagged edge.
  EXPECT_NEAR(double(baked.misses) / baked.samples, 0.04, 0.01);
  EXPECT_EQ(baked.samples, 32u * 32 * 16);
  const MapLevel m{32, 32, 10, baked.level0[0]};
  EXPECT_EQ(m.texel(16, 16)[0], 0.0f);  // the hole's middle
  EXPECT_EQ(m.texel(2, 2)[0], 1.0f);
}

TEST(BakeMaps, SelectionKeepsOnlyWhatChangesTheShading) {
  BakeOptions o;  // Selection::Auto
  // A flat fine surface under the flat quad: nothing to keep, and no full pass.
  Waves flat;
  flat.a = 0;
  {
    const Mesh fine = fineWaves(flat, 64);
    auto surface = FineSurface::build(device(), fine);
    ASSERT_TRUE(surface);
    const BakedLod baked = bakeLod(surface.value(), coarseQuad(Chart{}), 64, 64, 0.01, o);
    for (const MapDecision& d : baked.decisions) {
      EXPECT_FALSE(d.keep) << mapName(d.kind) << " measured " << d.measured;
      EXPECT_LT(d.measured, 1e-6) << mapName(d.kind);
    }
    for (const auto& level0 : baked.level0) EXPECT_TRUE(level0.empty());
  }
  // The waves: a normal spread to keep; grey everywhere: no colour map.
  {
    const WaveBake b = bakeWaves(Chart{}, o);
    EXPECT_TRUE(b.baked.kept.has(MapKind::NormalMoments));
    EXPECT_FALSE(b.baked.kept.has(MapKind::Color));
    EXPECT_FALSE(b.baked.kept.has(MapKind::ColorNormal));
    EXPECT_FALSE(b.baked.level0[0].empty());
    EXPECT_TRUE(b.baked.level0[1].empty());
    // Widening figure from the closed form's scale: the slope variance along x is
    // (a kx)^2 / 2 = 0.071 (half the squared amplitude), so sqrt(1 + 2 lambda / alpha^2) - 1
    // with alpha = 0.09 is several times 1; far above the 2% threshold.
    EXPECT_GT(b.baked.decisions[0].measured, 1.0);
  }
}

TEST(BakeMaps, TheSameInputGivesTheSameBitsWhateverTheTileOrder) {
  BakeOptions o = allMaps();
  o.gutter = 4;  // the gutters' claims too
  const WaveBake a = bakeWaves(Chart{0.1, 0.9, 0.2, 0.6}, o);
  const WaveBake b = bakeWaves(Chart{0.1, 0.9, 0.2, 0.6}, o);
  for (size_t k = 0; k < 4; ++k) EXPECT_EQ(a.baked.level0[k], b.baked.level0[k]) << k;
  EXPECT_EQ(a.baked.rays, b.baked.rays);
}

}  // namespace
}  // namespace aplod
