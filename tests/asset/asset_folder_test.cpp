#include "asset/asset_folder.h"

#include <filesystem>
#include <functional>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "pipeline/build.h"
#include "tests/embree_support.h"
#include "tests/mesh/gltf_files.h"
#include "tests/test_support.h"
#include "util/file_io.h"
#include "util/image_io.h"
#include "util/sha256.h"

namespace aplod {
namespace {

using ::testing::HasSubstr;
namespace fs = std::filesystem;

BuildOptions spotBuild(const test::TempDir& dir) {
  BuildOptions o;
  o.mesh = (test::dataDir() / "spot/spot_triangulated.obj").string();
  o.load.texture = (test::dataDir() / "spot/spot_texture.png").string();
  o.output = dir.file("spot.aplod");
  o.lod.min_triangles = 200;
  o.lod.hausdorff_samples = 20000;
  o.generator = "aplod test";
  o.build_options = {"--min-triangles=200", "--hausdorff-samples=20000"};  // as aplod build would record them
  return o;
}

TEST(Asset, BuildWritesAReadableAsset) {
  test::TempDir dir;
  const BuildOptions o = spotBuild(dir);
  auto report = buildAsset(o);
  ASSERT_TRUE(report) << report.error().message;
  auto asset = readAsset(o.output);
  ASSERT_TRUE(asset) << asset.error().message;
  const AssetManifest& m = asset.value().manifest;
  // Round trip through the file, which adds the record of every other file.
  AssetManifest without_record = m;
  without_record.files.clear();
  EXPECT_EQ(manifestToJson(without_record), manifestToJson(report.value().manifest));
  EXPECT_EQ(m.files.size(), m.lods.size() + 1);  // the meshes and lod_0's texture (no bake: no maps)
  EXPECT_TRUE(m.files.count("lod_0_texture.png"));
  ASSERT_GE(m.lods.size(), 3u);
  EXPECT_EQ(m.source.triangles, 5856u);
  EXPECT_EQ(m.source.up, UpAxis::Y);  // an OBJ's default, recorded for the sweep's --source
  EXPECT_EQ(m.source.scale, 1.0);
  EXPECT_EQ(m.source.sha256, sha256File(o.mesh).value());
  EXPECT_EQ(m.build_options, o.build_options);  // what aplod batch compares
  EXPECT_TRUE(fs::path(m.source.path).is_absolute());
  EXPECT_FALSE(m.lods[0].atlas);
  EXPECT_EQ(m.lods[0].switch_size_px, kExactSwitchSize);
  for (size_t i = 1; i < m.lods.size(); ++i) {
    ASSERT_TRUE(m.lods[i].atlas) << i;
    EXPECT_EQ(m.lods[i].switch_size_px, switchSize(m.lods[i].error, m.sphere, m.pixel_error)) << i;
    EXPECT_LE(m.lods[i].switch_size_px, m.lods[i - 1].switch_size_px) << i;
    EXPECT_EQ(asset.value().meshes[i].corner_uvs.size(), 3 * m.lods[i].triangles);
    EXPECT_EQ(m.lods[i].skipped.size(), kMapKindCount);  // every map, until the bake exists
    EXPECT_TRUE(m.lods[i].maps.empty());
  }
  EXPECT_TRUE(asset.value().meshes[0].texture) << "the texture travels with the asset";
  EXPECT_TRUE(fs::exists(fs::path(o.output) / "lod_0_texture.png"));
  // The keys other tools rely on.
  const nlohmann::json j = nlohmann::json::parse(test::readAll(o.output + "/manifest.json"));
  for (const char* key : {"format", "version", "source", "material", "lods"}) EXPECT_TRUE(j.contains(key)) << key;
  for (const char* key : {"path", "sha256", "triangles"}) EXPECT_TRUE(j["source"].contains(key)) << key;
  for (const char* key : {"index", "mesh", "triangles", "hausdorff", "switch_size_px", "atlas", "maps", "skipped"})
    EXPECT_TRUE(j["lods"][1].contains(key)) << key;
  EXPECT_TRUE(j["lods"][1]["atlas"].contains("width"));
  for (const char* key : {"map", "reason", "measured", "threshold"})
    EXPECT_TRUE(j["lods"][1]["skipped"][0].contains(key)) << key;
  // Nothing but the asset in the folder: no temporaries left.
  EXPECT_EQ(std::distance(fs::directory_iterator(dir.path()), {}), 1);
}

// A texture no file holds as it is (a glTF's, tinted by its base colour factor, or embedded)
// travels with the asset as an 8-bit sRGB PNG of its texels: the asset reads back the tinted
// texels (to 8-bit rounding, half a step of 1/255 in sRGB), not the file's.
// The asset of `mesh` with the full mesh alone (a level needs 100 triangles), read back.
Result<Asset> buildFullMeshOnly(const std::string& mesh, const std::string& output) {
  BuildOptions o;
  o.mesh = mesh;
  o.output = output;
  o.lod.min_triangles = 100;
  o.generator = "aplod test";
  auto report = buildAsset(o);
  if (!report) return report.error();
  return readAsset(output);
}

TEST(Asset, HeldTexturesAreWrittenOut) {
  test::TempDir dir;
  dir.write("t.bin", test::triangleBuffer());
  dir.write("t.bmp", test::bmp({255, 255, 255}, {128, 64, 0}));
  const std::string output = dir.file("t.aplod");
  auto asset = buildFullMeshOnly(dir.write("t.gltf", test::triangleGltf(test::kTexture, test::kTextureTop)), output);
  ASSERT_TRUE(asset) << asset.error().message;
  EXPECT_TRUE(fs::exists(fs::path(output) / "lod_0_texture.png"));
  ASSERT_TRUE(asset.value().meshes[0].texture);
  const Texture& t = *asset.value().meshes[0].texture;
  ASSERT_EQ(t.width, 2);
  EXPECT_NEAR(t.texels[0].x, 0.5f, 0.003f);  // white times the factor's 0.5
  EXPECT_NEAR(t.texels[0].y, 1.0f, 1e-6f);
}

// The full mesh keeps its materials through the asset: lod_0.ply's texnumber and
// TextureFile comments (the textures copied in), the manifest's factors and names.
TEST(Asset, TheFullMeshKeepsItsMaterials) {
  test::TempDir dir;
  dir.write("m.mtl", "newmtl metal\nKd 0.9 0.6 0.2\nPr 0.7\nPm 1\nnewmtl paint\nmap_Kd p.png\nPr 0.2\n");
  ASSERT_TRUE(writePng((dir.path() / "p.png").string(), 2, 1, {1, 0, 0, 0, 0, 1}));
  const std::string output = dir.file("m.aplod");
  auto asset =
      buildFullMeshOnly(dir.write("m.obj",
                                  "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n"
                                  "usemtl metal\nf 1/1 2/2 3/3\nusemtl paint\nf 1/1 3/3 4/4\n"),
                        output);
  ASSERT_TRUE(asset) << asset.error().message;
  EXPECT_TRUE(fs::exists(fs::path(output) / "lod_0_texture_1.png"));
  const Mesh& full = asset.value().meshes[0];
  checkMesh(full);
  ASSERT_EQ(full.materials.size(), 2u);
  EXPECT_EQ(full.face_materials, (std::vector<uint32_t>{0, 1}));
  EXPECT_EQ(full.materials[0].name, "metal");
  EXPECT_EQ(full.materials[0].material.base_color, glm::vec3(0.9f, 0.6f, 0.2f));
  EXPECT_FLOAT_EQ(full.materials[0].material.roughness, 0.7f);
  EXPECT_FLOAT_EQ(full.materials[0].material.metallic, 1.0f);
  EXPECT_FALSE(full.materials[0].texture);
  EXPECT_EQ(full.materials[1].name, "paint");
  EXPECT_FLOAT_EQ(full.materials[1].material.roughness, 0.2f);
  ASSERT_TRUE(full.materials[1].texture);
  EXPECT_EQ(full.materials[1].texture->width, 2);
  // A manifest that lists another number of materials than lod_0.ply holds is refused.
  const std::string manifest = (fs::path(output) / "manifest.json").string();
  auto text = readFileBytes(manifest);
  ASSERT_TRUE(text);
  nlohmann::json j = nlohmann::json::parse(text.value());
  j["materials"].erase(1);
  dir.write("m.aplod/manifest.json", j.dump());
  auto refused = readAsset(output);
  ASSERT_FALSE(refused);
  EXPECT_THAT(refused.error().message, HasSubstr("lod_0.ply: has 2 materials, the manifest says 1"));
  // The source's up axis: absent (an older asset) reads +Z; anything but "y" or "z" is refused.
  j = nlohmann::json::parse(text.value());
  j["source"].erase("up");
  dir.write("m.aplod/manifest.json", j.dump());
  auto older = readAsset(output);
  ASSERT_TRUE(older) << older.error().message;
  EXPECT_EQ(older.value().manifest.source.up, UpAxis::Z);
  j["source"]["up"] = "x";
  dir.write("m.aplod/manifest.json", j.dump());
  auto bad_up = readAsset(output);
  ASSERT_FALSE(bad_up);
  EXPECT_THAT(bad_up.error().message, HasSubstr("source.up must be \"y\" or \"z\""));
}

TEST(Asset, ReplacesOnlyWithForceAndOnlyAnAsset) {
  test::TempDir dir;
  BuildOptions o = spotBuild(dir);
  ASSERT_TRUE(buildAsset(o));
  auto again = buildAsset(o);
  ASSERT_FALSE(again);
  EXPECT_THAT(again.error().message, HasSubstr("already exists (use --force"));
  o.force = true;
  o.lod.levels = 1;
  ASSERT_TRUE(buildAsset(o));
  EXPECT_EQ(readAsset(o.output).value().manifest.lods.size(), 2u);  // the new one replaced the old
  // A folder that is not an asset is never replaced, --force or not.
  fs::create_directory(dir.path() / "photos");
  dir.write("photos/holiday.jpg", "not a mesh");
  o.output = dir.file("photos");
  auto refused = buildAsset(o);
  ASSERT_FALSE(refused);
  EXPECT_THAT(refused.error().message, HasSubstr("is not an aplod asset"));
  EXPECT_TRUE(fs::exists(dir.path() / "photos/holiday.jpg"));
}

TEST(Asset, AtlasStageRedoesTheAtlases) {
  test::TempDir dir;
  BuildOptions o = spotBuild(dir);
  ASSERT_TRUE(buildAsset(o));
  const AssetManifest before = readAsset(o.output).value().manifest;
  BuildOptions redo;
  redo.output = o.output;
  redo.stage = BuildOptions::Stage::Atlas;
  redo.gutter = 8;
  redo.max_atlas = 256;
  auto report = buildAsset(redo);
  ASSERT_TRUE(report) << report.error().message;
  const AssetManifest after = readAsset(o.output).value().manifest;
  ASSERT_EQ(after.lods.size(), before.lods.size());
  for (size_t i = 1; i < after.lods.size(); ++i) {
    EXPECT_EQ(after.lods[i].triangles, before.lods[i].triangles);  // the meshes stay
    EXPECT_EQ(after.lods[i].gutter, 8);
    EXPECT_LE(after.lods[i].atlas->width, 256);
  }
}

TEST(Asset, BadManifestsNameTheProblem) {
  test::TempDir dir;
  BuildOptions o = spotBuild(dir);
  ASSERT_TRUE(buildAsset(o));
  const std::string path = o.output + "/manifest.json";
  const std::string good = test::readAll(path);
  struct Case {
    std::string from, to, message;
  };
  const Case cases[] = {
      {"\"format\": \"aplod\"", "\"format\": \"other\"", "not an aplod manifest"},
      {"\"version\": 1", "\"version\": 7", "manifest version 7"},
      {"\"switch_size_px\"", "\"switch_size\"", "lods[0].switch_size_px is missing"},
      {"\"mesh\": \"lod_1.ply\"", "\"mesh\": \"../lod_1.ply\"", "mesh must be a file name inside the asset"},
      {"\"radius\":", "\"radius\": \"big\", \"r\":", "bounding_sphere.radius has the wrong type"},
      // fuzz_manifest's findings: numbers no int, size_t or float holds (UBSan: the
      // conversion was undefined).
      {"\"version\": 1", "\"version\": 7e12", "version is out of range or not a whole number"},
      {"\"hausdorff_samples\": ", "\"hausdorff_samples\": 1.88889e+120, \"h\": ",
       "hausdorff_samples is out of range or not a whole number"},
      {"\"width\": ", "\"width\": 2.5, \"w\": ", "atlas.width is out of range or not a whole number"},
      {"\"roughness\": ", "\"roughness\": 1e300, \"r\": ", "material.roughness is out of range"},
      {"\"base_color\": [", "\"base_color\": [-1e39, ", "material.base_color[0] is out of range"},
      {"\"build_options\": [", "\"build_options\": [3, ", "build_options must be an array of strings"}};
  for (const Case& c : cases) {
    std::string bad = good;
    const size_t at = bad.find(c.from);
    ASSERT_NE(at, std::string::npos) << c.from;
    bad.replace(at, c.from.size(), c.to);
    dir.write("spot.aplod/manifest.json", bad);
    auto asset = readAsset(o.output);
    ASSERT_FALSE(asset) << c.to;
    EXPECT_THAT(asset.error().message, HasSubstr(path + ": "));
    EXPECT_THAT(asset.error().message, HasSubstr(c.message));
  }
  dir.write("spot.aplod/manifest.json", good);
  fs::remove(fs::path(o.output) / "lod_2.ply");
  auto missing = readAsset(o.output);
  ASSERT_FALSE(missing);
  EXPECT_THAT(missing.error().message, HasSubstr("lod_2.ply: no such file"));
}

// What the one manifest validator (manifestProblem, applied by manifestFromJson and so by
// every reader) refuses: values outside the ranges a build writes, levels out of order,
// maps that are not aplod's or not their atlas's, a file named twice. Each passed one reader
// or another before (the reliability issue's list).
TEST(Asset, TheValidatorRefusesWhatNoBuildWrites) {
  test::TempDir dir;
  BuildOptions o = spotBuild(dir);
  o.device = test::embreeDevice();  // a bake: maps to check
  o.lod.min_triangles = 100, o.lod.levels = 2;
  ASSERT_TRUE(buildAsset(o));
  const std::string path = o.output + "/manifest.json";
  const nlohmann::json good = nlohmann::json::parse(test::readAll(path));
  ASSERT_TRUE(manifestFromJson(good.dump(), path)) << "the manifest as built";
  ASSERT_EQ(good["lods"].size(), 3u);
  ASSERT_FALSE(good["lods"][1]["maps"].empty());
  const int width = good["lods"][1]["atlas"]["width"];
  struct Case {
    std::string what;
    std::function<void(nlohmann::json&)> edit;
    std::string message;
  };
  const std::vector<Case> cases = {
      {"a centre of two numbers",
       [](auto& j) {
         j["bounding_sphere"]["center"] = {0, 0};
       },
       "bounding_sphere.center needs three numbers"},
      {"a radius of 0", [](auto& j) { j["bounding_sphere"]["radius"] = 0; },
       "bounding_sphere.radius (0) must be positive"},
      {"a pixel error of 0", [](auto& j) { j["pixel_error"] = 0; }, "pixel_error (0) must be in [0.01, 100]"},
      {"a roughness of 0", [](auto& j) { j["material"]["roughness"] = 0; },
       "material.roughness (0) is not in [0.01, 1]"},
      {"a metalness of 2", [](auto& j) { j["material"]["metallic"] = 2; }, "material.metallic (2) is not in [0, 1]"},
      {"a base colour above 1", [](auto& j) { j["material"]["base_color"][1] = 1.5; },
       "material.base_color[1] (1.5) is not in [0, 1]"},
      {"a source hash of another length", [](auto& j) { j["source"]["sha256"] = "abc"; },
       "source.sha256 must be 64 lower-case hex digits"},
      {"0 bake samples", [](auto& j) { j["bake"]["samples"] = 0; }, "bake.samples must be in [1, 16]"},
      {"a negative cage", [](auto& j) { j["bake"]["cage"] = -2; }, "bake.cage must be positive"},
      {"a negative error", [](auto& j) { j["lods"][1]["error"] = -0.01; }, "lods[1].error must not be negative"},
      {"a full mesh with an error", [](auto& j) { j["lods"][0]["error"] = 0.01; },
       "lods[0].error and hausdorff must be 0"},
      {"a full mesh with a switch size", [](auto& j) { j["lods"][0]["switch_size_px"] = 500; },
       "lods[0].switch_size_px must be 1000000000"},
      {"a negative switch size", [](auto& j) { j["lods"][2]["switch_size_px"] = -5; },
       "lods[2].switch_size_px (-5) must be in (0, 1000000000]"},
      {"switch sizes that grow", [](auto& j) { j["lods"][2]["switch_size_px"] = 1e6; },
       "lods[2].switch_size_px (1000000) is above the finer level's"},
      {"errors that fall", [](auto& j) { j["lods"][2]["error"] = 0.0; }, "lods[2].error (0) is below the finer"},
      {"the levels out of order",
       [](auto& j) {
         std::swap(j["lods"][1], j["lods"][2]);
         j["lods"][1]["index"] = 1, j["lods"][2]["index"] = 2;
       },
       "the levels must not grow"},
      {"an index that is not the level's", [](auto& j) { j["lods"][2]["index"] = 1; },
       "lods[2].index is 1, not its position"},
      {"no vertices", [](auto& j) { j["lods"][1]["vertices"] = 0; }, "lods[1].vertices must be at least 3"},
      {"an atlas 0 wide", [](auto& j) { j["lods"][1]["atlas"]["width"] = 0; },
       "lods[1].atlas.width (0) must be a multiple of 4 in [4, 16384]"},
      {"an atlas -128 wide", [](auto& j) { j["lods"][1]["atlas"]["width"] = -128; },
       "lods[1].atlas.width (-128) must be a multiple of 4"},
      {"an atlas 102 wide", [](auto& j) { j["lods"][1]["atlas"]["width"] = 102; },
       "lods[1].atlas.width (102) must be a multiple of 4"},
      {"an atlas wider than any", [](auto& j) { j["lods"][1]["atlas"]["height"] = 32768; },
       "lods[1].atlas.height (32768) must be a multiple of 4 in [4, 16384]"},
      {"an atlas of another size", [&](auto& j) { j["lods"][1]["atlas"]["width"] = 8 * width; },
       "lods[1].maps[0].levels ("},
      {"a packing efficiency above 1", [](auto& j) { j["lods"][1]["atlas"]["packing_efficiency"] = 1.5; },
       "lods[1].atlas.packing_efficiency must be in [0, 1]"},
      {"a negative gutter", [](auto& j) { j["lods"][1]["atlas"]["gutter"] = -1; },
       "lods[1].atlas.gutter must be in [0, 64]"},
      {"maps without an atlas", [](auto& j) { j["lods"][1]["atlas"] = nullptr; }, "lods[1].maps needs an atlas"},
      {"maps without a bake", [](auto& j) { j["bake"] = nullptr; }, "lods[1].maps needs the bake record"},
      {"maps on the full mesh", [](auto& j) { j["lods"][0]["maps"] = j["lods"][1]["maps"]; },
       "lods[0].atlas must be null and maps empty"},
      {"-1 MIP levels", [](auto& j) { j["lods"][1]["maps"][0]["levels"] = -1; },
       "lods[1].maps[0].levels (-1) must be "},
      {"a million MIP levels", [](auto& j) { j["lods"][1]["maps"][0]["levels"] = 1000000; },
       "lods[1].maps[0].levels (1000000) must be "},
      {"an unknown map", [](auto& j) { j["lods"][1]["maps"][0]["name"] = "normals"; },
       "lods[1].maps[0].name 'normals' is not a map aplod knows"},
      {"another map's name", [](auto& j) { j["lods"][1]["maps"][0]["name"] = "color_normal"; },
       "lods[1].maps[0].channels are not color_normal's"},
      {"channels out of order",
       [](auto& j) { std::swap(j["lods"][1]["maps"][0]["channels"][1], j["lods"][1]["maps"][0]["channels"][2]); },
       "lods[1].maps[0].channels are not normal_moments's"},
      {"a map listed twice", [](auto& j) { j["lods"][1]["maps"].push_back(j["lods"][1]["maps"][0]); },
       "name: normal_moments is listed twice"},
      {"a map baked and skipped",
       [](auto& j) {
         j["lods"][1]["skipped"].push_back({{"map", "normal_moments"}, {"reason", "x"}});
       },
       "map: normal_moments is listed as baked and as skipped"},
      {"an unknown skipped map",
       [](auto& j) {
         j["lods"][1]["skipped"].push_back({{"map", "gloss"}, {"reason", "x"}});
       },
       "].map 'gloss' is not a map aplod knows"},
      {"more misses than samples", [](auto& j) { j["lods"][1]["bake"]["misses"] = 1e9; },
       "lods[1].bake.misses must not exceed bake.samples"},
      {"a budget scale below 1", [](auto& j) { j["lods"][1]["budget_texel_scale"] = 0.5; },
       "lods[1].budget_texel_scale must be at least 1"},
      {"a map budget of 0", [](auto& j) { j["lods"][1]["max_map_bytes"] = 0; },
       "lods[1].max_map_bytes must be null or at least 1"},
      {"a level's mesh named twice", [](auto& j) { j["lods"][2]["mesh"] = "lod_1.ply"; },
       "lods name the file lod_1.ply twice"},
      {"a map named as a mesh", [](auto& j) { j["lods"][1]["maps"][0]["file"] = "lod_2.ply"; },
       "lods name the file lod_2.ply twice"},
      {"the manifest as a map", [](auto& j) { j["lods"][1]["maps"][0]["file"] = "manifest.json"; },
       "lods name manifest.json as one of their files"},
  };
  for (const Case& c : cases) {
    nlohmann::json bad = good;
    c.edit(bad);
    auto read = manifestFromJson(bad.dump(), path);
    ASSERT_FALSE(read) << c.what;
    EXPECT_THAT(read.error().message, HasSubstr(path + ": ")) << c.what;
    EXPECT_THAT(read.error().message, HasSubstr(c.message)) << c.what;
  }
}

}  // namespace
}  // namespace aplod
