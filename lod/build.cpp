#include "lod/build.h"

#include <filesystem>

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

// Until the bake exists, every coarse LOD says why it has no maps.
void skipAllMaps(AssetLod& l) {
  l.maps.clear();
  l.skipped.clear();
  for (MapKind kind : kMapKinds)
    l.skipped.push_back({std::string(mapName(kind)), "not baked: this version of aplod has no bake stage yet", {}, {}});
}

void makeAtlas(AssetLod& l, Mesh& mesh, const BuildOptions& o, double pixel_error) {
  AtlasOptions a;
  a.max_size = o.max_atlas;
  a.gutter = o.gutter;
  a.texel_size = atlasTexelSize(l.error, pixel_error);
  l.atlas = buildAtlas(mesh, a);
  l.gutter = o.gutter;
}

}  // namespace

double atlasTexelSize(double error, double pixel_error) { return error > 0 ? error / pixel_error : 0.0; }

Result<BuildReport> buildAsset(const BuildOptions& o) {
  BuildReport report;
  std::error_code ec;
  if (o.stage == BuildOptions::Stage::Atlas) {
    auto asset = readAsset(o.output);
    if (!asset) return asset.error();
    report.manifest = asset.value().manifest;
    for (size_t i = 1; i < report.manifest.lods.size(); ++i) {
      makeAtlas(report.manifest.lods[i], asset.value().meshes[i], o, report.manifest.pixel_error);
      reportProgress(o.progress, 0.9 * double(i) / report.manifest.lods.size());
    }
    report.manifest.generator = o.generator;
    if (auto ok = writeAsset(o.output, report.manifest, asset.value().meshes, true); !ok) return ok.error();
    return report;
  }

  if (fs::exists(o.output, ec) && !o.force) return fileError(o.output, "already exists (use --force to replace it)");
  if (fs::exists(o.output, ec) && !isAssetFolder(o.output)) return fileError(o.output, "exists and is not an aplod asset; not replacing it");
  LoadOptions load = o.load;
  load.progress = [&](double f) { reportProgress(o.progress, 0.1 * f); };
  auto mesh = loadMesh(o.mesh, load, &report.load);
  if (!mesh) return mesh.error();
  auto hash = sha256File(o.mesh);
  if (!hash) return hash.error();

  LodOptions lod = o.lod;
  lod.progress = [&](double f) { reportProgress(o.progress, 0.1 + 0.8 * f); };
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
  for (size_t i = 0; i < chain.levels.size(); ++i) {
    AssetLod l = describe(chain.levels[i], static_cast<int>(i));
    Mesh& level_mesh = chain.levels[i].mesh;
    if (i > 0) {
      makeAtlas(l, level_mesh, o, m.pixel_error);
      skipAllMaps(l);
    }
    m.lods.push_back(std::move(l));
    meshes.push_back(std::move(level_mesh));
  }
  reportProgress(o.progress, 0.95);
  if (auto ok = writeAsset(o.output, m, meshes, o.force); !ok) return ok.error();
  reportProgress(o.progress, 1.0);
  return report;
}

}  // namespace aplod
