// The viewer's window: GLFW (OpenGL 3.3 core) with a Dear ImGui overlay. Drag to orbit,
// wheel to zoom, F1-F4 for 1024, 256, 64 and 16 px, keys 0-5 for the variant, W for
// wireframe, Esc to close; the LOD follows the manifest's switch sizes with hysteresis.
#pragma once

#include <string>

#include "viewer/view_state.h"

namespace aplod {

// Runs the window until it is closed, or for `frames` frames when frames > 0; with
// `capture`, the last of those frames (overlay included) is written there as a PNG.
// Errors say what could not be opened (no display: the screenshot mode needs none).
Result<void> runWindow(const Asset& asset, ViewState state, int width, int height, long long frames,
                       const std::string& capture);

}  // namespace aplod
