// The viewer's window: GLFW (OpenGL 3.3 core) with a Dear ImGui overlay. Drag to orbit,
// wheel to zoom, F1-F4 for 1024, 256, 64 and 16 px, keys 0-5 for the variant, W for
// wireframe, L to force each level in turn (then the manifest's choice again), S for the
// split view (the full mesh left of a divider that a drag moves), M for the magnifier (the
// pixels under the cursor enlarged 8 times with nearest-neighbour), Esc to close; the LOD
// follows the manifest's switch sizes with hysteresis unless forced. An axis gizmo shows
// the source file's axes, and a ground grid lies under the object, perpendicular to its up
// axis.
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
