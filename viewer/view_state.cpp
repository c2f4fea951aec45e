#include "viewer/view_state.h"

#include <cmath>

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

void fillFrame(const Asset& asset, ViewState& s, int width, int height) {
  s.size = 0.9 * std::max(1, std::min(width, height));  // the bounding sphere's
  s.centre_x = s.centre_y = 0;
  if (asset.meshes.empty() || asset.meshes.front().positions.empty()) return;
  // The projected bounds grow with the size (nearly in proportion: the object lies within
  // its sphere, far from the eye): twice scaled to 90% of the frame.
  for (int pass = 0; pass < 2; ++pass) {
    const Camera c = viewerCamera(asset.manifest.sphere, Mesh{}, s.azimuth, s.elevation, s.size, width, height);
    double lo_x = 1e300, hi_x = -1e300, lo_y = 1e300, hi_y = -1e300;
    for (const glm::vec3& p : asset.meshes.front().positions) {
      const glm::dvec3 at = c.project(glm::dvec3(p));
      if (!(at.z > 0)) continue;
      // From the window's centre, where the bounding sphere's centre projects.
      const double x = at.x - 0.5 * width, y = at.y - 0.5 * height;
      lo_x = std::min(lo_x, x), hi_x = std::max(hi_x, x), lo_y = std::min(lo_y, y), hi_y = std::max(hi_y, y);
    }
    if (!(hi_x > lo_x && hi_y > lo_y)) return;
    const double scale = std::min(0.9 * width / (hi_x - lo_x), 0.9 * height / (hi_y - lo_y));
    s.centre_x = 0.5 * (lo_x + hi_x) / s.size, s.centre_y = 0.5 * (lo_y + hi_y) / s.size;
    s.size *= scale;
  }
}

int shownLod(const AssetManifest& manifest, const ViewState& s, int current) {
  if (s.lod >= 0 && s.lod < static_cast<int>(manifest.lods.size())) return s.lod;
  return lodWithHysteresis(manifest, s.size, current);
}

ViewRenderer::Frame frameOf(const Asset& asset, const ViewState& s, int width, int height) {
  ViewRenderer::Frame f;
  f.camera = viewerCamera(asset.manifest.sphere, Mesh{}, s.azimuth, s.elevation, s.size, width, height);
  f.camera.x0 += static_cast<int>(std::lround(s.centre_x * s.size));
  f.camera.y0 += static_cast<int>(std::lround(s.centre_y * s.size));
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
