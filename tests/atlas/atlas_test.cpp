#include "atlas/atlas.h"

#include <cmath>

#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include "gen/surfaces.h"
#include "lod/lod_chain.h"
#include "mesh/mesh_io.h"
#include "tests/test_support.h"

namespace aplod {
namespace {

double edge(glm::dvec2 a, glm::dvec2 b, glm::dvec2 p) { return (b.x - a.x) * (p.y - a.y) - (b.y - a.y) * (p.x - a.x); }

bool inside(glm::dvec2 a, glm::dvec2 b, glm::dvec2 c, glm::dvec2 p, double eps) {
  const double w0 = edge(b, c, p), w1 = edge(c, a, p), w2 = edge(a, b, p);
  return (w0 >= -eps && w1 >= -eps && w2 >= -eps) || (w0 <= eps && w1 <= eps && w2 <= eps);
}

bool isMultipleOf4(int x) { return x > 0 && x % 4 == 0; }

// Checks one atlas: UVs in range, every face mapped without a flip, charts apart by the
// gutter, no chart overlapping itself, one texel density.
void checkAtlas(const Mesh& m, const AtlasStats& s, const std::vector<uint32_t>& chart, int gutter,
                const std::string& what) {
  SCOPED_TRACE(what);
  ASSERT_TRUE(isMultipleOf4(s.width) && isMultipleOf4(s.height)) << s.width << "x" << s.height;
  ASSERT_EQ(chart.size(), m.triangleCount());
  const glm::dvec2 size(s.width, s.height);
  std::vector<double> chart_uv_area(s.charts, 0), chart_area(s.charts, 0);
  for (size_t f = 0; f < m.triangleCount(); ++f) {
    glm::dvec2 p[3];
    for (int k = 0; k < 3; ++k) {
      const glm::vec2 uv = m.corner_uvs[3 * f + k];
      ASSERT_TRUE(uv.x >= 0 && uv.x <= 1 && uv.y >= 0 && uv.y <= 1) << "face " << f;
      p[k] = glm::dvec2(uv) * size;
    }
    const double uv_area = 0.5 * edge(p[0], p[1], p[2]), area = 0.5 * glm::length(faceNormalTimes2Area(m, f));
    if (area > 1e-12) {
      EXPECT_GT(uv_area, 0) << "face " << f << " is flipped or unmapped";
    }
    chart_uv_area[chart[f]] += uv_area;
    chart_area[chart[f]] += area;
  }
  // One density: texels per unit of surface area, 1 / texel^2, for every chart.
  for (size_t c = 0; c < s.charts; ++c)
    if (chart_area[c] > 0) {
      EXPECT_NEAR(chart_uv_area[c] / chart_area[c] * s.texel_size * s.texel_size, 1.0, 0.01)
          << "chart " << c;  // float UVs
    }

  // Rasterize: each chart conservatively (4x4 sub-samples per texel, edges included) into a
  // label image; each face strictly (texel centres, edges excluded) to find self-overlaps.
  const int w = s.width, h = s.height;
  std::vector<int> label(size_t(w) * h, -1), face_at(size_t(w) * h, -1);
  size_t conflicts = 0, self_overlaps = 0;
  for (size_t f = 0; f < m.triangleCount(); ++f) {
    glm::dvec2 p[3];
    for (int k = 0; k < 3; ++k) p[k] = glm::dvec2(m.corner_uvs[3 * f + k]) * size;
    const int x0 = std::max(0, int(std::floor(std::min({p[0].x, p[1].x, p[2].x})))),
              x1 = std::min(w - 1, int(std::max({p[0].x, p[1].x, p[2].x})));
    const int y0 = std::max(0, int(std::floor(std::min({p[0].y, p[1].y, p[2].y})))),
              y1 = std::min(h - 1, int(std::max({p[0].y, p[1].y, p[2].y})));
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) {
        bool any = false;
        for (int sy = 0; sy < 4 && !any; ++sy)
          for (int sx = 0; sx < 4 && !any; ++sx)
            any = inside(p[0], p[1], p[2], {x + (sx + 0.5) / 4, y + (sy + 0.5) / 4}, 1e-9);
        if (any) {
          int& l = label[size_t(y) * w + x];
          if (l >= 0 && l != int(chart[f])) ++conflicts;
          l = int(chart[f]);
        }
        if (inside(p[0], p[1], p[2], {x + 0.5, y + 0.5}, -1e-6)) {
          int& other = face_at[size_t(y) * w + x];
          if (other >= 0 && chart[other] == chart[f]) ++self_overlaps;
          other = int(f);
        }
      }
  }
  EXPECT_EQ(conflicts, 0u) << "texels covered by two charts";
  EXPECT_EQ(self_overlaps, 0u) << "texels covered twice by one chart";
  // Gutters: no texel of another chart within gutter texels (Chebyshev) of a chart's texel.
  size_t too_close = 0;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const int l = label[size_t(y) * w + x];
      if (l < 0) continue;
      for (int dy = -gutter; dy <= gutter && !too_close; ++dy)
        for (int dx = -gutter; dx <= gutter; ++dx) {
          const int xx = x + dx, yy = y + dy;
          if (xx < 0 || yy < 0 || xx >= w || yy >= h) continue;
          const int o = label[size_t(yy) * w + xx];
          if (o >= 0 && o != l) ++too_close;
        }
    }
  EXPECT_EQ(too_close, 0u) << "charts closer than the gutter";
  EXPECT_GT(s.packing_efficiency, 0.0);
  EXPECT_LE(s.packing_efficiency, 1.0);
  EXPECT_GE(s.worst_stretch, 1.0);
  EXPECT_TRUE(std::isfinite(s.worst_stretch));
}

void checkChainAtlases(const Mesh& full, const std::string& what) {
  LodOptions o;
  o.min_triangles = 100;
  o.hausdorff_samples = 10000;
  LodChain chain = buildLodChain(full, o);
  ASSERT_GE(chain.levels.size(), 2u) << what;
  for (size_t i = 1; i < chain.levels.size(); ++i) {
    AtlasOptions a;
    a.texel_size = chain.levels[i].error / 0.25;  // the default --pixel-error (pipeline/build.h)
    a.max_size = 1024;                            // keeps the rasterization cheap
    std::vector<uint32_t> chart;
    const AtlasStats s = buildAtlas(chain.levels[i].mesh, a, &chart);
    checkAtlas(chain.levels[i].mesh, s, chart, a.gutter, what + " level " + std::to_string(i));
  }
}

TEST(Atlas, BundledMeshes) {
  for (const char* name : {"cgal/eight.off", "cgal/mushroom.off", "cgal/mesh_with_border.off", "knot/knot.obj",
                           "spot/spot_triangulated.obj"}) {
    auto m = loadMesh((test::dataDir() / name).string());
    ASSERT_TRUE(m) << m.error().message;
    checkChainAtlases(m.value(), name);
  }
}

TEST(Atlas, TestSurfaces) {
  for (const SurfaceInfo& info : surfaceKinds()) {
    GenOptions g;
    g.resolution = 48;
    checkChainAtlases(generateSurface(info.kind, g), std::string(info.name));
  }
}

TEST(Atlas, SharedScans) {
  APLOD_REQUIRE_SHARED_DATA(shared);
  for (const char* name : {"scans/stanford-bunny.obj", "scans/fandisk.off", "color_uv/laurana-vcolor.ply"}) {
    auto m = loadMesh((shared / "meshes" / name).string());
    ASSERT_TRUE(m) << m.error().message;
    checkChainAtlases(m.value(), name);
  }
}

TEST(Atlas, CapsTheSizeAndSaysSo) {
  auto m = loadMesh((test::dataDir() / "spot/spot_triangulated.obj").string());
  ASSERT_TRUE(m);
  Mesh mesh = m.value();
  AtlasOptions a;
  a.texel_size = 1e-4;  // would need some 10000 texels across
  a.max_size = 128;
  std::vector<uint32_t> chart;
  const AtlasStats s = buildAtlas(mesh, a, &chart);
  EXPECT_TRUE(s.capped);
  EXPECT_LE(std::max(s.width, s.height), 128);
  EXPECT_GT(s.texel_size, a.texel_size);
  checkAtlas(mesh, s, chart, a.gutter, "capped spot");
}

TEST(Atlas, FinerTexelsFillTheRoundedUpSides) {
  auto m = loadMesh((test::dataDir() / "cgal/eight.off").string());
  ASSERT_TRUE(m);
  Mesh mesh = m.value();
  AtlasOptions a;
  a.texel_size = 0.01;
  const AtlasStats s = buildAtlas(mesh, a);
  EXPECT_FALSE(s.capped);
  EXPECT_LE(s.texel_size, a.texel_size);        // never coarser than asked when not capped
  EXPECT_GE(s.texel_size, 0.5 * a.texel_size);  // at most twice as fine
}

}  // namespace
}  // namespace aplod
