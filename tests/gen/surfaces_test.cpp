#include "gen/surfaces.h"

#include <cmath>
#include <numbers>

#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include "mesh/mesh_io.h"
#include "mesh/topology.h"
#include "tests/test_support.h"

namespace aplod {

void PrintTo(const SurfaceInfo& info, std::ostream* os) { *os << info.name; }

namespace {

using std::numbers::pi;

Mesh gen(SurfaceKind kind, int resolution = 256, uint64_t seed = 1) {
  GenOptions o;
  o.resolution = resolution;
  o.seed = seed;
  return generateSurface(kind, o);
}

double degrees(double radians) { return radians * 180.0 / pi; }

// Projected-area expectation over the xy-plane of f(n, k) for a height-field surface, with
// the shading normal n interpolated from the vertex normals and renormalized (what the
// reference renderer and the bake see) and the colour k interpolated likewise; quadrature
// at the centroids of a 4 x 4 subdivision of every triangle.
template <class F>
double projectedMean(const Mesh& m, F f) {
  double sum = 0, area = 0;
  for (const glm::uvec3& t : m.triangles) {
    const glm::dvec3 a(m.positions[t.x]), b(m.positions[t.y]), c(m.positions[t.z]);
    const double projected = 0.5 * std::abs((b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x));
    if (projected == 0) continue;
    double local = 0;
    int count = 0;
    for (int i = 0; i < 4; ++i)
      for (int j = 0; i + j < 4; ++j)
        for (int up = 0; up < (i + j < 3 ? 2 : 1); ++up) {
          // Centroid of sub-triangle (i, j), upright or inverted, in barycentrics.
          const double u = up ? (i + 2.0 / 3) / 4 : (i + 1.0 / 3) / 4, v = up ? (j + 2.0 / 3) / 4 : (j + 1.0 / 3) / 4;
          const double w = 1 - u - v;
          const glm::dvec3 n = glm::normalize(w * glm::dvec3(m.normals[t.x]) + u * glm::dvec3(m.normals[t.y]) +
                                              v * glm::dvec3(m.normals[t.z]));
          const glm::dvec3 k =
              w * glm::dvec3(m.colors[t.x]) + u * glm::dvec3(m.colors[t.y]) + v * glm::dvec3(m.colors[t.z]);
          local += f(n, k);
          ++count;
        }
    sum += projected * local / count;
    area += projected;
  }
  return sum / area;
}

// Largest and mean angle between each face's geometric normal and the mean of its vertex
// normals: the analytic normals must describe the geometry that was tessellated.
std::pair<double, double> normalMismatchDegrees(const Mesh& m) {
  double worst = 0, sum = 0;
  for (size_t f = 0; f < m.triangleCount(); ++f) {
    const glm::uvec3 t = m.triangles[f];
    const glm::dvec3 face = glm::normalize(faceNormalTimes2Area(m, f));
    const glm::dvec3 mean =
        glm::normalize(glm::dvec3(m.normals[t.x]) + glm::dvec3(m.normals[t.y]) + glm::dvec3(m.normals[t.z]));
    const double angle = degrees(std::acos(std::clamp(glm::dot(face, mean), -1.0, 1.0)));
    worst = std::max(worst, angle);
    sum += angle;
  }
  return {worst, sum / m.triangleCount()};
}

class EveryKind : public ::testing::TestWithParam<SurfaceInfo> {};

TEST_P(EveryKind, IsDeterministicForASeed) {
  test::TempDir dir;
  const SurfaceKind kind = GetParam().kind;
  ASSERT_TRUE(writePly(gen(kind, 64, 7), dir.file("a.ply")));
  ASSERT_TRUE(writePly(gen(kind, 64, 7), dir.file("b.ply")));
  ASSERT_TRUE(writePly(gen(kind, 64, 8), dir.file("c.ply")));
  EXPECT_EQ(test::readAll(dir.file("a.ply")), test::readAll(dir.file("b.ply")));
  if (GetParam().uses_seed) {
    EXPECT_NE(test::readAll(dir.file("a.ply")), test::readAll(dir.file("c.ply")));
  } else
    EXPECT_EQ(test::readAll(dir.file("a.ply")), test::readAll(dir.file("c.ply")));
}

TEST_P(EveryKind, IsWatertightWhereItShouldBe) {
  const SurfaceInfo& info = GetParam();
  const Topology t = analyzeTopology(gen(info.kind, 64));
  EXPECT_TRUE(t.manifold());
  EXPECT_TRUE(t.oriented());
  EXPECT_EQ(t.components, 1u);
  EXPECT_EQ(t.genus, std::vector<int>{0});
  if (info.closed) {
    EXPECT_TRUE(t.closed());
  } else {
    EXPECT_EQ(t.boundary_loops, 1u);  // a disk: only the square's border is open
    EXPECT_EQ(t.euler, 1);
  }
}

TEST_P(EveryKind, ReloadsUnchangedAndNeedsNoCleaning) {
  test::TempDir dir;
  const Mesh m = gen(GetParam().kind, 32);
  ASSERT_TRUE(writePly(m, dir.file("m.ply")));
  LoadReport report;
  auto back = loadMesh(dir.file("m.ply"), {}, &report);
  ASSERT_TRUE(back) << back.error().message;
  EXPECT_EQ(back.value().positions, m.positions);
  EXPECT_EQ(back.value().triangles, m.triangles);
  EXPECT_EQ(back.value().normals, m.normals);
  const CleanStats& c = report.clean;
  EXPECT_EQ(c.duplicate_vertices + c.degenerate_faces + c.duplicate_faces + c.nonmanifold_edges +
                c.nonmanifold_vertices + c.faces_flipped + c.unreferenced_vertices + c.normals_repaired,
            0u);
}

TEST_P(EveryKind, NormalsDescribeTheTessellatedGeometry) {
  const auto [worst, mean] = normalMismatchDegrees(gen(GetParam().kind, 256));
  // A facet's normal is the surface's normal at about its centre; the mean of its three
  // vertex normals is off by a fraction of the normal's turn across the triangle (1/6 of
  // the 11.25 degrees of a brushed segment, ~2 degrees). A wrong formula (a sign, a
  // missing 1/r) shows as tens of degrees.
  EXPECT_LT(mean, 2.5) << GetParam().name;
  EXPECT_LT(worst, 10.0) << GetParam().name;  // terrain's steepest folds
}

TEST_P(EveryKind, TrianglesGrowWithTheSquareOfTheResolution) {
  if (GetParam().kind == SurfaceKind::VGrooves) {
    // At least 2 cells per groove across x (1,024), N along y: linear in N up to 1,024.
    EXPECT_EQ(gen(GetParam().kind, 256).triangleCount(), 2u * 1024 * 256);
    EXPECT_EQ(gen(GetParam().kind, 512).triangleCount(), 2u * 1024 * 512);
    return;
  }
  const double ratio = double(gen(GetParam().kind, 512).triangleCount()) / gen(GetParam().kind, 256).triangleCount();
  // 0.15: the bumps' pole fans and latitude rows grow a little faster than the square.
  EXPECT_NEAR(ratio, 4.0, 0.15) << GetParam().name;
}

INSTANTIATE_TEST_SUITE_P(All, EveryKind, ::testing::ValuesIn(surfaceKinds()), [](const auto& param_info) {
  std::string name(param_info.param.name);
  for (char& c : name)
    if (c == '-') c = '_';
  return name;
});

TEST(Plane, IsFlatUnitAndUniform) {
  const Mesh m = gen(SurfaceKind::Plane, 64);
  EXPECT_EQ(m.triangleCount(), 2u * 64 * 64);
  const Bounds b = computeBounds(m.positions);
  EXPECT_EQ(b.min, glm::vec3(-0.5f, -0.5f, 0.0f));
  EXPECT_EQ(b.max, glm::vec3(0.5f, 0.5f, 0.0f));
  for (size_t v = 0; v < m.vertexCount(); ++v) {
    EXPECT_EQ(m.normals[v], glm::vec3(0, 0, 1));
    EXPECT_EQ(m.colors[v], glm::vec3(0.8f));
  }
}

TEST(VGrooves, FacetsAreExactly45DegreesAndSplitTheAreaInHalf) {
  const Mesh m = gen(SurfaceKind::VGrooves, 256);
  const double h = 0.5 / surface::kGroovePeriods;
  double left = 0, right = 0;
  for (size_t f = 0; f < m.triangleCount(); ++f) {
    const glm::dvec3 n2a = faceNormalTimes2Area(m, f), n = glm::normalize(n2a);
    EXPECT_NEAR(std::abs(n.x), std::sqrt(0.5), 1e-6) << f;  // float positions: ~1e-7 relative
    EXPECT_NEAR(n.z, std::sqrt(0.5), 1e-6) << f;
    EXPECT_NEAR(n.y, 0.0, 1e-6) << f;
    (n.x < 0 ? left : right) += 0.5 * n2a.z;  // projected area
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(glm::dot(glm::dvec3(m.normals[m.triangles[f][k]]), n), 1.0, 1e-6);
  }
  EXPECT_NEAR(left, 0.5, 1e-6);
  EXPECT_NEAR(right, 0.5, 1e-6);
  const Bounds b = computeBounds(m.positions);
  EXPECT_FLOAT_EQ(b.min.z, float(-h / 2));
  EXPECT_FLOAT_EQ(b.max.z, float(h / 2));
  // Ridges run along y: the height depends on x alone.
  for (size_t v = 0; v < m.vertexCount(); ++v) {
    const double x = (m.positions[v].x + 0.5) * surface::kGroovePeriods, phase = x - std::floor(x);
    EXPECT_NEAR(m.positions[v].z, h * (1 - 2 * std::abs(phase - 0.5)) - h / 2, 1e-6) << v;
  }
}

TEST(Brushed, NormalDistributionMatchesTheClosedForms) {
  const Mesh m = gen(SurfaceKind::Brushed, 512);
  const double beta = surface::kCylinderHalfAngle;
  // Closed forms for the continuous arcs (gen_surfaces.cpp); the tessellation replaces
  // each arc by 8 chords, which moves these moments by O(segment angle^2) = about 0.3%.
  EXPECT_NEAR(projectedMean(m, [](glm::dvec3 n, glm::dvec3) { return n.x * n.x; }), 1.0 / 6.0, 0.003 / 6);
  EXPECT_NEAR(projectedMean(m, [](glm::dvec3 n, glm::dvec3) { return n.z; }),
              (beta + std::sin(beta) * std::cos(beta)) / (2 * std::sin(beta)), 0.001);
  EXPECT_NEAR(projectedMean(m, [](glm::dvec3 n, glm::dvec3) { return n.x; }), 0.0, 1e-9);         // symmetric arcs
  EXPECT_NEAR(projectedMean(m, [](glm::dvec3 n, glm::dvec3) { return n.y * n.y; }), 0.0, 1e-12);  // no spread along y
}

TEST(TwoToneBumps, DarkBumpsCoverExactlyHalfTheProjectedArea) {
  const Mesh m = gen(SurfaceKind::TwoToneBumps, 256);
  double dark = 0, total = 0, dark_surface = 0, surface_area = 0;
  for (size_t f = 0; f < m.triangleCount(); ++f) {
    const glm::uvec3 t = m.triangles[f];
    const glm::dvec3 n2a = faceNormalTimes2Area(m, f);
    const bool is_dark = m.colors[t.x].x < 0.5f;
    EXPECT_EQ(is_dark, m.colors[t.y].x < 0.5f);  // colour edges are seams: no mixed face
    EXPECT_EQ(is_dark, m.colors[t.z].x < 0.5f);
    EXPECT_EQ(m.colors[t.x], glm::vec3(float(is_dark ? surface::kDarkAlbedo : surface::kBrightAlbedo)));
    total += 0.5 * n2a.z;
    surface_area += 0.5 * glm::length(n2a);
    if (is_dark) dark += 0.5 * n2a.z, dark_surface += 0.5 * glm::length(n2a);
  }
  EXPECT_NEAR(total, 1.0, 1e-6);                              // float positions
  EXPECT_NEAR(dark / total, 0.5, 1e-6);                       // by construction of the foot polygon
  EXPECT_NEAR(dark_surface / surface_area, 2.0 / 3.0, 0.01);  // polygonal hemisphere: 32 x 8 facets
  // Colour/normal correlation, per projected area (closed forms for the hemisphere).
  const double k = projectedMean(m, [](glm::dvec3, glm::dvec3 c) { return c.x; });
  const double nz = projectedMean(m, [](glm::dvec3 n, glm::dvec3) { return n.z; });
  const double knz = projectedMean(m, [](glm::dvec3 n, glm::dvec3 c) { return c.x * n.z; });
  EXPECT_NEAR(k, 0.5, 1e-6);
  EXPECT_NEAR(nz, 5.0 / 6.0, 0.005);  // interpolated normals on 8 latitude rows
  EXPECT_NEAR(knz, 0.45 + 0.05 * 2.0 / 3.0, 0.005);
  EXPECT_GT(knz - k * nz, 0.06);  // bright parts face up: covariance 1/15 for the hemisphere
}

TEST(Terrain, ReliefAndColourSplitAreFixedByConstruction) {
  const Mesh m = gen(SurfaceKind::Terrain, 256);  // at 256 the vertices are the reference lattice
  double sum = 0, lo = 1, hi = -1;
  for (const glm::vec3& p : m.positions) sum += p.z, lo = std::min(lo, double(p.z)), hi = std::max(hi, double(p.z));
  EXPECT_NEAR(sum / m.vertexCount(), 0.0, 1e-7);  // float heights
  EXPECT_NEAR(hi - lo, surface::kTerrainRelief, 1e-7);
  size_t green = 0;
  double cov = 0, mean_g = 0;
  for (const glm::vec3& c : m.colors) mean_g += c.y;
  mean_g /= m.vertexCount();
  for (size_t v = 0; v < m.vertexCount(); ++v) {
    green += m.colors[v].y > 0.5f * (0.30f + 0.17f);
    cov += (m.colors[v].y - mean_g) * m.positions[v].z;
  }
  EXPECT_NEAR(double(green) / m.vertexCount(), 0.5, 0.01);  // split at the median height
  EXPECT_GT(cov, 0);                                        // green goes with height
}

TEST(BumpySphere, SteepestFlankIs30DegreesOnAUnitSphere) {
  const Mesh m = gen(SurfaceKind::BumpySphere, 256);
  double steepest = 0, sum_r = 0, sum_slope2 = 0;
  for (size_t v = 0; v < m.vertexCount(); ++v) {
    const glm::dvec3 p(m.positions[v]), n(m.normals[v]);
    const double slope = std::acos(std::clamp(glm::dot(glm::normalize(p), n), -1.0, 1.0));
    steepest = std::max(steepest, degrees(slope));
    sum_r += glm::length(p);
    sum_slope2 += slope * slope;
  }
  // The amplitude is solved on 200k points; the vertices (98k) sample the same field, so
  // their steepest flank is 30 degrees to within the sampling of the maximum.
  EXPECT_NEAR(steepest, surface::kSphereMaxSlopeDeg, 0.3);
  EXPECT_NEAR(sum_r / m.vertexCount(), 1.0, 0.005);
  const double rms = degrees(std::sqrt(sum_slope2 / m.vertexCount()));
  RecordProperty("rms_slope_deg", std::to_string(rms));
  EXPECT_GT(rms, 5.0);  // a real spread of normals, not a smooth sphere
  EXPECT_EQ(m.triangleCount(), 12u * 128 * 128);
}

}  // namespace
}  // namespace aplod
