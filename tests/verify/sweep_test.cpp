#include "verify/sweep.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>

#include <OpenImageIO/imageio.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "asset/map_file.h"
#include "bake/bake_asset.h"
#include "gen/surfaces.h"
#include "mesh/mesh_io.h"
#include "pipeline/build.h"
#include "tests/asset_support.h"
#include "tests/embree_support.h"
#include "tests/test_support.h"
#include "util/image_io.h"
#include "verify/report_panels.h"
#include "verify/report_strips.h"

namespace aplod {
namespace {

using ::testing::HasSubstr;

std::shared_ptr<EmbreeDevice> device() { return test::embreeDevice(); }

// An asset of a generated surface, built with the default chain and bake.
std::string buildAsset(const test::TempDir& dir, SurfaceKind kind, int resolution, float roughness = 0.3f) {
  test::AssetSpec spec;
  spec.roughness = roughness;
  (void)test::buildSurfaceAsset(dir, kind, resolution, spec);
  return dir.file("mesh.aplod");
}

std::vector<std::map<std::string, std::string>> readCsv(const std::string& path,
                                                        std::vector<std::string>* header = nullptr) {
  std::ifstream in(path);
  std::string line;
  std::vector<std::string> columns;
  auto split = [](const std::string& l) {
    std::vector<std::string> out;
    std::stringstream s(l);
    for (std::string cell; std::getline(s, cell, ',');) out.push_back(cell);
    return out;
  };
  std::getline(in, line);
  columns = split(line);
  if (header) *header = columns;
  std::vector<std::map<std::string, std::string>> rows;
  while (std::getline(in, line)) {
    const auto cells = split(line);
    EXPECT_EQ(cells.size(), columns.size()) << line;
    std::map<std::string, std::string> row;
    for (size_t i = 0; i < cells.size() && i < columns.size(); ++i) row[columns[i]] = cells[i];
    rows.push_back(row);
  }
  return rows;
}

// A flat plane needs no map and loses nothing to simplification: at every size, for
// every variant (the glTF export's V6 included), the LOD is the reference within its noise floor (which, the plane
// being uniform, is float rounding: hence the 1e-5 allowance).
TEST(Sweep, FlatPlaneLodEqualsTheReferenceForEveryVariant) {
  test::TempDir dir;
  SweepOptions o;
  o.asset = buildAsset(dir, SurfaceKind::Plane, 32);
  o.out = dir.file("sweep");
  o.max_res = 48;
  o.images = false;
  auto report = runSweep(device(), o);
  ASSERT_TRUE(report) << report.error().message;
  EXPECT_EQ(report.value().rows.size(), 8u * 3 * 2 * 7);  // V0..V6
  for (const SweepRow& r : report.value().rows) {
    // Smaller, the grazing view may cover no pixel fully.
    if (r.size_px >= 32) {
      EXPECT_GT(r.interior_pixels, 0u) << r.size_px;
    }
    EXPECT_LE(r.rel_rmse_interior, r.noise_floor + 1e-5)
        << r.size_px << " px, view " << r.view.azimuth << ":" << r.view.elevation << ", " << variantId(r.variant);
    // The floor and the converged renders of a plane are the plane too.
    EXPECT_LE(r.floor_rmse, r.noise_floor + 1e-5) << r.size_px;
    EXPECT_LE(r.converged_rmse, r.noise_floor + 1e-5) << r.size_px;
    EXPECT_LE(r.floor_converged_rmse, r.noise_floor + 1e-5) << r.size_px;
    EXPECT_EQ(r.few_pixels, r.interior_pixels < kFewPixels);
  }
}

// The floor (exact pre-filtering of the same LOD pixels) on the bumpy sphere: below every
// variant's median error at 1 ray per pixel (no map can do better than the footprint's
// exact average), and so at n x n rays per pixel; the converged renders below the 1-ray
// ones (no aliasing left); the converged rays within their budget. (docs/figures/floor.csv
// holds these orderings on five meshes at 64, 32 and 16 px.)
TEST(Sweep, FloorIsBelowTheVariantsAndConvergedBelowOneRay) {
  test::TempDir dir;
  SweepOptions o;
  o.asset = buildAsset(dir, SurfaceKind::BumpySphere, 64);
  o.out = dir.file("sweep");
  o.sizes = {64, 16};
  o.max_res = 64;
  o.images = false;
  o.variants = {Variant::NormalMap, Variant::Moments, Variant::Full};
  auto report = runSweep(device(), o);
  ASSERT_TRUE(report) << report.error().message;
  std::map<std::pair<double, Variant>, std::vector<const SweepRow*>> cells;
  for (const SweepRow& r : report.value().rows) {
    cells[{r.size_px, r.variant}].push_back(&r);
    EXPECT_GT(r.converged_rays, 0);
    EXPECT_LE(double(r.converged_rays) * r.interior_pixels, kConvergedRayBudget);
  }
  auto median = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
  };
  for (const auto& [key, rows] : cells) {
    std::vector<double> one, floor, converged, floor_converged;
    for (const SweepRow* r : rows) {
      one.push_back(r->rel_rmse_interior), floor.push_back(r->floor_rmse);
      converged.push_back(r->converged_rmse), floor_converged.push_back(r->floor_converged_rmse);
    }
    SCOPED_TRACE(std::to_string(key.first) + " px, " + std::string(variantId(key.second)));
    EXPECT_LT(median(floor), median(one));
    EXPECT_LT(median(converged), median(one));
    EXPECT_LT(median(floor_converged), median(floor));
    EXPECT_LT(median(floor_converged), median(converged));
  }
}

// The terrain's hills under a low light cast shadows at the LOD's scale: the shadow filtered
// over each pixel (4 x 4 sub-pixel rays where a first 2 x 2 disagree) is nearer the
// reference than one binary shadow ray, for the variants and the floor alike (both take
// the same shadow); the converged columns, whose sub-pixels cast one ray each, do not
// change.
TEST(Sweep, FilteredShadowsAreBelowOneShadowRay) {
  test::TempDir dir;
  SweepOptions o;
  o.asset = buildAsset(dir, SurfaceKind::Terrain, 64);
  o.cache = dir.file("cache");
  o.sizes = {64, 32};
  o.views = {{30, 50}};
  o.lights = {{200, 14}};
  o.max_res = 64;
  o.images = false;
  o.converged = 2;
  o.variants = {Variant::NormalMap, Variant::Full};
  o.shadow_samples = 1;
  o.out = dir.file("binary");
  auto binary = runSweep(device(), o);
  ASSERT_TRUE(binary) << binary.error().message;
  o.shadow_samples = 4;
  o.out = dir.file("filtered");
  auto filtered = runSweep(device(), o);
  ASSERT_TRUE(filtered) << filtered.error().message;
  ASSERT_EQ(binary.value().rows.size(), filtered.value().rows.size());
  for (size_t i = 0; i < binary.value().rows.size(); ++i) {
    const SweepRow &b = binary.value().rows[i], &f = filtered.value().rows[i];
    SCOPED_TRACE(std::to_string(b.size_px) + " px, " + std::string(variantId(b.variant)));
    std::printf("figure,filtered_shadows,%g,%s,%.4f,%.4f,%.4f,%.4f\n", b.size_px,
                std::string(variantId(b.variant)).c_str(), b.rel_rmse_interior, f.rel_rmse_interior, b.floor_rmse,
                f.floor_rmse);
    // Measured: the variants -1 to -3% (their error here is mostly the grazing lobe's), the floor -18 to -23%.
    EXPECT_LT(f.rel_rmse_interior, b.rel_rmse_interior);
    EXPECT_LT(f.floor_rmse, 0.9 * b.floor_rmse);
    EXPECT_EQ(f.converged_rmse, b.converged_rmse);
    EXPECT_EQ(f.floor_converged_rmse, b.floor_converged_rmse);
  }
}

// Seam-aware gutters (bake/texel_raster.h) against empty ones on the bumpy sphere at 32 and
// 16 px, where many footprints cross a chart border: with the light from the front, every
// view's V5 is nearer the reference (measured: 1-19% lower, 7% in the geometric mean; the
// back-lit grazing light, where V5 is several times the floor for its lobe, not the maps,
// goes either way and is not asserted). The references and the floor are the same for both.
TEST(Sweep, SeamAwareGuttersAreBelowEmptyOnesAt32And16Pixels) {
  std::vector<std::vector<SweepRow>> rows;
  for (bool empty : {true, false}) {
    test::TempDir dir;
    test::AssetSpec spec;
    spec.bake.empty_gutters = empty;
    (void)test::buildSurfaceAsset(dir, SurfaceKind::BumpySphere, 128, spec);
    SweepOptions o;
    o.asset = dir.file("mesh.aplod");
    o.out = dir.file("sweep");
    o.sizes = {32, 16};
    o.lights = {{60, 50}};
    o.images = false;
    o.converged = 0;
    o.variants = {Variant::Full};
    auto report = runSweep(device(), o);
    ASSERT_TRUE(report) << report.error().message;
    rows.push_back(report.value().rows);
  }
  ASSERT_EQ(rows[0].size(), rows[1].size());
  double log_ratio = 0;
  for (size_t i = 0; i < rows[0].size(); ++i) {
    const SweepRow &empty = rows[0][i], &seam = rows[1][i];
    std::printf("figure,seam_gutters,%g,%g:%g,%.4f,%.4f\n", empty.size_px, empty.view.azimuth, empty.view.elevation,
                empty.rel_rmse_interior, seam.rel_rmse_interior);
    EXPECT_LT(seam.rel_rmse_interior, empty.rel_rmse_interior) << empty.size_px << " px, view " << empty.view.azimuth;
    log_ratio += std::log(seam.rel_rmse_interior / empty.rel_rmse_interior) / rows[0].size();
  }
  EXPECT_LT(std::exp(log_ratio), 0.97);  // measured 0.93
}

TEST(Sweep, CsvHasEveryColumnFiniteValuesAndReusesTheReferences) {
  test::TempDir dir;
  SweepOptions o;
  o.asset = buildAsset(dir, SurfaceKind::BumpySphere, 32);
  o.out = dir.file("sweep");
  o.sizes = {64, 16};
  o.max_res = 32;
  auto first = runSweep(device(), o);
  ASSERT_TRUE(first) << first.error().message;
  EXPECT_EQ(first.value().cache_hits, 0u);
  std::vector<std::string> header;
  const auto rows = readCsv(first.value().csv, &header);
  const std::vector<std::string> required = {"size_px",
                                             "view_az",
                                             "view_el",
                                             "light_az",
                                             "light_el",
                                             "variant",
                                             "lod",
                                             "triangles",
                                             "map_bytes",
                                             "interior_pixels",
                                             "rel_rmse_interior",
                                             "rel_rmse_silhouette",
                                             "max_abs",
                                             "bias",
                                             "noise_floor",
                                             "frame_ms",
                                             "ref_ms"};
  ASSERT_GE(header.size(), required.size());
  for (size_t i = 0; i < required.size(); ++i) EXPECT_EQ(header[i], required[i]) << "column " << i;
  ASSERT_EQ(rows.size(), 2u * 3 * 2 * 7);  // V0..V6
  for (const auto& row : rows)
    for (const auto& [column, value] : row) {
      if (column == "variant") {
        EXPECT_TRUE(value.size() == 2 && value[0] == 'V' && value[1] >= '0' && value[1] <= '6') << value;
      } else if (column != "variant_name") {
        char* end = nullptr;
        const double v = std::strtod(value.c_str(), &end);
        EXPECT_TRUE(*end == '\0' && std::isfinite(v)) << column << " = " << value;
      }
    }

  // The same references again, from the cache: the same figures.
  auto second = runSweep(device(), o);
  ASSERT_TRUE(second) << second.error().message;
  EXPECT_EQ(second.value().cache_hits, second.value().references);
  ASSERT_EQ(second.value().rows.size(), first.value().rows.size());
  for (size_t i = 0; i < first.value().rows.size(); ++i) {
    EXPECT_EQ(second.value().rows[i].rel_rmse_interior, first.value().rows[i].rel_rmse_interior) << i;
    EXPECT_EQ(second.value().rows[i].noise_floor, first.value().rows[i].noise_floor) << i;
    EXPECT_TRUE(second.value().rows[i].reference_cached);
  }
}

// A small report of two-tone bumps seen from above, lit from above: what the report tests sweep.
SweepOptions twoToneReport(const test::TempDir& dir) {
  SweepOptions o;
  o.asset = buildAsset(dir, SurfaceKind::TwoToneBumps, 32);
  o.out = dir.file("sweep");
  o.sizes = {512, 32, 8};  // 512: the full mesh's own size
  o.views = {{0, 90}};
  o.lights = {{0, 90}};
  o.max_res = 32;
  return o;
}

// The reference cache keys the full mesh by its source file and every texture it samples:
// a normal map changed behind an unchanged OBJ (its MTL names the same file) is a new
// reference, not the cached one of the old map.
TEST(Sweep, ACachedReferenceIsNotReusedForAnotherNormalMap) {
  test::TempDir dir;
  const std::string obj = test::writeNormalMappedGrid(dir);
  SweepOptions o;
  o.sizes = {16};
  o.max_res = 16;
  o.views = {{30, 60}};
  o.lights = {{60, 50}};
  o.variants = {Variant::Coarse};
  o.cache = dir.file("cache");
  o.images = false;
  auto sweep = [&](const std::string& name) -> size_t {
    const auto asset = test::buildFileAsset(dir, obj, 1000000);  // the full mesh alone
    EXPECT_TRUE(asset);
    o.asset = dir.file("asset.aplod");
    o.out = dir.file(name);
    auto result = runSweep(device(), o);
    EXPECT_TRUE(result) << (result ? "" : result.error().message);
    return result ? result.value().cache_hits : 0;
  };
  EXPECT_EQ(sweep("first"), 0u);
  EXPECT_EQ(sweep("again"), 1u) << "the same inputs reuse the reference";
  std::vector<float> flat(128 * 128 * 3);
  for (size_t i = 0; i < flat.size(); ++i) flat[i] = i % 3 == 2 ? 1.0f : 0.5f;  // (0, 0, 1): no bumps
  ASSERT_TRUE(writePng(dir.file("n.png"), 128, 128, flat));
  EXPECT_EQ(sweep("other-map"), 0u) << "a new normal map, a new reference";
}

TEST(Sweep, ReportIsSelfContainedWithPlotsTablesAndStrips) {
  test::TempDir dir;
  SweepOptions o = twoToneReport(dir);
  o.lights.push_back({0, 12});
  auto report = runSweep(device(), o);
  ASSERT_TRUE(report) << report.error().message;
  const std::string html = test::readAll(report.value().html);
  for (const char* part : {"<!DOCTYPE html>",
                           "id=\"lods\"",
                           "id=\"error-size\"",
                           "id=\"error-cost\"",
                           "id=\"error-time\"",
                           "id=\"table\"",
                           "id=\"strips\"",
                           "id=\"verdicts\"",
                           "id=\"panels\"",
                           "<svg",
                           "<polyline",
                           "relative RMSE",
                           "V0",
                           "V5",
                           "noise floor",
                           "bytes per texel",
                           "triangles of the level drawn",
                           "GPU MiB of the level drawn (mesh + maps)",
                           "not what a raster engine pays",
                           "How to read it"})
    EXPECT_THAT(html, HasSubstr(part));
  EXPECT_EQ(html.find("http://"), html.find("http://www.w3.org/2000/svg"))
      << "no link off the page but the SVG namespace";
  EXPECT_EQ(html.find("https://"), std::string::npos);
  EXPECT_EQ(html.find("<script"), std::string::npos);
  // Every image the page shows is beside it; the strips are magnified to at least 256 pixels
  // tall, with the factor in their captions.
  std::vector<std::string> images;
  for (size_t at = html.find("<img src=\""); at != std::string::npos; at = html.find("<img src=\"", at + 1)) {
    const size_t start = at + 10, end = html.find('"', start);
    images.push_back(html.substr(start, end - start));
    EXPECT_TRUE(std::filesystem::exists(std::filesystem::path(o.out) / images.back())) << images.back();
  }
  auto pngSize = [&](const std::string& file) {
    auto png = decodePng(test::readAll((std::filesystem::path(o.out) / file).string()));
    EXPECT_TRUE(png) << file;
    return png ? std::pair<int, int>(png.value().width, png.value().height) : std::pair<int, int>(0, 0);
  };
  const size_t strips = std::count_if(images.begin(), images.end(),
                                      [](const std::string& f) { return f.rfind("images/strip-", 0) == 0; });
  EXPECT_EQ(strips, 3u * 1 * 2);  // sizes x views x lights
  const std::vector<SweepRow>& rows = report.value().rows;
  for (const std::string& file : images) {
    if (file.rfind("images/strip-", 0) != 0) continue;
    const int height = pngSize(file).second;
    // Its caption's factor: the least whole one that takes the window to 256 pixels.
    const std::string mark = "<span class=\"mag\">&times;";
    const size_t caption = html.find(mark, html.find("\"" + file + "\""));
    ASSERT_NE(caption, std::string::npos) << file;
    const int factor = std::stoi(html.substr(caption + mark.size()));
    ASSERT_GT(factor, 0) << file;
    EXPECT_EQ(height % factor, 0) << file;
    EXPECT_EQ(magnificationFor(height / factor), factor) << file;
    EXPECT_GE(height, 256) << file << ": every window here is under 256 pixels tall";
  }
  // The full mesh's rows say what they are; the coarse sizes name their level.
  ASSERT_EQ(rows.front().size_px, 512);
  EXPECT_EQ(rows.front().lod, 0);
  EXPECT_THAT(html, HasSubstr("At <b>512 px</b> no LOD is used: the full mesh is drawn"));
  EXPECT_THAT(html, HasSubstr("not an LOD result"));
  const int coarse = rows.back().lod;
  ASSERT_GT(coarse, 0);
  EXPECT_THAT(html, HasSubstr("At <b>8 px</b> LOD " + std::to_string(coarse) + " is drawn ("));
  // A panel per level: its render and wireframe at twice the full mesh's window, and for a
  // coarse level its atlas and map previews.
  auto asset = readAsset(o.asset);
  ASSERT_TRUE(asset);
  const std::pair<int, int> full = pngSize("images/full-mesh.png");
  for (size_t i = 0; i < asset.value().manifest.lods.size(); ++i) {
    const std::string id = "id=\"lod-" + std::to_string(i) + "\"", stem = "images/lod-" + std::to_string(i) + "-";
    EXPECT_THAT(html, HasSubstr(id));
    EXPECT_EQ(pngSize(stem + "render.png"), full) << i;
    EXPECT_EQ(pngSize(stem + "wireframe.png"), full) << i;
    if (i == 0) continue;
    const AssetLod& l = asset.value().manifest.lods[i];
    const auto atlas = pngSize(stem + "atlas.png");
    EXPECT_EQ(std::max(atlas.first, atlas.second), kPreviewSide) << i;
    for (const MapEntry& m : l.maps) {
      if (m.name == "normal_moments") {
        EXPECT_TRUE(std::filesystem::exists(std::filesystem::path(o.out) / (stem + "mean-normal.png"))) << i;
      }
    }
  }
  EXPECT_EQ(full.second % kPanelMagnification, 0) << "magnified";
}

// Mean relative RMSE (interior) per (size, variant) over the views and lights.
std::map<std::pair<double, Variant>, double> meanErrors(const SweepReport& report) {
  std::map<std::pair<double, Variant>, double> sum;
  std::map<std::pair<double, Variant>, int> count;
  for (const SweepRow& r : report.rows) {
    sum[{r.size_px, r.variant}] += r.rel_rmse_interior;
    ++count[{r.size_px, r.variant}];
  }
  for (auto& [key, value] : sum) value /= count[key];
  return sum;
}

// Median relative RMSE (interior) per (size, variant) over the views and lights.
std::map<std::pair<double, Variant>, double> medianErrors(const SweepReport& report) {
  std::map<std::pair<double, Variant>, std::vector<double>> rows;
  for (const SweepRow& r : report.rows) rows[{r.size_px, r.variant}].push_back(r.rel_rmse_interior);
  std::map<std::pair<double, Variant>, double> out;
  for (auto& [key, values] : rows) {
    std::sort(values.begin(), values.end());
    const size_t n = values.size();
    out[key] = n % 2 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
  }
  return out;
}

// The mean (or median) errors of a sweep of a generated surface, built with the default
// chain: sizes 64 to 8 px, 64-pixel windows, CSV only.
std::map<std::pair<double, Variant>, double> sweepErrors(SurfaceKind kind, int resolution, float roughness,
                                                         std::vector<Angles> views, std::vector<Angles> lights,
                                                         std::vector<Variant> variants, bool median = false) {
  test::TempDir dir;
  SweepOptions o;
  o.asset = buildAsset(dir, kind, resolution, roughness);
  o.out = dir.file("sweep");
  o.sizes = {64, 32, 16, 8};
  if (!views.empty()) o.views = std::move(views);
  if (!lights.empty()) o.lights = std::move(lights);
  o.max_res = 64;
  o.images = false;
  o.variants = std::move(variants);
  auto report = runSweep(device(), o);
  EXPECT_TRUE(report) << report.error().message;
  if (!report) return {};
  return median ? medianErrors(report.value()) : meanErrors(report.value());
}

constexpr double kComparedSizes[] = {64, 32, 16, 8};

// Glossy fine bumps on a sphere: from 64 px down the normal distribution under a pixel is
// wide and curved, which the moments' anisotropic lobe follows and Toksvig's isotropic
// widening (V2) and the plain normal map (V1) do not. The median over the views and lights:
// the back-lit grazing row, where every variant is above 1 and the floor itself near 1 at
// 16 px (one lobe at grazing angles, the accuracy issue's item 4), moves the mean of V3
// and V2 either way by as much as they differ at 16 and 8 px.
TEST(Sweep, BumpySphereMomentsBeatNormalMapAndToksvig) {
  const auto e = sweepErrors(SurfaceKind::BumpySphere, 128, 0.15f, {}, {},
                             {Variant::NormalMap, Variant::Toksvig, Variant::Moments}, true);
  ASSERT_FALSE(e.empty());
  for (double size : kComparedSizes) {
    EXPECT_LT(e.at({size, Variant::Moments}), e.at({size, Variant::NormalMap})) << size;
    EXPECT_LT(e.at({size, Variant::Moments}), e.at({size, Variant::Toksvig})) << size;
  }
}

// Dark bumps on bright ground, nearly diffuse, seen and lit from above: the colour of a
// pixel correlates with its normals (S8.1.2), which only V5 keeps. At 8 px (a smooth LOD,
// many bumps per pixel) V5 has well under 0.6 of V3's error; from 16 to 64 px an error
// both share (the box-filtered reference's beat against the 16 x 16 bump grid, and the
// LODs' bumps at 1 ray per pixel) keeps the ratio near 0.7, which the closing note states.
TEST(Sweep, TwoToneBumpsCorrelatedColourBeatsMoments) {
  const auto e =
      sweepErrors(SurfaceKind::TwoToneBumps, 96, 0.8f, {{0, 90}}, {{0, 90}}, {Variant::Moments, Variant::Full});
  ASSERT_FALSE(e.empty());
  for (double size : kComparedSizes)
    EXPECT_LT(e.at({size, Variant::Full}), 0.8 * e.at({size, Variant::Moments})) << size;
  EXPECT_LT(e.at({8.0, Variant::Full}), 0.6 * e.at({8.0, Variant::Moments}));
}

// 45-degree grooves lit at 12 degrees across the ridges: most of each lit facet lies in the
// next ridge's shadow, which the coarsest LOD (flat) loses and the horizon map restores.
// And the grooves' normals keep one angle from their mean (kurtosis 1, which one lobe
// cannot hold): the quadrature's two lobes and the diffuse's mixture over them
// (ShadingOptions::kurtosis_nodes) bring V5 nearer the reference than the Gaussian's nodes
// at every size (the same asset and references, swept again with the Gaussian's; measured
// 0.86, 0.78, 0.75 and 0.72 of its mean error at 64, 32, 16 and 8 px).
TEST(Sweep, VGroovesHorizonBeatsMomentsAtGrazingLight) {
  test::TempDir dir;
  SweepOptions o;
  o.asset = buildAsset(dir, SurfaceKind::VGrooves, 16, 0.3f);
  o.cache = dir.file("references");
  o.sizes = {64, 32, 16, 8};
  o.views = {{0, 90}, {90, 40}};
  o.lights = {{0, 12}};
  o.max_res = 64;
  o.images = false;
  o.variants = {Variant::Moments, Variant::MomentsHorizon, Variant::Full};
  o.out = dir.file("sweep");
  auto chosen = runSweep(device(), o);
  ASSERT_TRUE(chosen) << chosen.error().message;
  o.variants = {Variant::Full};
  o.shading.kurtosis_nodes = false;
  o.out = dir.file("gaussian-nodes");
  auto gaussian = runSweep(device(), o);
  ASSERT_TRUE(gaussian) << gaussian.error().message;
  const auto e = meanErrors(chosen.value()), g = meanErrors(gaussian.value());
  for (double size : kComparedSizes) {
    EXPECT_LT(e.at({size, Variant::MomentsHorizon}), 0.8 * e.at({size, Variant::Moments})) << size;
    std::printf("v-grooves %g px V5: kurtosis nodes %.4f, Gaussian nodes %.4f\n", size, e.at({size, Variant::Full}),
                g.at({size, Variant::Full}));
    EXPECT_LT(e.at({size, Variant::Full}), 0.92 * g.at({size, Variant::Full})) << size;
  }
}

// A mesh wound and normalled inside out (as some scans are): the reference turns its
// normals to the viewer, and so must the bake, toward the coarse surface; else the maps'
// mean normals point into the object and every map-based variant renders it black. The
// inside-out asset must render as the same mesh the right way out does: the same errors for
// every variant (measured equal to 6 digits; 1% allows for rounding in the flipped frames).
TEST(Sweep, InsideOutMeshShadesWithItsMaps) {
  test::TempDir dir;
  GenOptions g;
  g.resolution = 48;
  const Mesh outside = generateSurface(SurfaceKind::BumpySphere, g);
  Mesh inside = outside;
  for (glm::uvec3& t : inside.triangles) std::swap(t.y, t.z);
  for (glm::vec3& n : inside.normals) n = -n;
  std::map<std::string, std::map<std::pair<double, Variant>, double>> errors;
  for (const auto& [name, mesh] : {std::pair<std::string, const Mesh&>{"outside", outside}, {"inside", inside}}) {
    ASSERT_TRUE(writePly(mesh, dir.file(name + ".ply")));
    BuildOptions o;
    o.mesh = dir.file(name + ".ply");
    o.output = dir.file(name + ".aplod");
    o.lod.hausdorff_samples = 20000;
    o.pixel_error = 0.5;  // coarse levels at both sizes below (at the default, 48 px is the full mesh's)
    o.device = device();
    ASSERT_TRUE(aplod::buildAsset(o));
    SweepOptions so;
    so.asset = o.output;
    so.out = dir.file(name + "-sweep");
    so.sizes = {48, 16};
    so.views = {{30, 40}};
    so.lights = {{60, 50}};
    so.max_res = 48;
    so.images = false;
    so.variants = {Variant::Coarse, Variant::Moments};
    auto report = runSweep(device(), so);
    ASSERT_TRUE(report) << report.error().message;
    errors[name] = meanErrors(report.value());
  }
  for (double size : {48.0, 16.0})
    for (Variant v : {Variant::Coarse, Variant::Moments}) {
      const double in = errors["inside"].at({size, v}), out = errors["outside"].at({size, v});
      std::cout << size << " px " << variantId(v) << ": inside out " << in << ", right way out " << out << "\n";
      EXPECT_NEAR(in, out, 0.01 * out) << size << " px " << variantId(v);  // black would be an error near 1
    }
  // And the maps do their work on it: the moments beat the coarse normals.
  for (double size : {48.0, 16.0})
    EXPECT_LT(errors["inside"].at({size, Variant::Moments}), errors["inside"].at({size, Variant::Coarse})) << size;
}

// DESIGN 4.5: a clamp a user can hit warns once. Normal moments whose E[n_x^2] sits below
// E[n_x]^2 (as too coarse a storage could leave them) make the slope covariance indefinite:
// the sweep counts the pixels it clamped, per row in sweep.csv and in one warning line.
TEST(Sweep, ClampedCovariancesAreCountedAndWarnedOnce) {
  test::TempDir dir;
  SweepOptions o;
  o.asset = buildAsset(dir, SurfaceKind::BumpySphere, 32);
  o.out = dir.file("sweep");
  auto built = readAsset(o.asset);
  ASSERT_TRUE(built);
  o.sizes = {0.9 * built.value().manifest.lods.back().switch_size_px};  // the coarsest LOD, with its maps
  o.views = {{30, 40}};
  o.lights = {{60, 50}};
  o.max_res = 32;
  o.images = false;
  o.variants = {Variant::Moments};
  std::vector<std::string> lines;
  o.log = [&](const std::string& line) { lines.push_back(line); };
  auto clean = runSweep(device(), o);
  ASSERT_TRUE(clean) << clean.error().message;
  EXPECT_EQ(clean.value().clamped_covariances, 0u) << "maps as baked: nothing to clamp";
  const int lod = clean.value().rows.front().lod;
  ASSERT_GT(lod, 0);

  // Every texel's covariance along its stored frame's tangent (prefilter/storage.h) lowered
  // by 0.2: negative wherever the normals' spread there is under 0.2 (everywhere on these
  // bumps).
  auto asset = readAsset(o.asset);
  ASSERT_TRUE(asset);
  const AssetLod& l = asset.value().manifest.lods[static_cast<size_t>(lod)];
  const MapEntry* entry = test::findMap(l, MapKind::NormalMoments);
  ASSERT_TRUE(entry);
  const std::string path = (std::filesystem::path(o.asset) / entry->file).string();
  auto file = readMapFile(path, entry->channels);
  ASSERT_TRUE(file) << file.error().message;
  ASSERT_EQ(entry->channels[4], "s.tt");
  for (MapLevel& level : file.value().levels)
    for (size_t t = 0; t < level.texels.size(); t += static_cast<size_t>(level.channels))
      level.texels[t + 4] -= 0.2f * level.texels[t];  // channel 4: s.tt; 0: coverage
  ASSERT_TRUE(writeMapFile(path, file.value().levels, entry->channels, file.value().half));
  test::recordFilesAgain(o.asset);

  lines.clear();
  o.cache = dir.file("sweep/reference-cache");
  auto clamped = runSweep(device(), o);
  ASSERT_TRUE(clamped) << clamped.error().message;
  const size_t count = clamped.value().clamped_covariances;
  EXPECT_GT(count, 0u);
  const auto warnings =
      std::count_if(lines.begin(), lines.end(), [](const std::string& line) { return line.rfind("warning:", 0) == 0; });
  EXPECT_EQ(warnings, 1) << "warned once";
  size_t in_csv = 0;
  for (const auto& row : readCsv(clamped.value().csv)) in_csv += std::stoul(row.at("clamped_covariances"));
  EXPECT_EQ(in_csv, count);
}

// Where Chromium is installed: the report renders headless into a screenshot with more
// than a blank page's worth of structure (plots, tables and strips drawn).
TEST(Sweep, ReportRendersInChromium) {
  std::string browser;
  for (const char* name : {"chromium", "chromium-browser"})
    for (const char* dir : {"/usr/bin/", "/usr/local/bin/"})
      if (std::filesystem::exists(std::string(dir) + name)) browser = std::string(dir) + name;
  if (browser.empty()) GTEST_SKIP() << "Chromium is not installed (Debian package chromium): no screenshot";
  test::TempDir dir;
  const SweepOptions o = twoToneReport(dir);
  auto report = runSweep(device(), o);
  ASSERT_TRUE(report) << report.error().message;
  const std::string shot = dir.file("shot.png");
  // Headless without a network: no first-run, background or update traffic (docs/DEPENDENCIES.md, pitfall 14).
  const std::string command = "'" + browser +
                              "' --headless --no-sandbox --disable-gpu --no-first-run --disable-background-networking "
                              "--disable-component-update --disable-sync --user-data-dir='" +
                              dir.file("profile") + "' --hide-scrollbars --window-size=1200,1600 --screenshot='" +
                              shot + "' 'file://" + report.value().html + "' > '" + dir.file("chromium.log") + "' 2>&1";
  ASSERT_EQ(std::system(command.c_str()), 0) << test::readAll(dir.file("chromium.log"));
  auto in = OIIO::ImageInput::open(shot);
  ASSERT_TRUE(in) << "no screenshot";
  const OIIO::ImageSpec spec = in->spec();
  EXPECT_EQ(spec.width, 1200);
  std::vector<unsigned char> pixels(static_cast<size_t>(spec.width) * spec.height * spec.nchannels);
  ASSERT_TRUE(in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::UINT8, pixels.data()));
  // A page of text, plots and images: many pixels far from the white background.
  size_t inked = 0;
  for (size_t i = 0; i + 2 < pixels.size(); i += spec.nchannels)
    inked += pixels[i] + pixels[i + 1] + pixels[i + 2] < 600;
  EXPECT_GT(inked, pixels.size() / spec.nchannels / 50) << "the page looks blank";

  // Every picture the page references loads in Chromium, the strips magnified (at least 256
  // pixels tall) and a panel per level: a copy of the page beside it with a script that
  // writes what loaded into the DOM Chromium dumps after the load event.
  std::string page = test::readAll(report.value().html);
  const std::string probe =
      "<script>addEventListener('load',()=>{const i=[...document.images];const b=document.body;"
      "b.dataset.images=i.length;b.dataset.broken=i.filter(x=>!x.complete||x.naturalWidth==0).length;"
      "b.dataset.tallStrips=[...document.querySelectorAll('.strip img')].filter(x=>x.naturalHeight>=256).length;"
      "b.dataset.strips=document.querySelectorAll('.strip img').length;"
      "b.dataset.panels=document.querySelectorAll('section.panel').length;});</script>";
  page.insert(page.rfind("</body>"), probe);
  const std::string probed = (std::filesystem::path(report.value().html).parent_path() / "probe.html").string();
  { std::ofstream(probed) << page; }
  const std::string dump = dir.file("dom.html");
  const std::string dom_command = "'" + browser +
                                  "' --headless --no-sandbox --disable-gpu --no-first-run "
                                  "--disable-background-networking --disable-component-update --disable-sync "
                                  "--user-data-dir='" +
                                  dir.file("profile") + "' --dump-dom 'file://" + probed + "' > '" + dump + "' 2> '" +
                                  dir.file("chromium.log") + "'";
  ASSERT_EQ(std::system(dom_command.c_str()), 0) << test::readAll(dir.file("chromium.log"));
  const std::string dom = test::readAll(dump);
  auto attribute = [&](const std::string& name) {
    const size_t at = dom.find("data-" + name + "=\"");
    return at == std::string::npos ? -1 : std::stoi(dom.substr(at + name.size() + 7));
  };
  auto asset = readAsset(o.asset);
  ASSERT_TRUE(asset);
  const int images = attribute("images");
  EXPECT_GT(images, 0) << dom.substr(0, 2000);
  EXPECT_EQ(attribute("broken"), 0) << "every image loads";
  EXPECT_EQ(attribute("strips"), static_cast<int>(o.sizes.size() * o.views.size() * o.lights.size()));
  EXPECT_EQ(attribute("tall-strips"), attribute("strips")) << "every strip magnified to 256 pixels or more";
  EXPECT_EQ(attribute("panels"), static_cast<int>(asset.value().manifest.lods.size()));
}

TEST(Sweep, BadInputNamesTheProblem) {
  test::TempDir dir;
  SweepOptions o;
  o.asset = dir.file("missing.aplod");
  o.out = dir.file("sweep");
  auto r = runSweep(device(), o);
  ASSERT_FALSE(r);
  EXPECT_THAT(r.error().message, HasSubstr("missing.aplod"));
  EXPECT_FALSE(std::filesystem::exists(dir.file("sweep/sweep.csv")));
}

}  // namespace
}  // namespace aplod
