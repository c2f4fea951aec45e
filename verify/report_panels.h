// The report's panel per level: the level rendered at one magnified size beside the full
// mesh, its wireframe, its atlas's layout with the charts outlined, previews of its maps,
// and what it costs (triangles, mesh and map bytes) against the sizes at which it is drawn.
// Written as PNGs into the report's images/ folder, each magnified with nearest-neighbour
// so that its pixels can be judged without zooming the browser.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "asset/asset_folder.h"
#include "asset/camera.h"
#include "bake/fine_surface.h"
#include "bake/ray_scene.h"
#include "verify/report_html.h"

namespace aplod {

// The projected size of the panels' renders (the bounding sphere's diameter, in pixels)
// and their magnification in the page.
inline constexpr double kPanelSizePx = 64;
inline constexpr int kPanelMagnification = 4;
// A preview's largest side: the first MIP level of a map no larger than this.
inline constexpr int kPreviewSide = 256;

// The panels of every level of `asset`, seen from `view` under `light`, the full mesh `fine`
// shaded with `material`; images into out_dir/images/.
Result<std::vector<LodPanel>> writeLodPanels(const std::string& out_dir, std::shared_ptr<EmbreeDevice> device,
                                             const Asset& asset, const FineSurface& fine, const Material& material,
                                             const Angles& view, const Angles& light);

}  // namespace aplod
