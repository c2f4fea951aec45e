#include "viewer/view_state.h"

#include "asset/camera.h"
#include "asset/lod_selection.h"
#include "mesh/texture.h"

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

uint64_t estimateViewMemory(const Asset& asset, const std::vector<int>& lods, int width, int height) {
  using namespace view_memory;
  uint64_t bytes = kBaseBytes + kBytesPerPixel * uint64_t(std::max(0, width)) * uint64_t(std::max(0, height));
  for (const AssetLod& l : asset.manifest.lods) bytes += kBytesPerTriangle * l.triangles;
  for (int lod : lods) {
    const AssetLod& l = asset.manifest.lods.at(static_cast<size_t>(lod));
    bytes += kBytesPerUploadedTriangle * l.triangles + kMapCopies * l.mapFloatBytes();
    if (lod == 0 && !asset.meshes.empty()) bytes += kTextureCopies * textureBytes(asset.meshes.front());
  }
  return bytes;
}

}  // namespace aplod
