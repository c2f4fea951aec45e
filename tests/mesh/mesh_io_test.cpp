#include "mesh/mesh_io.h"

#include <cstring>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include "gen/surfaces.h"
#include "mesh/topology.h"
#include "prefilter/color.h"
#include "tests/test_support.h"
#include "util/image_io.h"

namespace aplod {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;
using ::testing::StartsWith;

// The file's own coordinates, where a test compares them with what it wrote.
const LoadOptions kFileFrame = [] {
  LoadOptions o;
  o.up = UpAxis::Z;
  return o;
}();

Mesh load(const std::string& path, const LoadOptions& options = {}, LoadReport* report = nullptr) {
  auto result = loadMesh(path, options, report);
  EXPECT_TRUE(result) << (result ? "" : result.error().message);
  return result ? std::move(result.value()) : Mesh{};
}

// ---- Formats -----------------------------------------------------------------------------

TEST(ReadObj, ReferencesColoursAndMaterial) {
  test::TempDir dir;
  dir.write("m.mtl", "newmtl red\nKd 0.5 0.25 0.125\n");
  // A quad with v/vt/vn references, then a triangle with negative (relative) references;
  // vertex colours in the "v x y z r g b" extension, which are sRGB-encoded.
  const std::string path = dir.write("m.obj",
                                     "mtllib m.mtl\nusemtl red\n"
                                     "v 0 0 0 1 0 0\nv 1 0 0 0 1 0\nv 1 1 0 0 0 1\nv 0 1 0 0.5 0.5 0.5\n"
                                     "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nvn 0 0 1\n"
                                     "f 1/1/1 2/2/1 3/3/1 4/4/1\n"
                                     "v 2 0 0 1 1 1\nf -4/-3/-1 -1/-2/-1 -3/-1/-1\n");
  LoadReport report;
  const Mesh m = load(path, kFileFrame, &report);
  EXPECT_EQ(report.format, "OBJ");
  EXPECT_EQ(m.vertexCount(), 5u);
  EXPECT_EQ(m.triangleCount(), 3u);
  EXPECT_EQ(report.clean.polygons_triangulated, 1u);
  ASSERT_TRUE(m.hasColors());
  EXPECT_FLOAT_EQ(m.colors[3].x, srgbToLinear(0.5f));
  ASSERT_TRUE(m.hasUvs());
  // The last triangle is (2, 5, 3) in one-based terms, UVs (2, 3, 4).
  EXPECT_EQ(m.triangles[2], glm::uvec3(1, 4, 2));
  EXPECT_EQ(m.corner_uvs[6], glm::vec2(1, 0));
  EXPECT_EQ(m.corner_uvs[8], glm::vec2(0, 1));
  ASSERT_TRUE(m.hasNormals());
  EXPECT_EQ(m.normals[0], glm::vec3(0, 0, 1));
  EXPECT_EQ(m.material.base_color, glm::vec3(0.5f, 0.25f, 0.125f));  // Kd: untextured OBJ
}

// ---- Text encodings and headers outside the standard ---------------------------------

const std::string kTriangleObj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";

// The ASCII text in UTF-16 or UTF-32 code units, in either byte order.
std::string wide(const std::string& ascii, int width, bool big_endian) {
  std::string out;
  for (char c : ascii)
    for (int b = 0; b < width; ++b) out.push_back(b == (big_endian ? width - 1 : 0) ? c : '\0');
  return out;
}

// A UTF-8 byte-order mark is skipped in OBJ, MTL, PLY and ASCII STL: the first line keeps
// its vertex (it used to become an unknown keyword, and every index shifted by one).
TEST(TextEncoding, Utf8ByteOrderMarkIsSkipped) {
  test::TempDir dir;
  const std::string bom = "\xEF\xBB\xBF";
  dir.write("m.mtl", bom + "newmtl a\nKd 0.5 0.25 0.125\n");
  const Mesh obj = load(dir.write("m.obj", bom + "mtllib m.mtl\nusemtl a\n" + kTriangleObj));
  ASSERT_EQ(obj.vertexCount(), 3u);
  EXPECT_EQ(obj.positions[0], glm::vec3(0, 0, 0));
  EXPECT_EQ(obj.positions[1], glm::vec3(1, 0, 0));
  EXPECT_EQ(obj.material.base_color, glm::vec3(0.5f, 0.25f, 0.125f));
  const Mesh plain = load(dir.write("plain.obj", kTriangleObj));
  EXPECT_EQ(obj.positions, plain.positions);
  EXPECT_EQ(obj.triangles, plain.triangles);
  const Mesh ply = load(dir.write("m.ply", bom + "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n"
                                                 "property float y\nproperty float z\nelement face 1\n"
                                                 "property list uchar int vertex_indices\nend_header\n"
                                                 "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"));
  EXPECT_EQ(ply.positions, load(dir.path().string() + "/plain.obj", kFileFrame).positions);
  const Mesh stl = load(dir.write("m.stl", bom + "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\n"
                                                 "vertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid t\n"));
  EXPECT_EQ(stl.triangleCount(), 1u);
}

// UTF-16 and UTF-32 text, with a byte-order mark or without, is refused naming its encoding
// (it used to read as "no faces ... a point cloud?").
TEST(TextEncoding, Utf16AndUtf32AreNamed) {
  test::TempDir dir;
  struct Case {
    const char* name;
    std::string bytes;
    const char* encoding;
  };
  const Case cases[] = {
      {"le-bom.obj", "\xFF\xFE" + wide(kTriangleObj, 2, false), "UTF-16 little-endian"},
      {"be-bom.obj", "\xFE\xFF" + wide(kTriangleObj, 2, true), "UTF-16 big-endian"},
      {"le.obj", wide(kTriangleObj, 2, false), "UTF-16 little-endian"},
      {"be.off", wide("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n", 2, true), "UTF-16 big-endian"},
      {"le32-bom.obj", std::string("\xFF\xFE\0\0", 4) + wide(kTriangleObj, 4, false), "UTF-32 little-endian"},
      {"be32.obj", wide(kTriangleObj, 4, true), "UTF-32 big-endian"},
      {"le.ply", wide("ply\nformat ascii 1.0\nelement vertex 0\nend_header\n", 2, false), "UTF-16 little-endian"},
  };
  for (const Case& c : cases) {
    const std::string path = dir.write(c.name, c.bytes);
    const auto result = loadMesh(path);
    ASSERT_FALSE(result) << c.name;
    EXPECT_THAT(result.error().message, StartsWith(path + ": the file is " + std::string(c.encoding) + " text"))
        << c.name;
    EXPECT_THAT(result.error().message, HasSubstr("save it as UTF-8"));
  }
  // An MTL in UTF-16 is named too, through the OBJ that uses it.
  dir.write("wide.mtl", "\xFF\xFE" + wide("newmtl a\nKd 1 0 0\n", 2, false));
  const auto obj = loadMesh(dir.write("uses-wide.obj", "mtllib wide.mtl\nusemtl a\n" + kTriangleObj));
  ASSERT_FALSE(obj);
  EXPECT_THAT(obj.error().message, HasSubstr("wide.mtl: the file is UTF-16 little-endian text"));
}

// MTL statements aplod does not read are said once per reason, each keyword named once with
// its line count; transparency and normal maps get their own reason.
TEST(ReadObj, UnusedMtlStatementsAreNamed) {
  test::TempDir dir;
  dir.write("m.mtl",
            "newmtl a\nKa 1 1 1\nKd 0.5 0.5 0.5\nKs 0.5 0.5 0.5\nNs 10\nd 0.5\nmap_Bump n.png\n"
            "newmtl b\nKs 0 0 0\nd 1\nillum 2\n");
  LoadReport report;
  (void)load(dir.write("m.obj", "mtllib m.mtl\nusemtl a\n" + kTriangleObj), {}, &report);
  std::string all;
  for (const std::string& w : report.warnings) all += w + "\n";
  EXPECT_THAT(all, HasSubstr("m.mtl: ignored 'Ka' (1), 'Ks' (2), 'Ns' (1), 'illum' (1): Phong terms have no "
                             "metallic-roughness equivalent"));
  EXPECT_THAT(all, HasSubstr("m.mtl: ignored 'd' (2): transparency is not supported"));
  EXPECT_THAT(all, HasSubstr("n.png ignored: the mesh has no texture coordinates"));
}

// The up axis: OBJ (and glTF) files are +Y up by default, PLY, OFF and STL +Z up; a +Y-up
// file is turned to aplod's +Z up, (x, y, z) -> (x, -z, y), normals too; --scale scales.
TEST(LoadMesh, UpAxisAndScale) {
  test::TempDir dir;
  const std::string tri = "v 0 0 0\nv 1 0 0\nv 0 1 2\nvn 0 1 0\nf 1//1 2//1 3//1\n";
  const std::string obj = dir.write("m.obj", tri);
  LoadReport report;
  const Mesh turned = load(obj, {}, &report);
  EXPECT_EQ(report.up, UpAxis::Y);
  EXPECT_FALSE(report.up_given);
  EXPECT_EQ(turned.positions[2], glm::vec3(0, -2, 1));
  EXPECT_EQ(turned.normals[0], glm::vec3(0, 0, 1));  // the file's +Y is +Z
  LoadOptions z;
  z.up = UpAxis::Z;
  z.scale = 0.5;
  const Mesh kept = load(obj, z, &report);
  EXPECT_TRUE(report.up_given);
  EXPECT_EQ(kept.positions[2], glm::vec3(0, 0.5f, 1));
  const std::string ply = dir.write("m.ply",
                                    "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                                    "property float z\nelement face 1\nproperty list uchar int vertex_indices\n"
                                    "end_header\n0 0 0\n1 0 0\n0 1 2\n3 0 1 2\n");
  EXPECT_EQ(load(ply, {}, &report).positions[2], glm::vec3(0, 1, 2));
  EXPECT_EQ(report.up, UpAxis::Z);
  LoadOptions y;
  y.up = UpAxis::Y;
  EXPECT_EQ(load(ply, y).positions[2], glm::vec3(0, -2, 1));
  EXPECT_EQ(defaultUpAxis("a.GLB"), UpAxis::Y);
  EXPECT_EQ(defaultUpAxis("a.off"), UpAxis::Z);
  EXPECT_EQ(defaultUpAxis("a.stl"), UpAxis::Z);
}

// ---- Materials ---------------------------------------------------------------------------

// Six triangles along a strip of 8 vertices with UVs; the faces before any usemtl have the
// default material, then red (Pr, Pm), green (3 faces, the main one) and a textured one.
std::string materialsObj() {
  std::string obj = "mtllib m.mtl\n";
  for (int i = 0; i < 4; ++i)
    obj += "v " + std::to_string(i) + " 0 0\nv " + std::to_string(i) + " 1 0\nvt " + std::to_string(i * 0.25) +
           " 0\nvt " + std::to_string(i * 0.25) + " 1\n";
  auto face = [](int a, int b, int c) {
    return "f " + std::to_string(a) + "/" + std::to_string(a) + " " + std::to_string(b) + "/" + std::to_string(b) +
           " " + std::to_string(c) + "/" + std::to_string(c) + "\n";
  };
  obj += face(1, 3, 2);
  obj += "usemtl red\n" + face(2, 3, 4);
  obj += "usemtl green\n" + face(3, 5, 4) + face(4, 5, 6) + face(5, 7, 6);
  obj += "usemtl tex\n" + face(6, 7, 8);
  return obj;
}

void writeMaterialsMtl(test::TempDir& dir) {
  dir.write("m.mtl",
            "newmtl red\nKd 1 0 0\nPr 0.6\nPm 1\n"
            "newmtl green\nKd 0 1 0\n"
            "newmtl tex\nKd 0.5 0.5 0.5\nmap_Kd t.png\n");
  ASSERT_TRUE(writePng((dir.path() / "t.png").string(), 2, 1, {1, 1, 1, 0, 0, 1}));
}

// Each face keeps its own material; the one most faces have is the main material.
TEST(ReadObj, EachFaceKeepsItsMaterial) {
  test::TempDir dir;
  writeMaterialsMtl(dir);
  const Mesh mesh = load(dir.write("m.obj", materialsObj()));
  checkMesh(mesh);
  ASSERT_EQ(mesh.materials.size(), 4u);
  EXPECT_EQ(mesh.face_materials, (std::vector<uint32_t>{0, 1, 2, 2, 2, 3}));
  EXPECT_EQ(mesh.materials[0].name, "");
  EXPECT_EQ(mesh.materials[0].material.base_color, Material{}.base_color);  // the defaults
  EXPECT_EQ(mesh.materials[1].name, "red");
  EXPECT_EQ(mesh.materials[1].material.base_color, glm::vec3(1, 0, 0));
  EXPECT_FLOAT_EQ(mesh.materials[1].material.roughness, 0.6f);
  EXPECT_FLOAT_EQ(mesh.materials[1].material.metallic, 1.0f);
  EXPECT_EQ(mesh.materials[2].material.base_color, glm::vec3(0, 1, 0));
  EXPECT_FLOAT_EQ(mesh.materials[2].material.roughness, Material{}.roughness);
  ASSERT_TRUE(mesh.materials[3].texture);
  EXPECT_EQ(mesh.materials[3].texture->width, 2);
  EXPECT_EQ(mesh.faceTexture(5), mesh.materials[3].texture.get());
  EXPECT_EQ(mesh.faceTexture(1), nullptr);
  // The main material is green's, in the fields single-material consumers read.
  EXPECT_EQ(mesh.material.base_color, glm::vec3(0, 1, 0));
  EXPECT_EQ(mesh.texture, nullptr);
  // Build flags override every material's fields.
  LoadOptions options;
  options.material.roughness = 0.9f;
  const Mesh flagged = load((dir.path() / "m.obj").string(), options);
  for (const SurfaceMaterial& m : flagged.materials) EXPECT_FLOAT_EQ(m.material.roughness, 0.9f);
  // --texture gives the whole mesh one material.
  options.texture = (dir.path() / "t.png").string();
  LoadReport report;
  const Mesh one = load((dir.path() / "m.obj").string(), options, &report);
  EXPECT_FALSE(one.hasFaceMaterials());
  EXPECT_TRUE(one.texture);
  EXPECT_THAT(report.warnings, testing::Contains(HasSubstr("--texture replaces the file's 4 materials with one")));
}

TEST(ReadObj, MaterialValuesOutOfRangeAreRefused) {
  test::TempDir dir;
  dir.write("m.mtl", "newmtl a\nPr 1.5\n");
  const std::string path = dir.write("m.obj", "mtllib m.mtl\nusemtl a\n" + kTriangleObj);
  const auto result = loadMesh(path);
  ASSERT_FALSE(result);
  EXPECT_THAT(result.error().message, HasSubstr("m.mtl: line 2: Pr must be a number in [0, 1]"));
}

// The materials survive writePly and loadMesh (MeshLab's TextureFile comments and face
// texnumber): the same face ids and textures; an untextured material's comment is empty.
TEST(WritePly, FaceMaterialsRoundTrip) {
  test::TempDir dir;
  writeMaterialsMtl(dir);
  const Mesh mesh = load(dir.write("m.obj", materialsObj()));
  const std::string out = (dir.path() / "out.ply").string();
  ASSERT_TRUE(writePly(mesh, out));
  const Mesh back = load(out);
  checkMesh(back);
  EXPECT_EQ(back.face_materials, mesh.face_materials);
  ASSERT_EQ(back.materials.size(), mesh.materials.size());
  for (size_t k = 0; k < mesh.materials.size(); ++k) {
    ASSERT_EQ(bool(back.materials[k].texture), bool(mesh.materials[k].texture)) << k;
    if (mesh.materials[k].texture) {
      EXPECT_EQ(back.materials[k].texture->texels, mesh.materials[k].texture->texels);
    }
  }
  // A texnumber beyond the comments is an error naming the face.
  std::string ply =
      "ply\nformat ascii 1.0\ncomment TextureFile a.png\ncomment TextureFile\nelement vertex 3\n"
      "property float x\nproperty float y\nproperty float z\nelement face 1\n"
      "property list uchar int vertex_indices\nproperty int texnumber\nend_header\n"
      "0 0 0\n1 0 0\n0 1 0\n3 0 1 2 2\n";
  const auto bad = loadMesh(dir.write("bad.ply", ply));
  ASSERT_FALSE(bad);
  EXPECT_THAT(bad.error().message, HasSubstr("face 0: texnumber 2 names no TextureFile comment (the header has 2)"));
}

// Header keywords outside the PLY standard (Blender writes "Created by Blender ...") are
// tolerated with a warning that names the keyword and the line; a header without its
// format line or end_header is still refused.
TEST(ReadPly, UnknownHeaderKeywordsAreWarnedNotFatal) {
  test::TempDir dir;
  LoadReport report;
  const Mesh m = load(dir.write("blender.ply",
                                "ply\nformat ascii 1.0\nCreated by Blender 2.79 - www.blender.org\n"
                                "element vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
                                "element face 1\nproperty list uchar int vertex_indices\nend_header\n"
                                "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"),
                      {}, &report);
  EXPECT_EQ(m.triangleCount(), 1u);
  ASSERT_FALSE(report.warnings.empty());
  EXPECT_THAT(report.warnings.front(), HasSubstr("header line 3: unknown header keyword 'Created' ignored"));
  const auto no_end = loadMesh(dir.write("no-end.ply", "ply\nformat ascii 1.0\nCreated by hand\nelement vertex 0\n"));
  ASSERT_FALSE(no_end);
  EXPECT_THAT(no_end.error().message, HasSubstr("no end_header"));
}

// A 2x2 binary PPM with the given sRGB bytes, row 0 on top.
std::string ppm(const unsigned char (&rgb)[12]) {
  return std::string("P6\n2 2\n255\n") + std::string(reinterpret_cast<const char*>(rgb), 12);
}

TEST(ReadObj, TextureFromMtlIsDecodedToLinear) {
  test::TempDir dir;
  const unsigned char texels[12] = {255, 0, 0, 0, 255, 0, 0, 0, 255, 128, 128, 128};
  std::filesystem::create_directory(dir.path() / "tex");
  dir.write("tex/t.ppm", ppm(texels));
  dir.write("m.mtl", "newmtl a\nKd 1 1 1\nmap_Kd -s 1 1 1 tex/t.ppm\n");
  const std::string path = dir.write("m.obj",
                                     "mtllib m.mtl\nusemtl a\nv 0 0 0\nv 1 0 0\nv 0 1 0\n"
                                     "vt 0.25 0.75\nvt 0.75 0.75\nvt 0.25 0.25\nf 1/1 2/2 3/3\n");
  const Mesh m = load(path);
  ASSERT_TRUE(m.texture);
  EXPECT_EQ(m.texture->width, 2);
  // UV (0.25, 0.75) is the centre of the top-left texel, (0.25, 0.25) of the bottom-left.
  EXPECT_EQ(m.texture->sample(m.corner_uvs[0]), glm::vec3(1, 0, 0));
  EXPECT_EQ(m.texture->sample(m.corner_uvs[1]), glm::vec3(0, 1, 0));
  EXPECT_EQ(m.texture->sample(m.corner_uvs[2]), glm::vec3(0, 0, 1));
  EXPECT_FLOAT_EQ(m.texture->sample({0.75f, 0.25f}).x, srgbToLinear(128 / 255.0f));
  // Halfway between two texel centres is their average (bilinear).
  EXPECT_FLOAT_EQ(m.texture->sample({0.5f, 0.75f}).x, 0.5f);
  EXPECT_EQ(m.material.base_color, glm::vec3(0.8f));  // Kd is a tint when textured: unused
}

// MTL's norm (and map_Bump, bump) is a tangent-space normal map: decoded as 2 c - 1, not
// sRGB, with -bm as its scale; a second one of a material is named as unused; a grey
// map_Bump is a height map, ignored with a warning; a norm that is no normal map is refused.
TEST(ReadObj, NormalMapFromMtl) {
  test::TempDir dir;
  const unsigned char normals[12] = {128, 128, 255, 255, 128, 128, 128, 255, 128, 128, 128, 255};
  dir.write("n.ppm", ppm(normals));
  dir.write("m.mtl", "newmtl a\nnorm -bm 0.5 n.ppm\nmap_Bump other.png\n");
  const std::string obj =
      "mtllib m.mtl\nusemtl a\nv 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0.25 0.75\nvt 0.75 0.75\nvt 0.25 0.25\nf 1/1 2/2 3/3\n";
  LoadReport report;
  auto loaded = loadMesh(dir.write("m.obj", obj), {}, &report);
  ASSERT_TRUE(loaded) << loaded.error().message;
  const Mesh& m = loaded.value();
  ASSERT_TRUE(m.normal_map);
  EXPECT_FLOAT_EQ(m.normal_map.scale, 0.5f);
  EXPECT_NEAR(m.normal_map.texture->sample(m.corner_uvs[0]).z, 1.0f, 1e-6f);  // top-left: (128, 128, 255)
  EXPECT_NEAR(m.normal_map.texture->sample(m.corner_uvs[1]).x, 1.0f, 1e-6f);  // top-right: (255, 128, 128)
  EXPECT_NEAR(m.normal_map.texture->sample(m.corner_uvs[0]).x, 2 * 128 / 255.0f - 1, 1e-6f);
  std::string all;
  for (const std::string& w : report.warnings) all += w + "\n";
  EXPECT_THAT(all, HasSubstr("ignored 'map_Bump' (1): a material has one normal map: the first one named is read"));

  // A grey map_Bump: a height map, ignored with a warning.
  dir.write("h.pgm", std::string("P5\n2 2\n255\n") + std::string(4, char(100)));
  dir.write("h.mtl", "newmtl a\nmap_Bump h.pgm\n");
  LoadReport height;
  std::string with_height = obj;
  with_height.replace(0, std::string("mtllib m.mtl").size(), "mtllib h.mtl");
  auto bumped = loadMesh(dir.write("h.obj", with_height), {}, &height);
  ASSERT_TRUE(bumped) << bumped.error().message;
  EXPECT_FALSE(bumped.value().normal_map);
  all.clear();
  for (const std::string& w : height.warnings) all += w + "\n";
  EXPECT_THAT(all, HasSubstr("bump map ignored"));
  EXPECT_THAT(all, HasSubstr("a height (bump) map, not a normal map"));

  // The same image named by norm is refused, naming the OBJ and the image; so is a missing one.
  dir.write("g.mtl", "newmtl a\nnorm h.pgm\n");
  std::string with_grey = obj;
  with_grey.replace(0, std::string("mtllib m.mtl").size(), "mtllib g.mtl");
  auto refused = loadMesh(dir.write("g.obj", with_grey));
  ASSERT_FALSE(refused);
  EXPECT_THAT(refused.error().message, HasSubstr("g.obj"));
  EXPECT_THAT(refused.error().message, HasSubstr("h.pgm"));
  dir.write("x.mtl", "newmtl a\nmap_Bump missing.png\n");
  std::string with_missing = obj;
  with_missing.replace(0, std::string("mtllib m.mtl").size(), "mtllib x.mtl");
  auto missing = loadMesh(dir.write("x.obj", with_missing));
  ASSERT_FALSE(missing);
  EXPECT_THAT(missing.error().message, HasSubstr("missing.png"));
}

// MTL's map_Pr and map_Pm are the roughness and metalness textures, grey and linear (not
// sRGB), each times Pr or Pm where given (as glTF's factors), else the value itself.
TEST(ReadObj, RoughnessAndMetalnessTexturesFromMtl) {
  test::TempDir dir;
  dir.write("r.pgm", std::string("P5\n2 1\n255\n") + char(51) + char(204));
  dir.write("m.pgm", std::string("P5\n1 1\n255\n") + char(255));
  dir.write("m.mtl", "newmtl a\nPr 0.5\nmap_Pr r.pgm\nmap_Pm m.pgm\n");
  const Mesh m = load(dir.write("m.obj",
                                "mtllib m.mtl\nusemtl a\nv 0 0 0\nv 1 0 0\nv 0 1 0\n"
                                "vt 0.25 0.5\nvt 0.75 0.5\nvt 0.25 0.5\nf 1/1 2/2 3/3\n"));
  ASSERT_TRUE(m.material_maps.roughness && m.material_maps.metallic);
  EXPECT_EQ(m.material_maps.roughness_channel, 0);
  EXPECT_NEAR(m.material_maps.roughness->texels[0].x, 0.2f, 1e-6f);  // 51 / 255, linear
  EXPECT_NEAR(m.material_maps.roughness->texels[1].x, 0.8f, 1e-6f);
  EXPECT_FLOAT_EQ(m.material.roughness, 0.5f);  // Pr: the factor
  EXPECT_FLOAT_EQ(m.material.metallic, 1.0f);   // no Pm: map_Pm is the metalness itself
  // At the corners: 0.5 x 0.2 and 0.5 x 0.8.
  EXPECT_NEAR(materialAt(m, 0, {0, 0}, m.material).roughness, 0.1f, 1e-6f);
  EXPECT_NEAR(materialAt(m, 0, {1, 0}, m.material).roughness, 0.4f, 1e-6f);
  EXPECT_NEAR(materialAt(m, 0, {0, 0}, m.material).metallic, 1.0f, 1e-6f);
}

struct TinyMesh {
  std::vector<glm::vec3> positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0.5f}};
  std::vector<glm::uvec3> faces = {{0, 1, 2}, {0, 2, 3}};
  std::vector<glm::vec3> normals = {{0, 0, 1}, {0, 0, 1}, {0, 0.6f, 0.8f}, {0, 0.6f, 0.8f}};
  std::vector<std::array<unsigned char, 3>> colors = {{{255, 0, 0}}, {{0, 255, 0}}, {{0, 0, 255}}, {{10, 20, 30}}};
};

// An independent PLY writer (only for the tests): every vertex x y z nx ny nz red green
// blue (uchar), faces as "list uchar int".
std::string tinyPly(const std::string& format) {
  const TinyMesh t;
  std::string out =
      "ply\nformat " + format +
      " 1.0\ncomment test\nelement vertex 4\n"
      "property float x\nproperty float y\nproperty float z\nproperty float nx\nproperty float ny\nproperty float nz\n"
      "property uchar red\nproperty uchar green\nproperty uchar blue\n"
      "element face 2\nproperty list uchar int vertex_indices\nend_header\n";
  auto raw = [&](const void* p, size_t n) {
    std::string b(static_cast<const char*>(p), n);
    if (format == "binary_big_endian") std::reverse(b.begin(), b.end());
    out += b;
  };
  for (int v = 0; v < 4; ++v) {
    if (format == "ascii") {
      for (float f :
           {t.positions[v].x, t.positions[v].y, t.positions[v].z, t.normals[v].x, t.normals[v].y, t.normals[v].z})
        out += std::to_string(f) + " ";
      out += std::to_string(t.colors[v][0]) + " " + std::to_string(t.colors[v][1]) + " " +
             std::to_string(t.colors[v][2]) + "\n";
      continue;
    }
    for (float f :
         {t.positions[v].x, t.positions[v].y, t.positions[v].z, t.normals[v].x, t.normals[v].y, t.normals[v].z})
      raw(&f, 4);
    out.append(reinterpret_cast<const char*>(t.colors[v].data()), 3);
  }
  for (const glm::uvec3& f : t.faces) {
    if (format == "ascii") {
      out += "3 " + std::to_string(f.x) + " " + std::to_string(f.y) + " " + std::to_string(f.z) + "\n";
      continue;
    }
    out += '\3';
    for (int k = 0; k < 3; ++k) {
      const int32_t i = static_cast<int32_t>(f[k]);
      raw(&i, 4);
    }
  }
  return out;
}

class ReadPlyFormats : public ::testing::TestWithParam<const char*> {};

TEST_P(ReadPlyFormats, GiveTheSameMesh) {
  test::TempDir dir;
  const TinyMesh t;
  LoadReport report;
  const Mesh m = load(dir.write("t.ply", tinyPly(GetParam())), {}, &report);
  EXPECT_THAT(report.format, HasSubstr("PLY"));
  EXPECT_EQ(m.positions, t.positions);
  EXPECT_EQ(m.triangles, t.faces);
  ASSERT_EQ(m.normals.size(), 4u);
  for (int v = 0; v < 4; ++v) {
    EXPECT_NEAR(glm::length(m.normals[v] - t.normals[v]), 0, 1e-6);  // ASCII prints 6 decimals
    for (int c = 0; c < 3; ++c) EXPECT_FLOAT_EQ(m.colors[v][c], srgbToLinear(t.colors[v][c] / 255.0f));
  }
}

INSTANTIATE_TEST_SUITE_P(All, ReadPlyFormats, ::testing::Values("ascii", "binary_little_endian", "binary_big_endian"));

TEST(ReadPly, TristripsAndCornerTexcoords) {
  test::TempDir dir;
  // Strip 0 1 2 3, restart, strip 4 5 6: triangles (0 1 2), (2 1 3) and (4 5 6).
  const std::string path =
      dir.write("s.ply",
                "ply\nformat ascii 1.0\nelement vertex 7\nproperty float x\nproperty float y\nproperty float z\n"
                "element tristrips 1\nproperty list int int vertex_indices\nend_header\n"
                "0 0 0\n1 0 0\n0 1 0\n1 1 0\n3 0 0\n4 0 0\n3 1 0\n"
                "8 0 1 2 3 -1 4 5 6\n");
  const Mesh m = load(path);
  ASSERT_EQ(m.triangleCount(), 3u);
  EXPECT_EQ(m.triangles[0], glm::uvec3(0, 1, 2));
  EXPECT_EQ(m.triangles[1], glm::uvec3(2, 1, 3));  // (1 2 3) reversed to keep the strip's winding
  EXPECT_EQ(m.triangles[2], glm::uvec3(4, 5, 6));

  const std::string uv = dir.write(
      "uv.ply",
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty double x\nproperty double y\nproperty double z\n"
      "element face 1\nproperty list uchar uint vertex_indices\nproperty list uchar float texcoord\nend_header\n"
      "0 0 0\n1 0 0\n0 1 0\n3 0 1 2 6 0.1 0.2 0.3 0.4 0.5 0.6\n");
  const Mesh w = load(uv);
  ASSERT_EQ(w.corner_uvs.size(), 3u);
  EXPECT_EQ(w.corner_uvs[2], glm::vec2(0.5f, 0.6f));
}

TEST(ReadOff, ColoursNormalsCommentsAndPolygons) {
  test::TempDir dir;
  // Integer colours are 0-255, float colours 0-1; counts may sit on the header line.
  const std::string path = dir.write("c.off",
                                     "# comment\nCNOFF 4 1 0 # counts here\n"
                                     "0 0 0  0 0 1  255 0 0 255\n1 0 0  0 0 1  0.5 0.5 0.5 1\n"
                                     "1 1 0  0 0 1  0 255 0\n0 1 0  0 0 1  0 0 255 # blue\n"
                                     "4 0 1 2 3  1 0 0\n");
  LoadReport report;
  const Mesh m = load(path, {}, &report);
  EXPECT_EQ(report.format, "CNOFF");
  EXPECT_EQ(m.triangleCount(), 2u);
  EXPECT_EQ(m.colors[0], glm::vec3(1, 0, 0));
  EXPECT_FLOAT_EQ(m.colors[1].x, srgbToLinear(0.5f));
  EXPECT_EQ(m.normals[2], glm::vec3(0, 0, 1));
  EXPECT_THAT(report.warnings, ::testing::Contains(HasSubstr("face colours")));
}

TEST(ReadStl, AsciiAndBinaryGiveTheSameWeldedMesh) {
  test::TempDir dir;
  const glm::vec3 p[4] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  const int faces[4][3] = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
  std::string ascii = "solid t\n", binary(80, ' ');
  const uint32_t count = 4;
  binary.append(reinterpret_cast<const char*>(&count), 4);
  for (const auto& f : faces) {
    ascii += " facet normal 0 0 0\n  outer loop\n";
    const float normal[3] = {0, 0, 0};
    binary.append(reinterpret_cast<const char*>(normal), 12);
    for (int k = 0; k < 3; ++k) {
      ascii += "   vertex " + std::to_string(p[f[k]].x) + " " + std::to_string(p[f[k]].y) + " " +
               std::to_string(p[f[k]].z) + "\n";
      binary.append(reinterpret_cast<const char*>(&p[f[k]]), 12);
    }
    ascii += "  endloop\n endfacet\n";
    binary.append("\x12\x34", 2);  // attribute bytes, non-zero as in many files
  }
  ascii += "endsolid t\n";
  binary.replace(0, 5, "solid");  // binary files that start with "solid" exist in the wild
  const Mesh a = load(dir.write("a.stl", ascii)), b = load(dir.write("b.stl", binary));
  EXPECT_EQ(a.vertexCount(), 4u);
  EXPECT_EQ(a.positions, b.positions);
  EXPECT_EQ(a.triangles, b.triangles);
  EXPECT_TRUE(analyzeTopology(b).closed());
}

TEST(WritePly, RoundTripsEveryAttribute) {
  test::TempDir dir;
  GenOptions options;
  options.resolution = 16;
  Mesh m = generateSurface(SurfaceKind::TwoToneBumps, options);
  m.corner_uvs.resize(3 * m.triangleCount());
  for (size_t c = 0; c < m.corner_uvs.size(); ++c) m.corner_uvs[c] = glm::vec2(c % 7 * 0.125f, c % 5 * 0.25f);
  const std::string path = dir.file("out.ply");
  ASSERT_TRUE(writePly(m, path));
  const Mesh back = load(path);
  EXPECT_EQ(back.positions, m.positions);
  EXPECT_EQ(back.triangles, m.triangles);
  EXPECT_EQ(back.normals, m.normals);
  EXPECT_EQ(back.corner_uvs, m.corner_uvs);
  ASSERT_EQ(back.colors.size(), m.colors.size());
  for (size_t v = 0; v < m.colors.size(); ++v)
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(back.colors[v][c], m.colors[v][c], 1e-6f);  // float sRGB round trip
  // Nothing but the output is left in the folder (the temporary file was renamed).
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir.path()), {}), 1);
}

TEST(WritePly, FailsCleanlyWhereItCannotWrite) {
  test::TempDir dir;
  Mesh m = generateSurface(SurfaceKind::Plane, {});
  const std::string path = dir.file("no/such/folder/out.ply");
  const auto written = writePly(m, path);
  ASSERT_FALSE(written);
  EXPECT_THAT(written.error().message, StartsWith(path + ": "));
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir.path()), {}), 0);
}

// ---- Malformed input ---------------------------------------------------------------------

struct Malformed {
  const char* name;      // file name in the temporary folder ("" for the folder itself)
  std::string contents;  // what the test writes (unused for special cases)
  const char* message;   // expected part of the error
};

std::string truncatedBinaryPly() {
  GenOptions options;
  options.resolution = 16;
  test::TempDir dir;
  const std::string path = dir.file("full.ply");
  EXPECT_TRUE(writePly(generateSurface(SurfaceKind::Plane, options), path));
  const std::string full = test::readAll(path);
  return full.substr(0, full.size() * 3 / 4);
}

std::string truncatedBinaryStl() {
  std::string s(80, ' ');
  const uint32_t count = 10;
  s.append(reinterpret_cast<const char*>(&count), 4);
  s.append(50 * 7, '\0');
  return s;
}

const std::string kCubeHeader =
    "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
    "element face 1\nproperty list uchar int vertex_indices\nend_header\n";

void PrintTo(const Malformed& m, std::ostream* os) { *os << m.name; }

class MalformedInput : public ::testing::TestWithParam<Malformed> {};

TEST_P(MalformedInput, GivesOneLineNamingTheFile) {
  test::TempDir dir;
  const Malformed& c = GetParam();
  std::string path;
  if (std::string(c.name) == "<directory>")
    path = dir.path().string();
  else if (std::string(c.name) == "<missing>")
    path = dir.file("missing.obj");
  else
    path = dir.write(c.name, c.contents);
  if (std::string(c.name) == "zero-texture.obj") dir.write("empty.png", "");
  if (std::string(c.name) == "corrupt-texture.obj") dir.write("corrupt.png", "this is not a PNG file at all");
  if (std::string(c.name) == "missing-texture.obj" || std::string(c.name) == "zero-texture.obj" ||
      std::string(c.name) == "corrupt-texture.obj") {
    const std::string tex = std::string(c.name) == "zero-texture.obj"      ? "empty.png"
                            : std::string(c.name) == "corrupt-texture.obj" ? "corrupt.png"
                                                                           : "gone.png";
    dir.write("t.mtl", "newmtl a\nmap_Kd " + tex + "\n");
  }
  LoadOptions options;
  if (std::string(c.name) == "no-uvs.obj") options.texture = dir.write("tex.ppm", "P6\n1 1\n255\nabc");
  const auto result = loadMesh(path, options);
  ASSERT_FALSE(result) << c.name << " loaded";
  const std::string& message = result.error().message;
  EXPECT_THAT(message, StartsWith(path + ": "));
  EXPECT_THAT(message, HasSubstr(c.message));
  EXPECT_THAT(message, Not(HasSubstr("\n")));
}

INSTANTIATE_TEST_SUITE_P(
    All, MalformedInput,
    ::testing::Values(
        Malformed{"empty.ply", "", "empty file (0 bytes)"}, Malformed{"<directory>", "", "is a directory"},
        Malformed{"<missing>", "", "no such file"}, Malformed{"truncated.ply", truncatedBinaryPly(), "truncated"},
        Malformed{"magic.ply", "plx\nformat ascii 1.0\n", "not a PLY file"},
        Malformed{"noend.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n", "no end_header"},
        Malformed{"index.ply", kCubeHeader + "0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n", "vertex index 7 is out of range"},
        Malformed{"count.ply",
                  "ply\nformat binary_little_endian 1.0\nelement vertex 5000000000\nproperty float x\nend_header\n",
                  "element count too large"},
        Malformed{"huge.ply",
                  "ply\nformat binary_little_endian 1.0\nelement vertex 400000000\nproperty float x\nproperty float y\n"
                  "property float z\nend_header\nabcdefghijkl",
                  "truncated file?"},
        Malformed{"nan.ply", kCubeHeader + "nan 0 0\n1 0 0\n0 1 0\n3 0 1 2\n", "non-finite coordinate"},
        Malformed{"shortface.ply", kCubeHeader + "0 0 0\n1 0 0\n0 1 0\n2 0 1\n", "has 2 vertices"},
        Malformed{"type.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty quad x\nend_header\n",
                  "unknown property type"},
        Malformed{"index.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n",
                  "line 4: face reference '4' is malformed or out of range"},
        Malformed{"zero.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n", "out of range"},
        Malformed{"nan.obj", "v 0 0 0\nv inf 0 0\nv 0 1 0\nf 1 2 3\n", "vertex 1 has a non-finite coordinate"},
        Malformed{"word.obj", "v 0 0 zero\n", "line 1: bad vertex coordinate 'zero'"},
        Malformed{"two.obj", "v 0 0 0\nv 1 0 0\nf 1 2\n", "a face needs at least 3 vertices"},
        Malformed{"points.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\n", "no faces"},
        Malformed{"nomtl.obj", "mtllib gone.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", "mtllib"},
        Malformed{"missing-texture.obj", "mtllib t.mtl\nusemtl a\nv 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1/1 2/1 3/1\n",
                  "gone.png: no such file"},
        Malformed{"zero-texture.obj", "mtllib t.mtl\nusemtl a\nv 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1/1 2/1 3/1\n",
                  "empty.png: empty file"},
        Malformed{"corrupt-texture.obj", "mtllib t.mtl\nusemtl a\nv 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1/1 2/1 3/1\n",
                  "corrupt.png"},
        Malformed{"no-uvs.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n",
                  "--texture given, but the mesh has no texture coordinates"},
        Malformed{"short.off", "OFF\n5 1 0\n0 0 0\n1 0 0\n0 1 0\n", "declares 5 vertices but the file ends after 3"},
        Malformed{"absurd.off", "OFF\n80000 1 0\n0 0 0\n", "more than a file of 20 bytes can hold"},
        Malformed{"faces.off", "OFF\n3 2 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n",
                  "declares 2 faces but the file ends after 1"},
        Malformed{"index.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n", "vertex index 3 is out of range"},
        Malformed{"header.off", "OOF\n3 1 0\n", "not an OFF file"},
        Malformed{"four.off", "4OFF\n1 0 0\n0 0 0 0\n", "not supported"},
        Malformed{"truncated.stl", truncatedBinaryStl(), "truncated"},
        Malformed{"facet.stl",
                  "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nendloop\nendfacet\nendsolid\n",
                  "exactly 3 vertices, found 2"},
        Malformed{"mesh.xyz", "0 0 0\n1 1 1\n", "unknown mesh format"}),
    [](const auto& param_info) {
      std::string name = param_info.param.name;
      for (char& ch : name)
        if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
      return name;
    });

}  // namespace
}  // namespace aplod
