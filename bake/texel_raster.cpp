#include "bake/texel_raster.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <tuple>

#include <glm/common.hpp>
#include <glm/geometric.hpp>

#include "util/check.h"

namespace aplod {

namespace {

// The squared distance from `q` to the triangle `t` (0 inside), in texels^2. (Squared: the
// gutter compares distances, and the square root is monotonic.)
double distance2ToTriangle(const RasterTriangle& t, glm::dvec2 q) {
  const glm::dvec2 d = q - t.texel[0];
  const double b1 = (d.x * t.e2.y - d.y * t.e2.x) * t.inv_det, b2 = (t.e1.x * d.y - t.e1.y * d.x) * t.inv_det;
  if (b1 >= 0 && b2 >= 0 && b1 + b2 <= 1) return 0;
  double best = std::numeric_limits<double>::infinity();
  for (int k = 0; k < 3; ++k) {
    const glm::dvec2 a = t.texel[k], e = t.edge[k];
    const double s = std::clamp(glm::dot(q - a, e) * t.inv_edge2[k], 0.0, 1.0);
    const glm::dvec2 r = q - (a + s * e);
    best = std::min(best, glm::dot(r, r));
  }
  return best;
}

// Barycentric weights of `q` in the triangle (a, b, c), unbounded; zeros if it has no area.
glm::dvec3 barycentric(glm::dvec2 a, glm::dvec2 b, glm::dvec2 c, glm::dvec2 q) {
  const glm::dvec2 e1 = b - a, e2 = c - a, d = q - a;
  const double det = e1.x * e2.y - e1.y * e2.x;
  if (!(std::abs(det) > 1e-12)) return glm::dvec3(0.0);
  const double w1 = (d.x * e2.y - d.y * e2.x) / det, w2 = (e1.x * d.y - e1.y * d.x) / det;
  return glm::dvec3(1 - w1 - w2, w1, w2);
}

}  // namespace

TexelRaster::TexelRaster(const Mesh& coarse, int width, int height, int samples, int gutter)
    : coarse_(coarse), width_(width), height_(height), s_(std::max(1, samples)), gutter_(std::max(0, gutter)) {
  CHECK_GT(width, 0);
  CHECK_GT(height, 0);
  for (int j = 0; j < s_ * s_; ++j) stratum_.emplace_back(j % s_, j / s_);
  setUpTriangles();
  binTriangles();
  if (gutter_ > 0) unfoldNeighbours(findNeighbours());
}

std::vector<uint32_t> TexelRaster::findNeighbours() const {
  const size_t nf = coarse_.triangleCount();
  std::vector<uint32_t> across(3 * nf, kNoFace);
  // Edges sorted by their vertex pair; a pair with exactly two faces is a manifold edge.
  struct EdgeSide {
    uint32_t lo, hi, face;
    int edge;
  };
  std::vector<EdgeSide> sides;
  sides.reserve(3 * nf);
  for (uint32_t f = 0; f < nf; ++f)
    for (int k = 0; k < 3; ++k) {
      const uint32_t a = coarse_.triangles[f][k], b = coarse_.triangles[f][(k + 1) % 3];
      sides.push_back({std::min(a, b), std::max(a, b), f, k});
    }
  std::sort(sides.begin(), sides.end(), [](const EdgeSide& x, const EdgeSide& y) {
    return std::tie(x.lo, x.hi, x.face) < std::tie(y.lo, y.hi, y.face);
  });
  for (size_t i = 0; i < sides.size();) {
    size_t j = i;
    while (j < sides.size() && sides[j].lo == sides[i].lo && sides[j].hi == sides[i].hi) ++j;
    if (j - i == 2) {
      across[3 * sides[i].face + sides[i].edge] = sides[i + 1].face;
      across[3 * sides[i + 1].face + sides[i + 1].edge] = sides[i].face;
    }
    i = j;
  }
  return across;
}

void TexelRaster::unfoldNeighbours(const std::vector<uint32_t>& across) {
  // The other triangle unfolded about the shared edge A B: its third corner C at the same
  // place along the edge and the same distance from it as in 3D, on the far side.
  unfolded_.assign(across.size(), Unfolded{});
  for (size_t i = 0; i < across.size(); ++i) {
    const uint32_t face = static_cast<uint32_t>(i / 3), other = across[i];
    const int edge = static_cast<int>(i % 3);
    if (other == kNoFace) continue;
    const RasterTriangle& t = triangles_[face];
    const glm::uvec3 mine = coarse_.triangles[face], theirs = coarse_.triangles[other];
    const uint32_t va = mine[edge], vb = mine[(edge + 1) % 3];
    int ia = -1, ib = -1, ic = -1;
    for (int k = 0; k < 3; ++k) {
      if (theirs[k] == va)
        ia = k;
      else if (theirs[k] == vb)
        ib = k;
      else
        ic = k;
    }
    if (ia < 0 || ib < 0 || ic < 0) continue;
    const glm::dvec3 pa(coarse_.positions[va]), pb(coarse_.positions[vb]), pc(coarse_.positions[theirs[ic]]);
    const glm::dvec3 e = pb - pa;
    const double e2 = glm::dot(e, e);
    const glm::dvec2 ta = t.texel[edge], tb = t.texel[(edge + 1) % 3], et = tb - ta;
    const double et_len = glm::length(et);
    if (!(e2 > 0) || !(et_len > 0)) continue;
    const double along = glm::dot(pc - pa, e) / e2;
    const double away = glm::length(pc - pa - along * e) / std::sqrt(e2) * et_len;  // in texels
    glm::dvec2 normal(-et.y / et_len, et.x / et_len);
    if (glm::dot(t.texel[(edge + 2) % 3] - ta, normal) > 0) normal = -normal;
    Unfolded& u = unfolded_[i];
    u.face = other;
    u.corner = {static_cast<uint8_t>(ia), static_cast<uint8_t>(ib), static_cast<uint8_t>(ic)};
    u.c = ta + along * et + away * normal;
  }
}

SampleClaim TexelRaster::continueAcross(uint32_t face, glm::dvec2 q) const {
  const RasterTriangle& t = triangles_[face];
  const glm::dvec3 w = barycentric(t.texel[0], t.texel[1], t.texel[2], q);
  // The edge q lies beyond the most: the one opposite its most negative weight.
  const int opposite = w.x <= w.y && w.x <= w.z ? 0 : w.y <= w.z ? 1 : 2;
  const int edge = (opposite + 1) % 3;  // from corner `edge` to corner `edge` + 1
  SampleClaim claim;
  claim.chart_face = face;
  const Unfolded* u = unfolded_.empty() ? nullptr : &unfolded_[3 * face + edge];
  if (!u || u->face == kNoFace) {
    // The mesh's border (or an edge that cannot be unfolded): this triangle's own plane, continued.
    claim.face = face, claim.bary = glm::dvec2(w.y, w.z);
    return claim;
  }
  const glm::dvec3 weights = barycentric(t.texel[edge], t.texel[(edge + 1) % 3], u->c, q);  // of A, B, C
  glm::dvec3 corner(0.0);
  corner[u->corner[0]] = weights.x, corner[u->corner[1]] = weights.y, corner[u->corner[2]] = weights.z;
  claim.face = u->face, claim.bary = glm::dvec2(corner.y, corner.z);
  return claim;
}

void TexelRaster::claimGutter(int x0, int y0, int x1, int y1, const TexelMask& mask, TileClaims& claims) const {
  const int count = s_ * s_, g = gutter_;
  // The triangles that may be within the gutter of this tile's texels.
  std::vector<uint32_t> near;
  int tx0, ty0, tx1, ty1;
  gutterTiles(x0, y0, x1, y1, tx0, ty0, tx1, ty1);
  for (int ty = ty0; ty <= ty1; ++ty)
    for (int tx = tx0; tx <= tx1; ++tx) {
      const size_t t = static_cast<size_t>(ty) * tiles_x_ + tx;
      near.insert(near.end(), tile_triangles_.begin() + tile_start_[t], tile_triangles_.begin() + tile_start_[t + 1]);
    }
  if (near.empty()) return;
  std::sort(near.begin(), near.end());
  near.erase(std::unique(near.begin(), near.end()), near.end());
  // Whether a texel may take a gutter claim: the mask covers it and a sample is unclaimed.
  const auto open = [&](size_t i) {
    const SampleClaim* c = claims.texel(i);
    return !c || std::any_of(c, c + count, [](const SampleClaim& s) { return s.face == kNoFace; });
  };
  std::array<uint8_t, kTile * kTile> is_open{};
  for (int y = y0; y < y1; ++y)
    for (int x = x0; x < x1; ++x) {
      const size_t i = static_cast<size_t>(y - y0) * kTile + (x - x0);
      is_open[i] = mask.covers(x) && mask.covers(y) && open(i);
    }
  // Each texel's candidates: the triangles within reach of any of its samples (its centre is
  // at most sqrt(2) / 2 from them). Found triangle by triangle over the texels of its box
  // grown by the gutter (a texel's centre within [lo - g - 1, hi + g + 2]), then gathered by
  // texel, each texel's in the triangles' order.
  const double reach2 = (g + 0.75) * (g + 0.75);
  std::vector<TileClaims::Near>& pairs = claims.near_pairs_;
  pairs.clear();
  for (uint32_t f : near) {
    const RasterTriangle& t = triangles_[f];
    for (int y = std::max(y0, t.lo.y - g - 1); y <= std::min(y1 - 1, t.hi.y + g + 1); ++y)
      for (int x = std::max(x0, t.lo.x - g - 1); x <= std::min(x1 - 1, t.hi.x + g + 1); ++x) {
        const size_t i = static_cast<size_t>(y - y0) * kTile + (x - x0);
        if (!is_open[i]) continue;
        if (const double d2 = distance2ToTriangle(t, glm::dvec2(x + 0.5, y + 0.5)); d2 <= reach2)
          pairs.push_back({static_cast<uint32_t>(i), f, std::sqrt(d2)});
      }
  }
  if (pairs.empty()) return;
  // Of a texel's candidates, those that may be nearest to one of its samples: the distance
  // to a triangle changes by at most |q - centre| <= sqrt(2) / 2 over the texel, so one
  // farther from the centre than the nearest by more than twice that is farther from every
  // sample (a margin over sqrt(2) / 2 for the distances' rounding).
  constexpr double kHalfDiagonal = 0.7072;
  std::array<double, kTile * kTile> nearest;
  nearest.fill(std::numeric_limits<double>::infinity());
  for (const TileClaims::Near& p : pairs) nearest[p.texel] = std::min(nearest[p.texel], p.distance);
  std::vector<uint32_t>& start = claims.near_start_;
  std::vector<uint32_t>& faces = claims.near_faces_;
  start.assign(kTile * kTile + 1, 0);
  const auto kept = [&](const TileClaims::Near& p) { return p.distance <= nearest[p.texel] + 2 * kHalfDiagonal; };
  for (const TileClaims::Near& p : pairs) start[p.texel + 1] += kept(p) ? 1 : 0;
  for (size_t i = 1; i < start.size(); ++i) start[i] += start[i - 1];
  faces.resize(start.back());
  {
    std::array<uint32_t, kTile * kTile> fill;
    std::copy(start.begin(), start.end() - 1, fill.begin());
    for (const TileClaims::Near& p : pairs)
      if (kept(p)) faces[fill[p.texel]++] = p.face;
  }
  for (int y = y0; y < y1; ++y)
    for (int x = x0; x < x1; ++x) {
      const size_t i = static_cast<size_t>(y - y0) * kTile + (x - x0);
      if (start[i] == start[i + 1]) continue;
      reach(claims, i, x, y);
      SampleClaim* texel_claims = &claims.claims_[i * count];
      const glm::dvec2* points = &claims.points_[i * count];
      for (int j = 0; j < count; ++j) {
        if (texel_claims[j].face != kNoFace) continue;
        const glm::dvec2 q = points[j];
        uint32_t best = kNoFace;
        double best_d2 = double(g) * g;  // within the gutter
        for (uint32_t k = start[i]; k < start[i + 1]; ++k)
          if (const double d2 = distance2ToTriangle(triangles_[faces[k]], q); d2 <= best_d2)
            best = faces[k], best_d2 = d2;
        if (best != kNoFace) texel_claims[j] = continueAcross(best, q);
      }
    }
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
    for (int k = 0; k < 3; ++k) {
      t.edge[k] = t.texel[(k + 1) % 3] - t.texel[k];
      const double len2 = glm::dot(t.edge[k], t.edge[k]);
      t.inv_edge2[k] = len2 > 0 ? 1 / len2 : 0;
    }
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

void TexelRaster::gutterTiles(int x0, int y0, int x1, int y1, int& tx0, int& ty0, int& tx1, int& ty1) const {
  const int g = gutter_;
  tx0 = std::max(0, (x0 - g - 1) / kTile), tx1 = std::min(tiles_x_ - 1, (x1 + g) / kTile);
  ty0 = std::max(0, (y0 - g - 1) / kTile), ty1 = std::min(tiles_y_ - 1, (y1 + g) / kTile);
}

bool TexelRaster::tileEmpty(size_t tile, bool gutter) const {
  if (!gutter || gutter_ == 0) return tile_start_[tile] == tile_start_[tile + 1];
  int x0, y0, x1, y1, tx0, ty0, tx1, ty1;
  tileBounds(tile, x0, y0, x1, y1);
  gutterTiles(x0, y0, x1, y1, tx0, ty0, tx1, ty1);
  for (int ty = ty0; ty <= ty1; ++ty)
    for (int tx = tx0; tx <= tx1; ++tx)
      if (const size_t t = static_cast<size_t>(ty) * tiles_x_ + tx; tile_start_[t] != tile_start_[t + 1]) return false;
  return true;
}

void TexelRaster::tileBounds(size_t tile, int& x0, int& y0, int& x1, int& y1) const {
  DCHECK_LT(tile, tileCount());
  x0 = static_cast<int>(tile % tiles_x_) * kTile, y0 = static_cast<int>(tile / tiles_x_) * kTile;
  x1 = std::min(x0 + kTile, width_), y1 = std::min(y0 + kTile, height_);
}

uint64_t TexelRaster::texelKey(int x, int y) {
  return splitmix((static_cast<uint64_t>(y) << 32) | static_cast<uint32_t>(x));
}

void TexelRaster::reach(TileClaims& claims, size_t i, int x, int y) const {
  if (claims.reached_[i]) return;
  claims.reached_[i] = 1;
  const size_t count = claims.count_;
  std::fill_n(&claims.claims_[i * count], count, SampleClaim{});
  // The texel's samples, placed once however many triangles reach it.
  const uint64_t key = texelKey(x, y);
  for (size_t j = 0; j < count; ++j) claims.points_[i * count + j] = jitteredSample(key, x, y, static_cast<int>(j));
}

void TexelRaster::claimSamples(size_t tile, const TexelMask& mask, TileClaims& claims, bool gutter) const {
  const int count = s_ * s_;
  claims.count_ = static_cast<size_t>(count);
  // No clearing of the claims: a texel's are cleared when a triangle first reaches it.
  claims.claims_.resize(static_cast<size_t>(kTile) * kTile * count);
  claims.points_.resize(claims.claims_.size());
  claims.reached_.assign(static_cast<size_t>(kTile) * kTile, 0);
  int x0, y0, x1, y1;
  tileBounds(tile, x0, y0, x1, y1);
  for (uint32_t i = tile_start_[tile]; i < tile_start_[tile + 1]; ++i) {
    const uint32_t face = tile_triangles_[i];
    const RasterTriangle& t = triangles_[face];
    // Each barycentric weight is affine in the sample's position: over a texel's square its
    // largest value is the value at the centre plus half the absolute gradient in x and y.
    // Where one weight stays below zero over the whole square (by more than any rounding of
    // the per-sample sums), no sample of the texel can fall in the triangle: about half the
    // texels of a small triangle's bounding box are passed over without their 16 samples.
    const glm::dvec2 g1 = glm::dvec2(t.e2.y, -t.e2.x) * t.inv_det, g2 = glm::dvec2(-t.e1.y, t.e1.x) * t.inv_det;
    const double reach1 = 0.5 * (std::abs(g1.x) + std::abs(g1.y)), reach2 = 0.5 * (std::abs(g2.x) + std::abs(g2.y)),
                 reach0 = 0.5 * (std::abs(g1.x + g2.x) + std::abs(g1.y + g2.y));
    constexpr double kMargin = 1e-6;
    for (int y = std::max(t.lo.y, y0); y <= std::min(t.hi.y, y1 - 1); ++y) {
      if (!mask.covers(y)) continue;
      for (int x = std::max(t.lo.x, x0); x <= std::min(t.hi.x, x1 - 1); ++x) {
        if (!mask.covers(x)) continue;
        const glm::dvec2 c = glm::dvec2(x + 0.5, y + 0.5) - t.texel[0];
        const double c1 = glm::dot(c, g1), c2 = glm::dot(c, g2);
        if (c1 + reach1 < -kMargin || c2 + reach2 < -kMargin || 1 - c1 - c2 + reach0 < -kMargin) continue;
        const size_t texel = static_cast<size_t>(y - y0) * kTile + (x - x0);
        reach(claims, texel, x, y);
        SampleClaim* texel_claims = &claims.claims_[texel * count];
        const glm::dvec2* points = &claims.points_[texel * count];
        for (int j = 0; j < count; ++j) {
          if (texel_claims[j].face != kNoFace) continue;
          const glm::dvec2 d = points[j] - t.texel[0];
          const double b1 = (d.x * t.e2.y - d.y * t.e2.x) * t.inv_det, b2 = (t.e1.x * d.y - t.e1.y * d.x) * t.inv_det;
          if (b1 >= 0 && b2 >= 0 && b1 + b2 <= 1) texel_claims[j] = {face, kNoFace, {b1, b2}};
        }
      }
    }
  }
  if (gutter && gutter_ > 0) claimGutter(x0, y0, x1, y1, mask, claims);
}

}  // namespace aplod
