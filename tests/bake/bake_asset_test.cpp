// The bake stage inside `aplod build` (buildAsset with makeBakeStage) on the procedural
// surfaces: which maps each keeps, what the manifest records, and the map files.
#include "bake/bake_asset.h"

#include <numbers>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include "asset/asset_folder.h"
#include "asset/map_file.h"
#include "gen/surfaces.h"
#include "mesh/mesh_io.h"
#include "mesh/texture.h"
#include "prefilter/storage.h"
#include "tests/asset_support.h"
#include "tests/embree_support.h"
#include "tests/gltf/gltf_support.h"
#include "tests/test_support.h"
#include "util/file_io.h"
#include "util/image_io.h"

namespace aplod {
namespace {

using ::testing::HasSubstr;

std::shared_ptr<EmbreeDevice> device() { return test::embreeDevice(); }

struct Built {
  test::TempDir dir;
  AssetManifest manifest;
  std::vector<std::string> log;
};

// Generates `kind` at `resolution`, builds it with the bake stage, returns the manifest.
std::unique_ptr<Built> build(SurfaceKind kind, int resolution, size_t min_triangles = 500, BakeOptions bake = {}) {
  auto b = std::make_unique<Built>();
  test::AssetSpec spec;
  spec.min_triangles = min_triangles;
  spec.bake = bake;
  spec.log = [raw = b.get()](const std::string& line) { raw->log.push_back(line); };
  if (auto manifest = test::buildSurfaceAsset(b->dir, kind, resolution, spec)) b->manifest = *manifest;
  return b;
}

const SkippedMap* findSkipped(const AssetLod& l, MapKind kind) {
  for (const SkippedMap& s : l.skipped)
    if (s.map == mapName(kind)) return &s;
  return nullptr;
}

// Every map is either in maps[] (with its file) or in skipped[] (with the figure), once.
void expectConsistent(const Built& b) {
  ASSERT_TRUE(b.manifest.bake);
  EXPECT_EQ(b.manifest.bake->selection, "auto");
  ASSERT_GE(b.manifest.lods.size(), 3u);
  EXPECT_EQ(b.log.size(), b.manifest.lods.size() - 1);
  for (size_t i = 1; i < b.manifest.lods.size(); ++i) {
    const AssetLod& l = b.manifest.lods[i];
    ASSERT_TRUE(l.bake);
    EXPECT_EQ(l.maps.size() + l.skipped.size(), kMapKindCount);
    for (MapKind kind : kMapKinds) {
      const MapEntry* e = test::findMap(l, kind);
      const SkippedMap* s = findSkipped(l, kind);
      ASSERT_TRUE((e != nullptr) != (s != nullptr)) << i << " " << mapName(kind);
      if (s) {
        ASSERT_TRUE(s->measured && s->threshold) << "skipped by measurement: the figure is recorded";
        EXPECT_LT(*s->measured, *s->threshold);
        EXPECT_THAT(s->reason, HasSubstr("below the threshold"));
        continue;
      }
      ASSERT_TRUE(e->measured && e->threshold);
      EXPECT_TRUE(*e->measured >= *e->threshold || kind == MapKind::Color);  // color also comes with color_normal
      auto file = readMapFile(b.dir.file("mesh.aplod/" + e->file), e->channels);
      ASSERT_TRUE(file) << file.error().message;
      EXPECT_EQ(file.value().channels, storedChannelNames(kind));
      EXPECT_EQ(file.value().channels, e->channels);
      EXPECT_EQ(e->precision, storedPrecision(kind));
      // The file's channels: half but for the float ones; the 8-bit ones hold their steps exactly.
      for (size_t c = 0; c < e->precision.size(); ++c) {
        EXPECT_EQ(file.value().half[c], storedAsHalf(e->precision[c])) << c;
        if (isEightBit(e->precision[c])) {
          for (const MapLevel& level : file.value().levels)
            for (size_t t = c; t < level.texels.size(); t += e->precision.size())
              ASSERT_EQ(level.texels[t], quantize(e->precision[c], level.texels[t])) << mapName(kind) << " " << c;
        }
      }
      EXPECT_EQ(static_cast<int>(file.value().levels.size()), e->levels);
      EXPECT_EQ(file.value().levels[0].width, l.atlas->width);
      EXPECT_EQ(file.value().levels[0].height, l.atlas->height);
      EXPECT_EQ(file.value().levels.back().width, 1);
    }
  }
}

TEST(BakeAsset, PlaneKeepsNoMapAtAll) {
  const auto b = build(SurfaceKind::Plane, 128);
  expectConsistent(*b);
  for (size_t i = 1; i < b->manifest.lods.size(); ++i) {
    EXPECT_TRUE(b->manifest.lods[i].maps.empty()) << i;
    EXPECT_EQ(b->manifest.lods[i].bytesPerTexel(), 0u);
    EXPECT_THAT(b->log[i - 1], HasSubstr("kept no map"));
  }
}

TEST(BakeAsset, BumpySphereKeepsNormalMomentsAndSkipsColorNormal) {
  const auto b = build(SurfaceKind::BumpySphere, 96);
  expectConsistent(*b);
  for (size_t i = 1; i < b->manifest.lods.size(); ++i) {
    const AssetLod& l = b->manifest.lods[i];
    EXPECT_TRUE(test::findMap(l, MapKind::NormalMoments)) << i;
    EXPECT_TRUE(findSkipped(l, MapKind::ColorNormal)) << i;
    EXPECT_TRUE(findSkipped(l, MapKind::Color)) << i << ": constant colour";
  }
}

// Assets of the older form still read: the same asset with its normal_moments file
// rewritten as the linear moments the reader decoded (c E[n n^T] itself, under its linear
// channel names, in float) gives the reader exactly the same moments, decoded from the
// stored form in one case and taken as they are in the other.
TEST(BakeAsset, StoredNormalMomentsReadAsTheOlderLinearForm) {
  const auto b = build(SurfaceKind::BumpySphere, 48);
  ASSERT_GE(b->manifest.lods.size(), 2u);
  const std::string folder = b->dir.file("mesh.aplod");
  auto asset = readAsset(folder);
  ASSERT_TRUE(asset) << asset.error().message;
  const MapEntry* e = test::findMap(asset.value().manifest.lods[1], MapKind::NormalMoments);
  ASSERT_TRUE(e);
  ASSERT_EQ(e->channels, storedNormalMomentNames());
  auto decoded = readLodMaps(asset.value(), 1);
  ASSERT_TRUE(decoded) << decoded.error().message;
  // The older form: the decoded linear moments under their linear names, every channel float
  // (in an asset of that time, without the record of its files).
  AssetManifest old = asset.value().manifest;
  old.files.clear();
  for (MapEntry& m : old.lods[1].maps)
    if (m.name == "normal_moments") {
      m.channels = channelNames(MapKind::NormalMoments);
      m.precision.assign(m.channels.size(), Precision::Float);
      ASSERT_TRUE(writeMapFile(folder + "/" + m.file, decoded.value().of(MapKind::NormalMoments), m.channels, false));
    }
  ASSERT_TRUE(writeFileAtomic(folder + "/manifest.json", manifestToJson(old)));
  auto older = readAsset(folder);
  ASSERT_TRUE(older) << older.error().message;
  auto linear = readLodMaps(older.value(), 1);
  ASSERT_TRUE(linear) << linear.error().message;
  const std::vector<MapLevel>& a = decoded.value().of(MapKind::NormalMoments);
  const std::vector<MapLevel>& c = linear.value().of(MapKind::NormalMoments);
  ASSERT_EQ(a.size(), c.size());
  for (size_t l = 0; l < a.size(); ++l)
    for (size_t i = 0; i < a[l].texels.size(); ++i) ASSERT_EQ(a[l].texels[i], c[l].texels[i]) << l << " " << i;
}

TEST(BakeAsset, TwoToneBumpsKeepColorNormal) {
  const auto b = build(SurfaceKind::TwoToneBumps, 128);
  expectConsistent(*b);
  for (size_t i = 1; i < b->manifest.lods.size(); ++i) {
    EXPECT_TRUE(test::findMap(b->manifest.lods[i], MapKind::ColorNormal)) << i;
    EXPECT_TRUE(test::findMap(b->manifest.lods[i], MapKind::Color)) << i;
  }
}

// 512 grooves, piecewise planar: a mesh keeps them exactly with 2,048 triangles, and those
// LODs shadow themselves through the renderer's shadow rays against the LOD (no horizon
// map); the coarsest default LOD (under 2,000 triangles) must flatten them and keeps one.
TEST(BakeAsset, VGroovesKeepHorizonWhereTheLodLostTheGrooves) {
  const auto b = build(SurfaceKind::VGrooves, 16);
  expectConsistent(*b);
  ASSERT_GE(b->manifest.lods.size(), 3u);
  const AssetLod& coarsest = b->manifest.lods.back();
  EXPECT_LT(coarsest.triangles, 2048u);
  EXPECT_TRUE(test::findMap(coarsest, MapKind::Horizon)) << "error " << coarsest.error;
  int exact = 0;
  for (size_t i = 1; i < b->manifest.lods.size(); ++i) {
    const AssetLod& l = b->manifest.lods[i];
    EXPECT_TRUE(test::findMap(l, MapKind::NormalMoments)) << i << ": coarse vertex normals smooth the creases away";
    if (l.error < 1e-9) {
      ++exact;
      EXPECT_TRUE(findSkipped(l, MapKind::Horizon)) << i;
    }
  }
  EXPECT_GE(exact, 1) << "32,768 triangles reach 8,192 without losing a groove";
}

// A flat grid whose MTL names a normal map of bumps (test::writeNormalMappedGrid): the plane alone keeps no map
// (PlaneKeepsNoMapAtAll), with the map every coarse LOD keeps normal_moments, and the asset
// carries the map for its full mesh, read back with the same vectors and scale.
TEST(BakeAsset, InputNormalMapIsPrefilteredIntoTheLods) {
  test::TempDir dir;
  const auto asset = test::buildFileAsset(dir, test::writeNormalMappedGrid(dir));
  ASSERT_TRUE(asset);
  const AssetManifest& m = asset->manifest;
  ASSERT_GE(m.lods.size(), 3u);
  for (size_t i = 1; i < m.lods.size(); ++i) EXPECT_TRUE(test::findMap(m.lods[i], MapKind::NormalMoments)) << i;
  ASSERT_TRUE(m.normal_map);
  EXPECT_EQ(m.normal_map->file, "lod_0_normal.png");
  EXPECT_FLOAT_EQ(m.normal_map->scale, 0.8f);
  const NormalMap& map = asset->meshes[0].normal_map;
  ASSERT_TRUE(map);
  EXPECT_FLOAT_EQ(map.scale, 0.8f);
  auto input = loadTexture(dir.file("n.png"), TextureData::Normal);
  ASSERT_TRUE(input);
  EXPECT_EQ(map.texture->texels, input.value().texels);
  EXPECT_FALSE(asset->meshes[1].normal_map) << "coarse LODs carry it in their maps";
}

// A plane of two materials (test::writeTwoMaterialObj: a rough metal and a glossy paint)
// keeps the material map on every coarse LOD, whose maps then shade each half with its own
// roughness and metalness; a plane of one material skips it (PlaneKeepsNoMapAtAll).
TEST(BakeAsset, MaterialsThatDifferKeepTheMaterialMap) {
  test::TempDir dir;
  const auto asset = test::buildFileAsset(dir, test::writeTwoMaterialSurface(dir, SurfaceKind::Plane, 64));
  ASSERT_TRUE(asset);
  const AssetManifest& m = asset->manifest;
  ASSERT_GE(m.lods.size(), 2u);
  for (size_t i = 1; i < m.lods.size(); ++i) {
    const MapEntry* e = test::findMap(m.lods[i], MapKind::Material);
    ASSERT_TRUE(e) << i;
    EXPECT_GE(*e->measured, kSelectionThreshold);
    EXPECT_EQ(e->channels, channelNames(MapKind::Material));
    auto maps = readLodMaps(*asset, static_cast<int>(i));
    ASSERT_TRUE(maps) << maps.error().message;
    // The coarsest level holds the whole plane: about half of each material.
    const MapLevel& top = maps.value().of(MapKind::Material).back();
    TexelMoments t;
    t.readChannels(MapKind::Material, top.texel(0, 0));
    EXPECT_NEAR(t.m / t.coverage, 0.5, 0.1) << i;
    const double metal = std::pow(0.7, 4), paint = std::pow(0.2, 4);
    EXPECT_NEAR(t.a2 / t.coverage, 0.5 * (metal + paint), 0.1 * metal) << i;
  }
}

// A roughness texture (MTL map_Pr, rising from 0.1 to 0.9 across the grid) is fine detail
// of the material: every coarse LOD keeps the material map, whose whole-plane E[alpha^2] is
// the texture's mean of roughness^4, and the asset carries the texture for its full mesh.
TEST(BakeAsset, RoughnessTextureEntersTheMaterialMap) {
  test::TempDir dir;
  const auto asset = test::buildFileAsset(dir, test::writeNormalMappedGrid(dir, true));
  ASSERT_TRUE(asset);
  const AssetManifest& m = asset->manifest;
  ASSERT_GE(m.lods.size(), 2u);
  ASSERT_TRUE(m.material_maps.roughness);
  EXPECT_EQ(m.material_maps.roughness->channel, 0);
  ASSERT_TRUE(asset->meshes[0].material_maps.roughness);
  EXPECT_FLOAT_EQ(asset->meshes[0].material.roughness, 1.0f) << "map_Pr alone: the texture is the roughness";
  // The mean of r^4 for r linear from 0.1 to 0.9: (0.9^5 - 0.1^5) / (5 * 0.8).
  const double mean_a2 = (std::pow(0.9, 5) - std::pow(0.1, 5)) / (5 * 0.8);
  for (size_t i = 1; i < m.lods.size(); ++i) {
    ASSERT_TRUE(test::findMap(m.lods[i], MapKind::Material)) << i;
    auto maps = readLodMaps(*asset, static_cast<int>(i));
    ASSERT_TRUE(maps) << maps.error().message;
    TexelMoments t;
    t.readChannels(MapKind::Material, maps.value().of(MapKind::Material).back().texel(0, 0));
    // 8-bit texels and the bilinear ramp's ends (half a texel clamped at each side): 2%.
    EXPECT_NEAR(t.a2 / t.coverage, mean_a2, 0.02 * mean_a2) << i;
  }
}

TEST(BakeAsset, StageBakeRebakesTheSameMapsFromTheAsset) {
  auto b = build(SurfaceKind::BumpySphere, 64);
  const std::string first = test::readAll(b->dir.file("mesh.aplod/lod_1_normal_moments.exr"));
  BuildOptions o;
  o.output = b->dir.file("mesh.aplod");
  o.stage = BuildOptions::Stage::Bake;
  o.generator = "aplod test";
  o.device = device();
  auto report = buildAsset(o);
  ASSERT_TRUE(report) << report.error().message;
  // Positions, normals and UVs travel through lod_*.ply as floats: the same bits.
  EXPECT_TRUE(test::readAll(b->dir.file("mesh.aplod/lod_1_normal_moments.exr")) == first) << "the files differ";
}

}  // namespace
}  // namespace aplod
