#include "mesh/mesh_clean.h"

#include <cmath>
#include <numbers>
#include <numeric>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include "mesh/mesh.h"
#include "mesh/mesh_graph.h"
#include "mesh/topology.h"

namespace aplod {
namespace {

using ::testing::HasSubstr;

RawMesh raw(std::vector<glm::vec3> positions, const std::vector<std::vector<uint32_t>>& polygons) {
  RawMesh m;
  m.positions = std::move(positions);
  for (const auto& p : polygons) m.addPolygon(p.data(), p.size());
  return m;
}

Mesh clean(RawMesh m, CleanStats* stats) {
  auto result = cleanMesh(std::move(m), "test.obj", stats);
  EXPECT_TRUE(result) << (result ? "" : result.error().message);
  return result ? std::move(result.value()) : Mesh{};
}

double signedVolume(const Mesh& m) {
  double v = 0;
  for (size_t f = 0; f < m.triangleCount(); ++f)
    v += glm::dot(glm::dvec3(m.positions[m.triangles[f].x]), faceNormalTimes2Area(m, f));
  return v / 6.0;
}

size_t maxFacesPerEdge(const Mesh& m) {
  const EdgeGraph g = buildEdgeGraph(m.triangles);
  uint32_t most = 0;
  for (uint32_t e = 0; e < g.edgeCount(); ++e) most = std::max(most, g.faceCount(e));
  return most;
}

// The unit tetrahedron of CGAL's data, stored inside-out (each face's normal points in):
//      3
//      |\      0 = origin, 1 = +x, 2 = +y, 3 = +z
//      0--1
const std::vector<glm::vec3> kTetra = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};

TEST(CleanMesh, InsideOutClosedMeshIsTurnedOutward) {
  CleanStats st;
  const Mesh m = clean(raw(kTetra, {{0, 1, 2}, {0, 3, 1}, {0, 2, 3}, {1, 3, 2}}), &st);
  EXPECT_EQ(st.faces_flipped, 4u);
  EXPECT_NEAR(signedVolume(m), 1.0 / 6.0, 1e-12);  // exact in double for unit coordinates
}

TEST(CleanMesh, OutwardClosedMeshIsLeftAlone) {
  CleanStats st;
  const Mesh m = clean(raw(kTetra, {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}}), &st);
  EXPECT_EQ(st.faces_flipped, 0u);
  EXPECT_EQ(m.triangles[0], glm::uvec3(0, 2, 1));
}

// One face of a consistent outward tetrahedron reversed: exactly that face flips back.
TEST(CleanMesh, OneInconsistentFaceFlips) {
  CleanStats st;
  const Mesh m = clean(raw(kTetra, {{0, 2, 1}, {0, 1, 3}, {0, 2, 3}, {1, 2, 3}}), &st);
  EXPECT_EQ(st.faces_flipped, 1u);
  EXPECT_TRUE(analyzeTopology(m).oriented());
  EXPECT_GT(signedVolume(m), 0);
}

// An open surface of four faces, three wound counter-clockwise seen from +z and one (D)
// the other way; the minority flips, whatever face the propagation starts from.
//   2---3---5
//   | D/ \ C|    A = (0 1 3), B = (1 4 5), C = (1 5 3), D = (0 2 3): D runs 3->0 like A
//   0---1---4
TEST(CleanMesh, OpenSurfaceKeepsTheMajorityOrientation) {
  CleanStats st;
  const Mesh m = clean(raw({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}, {2, 0, 0}, {2, 1, 0}},
                           {{0, 1, 3}, {1, 4, 5}, {1, 5, 3}, {0, 2, 3}}),
                       &st);
  EXPECT_EQ(st.faces_flipped, 1u);
  EXPECT_TRUE(analyzeTopology(m).oriented());
  for (size_t f = 0; f < m.triangleCount(); ++f) EXPECT_GT(faceNormalTimes2Area(m, f).z, 0) << "face " << f;
}

TEST(CleanMesh, VertexNormalsDecideTheOrientation) {
  RawMesh r = raw({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, {{0, 1, 2}});  // winding says +z
  r.normals.assign(3, glm::vec3(0, 0, -1));                         // the file's normals say -z
  CleanStats st;
  const Mesh m = clean(std::move(r), &st);
  EXPECT_EQ(st.faces_flipped, 1u);
  EXPECT_LT(faceNormalTimes2Area(m, 0).z, 0);
}

//   3-----2
//   |     |   a quad split into (0 1 2) (0 2 3), plus: a repeated-index face (0 0 1),
//   |     |   a zero-area face on the collinear points 0, 1, 4, a duplicate of (0 1 2)
//   0--4--1   in another winding, and vertex 5, which no face uses.
TEST(CleanMesh, RemovesDegenerateAndDuplicateFacesAndUnreferencedVertices) {
  CleanStats st;
  const Mesh m = clean(raw({{0, 0, 0}, {2, 0, 0}, {2, 2, 0}, {0, 2, 0}, {1, 0, 0}, {9, 9, 9}},
                           {{0, 1, 2}, {0, 2, 3}, {0, 0, 1}, {0, 4, 1}, {2, 1, 0}}),
                       &st);
  EXPECT_EQ(st.degenerate_faces, 2u);
  EXPECT_EQ(st.duplicate_faces, 1u);
  EXPECT_EQ(st.unreferenced_vertices, 2u);  // vertex 4 lost its only face; 5 never had one
  EXPECT_EQ(m.triangleCount(), 2u);
  EXPECT_EQ(m.vertexCount(), 4u);
}

// Two triangles sharing the edge 1-2, the second written with its own copies 3 and 4
// of vertices 1 and 2.
//   2,4---5
//   |  \  |
//   0---1,3
TEST(CleanMesh, MergesExactDuplicateVertices) {
  RawMesh r = raw({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}}, {{0, 1, 2}, {3, 5, 4}});
  r.normals.assign(6, glm::vec3(0, 0, 1));
  CleanStats st;
  const Mesh m = clean(std::move(r), &st);
  EXPECT_EQ(st.duplicate_vertices, 2u);
  EXPECT_EQ(m.vertexCount(), 4u);
  EXPECT_EQ(analyzeTopology(m).seam_vertices, 0u);
}

// The same, but the copies carry another normal: a crease along 1-2, kept as a seam.
TEST(CleanMesh, KeepsVerticesWhoseAttributesDiffer) {
  RawMesh r = raw({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}}, {{0, 1, 2}, {3, 5, 4}});
  r.normals = {{0, 0, 1}, {0, 0, 1}, {0, 0, 1}, {0, 0.6f, 0.8f}, {0, 0.6f, 0.8f}, {0, 0.6f, 0.8f}};
  CleanStats st;
  const Mesh m = clean(std::move(r), &st);
  EXPECT_EQ(st.duplicate_vertices, 0u);
  EXPECT_EQ(m.vertexCount(), 6u);
  const Topology t = analyzeTopology(m);
  EXPECT_EQ(t.seam_vertices, 4u);
  EXPECT_EQ(t.boundary_edges, 4u);  // between positions the crease is an interior edge
  EXPECT_EQ(t.components, 1u);
}

// Three triangles on the edge 0-1 (a "book" with three pages): non-manifold. After
// cleaning no edge has more than two faces and the pages are still all there.
TEST(CleanMesh, CutsNonManifoldEdges) {
  CleanStats st;
  const Mesh m =
      clean(raw({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}}, {{0, 1, 2}, {1, 0, 3}, {0, 1, 4}}), &st);
  EXPECT_EQ(st.nonmanifold_edges, 1u);
  EXPECT_EQ(m.triangleCount(), 3u);
  EXPECT_LE(maxFacesPerEdge(m), 2u);
  EXPECT_EQ(analyzeTopology(m).nonmanifold_edges, 1u);  // between positions it still is one
}

// Two triangles touching at vertex 0 only (a bow tie): vertex 0 gets a second copy.
TEST(CleanMesh, SplitsNonManifoldVertices) {
  CleanStats st;
  const Mesh m = clean(raw({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {-1, 0, 0}, {-1, -1, 0}}, {{0, 1, 2}, {0, 3, 4}}), &st);
  EXPECT_EQ(st.nonmanifold_vertices, 1u);
  EXPECT_EQ(m.vertexCount(), 6u);
  const EdgeGraph g = buildEdgeGraph(m.triangles);
  const auto fans = cornerFans(m.triangles, g, nullptr, m.vertexCount());
  EXPECT_EQ(*std::max_element(fans.begin(), fans.end()), 0u);  // every vertex one fan
  EXPECT_EQ(analyzeTopology(m).nonmanifold_vertices, 1u);
}

TEST(CleanMesh, ReportsNonOrientableSurfaces) {
  // A Moebius strip of 6 quads: the last quad joins the first edge reversed.
  std::vector<glm::vec3> p;
  const int n = 6;
  for (int i = 0; i < n; ++i) {
    const double a = 2 * std::numbers::pi * i / n, twist = a / 2;
    const glm::dvec3 centre(std::cos(a), std::sin(a), 0),
        out(std::cos(a) * std::cos(twist), std::sin(a) * std::cos(twist), std::sin(twist));
    p.emplace_back(centre + 0.3 * out);
    p.emplace_back(centre - 0.3 * out);
  }
  std::vector<std::vector<uint32_t>> quads;
  for (uint32_t i = 0; i < n; ++i) {
    const uint32_t a = 2 * i, b = 2 * i + 1, c = 2 * ((i + 1) % n), d = c + 1;
    quads.push_back(i + 1 < n ? std::vector<uint32_t>{a, c, d, b} : std::vector<uint32_t>{a, d, c, b});
  }
  CleanStats st;
  const Mesh m = clean(raw(p, quads), &st);
  EXPECT_EQ(st.nonorientable_components, 1u);
  EXPECT_EQ(analyzeTopology(m).genus[0], -1);
}

TEST(CleanMesh, SplitsVerticesAtNormalSeams) {
  // An OBJ-style cube: 8 positions, 6 quads, one normal per face (vn per corner).
  RawMesh r = raw({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}},
                  {{0, 3, 2, 1}, {4, 5, 6, 7}, {0, 1, 5, 4}, {2, 3, 7, 6}, {1, 2, 6, 5}, {0, 4, 7, 3}});
  r.normal_values = {{0, 0, -1}, {0, 0, 1}, {0, -1, 0}, {0, 1, 0}, {1, 0, 0}, {-1, 0, 0}};
  for (uint32_t f = 0; f < 6; ++f)
    for (int k = 0; k < 4; ++k) r.corner_normals.push_back(f);
  CleanStats st;
  const Mesh m = clean(std::move(r), &st);
  EXPECT_EQ(st.normal_seam_splits, 16u);  // each corner of the cube is in three faces
  EXPECT_EQ(m.vertexCount(), 24u);
  for (size_t f = 0; f < m.triangleCount(); ++f) {
    const glm::dvec3 n = glm::normalize(faceNormalTimes2Area(m, f));
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(glm::dot(n, glm::dvec3(m.normals[m.triangles[f][k]])), 1.0, 1e-12);
  }
  const Topology t = analyzeTopology(m);  // still a closed cube between positions
  EXPECT_TRUE(t.closed());
  EXPECT_EQ(t.genus, std::vector<int>{0});
}

TEST(CleanMesh, RepairsZeroNormals) {
  RawMesh r = raw({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, {{0, 1, 2}});
  r.normals = {{0, 0, 2}, {0, 0, 0}, {0, 0, 1}};
  CleanStats st;
  const Mesh m = clean(std::move(r), &st);
  EXPECT_EQ(st.normals_repaired, 1u);
  for (const glm::vec3& n : m.normals) EXPECT_EQ(n, glm::vec3(0, 0, 1));
}

TEST(CleanMesh, RejectsNonFiniteCoordinates) {
  for (float bad : {std::nanf(""), INFINITY, -INFINITY}) {
    const auto result = cleanMesh(raw({{0, 0, 0}, {1, bad, 0}, {0, 1, 0}}, {{0, 1, 2}}), "bad.ply");
    ASSERT_FALSE(result);
    EXPECT_THAT(result.error().message, HasSubstr("bad.ply: vertex 1 has a non-finite coordinate"));
  }
}

TEST(CleanMesh, RejectsMeshesWithoutFaces) {
  auto none = cleanMesh(raw({{0, 0, 0}}, {}), "points.ply");
  ASSERT_FALSE(none);
  EXPECT_THAT(none.error().message, HasSubstr("points.ply: no faces"));
  auto degenerate = cleanMesh(raw({{0, 0, 0}, {1, 0, 0}, {2, 0, 0}}, {{0, 1, 2}}), "line.ply");
  ASSERT_FALSE(degenerate);
  EXPECT_THAT(degenerate.error().message, HasSubstr("all 1 triangles are degenerate"));
}

double polygonArea2d(const std::vector<glm::vec3>& p) {
  double a = 0;
  for (size_t i = 0; i < p.size(); ++i)
    a += double(p[i].x) * p[(i + 1) % p.size()].y - double(p[(i + 1) % p.size()].x) * p[i].y;
  return 0.5 * a;
}

// An L-shaped hexagon whose fan from corner 1 would put a triangle outside it:
//   5---4
//   |   |
//   |   3---2
//   0-------1
TEST(Triangulate, ConcavePolygonIsEarClipped) {
  const std::vector<glm::vec3> l = {{0, 0, 0}, {2, 0, 0}, {2, 1, 0}, {1, 1, 0}, {1, 2, 0}, {0, 2, 0}};
  // Start at the reflex corner 3 so that a fan would fail.
  std::vector<glm::vec3> rotated(l.begin() + 3, l.end());
  rotated.insert(rotated.end(), l.begin(), l.begin() + 3);
  const std::vector<uint32_t> tris = triangulatePolygon(rotated);
  ASSERT_EQ(tris.size(), 12u);
  double area = 0;
  for (size_t t = 0; t < tris.size(); t += 3) {
    const double a = polygonArea2d({rotated[tris[t]], rotated[tris[t + 1]], rotated[tris[t + 2]]});
    EXPECT_GT(a, 0) << "triangle " << t / 3 << " is flipped or empty";
    area += a;
  }
  EXPECT_DOUBLE_EQ(area, polygonArea2d(l));  // 3: exact for these integer corners
}

TEST(Triangulate, ClockwiseAndTiltedPolygonsKeepTheirWinding) {
  // A square in the plane x + y + z = 1, listed clockwise seen from +(1,1,1).
  const glm::vec3 o(1.0f / 3), u = glm::normalize(glm::vec3(1, -1, 0)), v = glm::normalize(glm::vec3(1, 1, -2));
  const std::vector<glm::vec3> sq = {o, o + v, o + u + v, o + u};
  const std::vector<uint32_t> tris = triangulatePolygon(sq);
  ASSERT_EQ(tris.size(), 6u);
  const glm::vec3 polygon_normal = glm::cross(v, u);
  for (size_t t = 0; t < 6; t += 3) {
    const glm::vec3 n = glm::cross(sq[tris[t + 1]] - sq[tris[t]], sq[tris[t + 2]] - sq[tris[t]]);
    EXPECT_GT(glm::dot(n, polygon_normal), 0);
  }
}

// Hard edges kept: a cube's corners split into one copy per face they touch (its 90 degree
// edges are sharper than 30), each normal its face's; at 100 degrees nothing is split and
// the normals are the smooth area-weighted ones.
TEST(SplitCreaseNormals, ACubeKeepsItsEdgesOnlyBelowTheirAngle) {
  Mesh cube;
  for (int i = 0; i < 8; ++i) cube.positions.emplace_back(i & 1, (i >> 1) & 1, (i >> 2) & 1);
  cube.triangles = {{0, 2, 3}, {0, 3, 1}, {4, 5, 7}, {4, 7, 6}, {0, 1, 5}, {0, 5, 4},
                    {2, 6, 7}, {2, 7, 3}, {0, 4, 6}, {0, 6, 2}, {1, 3, 7}, {1, 7, 5}};
  cube.colors.assign(8, glm::vec3(0.5f));
  Mesh hard = cube;
  EXPECT_EQ(splitCreaseNormals(hard, 30), 16u);  // 8 corners x 3 faces = 24 vertices
  checkMesh(hard);
  EXPECT_EQ(hard.vertexCount(), 24u);
  EXPECT_EQ(hard.colors.size(), 24u);  // copies carry the other attributes
  for (size_t f = 0; f < hard.triangleCount(); ++f) {
    const glm::dvec3 face = glm::normalize(faceNormalTimes2Area(hard, f));
    for (int k = 0; k < 3; ++k)
      EXPECT_NEAR(glm::dot(glm::dvec3(hard.normals[hard.triangles[f][k]]), face), 1.0, 1e-6) << f << " " << k;
  }
  Mesh soft = cube;
  EXPECT_EQ(splitCreaseNormals(soft, 100), 0u);
  const std::vector<glm::vec3> smooth = computeVertexNormals(cube.positions, cube.triangles);
  for (size_t v = 0; v < 8; ++v) EXPECT_NEAR(glm::dot(soft.normals[v], smooth[v]), 1.0f, 1e-6f) << v;
}

}  // namespace
}  // namespace aplod
