#include "mesh/topology.h"

#include <numbers>

#include <gtest/gtest.h>

#include "mesh/mesh_io.h"
#include "tests/test_support.h"

namespace aplod {
namespace {

// A torus of n x m quads (each two triangles): closed, genus 1, Euler characteristic 0.
Mesh torus(int n, int m) {
  Mesh t;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < m; ++j) {
      const double u = 2 * std::numbers::pi * i / n, v = 2 * std::numbers::pi * j / m;
      t.positions.emplace_back((2 + std::cos(v)) * std::cos(u), (2 + std::cos(v)) * std::sin(u), std::sin(v));
    }
  auto at = [&](int i, int j) { return static_cast<uint32_t>((i % n) * m + j % m); };
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < m; ++j) {
      t.triangles.emplace_back(at(i, j), at(i + 1, j), at(i + 1, j + 1));
      t.triangles.emplace_back(at(i, j), at(i + 1, j + 1), at(i, j + 1));
    }
  return t;
}

TEST(Topology, TorusHasGenusOne) {
  const Topology t = analyzeTopology(torus(12, 8));
  EXPECT_TRUE(t.closed());
  EXPECT_TRUE(t.oriented());
  EXPECT_EQ(t.euler, 0);
  EXPECT_EQ(t.genus, std::vector<int>{1});
  EXPECT_EQ(t.edges, 3u * 12 * 8);
}

//   3---2
//   | / |   a square of two triangles: 4 boundary edges in one loop, a disk (genus 0)
//   0---1
TEST(Topology, SquareIsADisk) {
  Mesh m;
  m.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  m.triangles = {{0, 1, 2}, {0, 2, 3}};
  const Topology t = analyzeTopology(m);
  EXPECT_EQ(t.boundary_edges, 4u);
  EXPECT_EQ(t.boundary_loops, 1u);
  EXPECT_EQ(t.closed_components, 0u);
  EXPECT_EQ(t.euler, 1);
  EXPECT_EQ(t.genus, std::vector<int>{0});
}

TEST(Topology, SeamVerticesDoNotOpenTheSurface) {
  // The square again, with vertex 2 split in two (a crease along the diagonal).
  Mesh m;
  m.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {1, 1, 0}};
  m.triangles = {{0, 1, 2}, {0, 4, 3}};
  const Topology t = analyzeTopology(m);
  EXPECT_EQ(t.seam_vertices, 2u);
  EXPECT_EQ(t.boundary_edges, 4u);
  EXPECT_EQ(t.components, 1u);
}

TEST(Topology, MisorientedEdgesAreCounted) {
  Mesh m;
  m.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  m.triangles = {{0, 1, 2}, {0, 3, 2}};  // both run the diagonal 0 -> 2
  const Topology t = analyzeTopology(m);
  EXPECT_EQ(t.misoriented_edges, 1u);
  EXPECT_EQ(t.genus, std::vector<int>{-1});
}

TEST(Topology, BundledMeshes) {
  struct Case {
    const char* file;
    size_t components, boundary_edges;
    std::vector<int> genus;
  };
  const Case cases[] = {{"cgal/eight.off", 1, 0, {2}},
                        {"cgal/tetrahedron.off", 1, 0, {0}},
                        {"cgal/mesh_with_border.off", 1, 80, {0}},
                        {"cgal/mushroom.off", 1, 64, {0}},
                        {"knot/knot.obj", 1, 0, {1}},
                        {"spot/spot_triangulated.obj", 1, 0, {0}}};
  for (const Case& c : cases) {
    auto mesh = loadMesh((test::dataDir() / c.file).string());
    ASSERT_TRUE(mesh) << mesh.error().message;
    const Topology t = analyzeTopology(mesh.value());
    EXPECT_EQ(t.components, c.components) << c.file;
    EXPECT_EQ(t.boundary_edges, c.boundary_edges) << c.file;
    EXPECT_EQ(t.genus, c.genus) << c.file;
    EXPECT_TRUE(t.manifold()) << c.file;
    EXPECT_TRUE(t.oriented()) << c.file;
  }
}

}  // namespace
}  // namespace aplod
