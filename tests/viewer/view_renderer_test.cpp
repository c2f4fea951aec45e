#include "viewer/view_renderer.h"

#include <algorithm>
#include <cmath>

#include <GL/glew.h>
#include <gtest/gtest.h>

#include "bake/bake_asset.h"
#include "gen/surfaces.h"
#include "mesh/mesh_io.h"
#include "pipeline/build.h"
#include "tests/asset_support.h"
#include "tests/embree_support.h"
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

// The GPU frame against the CPU LOD renderer's, same camera, light and variant (trilinear
// on both sides).
Difference compareWithCpu(const Asset& asset, double size, glm::dvec3 light, Variant variant, Angles view,
                          int side = 96) {
  const int lod = selectLod(asset.manifest, size);
  const Camera camera =
      viewerCamera(asset.manifest.sphere, asset.meshes[0], view.azimuth, view.elevation, size, side, side);
  auto scene = LodScene::load(test::embreeDevice(), asset, lod);
  EXPECT_TRUE(scene);
  const Image cpu = scene.value()->render(camera, light, variant, {}, MapFilter::Trilinear);

  auto gl = OffscreenGl::create(side, side);
  EXPECT_TRUE(gl) << (gl ? "" : gl.error().message);
  auto renderer = ViewRenderer::create();
  EXPECT_TRUE(renderer) << (renderer ? "" : renderer.error().message);
  auto gpu_lod = GpuLod::upload(asset, lod, 1.0f);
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
    (void)writeImageExr("/tmp/dump_gpu_" + std::to_string(int(size)) + std::to_string(int(variant)) + ".exr", g, {});
    (void)writeImageExr("/tmp/dump_cpu_" + std::to_string(int(size)) + std::to_string(int(variant)) + ".exr", cpu, {});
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

// Every variant on every coarse LOD (each seen just inside its switch size): the GLSL port
// and prefilter/ agree. The light is along the view, so no cast shadow is visible (the GPU
// traces none); what differs is the filtering (the hardware's derivatives and MIP level
// against the CPU's ray differentials), float against double, and the few pixels whose
// centre lies on an edge between a dark bump and bright ground, which one renderer gives
// to each side. Tolerances: mean 4%, 95th percentile 8% of the mean radiance.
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
      const Difference d =
          compareWithCpu(b->asset, size, directionFromAngles(view.azimuth, view.elevation), variant, view);
      EXPECT_GT(d.pixels, 100u) << size;
      EXPECT_LT(d.mean, 0.04) << variantId(variant) << " at " << size << " px (LOD " << lod << ")";
      EXPECT_LT(d.p95, 0.08) << variantId(variant) << " at " << size << " px (LOD " << lod << ")";
      if (std::getenv("APLOD_DUMP"))
        std::printf("LOD %zu %s: mean %.4f p95 %.4f over %zu px\n", lod, std::string(variantId(variant)).c_str(),
                    d.mean, d.p95, d.pixels);
      ++compared;
    }
  }
  EXPECT_GE(compared, 12);
}

}  // namespace
}  // namespace aplod
