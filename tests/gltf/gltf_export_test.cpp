// The glTF export: the vertex split and tangent frame, the textures decoded as an engine
// decodes them (three.js's interpolated frame, glTF's normal-texture encoding) against the
// moments they came from, the gutter fill, and whole GLBs read back by an independent
// reader (tests/gltf/glb_reader.h): MSFT_lod, the accessors, the images, the errors.
#include "gltf/gltf_export.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <numbers>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include "bake/fine_surface.h"
#include "gen/surfaces.h"
#include "gltf/glb_writer.h"
#include "gltf/gltf_mesh.h"
#include "gltf/gltf_textures.h"
#include "mesh/mesh_io.h"
#include "pipeline/build.h"
#include "tests/asset_support.h"
#include "tests/gltf/glb_reader.h"
#include "tests/gltf/gltf_support.h"
#include "util/image_io.h"

namespace aplod {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;

// A unit square in z = 0 from two triangles, its corner UVs from `uv_of` (x, y) -> uv.
Mesh square(const std::function<glm::vec2(glm::vec2)>& uv_of, std::vector<glm::vec3> normals = {}) {
  Mesh m;
  m.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  m.triangles = {{0, 1, 2}, {0, 2, 3}};
  for (const glm::uvec3& t : m.triangles)
    for (int k = 0; k < 3; ++k) m.corner_uvs.push_back(uv_of(glm::vec2(m.positions[t[k]])));
  m.normals = normals.empty() ? std::vector<glm::vec3>(4, glm::vec3(0, 0, 1)) : normals;
  return m;
}

TEST(GltfMesh, TangentFollowsUAndHandednessFollowsV) {
  const GltfMesh plain = toGltfMesh(square([](glm::vec2 p) { return p; }));
  ASSERT_EQ(plain.positions.size(), 4u);  // one chart: no split
  for (const glm::vec4& t : plain.tangents) {
    EXPECT_NEAR(glm::length(glm::vec3(t) - glm::vec3(1, 0, 0)), 0, 1e-6);
    EXPECT_EQ(t.w, 1.0f);  // cross(+z, +x) = +y = dP/dv
  }
  // glTF's UVs start at the top left: v flipped.
  EXPECT_EQ(plain.uvs[0], glm::vec2(0, 1));
  const GltfMesh mirrored = toGltfMesh(square([](glm::vec2 p) { return glm::vec2(1 - p.x, p.y); }));
  for (const glm::vec4& t : mirrored.tangents) {
    EXPECT_NEAR(glm::length(glm::vec3(t) - glm::vec3(-1, 0, 0)), 0, 1e-6);
    EXPECT_EQ(t.w, -1.0f);  // cross(+z, -x) = -y, against dP/dv = +y
  }
}

TEST(GltfMesh, VerticesSplitWhereCornersDisagree) {
  // The square's two triangles in two charts: the diagonal's ends get two UVs each.
  Mesh m = square([](glm::vec2 p) { return p; });
  for (int k = 3; k < 6; ++k) m.corner_uvs[k] = 0.5f * m.corner_uvs[k] + glm::vec2(0.5f, 0);
  const GltfMesh g = toGltfMesh(m);
  EXPECT_EQ(g.positions.size(), 6u);
  EXPECT_EQ(g.indices.size(), 6u);
  for (size_t i = 0; i < g.indices.size(); ++i) {
    const uint32_t v = g.indices[i];
    EXPECT_EQ(g.positions[v], m.positions[m.triangles[i / 3][i % 3]]);
    EXPECT_EQ(g.uvs[v], glm::vec2(m.corner_uvs[i].x, 1 - m.corner_uvs[i].y));
  }
  // Without UVs: one vertex per mesh vertex, no tangents.
  Mesh bare = m;
  bare.corner_uvs.clear();
  const GltfMesh b = toGltfMesh(bare);
  EXPECT_EQ(b.positions.size(), 4u);
  EXPECT_TRUE(b.tangents.empty() && b.uvs.empty());
}

// What an engine shows at texel (x, y): the vertex attributes interpolated at the texel's
// centre (found here by its own barycentric search over the glTF triangles), the
// bitangent cross(n, t) w per vertex, and n = normalize(T x + B y + N z) with the texel's
// bytes decoded as 2 b / 255 - 1.
glm::dvec3 engineNormal(const GltfMesh& g, const GltfImage& normal, int x, int y) {
  const glm::dvec2 c((x + 0.5) / normal.width, (y + 0.5) / normal.height);
  for (size_t f = 0; f < g.indices.size() / 3; ++f) {
    const glm::dvec2 p0 = g.uvs[g.indices[3 * f]], p1 = g.uvs[g.indices[3 * f + 1]], p2 = g.uvs[g.indices[3 * f + 2]];
    const double det = (p1.x - p0.x) * (p2.y - p0.y) - (p2.x - p0.x) * (p1.y - p0.y);
    const double b1 = ((c.x - p0.x) * (p2.y - p0.y) - (p2.x - p0.x) * (c.y - p0.y)) / det;
    const double b2 = ((p1.x - p0.x) * (c.y - p0.y) - (c.x - p0.x) * (p1.y - p0.y)) / det;
    const double b[3] = {1 - b1 - b2, b1, b2};
    if (b[0] < 0 || b[1] < 0 || b[2] < 0) continue;
    glm::dvec3 n(0.0), t(0.0), bt(0.0);
    for (int k = 0; k < 3; ++k) {
      const uint32_t v = g.indices[3 * f + k];
      n += b[k] * glm::dvec3(g.normals[v]);
      t += b[k] * glm::dvec3(g.tangents[v]);
      bt += b[k] * glm::cross(glm::dvec3(g.normals[v]), glm::dvec3(g.tangents[v])) * double(g.tangents[v].w);
    }
    const unsigned char* px = normal.texel(x, y);
    const glm::dvec3 local(2.0 * px[0] / 255 - 1, 2.0 * px[1] / 255 - 1, 2.0 * px[2] / 255 - 1);
    return glm::normalize(local.x * glm::normalize(t) + local.y * glm::normalize(bt) + local.z * glm::normalize(n));
  }
  ADD_FAILURE() << "texel " << x << ", " << y << " is outside every triangle";
  return glm::dvec3(0.0);
}

// The mean normal comes back from the normal texture in the engine's frame, whatever the
// chart's rotation or mirroring and however the vertex normals lean; the roughness is the
// fit's; the base colour is E[k] in sRGB.
TEST(GltfTextures, AnEngineDecodesTheMeanNormalAndTheWidenedRoughness) {
  const glm::dvec3 n0 = glm::normalize(glm::dvec3(0.35, -0.2, 1)), axis = glm::normalize(glm::cross(n0, {0, 1, 0}));
  const double theta = 0.25;
  const LodMaps maps = test::constantMaps(16, test::twoNormalMoments(n0, axis, theta, {0.2, 0.5, 0.05}));
  Material material;
  material.roughness = 0.4f;
  const std::vector<glm::vec3> leaning = {glm::normalize(glm::vec3(0.2f, 0, 1)), glm::normalize(glm::vec3(0, 0.3f, 1)),
                                          glm::normalize(glm::vec3(-0.1f, -0.2f, 1)), glm::vec3(0, 0, 1)};
  const double c = std::cos(0.5), s = std::sin(0.5);
  const std::vector<std::function<glm::vec2(glm::vec2)>> charts = {
      [](glm::vec2 p) { return p; },
      [c, s](glm::vec2 p) {  // rotated by 0.5 rad about the centre, shrunk to stay inside
        const glm::vec2 q = p - 0.5f;
        return glm::vec2(0.5 + 0.7 * (c * q.x - s * q.y), 0.5 + 0.7 * (s * q.x + c * q.y));
      },
      [](glm::vec2 p) { return glm::vec2(1 - p.x, p.y); },  // mirrored
  };
  for (size_t k = 0; k < charts.size(); ++k) {
    SCOPED_TRACE("chart " + std::to_string(k));
    const Mesh lod = square(charts[k], leaning);
    const GltfMesh g = toGltfMesh(lod);
    const GltfLodTextures t = bakeGltfTextures(lod, g, maps, material);
    ASSERT_FALSE(t.normal.empty() || t.orm.empty() || t.base_color.empty());
    EXPECT_FALSE(t.occlusion);
    // V3's lobe: slope variance tan^2 theta along `axis` (E[n] = cos theta n0: the spread over r^2),
    // alpha_eff^2 = alpha^2 I + 2 Sigma_s, and the default fit's geometric mean of its eigenvalues.
    const double alpha2 = std::pow(0.4, 4),
                 expected_alpha2 = std::sqrt((alpha2 + 2 * std::pow(std::tan(theta), 2)) * alpha2);
    const double expected_roughness = std::pow(expected_alpha2, 0.25);
    int checked = 0;
    for (int y = 0; y < 16; ++y)
      for (int x = 0; x < 16; ++x) {
        // Texels whose centre lies inside the chart (the others are the gutter's fill).
        const glm::dvec2 c2((x + 0.5) / 16, (y + 0.5) / 16);
        bool inside = false;
        for (size_t f = 0; f < 2 && !inside; ++f) {
          const glm::dvec2 p0 = g.uvs[g.indices[3 * f]], p1 = g.uvs[g.indices[3 * f + 1]],
                           p2 = g.uvs[g.indices[3 * f + 2]];
          auto side = [](glm::dvec2 a, glm::dvec2 b, glm::dvec2 p) {
            return (b.x - a.x) * (p.y - a.y) - (b.y - a.y) * (p.x - a.x);
          };
          const double s0 = side(p0, p1, c2), s1 = side(p1, p2, c2), s2 = side(p2, p0, c2);
          inside = (s0 >= 0 && s1 >= 0 && s2 >= 0) || (s0 <= 0 && s1 <= 0 && s2 <= 0);
        }
        if (!inside) continue;
        ++checked;
        // 8 bits per component: each is off by at most 1/255, about 0.45 degrees; 1 degree allowed.
        const glm::dvec3 shown = engineNormal(g, t.normal, x, y);
        EXPECT_LT(std::acos(std::min(1.0, glm::dot(shown, n0))), 1.0 * std::numbers::pi / 180) << x << ", " << y;
        // Roughness in 8 bits: within 1/255.
        EXPECT_NEAR(t.orm.texel(x, y)[1] / 255.0, expected_roughness, 0.6 / 255) << x << ", " << y;
        EXPECT_EQ(t.orm.texel(x, y)[0], 255);  // no horizon map: no occlusion
        EXPECT_EQ(t.base_color.texel(x, y)[1], std::lround(srgbEncode(0.5f) * 255));
      }
    EXPECT_GT(checked, 60);
  }
}

TEST(GltfTextures, PushPullFillsEveryHoleFromTheNearestTexels) {
  const int w = 8, h = 8;
  std::vector<float> values(w * h, 0.0f), weight(w * h, 0.0f);
  values[2 * w + 2] = 1, weight[2 * w + 2] = 1;
  values[5 * w + 6] = 3, weight[5 * w + 6] = 0.5f;
  pushPullFill(w, h, 1, values, weight);
  EXPECT_EQ(values[2 * w + 2], 1.0f);  // given texels stay
  EXPECT_EQ(values[5 * w + 6], 3.0f);
  EXPECT_EQ(values[3 * w + 3], 1.0f);  // same 2 x 2 block as (2, 2)
  EXPECT_EQ(values[4 * w + 7], 3.0f);  // same 2 x 2 block as (6, 5)
  for (float v : values) EXPECT_TRUE(v >= 1.0f && v <= 3.0f) << v;
  // The top: the weighted mean (1 + 0.5 * 3) / 1.5 reaches the far corner.
  EXPECT_NEAR(values[7 * w + 0], (1 + 0.5 * 3) / 1.5, 1e-6);
}

TEST(GltfExport, ScreenCoverageIsTheProjectedDiskOverTheFrame) {
  EXPECT_NEAR(screenCoverage(std::sqrt(4.0 * 1920 * 1080 / std::numbers::pi), 1920, 1080), 1.0, 1e-12);
  EXPECT_NEAR(screenCoverage(100, 1000, 1000), std::numbers::pi * 2500 / 1e6, 1e-15);
}

// One asset shared by the export tests: the bumpy sphere down to 100 triangles.
struct Exported {
  test::TempDir dir;
  Asset asset;
  GltfExportSummary summary;
  test::Glb glb;
};
const Exported& exported() {
  static const std::unique_ptr<Exported> shared = [] {
    auto e = std::make_unique<Exported>();
    test::AssetSpec spec;
    spec.min_triangles = 100;
    EXPECT_TRUE(test::buildSurfaceAsset(e->dir, SurfaceKind::BumpySphere, 24, spec));
    auto asset = readAsset(e->dir.file("mesh.aplod"));
    EXPECT_TRUE(asset) << (asset ? "" : asset.error().message);
    if (asset) e->asset = std::move(asset.value());
    GltfExportOptions o;
    o.output = e->dir.file("sphere.glb");
    o.split = true;
    o.generator = "aplod test";
    auto summary = exportGltf(e->asset, o);
    EXPECT_TRUE(summary) << (summary ? "" : summary.error().message);
    if (summary) e->summary = summary.value();
    e->glb = test::parseGlb(test::readAll(o.output));
    return e;
  }();
  return *shared;
}

TEST(GltfExport, OneGlbWithEveryLodBehindMsftLod) {
  const Exported& e = exported();
  ASSERT_TRUE(e.glb.error.empty()) << e.glb.error;
  const size_t levels = e.asset.manifest.lods.size();
  ASSERT_GE(levels, 3u);
  test::expectValidMsftLod(e.glb, levels);
  const nlohmann::json& root = e.glb.json["nodes"][0];
  const std::vector<double> coverage = root["extras"]["MSFT_screencoverage"];
  for (size_t i = 0; i + 1 < levels; ++i) {
    EXPECT_DOUBLE_EQ(coverage[i], screenCoverage(e.asset.manifest.lods[i + 1].switch_size_px, 1920, 1080));
    if (i > 0) {
      EXPECT_LT(coverage[i], coverage[i - 1]);  // no exact coarse level here: every level is drawn somewhere
    }
  }
  for (size_t i = 0; i < levels; ++i) {
    const nlohmann::json& node = e.glb.json["nodes"][i];
    EXPECT_EQ(node["extras"]["triangles"], e.asset.manifest.lods[i].triangles);
    EXPECT_DOUBLE_EQ(node["extras"]["hausdorff"].get<double>(), e.asset.manifest.lods[i].hausdorff);
    EXPECT_DOUBLE_EQ(node["extras"]["switch_size_px"].get<double>(), e.asset.manifest.lods[i].switch_size_px);
  }
  EXPECT_EQ(e.summary.files.size(), levels + 1);
}

// Every primitive: POSITION bounds as stored, +Y up (aplod's +z), unit normals, unit
// tangents orthogonal to them with w = +-1, indices in range, and triangles as many as the LOD's.
TEST(GltfExport, AccessorsAreWhatGltfRequires) {
  const Exported& e = exported();
  ASSERT_TRUE(e.glb.error.empty()) << e.glb.error;
  for (size_t i = 0; i < e.asset.meshes.size(); ++i) {
    SCOPED_TRACE("LOD " + std::to_string(i));
    const nlohmann::json& prim = e.glb.json["meshes"][i]["primitives"][0];
    const nlohmann::json& attributes = prim["attributes"];
    const int pos = attributes["POSITION"];
    const std::vector<double> p = test::accessorValues(e.glb, pos);
    const size_t count = p.size() / 3;
    std::vector<double> lo(3, 1e30), hi(3, -1e30);
    for (size_t v = 0; v < count; ++v)
      for (int c = 0; c < 3; ++c) lo[c] = std::min(lo[c], p[3 * v + c]), hi[c] = std::max(hi[c], p[3 * v + c]);
    EXPECT_EQ(e.glb.json["accessors"][pos]["min"].get<std::vector<double>>(), lo);
    EXPECT_EQ(e.glb.json["accessors"][pos]["max"].get<std::vector<double>>(), hi);
    const Bounds b = computeBounds(e.asset.meshes[i].positions);
    EXPECT_FLOAT_EQ(static_cast<float>(hi[1]), b.max.z);  // up is +Y
    EXPECT_FLOAT_EQ(static_cast<float>(hi[2]), -b.min.y);
    const std::vector<double> n = test::accessorValues(e.glb, attributes["NORMAL"]);
    for (size_t v = 0; v < count; ++v)
      EXPECT_NEAR(std::hypot(n[3 * v], n[3 * v + 1], n[3 * v + 2]), 1, 1e-5) << v;  // float normals
    if (attributes.contains("TANGENT")) {
      const std::vector<double> t = test::accessorValues(e.glb, attributes["TANGENT"]);
      for (size_t v = 0; v < count; ++v) {
        EXPECT_NEAR(std::hypot(t[4 * v], t[4 * v + 1], t[4 * v + 2]), 1, 1e-5);
        EXPECT_NEAR(t[4 * v] * n[3 * v] + t[4 * v + 1] * n[3 * v + 1] + t[4 * v + 2] * n[3 * v + 2], 0, 1e-5);
        EXPECT_TRUE(t[4 * v + 3] == 1 || t[4 * v + 3] == -1);
      }
    }
    const std::vector<double> idx = test::accessorValues(e.glb, prim["indices"]);
    EXPECT_EQ(idx.size(), 3 * e.asset.meshes[i].triangleCount());
    for (double x : idx) EXPECT_LT(x, count);
    EXPECT_EQ(e.glb.json["accessors"][prim["indices"].get<int>()]["componentType"], count < 65535 ? 5123 : 5125);
  }
}

// The textures' MIP level: half the LOD's use range in MIP levels, rounded down, at most 1;
// the last level takes the span of the one before.
TEST(GltfExport, TextureLevelSitsAtTheMiddleOfTheUseRange) {
  AssetManifest m;
  auto lodAt = [](double switch_size) {
    AssetLod l;
    l.switch_size_px = switch_size;
    return l;
  };
  for (double s : {1e9, 465.0, 133.0, 28.0}) m.lods.push_back(lodAt(s));
  EXPECT_EQ(autoTextureLevel(m, 0), 0);  // the full mesh has no maps
  EXPECT_EQ(autoTextureLevel(m, 1), 0);  // 465 / 133 = 3.5: 0.9 levels to the middle
  EXPECT_EQ(autoTextureLevel(m, 2), 1);  // 133 / 28 = 4.75: 1.1 levels
  EXPECT_EQ(autoTextureLevel(m, 3), 1);  // the last: 4.75 again
  // Exact levels (switch size 1e9) share a size: no range; the first inexact one caps the level at 1.
  AssetManifest exact;
  for (double s : {1e9, 1e9, 1e9, 728.0}) exact.lods.push_back(lodAt(s));
  EXPECT_EQ(autoTextureLevel(exact, 1), 0);
  EXPECT_EQ(autoTextureLevel(exact, 2), 1);
  EXPECT_EQ(autoTextureLevel(exact, 3), 1);
}

// Coarse LODs: normal, roughness and base colour textures at their atlas's size (halved at
// level 1), PNG in
// bufferViews (no URIs, no data URIs), on one trilinear, clamped sampler.
TEST(GltfExport, CoarseLodsCarryTheirTexturesInTheFile) {
  const Exported& e = exported();
  ASSERT_TRUE(e.glb.error.empty()) << e.glb.error;
  for (const nlohmann::json& image : e.glb.json["images"]) {
    EXPECT_FALSE(image.contains("uri"));
    EXPECT_EQ(image["mimeType"], "image/png");
  }
  for (size_t i = 1; i < e.asset.meshes.size(); ++i) {
    SCOPED_TRACE("LOD " + std::to_string(i));
    const nlohmann::json& material = e.glb.json["materials"][i];
    ASSERT_TRUE(material.contains("normalTexture"));
    const int normal = material["normalTexture"]["index"];
    const int orm = material["pbrMetallicRoughness"]["metallicRoughnessTexture"]["index"];
    for (const int texture : {normal, orm}) {
      auto png = decodePng(test::imageBytes(e.glb, texture));
      ASSERT_TRUE(png) << png.error().message;
      const int level = autoTextureLevel(e.asset.manifest, static_cast<int>(i));
      EXPECT_EQ(png.value().width, e.asset.manifest.lods[i].atlas->width >> level);
      EXPECT_EQ(png.value().height, e.asset.manifest.lods[i].atlas->height >> level);
      EXPECT_EQ(png.value().channels, 3);
    }
    EXPECT_TRUE(e.glb.json["meshes"][i]["primitives"][0]["attributes"].contains("TANGENT"));
  }
  EXPECT_EQ(e.glb.json["samplers"].size(), 1u);
  EXPECT_EQ(e.glb.json["samplers"][0]["minFilter"], kGlLinearMipmapLinear);
}

TEST(GltfExport, SplitWritesOneGlbPerLodNamedAsEnginesGroupThem) {
  const Exported& e = exported();
  for (size_t i = 0; i < e.asset.meshes.size(); ++i) {
    const std::string path = e.dir.file("sphere_LOD" + std::to_string(i) + ".glb");
    ASSERT_TRUE(fs::exists(path)) << path;
    const test::Glb g = test::parseGlb(test::readAll(path));
    ASSERT_TRUE(g.error.empty()) << g.error;
    EXPECT_EQ(g.json["nodes"].size(), 1u);
    EXPECT_FALSE(g.json["nodes"][0].contains("extensions"));
    EXPECT_EQ(g.json["nodes"][0]["extras"]["lod"], i);
  }
}

// --ktx2: every coarse LOD's textures as KTX2 (R8G8B8A8, UNORM but the sRGB base colour)
// beside the GLB, every MIP level to 1 x 1, level 0 the GLB's PNG texel for texel, and the
// levels below made from the moments: the roughness grows level by level as the pooled
// normals spread, where 2 x 2 averages would keep its mean.
TEST(GltfExport, Ktx2FilesHoldEveryLevelFromTheMoments) {
  const Exported& e = exported();
  test::TempDir dir;
  GltfExportOptions o;
  o.output = dir.file("k.glb");
  o.generator = "aplod test";
  o.textures.ktx2 = true;
  o.textures.anisotropy = AnisotropyChoice::On;
  auto summary = exportGltf(e.asset, o);
  ASSERT_TRUE(summary) << summary.error().message;
  const test::Glb glb = test::parseGlb(test::readAll(o.output));
  for (size_t i = 1; i < e.asset.meshes.size(); ++i) {
    SCOPED_TRACE("LOD " + std::to_string(i));
    const nlohmann::json& material = glb.json["materials"][i];
    const std::pair<std::string, int> textures[] = {
        {"normal", material["normalTexture"]["index"]},
        {"occlusion_roughness_metallic", material["pbrMetallicRoughness"]["metallicRoughnessTexture"]["index"]},
        {"anisotropy", material["extensions"]["KHR_materials_anisotropy"]["anisotropyTexture"]["index"]}};
    std::vector<double> mean_roughness;
    for (const auto& [name, texture] : textures) {
      const std::string path = dir.file("k_LOD" + std::to_string(i) + "_" + name + ".ktx2");
      ASSERT_TRUE(fs::exists(path)) << path;
      EXPECT_THAT(summary.value().files, ::testing::Contains(path));
      const test::Ktx2 k = test::parseKtx2(test::readAll(path));
      ASSERT_TRUE(k.error.empty()) << k.error;
      EXPECT_EQ(k.vk_format, 37u);  // VK_FORMAT_R8G8B8A8_UNORM
      EXPECT_EQ(k.transfer, 1u);    // KHR_DF_TRANSFER_LINEAR
      EXPECT_EQ(k.supercompression, 0u);
      auto png = decodePng(test::imageBytes(glb, texture));
      ASSERT_TRUE(png);
      ASSERT_EQ(k.width, static_cast<uint32_t>(png.value().width));
      ASSERT_EQ(k.height, static_cast<uint32_t>(png.value().height));
      EXPECT_EQ(k.levels, static_cast<uint32_t>(std::floor(std::log2(std::max(k.width, k.height)))) + 1);
      for (uint32_t l = 0; l < k.levels; ++l)
        ASSERT_EQ(k.level_data[l].size(), 4u * std::max(1u, k.width >> l) * std::max(1u, k.height >> l));
      size_t mismatched = 0;
      for (size_t p = 0; p < size_t(k.width) * k.height; ++p) {
        for (int c = 0; c < 3; ++c)
          mismatched += static_cast<unsigned char>(k.level_data[0][4 * p + c]) != png.value().pixels[3 * p + c];
        mismatched += static_cast<unsigned char>(k.level_data[0][4 * p + 3]) != 255;
      }
      EXPECT_EQ(mismatched, 0u) << name << ": level 0 is not the GLB's texture";
      if (name != "occlusion_roughness_metallic") continue;
      for (uint32_t l = 0; l < std::min(k.levels, 4u); ++l) {
        double sum = 0;
        const size_t texels = k.level_data[l].size() / 4;
        for (size_t p = 0; p < texels; ++p) sum += static_cast<unsigned char>(k.level_data[l][4 * p + 1]);
        mean_roughness.push_back(sum / texels);
      }
    }
    ASSERT_GE(mean_roughness.size(), 3u);
    // The gutters' push-pull fill is part of each mean, so each level is held to the first.
    for (size_t l = 1; l < mean_roughness.size(); ++l) EXPECT_GT(mean_roughness[l], mean_roughness[0]) << "level " << l;
  }
}

// --anisotropy: `on` gives every coarse LOD's material KHR_materials_anisotropy with a
// texture whose direction has R >= 128 everywhere (no average of texels cancels), `off`
// none; `auto` measures (the node's extras.lobe_error) and leaves it off on the bumpy
// sphere, whose normal map tilts the normal away from the vertex frame.
TEST(GltfExport, AnisotropyOnlyWhereChosen) {
  const Exported& e = exported();
  for (const AnisotropyChoice choice : {AnisotropyChoice::On, AnisotropyChoice::Off, AnisotropyChoice::Auto}) {
    SCOPED_TRACE(static_cast<int>(choice));
    test::TempDir dir;
    GltfExportOptions o;
    o.output = dir.file("a.glb");
    o.generator = "aplod test";
    o.textures.anisotropy = choice;
    auto summary = exportGltf(e.asset, o);
    ASSERT_TRUE(summary) << summary.error().message;
    const test::Glb glb = test::parseGlb(test::readAll(o.output));
    const std::vector<std::string> used = glb.json["extensionsUsed"];
    const bool listed = std::find(used.begin(), used.end(), "KHR_materials_anisotropy") != used.end();
    EXPECT_EQ(listed, choice == AnisotropyChoice::On);
    for (size_t i = 1; i < e.asset.meshes.size(); ++i) {
      const nlohmann::json& material = glb.json["materials"][i];
      const bool has = material.contains("extensions") && material["extensions"].contains("KHR_materials_anisotropy");
      EXPECT_EQ(has, choice == AnisotropyChoice::On) << "LOD " << i;
      EXPECT_EQ(summary.value().levels[i].anisotropy, has);
      const nlohmann::json& extras = glb.json["nodes"][i]["extras"];
      EXPECT_EQ(extras.contains("lobe_error"), choice == AnisotropyChoice::Auto);
      if (choice == AnisotropyChoice::Auto) {
        EXPECT_GT(extras["lobe_error"]["anisotropic"].get<double>(), extras["lobe_error"]["isotropic"].get<double>());
      }
      if (!has) continue;
      const nlohmann::json& a = material["extensions"]["KHR_materials_anisotropy"];
      EXPECT_EQ(a["anisotropyStrength"], 1.0);
      EXPECT_TRUE(std::isfinite(a["anisotropyRotation"].get<double>()));
      auto png = decodePng(test::imageBytes(glb, a["anisotropyTexture"]["index"]));
      ASSERT_TRUE(png);
      unsigned char lowest = 255;
      for (size_t p = 0; p < png.value().pixels.size(); p += 3) lowest = std::min(lowest, png.value().pixels[p]);
      EXPECT_GE(lowest, 128);
    }
  }
}

// Errors name the file and leave nothing behind.
// The export reads back as input (mesh/io/read_gltf.cpp): the combined GLB gives its finest
// level, the full mesh, in place (the export's +Y up turned back to aplod's +Z), with its
// normals; and each per-LOD GLB gives that LOD with its atlas UVs and its normal texture
// as a normal map. Positions
// agree to float rounding (the GLB stores floats, as the asset does).
TEST(GltfExport, TheGlbReadsBackAsInput) {
  const Exported& e = exported();
  LoadReport report;
  auto full = loadMesh(e.summary.files[0], {}, &report);
  ASSERT_TRUE(full) << full.error().message;
  EXPECT_EQ(report.format, "glTF binary");
  const Mesh& lod0 = e.asset.meshes[0];
  ASSERT_EQ(full.value().triangleCount(), lod0.triangleCount());
  ASSERT_TRUE(full.value().hasNormals());
  // The same triangles: compare the sorted corner positions of both.
  auto corners = [](const Mesh& m) {
    std::vector<std::array<float, 3>> out;
    for (const glm::uvec3& t : m.triangles)
      for (int k = 0; k < 3; ++k) out.push_back({m.positions[t[k]].x, m.positions[t[k]].y, m.positions[t[k]].z});
    std::sort(out.begin(), out.end());
    return out;
  };
  const auto a = corners(full.value()), b = corners(lod0);
  ASSERT_EQ(a.size(), b.size());
  double worst = 0;
  for (size_t i = 0; i < a.size(); ++i)
    for (int k = 0; k < 3; ++k) worst = std::max(worst, double(std::abs(a[i][k] - b[i][k])));
  EXPECT_LT(worst, 1e-6);
  bool msft_lod_said = false;
  for (const std::string& w : report.warnings) msft_lod_said = msft_lod_said || w.find("MSFT_lod") != std::string::npos;
  EXPECT_TRUE(msft_lod_said);
  // LOD 1 alone, from its own GLB: its triangles, its UVs, its normal texture named.
  ASSERT_GE(e.summary.files.size(), 3u);
  LoadReport lod1_report;
  auto lod1 = loadMesh(e.summary.files[2], {}, &lod1_report);
  ASSERT_TRUE(lod1) << lod1.error().message;
  EXPECT_EQ(lod1.value().triangleCount(), e.asset.meshes[1].triangleCount());
  EXPECT_TRUE(lod1.value().hasUvs());
  ASSERT_TRUE(lod1.value().normal_map) << "the LOD's normal texture reads back as a normal map";
  EXPECT_EQ(lod1.value().normal_map.texture->width, e.asset.manifest.lods[1].atlas->width);
  for (const std::string& w : lod1_report.warnings) EXPECT_THAT(w, Not(HasSubstr("normal"))) << w;
}

// Exports `asset` to `path` (options `e`, its output and generator set here) and parses it;
// the Glb's error says what failed.
test::Glb exportAndParse(const Asset& asset, const std::string& path, GltfExportOptions& e) {
  e.output = path;
  e.generator = "aplod test";
  if (auto ok = exportGltf(asset, e); !ok) {
    test::Glb failed;
    failed.error = ok.error().message;
    return failed;
  }
  return test::parseGlb(test::readAll(path));
}

// The material map in the export: a coarse LOD of two materials (a rough metal and a
// glossy paint) writes each texel's metalness E[m] in the metallic-roughness texture's B
// with metallicFactor 1, and its roughness from E[alpha^2] in G: the metal's half is
// metal and rougher, the paint's half neither.
TEST(GltfExport, TheMaterialMapGivesEachTexelItsMetalnessAndRoughness) {
  test::TempDir dir;
  const auto asset = test::buildFileAsset(dir, test::writeTwoMaterialSurface(dir, SurfaceKind::BumpySphere, 32), 200);
  ASSERT_TRUE(asset);
  ASSERT_GE(asset->meshes.size(), 2u);
  GltfExportOptions e;
  const test::Glb glb = exportAndParse(*asset, dir.file("two.glb"), e);
  ASSERT_TRUE(glb.error.empty()) << glb.error;
  // The combined GLB: LOD 0's two materials, then LOD 1's one.
  const nlohmann::json& lod1 = glb.json["materials"][2]["pbrMetallicRoughness"];
  EXPECT_EQ(lod1["metallicFactor"].get<double>(), 1.0);
  auto png = decodePng(test::imageBytes(glb, lod1["metallicRoughnessTexture"]["index"]));
  ASSERT_TRUE(png);
  int metal = 0, dielectric = 0, rough_metal = 0, rough_paint = 0;
  for (size_t p = 0; p < png.value().pixels.size(); p += 3) {
    const int r = png.value().pixels[p + 1], m = png.value().pixels[p + 2];
    if (m > 240) ++metal, rough_metal += r;
    if (m < 15) ++dielectric, rough_paint += r;
  }
  ASSERT_GT(metal, 50);
  ASSERT_GT(dielectric, 50);
  // Pr 0.7 against 0.2, both widened by the bumps: the metal's texels are the rougher.
  EXPECT_GT(rough_metal / metal, rough_paint / dielectric + 40);
}

// The full mesh's input normal map travels into LOD 0's GLB as its normalTexture (the
// same 8-bit texels, its scale) with TANGENT, and its roughness texture as the
// metallicRoughnessTexture; it reads back as the same normal map: the fine shading normal
// agrees at every corner to the 8-bit texels' rounding.
TEST(GltfExport, TheFullMeshKeepsItsNormalMap) {
  test::TempDir dir;
  const auto asset = test::buildFileAsset(dir, test::writeNormalMappedGrid(dir, true), 1000000);  // LOD 0 alone
  ASSERT_TRUE(asset);
  GltfExportOptions e;
  const test::Glb glb = exportAndParse(*asset, dir.file("grid.glb"), e);
  ASSERT_TRUE(glb.error.empty()) << glb.error;
  const nlohmann::json& primitive = glb.json["meshes"][0]["primitives"][0];
  EXPECT_TRUE(primitive["attributes"].contains("TANGENT"));
  const nlohmann::json& material = glb.json["materials"][primitive["material"].get<int>()];
  ASSERT_TRUE(material.contains("normalTexture"));
  EXPECT_FLOAT_EQ(material["normalTexture"]["scale"].get<float>(), 0.8f);
  // Its roughness texture: absolute values in G, the factors 1.
  ASSERT_TRUE(material["pbrMetallicRoughness"].contains("metallicRoughnessTexture"));
  EXPECT_EQ(material["pbrMetallicRoughness"]["roughnessFactor"].get<double>(), 1.0);
  LoadReport report;
  auto back = loadMesh(e.output, {}, &report);
  ASSERT_TRUE(back) << back.error().message;
  const Mesh& full = asset->meshes[0];
  ASSERT_TRUE(back.value().normal_map);
  EXPECT_FLOAT_EQ(back.value().normal_map.scale, 0.8f);
  const std::vector<glm::vec3>& got = back.value().normal_map.texture->texels;
  const std::vector<glm::vec3>& want = full.normal_map.texture->texels;
  ASSERT_EQ(got.size(), want.size());
  float texel_worst = 0;
  for (size_t i = 0; i < got.size(); ++i) texel_worst = std::max(texel_worst, glm::length(got[i] - want[i]));
  EXPECT_LT(texel_worst, 1e-6f) << "the same 8-bit codes (decoders differ in the last bit of c / 255)";
  auto a = FineSurface::build(test::embreeDevice(), full);
  auto b = FineSurface::build(test::embreeDevice(), back.value());
  ASSERT_TRUE(a && b);
  // The GLB is +Y up and read back turned to +Z: the same triangles, in the same order.
  ASSERT_EQ(back.value().triangleCount(), full.triangleCount());
  double worst = 0;
  for (uint32_t f = 0; f < full.triangleCount(); f += 7)
    worst = std::max(worst, glm::length(a.value().shadingNormal(f, glm::vec2(0.25f)) -
                                        b.value().shadingNormal(f, glm::vec2(0.25f))));
  EXPECT_LT(worst, 1e-5);  // positions and UVs through float glTF accessors
}

// The full mesh's materials: one primitive each in LOD 0, with its own factors and texture,
// so that the GLB reads back with each face's material.
TEST(GltfExport, TheFullMeshKeepsEachMaterialAsAPrimitive) {
  test::TempDir dir;
  const auto asset =
      test::buildFileAsset(dir, test::writeTwoMaterialSurface(dir, SurfaceKind::Plane, 16), 1000000);  // LOD 0 alone
  ASSERT_TRUE(asset);
  GltfExportOptions e;
  const test::Glb glb = exportAndParse(*asset, dir.file("two.glb"), e);
  ASSERT_TRUE(glb.error.empty()) << glb.error;
  ASSERT_EQ(glb.json["meshes"][0]["primitives"].size(), 2u);
  auto back = loadMesh(e.output);
  ASSERT_TRUE(back) << back.error().message;
  const Mesh& m = back.value();
  const Mesh& full = asset->meshes[0];
  ASSERT_EQ(m.materials.size(), 2u);
  EXPECT_EQ(m.materials[0].name, "metal");
  EXPECT_FLOAT_EQ(m.materials[0].material.roughness, 0.7f);
  EXPECT_FLOAT_EQ(m.materials[0].material.metallic, 1.0f);
  EXPECT_NEAR(m.materials[0].material.base_color.r, 0.9f, 1e-6f);
  EXPECT_FALSE(m.materials[0].texture);
  EXPECT_EQ(m.materials[1].name, "paint");
  EXPECT_FLOAT_EQ(m.materials[1].material.roughness, 0.2f);
  ASSERT_TRUE(m.materials[1].texture);
  EXPECT_EQ(m.materials[1].texture->width, 2);
  // Each face's material by where it lies: x < 0 is the metal.
  ASSERT_EQ(m.triangleCount(), full.triangleCount());
  for (size_t f = 0; f < m.triangleCount(); ++f) {
    const glm::uvec3 t = m.triangles[f];
    const float x = m.positions[t.x].x + m.positions[t.y].x + m.positions[t.z].x;
    EXPECT_EQ(m.face_materials[f], x < 0 ? 0u : 1u) << f;
  }
}

TEST(GltfExport, ErrorsNameTheFileAndWriteNothing) {
  const Exported& e = exported();
  test::TempDir dir;
  GltfExportOptions o;
  o.output = dir.file("missing/out.glb");
  auto r = exportGltf(e.asset, o);
  ASSERT_FALSE(r);
  EXPECT_THAT(r.error().message, HasSubstr("does not exist"));
  // A corrupt map: the asset copied, one map file cut short.
  fs::copy(e.asset.folder, dir.file("copy.aplod"));
  const std::string file = e.asset.manifest.lods[1].maps[0].file;
  const std::string bytes = test::readAll((fs::path(e.asset.folder) / file).string());
  dir.write("copy.aplod/" + file, bytes.substr(0, bytes.size() / 2));
  auto read = readAsset(dir.file("copy.aplod"));
  ASSERT_TRUE(read) << read.error().message;
  const Asset& copy = read.value();
  o.output = dir.file("out.glb");
  r = exportGltf(copy, o);
  ASSERT_FALSE(r);
  EXPECT_THAT(r.error().message, HasSubstr(copy.manifest.lods[1].maps[0].file));
  EXPECT_FALSE(fs::exists(o.output));
  for (const auto& entry : fs::directory_iterator(dir.path()))
    EXPECT_EQ(entry.path().filename(), "copy.aplod") << "left behind: " << entry.path();
}

}  // namespace
}  // namespace aplod
