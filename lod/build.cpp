#include "lod/build.h"

#include <algorithm>
#include <filesystem>

#include <glm/geometric.hpp>

#include "lod/memory_budget.h"
#include "lod/sha256.h"
#include "prefilter/texel_moments.h"

namespace aplod {

namespace {

namespace fs = std::filesystem;

AssetLod describe(const LodLevel& level, int index) {
  AssetLod l;
  l.index = index;
  l.mesh = "lod_" + std::to_string(index) + ".ply";
  l.triangles = level.mesh.triangleCount();
  l.vertices = level.mesh.vertexCount();
  l.target = level.target;
  l.hausdorff = level.hausdorff;
  l.error = level.error;
  l.switch_size_px = level.switch_size_px;
  return l;
}

// Without a bake, every coarse LOD says why it has no maps.
void skipAllMaps(AssetLod& l) {
  l.maps.clear();
  l.skipped.clear();
  l.bake.reset();
  for (MapKind kind : kMapKinds) l.skipped.push_back({std::string(mapName(kind)), "not baked (built without the bake stage)", {}, {}});
}

// Writes the asset, baking its maps on the way when there is a bake stage; progress from
// `from` to 1.
Result<void> writeWithMaps(const BuildOptions& o, AssetManifest& m, const std::vector<Mesh>& meshes, bool replace, double from) {
  AssetFilesFn add_files;
  if (o.bake) {
    add_files = [&](const std::string& temp, AssetManifest& manifest) {
      return o.bake(temp, manifest, meshes, [&](double f) { reportProgress(o.progress, from + (1 - from) * f); });
    };
  } else {
    m.bake.reset();
    for (size_t i = 1; i < m.lods.size(); ++i) skipAllMaps(m.lods[i]);
  }
  return writeAsset(o.output, m, meshes, replace, add_files);
}

void makeAtlas(AssetLod& l, Mesh& mesh, const BuildOptions& o, double pixel_error, double full_mean_edge) {
  AtlasOptions a;
  a.max_size = o.max_atlas;
  a.gutter = o.gutter;
  a.texel_size = atlasTexelSize(l.error, pixel_error, full_mean_edge);
  l.atlas = buildAtlas(mesh, a);
  l.gutter = o.gutter;
}

}  // namespace

double atlasTexelSize(double error, double pixel_error, double full_mean_edge) {
  return std::max(error > 0 ? error / pixel_error : 0.0, 0.25 * full_mean_edge);
}

double meanEdgeLength(const Mesh& mesh) {
  double sum = 0;
  for (const glm::uvec3& t : mesh.triangles) {
    const glm::dvec3 a(mesh.positions[t.x]), b(mesh.positions[t.y]), c(mesh.positions[t.z]);
    sum += glm::length(b - a) + glm::length(c - b) + glm::length(a - c);
  }
  return mesh.triangles.empty() ? 0.0 : sum / (3.0 * mesh.triangles.size());
}

Result<BuildReport> buildAsset(const BuildOptions& o) {
  BuildReport report;
  std::error_code ec;
  if (o.stage != BuildOptions::Stage::Simplify) {
    auto asset = readAsset(o.output);
    if (!asset) return asset.error();
    report.manifest = asset.value().manifest;
    std::vector<Mesh>& meshes = asset.value().meshes;
    if (o.stage == BuildOptions::Stage::Atlas) {
      for (size_t i = 1; i < report.manifest.lods.size(); ++i) {
        makeAtlas(report.manifest.lods[i], meshes[i], o, report.manifest.pixel_error, meanEdgeLength(meshes[0]));
        reportProgress(o.progress, 0.2 * double(i) / report.manifest.lods.size());
      }
    } else {
      for (size_t i = 1; i < meshes.size(); ++i)
        if (!meshes[i].hasUvs() || !report.manifest.lods[i].atlas)
          return fileError(o.output, "lod " + std::to_string(i) + " has no atlas to bake into (run --stage atlas first)");
    }
    report.manifest.generator = o.generator;
    if (auto ok = writeWithMaps(o, report.manifest, meshes, true, 0.2); !ok) return ok.error();
    reportProgress(o.progress, 1.0);
    return report;
  }

  if (fs::exists(o.output, ec) && !o.force) return fileError(o.output, "already exists (use --force to replace it)");
  if (fs::exists(o.output, ec) && !isAssetFolder(o.output)) return fileError(o.output, "exists and is not an aplod asset; not replacing it");
  if (const auto bytes = fs::file_size(o.mesh, ec); !ec && o.max_memory > 0 && estimateLoadMemory(bytes) > o.max_memory)
    return fileError(o.mesh, "a " + memoryText(bytes) + " file needs at least " +
                                 memoryText(estimateLoadMemory(bytes)) + " to load, over " +
                                 memoryLimitText(o.max_memory));
  LoadOptions load = o.load;
  load.progress = [&](double f) { reportProgress(o.progress, 0.1 * f); };
  auto mesh = loadMesh(o.mesh, load, &report.load);
  if (!mesh) return mesh.error();
  if (const uint64_t need = estimateMeshMemory(mesh.value(), o.lod.hausdorff_samples);
      o.max_memory > 0 && need > o.max_memory)
    return fileError(o.mesh, std::to_string(mesh.value().triangleCount()) + " triangles need an estimated " +
                                 memoryText(need) + " to simplify and bake, over " + memoryLimitText(o.max_memory) +
                                 "; raise --max-memory or decimate the mesh first");
  auto hash = sha256File(o.mesh);
  if (!hash) return hash.error();

  LodOptions lod = o.lod;
  const double simplified = o.bake ? 0.4 : 0.9;  // the bake takes the rest
  lod.progress = [&](double f) { reportProgress(o.progress, 0.1 + (simplified - 0.1) * f); };
  LodChain chain = buildLodChain(mesh.value(), lod);

  AssetManifest& m = report.manifest;
  m.generator = o.generator;
  m.source = {fs::absolute(o.mesh).lexically_normal().string(), hash.value(), mesh.value().triangleCount(), mesh.value().vertexCount()};
  m.material = mesh.value().material;
  m.sphere = chain.sphere;
  m.pixel_error = o.lod.pixel_error;
  m.simplifier = std::string(simplifierName(o.lod.engine));
  m.hausdorff_samples = chain.hausdorff_samples;
  m.chain_stopped = chain.stopped;
  std::vector<Mesh> meshes;
  const double full_mean_edge = meanEdgeLength(chain.levels[0].mesh);
  for (size_t i = 0; i < chain.levels.size(); ++i) {
    AssetLod l = describe(chain.levels[i], static_cast<int>(i));
    Mesh& level_mesh = chain.levels[i].mesh;
    if (i > 0) makeAtlas(l, level_mesh, o, m.pixel_error, full_mean_edge);
    m.lods.push_back(std::move(l));
    meshes.push_back(std::move(level_mesh));
  }
  reportProgress(o.progress, simplified);
  if (auto ok = writeWithMaps(o, m, meshes, o.force, simplified); !ok) return ok.error();
  reportProgress(o.progress, 1.0);
  return report;
}

}  // namespace aplod
