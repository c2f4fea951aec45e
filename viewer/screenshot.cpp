#include "viewer/screenshot.h"

#include <algorithm>
#include <vector>

#include <GL/glew.h>

#include "asset/lod_selection.h"
#include "util/image_io.h"
#include "viewer/gl_context.h"

namespace aplod {

namespace {

// The exposure that maps the 99th percentile of the covered pixels to 0.85.
float autoExposure(const std::vector<glm::vec4>& pixels) {
  std::vector<float> values;
  for (const glm::vec4& p : pixels)
    if (p.a > 0) values.push_back((p.r + p.g + p.b) / 3);
  if (values.empty()) return 1;
  const size_t k = std::min(values.size() - 1, values.size() * 99 / 100);
  std::nth_element(values.begin(), values.begin() + static_cast<long>(k), values.end());
  return values[k] > 0 ? 0.85f / values[k] : 1.0f;
}

}  // namespace

Result<ScreenshotInfo> renderScreenshot(const Asset& asset, const ViewState& s, int width, int height,
                                        const std::string& path) {
  auto gl = OffscreenGl::create(width, height);
  if (!gl) return gl.error();
  auto renderer = ViewRenderer::create();
  if (!renderer) return renderer.error();
  const int index = shownLod(asset.manifest, s, -1);
  auto lod = GpuLod::upload(asset, index, 16.0f);
  if (!lod) return lod.error();
  glViewport(0, 0, width, height);
  glClearColor(0, 0, 0, 0);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  const ViewRenderer::Frame frame = frameOf(asset, s, width, height);
  if (s.split) {
    std::unique_ptr<GpuLod> full;
    if (index != 0) {
      auto up = GpuLod::upload(asset, 0, 16.0f);
      if (!up) return up.error();
      full = std::move(up).value();
    }
    // The divider in linear radiance, white once tone-mapped at any exposure; alpha 0 keeps
    // it out of the exposure's percentile.
    drawSplit(*renderer.value(), full ? *full : *lod.value(), *lod.value(), frame, s.split_at,
              glm::vec4(1e6f, 1e6f, 1e6f, 0.0f));
  } else {
    renderer.value()->draw(*lod.value(), frame);
  }
  const std::vector<glm::vec4> pixels = gl.value()->readPixels();
  const float exposure = s.exposure > 0 ? s.exposure : autoExposure(pixels);
  std::vector<float> rgb(static_cast<size_t>(width) * height * 3);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      const glm::vec4 p = pixels[static_cast<size_t>(height - 1 - y) * width + x];  // GL rows are bottom-up
      for (int c = 0; c < 3; ++c) rgb[(static_cast<size_t>(y) * width + x) * 3 + c] = srgbEncode(p[c] * exposure);
    }
  if (auto ok = writePng(path, width, height, rgb); !ok) return ok.error();
  const std::vector<float> flags = gl.value()->readFlags();
  const size_t clamped =
      static_cast<size_t>(std::count_if(flags.begin(), flags.end(), [](float f) { return f > 0.5f; }));
  return ScreenshotInfo{index, lod.value()->triangles(), gl.value()->renderer(), clamped};
}

}  // namespace aplod
