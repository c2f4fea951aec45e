#include "bake/texel_raster.h"

#include <algorithm>
#include <cmath>

#include <glm/common.hpp>

#include "util/check.h"
#include "util/random.h"

namespace aplod {

TexelRaster::TexelRaster(const Mesh& coarse, int width, int height, int samples)
    : coarse_(coarse), width_(width), height_(height), s_(std::max(1, samples)) {
  CHECK_GT(width, 0);
  CHECK_GT(height, 0);
  setUpTriangles();
  binTriangles();
}

void TexelRaster::setUpTriangles() {
  triangles_.resize(coarse_.triangleCount());
  if (!coarse_.hasUvs()) return;
  for (size_t f = 0; f < coarse_.triangleCount(); ++f) {
    RasterTriangle& t = triangles_[f];
    glm::dvec2 uv[3];
    for (int k = 0; k < 3; ++k) {
      uv[k] = glm::dvec2(coarse_.corner_uvs[3 * f + k]);
      t.texel[k] = glm::dvec2(uv[k].x * width_, (1 - uv[k].y) * height_);
    }
    t.e1 = t.texel[1] - t.texel[0];
    t.e2 = t.texel[2] - t.texel[0];
    const double det = t.e1.x * t.e2.y - t.e1.y * t.e2.x;
    if (!(std::abs(det) > 1e-12) || !std::isfinite(det)) continue;
    t.inv_det = 1 / det;
    glm::dvec2 lo = glm::min(glm::min(t.texel[0], t.texel[1]), t.texel[2]);
    glm::dvec2 hi = glm::max(glm::max(t.texel[0], t.texel[1]), t.texel[2]);
    t.lo = glm::ivec2(std::clamp(static_cast<int>(std::floor(lo.x)), 0, width_ - 1),
                      std::clamp(static_cast<int>(std::floor(lo.y)), 0, height_ - 1));
    t.hi = glm::ivec2(std::clamp(static_cast<int>(std::floor(hi.x)), 0, width_ - 1),
                      std::clamp(static_cast<int>(std::floor(hi.y)), 0, height_ - 1));
    t.tangent = faceUvTangent(coarse_, f);
  }
}

void TexelRaster::binTriangles() {
  tiles_x_ = (width_ + kTile - 1) / kTile;
  tiles_y_ = (height_ + kTile - 1) / kTile;
  tile_start_.assign(tileCount() + 1, 0);
  auto forTiles = [&](const RasterTriangle& t, auto&& fn) {
    if (t.inv_det == 0) return;
    for (int ty = t.lo.y / kTile; ty <= t.hi.y / kTile; ++ty)
      for (int tx = t.lo.x / kTile; tx <= t.hi.x / kTile; ++tx) fn(static_cast<size_t>(ty) * tiles_x_ + tx);
  };
  for (const RasterTriangle& t : triangles_) forTiles(t, [&](size_t tile) { ++tile_start_[tile + 1]; });
  for (size_t i = 1; i < tile_start_.size(); ++i) tile_start_[i] += tile_start_[i - 1];
  tile_triangles_.resize(tile_start_.back());
  std::vector<uint32_t> fill(tile_start_.begin(), tile_start_.end() - 1);
  for (uint32_t f = 0; f < triangles_.size(); ++f)
    forTiles(triangles_[f], [&](size_t tile) { tile_triangles_[fill[tile]++] = f; });
}

void TexelRaster::tileBounds(size_t tile, int& x0, int& y0, int& x1, int& y1) const {
  DCHECK_LT(tile, tileCount());
  x0 = static_cast<int>(tile % tiles_x_) * kTile, y0 = static_cast<int>(tile / tiles_x_) * kTile;
  x1 = std::min(x0 + kTile, width_), y1 = std::min(y0 + kTile, height_);
}

glm::dvec2 TexelRaster::samplePosition(int x, int y, int j) const {
  const uint64_t h =
      splitmix(splitmix((static_cast<uint64_t>(y) << 32) | static_cast<uint32_t>(x)) + static_cast<uint64_t>(j));
  const double jx = unitInterval(h), jy = unitInterval(splitmix(h));
  return glm::dvec2(x + ((j % s_) + jx) / s_, y + ((j / s_) + jy) / s_);
}

void TexelRaster::claimSamples(size_t tile, const TexelMask& mask, std::vector<SampleClaim>& claims) const {
  const int count = s_ * s_;
  claims.assign(static_cast<size_t>(kTile) * kTile * count, SampleClaim{});
  int x0, y0, x1, y1;
  tileBounds(tile, x0, y0, x1, y1);
  for (uint32_t i = tile_start_[tile]; i < tile_start_[tile + 1]; ++i) {
    const uint32_t face = tile_triangles_[i];
    const RasterTriangle& t = triangles_[face];
    for (int y = std::max(t.lo.y, y0); y <= std::min(t.hi.y, y1 - 1); ++y) {
      if (!mask.covers(y)) continue;
      for (int x = std::max(t.lo.x, x0); x <= std::min(t.hi.x, x1 - 1); ++x) {
        if (!mask.covers(x)) continue;
        SampleClaim* texel_claims = &claims[(static_cast<size_t>(y - y0) * kTile + (x - x0)) * count];
        for (int j = 0; j < count; ++j) {
          if (texel_claims[j].face != kNoFace) continue;
          const glm::dvec2 d = samplePosition(x, y, j) - t.texel[0];
          const double b1 = (d.x * t.e2.y - d.y * t.e2.x) * t.inv_det, b2 = (t.e1.x * d.y - t.e1.y * d.x) * t.inv_det;
          if (b1 >= 0 && b2 >= 0 && b1 + b2 <= 1) texel_claims[j] = {face, {b1, b2}};
        }
      }
    }
  }
}

}  // namespace aplod
