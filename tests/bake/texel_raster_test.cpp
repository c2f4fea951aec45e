// The raster's claims against brute force over every triangle of a real atlas: each sample
// is claimed by the first triangle in index order that holds it, with barycentrics that
// give its position back; a sample no triangle holds is claimed by the surface continued
// from a nearest triangle where one lies within the gutter, and by nothing beyond it.
#include "bake/texel_raster.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include "atlas/atlas.h"
#include "gen/surfaces.h"
#include "lod/quadric_simplify.h"
#include "lod/simplify.h"

namespace aplod {
namespace {

// Barycentric weights (b1, b2) of q in t's texel triangle, by Cramer's rule on its corners.
glm::dvec2 weights(const RasterTriangle& t, glm::dvec2 q) {
  const glm::dvec2 a = t.texel[0], u = t.texel[1] - a, v = t.texel[2] - a, d = q - a;
  const double det = u.x * v.y - u.y * v.x;
  return {(d.x * v.y - d.y * v.x) / det, (u.x * d.y - u.y * d.x) / det};
}

double segmentDistance(glm::dvec2 q, glm::dvec2 a, glm::dvec2 b) {
  const glm::dvec2 e = b - a;
  const double s = std::clamp(glm::dot(q - a, e) / glm::dot(e, e), 0.0, 1.0);
  return glm::length(q - a - s * e);
}

// The distance from q to the triangle (0 inside) and how far inside or outside its nearest
// edge q lies (how close it comes to the rounding of an inside test).
struct Where {
  double distance, edge;
};
Where where(const RasterTriangle& t, glm::dvec2 q) {
  const glm::dvec2 w = weights(t, q);
  double edge = std::numeric_limits<double>::infinity();
  for (int k = 0; k < 3; ++k) edge = std::min(edge, segmentDistance(q, t.texel[k], t.texel[(k + 1) % 3]));
  const bool inside = w.x >= 0 && w.y >= 0 && w.x + w.y <= 1;
  return {inside ? 0.0 : edge, edge};
}

struct Fixture {
  Mesh mesh;
  int width = 0, height = 0;
};

// A bumpy sphere simplified to about 600 triangles, given an atlas of many charts with
// 4-texel gutters: charts of every shape, with seams and corners all over.
const Fixture& fixture() {
  static const Fixture f = [] {
    Fixture made;
    GenOptions gen;
    gen.resolution = 24;
    made.mesh = generateSurface(SurfaceKind::BumpySphere, gen);
    made.mesh = simplifyQuadricChain(positionWelded(made.mesh), {600}).back();
    AtlasOptions atlas;
    atlas.texel_size = 0.03;
    atlas.gutter = 4;
    const AtlasStats stats = buildAtlas(made.mesh, atlas);
    made.width = stats.width, made.height = stats.height;
    return made;
  }();
  return f;
}

TEST(TexelRaster, ClaimsAreTheFirstTriangleHoldingASampleOrTheNearestWithinTheGutter) {
  const Fixture& f = fixture();
  ASSERT_GT(f.width * f.height, 4000) << "an atlas of some size";
  const int gutter = 4, s = 2;
  const TexelRaster raster(f.mesh, f.width, f.height, s, gutter);
  const uint32_t faces = static_cast<uint32_t>(f.mesh.triangleCount());
  // 1e-9 texels: far above the rounding of the raster's sums on an atlas of 100s of texels,
  // far below any sample's distance to an edge but for the few this skips.
  constexpr double kRounding = 1e-9;
  size_t chart = 0, continued = 0, beyond = 0, skipped = 0;
  TileClaims claims;
  for (size_t tile = 0; tile < raster.tileCount(); ++tile) {
    raster.claimSamples(tile, TexelMask{}, claims, true);
    int x0, y0, x1, y1;
    raster.tileBounds(tile, x0, y0, x1, y1);
    for (int y = y0; y < y1; ++y)
      for (int x = x0; x < x1; ++x) {
        const SampleClaim* texel = claims.texel(static_cast<size_t>(y - y0) * kTile + (x - x0));
        for (int j = 0; j < s * s; ++j) {
          const glm::dvec2 q = raster.samplePoint(x, y, j);
          ASSERT_TRUE(q.x >= x && q.x < x + 1 && q.y >= y && q.y < y + 1);
          const SampleClaim claim = texel ? texel[j] : SampleClaim{};
          uint32_t first = kNoFace;
          double nearest = std::numeric_limits<double>::infinity(), closest_edge = nearest;
          for (uint32_t face = 0; face < faces; ++face) {
            const RasterTriangle& t = raster.triangle(face);
            if (t.inv_det == 0) continue;  // no area in the atlas: never sampled
            const Where w = where(t, q);
            closest_edge = std::min(closest_edge, w.edge);
            if (w.distance == 0 && first == kNoFace) first = face;
            nearest = std::min(nearest, w.distance);
          }
          if (closest_edge < kRounding || std::abs(nearest - gutter) < kRounding) {
            ++skipped;
            continue;
          }
          if (first != kNoFace) {
            ++chart;
            ASSERT_EQ(claim.face, first) << "texel " << x << ", " << y << " sample " << j;
            EXPECT_EQ(claim.chart_face, kNoFace);
            const RasterTriangle& t = raster.triangle(first);
            const glm::dvec2 p =
                (1 - claim.bary.x - claim.bary.y) * t.texel[0] + claim.bary.x * t.texel[1] + claim.bary.y * t.texel[2];
            EXPECT_LT(glm::length(p - q), kRounding) << "the barycentrics give the sample back";
          } else if (nearest < gutter) {
            ++continued;
            ASSERT_NE(claim.face, kNoFace) << "texel " << x << ", " << y << " sample " << j << " " << nearest;
            ASSERT_NE(claim.chart_face, kNoFace);
            // A nearest triangle: ties (a corner shared by a fan) may go to any of them.
            EXPECT_LT(where(raster.triangle(claim.chart_face), q).distance, nearest + kRounding);
            if (claim.face == claim.chart_face) {  // its own plane continued: the same weights
              const glm::dvec2 w = weights(raster.triangle(claim.face), q);
              EXPECT_LT(glm::length(w - claim.bary), kRounding);
            }
          } else {
            ++beyond;
            EXPECT_EQ(claim.face, kNoFace) << "texel " << x << ", " << y << " sample " << j;
          }
        }
      }
  }
  // Every case is exercised, and few samples are too near an edge to judge.
  EXPECT_GT(chart, 1000u);
  EXPECT_GT(continued, 1000u);
  EXPECT_GT(beyond, 100u);
  EXPECT_LT(skipped, (chart + continued + beyond) / 1000);
}

TEST(TexelRaster, AMaskedPassClaimsTheMasksTexelsAlone) {
  const Fixture& f = fixture();
  const TexelRaster raster(f.mesh, f.width, f.height, 2, 4);
  const TexelMask mask{4, 2};  // map selection's: blocks of 2 x 2, one block in 4 each way
  TileClaims all, masked;
  size_t kept = 0;
  for (size_t tile = 0; tile < raster.tileCount(); ++tile) {
    raster.claimSamples(tile, TexelMask{}, all, true);
    raster.claimSamples(tile, mask, masked, true);
    int x0, y0, x1, y1;
    raster.tileBounds(tile, x0, y0, x1, y1);
    for (int y = y0; y < y1; ++y)
      for (int x = x0; x < x1; ++x) {
        const size_t i = static_cast<size_t>(y - y0) * kTile + (x - x0);
        const SampleClaim *a = all.texel(i), *m = masked.texel(i);
        for (int j = 0; j < 4; ++j) {
          const SampleClaim full = a ? a[j] : SampleClaim{}, part = m ? m[j] : SampleClaim{};
          if (!mask.covers(x) || !mask.covers(y)) {
            EXPECT_EQ(part.face, kNoFace);
            continue;
          }
          // The same claim as the whole pass's, to the bit: a texel's claims are its own.
          EXPECT_EQ(part.face, full.face);
          EXPECT_EQ(part.chart_face, full.chart_face);
          EXPECT_EQ(part.bary, full.bary);
          kept += part.face != kNoFace;
        }
      }
  }
  EXPECT_GT(kept, 100u);
}

}  // namespace
}  // namespace aplod
