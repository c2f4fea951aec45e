// Every mesh of the shared collection (../shared/data/meshes, see its SOURCES.md) against
// the counts its SOURCES.md gives, and against OpenMesh 9.0's reader as an independent
// oracle where OpenMesh reads the file correctly. Skipped when the collection is absent.
#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "mesh/mesh_io.h"
#include "mesh/topology.h"
#include "tests/test_support.h"

namespace aplod {
namespace {

using ::testing::HasSubstr;

struct SharedMesh {
  const char* path;             // under meshes/
  size_t vertices;              // V in SOURCES.md (the file's vertices; welded corners for STL)
  size_t triangles;             // T in SOURCES.md (polygons fan-triangulated)
  long boundary_edges = -1;     // where SOURCES.md states it (or "closed": 0)
  int genus = -2;               // where SOURCES.md states it
  bool openmesh_agrees = true;  // OpenMesh's V equals the file's (false: it duplicates some)
  const char* texture = nullptr;
};

const SharedMesh kShared[] = {
    {"scans/stanford-bunny.obj", 35947, 69451, 223},
    {"scans/armadillo-52k.off", 26002, 52000, 0},
    {"scans/horse.ply", 48485, 96966, 0, 0},
    {"scans/igea.ply", 134345, 268686, 0, 0},  // "closed, chi = 2"
    {"scans/nefertiti.obj", 49971, 99938, 0},
    {"scans/lucy-15k.ply", 7502, 15000, 0},
    {"scans/fandisk.off", 6475, 12946, 0},
    {"color_uv/gargoyle-vcolor.ply", 25002, 50000, 0},
    {"color_uv/laurana-vcolor.ply", 25160, 50000, 318},
    {"color_uv/spot/spot_triangulated.obj", 2930, 5856, 0, 0, true, "color_uv/spot/spot_texture.png"},
    {"color_uv/knot/knot.obj", 1440, 2880},
    {"relief/terrain-gmsh.stl", 1813, 3498, 126},
    {"small/tetrahedron.off", 4, 4, 0},
    {"small/cube.off", 8, 12, 0},
    {"small/cube_quad.off", 8, 12},
    {"small/icosahedron.off", 12, 20, 0},
    {"small/sphere.off", 162, 320, 0},
    {"small/sphere.stl", 162, 320},
    {"small/eight.off", 315, 634, 0, 2},
    {"small/anchor.off", 519, 1050, 0},
    {"small/mesh_with_border.off", 548, 1014, 80},
    {"small/rotor.off", 600, 1200, 0},
    {"small/hand.off", 1197, 2390, 0},
    {"small/elk.off", 1645, 3290, 0},
    {"small/blobby.off", 2027, 4050, 0},
    {"small/bones.off", 2154, 4204, 0},
    {"small/mushroom.off", 2337, 4608, 64},
    {"small/colored_tetra.ply", 4, 4},
    {"small/suzanne.obj", 507, 968, -1, -2, false},  // OpenMesh duplicates 4 non-manifold vertices
    {"small/spot_control_mesh.obj", 188, 372},
};

void PrintTo(const SharedMesh& m, std::ostream* os) { *os << m.path; }

class SharedMeshes : public ::testing::TestWithParam<SharedMesh> {};

TEST_P(SharedMeshes, LoadWithTheCountsOfSourcesMd) {
  APLOD_REQUIRE_SHARED_DATA(shared);
  const SharedMesh& s = GetParam();
  const std::string path = (shared / "meshes" / s.path).string();
  LoadOptions options;
  if (s.texture) options.texture = (shared / "meshes" / s.texture).string();
  LoadReport report;
  auto mesh = loadMesh(path, options, &report);
  ASSERT_TRUE(mesh) << mesh.error().message;
  EXPECT_EQ(report.clean.file_vertices, s.vertices);
  EXPECT_EQ(report.clean.file_triangles, s.triangles);
  EXPECT_EQ(mesh.value().triangleCount(), s.triangles);  // nothing in these files is degenerate
  const Topology t = analyzeTopology(mesh.value());
  if (s.boundary_edges >= 0) {
    EXPECT_EQ(t.boundary_edges, static_cast<size_t>(s.boundary_edges));
  }
  if (s.boundary_edges == 0) {
    EXPECT_TRUE(t.closed());
    EXPECT_EQ(t.closed_components, t.components);  // bones.off: 26 closed bones
  }
  if (s.genus != -2) {
    EXPECT_EQ(t.genus, std::vector<int>{s.genus});
  }
  if (s.texture) {
    EXPECT_TRUE(mesh.value().texture);
  }
}

TEST_P(SharedMeshes, AgreeWithOpenMesh) {
  APLOD_REQUIRE_SHARED_DATA(shared);
  const SharedMesh& s = GetParam();
  OpenMesh::TriMesh_ArrayKernelT<> reference;
  OpenMesh::IO::Options opt;
  ASSERT_TRUE(OpenMesh::IO::read_mesh(reference, (shared / "meshes" / s.path).string(), opt));
  LoadOptions file_frame;  // OpenMesh reads the file's coordinates as they are
  file_frame.up = UpAxis::Z;
  auto mesh = loadMesh((shared / "meshes" / s.path).string(), file_frame);
  ASSERT_TRUE(mesh);
  // OpenMesh triangulates polygons as we do and keeps unreferenced vertices; cleaning
  // removes those, so compare the faces and the referenced vertices.
  EXPECT_EQ(mesh.value().triangleCount(), reference.n_faces());
  size_t referenced = 0;
  for (const auto v : reference.vertices()) referenced += !reference.is_isolated(v);
  if (s.openmesh_agrees) {
    EXPECT_EQ(mesh.value().vertexCount(), referenced);
  }
  // Positions of the OpenMesh mesh equal ours, in the same order (both keep file order).
  if (s.openmesh_agrees && referenced == reference.n_vertices()) {
    size_t i = 0;
    for (const auto v : reference.vertices()) {
      const auto p = reference.point(v);
      ASSERT_EQ(mesh.value().positions[i++], glm::vec3(p[0], p[1], p[2])) << "vertex " << i - 1;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(All, SharedMeshes, ::testing::ValuesIn(kShared), [](const auto& param_info) {
  std::string name = param_info.param.path;
  for (char& c : name)
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  return name;
});

// robustness/: files OpenMesh 9.0 mishandles. aplod's readers read them whole.
TEST(RobustnessMeshes, WedgeTexcoordPlyIsReadWhole) {
  APLOD_REQUIRE_SHARED_DATA(shared);
  // OpenMesh reads one face of this VCG-written PLY (per-corner texcoord lists).
  LoadReport report;
  auto mesh = loadMesh((shared / "meshes/robustness/knot-vcglib-wedge-texcoord.ply").string(), {}, &report);
  ASSERT_TRUE(mesh) << mesh.error().message;
  const Mesh& m = mesh.value();
  EXPECT_EQ(m.triangleCount(), 2880u);
  EXPECT_EQ(m.vertexCount(), 1440u);
  ASSERT_TRUE(m.hasUvs());
  EXPECT_EQ(analyzeTopology(m).genus, std::vector<int>{1});
  // SOURCES.md: the wedge texcoords equal the vertex UVs, which the OBJ conversion kept.
  auto obj = loadMesh((shared / "meshes/color_uv/knot/knot.obj").string());
  ASSERT_TRUE(obj);
  ASSERT_EQ(obj.value().corner_uvs.size(), m.corner_uvs.size());
  for (size_t c = 0; c < m.corner_uvs.size(); ++c) {
    EXPECT_NEAR(obj.value().corner_uvs[c].x, m.corner_uvs[c].x, 1e-6f) << c;  // the OBJ prints 6 digits
    EXPECT_NEAR(obj.value().corner_uvs[c].y, m.corner_uvs[c].y, 1e-6f) << c;
  }
  EXPECT_THAT(report.warnings, ::testing::Contains(HasSubstr("face properties: red, green, blue, alpha")));
}

TEST(RobustnessMeshes, OffWithTrailingCommentsIsRead) {
  APLOD_REQUIRE_SHARED_DATA(shared);
  // OpenMesh returns failure (V = 0) on the comments after values.
  LoadReport report;
  auto mesh = loadMesh((shared / "meshes/robustness/mesh_with_colors-comments-COFF.off").string(), {}, &report);
  ASSERT_TRUE(mesh) << mesh.error().message;
  EXPECT_EQ(report.clean.file_polygons, 4u);
  EXPECT_EQ(mesh.value().triangleCount(), 6u);  // 3 triangles and a pentagon
  ASSERT_TRUE(mesh.value().hasColors());
  EXPECT_GT(mesh.value().colors[0].x, 0.5f);  // red (0.9, 0, 0)
  EXPECT_GT(mesh.value().colors[1].z, 0.5f);  // blue
}

TEST(RobustnessMeshes, NonManifoldCadStlIsCutApartAndReported) {
  APLOD_REQUIRE_SHARED_DATA(shared);
  LoadReport report;
  auto mesh = loadMesh((shared / "meshes/robustness/cylinder-head-occt-nonmanifold.stl").string(), {}, &report);
  ASSERT_TRUE(mesh) << mesh.error().message;
  EXPECT_EQ(mesh.value().triangleCount(), 117694u);
  EXPECT_GT(report.clean.nonmanifold_edges, 0u);
  EXPECT_GT(report.clean.nonmanifold_vertices, 0u);
  EXPECT_GT(analyzeTopology(mesh.value()).nonmanifold_edges, 0u);
}

// Damaged copies of the robustness files: every one a clear error, never a partial mesh.
TEST(RobustnessMeshes, TruncatedCopiesAreRefused) {
  APLOD_REQUIRE_SHARED_DATA(shared);
  test::TempDir dir;
  for (const char* name :
       {"knot-vcglib-wedge-texcoord.ply", "mesh_with_colors-comments-COFF.off", "cylinder-head-occt-nonmanifold.stl"}) {
    const std::string full = test::readAll((shared / "meshes/robustness" / name).string());
    // Cuts inside the data; for the text file, also just before its last face line (a cut
    // inside a trailing comment would leave a whole file).
    std::vector<size_t> cuts = {full.size() / 5, full.size() * 3 / 5};
    if (full.rfind("\n5 ") != std::string::npos)
      cuts.push_back(full.rfind("\n5 ") + 1);
    else
      cuts.push_back(full.size() * 97 / 100);
    for (size_t cut : cuts) {
      const std::string path = dir.write(std::string("cut-") + name, full.substr(0, cut));
      const auto result = loadMesh(path);
      ASSERT_FALSE(result) << name << " cut at byte " << cut << " loaded";
      EXPECT_THAT(result.error().message, ::testing::StartsWith(path + ": "));
    }
  }
}

}  // namespace
}  // namespace aplod
