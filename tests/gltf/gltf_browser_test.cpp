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

// A surface's asset, its LOD, and what the export must show of it.
struct BrowserCase {
  SurfaceKind kind = SurfaceKind::BumpySphere;
  int resolution = 48;
  int lod = 1;  // -1: the last
  int max_atlas = 4096;
  GltfTextureChoice textures;
  bool anisotropic = false;                // whether that LOD's material has KHR_materials_anisotropy
  glm::dvec2 view{30, 40}, light{50, 55};  // AZ:EL
  const char* label = "";
  // Without three.js's screen-space specular anti-aliasing (the roughness it adds from the
  // derivatives of the vertex normal, which V6 does not model).
  bool no_geometry_roughness = false;
  // Seen at the far end of the LOD's use range (1.1 times the next level's switch size)
  // instead of near its start (0.8 times its own, at most 256 px).
  bool far = false;
  // Also aplod's render of the export made with this choice against the same frame.
  std::optional<GltfTextureChoice> contrast;
};

struct BrowserResult {
  double difference = -1;           // negative after a failed assertion
  double contrast_difference = -1;  // with BrowserCase::contrast
};

// Mean |difference| over mean radiance on the interior pixels (the pixel and its 4
// neighbours covered in aplod's render), both as displayed (clamped to [0, 1], linear).
double frameDifference(const Image& cpu, const DecodedPng& png) {
  const int w = cpu.width, h = cpu.height, channels = png.channels;
  double diff = 0, sum = 0;
  size_t pixels = 0, empty = 0;
  for (int y = 1; y + 1 < h; ++y)
    for (int x = 1; x + 1 < w; ++x) {
      auto covered = [&](int i, int j) { return cpu.coverage[static_cast<size_t>(j) * w + i] > 0.5f; };
      if (!covered(x, y) || !covered(x - 1, y) || !covered(x + 1, y) || !covered(x, y - 1) || !covered(x, y + 1))
        continue;
      const unsigned char* p = png.pixels.data() + (static_cast<size_t>(y) * w + x) * channels;
      if (p[0] == 0 && p[1] == 0 && p[2] == 0) ++empty;
      for (int c = 0; c < 3; ++c) {
        const double a = std::clamp(double(cpu.rgb[static_cast<size_t>(y) * w + x][c]), 0.0, 1.0);
        diff += std::abs(a - srgbToLinear(p[c] / 255.0f));
        sum += a;
      }
      ++pixels;
    }
  EXPECT_GT(pixels, 300u);  // a 25-pixel object has about 400
  EXPECT_LT(empty, pixels / 50) << "three.js drew nothing where aplod sees the object";
  return sum > 0 ? diff / sum : -1;
}

// three.js's frame of one LOD of a surface's asset against aplod's V6 render of it, with
// three.js's default trilinear filtering.
BrowserResult browserDifference(const BrowserCase& c) {
  BrowserResult result;
  test::TempDir dir;
  test::AssetSpec spec;
  spec.min_triangles = 300;
  spec.max_atlas = c.max_atlas;
  EXPECT_TRUE(test::buildSurfaceAsset(dir, c.kind, c.resolution, spec));
  auto asset = readAsset(dir.file("mesh.aplod"));
  EXPECT_TRUE(asset) << asset.error().message;
  if (!asset) return result;
  const int levels = static_cast<int>(asset.value().meshes.size()), lod = c.lod < 0 ? levels - 1 : c.lod;
  EXPECT_GE(levels, 2);
  GltfExportOptions o;
  o.output = dir.file("lod.glb");
  o.generator = "aplod test";
  o.textures = c.textures;
  auto summary = exportGltf(asset.value(), o);
  EXPECT_TRUE(summary);
  if (!summary || levels < 2) return result;
  EXPECT_EQ(summary.value().levels[static_cast<size_t>(lod)].anisotropy, c.anisotropic);

  const AssetManifest& m = asset.value().manifest;
  const size_t i = static_cast<size_t>(lod);
  const double size = c.far && i + 1 < m.lods.size() ? 1.1 * m.lods[i + 1].switch_size_px
                                                     : std::min(0.8 * m.lods[i].switch_size_px, 256.0);
  std::printf("browser,%s,size_px,%.1f\n", c.label, size);
  EXPECT_EQ(selectLod(m, size), lod);
  const Camera camera = makeCamera(m.sphere, asset.value().meshes[0], c.view.x, c.view.y, size, 256);
  const glm::dvec3 light = directionFromAngles(c.light.x, c.light.y);
  auto scene = LodScene::load(test::embreeDevice(), asset.value(), lod, &o.textures);
  EXPECT_TRUE(scene) << scene.error().message;
  if (!scene) return result;
  const Image cpu = scene.value()->render(camera, light, Variant::Gltf, {}, MapFilter::Trilinear);

  nlohmann::json description = {{"glb", o.output},
                                {"lod", lod},
                                {"width", camera.width},
                                {"height", camera.height},
                                {"frame", camera.frame},
                                {"x0", camera.x0},
                                {"y0", camera.y0},
                                {"distance", camera.distance},
                                {"eye", yUp(camera.eye)},
                                {"forward", yUp(camera.forward)},
                                {"up", yUp(camera.up)},
                                {"light", yUp(light)},
                                {"no_geometry_roughness", c.no_geometry_roughness}};
  if (c.textures.ktx2) {  // the LOD's KTX2 files, by texture name
    const std::string tag = "_LOD" + std::to_string(lod) + "_";
    for (const std::string& f : summary.value().files) {
      const std::string file = fs::path(f).filename().string();
      const size_t at = file.find(tag);
      if (at == std::string::npos || fs::path(f).extension() != ".ktx2") continue;
      description["ktx2"][fs::path(file.substr(at + tag.size())).stem().string()] = f;
    }
    EXPECT_TRUE(description.contains("ktx2")) << "no KTX2 file for LOD " << lod;
  }
  std::ofstream(dir.file("scene.json")) << description.dump();
  int status = 0;
  const std::string out = test::runCommand("node '" + (fs::path(APLOD_JS_DIR) / "render.mjs").string() + "' '" +
                                               dir.file("scene.json") + "' '" + dir.file("three.png") + "'",
                                           status);
  EXPECT_EQ(status, 0) << out;
  EXPECT_NE(out.find("\"levels\":" + std::to_string(m.lods.size())), std::string::npos)
      << "the page resolved MSFT_lod into another number of levels: " << out;
  auto png = decodePng(test::readAll(dir.file("three.png")));
  EXPECT_TRUE(png) << png.error().message;
  if (!png || png.value().width != camera.width || png.value().height != camera.height) {
    ADD_FAILURE() << "three.js's frame is not " << camera.width << " x " << camera.height;
    return result;
  }
  EXPECT_NE(out.find(std::string("\"anisotropyMap\":") + (c.anisotropic ? "true" : "false")), std::string::npos)
      << "three.js's material: " << out;
  if (c.textures.ktx2) {
    EXPECT_NE(out.find("\"ktx2\":[\"normalMap\",\"roughnessMap\""), std::string::npos)
        << "the KTX2 textures did not replace the GLB's: " << out;
  }
  if (const char* keep = std::getenv("APLOD_DUMP")) {
    fs::copy_file(dir.file("three.png"), fs::path(keep) / (std::string(c.label) + "-three.png"),
                  fs::copy_options::overwrite_existing);
    std::vector<float> rgb;
    for (const glm::vec3& p : cpu.rgb)
      for (int k = 0; k < 3; ++k) rgb.push_back(linearToSrgb(std::clamp(p[k], 0.0f, 1.0f)));
    (void)writePng((fs::path(keep) / (std::string(c.label) + "-aplod.png")).string(), cpu.width, cpu.height, rgb);
  }

  result.difference = frameDifference(cpu, png.value());
  std::printf("browser,%s,mean_abs_diff_over_mean,%.4f\n", c.label, result.difference);
  if (c.contrast) {
    auto other = LodScene::load(test::embreeDevice(), asset.value(), lod, &*c.contrast);
    EXPECT_TRUE(other) << other.error().message;
    if (!other) return result;
    result.contrast_difference =
        frameDifference(other.value()->render(camera, light, Variant::Gltf, {}, MapFilter::Trilinear), png.value());
    std::printf("browser,%s-contrast,mean_abs_diff_over_mean,%.4f\n", c.label, result.contrast_difference);
  }
  return result;
}

// The tolerance: 0.04, for what three.js does otherwise than the glTF BRDF aplod evaluates:
// its direct specular carries a multiple-scattering energy compensation (1 + F0 (1 / E - 1),
// a few percent at F0 0.04), it adds the vertex normal's screen-space derivative to the
// roughness, its GPU picks MIP levels by its own approximation, and its output is 8 bits.

// The bumpy sphere's LOD 1, seen from 30:40 and lit from 50:55 (in front: no cast shadows
// on a convex LOD, which three.js would not draw without shadow maps). Measured 0.013; a
// bitangent of the wrong sign in aplod's decoding gives 0.18.
TEST(GltfBrowser, ThreeJsShowsWhatTheGltfVariantPredicts) {
  if (!haveTools()) GTEST_SKIP() << "no npm test tools in " << APLOD_JS_DIR << " (scripts/setup.sh test installs them)";
  BrowserCase c;
  c.label = "bumpy-sphere";
  const BrowserResult r = browserDifference(c);
  EXPECT_GE(r.difference, 0);
  EXPECT_LT(r.difference, 0.04);
}

// KHR_materials_anisotropy: the v-grooves' last LOD, a plane whose texels each pool
// grooves of both slopes (strength about 1 across them), which --anisotropy auto gives the
// extension; seen along the grooves from 30 degrees and lit from the mirror direction,
// where the lobe's narrow axis makes the highlight. three.js's anisotropic GGX against
// aplod's emulation of it: measured 0.019, where the isotropic export's render is 0.31
// from the same frame. three.js's screen-space anti-aliasing is off here: at this peak it
// adds roughness from the LOD's vertex normals and takes the frame 0.31 from V6 (a warning
// the README gives: an engine's specular AA adds to baked roughness).
TEST(GltfBrowser, ThreeJsShowsTheAnisotropicLobe) {
  if (!haveTools()) GTEST_SKIP() << "no npm test tools in " << APLOD_JS_DIR << " (scripts/setup.sh test installs them)";
  BrowserCase c;
  c.kind = SurfaceKind::VGrooves, c.resolution = 32, c.lod = -1, c.max_atlas = 512;
  c.anisotropic = true;
  c.view = {90, 30}, c.light = {270, 30}, c.label = "v-grooves";
  c.no_geometry_roughness = true;
  c.contrast = GltfTextureChoice{};
  c.contrast->anisotropy = AnisotropyChoice::Off;
  const BrowserResult r = browserDifference(c);
  EXPECT_GE(r.difference, 0);
  EXPECT_LT(r.difference, 0.04);
  EXPECT_GT(r.contrast_difference, 4 * r.difference)
      << "the isotropic lobe would pass as well: no test of the extension";
}

// --ktx2: the bumpy sphere's LOD 1 with the KTX2 files' MIP levels (made from the moments)
// in place of the GLB's textures, seen at the far end of its use range (25 px, 5 MIP levels
// below the 1024 texels) where the levels differ from 2x2 averages: three.js's frame
// against V6 rendered from the same levels (measured 0.021), and against V6 from the
// engine's own averages (0.037).
TEST(GltfBrowser, ThreeJsSamplesTheKtx2Levels) {
  if (!haveTools()) GTEST_SKIP() << "no npm test tools in " << APLOD_JS_DIR << " (scripts/setup.sh test installs them)";
  BrowserCase c;
  c.textures.ktx2 = true;
  c.far = true;
  c.label = "bumpy-sphere-ktx2";
  c.contrast = GltfTextureChoice{};
  const BrowserResult r = browserDifference(c);
  EXPECT_GE(r.difference, 0);
  EXPECT_LT(r.difference, 0.04);
  EXPECT_GT(r.contrast_difference, 1.3 * r.difference) << "three.js did not sample the moments' levels";
}

}  // namespace
}  // namespace aplod
