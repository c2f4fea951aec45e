#include "viewer/view_state.h"

#include "asset/camera.h"
#include "asset/lod_selection.h"

namespace aplod {

int lodWithHysteresis(const AssetManifest& m, double size, int current) {
  const int wanted = selectLod(m, size);
  if (current < 0 || current >= static_cast<int>(m.lods.size()) || wanted == current) return wanted;
  auto serves = [&](int lod, double s) {  // lod is the manifest's choice at s
    return selectLod(m, s) == lod;
  };
  if (serves(current, size * 1.1) || serves(current, size / 1.1)) return current;
  return wanted;
}

ViewRenderer::Frame frameOf(const Asset& asset, const ViewState& s, int width, int height) {
  ViewRenderer::Frame f;
  f.camera = viewerCamera(asset.manifest.sphere, Mesh{}, s.azimuth, s.elevation, s.size, width, height);
  f.light = directionFromAngles(s.light_azimuth, s.light_elevation);
  f.variant = s.variant;
  f.material = asset.manifest.material;
  f.roughness_scale = s.roughness_scale;
  f.wireframe = s.wireframe;
  return f;
}

}  // namespace aplod
