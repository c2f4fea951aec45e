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
};

// The LOD for `size` with hysteresis: the current one is kept while the size stays within
// 10% beyond its switch sizes, so that a size hovering at a switch does not flicker.
int lodWithHysteresis(const AssetManifest& manifest, double size, int current);

// What the renderer needs from the view state for a width x height frame (linear radiance).
ViewRenderer::Frame frameOf(const Asset& asset, const ViewState& state, int width, int height);

}  // namespace aplod
