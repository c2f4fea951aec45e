// A coarse LOD's atlas as the bake rasterizes it: every triangle's corners in level-0 texels,
// the triangles binned into square tiles, and per texel s x s jittered stratified samples
// (seeded by the texel, so a texel gets the same samples whichever tile, thread or pass
// bakes it), each claimed by the first triangle in index order that covers it.
//
// Seam-aware gutters: a sample no triangle covers but within `gutter` texels of one is
// claimed by the surface continued across that triangle's nearest edge: the triangle on the
// other side of the edge in 3D, unfolded into this chart's texels about the shared edge
// (its third corner placed by the 3D triangle's shape, at the chart's scale along that
// edge), its barycentrics extended past its own edges where the sample lies beyond them.
// An edge with no neighbour (the mesh's border) continues the triangle's own plane. A
// filter whose footprint crosses the chart's border so reads the surface there, not an
// empty gutter, at level 0 and at every MIP level whose texels stay within the gutter.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include "mesh/mesh.h"
#include "util/random.h"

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
  glm::dvec2 edge[3]{};      // texel[k + 1] - texel[k] (mod 3)
  double inv_edge2[3]{};     // 1 / |edge[k]|^2, 0 for an edge of no length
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
  // In a gutter: the chart's triangle the sample continues, whose atlas tangent orients its
  // horizon azimuths (the chart's frame); kNoFace: `face` itself.
  uint32_t chart_face = kNoFace;
  glm::dvec2 bary{0.0};  // may be outside [0, 1] in a gutter
};
// (24 bytes: a tile's claims, up to kTile^2 s^2 of them, are written and read once per tile.)
static_assert(sizeof(SampleClaim) == 24);

// A tile's claims as TexelRaster::claimSamples leaves them, and its room for making them:
// reused tile after tile, so that a tile allocates nothing and clears only what it reaches.
class TileClaims {
 public:
  // The claims of the s^2 samples of the tile's texel i = (y - y0) kTile + (x - x0), or null
  // where no triangle's box (nor, with gutters, a triangle within the gutter) reaches the
  // texel: none of its samples is claimed.
  const SampleClaim* texel(size_t i) const { return reached_[i] ? &claims_[i * count_] : nullptr; }

 private:
  friend class TexelRaster;
  size_t count_ = 0;                 // samples per texel
  std::vector<SampleClaim> claims_;  // claims_[i s^2 + j], set where reached_[i]
  std::vector<glm::dvec2> points_;   // the samples' positions (texels), the same
  std::vector<uint8_t> reached_;
  // The gutter's candidate triangles of each texel, in index order: texel i's are
  // near_faces_[near_start_[i], near_start_[i + 1]).
  struct Near {
    uint32_t texel, face;
    double distance;  // from the texel's centre to the face
  };
  std::vector<Near> near_pairs_;  // in the triangles' order
  std::vector<uint32_t> near_start_, near_faces_;
};

class TexelRaster {
 public:
  // `coarse` must outlive the raster; `samples` per side (s); `gutter` in level-0 texels.
  TexelRaster(const Mesh& coarse, int width, int height, int samples, int gutter = 0);

  int samplesPerTexel() const { return s_ * s_; }
  // Sample j (of s^2) of texel (x, y), in texels: in [x, x + 1) x [y, y + 1).
  glm::dvec2 samplePoint(int x, int y, int j) const { return jitteredSample(texelKey(x, y), x, y, j); }
  size_t tileCount() const { return static_cast<size_t>(tiles_x_) * tiles_y_; }
  // The texels of `tile`: [x0, x1) x [y0, y1).
  void tileBounds(size_t tile, int& x0, int& y0, int& x1, int& y1) const;
  // Whether claimSamples would claim no sample of the tile: no triangle's box touches it, nor
  // (with `gutter`) comes within the gutter of it.
  bool tileEmpty(size_t tile, bool gutter) const;
  const RasterTriangle& triangle(uint32_t face) const { return triangles_[face]; }

  // The claims of every sample of the tile's texels that `mask` covers (the others stay
  // unclaimed), with the gutter's where `gutter`.
  void claimSamples(size_t tile, const TexelMask& mask, TileClaims& claims, bool gutter = true) const;

 private:
  // Sample j (of s^2, row by row through the strata) of texel (x, y), in texels, from the
  // texel's seed `key` = texelKey(x, y) (hashed once per texel).
  static uint64_t texelKey(int x, int y);
  glm::dvec2 jitteredSample(uint64_t key, int x, int y, int j) const {
    const uint64_t h = splitmix(key + static_cast<uint64_t>(j));
    const double jx = unitInterval(h), jy = unitInterval(splitmix(h));
    return glm::dvec2(x + (stratum_[j].x + jx) / s_, y + (stratum_[j].y + jy) / s_);
  }
  void setUpTriangles();
  void binTriangles();
  // Per face and edge k (corner k to k + 1): the face beyond it in 3D, or kNoFace.
  std::vector<uint32_t> findNeighbours() const;
  // unfolded_ from those neighbours.
  void unfoldNeighbours(const std::vector<uint32_t>& across);
  // The tiles whose triangles may lie within the gutter of the texels [x0, x1) x [y0, y1):
  // tiles [tx0, tx1] x [ty0, ty1].
  void gutterTiles(int x0, int y0, int x1, int y1, int& tx0, int& ty0, int& tx1, int& ty1) const;
  // The claims of the unclaimed samples of the tile's texels within the gutter.
  void claimGutter(int x0, int y0, int x1, int y1, const TexelMask& mask, TileClaims& claims) const;
  // Texel i = (x - x0, y - y0) of the tile reached: its samples unclaimed and placed, if not yet.
  void reach(TileClaims& claims, size_t i, int x, int y) const;
  // The claim of the sample at `q` (texels) continuing triangle `face` across its edge nearest `q`.
  SampleClaim continueAcross(uint32_t face, glm::dvec2 q) const;

  const Mesh& coarse_;
  int width_, height_, s_, gutter_;
  std::vector<glm::dvec2> stratum_;  // sample j's stratum (j mod s, j div s), row by row
  // Per face and edge k: the face across it in 3D, unfolded into the chart about the edge A B (A its
  // corner k): face kNoFace where there is none or it cannot be unfolded (the own plane
  // is continued there); corner: which of its corners are A, B and its third C; c: C in
  // texels.
  struct Unfolded {
    uint32_t face = kNoFace;
    std::array<uint8_t, 3> corner{};
    glm::dvec2 c{0.0};
  };
  std::vector<Unfolded> unfolded_;
  std::vector<RasterTriangle> triangles_;
  int tiles_x_ = 0, tiles_y_ = 0;
  std::vector<uint32_t> tile_start_, tile_triangles_;  // CSR: the triangles touching each tile
};

}  // namespace aplod
