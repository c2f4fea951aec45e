#include "pipeline/build.h"

#include <algorithm>
#include <filesystem>

#include "asset/asset_folder.h"
#include "bake/map_memory.h"
#include "pipeline/memory_model.h"

namespace aplod {

namespace {

namespace fs = std::filesystem;

AssetLod describe(const LodLevel& level, int index, const BoundingSphere& sphere, double pixel_error) {
  AssetLod l;
  l.index = index;
  l.mesh = "lod_" + std::to_string(index) + ".ply";
  l.triangles = level.mesh.triangleCount();
  l.vertices = level.mesh.vertexCount();
  l.target = level.target;
  l.hausdorff = level.hausdorff;
  l.error = level.error;
  l.switch_size_px = index == 0 ? kExactSwitchSize : switchSize(level.error, sphere, pixel_error);
  return l;
}

// Without a bake, every coarse LOD says why it has no maps.
void skipAllMaps(AssetLod& l) {
  l.maps.clear();
  l.skipped.clear();
  l.bake.reset();
  for (MapKind kind : kMapKinds)
    l.skipped.push_back({std::string(mapName(kind)), "not baked (built without the bake stage)", {}, {}});
}

// The bake's options under the build's memory budget: what the held memory leaves of
// --max-memory goes to each LOD's maps. With the maps known before the bake (all, a list),
// every LOD is checked here, before anything is baked.
Result<BakeOptions> budgetedBake(const BuildOptions& o, const AssetManifest& m, const Mesh& full) {
  BakeOptions bake = o.bake;
  bake.max_memory = o.max_memory;
  bake.map_memory = 0;
  if (o.max_memory == 0) return bake;
  const uint64_t held = estimateHeldMemory(full);
  if (held >= o.max_memory)
    return Error{(full.source.empty() ? "" : full.source + ": ") + "the full mesh (" +
                 std::to_string(full.triangleCount()) + " triangles) needs an estimated " + memoryText(held) +
                 " to bake, over " + memoryLimitText(o.max_memory)};
  bake.map_memory = o.max_memory - held;
  if (bake.selection == BakeOptions::Selection::Auto) return bake;
  MapSet kept = bake.selection == BakeOptions::Selection::All ? MapSet{} : bake.list;
  if (kept.has(MapKind::ColorNormal)) kept.set(MapKind::Color, true);  // as bakeLod decides
  for (size_t i = 1; i < m.lods.size(); ++i) {
    if (!m.lods[i].atlas) continue;
    const AtlasStats& atlas = *m.lods[i].atlas;
    const uint64_t bytes = estimateMapMemory(atlas.width, atlas.height, keptChannels(kept, bake.horizon_azimuths));
    if (bytes > bake.map_memory)
      return mapMemoryError(full.source, static_cast<int>(i), atlas, kept, bytes, held, o.max_memory);
  }
  return bake;
}

// The bytes each level's maps may take (BuildOptions::max_map_bytes for each LOD).
MapBudget mapBudget(const BuildOptions& o, const AssetManifest& m) {
  MapBudget budget;
  budget.max_atlas = o.max_atlas;
  budget.max_asset_bytes = o.max_asset_bytes;
  budget.no_maps_below_px = o.no_maps_below_px;
  budget.max_map_bytes.assign(m.lods.size(), 0);
  for (size_t i = 1; i < m.lods.size() && !o.max_map_bytes.empty(); ++i) {
    const BuildOptions::MapBytes& b = o.max_map_bytes[std::min(i - 1, o.max_map_bytes.size() - 1)];
    budget.max_map_bytes[i] =
        b.bytes > 0 ? b.bytes
                    : static_cast<uint64_t>(std::ceil(b.of_full_mesh * static_cast<double>(m.lods[0].meshGpuBytes())));
  }
  return budget;
}

// Writes the asset, baking its maps on the way when there is a bake (which may pack a
// level's atlas again to fit its budget: the meshes are written after it); progress from
// `from` to 1.
Result<void> writeWithMaps(const BuildOptions& o, AssetManifest& m, std::vector<Mesh>& meshes, bool replace,
                           double from, StageClock& clock) {
  const ExtraFiles extra = o.stage != BuildOptions::Stage::Simplify ? ExtraFiles::Keep
                           : o.force_delete_extra                   ? ExtraFiles::Delete
                                                                    : ExtraFiles::Refuse;
  auto transaction = AssetTransaction::begin(o.output, replace, extra);
  if (!transaction) return transaction.error();
  if (o.device) {
    auto bake = budgetedBake(o, m, meshes[0]);
    if (!bake) return bake.error();
    bake.value().progress = [&](double f) { reportProgress(o.progress, from + (1 - from) * f); };
    if (auto ok = bakeAssetMaps(o.device, meshes, bake.value(), transaction.value().temporaryFolder(), m,
                                mapBudget(o, m), o.bake_log);
        !ok)
      return ok;
  } else {
    m.bake.reset();
    for (size_t i = 1; i < m.lods.size(); ++i) skipAllMaps(m.lods[i]);
  }
  clock.lap("bake");
  if (auto ok = transaction.value().writeMeshes(m, meshes); !ok) return ok;
  auto committed = transaction.value().commit(m);
  clock.lap("write");
  return committed;
}

// The atlas's texels are as fine as a pixel where the level is first used: at its measured
// switch size that is its error over tau; at a given one, the sphere's diameter over it;
// or as --texel-density says.
void makeAtlas(AssetLod& l, Mesh& mesh, const BuildOptions& o, const AssetManifest& m, double full_mean_edge) {
  AtlasOptions a;
  a.max_size = o.max_atlas;
  a.gutter = o.gutter;
  const double texel_error = m.switch_sizes_given ? 2 * m.sphere.radius * m.pixel_error / l.switch_size_px : l.error;
  a.texel_size = atlasTexelSize(texel_error, m.pixel_error, full_mean_edge);
  if (!o.texel_density.empty())
    a.texel_size = 1 / o.texel_density[std::min(static_cast<size_t>(l.index) - 1, o.texel_density.size() - 1)];
  l.atlas = buildAtlas(mesh, a);
  l.gutter = o.gutter;
}

// --stage atlas and --stage bake: from the asset's LOD meshes.
Result<BuildReport> rebuildFromAsset(const BuildOptions& o) {
  BuildReport report;
  StageClock clock;
  auto asset = readAsset(o.output);
  if (!asset) return asset.error();
  clock.lap("read");
  report.manifest = asset.value().manifest;
  std::vector<Mesh>& meshes = asset.value().meshes;
  if (o.stage == BuildOptions::Stage::Atlas) {
    for (size_t i = 1; i < report.manifest.lods.size(); ++i) {
      makeAtlas(report.manifest.lods[i], meshes[i], o, report.manifest, meanEdgeLength(meshes[0]));
      reportProgress(o.progress, 0.2 * double(i) / report.manifest.lods.size());
    }
    clock.lap("atlas");
  } else {
    for (size_t i = 1; i < meshes.size(); ++i)
      if (!meshes[i].hasUvs() || !report.manifest.lods[i].atlas)
        return fileError(o.output, "lod " + std::to_string(i) + " has no atlas to bake into (run --stage atlas first)");
  }
  report.manifest.generator = o.generator;
  report.manifest.build_options = o.build_options;
  if (auto ok = writeWithMaps(o, report.manifest, meshes, true, 0.2, clock); !ok) return ok.error();
  reportProgress(o.progress, 1.0);
  report.stages = clock.stages();
  return report;
}

// The cleaned full mesh, refused before it is loaded or simplified when its estimated
// memory exceeds --max-memory.
Result<Mesh> loadWithinBudget(const BuildOptions& o, LoadReport& report) {
  std::error_code ec;
  if (const auto bytes = fs::file_size(o.mesh, ec); !ec && o.max_memory > 0 && estimateLoadMemory(bytes) > o.max_memory)
    return fileError(o.mesh, "a " + memoryText(bytes) + " file needs at least " +
                                 memoryText(estimateLoadMemory(bytes)) + " to load, over " +
                                 memoryLimitText(o.max_memory));
  LoadOptions load = o.load;
  load.hash = true;                // the manifest records the source's SHA-256, from the bytes read here
  load.max_memory = o.max_memory;  // each texture from its header, before it is decoded
  load.progress = [&](double f) { reportProgress(o.progress, 0.1 * f); };
  auto mesh = loadMesh(o.mesh, load, &report);
  if (!mesh) return mesh.error();
  if (const uint64_t need = estimateMeshMemory(mesh.value(), o.lod.hausdorff_samples);
      o.max_memory > 0 && need > o.max_memory)
    return fileError(o.mesh, std::to_string(mesh.value().triangleCount()) + " triangles need an estimated " +
                                 memoryText(need) + " to simplify and bake, over " + memoryLimitText(o.max_memory) +
                                 "; raise --max-memory or decimate the mesh first");
  return mesh;
}

}  // namespace

Result<BuildReport> buildAsset(const BuildOptions& o) {
  if (o.stage != BuildOptions::Stage::Simplify) return rebuildFromAsset(o);
  BuildReport report;
  std::error_code ec;
  if (fs::exists(o.output, ec) && !o.force) return fileError(o.output, "already exists (use --force to replace it)");
  if (fs::exists(o.output, ec) && !isAssetFolder(o.output))
    return fileError(o.output, "exists and is not an aplod asset; not replacing it");
  StageClock clock;
  auto mesh = loadWithinBudget(o, report.load);
  if (!mesh) return mesh.error();
  clock.lap("load");

  LodOptions lod = o.lod;
  const double simplified = o.device ? 0.4 : 0.9;  // the bake takes the rest
  lod.progress = [&](double f) { reportProgress(o.progress, 0.1 + (simplified - 0.1) * f); };
  LodChain chain = buildLodChain(mesh.value(), lod);
  clock.lap("simplify");

  AssetManifest& m = report.manifest;
  m.generator = o.generator;
  m.build_options = o.build_options;
  m.source = {fs::absolute(o.mesh).lexically_normal().string(),
              report.load.sha256,
              mesh.value().triangleCount(),
              mesh.value().vertexCount(),
              report.load.up,
              o.load.scale};
  m.material = mesh.value().material;
  for (const SurfaceMaterial& f : mesh.value().materials)
    m.materials.push_back({f.name, f.material, {}, {}});  // its texture files: writeMeshes
  m.sphere = chain.sphere;
  m.pixel_error = o.pixel_error;
  m.switch_sizes_given = !o.switch_sizes.empty();
  m.simplifier = std::string(simplifierName(o.lod.engine));
  m.hausdorff_samples = chain.hausdorff_samples;
  m.chain_stopped = chain.stopped;
  if (chain.levels.size() - 1 < o.switch_sizes.size())
    m.chain_stopped += "; " + std::to_string(o.switch_sizes.size() - (chain.levels.size() - 1)) +
                       " of the switch sizes given had no level";
  std::vector<Mesh> meshes;
  const double full_mean_edge = meanEdgeLength(chain.levels[0].mesh);
  for (size_t i = 0; i < chain.levels.size(); ++i) {
    AssetLod l = describe(chain.levels[i], static_cast<int>(i), chain.sphere, m.pixel_error);
    if (i > 0 && i <= o.switch_sizes.size()) l.switch_size_px = o.switch_sizes[i - 1];
    Mesh& level_mesh = chain.levels[i].mesh;
    if (i > 0) makeAtlas(l, level_mesh, o, m, full_mean_edge);
    m.lods.push_back(std::move(l));
    meshes.push_back(std::move(level_mesh));
  }
  clock.lap("atlas");
  reportProgress(o.progress, simplified);
  if (auto ok = writeWithMaps(o, m, meshes, o.force, simplified, clock); !ok) return ok.error();
  reportProgress(o.progress, 1.0);
  report.stages = clock.stages();
  return report;
}

}  // namespace aplod
