// Khronos' glTF-Validator (npm gltf-validator, through tests/gltf/js/validate.mjs) on every GLB
// the export writes for every `aplod gen` surface (also with KHR_materials_anisotropy on),
// the demo's two assets and, where ../shared is present, a scan: 0 errors and 0 warnings
// each, and MSFT_lod, which the validator passes over, checked by tests/gltf/glb_reader.h.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "gltf/gltf_export.h"
#include "tests/asset_support.h"
#include "tests/gltf/glb_reader.h"
#include "tests/gltf/gltf_support.h"

namespace aplod {
namespace {

namespace fs = std::filesystem;

// The npm tools scripts/setup.sh test installs into the build folder; without them the
// test skips, unless APLOD_REQUIRE_JS is set (as the set-up sets it), where it fails.
bool haveValidator() {
  if (fs::exists(fs::path(APLOD_JS_DIR) / "node_modules" / "gltf-validator")) return true;
  if (std::getenv("APLOD_REQUIRE_JS")) ADD_FAILURE() << APLOD_JS_DIR << " has no gltf-validator: npm ci failed?";
  return false;
}

struct Input {
  std::string name;
  std::string mesh, texture;  // a file, or
  std::optional<SurfaceKind> kind;
  size_t min_triangles = 100;
};

struct Validated {
  test::TempDir dir;
  std::vector<std::string> files;
  std::map<std::string, size_t> levels;  // of each combined GLB
  std::map<std::string, nlohmann::json> reports;
  int anisotropic = 0;                  // surfaces whose LOD 1 got KHR_materials_anisotropy
  std::vector<std::string> ktx2_files;  // of those exports, with --ktx2
  std::map<std::string, nlohmann::json> ktx2_reports;
};

// One run of node on tests/gltf/js/SCRIPT with `files`: its JSON lines by their "file".
std::map<std::string, nlohmann::json> nodeReports(const std::string& script, const std::vector<std::string>& files) {
  std::string command = "node " + (fs::path(APLOD_JS_DIR) / script).string();
  for (const std::string& f : files) command += " '" + f + "'";
  int status = 0;
  const std::string out = test::runCommand(command, status);
  EXPECT_EQ(status, 0) << out;
  std::map<std::string, nlohmann::json> reports;
  for (size_t begin = 0; begin < out.size();) {
    const size_t end = std::min(out.find('\n', begin), out.size());
    if (end > begin && out[begin] == '{') {  // a report; anything else is node's own stderr
      const nlohmann::json report = nlohmann::json::parse(out.substr(begin, end - begin));
      reports[report["file"]] = report;
    }
    begin = end + 1;
  }
  return reports;
}

// Builds and exports every input (with --split), then validates every file in one run of node.
const Validated& validated() {
  static const std::unique_ptr<Validated> shared = [] {
    auto v = std::make_unique<Validated>();
    std::vector<Input> inputs;
    for (const SurfaceInfo& info : surfaceKinds()) inputs.push_back({std::string(info.name), "", "", info.kind});
    const fs::path data = test::dataDir();
    inputs.push_back({"spot", (data / "spot/spot_triangulated.obj").string(), (data / "spot/spot_texture.png").string(),
                      std::nullopt, 300});
    inputs.push_back({"armadillo", (data / "cgal/armadillo-52k.off").string(), "", std::nullopt, 500});
    // Two materials on the full mesh: one primitive each in LOD 0.
    GenOptions two;
    two.resolution = 32;
    inputs.push_back({"two-materials",
                      test::writeTwoMaterialObj(generateSurface(SurfaceKind::TwoToneBumps, two), v->dir.path().string(),
                                                "two-materials"),
                      "", std::nullopt, 100});
    if (const auto shared_data = test::sharedDataDir())
      inputs.push_back({"lucy", (*shared_data / "meshes/scans/lucy-15k.ply").string(), "", std::nullopt, 500});
    for (const Input& in : inputs) {
      BuildOptions o;
      if (in.kind) {
        GenOptions g;
        g.resolution = 32;
        o.mesh = v->dir.file(in.name + ".ply");
        EXPECT_TRUE(writePly(generateSurface(*in.kind, g), o.mesh));
      } else {
        o.mesh = in.mesh;
        o.load.texture = in.texture;
      }
      o.output = v->dir.file(in.name + ".aplod");
      o.lod.min_triangles = in.min_triangles;
      o.lod.hausdorff_samples = 20000;
      o.max_atlas = 512;  // v-grooves' exact levels would take the largest atlas
      o.generator = "aplod test";
      o.device = test::embreeDevice();
      auto built = buildAsset(o);
      EXPECT_TRUE(built) << in.name << ": " << (built ? "" : built.error().message);
      if (!built) continue;
      auto asset = readAsset(o.output);
      EXPECT_TRUE(asset) << (asset ? "" : asset.error().message);
      if (!asset) continue;
      GltfExportOptions e;
      e.output = v->dir.file(in.name + ".glb");
      e.split = true;
      e.generator = "aplod test";
      auto summary = exportGltf(asset.value(), e);
      EXPECT_TRUE(summary) << in.name << ": " << (summary ? "" : summary.error().message);
      if (!summary) continue;
      v->levels[e.output] = summary.value().levels.size();
      for (const std::string& f : summary.value().files) v->files.push_back(f);
      if (!in.kind) continue;
      // The surfaces once more with KHR_materials_anisotropy on every coarse LOD.
      e.output = v->dir.file(in.name + "-anisotropic.glb");
      e.split = false;
      e.textures.anisotropy = AnisotropyChoice::On;
      e.textures.ktx2 = true;
      summary = exportGltf(asset.value(), e);
      EXPECT_TRUE(summary) << in.name << ": " << (summary ? "" : summary.error().message);
      if (!summary) continue;
      v->levels[e.output] = summary.value().levels.size();
      for (const std::string& f : summary.value().files)
        (fs::path(f).extension() == ".ktx2" ? v->ktx2_files : v->files).push_back(f);
      if (summary.value().levels.size() > 1 && summary.value().levels[1].anisotropy) ++v->anisotropic;
    }
    if (!haveValidator()) return v;
    v->reports = nodeReports("validate.mjs", v->files);
    v->ktx2_reports = nodeReports("ktx2.mjs", v->ktx2_files);
    return v;
  }();
  return *shared;
}

// One test, so that the assets are built once.
TEST(GltfValidator, EveryExportHasNoErrorNoWarningAndAValidMsftLod) {
  const Validated& v = validated();
  ASSERT_FALSE(v.levels.empty());
  for (const auto& [file, levels] : v.levels) {
    SCOPED_TRACE(file);
    const test::Glb g = test::parseGlb(test::readAll(file));
    ASSERT_TRUE(g.error.empty()) << g.error;
    if (levels > 1) test::expectValidMsftLod(g, levels);
  }
  if (!haveValidator())
    GTEST_SKIP() << "no npm test tools in " << APLOD_JS_DIR << " (scripts/setup.sh test installs them)";
  ASSERT_GE(v.files.size(), 3 * surfaceKinds().size());
  EXPECT_GE(v.anisotropic, static_cast<int>(surfaceKinds().size()) - 1) << "every surface but the plane has maps";
  for (const std::string& file : v.files) {
    SCOPED_TRACE(file);
    const auto it = v.reports.find(file);
    ASSERT_NE(it, v.reports.end()) << "no report";
    const nlohmann::json& r = it->second;
    ASSERT_FALSE(r.contains("error")) << r["error"];
    EXPECT_EQ(r["errors"], 0) << r["messages"].dump(1);
    EXPECT_EQ(r["warnings"], 0) << r["messages"].dump(1);
    // What remains are infos: MSFT_lod is unknown to the validator, the LOD nodes no scene
    // holds, and textures whose sides are not powers of two (the atlases are as small as
    // their charts allow: glTF 2.0, WebGL 2 and every engine take them; the validator's
    // hint is for WebGL 1, for which gltfpack -tp resizes them).
    for (const nlohmann::json& m : r["messages"])
      EXPECT_TRUE(m["code"] == "UNSUPPORTED_EXTENSION" || m["code"] == "UNUSED_OBJECT" ||
                  m["code"] == "IMAGE_NPOT_DIMENSIONS")
          << m.dump();
  }
}

// The KTX2 files read by three.js's own parser (ktx-parse, what KTX2Loader uses):
// R8G8B8A8 (sRGB for the base colour only), no supercompression, every level to 1 x 1,
// each level's bytes as its size needs, and the writer named.
TEST(GltfValidator, Ktx2FilesParseInThreeJs) {
  const Validated& v = validated();
  if (!haveValidator())
    GTEST_SKIP() << "no npm test tools in " << APLOD_JS_DIR << " (scripts/setup.sh test installs them)";
  ASSERT_GE(v.ktx2_files.size(), 3u * v.anisotropic);
  for (const std::string& file : v.ktx2_files) {
    SCOPED_TRACE(file);
    const auto it = v.ktx2_reports.find(file);
    ASSERT_NE(it, v.ktx2_reports.end()) << "no report";
    const nlohmann::json& r = it->second;
    ASSERT_FALSE(r.contains("error")) << r["error"];
    const bool srgb = file.find("_base_color.ktx2") != std::string::npos;
    EXPECT_EQ(r["vkFormat"], srgb ? 43 : 37);
    EXPECT_EQ(r["transfer"], srgb ? 2 : 1);
    EXPECT_EQ(r["supercompression"], 0);
    EXPECT_EQ(r["samples"], 4);
    EXPECT_EQ(r["writer"], "aplod test");
    const int w = r["width"], h = r["height"];
    const std::vector<size_t> levels = r["levels"];
    ASSERT_EQ(levels.size(), static_cast<size_t>(std::floor(std::log2(std::max(w, h)))) + 1);
    for (size_t l = 0; l < levels.size(); ++l)
      EXPECT_EQ(levels[l], 4u * std::max(1, w >> l) * std::max(1, h >> l)) << "level " << l;
    EXPECT_EQ(r["last"][3], 255);  // the smallest level's alpha: where the index says
  }
}

}  // namespace
}  // namespace aplod
