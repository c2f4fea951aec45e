#include "viewer/screenshot.h"

#include <filesystem>

#include <gtest/gtest.h>

#include "asset/lod_selection.h"
#include "asset/map_file.h"
#include "tests/asset_support.h"
#include "tests/embree_support.h"
#include "tests/test_support.h"
#include "verify/lod_renderer.h"

namespace aplod {
namespace {

namespace fs = std::filesystem;

// Sets the covariance of the normals along the stored frame's tangent (prefilter/storage.h)
// of every normal_moments texel of LOD `index` to -0.3: it becomes indefinite (more than
// filtering neighbouring texels gives back), as a bad bake or an edited map would leave it.
void makeNormalMomentsIndefinite(const Asset& asset, int index) {
  for (const MapEntry& e : asset.manifest.lods[static_cast<size_t>(index)].maps) {
    if (e.name != mapName(MapKind::NormalMoments)) continue;
    const std::string path = (fs::path(asset.folder) / e.file).string();
    auto file = readMapFile(path, e.channels);
    ASSERT_TRUE(file) << file.error().message;
    const auto at = [&](const char* name) {
      return std::find(e.channels.begin(), e.channels.end(), name) - e.channels.begin();
    };
    const long coverage = at("coverage"), s_tt = at("s.tt");
    ASSERT_LT(s_tt, static_cast<long>(e.channels.size()));
    for (MapLevel& level : file.value().levels)
      for (size_t t = 0; t < level.texels.size(); t += static_cast<size_t>(level.channels)) {
        float* texel = &level.texels[t];
        texel[s_tt] = -0.3f * texel[coverage];  // premultiplied, like every channel
      }
    ASSERT_TRUE(writeMapFile(path, file.value().levels, e.channels, file.value().half));
  }
  test::recordFilesAgain(asset.folder);
}

// The screenshot counts the pixels whose shading clamped a slope covariance (DESIGN 4.5:
// the CLI warns): none on an asset as built, and on one whose normal moments were made
// indefinite as many as the CPU LOD renderer counts, up to 3% (the light is along the
// view, so no pixel is in the CPU's cast shadow; the renderers give a few edge pixels to
// different faces).
TEST(Screenshot, CountsThePixelsWhoseCovarianceWasClamped) {
  test::TempDir dir;
  ASSERT_TRUE(test::buildSurfaceAsset(dir, SurfaceKind::TwoToneBumps, 64));
  ViewState state;
  state.variant = Variant::Moments;
  state.light_azimuth = state.azimuth, state.light_elevation = state.elevation;
  constexpr int kSide = 96;
  auto cpuClamped = [&](const Asset& asset) {
    auto scene = LodScene::load(test::embreeDevice(), asset, selectLod(asset.manifest, state.size));
    EXPECT_TRUE(scene);
    const ViewRenderer::Frame frame = frameOf(asset, state, kSide, kSide);
    ShadingStats stats;
    (void)scene.value()->render(frame.camera, frame.light, state.variant, {}, MapFilter::Anisotropic, &stats);
    return stats.clamped_covariances;
  };

  auto built = readAsset(dir.file("mesh.aplod"));
  ASSERT_TRUE(built) << built.error().message;
  state.size = 0.9 * built.value().manifest.lods[1].switch_size_px;  // LOD 1, which has maps
  ASSERT_EQ(selectLod(built.value().manifest, state.size), 1);
  auto shot = renderScreenshot(built.value(), state, kSide, kSide, dir.file("built.png"));
  ASSERT_TRUE(shot) << shot.error().message;
  EXPECT_EQ(shot.value().clamped_pixels, 0u);
  EXPECT_EQ(cpuClamped(built.value()), 0u);

  fs::copy(dir.file("mesh.aplod"), dir.file("edited.aplod"), fs::copy_options::recursive);
  auto edited = readAsset(dir.file("edited.aplod"));
  ASSERT_TRUE(edited) << edited.error().message;
  makeNormalMomentsIndefinite(edited.value(), 1);
  edited = readAsset(dir.file("edited.aplod"));  // with the record of the edited files
  ASSERT_TRUE(edited) << edited.error().message;
  shot = renderScreenshot(edited.value(), state, kSide, kSide, dir.file("edited.png"));
  ASSERT_TRUE(shot) << shot.error().message;
  const size_t cpu = cpuClamped(edited.value());
  EXPECT_GT(cpu, 0u);
  EXPECT_NEAR(static_cast<double>(shot.value().clamped_pixels), static_cast<double>(cpu), 0.03 * cpu)
      << "gpu " << shot.value().clamped_pixels << ", cpu " << cpu;
}

}  // namespace
}  // namespace aplod
