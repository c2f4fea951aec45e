// Building test assets: a mesh (generated or given) through the default chain and bake.
#pragma once

#include <functional>
#include <optional>
#include <string>

#include <gtest/gtest.h>

#include "bake/bake_asset.h"
#include "gen/surfaces.h"
#include "mesh/mesh_io.h"
#include "pipeline/build.h"
#include "tests/embree_support.h"
#include "tests/test_support.h"

namespace aplod::test {

struct AssetSpec {
  float roughness = 0.3f;
  size_t min_triangles = 500;
  int max_atlas = 4096;  // the largest atlas side
  BakeOptions bake;
  std::function<void(const std::string&)> log;  // the bake's console lines
};

// Writes `mesh` as dir/mesh.ply and builds dir/mesh.aplod from it; the manifest, or none
// (with a test failure) when the build fails.
inline std::optional<AssetManifest> buildMeshAsset(const TempDir& dir, const Mesh& mesh, const AssetSpec& spec = {}) {
  EXPECT_TRUE(writePly(mesh, dir.file("mesh.ply")));
  BuildOptions o;
  o.mesh = dir.file("mesh.ply");
  o.output = dir.file("mesh.aplod");
  o.force = true;
  o.load.material.roughness = spec.roughness;
  o.lod.min_triangles = spec.min_triangles;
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

}  // namespace aplod::test
