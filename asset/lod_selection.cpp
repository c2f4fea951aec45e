#include "asset/lod_selection.h"

#include <algorithm>

#include "asset/manifest.h"

namespace aplod {

double switchSize(double error, const BoundingSphere& sphere, double pixel_error) {
  if (!(error > 0)) return kExactSwitchSize;
  return std::min(kExactSwitchSize, 2 * sphere.radius * pixel_error / error);
}

int selectLod(const AssetManifest& manifest, double size_px) {
  int chosen = 0;
  for (size_t i = 1; i < manifest.lods.size(); ++i)
    if (manifest.lods[i].switch_size_px >= size_px) chosen = static_cast<int>(i);
  return chosen;
}

}  // namespace aplod
