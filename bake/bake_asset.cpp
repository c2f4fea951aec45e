#include "bake/bake_asset.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "asset/map_file.h"
#include "atlas/atlas.h"
#include "bake/map_memory.h"
#include "prefilter/storage.h"
#include "util/check.h"
#include "util/memory.h"

namespace aplod {

namespace {

std::string figure(double x) {
  char text[32];
  std::snprintf(text, sizeof text, "%.3g", x);
  return text;
}

std::string selectionText(const BakeOptions& o) {
  switch (o.selection) {
    case BakeOptions::Selection::Auto:
      return "auto";
    case BakeOptions::Selection::All:
      return "all";
    case BakeOptions::Selection::List:
      break;
  }
  std::string list;
  for (MapKind kind : kMapKinds)
    if (o.list.has(kind)) list += (list.empty() ? "" : ",") + std::string(mapName(kind));
  return list;
}

// Bakes LOD i with its maps held to `budget` bytes on a GPU (0: no limit). Where the kept
// maps at its atlas take more, its atlas is packed again at texels coarser by the square
// root of the excess (and 5% more at each further try) and baked with the decisions map
// selection made at the first; where the charts and their gutters alone fill more than the
// budget allows, or it would take texels more than kMaxBudgetTexelScale coarser, no map is
// baked, each says why, and the level keeps its first atlas. Updates `coarse`'s UVs and
// l.atlas.
BakedLod bakeWithinBudget(const FineSurface& fine, Mesh& coarse, AssetLod& l, BakeOptions o, uint64_t budget,
                          int max_atlas) {
  o.max_map_bytes = budget;
  l.max_map_bytes = budget;
  l.budget_texel_scale = 1;
  const double first_texel = l.atlas->texel_size;
  const AtlasStats first_atlas = *l.atlas;
  const std::vector<glm::vec2> first_uvs = coarse.corner_uvs;
  size_t selection_rays = 0;
  for (int attempt = 0;; ++attempt) {
    BakedLod baked = bakeLod(fine, coarse, l.atlas->width, l.atlas->height, l.error, o);
    baked.rays += selection_rays;
    if (baked.over_budget_bytes == 0) return baked;
    selection_rays = baked.rays;
    o.decided = baked.decisions;
    AtlasOptions a;
    a.max_size = max_atlas;
    a.gutter = l.gutter;
    a.texel_size =
        l.atlas->texel_size * std::sqrt(double(baked.over_budget_bytes) / double(budget)) * std::pow(1.05, attempt);
    Mesh trial = coarse;
    const AtlasStats packed = buildAtlas(trial, a);
    const bool smaller = uint64_t(packed.width) * packed.height < uint64_t(l.atlas->width) * l.atlas->height;
    const double scale = packed.texel_size / first_texel;
    if (!smaller || attempt == 16 || scale > kMaxBudgetTexelScale) {
      // No atlas within reach holds the charts: bake nothing, and say what the maps would take.
      const std::string why =
          scale > kMaxBudgetTexelScale && smaller
              ? "over --max-map-bytes: the maps would need texels " + figure(scale) +
                    "x coarser than the level needs (" + memoryText(budget) + " on a GPU), and beyond " +
                    figure(kMaxBudgetTexelScale) + "x coarser maps shade worse than none"
              : "over --max-map-bytes: the kept maps of the smallest atlas the charts pack into (" +
                    std::to_string(l.atlas->width) + "x" + std::to_string(l.atlas->height) + ") take " +
                    memoryText(baked.over_budget_bytes) + " on a GPU, the budget is " + memoryText(budget);
      for (MapDecision& d : baked.decisions)
        if (d.keep) d.keep = false, d.over_budget = true, d.what = why;
      baked.kept = MapSet::none();
      baked.over_budget_bytes = 0;
      coarse.corner_uvs = first_uvs;
      l.atlas = first_atlas;
      l.budget_texel_scale = 1;
      return baked;
    }
    coarse = std::move(trial);
    l.atlas = packed;
    l.budget_texel_scale = scale;
  }
}

// Bakes LOD i into `temp` and records it in `l`; returns the console line.
Result<std::string> bakeOne(const std::string& source, const FineSurface& fine, Mesh& coarse, int i, AssetLod& l,
                            const BakeOptions& o, uint64_t budget, int max_atlas, const std::filesystem::path& temp) {
  l.maps.clear();
  l.skipped.clear();
  BakeOptions with_gutter = o;
  with_gutter.gutter = o.empty_gutters ? 0 : l.gutter;  // the atlas's: the gutters hold the surface continued
  BakedLod baked = bakeWithinBudget(fine, coarse, l, with_gutter, budget, max_atlas);
  const AtlasStats& atlas = *l.atlas;
  if (baked.refused_bytes > 0) {
    MapSet kept = MapSet::none();
    for (const MapDecision& d : baked.decisions) kept.set(d.kind, d.keep);
    return mapMemoryError(source, i, atlas, kept, baked.refused_bytes, o.max_memory - o.map_memory, o.max_memory);
  }
  const bool measured = o.selection == BakeOptions::Selection::Auto;
  std::string kept, skipped;
  for (const MapDecision& d : baked.decisions) {
    const std::string name(mapName(d.kind));
    const std::string why = d.over_budget ? " (over --max-map-bytes)"
                            : measured
                                ? " (" + figure(d.measured) + (d.keep ? " >= " : " < ") + figure(d.threshold) + ")"
                                : "";
    if (!d.keep) {
      SkippedMap s{name,
                   d.over_budget ? d.what
                   : measured    ? "below the threshold: " + d.what
                                 : "not asked for (--maps " + selectionText(o) + ")",
                   {},
                   {}};
      if (measured) s.measured = d.measured, s.threshold = d.threshold;
      l.skipped.push_back(std::move(s));
      skipped += (skipped.empty() ? "" : ", ") + name + why;
      continue;
    }
    const size_t k = static_cast<size_t>(d.kind);
    const int azimuths = o.horizon_azimuths;
    MapLevel level0{atlas.width, atlas.height, channelCount(d.kind, azimuths), std::move(baked.level0[k])};
    baked.level0[k] = {};
    std::vector<MapLevel> levels = mipChain(std::move(level0));
    if (d.kind == MapKind::NormalMoments)  // prefilter/storage.h: the covariance about E[n]
      convertTexels(levels, 10, encodeNormalMoments);
    MapEntry e{name,
               mapFileName(i, d.kind),
               storedChannelNames(d.kind, azimuths),
               storedPrecision(d.kind, azimuths),
               static_cast<int>(levels.size()),
               {},
               {}};
    if (measured) e.measured = d.measured, e.threshold = d.threshold;
    // The 8-bit channels as the steps the file's half channels hold exactly (prefilter/storage.h);
    // the writer rounds the half ones itself.
    std::vector<bool> half;
    for (Precision p : e.precision) half.push_back(storedAsHalf(p));
    for (size_t c = 0; c < e.precision.size(); ++c)
      if (isEightBit(e.precision[c]))
        for (MapLevel& level : levels)
          for (size_t t = c; t < level.texels.size(); t += e.precision.size())
            level.texels[t] = quantize(e.precision[c], level.texels[t]);
    if (auto ok = writeMapFile((temp / e.file).string(), levels, e.channels, half); !ok) return ok.error();
    l.maps.push_back(std::move(e));
    kept += (kept.empty() ? "" : ", ") + name + why;
  }
  l.bake = BakeStats{baked.samples, baked.misses, baked.rays, baked.seconds};
  std::string line =
      "lod " + std::to_string(i) + ": " + std::to_string(atlas.width) + "x" + std::to_string(atlas.height) + ", ";
  if (l.budget_texel_scale > 1 && !kept.empty())
    line += "texels " + figure(l.budget_texel_scale) + "x coarser to keep the maps within " + memoryText(budget) + ", ";
  if (baked.samples > 0) {
    line += std::to_string(baked.samples) + " samples";
    if (baked.misses > 0) line += " (" + std::to_string(baked.misses) + " missed the full mesh: coverage holes)";
    line += ", ";
  }
  line += std::to_string(baked.rays) + " rays, " + figure(baked.seconds) + " s; kept " +
          (kept.empty() ? "no map" : kept) + "; skipped " + (skipped.empty() ? "none" : skipped);
  return line;
}

}  // namespace

BakeParameters bakeParameters(const BakeOptions& o) {
  return {o.samples, o.horizon_azimuths, o.horizon_samples, o.horizon_steps,
          o.cage,    o.horizon_radius,   selectionText(o),  kSelectionThreshold};
}

std::string mapFileName(int lod, MapKind kind) {
  return "lod_" + std::to_string(lod) + "_" + std::string(mapName(kind)) + ".exr";
}

Result<void> bakeAssetMaps(const std::shared_ptr<EmbreeDevice>& device, std::vector<Mesh>& meshes,
                           const BakeOptions& options, const std::string& folder, AssetManifest& manifest,
                           const MapBudget& budget, const BakeLogFn& log) {
  CHECK(!meshes.empty());
  CHECK_EQ(meshes.size(), manifest.lods.size());
  auto fine = FineSurface::build(device, meshes[0]);
  if (!fine) return fine.error();
  manifest.bake = bakeParameters(options);
  // Progress by level-0 texels, the bake's work.
  double total = 0, done = 0;
  for (size_t i = 1; i < manifest.lods.size(); ++i)
    if (manifest.lods[i].atlas) total += double(manifest.lods[i].atlas->width) * manifest.lods[i].atlas->height;
  // With a whole-asset budget, the coarsest first: what it leaves goes to the finer ones.
  const size_t n = manifest.lods.size();
  int64_t left = 0;
  if (budget.max_asset_bytes > 0) {
    left = static_cast<int64_t>(budget.max_asset_bytes);
    for (const AssetLod& l : manifest.lods) left -= static_cast<int64_t>(l.meshGpuBytes());
  }
  for (size_t step = 1; step < n; ++step) {
    const size_t i = budget.max_asset_bytes > 0 ? n - step : step;
    AssetLod& l = manifest.lods[i];
    CHECK(l.atlas && meshes[i].hasUvs());  // every coarse LOD has its atlas before the bake
    const double texels = double(l.atlas->width) * l.atlas->height;
    BakeOptions o = options;
    o.progress = [&](double f) { reportProgress(options.progress, (done + f * texels) / std::max(total, 1.0)); };
    uint64_t cap = i < budget.max_map_bytes.size() ? budget.max_map_bytes[i] : 0;
    if (budget.max_asset_bytes > 0) {
      // An equal share of what is left (at least a byte: a budget spent already keeps no map).
      const uint64_t share = static_cast<uint64_t>(std::max<int64_t>(1, left / static_cast<int64_t>(n - step)));
      cap = cap > 0 ? std::min(cap, share) : share;
    }
    if (l.switch_size_px < budget.no_maps_below_px) {
      l.maps.clear();
      l.skipped.clear();
      l.bake.reset();
      const std::string why = "used only below " + figure(budget.no_maps_below_px) + " px (--no-maps-below)";
      for (MapKind kind : kMapKinds) l.skipped.push_back({std::string(mapName(kind)), why, {}, {}});
      if (log)
        log("lod " + std::to_string(i) + ": no maps: used at " + figure(l.switch_size_px) +
            " px and below, under --no-maps-below " + figure(budget.no_maps_below_px));
      done += texels;
      continue;
    }
    auto line =
        bakeOne(meshes[0].source, fine.value(), meshes[i], static_cast<int>(i), l, o, cap, budget.max_atlas, folder);
    if (!line) return line.error();
    left -= static_cast<int64_t>(l.mapGpuBytes());
    if (log) log(line.value());
    done += texels;
  }
  if (device->errorCount() > 0) return Error{"Embree reported an error during the bake: " + device->lastError()};
  return {};
}

}  // namespace aplod
