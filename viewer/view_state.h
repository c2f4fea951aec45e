// What the viewer shows: the view and light directions, the projected size, the variant and
// the display settings, shared by the window and the screenshot mode, and the LOD the
// manifest selects for it.
#pragma once

#include "asset/asset_folder.h"
#include "prefilter/variants.h"
#include "viewer/view_renderer.h"

namespace aplod {

struct ViewState {
  double azimuth = 30, elevation = 30, size = 256;  // degrees; the projected diameter in pixels
  double light_azimuth = 60, light_elevation = 45;
  Variant variant = Variant::Full;
  float roughness_scale = 1, exposure = 3;  // exposure 0: the screenshot picks one
  bool wireframe = false;
  int lod = -1;            // the level shown: -1 the one the manifest selects for `size`, else forced
  bool split = false;      // the full mesh left of a divider, the level right of it
  double split_at = 0.5;   // the divider, as a share of the frame's width
  bool magnifier = false;  // (the window) a nearest-neighbour zoom of the pixels under the cursor
  // Where the frame's centre is, from the bounding sphere's projected centre, as shares of
  // `size` (right, down): the object's own centre once framed (fillFrame).
  double centre_x = 0, centre_y = 0;
};

// Frames the full mesh, seen from the state's view, to fill a width x height frame: sets
// `size` so that its projected bounds take 90% of the frame's width or height, whichever
// binds, and the centre on theirs.
void fillFrame(const Asset& asset, ViewState& state, int width, int height);

// The LOD for `size` with hysteresis: the current one is kept while the size stays within
// 10% beyond its switch sizes, so that a size hovering at a switch does not flicker.
int lodWithHysteresis(const AssetManifest& manifest, double size, int current);
// The level `state` shows: its forced one, else lodWithHysteresis's.
int shownLod(const AssetManifest& manifest, const ViewState& state, int current);

// What the renderer needs from the view state for a width x height frame (linear radiance).
ViewRenderer::Frame frameOf(const Asset& asset, const ViewState& state, int width, int height);

// The viewer's memory model (--max-memory), made before any GL context exists: a linear
// model of the peak resident set of `aplod view --screenshot` with Mesa's llvmpipe (GPU
// memory is host memory there), measured with /usr/bin/time -f %M on the Spot and a
// 442k-triangle bumpy sphere; tests/cli checks it against measured peaks:
//   kBaseBytes               the process with the GL driver: 247 MiB measured;
//   per triangle             every level's mesh as read: 28 bytes measured;
//   per uploaded triangle    a level on the GPU (its corners' attributes, the driver's
//                            copy): 450 bytes measured;
//   the maps                 an uploaded level's, four times their floats (as read, as
//                            uploaded, the driver's copy): 3.4 times measured; the full
//                            mesh's textures three times their texels (RGB floats with MIP
//                            levels, the driver's copy);
//   per pixel                the framebuffer (RGBA floats, flags, depth), its read-back and
//                            the PNG's floats: 56 bytes measured.
namespace view_memory {
inline constexpr uint64_t kBaseBytes = 288ull << 20;
inline constexpr uint64_t kBytesPerTriangle = 40;
inline constexpr uint64_t kBytesPerUploadedTriangle = 512;
inline constexpr uint64_t kMapCopies = 4;
inline constexpr uint64_t kTextureCopies = 3;
inline constexpr uint64_t kBytesPerPixel = 64;
}  // namespace view_memory
// Its estimate for `lods` uploaded (a screenshot's one, or every level a window may show)
// in a width x height frame.
uint64_t estimateViewMemory(const Asset& asset, const std::vector<int>& lods, int width, int height);

}  // namespace aplod
