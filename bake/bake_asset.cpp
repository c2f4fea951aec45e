#include "bake/bake_asset.h"

#include <cstdio>
#include <filesystem>

#include "asset/map_file.h"
#include "bake/map_memory.h"
#include "prefilter/storage.h"
#include "util/check.h"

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

// Bakes LOD i into `temp` and records it in `l`; returns the console line.
Result<std::string> bakeOne(const std::string& source, const FineSurface& fine, const Mesh& coarse, int i, AssetLod& l,
                            const BakeOptions& o, const std::filesystem::path& temp) {
  l.maps.clear();
  l.skipped.clear();
  const AtlasStats& atlas = *l.atlas;
  BakeOptions with_gutter = o;
  with_gutter.gutter = o.empty_gutters ? 0 : l.gutter;  // the atlas's: the gutters hold the surface continued
  BakedLod baked = bakeLod(fine, coarse, atlas.width, atlas.height, l.error, with_gutter);
  if (baked.refused_bytes > 0) {
    MapSet kept = MapSet::none();
    for (const MapDecision& d : baked.decisions) kept.set(d.kind, d.keep);
    return mapMemoryError(source, i, atlas, kept, baked.refused_bytes, o.max_memory - o.map_memory, o.max_memory);
  }
  const bool measured = o.selection == BakeOptions::Selection::Auto;
  std::string kept, skipped;
  for (const MapDecision& d : baked.decisions) {
    const std::string name(mapName(d.kind));
    const std::string why =
        measured ? " (" + figure(d.measured) + (d.keep ? " >= " : " < ") + figure(d.threshold) + ")" : "";
    if (!d.keep) {
      SkippedMap s{name,
                   measured ? "below the threshold: " + d.what : "not asked for (--maps " + selectionText(o) + ")",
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
    const std::vector<MapLevel> levels = mipChain(std::move(level0));
    MapEntry e{name,
               mapFileName(i, d.kind),
               channelNames(d.kind, azimuths),
               storedAsHalf(d.kind) ? "half" : "float",
               static_cast<int>(levels.size()),
               {},
               {}};
    if (measured) e.measured = d.measured, e.threshold = d.threshold;
    if (auto ok = writeMapFile((temp / e.file).string(), levels, e.channels, storedAsHalf(d.kind)); !ok)
      return ok.error();
    l.maps.push_back(std::move(e));
    kept += (kept.empty() ? "" : ", ") + name + why;
  }
  l.bake = BakeStats{baked.samples, baked.misses, baked.rays, baked.seconds};
  std::string line =
      "lod " + std::to_string(i) + ": " + std::to_string(atlas.width) + "x" + std::to_string(atlas.height) + ", ";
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

Result<void> bakeAssetMaps(const std::shared_ptr<EmbreeDevice>& device, const std::vector<Mesh>& meshes,
                           const BakeOptions& options, const std::string& folder, AssetManifest& manifest,
                           const BakeLogFn& log) {
  CHECK(!meshes.empty());
  CHECK_EQ(meshes.size(), manifest.lods.size());
  auto fine = FineSurface::build(device, meshes[0]);
  if (!fine) return fine.error();
  manifest.bake = bakeParameters(options);
  // Progress by level-0 texels, the bake's work.
  double total = 0, done = 0;
  for (size_t i = 1; i < manifest.lods.size(); ++i)
    if (manifest.lods[i].atlas) total += double(manifest.lods[i].atlas->width) * manifest.lods[i].atlas->height;
  for (size_t i = 1; i < manifest.lods.size(); ++i) {
    AssetLod& l = manifest.lods[i];
    CHECK(l.atlas && meshes[i].hasUvs());  // every coarse LOD has its atlas before the bake
    const double texels = double(l.atlas->width) * l.atlas->height;
    BakeOptions o = options;
    o.progress = [&](double f) { reportProgress(options.progress, (done + f * texels) / std::max(total, 1.0)); };
    auto line = bakeOne(meshes[0].source, fine.value(), meshes[i], static_cast<int>(i), l, o, folder);
    if (!line) return line.error();
    if (log) log(line.value());
    done += texels;
  }
  if (device->errorCount() > 0) return Error{"Embree reported an error during the bake: " + device->lastError()};
  return {};
}

}  // namespace aplod
