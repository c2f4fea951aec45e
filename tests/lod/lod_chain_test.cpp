#include "lod/lod_chain.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include "gen/surfaces.h"
#include "lod/hausdorff.h"
#include "lod/simplify.h"
#include "lod/surface_query.h"
#include "mesh/mesh_io.h"
#include "mesh/topology.h"
#include "tests/test_support.h"

namespace aplod {
namespace {

Mesh loadData(const std::string& name) {
  auto m = loadMesh((test::dataDir() / name).string());
  EXPECT_TRUE(m) << (m ? "" : m.error().message);
  return m ? std::move(m.value()) : Mesh{};
}

LodOptions options(Simplifier engine, size_t min_triangles = 100) {
  LodOptions o;
  o.engine = engine;
  o.min_triangles = min_triangles;
  o.hausdorff_samples = 20000;
  return o;
}

// The invariants of every chain: fewer triangles per level, errors monotone, topology (closedness, components, genus)
// kept.
void checkChain(const Mesh& full, const LodChain& chain, const std::string& what) {
  SCOPED_TRACE(what);
  ASSERT_GE(chain.levels.size(), 2u) << chain.stopped;
  const Topology t0 = analyzeTopology(full);
  for (size_t i = 1; i < chain.levels.size(); ++i) {
    const LodLevel& prev = chain.levels[i - 1];
    const LodLevel& l = chain.levels[i];
    EXPECT_LT(l.mesh.triangleCount(), prev.mesh.triangleCount()) << "level " << i;
    EXPECT_GE(l.error, prev.error) << "level " << i;
    // The measured distance itself grows too, up to the sampling of its maximum.
    EXPECT_GE(l.hausdorff, 0.9 * prev.hausdorff) << "level " << i;
    const Topology t = analyzeTopology(l.mesh);
    EXPECT_EQ(t.closed(), t0.closed()) << "level " << i;
    EXPECT_EQ(t.components, t0.components) << "level " << i;
    if (t0.closed()) {
      EXPECT_EQ(t.genus, t0.genus) << "level " << i;
    }
    EXPECT_EQ(l.mesh.normals.size(), l.mesh.positions.size());
    if (full.hasColors()) {
      EXPECT_EQ(l.mesh.colors.size(), l.mesh.positions.size());
    }
  }
}

class Engines : public ::testing::TestWithParam<Simplifier> {};

TEST_P(Engines, ChainInvariantsOnBundledMeshes) {
  for (const char* name : {"cgal/eight.off", "cgal/mushroom.off", "cgal/mesh_with_border.off", "knot/knot.obj",
                           "spot/spot_triangulated.obj"}) {
    const Mesh full = loadData(name);
    checkChain(full, buildLodChain(full, options(GetParam())), name);
  }
}

TEST_P(Engines, ChainInvariantsOnTestSurfaces) {
  for (const SurfaceInfo& info : surfaceKinds()) {
    GenOptions g;
    g.resolution = 48;
    const Mesh full = generateSurface(info.kind, g);
    checkChain(full, buildLodChain(full, options(GetParam(), 200)), std::string(info.name));
  }
}

INSTANTIATE_TEST_SUITE_P(All, Engines,
                         ::testing::Values(Simplifier::Aplod, Simplifier::Cgal, Simplifier::OpenMesh,
                                           Simplifier::OpenMeshMultipleChoice),
                         [](const auto& param_info) {
                           std::string name(simplifierName(param_info.param));
                           for (char& c : name)
                             if (c == '-') c = '_';
                           return name;
                         });

TEST(LodChain, SharedScansGroupedByTopology) {
  APLOD_REQUIRE_SHARED_DATA(shared);
  // closed genus 0, closed genus 1, open (boundaries); the scans give at least three LODs.
  for (const char* name : {"scans/armadillo-52k.off", "scans/lucy-15k.ply", "color_uv/knot/knot.obj",
                           "scans/stanford-bunny.obj", "color_uv/laurana-vcolor.ply"}) {
    auto full = loadMesh((shared / "meshes" / name).string());
    ASSERT_TRUE(full) << full.error().message;
    LodOptions o = options(Simplifier::Aplod, 500);
    const LodChain chain = buildLodChain(full.value(), o);
    checkChain(full.value(), chain, name);
    if (std::string(name).rfind("scans/", 0) == 0) {
      EXPECT_GE(chain.levels.size(), 3u) << name;
    }
  }
}

// Point-to-triangle distance (Ericson, Real-Time Collision Detection 5.1.5), in double.
double pointTriangleDistance(glm::dvec3 p, glm::dvec3 a, glm::dvec3 b, glm::dvec3 c) {
  const glm::dvec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = glm::dot(ab, ap), d2 = glm::dot(ac, ap);
  if (d1 <= 0 && d2 <= 0) return glm::length(p - a);
  const glm::dvec3 bp = p - b;
  const double d3 = glm::dot(ab, bp), d4 = glm::dot(ac, bp);
  if (d3 >= 0 && d4 <= d3) return glm::length(p - b);
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return glm::length(p - (a + d1 / (d1 - d3) * ab));
  const glm::dvec3 cp = p - c;
  const double d5 = glm::dot(ab, cp), d6 = glm::dot(ac, cp);
  if (d6 >= 0 && d5 <= d6) return glm::length(p - c);
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return glm::length(p - (a + d2 / (d2 - d6) * ac));
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0)
    return glm::length(p - (b + (d4 - d3) / ((d4 - d3) + (d5 - d6)) * (c - b)));
  const double denom = 1 / (va + vb + vc);
  return glm::length(p - (a + ab * (vb * denom) + ac * (vc * denom)));
}

double bruteOneSided(const std::vector<glm::dvec3>& points, const Mesh& m) {
  double worst = 0;
  for (const glm::dvec3& p : points) {
    double best = INFINITY;
    for (const glm::uvec3& t : m.triangles)
      best = std::min(best, pointTriangleDistance(p, m.positions[t.x], m.positions[t.y], m.positions[t.z]));
    worst = std::max(worst, best);
  }
  return worst;
}

// The reported Hausdorff distance against a brute-force one: ten times the samples, each
// against every triangle in double precision.
TEST(LodChain, HausdorffMatchesBruteForce) {
  const Mesh full = loadData("cgal/eight.off");
  LodOptions o = options(Simplifier::Aplod, 100);
  o.hausdorff_samples = LodOptions{}.hausdorff_samples;  // what aplod build uses
  const LodChain chain = buildLodChain(full, o);
  for (size_t i = 1; i < chain.levels.size(); ++i) {
    const Mesh& coarse = chain.levels[i].mesh;
    const double brute = std::max(bruteOneSided(surfaceSamples(full, 50000, 9), coarse),
                                  bruteOneSided(surfaceSamples(coarse, 50000, 10), full));
    // The estimate is a maximum over other samples: within 2% of the dense one on a mesh of
    // this size (the farthest points are near vertices, which both include).
    EXPECT_NEAR(chain.levels[i].hausdorff, brute, 0.02 * brute) << "level " << i;
  }
}

// Scaled by powers of two, float positions scale exactly: the chain must be the same chain,
// errors exactly proportional (no absolute threshold anywhere in the simplifier).
TEST(LodChain, ExactlyScaleInvariantForPowersOfTwo) {
  const Mesh base = loadData("cgal/mushroom.off");
  const LodChain reference = buildLodChain(base, options(Simplifier::Aplod));
  for (double scale : {std::ldexp(1.0, -13), std::ldexp(1.0, 13)}) {
    Mesh scaled = base;
    for (glm::vec3& p : scaled.positions) p *= float(scale);
    const LodChain chain = buildLodChain(scaled, options(Simplifier::Aplod));
    ASSERT_EQ(chain.levels.size(), reference.levels.size()) << scale;
    for (size_t i = 1; i < chain.levels.size(); ++i) {
      EXPECT_EQ(chain.levels[i].mesh.triangles, reference.levels[i].mesh.triangles) << scale << " level " << i;
      EXPECT_NEAR(chain.levels[i].hausdorff / scale, reference.levels[i].hausdorff,
                  1e-9 * reference.levels[i].hausdorff);
    }
  }
}

// Scaled by 1e-4 and 1e4, float rounding differs from the original's and reorders
// near-equal collapses: the same topology, triangle counts within 1%, errors within 15%
// (what such reordering moves a greedy chain's error by), for every engine.
TEST(LodChain, ScaleInvariance) {
  const Mesh base = loadData("cgal/mushroom.off");
  for (Simplifier engine : {Simplifier::Aplod, Simplifier::Cgal}) {
    const LodChain reference = buildLodChain(base, options(engine));
    for (double scale : {1e-4, 1e4}) {
      Mesh scaled = base;
      for (glm::vec3& p : scaled.positions) p *= float(scale);
      const LodChain chain = buildLodChain(scaled, options(engine));
      ASSERT_EQ(chain.levels.size(), reference.levels.size()) << scale;
      for (size_t i = 1; i < chain.levels.size(); ++i) {
        const std::string where =
            std::string(simplifierName(engine)) + " x" + std::to_string(scale) + " level " + std::to_string(i);
        const Topology a = analyzeTopology(chain.levels[i].mesh), b = analyzeTopology(reference.levels[i].mesh);
        EXPECT_EQ(a.closed(), b.closed()) << where;
        EXPECT_EQ(a.components, b.components) << where;
        EXPECT_EQ(a.genus, b.genus) << where;
        EXPECT_NEAR(double(chain.levels[i].mesh.triangleCount()), double(reference.levels[i].mesh.triangleCount()),
                    0.01 * reference.levels[i].mesh.triangleCount())
            << where;
        EXPECT_NEAR(chain.levels[i].hausdorff / scale, reference.levels[i].hausdorff,
                    0.15 * reference.levels[i].hausdorff)
            << where;
      }
    }
  }
}

TEST(LodChain, LevelsOptionMakesThatMany) {
  const Mesh full = loadData("spot/spot_triangulated.obj");
  LodOptions o = options(Simplifier::Aplod);
  o.levels = 2;
  const LodChain chain = buildLodChain(full, o);
  EXPECT_EQ(chain.levels.size(), 3u);
  EXPECT_NE(chain.stopped.find("2 levels"), std::string::npos) << chain.stopped;
}

// --triangles and --ratios: one level per entry, each at its count (within the 5% a level
// may stall short of it); entries not below the full mesh, or rounding to the level
// before's count, are left out and said.
TEST(LodChain, ExplicitTargetsPerLevel) {
  const Mesh full = loadData("spot/spot_triangulated.obj");  // 5,856 triangles
  LodOptions o = options(Simplifier::Aplod);
  o.triangles = {9000, 2000, 500};
  const LodChain counts = buildLodChain(full, o);
  ASSERT_EQ(counts.levels.size(), 3u);
  EXPECT_EQ(counts.levels[1].target, 2000u);
  EXPECT_EQ(counts.levels[2].target, 500u);
  for (size_t i = 1; i < 3; ++i) EXPECT_LE(counts.levels[i].mesh.triangleCount(), counts.levels[i].target) << i;
  EXPECT_NE(counts.stopped.find("1 level(s) asked for left out"), std::string::npos) << counts.stopped;
  o.triangles.clear();
  o.ratios = {0.5, 0.1};
  const LodChain ratios = buildLodChain(full, o);
  ASSERT_EQ(ratios.levels.size(), 3u);
  EXPECT_EQ(ratios.levels[1].target, 2928u);  // of the full mesh, not of the level before
  EXPECT_EQ(ratios.levels[2].target, 586u);
  EXPECT_NE(ratios.stopped.find("made the 2 levels asked for"), std::string::npos) << ratios.stopped;
}

// --target-error: each level's measured error is at most its target, in world units or as
// a share of the diameter, and it is the coarsest the search found: the same simplifier
// taken from the level before to 20% fewer triangles exceeds the target (error falls about
// as 1 / triangles: 20% fewer adds some 25%, well past the search's 5% bracket).
TEST(LodChain, TargetErrorPerLevel) {
  const Mesh full = loadData("spot/spot_triangulated.obj");
  const double diameter = 2 * boundingSphere(full).radius;
  LodOptions o = options(Simplifier::Aplod);
  o.target_errors = {{0.002, true}, {0.008, true}};
  const LodChain chain = buildLodChain(full, o);
  ASSERT_EQ(chain.levels.size(), 3u) << chain.stopped;
  EXPECT_NE(chain.stopped.find("made 2 of the 2 levels asked for by their error"), std::string::npos) << chain.stopped;
  const Mesh welded = positionWelded(full);
  const SurfaceQuery welded_query(welded);
  for (size_t i = 1; i < 3; ++i) {
    const double target = o.target_errors[i - 1].value * diameter;
    const LodLevel& l = chain.levels[i];
    EXPECT_LE(l.hausdorff, target) << i;
    EXPECT_LT(l.mesh.triangleCount(), chain.levels[i - 1].mesh.triangleCount()) << i;
    const Mesh& from = i == 1 ? welded : positionWelded(chain.levels[i - 1].mesh);
    std::vector<Mesh> fewer = simplifyChain(from, {l.mesh.triangleCount() * 4 / 5}, o.engine);
    ASSERT_FALSE(fewer.empty());
    const SurfaceQuery query(fewer.back());
    EXPECT_GT(hausdorffDistance(welded, welded_query, fewer.back(), query, o.hausdorff_samples).value(), target) << i;
  }
  // In world units, the same figures give the same levels.
  o.target_errors = {{0.002 * diameter, false}, {0.008 * diameter, false}};
  const LodChain units = buildLodChain(full, o);
  ASSERT_EQ(units.levels.size(), 3u);
  for (size_t i = 1; i < 3; ++i) EXPECT_EQ(units.levels[i].mesh.triangleCount(), chain.levels[i].mesh.triangleCount());
  // An error no coarser level can meet (below the first level's): left out, and said.
  o.target_errors = {{0.002, true}, {0.001, true}};
  const LodChain missed = buildLodChain(full, o);
  EXPECT_EQ(missed.levels.size(), 2u);
  EXPECT_NE(missed.stopped.find("no coarser level meets the error"), std::string::npos) << missed.stopped;
}

// --keep-creases: the same levels (the simplifier does not see normals), with the v-grooves'
// sharp edges split into two vertices each on the coarse levels.
TEST(LodChain, KeepCreasesSplitsTheCoarseNormalsOnly) {
  GenOptions g;
  g.resolution = 32;
  const Mesh full = generateSurface(SurfaceKind::VGrooves, g);
  LodOptions o = options(Simplifier::Aplod);
  o.levels = 1;
  const LodChain smooth = buildLodChain(full, o);
  o.keep_creases_deg = 30;
  const LodChain hard = buildLodChain(full, o);
  ASSERT_EQ(smooth.levels.size(), 2u);
  ASSERT_EQ(hard.levels.size(), 2u);
  EXPECT_EQ(hard.levels[0].mesh.vertexCount(), full.vertexCount());  // the full mesh untouched
  EXPECT_EQ(hard.levels[1].mesh.triangleCount(), smooth.levels[1].mesh.triangleCount());
  EXPECT_EQ(hard.levels[1].hausdorff, smooth.levels[1].hausdorff);
  EXPECT_GT(hard.levels[1].mesh.vertexCount(), smooth.levels[1].mesh.vertexCount());
  checkMesh(hard.levels[1].mesh);
}

TEST(LodChain, TinyMeshStopsWithAReason) {
  const Mesh full = loadData("cgal/tetrahedron.off");
  const LodChain chain = buildLodChain(full, options(Simplifier::Aplod));
  EXPECT_EQ(chain.levels.size(), 1u);
  EXPECT_FALSE(chain.stopped.empty());
}

}  // namespace
}  // namespace aplod
