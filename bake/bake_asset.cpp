#include "bake/bake_asset.h"

#include <cstdio>
#include <filesystem>

#include "lod/map_file.h"
#include "lod/memory_budget.h"
#include "prefilter/storage.h"

namespace aplod {

namespace {

std::string figure(double x) {
  char text[32];
  std::snprintf(text, sizeof text, "%.3g", x);
  return text;
}

std::string selectionText(const BakeOptions& o) {
  switch (o.selection) {
    case BakeOptions::Selection::Auto: return "auto";
    case BakeOptions::Selection::All: return "all";
    case BakeOptions::Selection::List: break;
  }
  std::string list;
  for (MapKind kind : kMapKinds)
    if (o.list.has(kind)) list += (list.empty() ? "" : ",") + std::string(mapName(kind));
  return list;
}

// The maps `kept` of LOD i of the mesh `source` need `bytes` more than o.map_memory leaves them.
Error mapMemoryError(const std::string& source, int i, const AtlasStats& atlas, const MapSet& kept, uint64_t bytes,
                     const BakeOptions& o) {
  std::string names;
  for (MapKind kind : kMapKinds)
    if (kept.has(kind)) names += (names.empty() ? "" : ", ") + std::string(mapName(kind));
  return Error{(source.empty() ? "" : source + ": ") + "lod " + std::to_string(i) + ": its maps (" + names + ", " +
               std::to_string(atlas.width) + "x" + std::to_string(atlas.height) + " texels) need an estimated " +
               memoryText(bytes) + " on top of the " + memoryText(o.max_memory - o.map_memory) +
               " the build holds, over " + memoryLimitText(o.max_memory) +
               "; lower --max-atlas, keep fewer maps (--maps) or raise --max-memory"};
}

// Bakes LOD i into `temp` and records it in `l`; returns the console line.
Result<std::string> bakeOne(const std::string& source, const FineSurface& fine, const Mesh& coarse, int i, AssetLod& l,
                            const BakeOptions& o, const std::filesystem::path& temp) {
  l.maps.clear();
  l.skipped.clear();
  const AtlasStats& atlas = *l.atlas;
  BakedLod baked = bakeLod(fine, coarse, atlas.width, atlas.height, l.error, o);
  if (baked.refused_bytes > 0) {
    MapSet kept = MapSet::none();
    for (const MapDecision& d : baked.decisions) kept.set(d.kind, d.keep);
    return mapMemoryError(source, i, atlas, kept, baked.refused_bytes, o);
  }
  const bool measured = o.selection == BakeOptions::Selection::Auto;
  std::string kept, skipped;
  for (const MapDecision& d : baked.decisions) {
    const std::string name(mapName(d.kind));
    const std::string why = measured ? " (" + figure(d.measured) + (d.keep ? " >= " : " < ") + figure(d.threshold) + ")" : "";
    if (!d.keep) {
      SkippedMap s{name, measured ? "below the threshold: " + d.what : "not asked for (--maps " + selectionText(o) + ")", {}, {}};
      if (measured) s.measured = d.measured, s.threshold = d.threshold;
      l.skipped.push_back(std::move(s));
      skipped += (skipped.empty() ? "" : ", ") + name + why;
      continue;
    }
    const size_t k = static_cast<size_t>(d.kind);
    const int azimuths = o.horizon_azimuths;
    MapLevel level0{atlas.width, atlas.height, channelCount(d.kind, azimuths), std::move(baked.level0[k])};
    baked.level0[k] = {};
    const std::vector<MapLevel> levels = mipChain(std::move(level0));
    MapEntry e{name, mapFileName(i, d.kind), channelNames(d.kind, azimuths), storedAsHalf(d.kind) ? "half" : "float",
               static_cast<int>(levels.size()), {}, {}};
    if (measured) e.measured = d.measured, e.threshold = d.threshold;
    if (auto ok = writeMapFile((temp / e.file).string(), levels, e.channels, storedAsHalf(d.kind)); !ok) return ok.error();
    l.maps.push_back(std::move(e));
    kept += (kept.empty() ? "" : ", ") + name + why;
  }
  l.bake = BakeStats{baked.samples, baked.misses, baked.rays, baked.seconds};
  std::string line = "lod " + std::to_string(i) + ": " + std::to_string(atlas.width) + "x" + std::to_string(atlas.height) + ", ";
  if (baked.samples > 0) {
    line += std::to_string(baked.samples) + " samples";
    if (baked.misses > 0) line += " (" + std::to_string(baked.misses) + " missed the full mesh: coverage holes)";
    line += ", ";
  }
  line += std::to_string(baked.rays) + " rays, " + figure(baked.seconds) + " s; kept " + (kept.empty() ? "no map" : kept) +
          "; skipped " + (skipped.empty() ? "none" : skipped);
  return line;
}

}  // namespace

BakeParameters bakeParameters(const BakeOptions& o) {
  return {o.samples, o.horizon_azimuths, o.horizon_samples, o.horizon_steps, o.cage, o.horizon_radius, selectionText(o),
          kSelectionThreshold};
}

std::string mapFileName(int lod, MapKind kind) { return "lod_" + std::to_string(lod) + "_" + std::string(mapName(kind)) + ".exr"; }

BakeStageFn makeBakeStage(std::shared_ptr<EmbreeDevice> device, BakeOptions options, BakeLogFn log) {
  return [device = std::move(device), options = std::move(options), log = std::move(log)](
             const std::string& temp, AssetManifest& manifest, const std::vector<Mesh>& meshes, const ProgressFn& progress) -> Result<void> {
    if (meshes.empty()) return Error{"internal: an asset without meshes"};
    // The memory budget: what the held memory leaves of --max-memory goes to each LOD's
    // maps; with the maps known before the bake (all, a list), every LOD is checked first.
    BakeOptions budget = options;
    if (options.max_memory > 0) {
      const uint64_t held = estimateHeldMemory(meshes[0]);
      if (held >= options.max_memory)
        return Error{(meshes[0].source.empty() ? "" : meshes[0].source + ": ") + "the full mesh (" +
                     std::to_string(meshes[0].triangleCount()) + " triangles) needs an estimated " + memoryText(held) +
                     " to bake, over " + memoryLimitText(options.max_memory)};
      budget.map_memory = options.max_memory - held;
      if (options.selection != BakeOptions::Selection::Auto) {
        MapSet kept =
            options.selection == BakeOptions::Selection::All ? MapSet{{true, true, true, true}} : options.list;
        if (kept.has(MapKind::ColorNormal)) kept.set(MapKind::Color, true);  // as bakeLod decides
        for (size_t i = 1; i < manifest.lods.size(); ++i) {
          const AtlasStats* atlas = manifest.lods[i].atlas ? &*manifest.lods[i].atlas : nullptr;
          if (!atlas) continue;
          const uint64_t bytes =
              estimateMapMemory(atlas->width, atlas->height, keptChannels(kept, options.horizon_azimuths));
          if (bytes > budget.map_memory)
            return mapMemoryError(meshes[0].source, static_cast<int>(i), *atlas, kept, bytes, budget);
        }
      }
    }
    auto fine = FineSurface::build(device, meshes[0]);
    if (!fine) return fine.error();
    manifest.bake = bakeParameters(options);
    // Progress by level-0 texels, the bake's work.
    double total = 0, done = 0;
    for (size_t i = 1; i < manifest.lods.size(); ++i)
      if (manifest.lods[i].atlas) total += double(manifest.lods[i].atlas->width) * manifest.lods[i].atlas->height;
    for (size_t i = 1; i < manifest.lods.size(); ++i) {
      AssetLod& l = manifest.lods[i];
      if (!l.atlas || !meshes[i].hasUvs()) return Error{"internal: lod " + std::to_string(i) + " has no atlas to bake into"};
      const double texels = double(l.atlas->width) * l.atlas->height;
      BakeOptions o = budget;
      o.progress = [&](double f) { reportProgress(progress, (done + f * texels) / std::max(total, 1.0)); };
      auto line = bakeOne(meshes[0].source, fine.value(), meshes[i], static_cast<int>(i), l, o, temp);
      if (!line) return line.error();
      if (log) log(line.value());
      done += texels;
    }
    if (device->errorCount() > 0) return Error{"Embree reported an error during the bake: " + device->lastError()};
    return {};
  };
}

}  // namespace aplod
