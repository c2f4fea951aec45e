// glTF 2.0 input (mesh/io/read_gltf.cpp) on files written here byte by byte: node
// transforms (a mirror included), the turn from +Y up, the attributes, the material and its
// base colour texture under KHR_texture_transform; the errors name the file and the
// problem. And where Debian's assimp-testmodels is installed, every glTF 2.0 model it ships
// either loads or fails with one line.
#include <cstring>
#include <filesystem>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include "mesh/mesh_io.h"
#include "prefilter/color.h"
#include "tests/mesh/gltf_files.h"
#include "tests/test_support.h"
#include "util/memory.h"

namespace aplod {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;
using ::testing::StartsWith;

using test::bmp;
using test::kTexture;
using test::kTextureTop;
using test::triangleBuffer;
using test::triangleGltf;

bool hasPosition(const Mesh& m, glm::vec3 p) {
  for (const glm::vec3& q : m.positions)
    if (glm::length(q - p) < 1e-6f) return true;
  return false;
}

// Node transforms compose (child after parent), +Y up becomes +Z up as the export's turn
// undone, a mirroring transform flips the winding so that faces keep facing along their
// normals, glTF's vertex colours are linear, and the material's factors become the mesh's.
TEST(ReadGltf, TransformsAttributesAndMaterial) {
  test::TempDir dir;
  dir.write("t.bin", triangleBuffer());
  LoadReport report;
  auto loaded = loadMesh(dir.write("t.gltf", triangleGltf()), {}, &report);
  ASSERT_TRUE(loaded) << loaded.error().message;
  const Mesh& m = loaded.value();
  EXPECT_EQ(report.format, "glTF");
  ASSERT_EQ(m.triangleCount(), 1u);
  // glTF (1,0,0) -> mirrored (-1,0,0) -> moved (0,2,3) -> +Z up (0,-3,2).
  EXPECT_TRUE(hasPosition(m, {1, -3, 2}));
  EXPECT_TRUE(hasPosition(m, {0, -3, 2}));
  EXPECT_TRUE(hasPosition(m, {1, -3, 3}));
  ASSERT_TRUE(m.hasNormals());
  const glm::uvec3 t = m.triangles[0];
  const glm::vec3 face =
      glm::normalize(glm::cross(m.positions[t.y] - m.positions[t.x], m.positions[t.z] - m.positions[t.x]));
  EXPECT_NEAR(glm::dot(face, glm::vec3(0, -1, 0)), 1.0f, 1e-6f);  // glTF +z under the mirror, turned
  EXPECT_NEAR(glm::dot(face, m.normals[t.x]), 1.0f, 1e-6f);
  // Without normals the cleaning has nothing to orient by: the winding alone, flipped
  // under the mirror as glTF requires, must face the same way.
  std::string bare = triangleGltf();
  bare.replace(bare.find(R"("NORMAL":1,)"), std::strlen(R"("NORMAL":1,)"), "");
  auto unnormalled = loadMesh(dir.write("bare.gltf", bare));
  ASSERT_TRUE(unnormalled) << unnormalled.error().message;
  const Mesh& u = unnormalled.value();
  ASSERT_FALSE(u.hasNormals());
  const glm::uvec3 ut = u.triangles[0];
  EXPECT_NEAR(
      glm::dot(glm::normalize(glm::cross(u.positions[ut.y] - u.positions[ut.x], u.positions[ut.z] - u.positions[ut.x])),
               glm::vec3(0, -1, 0)),
      1.0f, 1e-6f);
  ASSERT_TRUE(m.hasColors());
  std::vector<glm::vec3> colors(m.colors.begin(), m.colors.end());
  EXPECT_THAT(colors, ::testing::UnorderedElementsAre(glm::vec3(1, 0, 0), glm::vec3(0, 1, 0), glm::vec3(0, 0, 1)));
  EXPECT_FLOAT_EQ(m.material.roughness, 0.6f);
  EXPECT_FLOAT_EQ(m.material.metallic, 0.25f);
}

// The base colour texture, decoded by TinyGLTF from its file: sRGB to linear, tinted by the
// base colour factor; the UVs through KHR_texture_transform (scale, then offset) and glTF's
// downward v; an extension aplod does not read is named once.
// An image is counted against --max-memory from its header, before it is decoded: a BMP
// whose header says 2048 x 2048 (96 MiB as the floats it is decoded to) is refused by name
// under 10 MiB; without a limit the decoder reads on and finds the texels missing.
TEST(ReadGltf, AnImageIsCountedAgainstMaxMemoryBeforeItIsDecoded) {
  test::TempDir dir;
  dir.write("t.bin", triangleBuffer());
  std::string huge = bmp({255, 255, 255}, {128, 64, 0});
  const int32_t side = 2048;
  std::memcpy(&huge[18], &side, 4);  // BITMAPINFOHEADER width and height
  std::memcpy(&huge[22], &side, 4);
  dir.write("t.bmp", huge);
  const std::string gltf = dir.write("t.gltf", triangleGltf(kTexture, kTextureTop));
  LoadOptions o;
  o.max_memory = 10 * kMiB;
  auto refused = loadMesh(gltf, o);
  ASSERT_FALSE(refused);
  EXPECT_THAT(refused.error().message, HasSubstr("t.gltf: image 0: decoding this 2048x2048 texture needs about"));
  EXPECT_THAT(refused.error().message, HasSubstr("over --max-memory 10 MiB"));
  o.max_memory = 0;
  auto truncated = loadMesh(gltf, o);
  ASSERT_FALSE(truncated);
  EXPECT_THAT(truncated.error().message, HasSubstr("image 0: cannot decode it"));
}

TEST(ReadGltf, BaseColourTextureUnderTextureTransform) {
  test::TempDir dir;
  dir.write("t.bin", triangleBuffer());
  dir.write("t.bmp", bmp({255, 255, 255}, {128, 64, 0}));
  LoadReport report;
  auto loaded = loadMesh(dir.write("t.gltf", triangleGltf(kTexture, kTextureTop)), {}, &report);
  ASSERT_TRUE(loaded) << loaded.error().message;
  const Mesh& m = loaded.value();
  ASSERT_TRUE(m.texture);
  ASSERT_EQ(m.texture->width, 2);
  EXPECT_NEAR(m.texture->texels[0].x, 0.5f, 1e-6f);  // white times the factor's 0.5
  EXPECT_NEAR(m.texture->texels[1].x, 0.5f * srgbToLinear(128 / 255.0f), 1e-6f);
  EXPECT_NEAR(m.texture->texels[1].y, srgbToLinear(64 / 255.0f), 1e-6f);
  ASSERT_TRUE(m.hasUvs());
  std::vector<glm::vec2> uvs(m.corner_uvs.begin(), m.corner_uvs.end());
  // glTF UVs (0,0), (1,0), (0,1) -> scaled (0.5, 1) and moved by (0.5, 0) -> v flipped.
  EXPECT_THAT(uvs,
              ::testing::UnorderedElementsAre(glm::vec2(0.5f, 1.0f), glm::vec2(1.0f, 1.0f), glm::vec2(0.5f, 0.0f)));
  std::string all;
  for (const std::string& w : report.warnings) all += w + "\n";
  EXPECT_THAT(all, HasSubstr("extension 'KHR_materials_clearcoat' is not supported; ignored"));
  EXPECT_THAT(all, Not(HasSubstr("KHR_texture_transform")));
}

// The triangle's buffer and base colour texture (t.bmp) in `dir`, and a second texture,
// `second` (an image file beside them), for a material's other texture: the root members
// naming both, texture 1 the second.
std::string writeTwoTextures(const test::TempDir& dir, const std::string& second, const std::string& image) {
  dir.write("t.bin", triangleBuffer());
  dir.write("t.bmp", bmp({255, 255, 255}, {128, 64, 0}));
  dir.write(second, image);
  return R"("textures":[{"source":0},{"source":1}],"images":[{"uri":"t.bmp"},{"uri":")" + second +
         R"("}],"extensionsUsed":["KHR_texture_transform"],)";
}

// The base colour's KHR_texture_transform (kTexture's), for the other textures to match.
const std::string kTransform = R"("extensions":{"KHR_texture_transform":{"offset":[0.5,0],"scale":[0.5,1]}})";

// The material's normalTexture is read as tangent-space vectors (2 c - 1, not sRGB) with
// its scale, where it reads the base colour's texture coordinates; one under another
// transform is ignored with a warning, and one whose vectors point into the surface is
// refused by name.
TEST(ReadGltf, NormalTextureIsReadAsVectorsWithItsScale) {
  test::TempDir dir;
  const std::string top = writeTwoTextures(dir, "n.bmp", bmp({255, 128, 128}, {128, 128, 255}));
  const std::string same = kTexture + R"(},"normalTexture":{"index":1,"scale":0.5,)" + kTransform;
  LoadReport report;
  auto loaded = loadMesh(dir.write("t.gltf", triangleGltf(same, top)), {}, &report);
  ASSERT_TRUE(loaded) << loaded.error().message;
  const Mesh& m = loaded.value();
  ASSERT_TRUE(m.normal_map);
  EXPECT_FLOAT_EQ(m.normal_map.scale, 0.5f);
  ASSERT_EQ(m.normal_map.texture->width, 2);
  EXPECT_NEAR(m.normal_map.texture->texels[0].x, 1.0f, 1e-6f);  // 255 -> 1
  EXPECT_NEAR(m.normal_map.texture->texels[0].y, 2 * 128 / 255.0f - 1, 1e-6f);
  EXPECT_NEAR(m.normal_map.texture->texels[1].z, 1.0f, 1e-6f);
  for (const std::string& w : report.warnings) EXPECT_THAT(w, Not(HasSubstr("normal"))) << w;

  const std::string other = kTexture + R"(},"normalTexture":{"index":1)";
  LoadReport ignored;
  auto without = loadMesh(dir.write("o.gltf", triangleGltf(other, top)), {}, &ignored);
  ASSERT_TRUE(without) << without.error().message;
  EXPECT_FALSE(without.value().normal_map);
  std::string all;
  for (const std::string& w : ignored.warnings) all += w + "\n";
  EXPECT_THAT(all, HasSubstr("'m': the normal texture ignored: it reads other texture coordinates"));

  dir.write("n.bmp", bmp({128, 128, 0}, {128, 128, 60}));  // z = -1 and -0.53: into the surface
  auto refused = loadMesh(dir.write("r.gltf", triangleGltf(same, top)));
  ASSERT_FALSE(refused);
  EXPECT_THAT(refused.error().message, HasSubstr("not a tangent-space normal map"));
  EXPECT_THAT(refused.error().message, HasSubstr("n.bmp: "));  // the image, inside or beside the glTF
}

// The metallicRoughnessTexture is read as linear values: G the roughness and B the
// metalness, each times its factor.
TEST(ReadGltf, MetallicRoughnessTextureIsLinearTimesTheFactors) {
  test::TempDir dir;
  const std::string top = writeTwoTextures(dir, "mr.bmp", bmp({0, 51, 255}, {0, 204, 0}));
  const std::string mr = kTexture + R"(,"metallicRoughnessTexture":{"index":1,)" + kTransform + "}";
  LoadReport report;
  auto loaded = loadMesh(dir.write("t.gltf", triangleGltf(mr, top)), {}, &report);
  ASSERT_TRUE(loaded) << loaded.error().message;
  const Mesh& m = loaded.value();
  ASSERT_TRUE(m.material_maps.roughness);
  EXPECT_EQ(m.material_maps.roughness, m.material_maps.metallic);
  EXPECT_EQ(m.material_maps.roughness_channel, 1);
  EXPECT_EQ(m.material_maps.metallic_channel, 2);
  EXPECT_NEAR(m.material_maps.roughness->texels[0].y, 0.2f, 1e-6f);  // 51 / 255, not sRGB-decoded
  EXPECT_NEAR(m.material_maps.roughness->texels[0].z, 1.0f, 1e-6f);
  EXPECT_FLOAT_EQ(m.material.roughness, 0.6f);  // the factors stay the material's
  EXPECT_FLOAT_EQ(m.material.metallic, 0.25f);
  for (const std::string& w : report.warnings) EXPECT_THAT(w, Not(HasSubstr("metallic-roughness"))) << w;
}

// Each primitive keeps its material: two nodes, each with a mesh of its own material.
TEST(ReadGltf, EachPrimitiveKeepsItsMaterial) {
  test::TempDir dir;
  dir.write("t.bin", triangleBuffer());
  std::string gltf = triangleGltf();
  auto replace = [&](const std::string& from, const std::string& to) {
    const size_t at = gltf.find(from);
    ASSERT_NE(at, std::string::npos) << from;
    gltf.replace(at, from.size(), to);
  };
  replace(R"("scenes":[{"nodes":[0]}])", R"("scenes":[{"nodes":[0,2]}])");
  replace(R"({"scale":[-1,1,1],"mesh":0}])", R"({"scale":[-1,1,1],"mesh":0},{"translation":[5,0,0],"mesh":1}])");
  replace(R"("material":0}]}],)",
          R"("material":0}]},{"primitives":[{"attributes":{"POSITION":0},"indices":4,"material":1}]}],)");
  replace(R"("materials":[)", R"("materials":[{"name":"second","pbrMetallicRoughness":{"roughnessFactor":0.9}},)");
  // The first primitive's material is now 1 (the tinted one), the second's 0.
  replace(R"("indices":4,"material":0})", R"("indices":4,"material":1})");
  replace(R"("indices":4,"material":1}]}],)", R"("indices":4,"material":0}]}],)");
  LoadReport report;
  auto loaded = loadMesh(dir.write("two.gltf", gltf), {}, &report);
  ASSERT_TRUE(loaded) << loaded.error().message;
  const Mesh& m = loaded.value();
  checkMesh(m);
  ASSERT_EQ(m.triangleCount(), 2u);
  ASSERT_EQ(m.materials.size(), 2u);
  EXPECT_EQ(m.materials[0].name, "m");
  EXPECT_FLOAT_EQ(m.materials[0].material.roughness, 0.6f);
  EXPECT_EQ(m.materials[1].name, "second");
  EXPECT_FLOAT_EQ(m.materials[1].material.roughness, 0.9f);
  // The translated triangle (x >= 5) has the second material.
  for (size_t f = 0; f < 2; ++f) EXPECT_EQ(m.face_materials[f], m.positions[m.triangles[f].x].x >= 4.5f ? 1u : 0u) << f;
}

TEST(ReadGltf, BadFilesNameTheProblem) {
  test::TempDir dir;
  dir.write("t.bin", triangleBuffer());
  dir.write("oob.bin", triangleBuffer(7));
  struct Case {
    const char* name;
    std::string contents;
    const char* message;
  };
  std::string cycle = triangleGltf();
  cycle.replace(cycle.find(R"({"scale":[-1,1,1],"mesh":0})"), std::strlen(R"({"scale":[-1,1,1],"mesh":0})"),
                R"({"scale":[-1,1,1],"mesh":0,"children":[0]})");
  std::string out_of_range = triangleGltf();
  out_of_range.replace(out_of_range.find("t.bin"), 5, "oob.bin");
  // An attribute shorter than POSITION (found by fuzz_gltf: read past its end before).
  std::string short_normals = triangleGltf();
  const std::string normals = R"({"bufferView":0,"byteOffset":36,"componentType":5126,"count":3,"type":"VEC3"})";
  short_normals.replace(short_normals.find(normals), normals.size(),
                        R"({"bufferView":0,"byteOffset":36,"componentType":5126,"count":2,"type":"VEC3"})");
  // An image whose bufferView reaches past its buffer (found by fuzz_gltf: TinyGLTF handed
  // the decoder the bytes beyond it).
  std::string past_image =
      triangleGltf(kTexture, R"("textures":[{"source":0}],"images":[{"bufferView":2,"mimeType":"image/png"}],)");
  const std::string views = R"({"buffer":0,"byteOffset":108,"byteLength":6}])";
  past_image.replace(
      past_image.find(views), views.size(),
      R"({"buffer":0,"byteOffset":108,"byteLength":6},{"buffer":0,"byteOffset":100,"byteLength":100000}])");
  const Case cases[] = {
      {"cycle.gltf", cycle, "node 0 is its own ancestor"},
      {"image.gltf", past_image, "image 0: its bufferView reaches past its buffer"},
      {"short.gltf", short_normals, "mesh 'tri' primitive 0 NORMAL has 2 elements, POSITION 3"},
      {"index.gltf", out_of_range, "mesh 'tri' primitive 0: index 7 is out of range (3 vertices)"},
      {"past.gltf", triangleGltf("", "", "", 50), "reaches past its buffer"},
      {"points.gltf", triangleGltf("", "", R"("mode":0,)"), "only point or line primitives (1), no triangles"},
      {"draco.gltf",
       triangleGltf(
           "",
           R"("extensionsUsed":["KHR_draco_mesh_compression"],"extensionsRequired":["KHR_draco_mesh_compression"],)"),
       "Draco-compressed meshes (KHR_draco_mesh_compression) are not supported"},
      {"junk.glb", "glTF\x02\0\0\0 this is not a binary glTF", "not a glTF 2.0 file"},
      {"truncated.gltf", triangleGltf().substr(0, 200), "not a glTF 2.0 file"},
  };
  for (const Case& c : cases) {
    const std::string path = dir.write(c.name, c.contents);
    const auto result = loadMesh(path);
    ASSERT_FALSE(result) << c.name << " loaded";
    EXPECT_THAT(result.error().message, StartsWith(path + ": ")) << c.name;
    EXPECT_THAT(result.error().message, HasSubstr(c.message)) << c.name;
    EXPECT_THAT(result.error().message, Not(HasSubstr("\n"))) << c.name;
  }
}

// Debian's assimp-testmodels, where installed: every glTF 2.0 model loads or fails with one
// line that names it (the invalid ones are there on purpose); the valid boxes load with their
// 12 triangles and, where textured, their texture.
TEST(ReadGltf, AssimpTestModels) {
  const std::filesystem::path root = "/usr/share/assimp/models/glTF2";
  if (!std::filesystem::is_directory(root)) GTEST_SKIP() << root << " is absent (Debian's assimp-testmodels)";
  size_t loaded = 0, refused = 0;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(root)) {
    const std::string ext = entry.path().extension().string();
    if (ext != ".gltf" && ext != ".glb") continue;
    const std::string path = entry.path().string();
    auto result = loadMesh(path);
    if (result) {
      ++loaded;
      EXPECT_GT(result.value().triangleCount(), 0u) << path;
    } else {
      ++refused;
      EXPECT_THAT(result.error().message, StartsWith(path + ": "));
      EXPECT_THAT(result.error().message, Not(HasSubstr("\n"))) << path;
    }
  }
  EXPECT_GT(loaded, 20u);
  for (const char* box : {"BoxTextured-glTF/BoxTextured.gltf", "BoxTextured-glTF-Binary/BoxTextured.glb",
                          "BoxTextured-glTF-Embedded/BoxTextured.gltf"}) {
    auto m = loadMesh((root / box).string());
    ASSERT_TRUE(m) << box << ": " << m.error().message;
    EXPECT_EQ(m.value().triangleCount(), 12u) << box;
    EXPECT_TRUE(m.value().texture) << box;
  }
  std::printf("assimp-testmodels glTF 2.0: %zu loaded, %zu refused\n", loaded, refused);
}

}  // namespace
}  // namespace aplod
