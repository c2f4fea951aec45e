// A coarse LOD's atlas as the bake rasterizes it: every triangle's corners in level-0 texels,
// the triangles binned into square tiles, and per texel s x s jittered stratified samples
// (seeded by the texel, so a texel gets the same samples whichever tile, thread or pass
// bakes it), each claimed by the first triangle in index order that covers it.
#pragma once

#include <cstdint>
#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include "mesh/mesh.h"

namespace aplod {

// Texels are baked in square tiles of kTile x kTile, each by one task, every texel from its
// own samples alone: the result does not depend on the order the tiles run in, hence not on
// the thread count either.
inline constexpr int kTile = 32;
inline constexpr uint32_t kNoFace = UINT32_MAX;

// A coarse triangle as the rasterizer sees it.
struct RasterTriangle {
  glm::dvec2 texel[3];       // corner positions in texels: x right, y down (row 0 at the top)
  glm::dvec2 e1, e2;         // texel[1] - texel[0], texel[2] - texel[0]
  double inv_det = 0;        // 1 / cross(e1, e2); 0: no area in the atlas, never sampled
  glm::ivec2 lo{0}, hi{-1};  // the texels its bounding box touches (inclusive)
  glm::dvec3 tangent{0.0};   // world-space dP/du of the atlas, the horizon azimuths' origin
};

// Which texels a pass bakes: every texel (stride 1), or those of the blocks of block x block
// texels whose block coordinates are both stride / 2 modulo stride (map selection's sparse
// pass).
struct TexelMask {
  int stride = 1, block = 1;
  bool covers(int c) const { return stride == 1 || (c / block) % stride == stride / 2; }
};

// The triangle a sample falls in and its barycentrics (b1, b2) there: p = (1 - b1 - b2) t0 +
// b1 t1 + b2 t2; face kNoFace where no triangle covers it.
struct SampleClaim {
  uint32_t face = kNoFace;
  glm::dvec2 bary{0.0};
};

class TexelRaster {
 public:
  // `coarse` must outlive the raster; `samples` per side (s).
  TexelRaster(const Mesh& coarse, int width, int height, int samples);

  int samplesPerTexel() const { return s_ * s_; }
  size_t tileCount() const { return static_cast<size_t>(tiles_x_) * tiles_y_; }
  // The texels of `tile`: [x0, x1) x [y0, y1).
  void tileBounds(size_t tile, int& x0, int& y0, int& x1, int& y1) const;
  bool tileEmpty(size_t tile) const { return tile_start_[tile] == tile_start_[tile + 1]; }
  const RasterTriangle& triangle(uint32_t face) const { return triangles_[face]; }

  // Sample j (of s^2, row by row through the strata) of texel (x, y), in texels.
  glm::dvec2 samplePosition(int x, int y, int j) const;
  // The claims of every sample of the tile's texels that `mask` covers: claims[((y - y0)
  // kTile + (x - x0)) s^2 + j] (kTile^2 s^2 entries; the others stay unclaimed).
  void claimSamples(size_t tile, const TexelMask& mask, std::vector<SampleClaim>& claims) const;

 private:
  void setUpTriangles();
  void binTriangles();

  const Mesh& coarse_;
  int width_, height_, s_;
  std::vector<RasterTriangle> triangles_;
  int tiles_x_ = 0, tiles_y_ = 0;
  std::vector<uint32_t> tile_start_, tile_triangles_;  // CSR: the triangles touching each tile
};

}  // namespace aplod
