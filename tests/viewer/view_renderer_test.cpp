#include "viewer/view_renderer.h"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include <GL/glew.h>
#include <gtest/gtest.h>

#include "bake/bake_asset.h"
#include "gen/surfaces.h"
#include "mesh/mesh_io.h"
#include "pipeline/build.h"
#include "tests/asset_support.h"
#include "tests/embree_support.h"
#include "tests/gltf/gltf_support.h"
#include "tests/test_support.h"
#include "util/image_io.h"
#include "verify/lod_renderer.h"
#include "verify/reference_renderer.h"
#include "verify/sweep.h"
#include "viewer/gl_context.h"

namespace aplod {
namespace {

struct Built {
  test::TempDir dir;
  Asset asset;
};

std::unique_ptr<Built> build(SurfaceKind kind, int resolution, float roughness) {
  auto b = std::make_unique<Built>();
  test::AssetSpec spec;
  spec.roughness = roughness;
  (void)test::buildSurfaceAsset(b->dir, kind, resolution, spec);
  auto asset = readAsset(b->dir.file("mesh.aplod"));
  EXPECT_TRUE(asset) << (asset ? "" : asset.error().message);
  if (asset) b->asset = std::move(asset).value();
  return b;
}

struct Difference {
  double mean = 0, p95 = 0;  // of |gpu - cpu| / mean cpu, over the pixels both cover
  size_t pixels = 0;
};

// The map filters a frame is compared at: the GPU's anisotropy and the CPU's filter.
struct Filtering {
  float anisotropy;
  MapFilter cpu;
};

// The GPU frame against the CPU LOD renderer's, same camera, light and variant.
Difference compareWithCpu(const Asset& asset, double size, glm::dvec3 light, Variant variant, Angles view,
                          Filtering filtering, int side = 96, const CastShadowOptions& cpu_shadows = {},
                          bool gpu_shadows = true) {
  const int lod = selectLod(asset.manifest, size);
  const Camera camera =
      viewerCamera(asset.manifest.sphere, asset.meshes[0], view.azimuth, view.elevation, size, side, side);
  auto scene = LodScene::load(test::embreeDevice(), asset, lod);
  EXPECT_TRUE(scene);
  const Image cpu = scene.value()->render(camera, light, variant, {}, filtering.cpu, nullptr, cpu_shadows);

  auto gl = OffscreenGl::create(side, side);
  EXPECT_TRUE(gl) << (gl ? "" : gl.error().message);
  auto renderer = ViewRenderer::create();
  EXPECT_TRUE(renderer) << (renderer ? "" : renderer.error().message);
  auto gpu_lod = GpuLod::upload(asset, lod, filtering.anisotropy);
  EXPECT_TRUE(gpu_lod) << (gpu_lod ? "" : gpu_lod.error().message);
  if (!gl || !renderer || !gpu_lod) return {};
  glViewport(0, 0, side, side);
  glClearColor(0, 0, 0, 0);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  ViewRenderer::Frame frame;
  frame.camera = camera;
  frame.light = light;
  frame.variant = variant;
  frame.material = asset.manifest.material;
  frame.shadows = gpu_shadows;
  renderer.value()->draw(*gpu_lod.value(), frame);
  const std::vector<glm::vec4> pixels = gl.value()->readPixels();

  if (std::getenv("APLOD_DUMP")) {
    Image g(side, side);
    for (int y = 0; y < side; ++y)
      for (int x = 0; x < side; ++x) {
        const glm::vec4 p = pixels[static_cast<size_t>(side - 1 - y) * side + x];
        g.rgb[static_cast<size_t>(y) * side + x] = glm::vec3(p);
        g.coverage[static_cast<size_t>(y) * side + x] = p.a;
      }
    const std::string name = std::to_string(int(size)) + std::to_string(int(variant)) + "_" +
                             std::to_string(int(filtering.anisotropy)) + "x.exr";
    const std::filesystem::path dir = std::getenv("APLOD_DUMP");  // a folder for the frames
    (void)writeImageExr((dir / ("gpu_" + name)).string(), g, {});
    (void)writeImageExr((dir / ("cpu_" + name)).string(), cpu, {});
  }
  std::vector<double> diffs;
  double mean = 0;
  size_t n = 0;
  for (int y = 0; y < side; ++y)
    for (int x = 0; x < side; ++x) {
      const size_t i = static_cast<size_t>(y) * side + x;
      if (cpu.coverage[i] < 1) continue;
      mean += (cpu.rgb[i].x + cpu.rgb[i].y + cpu.rgb[i].z) / 3, ++n;
    }
  mean /= std::max<size_t>(n, 1);
  for (int y = 0; y < side; ++y)
    for (int x = 0; x < side; ++x) {
      const size_t i = static_cast<size_t>(y) * side + x;
      const glm::vec4 g = pixels[static_cast<size_t>(side - 1 - y) * side + x];  // GL rows are bottom-up
      if (cpu.coverage[i] < 1 || g.a < 1) continue;
      const glm::vec3 d = glm::abs(glm::vec3(g) - cpu.rgb[i]);
      diffs.push_back((d.x + d.y + d.z) / 3 / std::max(mean, 1e-30));
    }
  Difference out;
  out.pixels = diffs.size();
  if (diffs.empty()) return out;
  for (double d : diffs) out.mean += d;
  out.mean /= diffs.size();
  std::sort(diffs.begin(), diffs.end());
  out.p95 = diffs[diffs.size() * 95 / 100];
  return out;
}

// The viewer's filter, 16x anisotropic (screenshot.cpp, window.cpp), against the CPU's
// model of such a filter, MapFilter::Anisotropic: up to 16 trilinear probes along the
// footprint's major axis at the level of its minor one. llvmpipe's anisotropic path (Mesa
// 22.3) reads a single MIP level instead, the one below the minor axis' (a footprint of
// 3 x 3 texels reads level 1, where trilinear blends levels 1 and 2 at 1.58), so it keeps
// up to a level more of the bumps than the CPU: mean 3.5-11% of the mean radiance, 95th
// percentile 10-32% (LOD 2-1), against 0.2-1.2% and 0.8-2.2% for plain trilinear on both
// sides, which is also compared: it holds the shading, the map layout and the camera to
// what the filters leave.
constexpr Filtering kViewerFiltering{16.0f, MapFilter::Anisotropic};
constexpr double kViewerMean = 0.14;  // measured at most 0.11: llvmpipe's single-level filter; margin 1.3
// Measured at most 0.32 (0.25 with the simplifier before its ranking in passes: LOD 1's
// error fell 6%, so its atlas is finer and the single level keeps more bumps); margin 1.3.
constexpr double kViewerP95 = 0.42;
constexpr Filtering kTrilinear{1.0f, MapFilter::Trilinear};
// Measured at most 0.015 (0.012 before the gutters held the surface: the CPU lowers the
// level where taps mix two charts' gutters, the GPU does not): derivatives, MIP level
// rounding; margin 1.45.
constexpr double kTrilinearMean = 0.022;
constexpr double kTrilinearP95 = 0.034;           // measured at most 0.024; margin 1.4
constexpr CastShadowOptions kCentreRay{1, true};  // the CPU's binary shadow: one ray per pixel
constexpr double kShadowMean =
    0.045;  // measured 0.032: the map's texels and its slope allowance against rays; margin 1.4

// Every variant on every coarse LOD (each seen just inside its switch size): the GLSL port
// and prefilter/ agree. The light is along the view, so no cast shadow is visible: the
// CPU's pixel-centre ray alone sees that, and the GPU's shadow map must not shadow the
// surface itself (acne); what differs is the filtering (the hardware's derivatives and MIP level
// against the CPU's ray differentials), float against double, and the few pixels whose
// centre lies on an edge between a dark bump and bright ground, which one renderer gives
// to each side. The shading itself is compared to float precision in
// shader_variants_test.cpp.
TEST(ViewRenderer, MatchesTheCpuLodRendererForEveryVariant) {
  const auto b = build(SurfaceKind::TwoToneBumps, 64, 0.5f);
  const Angles view{30, 50};
  int compared = 0;
  for (size_t lod = 1; lod < b->asset.manifest.lods.size(); ++lod) {
    const double size = 0.9 * b->asset.manifest.lods[lod].switch_size_px;
    if (size > 200) continue;  // an exact level: the next one down is compared
    ASSERT_EQ(selectLod(b->asset.manifest, size), static_cast<int>(lod));
    ASSERT_FALSE(b->asset.manifest.lods[lod].maps.empty());
    for (Variant variant : kVariants) {
      const glm::dvec3 light = directionFromAngles(view.azimuth, view.elevation);
      const std::string where =
          std::string(variantId(variant)) + " at " + std::to_string(size) + " px (LOD " + std::to_string(lod) + ")";
      const Difference d = compareWithCpu(b->asset, size, light, variant, view, kViewerFiltering, 96, kCentreRay);
      const Difference t = compareWithCpu(b->asset, size, light, variant, view, kTrilinear, 96, kCentreRay);
      std::printf("figure,viewer_cpu,%s,%zu,%.4f,%.4f\n", std::string(variantId(variant)).c_str(), lod, d.mean, d.p95);
      std::printf("figure,viewer_cpu_trilinear,%s,%zu,%.4f,%.4f\n", std::string(variantId(variant)).c_str(), lod,
                  t.mean, t.p95);
      EXPECT_GT(d.pixels, 100u) << where;
      EXPECT_LT(d.mean, kViewerMean) << where;
      EXPECT_LT(d.p95, kViewerP95) << where;
      EXPECT_LT(t.mean, kTrilinearMean) << where << ", trilinear";
      EXPECT_LT(t.p95, kTrilinearP95) << where << ", trilinear";
      ++compared;
    }
  }
  EXPECT_GE(compared, 12);
}

// Two materials under the maps (test::writeTwoMaterialObj on the bumpy sphere: half rough
// metal, half glossy paint): the GPU reads the material map's two textures and shades
// each footprint's two base lobes and its E[m k] as the CPU does, to the trilinear bounds.
TEST(ViewRenderer, TheMaterialMapMatchesTheCpu) {
  test::TempDir dir;
  const auto asset = test::buildFileAsset(dir, test::writeTwoMaterialSurface(dir, SurfaceKind::BumpySphere, 48));
  ASSERT_TRUE(asset);
  const AssetManifest& m = asset->manifest;
  ASSERT_GE(m.lods.size(), 2u);
  const size_t lod = m.lods.size() - 1;
  std::string skipped;
  for (const SkippedMap& k : m.lods[lod].skipped) skipped += k.map + ": " + k.reason + "; ";
  ASSERT_TRUE(test::findMap(m.lods[lod], MapKind::Material)) << skipped;
  const double size = 0.9 * m.lods[lod].switch_size_px;
  const Angles view{30, 50};
  const glm::dvec3 light = directionFromAngles(view.azimuth, view.elevation);
  for (Variant variant : {Variant::NormalMap, Variant::Moments, Variant::Full}) {
    const Difference t = compareWithCpu(*asset, size, light, variant, view, kTrilinear, 96, kCentreRay);
    std::printf("figure,viewer_cpu_material,%s,%.4f,%.4f\n", std::string(variantId(variant)).c_str(), t.mean, t.p95);
    EXPECT_GT(t.pixels, 100u) << variantId(variant);
    EXPECT_LT(t.mean, kTrilinearMean) << variantId(variant);
    EXPECT_LT(t.p95, kTrilinearP95) << variantId(variant);
  }
}

// The full mesh's input normal map and roughness texture (test::writeNormalMappedGrid): the
// GPU turns the normal in the corner tangents' frame and scales the roughness as the CPU's
// FineSurface and materialAt do. The map is magnified
// (128 texels over about 180 pixels), so the GPU's level 0 and the CPU's bilinear lookup
// read the same texels; they agree to the trilinear bound, where the flat plane alone
// would differ by the bumps' whole contrast (the CPU frame's relative spread, checked).
TEST(ViewRenderer, TheFullMeshsNormalMapMatchesTheCpu) {
  test::TempDir dir;
  const auto asset = test::buildFileAsset(dir, test::writeNormalMappedGrid(dir, true), 1000000);  // LOD 0 alone
  ASSERT_TRUE(asset);
  ASSERT_TRUE(asset->meshes[0].normal_map);
  ASSERT_TRUE(asset->meshes[0].material_maps.roughness) << "and its roughness texture";
  const Angles view{30, 60};
  const glm::dvec3 light = directionFromAngles(80, 45);
  const Difference d = compareWithCpu(*asset, 256, light, Variant::Full, view, kTrilinear, 256, kCentreRay);
  std::printf("figure,viewer_cpu_normal_map,%.4f,%.4f\n", d.mean, d.p95);
  EXPECT_GT(d.pixels, 10000u);
  EXPECT_LT(d.mean, kTrilinearMean);
  EXPECT_LT(d.p95, kTrilinearP95);
  // The bumps are there: without the map the plane would be one radiance.
  auto scene = LodScene::load(test::embreeDevice(), *asset, 0);
  ASSERT_TRUE(scene);
  const Camera camera =
      viewerCamera(asset->manifest.sphere, asset->meshes[0], view.azimuth, view.elevation, 256, 256, 256);
  const Image cpu = scene.value()->render(camera, light, Variant::Full, {}, kTrilinear.cpu, nullptr, kCentreRay);
  double sum = 0, sum_sq = 0;
  size_t n = 0;
  for (size_t i = 0; i < cpu.rgb.size(); ++i)
    if (cpu.coverage[i] >= 1) {
      const double r = cpu.rgb[i].x;
      sum += r, sum_sq += r * r, ++n;
    }
  const double mean = sum / double(n);
  EXPECT_GT(std::sqrt(sum_sq / double(n) - mean * mean) / mean, 0.1) << "the bumps' contrast";
}

// Cast shadows: the terrain's hills under a low light. The GPU's shadow map, filtered over
// each pixel's footprint, against the CPU's sub-pixel shadow rays (both against the LOD):
// they agree where the GPU without its shadow map is far off (without cast shadows the two
// agree to kTrilinearMean: the test above).
TEST(ViewRenderer, CastShadowsMatchTheCpuLodRenderersFilteredShadowRays) {
  const auto b = build(SurfaceKind::Terrain, 64, 0.5f);
  const Angles view{30, 50};
  const glm::dvec3 light = directionFromAngles(200, 14);
  const int lod = 1;
  const double size = 0.9 * b->asset.manifest.lods[lod].switch_size_px;
  ASSERT_EQ(selectLod(b->asset.manifest, size), lod);
  CastShadowOptions filtered;  // the sweep's: 4 x 4 sub-pixel rays where a first 2 x 2 disagree
  const Difference shadowed = compareWithCpu(b->asset, size, light, Variant::Coarse, view, kTrilinear, 128, filtered);
  const Difference unshadowed =
      compareWithCpu(b->asset, size, light, Variant::Coarse, view, kTrilinear, 128, filtered, false);
  std::printf("figure,viewer_shadows,%.4f,%.4f,%.4f,%.4f\n", shadowed.mean, shadowed.p95, unshadowed.mean,
              unshadowed.p95);
  EXPECT_GT(shadowed.pixels, 2000u);
  EXPECT_GT(unshadowed.mean, 0.1) << "the scene must have cast shadows to compare";
  EXPECT_LT(shadowed.mean, kShadowMean);
  EXPECT_LT(shadowed.mean, 0.35 * unshadowed.mean);  // measured 0.24
}

}  // namespace
}  // namespace aplod
