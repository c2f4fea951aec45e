// The viewer's screenshot mode: one frame rendered headless (EGL, surfaceless Mesa: no
// display needed) into an 8-bit sRGB PNG.
#pragma once

#include <string>

#include "viewer/view_state.h"

namespace aplod {

struct ScreenshotInfo {
  int lod = 0;
  size_t triangles = 0;
  std::string renderer;  // GL_RENDERER
  // Pixels whose slope covariance had a negative eigenvalue beyond rounding, clamped to
  // positive semi-definite (the maps' precision or filtering; the sweep's
  // clamped_covariances): a clamp a user can hit, so the CLI warns (DESIGN 4.5).
  size_t clamped_pixels = 0;
};

// Draws `state` at width x height and writes it to `path` (through a temporary and a
// rename); the exposure maps the 99th percentile of the covered pixels to 0.85 when
// state.exposure is 0.
Result<ScreenshotInfo> renderScreenshot(const Asset& asset, const ViewState& state, int width, int height,
                                        const std::string& path);

}  // namespace aplod
