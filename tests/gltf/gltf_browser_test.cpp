// The export in a real browser: three.js (GLTFLoader, MeshStandardMaterial) in headless
// Chromium renders the exported GLB (tests/gltf/js/render.mjs), and the frame is compared
// with aplod's CPU render of the `gltf` variant (V6) at the same camera and light.
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "gltf/gltf_export.h"
#include "gltf/gltf_mesh.h"
#include "prefilter/color.h"
#include "tests/asset_support.h"
#include "tests/gltf/gltf_support.h"
#include "util/image_io.h"
#include "verify/lod_renderer.h"

namespace aplod {
namespace {

namespace fs = std::filesystem;

bool haveTools() {
  const bool ok = fs::exists(fs::path(APLOD_JS_DIR) / "node_modules" / "playwright-core") &&
                  fs::exists(fs::path(APLOD_JS_DIR) / "node_modules" / "three") && fs::exists("/usr/bin/chromium");
  if (!ok && std::getenv("APLOD_REQUIRE_JS")) ADD_FAILURE() << "no three.js, playwright-core or chromium";
  return ok;
}

std::vector<double> yUp(glm::dvec3 v) {
  const glm::dvec3 w = zUpToYUp(v);
  return {w.x, w.y, w.z};
}

// The bumpy sphere's LOD 1, seen from 30:40 and lit from 50:55 (in front: no cast shadows
// on a convex LOD, which three.js would not draw without shadow maps), with three.js's
// default trilinear filtering.
TEST(GltfBrowser, ThreeJsShowsWhatTheGltfVariantPredicts) {
  if (!haveTools()) GTEST_SKIP() << "no npm test tools in " << APLOD_JS_DIR << " (scripts/setup.sh test installs them)";
  test::TempDir dir;
  test::AssetSpec spec;
  spec.min_triangles = 300;
  ASSERT_TRUE(test::buildSurfaceAsset(dir, SurfaceKind::BumpySphere, 48, spec));
  auto asset = readAsset(dir.file("mesh.aplod"));
  ASSERT_TRUE(asset) << asset.error().message;
  ASSERT_GE(asset.value().meshes.size(), 3u);
  GltfExportOptions o;
  o.output = dir.file("sphere.glb");
  o.generator = "aplod test";
  ASSERT_TRUE(exportGltf(asset.value(), o));

  const AssetManifest& m = asset.value().manifest;
  const double size = 0.8 * m.lods[1].switch_size_px;
  ASSERT_EQ(selectLod(m, size), 1);
  const Camera camera = makeCamera(m.sphere, asset.value().meshes[0], 30, 40, size, 256);
  const glm::dvec3 light = directionFromAngles(50, 55);
  auto scene = LodScene::load(test::embreeDevice(), asset.value(), 1, true);
  ASSERT_TRUE(scene) << scene.error().message;
  const Image cpu = scene.value()->render(camera, light, Variant::Gltf, {}, MapFilter::Trilinear);

  const nlohmann::json description = {{"glb", o.output},        {"lod", 1},
                                      {"width", camera.width},  {"height", camera.height},
                                      {"frame", camera.frame},  {"x0", camera.x0},
                                      {"y0", camera.y0},        {"distance", camera.distance},
                                      {"eye", yUp(camera.eye)}, {"forward", yUp(camera.forward)},
                                      {"up", yUp(camera.up)},   {"light", yUp(light)}};
  std::ofstream(dir.file("scene.json")) << description.dump();
  int status = 0;
  const std::string out = test::runCommand("node '" + (fs::path(APLOD_JS_DIR) / "render.mjs").string() + "' '" +
                                               dir.file("scene.json") + "' '" + dir.file("three.png") + "'",
                                           status);
  ASSERT_EQ(status, 0) << out;
  EXPECT_NE(out.find("\"levels\":" + std::to_string(m.lods.size())), std::string::npos)
      << "the page resolved MSFT_lod into another number of levels: " << out;
  auto png = decodePng(test::readAll(dir.file("three.png")));
  ASSERT_TRUE(png) << png.error().message;
  ASSERT_EQ(png.value().width, camera.width);
  ASSERT_EQ(png.value().height, camera.height);

  // Interior pixels (the pixel and its 4 neighbours covered in aplod's render): mean
  // |difference| over mean radiance, both as displayed (clamped to [0, 1], linear).
  const int w = camera.width, h = camera.height, channels = png.value().channels;
  double diff = 0, sum = 0;
  size_t pixels = 0, empty = 0;
  for (int y = 1; y + 1 < h; ++y)
    for (int x = 1; x + 1 < w; ++x) {
      auto covered = [&](int i, int j) { return cpu.coverage[static_cast<size_t>(j) * w + i] > 0.5f; };
      if (!covered(x, y) || !covered(x - 1, y) || !covered(x + 1, y) || !covered(x, y - 1) || !covered(x, y + 1))
        continue;
      const unsigned char* p = png.value().pixels.data() + (static_cast<size_t>(y) * w + x) * channels;
      if (p[0] == 0 && p[1] == 0 && p[2] == 0) ++empty;
      for (int c = 0; c < 3; ++c) {
        const double a = std::clamp(double(cpu.rgb[static_cast<size_t>(y) * w + x][c]), 0.0, 1.0);
        const double b = srgbToLinear(p[c] / 255.0f);
        diff += std::abs(a - b);
        sum += a;
      }
      ++pixels;
    }
  ASSERT_GT(pixels, 1000u);
  EXPECT_LT(empty, pixels / 50) << "three.js drew nothing where aplod sees the object";
  const double relative = diff / sum;
  std::printf("browser,interior_pixels,%zu,mean_abs_diff_over_mean,%.4f\n", pixels, relative);
  // Measured 0.013. Allowed: 0.04, for what three.js does otherwise than the glTF BRDF aplod
  // evaluates: its diffuse keeps the 4% that glTF's takes out as Fresnel reflectance (F0
  // 0.04), it adds the normal's screen-space derivative to the roughness, and its output is
  // 8 bits. A bitangent of the wrong sign in aplod's decoding gives 0.18.
  EXPECT_LT(relative, 0.04);
}

}  // namespace
}  // namespace aplod
