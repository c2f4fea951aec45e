// The numerical stress suite (ctest -L stress): the whole pipeline (build, bake, sweep) on
// inputs at the edges of what floats, the shading and the sampling must take. Each test
// says what it stresses; every output it makes (maps, meshes, sweep.csv, the reference
// images) is checked for NaN and Inf.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>

#include <gtest/gtest.h>

#include "asset/asset_folder.h"
#include "asset/map_file.h"
#include "bake/bake_asset.h"
#include "gen/surfaces.h"
#include "mesh/mesh_io.h"
#include "pipeline/build.h"
#include "tests/asset_support.h"
#include "tests/embree_support.h"
#include "tests/test_support.h"
#include "util/image_io.h"
#include "verify/sweep.h"

namespace aplod {
namespace {

namespace fs = std::filesystem;

struct Outcome {
  AssetManifest manifest;
  std::vector<SweepRow> rows;
};

// Every number in every map level, mesh, sweep.csv and reference image (the cached EXRs
// in `cache`) is finite, and the report and its strips were written.
void expectFiniteOutputs(const Asset& asset, const std::string& csv, const std::string& cache,
                         const std::string& html) {
  size_t references = 0;
  for (const auto& entry : fs::directory_iterator(cache))
    if (entry.path().extension() == ".exr") {
      auto image = readImageExr(entry.path().string(), {});
      ASSERT_TRUE(image) << image.error().message;
      for (const glm::vec3& c : image.value().image.rgb) ASSERT_TRUE(std::isfinite(c.x + c.y + c.z)) << entry.path();
      for (float a : image.value().image.coverage) ASSERT_TRUE(std::isfinite(a)) << entry.path();
      ++references;
    }
  EXPECT_GT(references, 0u);
  ASSERT_FALSE(html.empty());
  EXPECT_TRUE(fs::exists(html));
  size_t strips = 0;
  for (const auto& entry : fs::directory_iterator(fs::path(html).parent_path() / "images"))
    strips += entry.path().extension() == ".png";
  EXPECT_GT(strips, 0u);
  for (size_t i = 0; i < asset.meshes.size(); ++i) {
    for (const glm::vec3& p : asset.meshes[i].positions) ASSERT_TRUE(std::isfinite(p.x + p.y + p.z)) << "lod " << i;
    for (const glm::vec3& n : asset.meshes[i].normals) ASSERT_TRUE(std::isfinite(n.x + n.y + n.z)) << "lod " << i;
    for (const glm::vec2& t : asset.meshes[i].corner_uvs) ASSERT_TRUE(std::isfinite(t.x + t.y)) << "lod " << i;
  }
  for (const AssetLod& lod : asset.manifest.lods)
    for (const MapEntry& m : lod.maps) {
      auto file = readMapFile((fs::path(asset.folder) / m.file).string(), m.channels);
      ASSERT_TRUE(file) << file.error().message;
      for (const MapLevel& level : file.value().levels)
        for (float v : level.texels) ASSERT_TRUE(std::isfinite(v)) << m.file;
    }
  std::ifstream in(csv);
  std::string line;
  std::getline(in, line);
  while (std::getline(in, line)) {
    std::stringstream s(line);
    for (std::string cell; std::getline(s, cell, ',');) {
      char* end = nullptr;
      const double v = std::strtod(cell.c_str(), &end);
      if (*end == '\0') {
        ASSERT_TRUE(std::isfinite(v)) << line;
      }
    }
  }
}

// Sweeps the asset `asset` with `sweep` (its out set here) and checks its outputs finite.
std::vector<SweepRow> sweepAsset(const test::TempDir& dir, const std::string& asset, const std::string& name,
                                 SweepOptions sweep) {
  sweep.asset = asset;
  sweep.out = dir.file(name);
  sweep.cache = dir.file("reference-cache");
  sweep.max_res = 40;
  auto swept = runSweep(test::embreeDevice(), sweep);
  EXPECT_TRUE(swept) << (swept ? "" : swept.error().message);
  if (!swept) return {};
  auto read = readAsset(asset);
  EXPECT_TRUE(read) << (read ? "" : read.error().message);
  if (read) expectFiniteOutputs(read.value(), swept.value().csv, sweep.cache, swept.value().html);
  return swept.value().rows;
}

// Builds `mesh` (default chain, bake) and sweeps it; the outputs are checked for finiteness.
Outcome run(const test::TempDir& dir, const Mesh& mesh, const SweepOptions& sweep, float roughness = 0.3f,
            size_t min_triangles = 500) {
  Outcome out;
  test::AssetSpec spec;
  spec.roughness = roughness;
  spec.min_triangles = min_triangles;
  auto manifest = test::buildMeshAsset(dir, mesh, spec);
  if (!manifest) return out;
  out.manifest = *manifest;
  out.rows = sweepAsset(dir, dir.file("mesh.aplod"), "sweep", sweep);
  return out;
}

Mesh bumpySphere(int resolution = 32) {
  GenOptions g;
  g.resolution = resolution;
  return generateSurface(SurfaceKind::BumpySphere, g);
}

Mesh transformed(Mesh m, double scale, glm::dvec3 offset) {
  for (glm::vec3& p : m.positions) p = glm::vec3(glm::dvec3(p) * scale + offset);
  return m;
}

SweepOptions smallSweep() {
  SweepOptions s;
  s.sizes = {48, 12};
  s.views = {{30, 40}, {200, 15}};
  s.lights = {{60, 50}};
  s.variants = {Variant::Coarse, Variant::Moments, Variant::Full};
  return s;
}

// Scale invariance: the same mesh at 1e-20 to 1e20 times its size gives the same
// LOD chain (triangle counts) and, as everything is relative, the same sweep errors. Float
// positions round differently at each scale, so the LODs may differ by a few collapses and
// the errors by a little: 2% of the triangles, 0.02 + 10% of the error.
TEST(Stress, ScaleInvariance) {
  test::TempDir base_dir;
  const Outcome base = run(base_dir, bumpySphere(), smallSweep());
  ASSERT_FALSE(base.rows.empty());
  // Embree alone worked from about 1e-13 to 1e14 (the bake's rays all missed beyond);
  // bake/ray_scene.h scales its scene so that the whole range holds.
  for (double scale : {1e-20, 1e-12, 1e-6, 1e-3, 1e3, 1e6, 1e12, 1e20}) {
    test::TempDir dir;
    const Outcome o = run(dir, transformed(bumpySphere(), scale, glm::dvec3(0.0)), smallSweep());
    ASSERT_EQ(o.manifest.lods.size(), base.manifest.lods.size()) << scale;
    for (size_t i = 0; i < o.manifest.lods.size(); ++i)
      EXPECT_NEAR(double(o.manifest.lods[i].triangles), double(base.manifest.lods[i].triangles),
                  0.02 * base.manifest.lods[i].triangles)
          << "scale " << scale << ", lod " << i;
    ASSERT_EQ(o.rows.size(), base.rows.size());
    // A row of few pixels (12 px: about 85) moves more with the same few collapses (at 1e20
    // one moved 0.46 -> 0.36, V3 equal to V5 there): 25% for those.
    for (size_t r = 0; r < o.rows.size(); ++r)
      EXPECT_NEAR(o.rows[r].rel_rmse_interior, base.rows[r].rel_rmse_interior,
                  0.02 + (base.rows[r].few_pixels ? 0.25 : 0.1) * base.rows[r].rel_rmse_interior)
          << "scale " << scale << ", " << o.rows[r].size_px << " px, " << variantId(o.rows[r].variant);
  }
}

// Translation far from the origin: a 1000-unit object 1e6 units away keeps 6e-5 of its size
// in float rounding (a unit object there would not survive float positions at all). The
// rounding changes some collapse decisions, hence a slightly different LOD: the triangle
// counts agree within 2%, and the mean error of each map variant over the sizes and views
// within 0.03 + 15%. V0 is left out: it shades with the LOD's own normals, which follow
// those collapses (one grazing 12 px view moves by 0.4), where the maps carry the full
// mesh's.
TEST(Stress, TranslationFarFromTheOrigin) {
  test::TempDir near_dir, far_dir;
  const Outcome near = run(near_dir, transformed(bumpySphere(), 1e3, glm::dvec3(0.0)), smallSweep());
  const Outcome far = run(far_dir, transformed(bumpySphere(), 1e3, glm::dvec3(1e6, -1e6, 1e6)), smallSweep());
  ASSERT_EQ(far.manifest.lods.size(), near.manifest.lods.size());
  ASSERT_EQ(far.rows.size(), near.rows.size());
  std::map<Variant, double> e_near, e_far;
  for (size_t r = 0; r < far.rows.size(); ++r) {
    e_near[near.rows[r].variant] += near.rows[r].rel_rmse_interior;
    e_far[far.rows[r].variant] += far.rows[r].rel_rmse_interior;
  }
  for (size_t i = 0; i < far.manifest.lods.size(); ++i)
    EXPECT_NEAR(double(far.manifest.lods[i].triangles), double(near.manifest.lods[i].triangles),
                0.02 * near.manifest.lods[i].triangles);
  const double rows = double(far.rows.size()) / e_near.size();
  for (const auto& [variant, sum] : e_near)
    if (variant != Variant::Coarse) {
      EXPECT_NEAR(e_far[variant] / rows, sum / rows, 0.03 + 0.15 * sum / rows) << variantId(variant);
    }
}

// Roughness at both ends: a near-mirror (0.01, GGX alpha 1e-4) and a fully rough material;
// the glints of the mirror make the reference's adaptive sampling work hardest.
TEST(Stress, RoughnessExtremes) {
  for (float roughness : {0.01f, 1.0f}) {
    test::TempDir dir;
    const Outcome o = run(dir, bumpySphere(), smallSweep(), roughness);
    EXPECT_FALSE(o.rows.empty()) << roughness;
  }
}

// A mirror-flat plane (normal variance 0) with a mirror material: every variant equals the
// reference within its noise floor, where the lobe is a near-delta.
TEST(Stress, MirrorFlatPlane) {
  test::TempDir dir;
  GenOptions g;
  g.resolution = 24;
  SweepOptions s = smallSweep();
  s.variants.assign(std::begin(kVariants), std::end(kVariants));
  const Outcome o = run(dir, generateSurface(SurfaceKind::Plane, g), s, 0.01f);
  ASSERT_FALSE(o.rows.empty());
  for (const SweepRow& r : o.rows)
    EXPECT_LE(r.rel_rmse_interior, r.noise_floor + 1e-4) << r.size_px << " px, " << variantId(r.variant);
}

// Views and lights 89.9 degrees from the normal of a plane: grazing to the limit.
TEST(Stress, GrazingViewsAndLights) {
  test::TempDir dir;
  GenOptions g;
  g.resolution = 24;
  SweepOptions s = smallSweep();
  s.views = {{10, 0.1}, {100, 1}};
  s.lights = {{0, 0.1}, {180, 89.9}};
  const Outcome o = run(dir, generateSurface(SurfaceKind::TwoToneBumps, g), s);
  EXPECT_EQ(o.rows.size(), 2u * 2 * 2 * 3);
}

// The smallest mesh: one triangle (no coarse level can be made).
TEST(Stress, OneTriangle) {
  test::TempDir dir;
  Mesh m;
  m.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  m.triangles = {{0, 1, 2}};
  const Outcome o = run(dir, m, smallSweep());
  EXPECT_EQ(o.manifest.lods.size(), 1u);
  EXPECT_FALSE(o.rows.empty());
}

// Many disconnected components: 400 small tetrahedra on a grid, each its own closed shell.
TEST(Stress, ManyDisconnectedComponents) {
  test::TempDir dir;
  Mesh m;
  for (int i = 0; i < 20; ++i)
    for (int j = 0; j < 20; ++j) {
      const glm::vec3 o(i * 0.05f, j * 0.05f, 0);
      const uint32_t b = static_cast<uint32_t>(m.positions.size());
      m.positions.insert(m.positions.end(),
                         {o, o + glm::vec3(0.02f, 0, 0), o + glm::vec3(0, 0.02f, 0), o + glm::vec3(0, 0, 0.02f)});
      m.triangles.insert(m.triangles.end(),
                         {{b, b + 2, b + 1}, {b, b + 1, b + 3}, {b, b + 3, b + 2}, {b + 1, b + 2, b + 3}});
    }
  const Outcome o = run(dir, m, smallSweep(), 0.3f, 100);
  EXPECT_GE(o.manifest.lods.size(), 1u);
  EXPECT_FALSE(o.rows.empty());
}

// Every vertex duplicated (a triangle soup): the cleaner welds it back into a closed mesh and
// the chain is the welded mesh's.
TEST(Stress, DuplicatedVertices) {
  test::TempDir soup_dir, welded_dir;
  const Mesh welded = bumpySphere(24);
  Mesh soup;
  for (const glm::uvec3& t : welded.triangles) {
    const uint32_t b = static_cast<uint32_t>(soup.positions.size());
    for (int k = 0; k < 3; ++k) soup.positions.push_back(welded.positions[t[k]]);
    soup.triangles.push_back({b, b + 1, b + 2});
  }
  const Outcome a = run(soup_dir, soup, smallSweep()), b = run(welded_dir, welded, smallSweep());
  ASSERT_EQ(a.manifest.lods.size(), b.manifest.lods.size());
  EXPECT_EQ(a.manifest.lods[0].vertices, b.manifest.lods[0].vertices);
}

// The whole object inside one or two pixels: the footprint covers opposite normals
// (|E[n]| -> 0 at the maps' coarsest levels) and every MIP level down to 1 x 1 is read.
TEST(Stress, ObjectSmallerThanAPixel) {
  test::TempDir dir;
  SweepOptions s = smallSweep();
  s.sizes = {2, 1};
  s.variants.assign(std::begin(kVariants), std::end(kVariants));
  const Outcome o = run(dir, bumpySphere(), s);
  EXPECT_EQ(o.rows.size(), 2u * 2 * 1 * 6);
}

// A million tiny triangles: a terrain of 1/708-unit cells (1,002,528 triangles) down the
// whole default chain, bake and sweep.
TEST(Stress, AMillionTinyTriangles) {
  test::TempDir dir;
  GenOptions g;
  g.resolution = 708;
  const Outcome o = run(dir, generateSurface(SurfaceKind::Terrain, g), smallSweep());
  ASSERT_GE(o.manifest.lods.size(), 6u);
  EXPECT_EQ(o.manifest.lods[0].triangles, 2u * 708 * 708);
}

// Writes a copy of the asset `from` as `to` with every map stored in half (or float)
// precision, whatever the bake chose; the meshes and the manifest otherwise unchanged.
void copyWithMapPrecision(const std::string& from, const std::string& to, bool half) {
  auto asset = readAsset(from);
  ASSERT_TRUE(asset) << asset.error().message;
  AssetManifest manifest = asset.value().manifest;
  auto transaction = AssetTransaction::begin(to, true);
  ASSERT_TRUE(transaction) << transaction.error().message;
  ASSERT_TRUE(transaction.value().writeMeshes(manifest, asset.value().meshes));
  for (AssetLod& l : manifest.lods)
    for (MapEntry& e : l.maps) {
      auto file = readMapFile((fs::path(from) / e.file).string(), e.channels);
      ASSERT_TRUE(file) << file.error().message;
      const std::string path = (fs::path(transaction.value().temporaryFolder()) / e.file).string();
      ASSERT_TRUE(writeMapFile(path, file.value().levels, e.channels, half));
      e.precision.assign(e.channels.size(), half ? Precision::Half : Precision::Float);
    }
  auto ok = transaction.value().commit(manifest);
  ASSERT_TRUE(ok) << ok.error().message;
}

// Maps stored in half against float: every map of a glossy and of a near-mirror bumpy
// sphere rewritten both ways and swept, every channel of each (the normal moments as their
// covariance about E[n], prefilter/storage.h, all of it half, as the bake stores it).
// Half keeps 11 significant bits: a value v is rounded by up to 2^-12 |v|. On this
// surface that moves the covariance by far less than the spread of the normals themselves
// (bumps with 30-degree flanks: slope variances near 0.1 in every texel): the lobe's width
// moves by about 0.1%, even at roughness 0.05, whose alpha^2 (6e-6) is below the rounding,
// because there the bumps set the width, not alpha. (prefilter/storage.h measures the cases
// where the tangential covariance in half changes the shading by 0.46% RMS: 25-degree bumps
// at roughness 0.15.) The errors agree within 0.005 + 2%: that lobe change times a near-mirror's
// sensitivity to it, and the quadrature's kurtosis estimate (ShadingOptions::kurtosis_nodes),
// a difference of moments near 1 that half rounds too (measured: at most 7e-3 at 0.3, 4e-3
// at 0.05, 3% of the error; 2e-4 and 6e-3 with Gaussian nodes), with room; nothing is
// non-finite.
TEST(Stress, MapsStoredHalfAgainstFloat) {
  for (float roughness : {0.3f, 0.05f}) {
    test::TempDir dir;
    test::AssetSpec spec;
    spec.roughness = roughness;
    spec.bake.selection = BakeOptions::Selection::All;
    ASSERT_TRUE(test::buildMeshAsset(dir, bumpySphere(48), spec));
    copyWithMapPrecision(dir.file("mesh.aplod"), dir.file("half.aplod"), true);
    copyWithMapPrecision(dir.file("mesh.aplod"), dir.file("float.aplod"), false);
    SweepOptions s = smallSweep();
    s.variants = {Variant::Moments, Variant::Full};
    const std::vector<SweepRow> half = sweepAsset(dir, dir.file("half.aplod"), "half", s);
    const std::vector<SweepRow> full = sweepAsset(dir, dir.file("float.aplod"), "float", s);
    ASSERT_EQ(half.size(), full.size());
    ASSERT_FALSE(half.empty());
    double half_sum = 0, float_sum = 0, largest = 0;
    for (size_t r = 0; r < half.size(); ++r) {
      half_sum += half[r].rel_rmse_interior;
      float_sum += full[r].rel_rmse_interior;
      largest = std::max(largest, std::abs(half[r].rel_rmse_interior - full[r].rel_rmse_interior));
      EXPECT_NEAR(half[r].rel_rmse_interior, full[r].rel_rmse_interior, 0.005 + 0.02 * full[r].rel_rmse_interior)
          << roughness << ": " << half[r].size_px << " px, " << variantId(half[r].variant);
    }
    std::cout << "roughness " << roughness << ": mean error, maps in half " << half_sum / half.size() << ", in float "
              << float_sum / full.size() << "; largest difference " << largest << "\n";
  }
}

// Degenerate coarse triangles: an LOD with one triangle in seven collapsed to a point in UV
// (zero atlas area: the tangent frame and the texel footprint are undefined there) and a
// sliver on every fifth edge (two corners of an existing edge and its midpoint raised by
// 1e-6 of the edge: almost no area, a normal from rounding), rebaked and swept. Nothing
// non-finite comes out, and the errors stay near the undamaged asset's: the damaged
// triangles are 1/7 of the area, shaded from one texel each, hence 0.05 + 30%.
TEST(Stress, DegenerateCoarseTriangles) {
  test::TempDir dir;
  test::AssetSpec spec;
  spec.bake.selection = BakeOptions::Selection::All;
  ASSERT_TRUE(test::buildMeshAsset(dir, bumpySphere(32), spec));
  auto asset = readAsset(dir.file("mesh.aplod"));
  ASSERT_TRUE(asset) << asset.error().message;
  ASSERT_GE(asset.value().meshes.size(), 2u);
  std::vector<Mesh> meshes = asset.value().meshes;
  Mesh& m = meshes[1];
  const size_t faces = m.triangleCount();
  for (size_t f = 0; f < faces; f += 7) {
    const glm::vec2 c = (m.corner_uvs[3 * f] + m.corner_uvs[3 * f + 1] + m.corner_uvs[3 * f + 2]) / 3.0f;
    for (int k = 0; k < 3; ++k) m.corner_uvs[3 * f + k] = c;
  }
  size_t slivers = 0;
  for (size_t f = 3; f < faces; f += 5, ++slivers) {
    const glm::uvec3 t = m.triangles[f];
    const glm::vec3 a = m.positions[t.x], b = m.positions[t.y];
    const glm::vec3 n = m.normals[t.x];
    const uint32_t mid = static_cast<uint32_t>(m.positions.size());
    m.positions.push_back(0.5f * (a + b) + 1e-6f * glm::length(b - a) * n);
    m.normals.push_back(n);
    if (m.hasColors()) m.colors.push_back(m.colors[t.x]);
    m.triangles.push_back({t.x, mid, t.y});
    const glm::vec2 ua = m.corner_uvs[3 * f], ub = m.corner_uvs[3 * f + 1];
    m.corner_uvs.insert(m.corner_uvs.end(), {ua, 0.5f * (ua + ub), ub});
  }
  AssetManifest manifest = asset.value().manifest;
  manifest.lods[1].triangles = m.triangleCount();
  manifest.lods[1].vertices = m.vertexCount();
  ASSERT_TRUE(writeAsset(dir.file("damaged.aplod"), manifest, meshes, true));
  BuildOptions rebake;
  rebake.stage = BuildOptions::Stage::Bake;
  rebake.output = dir.file("damaged.aplod");
  rebake.generator = "aplod test";
  rebake.device = test::embreeDevice();
  rebake.bake = spec.bake;
  auto rebaked = buildAsset(rebake);
  ASSERT_TRUE(rebaked) << rebaked.error().message;
  EXPECT_EQ(rebaked.value().manifest.lods[1].triangles, faces + slivers);

  SweepOptions s = smallSweep();
  s.sizes = {48, 24};  // where LOD 1 is drawn
  s.variants.assign(std::begin(kVariants), std::end(kVariants));
  const std::vector<SweepRow> damaged = sweepAsset(dir, dir.file("damaged.aplod"), "damaged", s);
  const std::vector<SweepRow> whole = sweepAsset(dir, dir.file("mesh.aplod"), "whole", s);
  ASSERT_EQ(damaged.size(), whole.size());
  size_t on_lod1 = 0;
  double damaged_sum = 0, whole_sum = 0;
  for (size_t r = 0; r < damaged.size(); ++r) {
    on_lod1 += damaged[r].lod == 1;
    damaged_sum += damaged[r].rel_rmse_interior;
    whole_sum += whole[r].rel_rmse_interior;
    EXPECT_NEAR(damaged[r].rel_rmse_interior, whole[r].rel_rmse_interior, 0.05 + 0.3 * whole[r].rel_rmse_interior)
        << damaged[r].size_px << " px, lod " << damaged[r].lod << ", " << variantId(damaged[r].variant);
  }
  EXPECT_GT(on_lod1, 0u) << "no sweep row drew the damaged LOD";
  std::cout << "mean error: damaged " << damaged_sum / damaged.size() << ", undamaged " << whole_sum / whole.size()
            << " (" << on_lod1 << " of " << damaged.size() << " rows on lod 1)\n";
}

}  // namespace
}  // namespace aplod
