// Building test assets: a mesh (generated or given) through the default chain and bake.
#pragma once

#include <cmath>
#include <functional>
#include <numbers>
#include <optional>
#include <string>

#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include "asset/asset_folder.h"
#include "bake/bake_asset.h"
#include "gen/surfaces.h"
#include "mesh/mesh_io.h"
#include "pipeline/build.h"
#include "tests/embree_support.h"
#include "tests/test_support.h"
#include "util/file_io.h"
#include "util/image_io.h"
#include "util/sha256.h"

namespace aplod::test {

struct AssetSpec {
  float roughness = 0.3f;
  size_t min_triangles = 500;
  int max_atlas = 4096;  // the largest atlas side
  // The tau these tests' sizes and tolerances were chosen for, not the default (0.25): at it
  // each level is used at twice the size. The CLI's tests build with the default.
  double pixel_error = 0.5;
  BakeOptions bake;
  std::function<void(const std::string&)> log;  // the bake's console lines
};

// Writes `mesh` as dir/mesh.ply and builds dir/mesh.aplod from it; the manifest, or none
// (with a test failure) when the build fails.
// The level's entry of map `kind`, or null where it has none.
// The manifest's record of the asset's files (their sizes and SHA-256) made again after a
// test changed some on purpose, as a build that had written them so would have recorded them.
inline void recordFilesAgain(const std::string& folder) {
  const std::string manifest_path = folder + "/manifest.json";
  auto text = readFileBytes(manifest_path);
  ASSERT_TRUE(text) << text.error().message;
  auto m = manifestFromJson(text.value(), manifest_path);
  ASSERT_TRUE(m) << m.error().message;
  for (auto& [name, record] : m.value().files) {
    auto bytes = readFileBytes(folder + "/" + name);
    ASSERT_TRUE(bytes) << bytes.error().message;
    record = {bytes.value().size(), sha256Hex(bytes.value())};
  }
  ASSERT_TRUE(writeFileAtomic(manifest_path, manifestToJson(m.value())));
}

inline const MapEntry* findMap(const AssetLod& l, MapKind kind) {
  for (const MapEntry& e : l.maps)
    if (e.name == mapName(kind)) return &e;
  return nullptr;
}

inline std::optional<AssetManifest> buildMeshAsset(const TempDir& dir, const Mesh& mesh, const AssetSpec& spec = {}) {
  EXPECT_TRUE(writePly(mesh, dir.file("mesh.ply")));
  BuildOptions o;
  o.mesh = dir.file("mesh.ply");
  o.output = dir.file("mesh.aplod");
  o.force = true;
  o.load.material.roughness = spec.roughness;
  o.lod.min_triangles = spec.min_triangles;
  o.pixel_error = spec.pixel_error;
  o.lod.hausdorff_samples = 20000;
  o.max_atlas = spec.max_atlas;
  o.generator = "aplod test";
  o.device = embreeDevice();
  o.bake = spec.bake;
  o.bake_log = spec.log;
  auto report = buildAsset(o);
  EXPECT_TRUE(report) << (report ? "" : report.error().message);
  if (!report) return std::nullopt;
  return report.value().manifest;
}

inline std::optional<AssetManifest> buildSurfaceAsset(const TempDir& dir, SurfaceKind kind, int resolution,
                                                      const AssetSpec& spec = {}) {
  GenOptions g;
  g.resolution = resolution;
  return buildMeshAsset(dir, generateSurface(kind, g), spec);
}

// Builds dir/asset.aplod from the mesh file at `path` (read +Z up; Hausdorff from 20,000
// samples; the bake on the test device; min_triangles 0 keeps the default chain, a large
// one gives the full mesh alone) and reads it back: none, with a test failure, where the
// build or the read fails.
inline std::optional<Asset> buildFileAsset(const TempDir& dir, const std::string& path, size_t min_triangles = 0) {
  BuildOptions o;
  o.mesh = path;
  o.output = dir.file("asset.aplod");
  o.force = true;  // a test may build it again
  o.load.up = UpAxis::Z;
  if (min_triangles > 0) o.lod.min_triangles = min_triangles;
  o.pixel_error = AssetSpec{}.pixel_error;
  o.lod.hausdorff_samples = 20000;
  o.generator = "aplod test";
  o.device = embreeDevice();
  auto report = buildAsset(o);
  EXPECT_TRUE(report) << (report ? "" : report.error().message);
  if (!report) return std::nullopt;
  auto asset = readAsset(o.output);
  EXPECT_TRUE(asset) << (asset ? "" : asset.error().message);
  if (!asset) return std::nullopt;
  return std::move(asset).value();
}

// A flat 64 x 64 grid on [0, 1]^2 (UVs its x and y) whose MTL names n.png, a 128 x 128
// tangent-space normal map of bumps (slopes up to 0.6, eight periods across) with -bm 0.8,
// and with `roughness_map` r.png, a grey map_Pr rising from 0.1 at u = 0 to 0.9 at u = 1
// (128 x 2): dir/grid.obj, its path.
inline std::string writeNormalMappedGrid(const TempDir& dir, bool roughness_map = false) {
  constexpr int kGrid = 64, kMap = 128;
  std::string obj = "mtllib m.mtl\nusemtl bumps\n";
  for (int j = 0; j <= kGrid; ++j)
    for (int i = 0; i <= kGrid; ++i) {
      const double x = double(i) / kGrid, y = double(j) / kGrid;
      obj += "v " + std::to_string(x) + " " + std::to_string(y) + " 0\nvt " + std::to_string(x) + " " +
             std::to_string(y) + "\n";
    }
  obj += "vn 0 0 1\n";
  auto corner = [](int k) { return std::to_string(k) + "/" + std::to_string(k) + "/1"; };
  for (int j = 0; j < kGrid; ++j)
    for (int i = 0; i < kGrid; ++i) {
      const int v = j * (kGrid + 1) + i + 1;
      obj += "f " + corner(v) + " " + corner(v + 1) + " " + corner(v + kGrid + 2) + "\nf " + corner(v) + " " +
             corner(v + kGrid + 2) + " " + corner(v + kGrid + 1) + "\n";
    }
  std::vector<float> rgb;
  for (int j = 0; j < kMap; ++j)
    for (int i = 0; i < kMap; ++i) {
      const double u = (i + 0.5) / kMap, v = 1 - (j + 0.5) / kMap, k = 2 * std::numbers::pi * 8;
      const glm::dvec3 n = glm::normalize(
          glm::dvec3(-0.6 * std::cos(k * u) * std::sin(k * v), -0.6 * std::sin(k * u) * std::cos(k * v), 1.0));
      for (int c = 0; c < 3; ++c) rgb.push_back(float(0.5 * (n[c] + 1)));
    }
  EXPECT_TRUE(writePng(dir.file("n.png"), kMap, kMap, rgb));
  std::string mtl = "newmtl bumps\nKd 0.5 0.5 0.5\nnorm -bm 0.8 n.png\n";
  if (roughness_map) {
    std::vector<float> grey;
    for (int j = 0; j < 2; ++j)
      for (int i = 0; i < kMap; ++i)
        for (int c = 0; c < 3; ++c) grey.push_back(float(0.1 + 0.8 * (i + 0.5) / kMap));
    EXPECT_TRUE(writePng(dir.file("r.png"), kMap, 2, grey));
    mtl += "map_Pr r.png\n";
  }
  dir.write("m.mtl", mtl);
  return dir.write("grid.obj", obj);
}

}  // namespace aplod::test
