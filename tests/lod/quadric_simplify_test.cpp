// aplod's quadric engine on tiny meshes with exact expected outputs, in meshoptimizer's
// manner: inputs that must not change, the link condition, the fold-over guard and the
// boundary constraints, each on a mesh drawn in its comment.
#include "lod/quadric_simplify.h"

#include <algorithm>
#include <cmath>
#include <random>

#include <gtest/gtest.h>
#include <tbb/global_control.h>
#include <glm/geometric.hpp>

#include "gen/surfaces.h"
#include "lod/simplify.h"
#include "mesh/topology.h"

namespace aplod {
namespace {

Mesh meshOf(std::vector<glm::vec3> positions, std::vector<glm::uvec3> triangles) {
  Mesh m;
  m.positions = std::move(positions);
  m.triangles = std::move(triangles);
  return m;
}

// The two triangles of each cell of an n x n grid of (n + 1)^2 vertices, row by row.
std::vector<glm::uvec3> gridTriangles(uint32_t n) {
  std::vector<glm::uvec3> t;
  for (uint32_t y = 0; y < n; ++y)
    for (uint32_t x = 0; x < n; ++x) {
      const uint32_t a = (n + 1) * y + x;
      t.push_back({a, a + 1, a + n + 2});
      t.push_back({a, a + n + 2, a + n + 1});
    }
  return t;
}

// Whether some vertex of m is within 1e-6 of p (the placement solves a 3 x 3 system:
// corners come out within rounding of where they were).
bool hasVertexNear(const Mesh& m, glm::vec3 p) {
  return std::any_of(m.positions.begin(), m.positions.end(), [&](glm::vec3 q) { return glm::length(q - p) < 1e-6f; });
}

double area(const Mesh& m) {
  double a = 0;
  for (size_t f = 0; f < m.triangleCount(); ++f) a += 0.5 * glm::length(faceNormalTimes2Area(m, f));
  return a;
}

//        3
//       /|\      A closed tetrahedron: every edge's ends share both other vertices, and
//      / | \     collapsing any edge would leave two copies of one triangle, back to back.
//     0--|--2    The link condition (the edge between the two opposite corners is in both
//      \ | /     ends' links) forbids every collapse: the tetrahedron comes back unchanged.
//       \|/
//        1
TEST(QuadricSimplify, TetrahedronCannotBeSimplified) {
  const Mesh tetra = meshOf({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}}, {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}});
  EXPECT_TRUE(simplifyQuadricChain(tetra, {2}).empty()) << "no level: nothing could be removed";
}

//   t0 ---- t1 ---- t2 ---- t0     An open cylinder of two 3-vertex rings (6 triangles):
//   | \      | \      | \    |     the ring edges fail the link condition (their ends also
//   |   \    |   \    |   \  |     share the third ring vertex, which no face of the edge
//   b0 ---- b1 ---- b2 ---- b0     has), and the vertical and diagonal edges join the two
//                                  boundaries (a collapse would pinch them together).
TEST(QuadricSimplify, LinkConditionKeepsATriangularCylinderWhole) {
  std::vector<glm::vec3> p;
  for (int i = 0; i < 3; ++i) p.emplace_back(std::cos(2.0944 * i), std::sin(2.0944 * i), 1.0f);  // t_i = i
  for (int i = 0; i < 3; ++i) p.emplace_back(std::cos(2.0944 * i), std::sin(2.0944 * i), 0.0f);  // b_i = 3 + i
  std::vector<glm::uvec3> t;
  for (uint32_t i = 0; i < 3; ++i) {
    const uint32_t j = (i + 1) % 3;
    t.push_back({i, 3 + i, 3 + j});
    t.push_back({i, 3 + j, j});
  }
  const Mesh cylinder = meshOf(p, t);
  ASSERT_EQ(analyzeTopology(cylinder).boundary_loops, 2u);
  EXPECT_TRUE(simplifyQuadricChain(cylinder, {4, 2}).empty());
}

// A flat square of 2 x 2 cells (9 vertices, 8 triangles) down to 2 triangles: the only
// mesh with two triangles that keeps the boundary is the square's own two halves, on its
// four corners.
//   6---7---8        6-------8
//   | / | / |        |     / |
//   3---4---5   ->   |   /   |
//   | / | / |        | /     |
//   0---1---2        0-------2
TEST(QuadricSimplify, SquareOfFourCellsBecomesItsTwoHalves) {
  std::vector<glm::vec3> p;
  for (int y = 0; y <= 2; ++y)
    for (int x = 0; x <= 2; ++x) p.emplace_back(0.5f * x, 0.5f * y, 0.0f);
  std::vector<glm::uvec3> t;
  for (uint32_t y = 0; y < 2; ++y)
    for (uint32_t x = 0; x < 2; ++x) {
      const uint32_t a = 3 * y + x;
      t.push_back({a, a + 1, a + 4});
      t.push_back({a, a + 4, a + 3});
    }
  const std::vector<Mesh> levels = simplifyQuadricChain(meshOf(p, t), {2});
  ASSERT_EQ(levels.size(), 1u);
  const Mesh& m = levels[0];
  ASSERT_EQ(m.triangleCount(), 2u);
  ASSERT_EQ(m.vertexCount(), 4u);
  for (const glm::vec3 corner : {glm::vec3(0, 0, 0), glm::vec3(1, 0, 0), glm::vec3(0, 1, 0), glm::vec3(1, 1, 0)})
    EXPECT_TRUE(hasVertexNear(m, corner)) << corner.x << ", " << corner.y;
  for (size_t f = 0; f < 2; ++f) EXPECT_GT(faceNormalTimes2Area(m, f).z, 0) << "face " << f << " turned over";
  EXPECT_NEAR(area(m), 1.0, 1e-6);  // the square's area, up to the corners' rounding
}

// A flat square of 24 x 24 cells whose interior vertices are pushed off the grid (up to
// 0.25 of a cell each way: every triangle still positive, but many collapses to an edge's
// midpoint or to one of its ends would turn a neighbouring triangle over). Down to 1/16 of the
// triangles, the fold-over guard keeps every triangle facing +z, and the boundary
// constraints keep the square's outline: its corners, its sides straight, its area.
// --lock-border: on a square grid (a bumpy height field, so that the border's straight runs
// are no cheaper than the inside) every one of the 4 n border vertices stays, where the
// unlocked collapse removes most of them; the level still gets near its target.
TEST(QuadricSimplify, LockBorderKeepsEveryBorderVertex) {
  constexpr int n = 16;
  std::vector<glm::vec3> p;
  for (int y = 0; y <= n; ++y)
    for (int x = 0; x <= n; ++x)
      p.emplace_back(float(x) / n, float(y) / n, 0.05f * std::sin(0.9f * x) * std::cos(0.7f * y));
  const std::vector<glm::uvec3> t = gridTriangles(n);
  const Mesh grid = meshOf(p, t);
  std::vector<glm::vec3> border;
  for (const glm::vec3& q : p)
    if (q.x == 0 || q.y == 0 || q.x == 1 || q.y == 1) border.push_back(q);
  ASSERT_EQ(border.size(), 4u * n);
  auto kept = [&](const Mesh& m) {
    size_t count = 0;
    for (const glm::vec3& q : border)
      count += std::any_of(m.positions.begin(), m.positions.end(), [&](const glm::vec3& r) { return r == q; });
    return count;
  };
  const size_t target = 2 * n * n / 8;
  const std::vector<Mesh> locked = simplifyQuadricChain(grid, {target}, {}, true);
  const std::vector<Mesh> free = simplifyQuadricChain(grid, {target});
  ASSERT_EQ(locked.size(), 1u);
  ASSERT_EQ(free.size(), 1u);
  EXPECT_EQ(kept(locked[0]), border.size());
  EXPECT_LT(kept(free[0]), border.size() / 2);
  // 64 border vertices need at least 62 triangles along the border alone; the target is 64.
  EXPECT_LE(locked[0].triangleCount(), target + target / 20);
}

TEST(QuadricSimplify, FoldOverGuardAndBoundaryOnAJitteredSquareGrid) {
  constexpr int n = 24;
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> jitter(-0.25f, 0.25f);
  std::vector<glm::vec3> p;
  for (int y = 0; y <= n; ++y)
    for (int x = 0; x <= n; ++x) {
      const bool inside = x > 0 && x < n && y > 0 && y < n;
      p.emplace_back((x + (inside ? jitter(rng) : 0.0f)) / n, (y + (inside ? jitter(rng) : 0.0f)) / n, 0.0f);
    }
  const std::vector<glm::uvec3> t = gridTriangles(n);
  const Mesh grid = meshOf(p, t);
  for (size_t f = 0; f < grid.triangleCount(); ++f) ASSERT_GT(faceNormalTimes2Area(grid, f).z, 0) << "input face " << f;
  const std::vector<Mesh> levels = simplifyQuadricChain(grid, {2 * n * n / 4, 2 * n * n / 16});
  ASSERT_EQ(levels.size(), 2u);
  for (const Mesh& m : levels) {
    SCOPED_TRACE(std::to_string(m.triangleCount()) + " triangles");
    for (size_t f = 0; f < m.triangleCount(); ++f)
      EXPECT_GT(faceNormalTimes2Area(m, f).z, 0) << "face " << f << " turned over";
    for (const glm::vec3 corner : {glm::vec3(0, 0, 0), glm::vec3(1, 0, 0), glm::vec3(0, 1, 0), glm::vec3(1, 1, 0)})
      EXPECT_TRUE(hasVertexNear(m, corner)) << "the corner " << corner.x << ", " << corner.y << " went";
    // Every boundary vertex stays on the square's outline.
    for (const glm::vec3 q : m.positions) {
      const float to_side = std::min({std::abs(q.x), std::abs(q.y), std::abs(1 - q.x), std::abs(1 - q.y)});
      const bool inside = q.x > 1e-6f && q.x < 1 - 1e-6f && q.y > 1e-6f && q.y < 1 - 1e-6f;
      EXPECT_TRUE(inside || to_side < 1e-6f) << q.x << ", " << q.y << " left the square";
    }
    const Topology topo = analyzeTopology(m);
    EXPECT_EQ(topo.boundary_loops, 1u);
    EXPECT_EQ(topo.components, 1u);
    EXPECT_NEAR(area(m), 1.0, 1e-5);  // float positions: the sum of their rounding over the triangles
  }
}

// A flat strip of six cells with a waist: its two boundary vertices at x = 3 are 0.01
// apart, so the rung between them is the cheapest edge once the straight runs of the
// outline are gone (moving each end 0.005 off its outline costs ~1e-5; any other collapse
// moves a corner by 1). Both ends are on the boundary but the edge is not: collapsing it
// would pinch the strip into two halves joined at one vertex. Down to 4 triangles, the
// strip stays one manifold disk with one boundary loop, and the waist two vertices.
//   t0--t1--t2      t4--t5--t6
//   |  / |  / \    / |  / |  /|
//   | /  | /   t3-/  | /  | / |
//   |/   |/    b3    |/   |/  |
//   b0--b1--b2 ---- b4--b5--b6
TEST(QuadricSimplify, AnEdgeJoiningTwoBoundariesIsNotCollapsed) {
  std::vector<glm::vec3> p;
  for (int x = 0; x <= 6; ++x) p.emplace_back(x, x == 3 ? 0.005f : 1.0f, 0.0f);    // t_x = x
  for (int x = 0; x <= 6; ++x) p.emplace_back(x, x == 3 ? -0.005f : -1.0f, 0.0f);  // b_x = 7 + x
  std::vector<glm::uvec3> t;
  for (uint32_t x = 0; x < 6; ++x) {
    t.push_back({x, 7 + x, 8 + x});
    t.push_back({x, 8 + x, x + 1});
  }
  const Mesh strip = meshOf(p, t);
  ASSERT_TRUE(analyzeTopology(strip).manifold());
  const std::vector<Mesh> levels = simplifyQuadricChain(strip, {4});
  ASSERT_EQ(levels.size(), 1u);
  const Mesh& m = levels[0];
  const Topology topo = analyzeTopology(m);
  EXPECT_EQ(topo.nonmanifold_vertices, 0u) << "the waist was pinched to one vertex";
  EXPECT_EQ(topo.boundary_loops, 1u);
  EXPECT_EQ(topo.components, 1u);
  // The waist stays open: at x = 3 one vertex either side of the axis.
  const auto atWaist = [&](float side) {
    return std::any_of(m.positions.begin(), m.positions.end(),
                       [&](glm::vec3 q) { return std::abs(q.x - 3) < 1e-4f && side * q.y > 0; });
  };
  EXPECT_TRUE(atWaist(1) && atWaist(-1)) << "the waist closed";
}

// The edges are ranked in parallel and the collapses run in one thread, in an order that
// must not depend on how the ranking was split: one thread and two give the same chain, bit
// for bit, on a bumpy sphere large enough for the prefetching path (over 2^16 vertices).
TEST(QuadricSimplify, TheChainDoesNotDependOnTheThreadCount) {
  GenOptions g;
  g.resolution = 256;
  const Mesh sphere = positionWelded(generateSurface(SurfaceKind::BumpySphere, g));
  ASSERT_GT(sphere.vertexCount(), size_t{1} << 16);
  const std::vector<size_t> targets = {sphere.triangleCount() / 4, sphere.triangleCount() / 16};
  std::vector<Mesh> chains[2];
  for (int threads : {1, 2}) {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, static_cast<size_t>(threads));
    chains[threads - 1] = simplifyQuadricChain(sphere, targets);
  }
  ASSERT_EQ(chains[0].size(), 2u);
  ASSERT_EQ(chains[1].size(), 2u);
  for (size_t i = 0; i < 2; ++i) {
    EXPECT_LE(chains[0][i].triangleCount(), targets[i]);
    EXPECT_EQ(chains[0][i].triangles, chains[1][i].triangles) << "level " << i;
    EXPECT_EQ(chains[0][i].positions, chains[1][i].positions) << "level " << i;
  }
}

}  // namespace
}  // namespace aplod
