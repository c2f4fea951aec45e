#include "verify/sweep.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <sstream>

#include <glm/geometric.hpp>

#include "asset/lod_selection.h"
#include "bake/bake_maps.h"
#include "bake/fine_surface.h"
#include "mesh/mesh_io.h"
#include "mesh/texture.h"
#include "util/file_io.h"
#include "util/format.h"
#include "util/memory.h"
#include "util/sha256.h"
#include "verify/image_metrics.h"
#include "verify/reference_cache.h"
#include "verify/reference_renderer.h"
#include "verify/report_html.h"
#include "verify/report_panels.h"
#include "verify/report_strips.h"

namespace aplod {

namespace fs = std::filesystem;

namespace {

std::string csvRow(const SweepRow& r) {
  std::ostringstream s;
  s << floatText(r.size_px) << ',' << floatText(r.view.azimuth) << ',' << floatText(r.view.elevation) << ','
    << floatText(r.light.azimuth) << ',' << floatText(r.light.elevation) << ',' << variantId(r.variant) << ',' << r.lod
    << ',' << r.triangles << ',' << r.map_bytes << ',' << r.interior_pixels << ',' << floatText(r.rel_rmse_interior)
    << ',' << floatText(r.rel_rmse_silhouette) << ',' << floatText(r.max_abs) << ',' << floatText(r.bias) << ','
    << floatText(r.noise_floor) << ',' << floatText(r.frame_ms) << ',' << floatText(r.ref_ms) << ','
    << variantName(r.variant) << ',' << r.spp << ',' << r.silhouette_pixels << ',' << (r.reference_cached ? 1 : 0)
    << ',' << (r.interior_pixels > 0 && r.rel_rmse_interior <= r.noise_floor ? 1 : 0) << ',' << r.clamped_covariances
    << ',' << floatText(r.floor_rmse) << ',' << floatText(r.converged_rmse) << ',' << floatText(r.floor_converged_rmse)
    << ',' << floatText(r.tonemapped_rmse) << ',' << r.converged_rays << ',' << (r.few_pixels ? 1 : 0) << ','
    << (r.interior_pixels == 0 ? 1 : 0) << '\n';
  return s.str();
}

std::string angleText(const Angles& a) { return floatText(a.azimuth) + ":" + floatText(a.elevation); }

// The full mesh the references render: the asset's lods[0] (the source as the build cleaned
// it, texture included), or --source; and what identifies it for the reference cache.
struct FullMesh {
  Mesh mesh;
  std::string hash;
};

Result<FullMesh> fullMesh(const SweepOptions& o, const Asset& asset) {
  FullMesh full;
  if (!o.source.empty()) {
    LoadOptions load;
    load.texture = o.texture;
    load.hash = true;
    load.up = asset.manifest.source.up;  // in the asset's frame, as the build read its source
    load.scale = asset.manifest.source.scale;
    load.max_memory = o.max_memory;
    LoadReport report;
    auto mesh = loadMesh(o.source, load, &report);
    if (!mesh) return mesh.error();
    full.mesh = std::move(mesh).value();
    full.mesh.material = asset.manifest.material;
    full.hash = "source " + report.sha256;
    // The references of another mesh, or of this one at another scale or --up, would be
    // compared with LODs they do not show: a sweep of nothing that reports small errors.
    if (!full.mesh.triangles.empty()) {
      const BoundingSphere s = boundingSphere(full.mesh), a = asset.manifest.sphere;
      const double tolerance = 0.01 * a.radius;  // cleaning may drop stray vertices; a scale or an axis moves far more
      if (!(std::abs(s.radius - a.radius) <= tolerance && glm::length(s.center - a.center) <= tolerance))
        return fileError(o.source, "its bounds (" + describeSphere(s) + ") do not match the asset's (" +
                                       describeSphere(a) + "): another mesh, or another --scale or --up?");
    }
  } else {
    full.mesh = asset.meshes[0];
    full.hash = "asset-lod0 " + asset.manifest.source.sha256;
  }
  // Every texture the reference samples (the main material's, or each face material's: base
  // colour, normal map, roughness and metalness), and each face material's factors: a mesh
  // file hashes the same when its MTL or textures change.
  std::vector<const Texture*> textures{full.mesh.texture.get(), full.mesh.normal_map.texture.get(),
                                       full.mesh.material_maps.roughness.get(), full.mesh.material_maps.metallic.get()};
  for (const SurfaceMaterial& m : full.mesh.materials) {
    textures.insert(textures.end(),
                    {m.texture.get(), m.normal_map.texture.get(), m.maps.roughness.get(), m.maps.metallic.get()});
    full.hash += " material " + std::to_string(m.material.base_color.r) + " " +
                 std::to_string(m.material.base_color.g) + " " + std::to_string(m.material.base_color.b) + " " +
                 std::to_string(m.material.roughness) + " " + std::to_string(m.material.metallic) + " " +
                 std::to_string(m.normal_map.scale);
  }
  if (full.mesh.normal_map) full.hash += " normal scale " + std::to_string(full.mesh.normal_map.scale);
  for (const Texture* texture : textures) {
    if (!texture || texture->path.empty()) continue;
    auto hash = sha256File(texture->path);
    if (hash) full.hash += " texture " + hash.value();
  }
  if (full.mesh.triangles.empty())
    return Error{(o.source.empty() ? o.asset : o.source) + ": the full mesh has no triangles"};
  return full;
}

Result<void> makeFolders(const SweepOptions& o, const std::string& cache) {
  std::error_code ec;
  fs::create_directories(o.out, ec);
  if (ec) return fileError(o.out, "cannot create the output folder: " + ec.message());
  fs::create_directories(cache, ec);
  if (ec) return fileError(cache, "cannot create the reference cache: " + ec.message());
  if (o.images) {
    fs::create_directories(fs::path(o.out) / "images", ec);
    if (ec) return fileError(o.out, "cannot create the images folder: " + ec.message());
  }
  return {};
}

// The reference of one size, view and light: from the cache, else rendered (adaptively
// unless --spp) and stored.
Result<ReferenceRender> reference(const SweepOptions& o, const FineSurface& fine, const FullMesh& full,
                                  const Material& material, const ReferenceCache& cache, const Camera& camera,
                                  double size, const Angles& view, const Angles& light, bool& cached) {
  const glm::dvec3 l = directionFromAngles(light.azimuth, light.elevation);
  const int spp = o.spp > 0 ? o.spp : adaptiveSpp(full.mesh.triangleCount(), size);
  const std::string key = ReferenceCache::key(full.hash, material, camera, view, light, size, o.spp > 0 ? spp : -spp);
  if (std::optional<ReferenceRender> found = cache.find(key, camera)) {
    cached = true;
    return std::move(*found);
  }
  cached = false;
  ReferenceRender ref = o.spp > 0 ? renderReference(fine, material, camera, l, spp)
                                  : renderAdaptiveReference(fine, material, camera, l, spp);
  if (auto written = cache.store(key, ref); !written) return written.error();
  return ref;
}

SweepRow rowOf(const ImageMetrics& m, const ReferenceRender& ref, bool cached) {
  SweepRow row;
  row.interior_pixels = m.interior_pixels;
  row.silhouette_pixels = m.silhouette_pixels;
  row.rel_rmse_interior = m.rel_rmse_interior;
  row.rel_rmse_silhouette = m.rel_rmse_silhouette;
  row.max_abs = m.max_abs;
  row.bias = m.bias;
  row.noise_floor = ref.noise_floor;
  row.ref_ms = ref.ms;
  row.spp = ref.spp;
  row.reference_cached = cached;
  return row;
}

// Where one row set renders: size, view and light; and the floor's errors there.
struct Shot {
  double size = 0;
  Angles view, light;
  double floor_rmse = 0, floor_converged_rmse = 0, exposure = 1;
  int converged = 0;  // n of the converged renders' n x n rays per pixel (0: none)
};

// The camera's window at n x n rays per pixel: the same frame and window, n times finer.
Camera supersampled(Camera c, int n) {
  c.pixel /= n, c.frame *= n, c.x0 *= n, c.y0 *= n, c.width *= n, c.height *= n;
  return c;
}

// The LOD renderer's cast shadow at `rays` x `rays` rays per pixel (one shadow ray per
// sub-pixel of a converged render; SweepOptions::shadow_samples at one ray per pixel).
LodScene::ShadowOptions shadowOptions(const SweepOptions& o, int rays) {
  LodScene::ShadowOptions s;
  s.samples = rays > 1 ? 1 : o.shadow_samples;
  return s;
}

// The floor of LOD `lod`: the cage the bake projected its samples within and the radius it
// searched horizons in (bake/bake_maps.h), and the sweep's footprint samples.
LodScene::FloorOptions floorOptions(const SweepOptions& o, const AssetManifest& manifest, const Mesh& lod_mesh,
                                    int lod) {
  const double diagonal = computeBounds(lod_mesh.positions).diagonal();
  LodScene::FloorOptions f;
  if (manifest.bake) {
    const LodBakeReach reach = lodBakeReach(manifest, static_cast<size_t>(lod), diagonal);
    f.cage = reach.cage, f.radius = reach.horizon_radius;
  } else {  // an asset without a bake record: the bake's defaults
    const BakeOptions defaults;
    const double e = lodErrorScale(manifest.lods[static_cast<size_t>(lod)].error, diagonal);
    f.cage = defaults.cage * e, f.radius = defaults.horizon_radius * e;
  }
  f.samples = o.floor_samples;
  f.shadows = shadowOptions(o, 1);
  return f;
}

// The floor's errors at one shot, at 1 ray per pixel and converged.
void measureFloor(const SweepOptions& o, const LodScene& scene, const FineSurface& fine,
                  const LodScene::FloorOptions& floor_options, const Camera& camera, const ReferenceRender& ref,
                  Shot& shot) {
  const glm::dvec3 l = directionFromAngles(shot.light.azimuth, shot.light.elevation);
  shot.exposure = referenceExposure(ref.image);
  LodScene::FloorOptions budgeted = floor_options;
  while (budgeted.samples > 1 &&
         double(camera.width) * camera.height * budgeted.samples * budgeted.samples > kFloorSampleBudget)
    --budgeted.samples;
  shot.floor_rmse = compareImages(ref.image, scene.renderFloor(camera, l, fine, budgeted)).rel_rmse_interior;
  shot.converged = o.converged;
  while (shot.converged > 1 &&
         double(camera.width) * camera.height * shot.converged * shot.converged > kConvergedRayBudget)
    --shot.converged;
  if (shot.converged > 0) {
    // Each sub-pixel its own footprint: up to kConvergedFloorSamples^2 samples each (a ratio
    // of few samples is biased where the fine surface masks itself), within the budget.
    LodScene::FloorOptions sub = floor_options;
    sub.samples = kConvergedFloorSamples, sub.jitter_single = true, sub.shadows = shadowOptions(o, shot.converged);
    const double sub_pixels = double(camera.width) * camera.height * shot.converged * shot.converged;
    while (sub.samples > 1 && sub_pixels * sub.samples * sub.samples > kFloorSampleBudget) --sub.samples;
    const Image floor = scene.renderFloor(supersampled(camera, shot.converged), l, fine, sub);
    shot.floor_converged_rmse = compareImages(ref.image, downsample(floor, shot.converged)).rel_rmse_interior;
  }
}

// Whether the report's strip shows `variant`'s image: V1's and the last variant's.
bool keptForStrip(Variant variant, const std::vector<Variant>& variants) {
  return variant == Variant::NormalMap || variant == variants.back();
}

// The LOD rendered with every variant against one reference: a row each (into `report`),
// and the images the strip shows (V1 and the last variant).
std::vector<std::pair<Variant, Image>> renderVariants(const SweepOptions& o, const std::vector<Variant>& variants,
                                                      const LodScene& scene, const Camera& camera, const Shot& shot,
                                                      const ReferenceRender& ref, bool cached, SweepReport& report) {
  const glm::dvec3 l = directionFromAngles(shot.light.azimuth, shot.light.elevation);
  std::vector<std::pair<Variant, Image>> kept;
  for (Variant variant : variants) {
    const auto start = std::chrono::steady_clock::now();
    ShadingStats stats;
    Image image = scene.render(camera, l, variant, o.shading, o.filter, &stats, shadowOptions(o, 1));
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    SweepRow row = rowOf(compareImages(ref.image, image), ref, cached);
    row.frame_ms = ms;
    row.floor_rmse = shot.floor_rmse, row.floor_converged_rmse = shot.floor_converged_rmse;
    row.tonemapped_rmse = toneMappedRmse(ref.image, image, shot.exposure);
    row.few_pixels = row.interior_pixels < kFewPixels;
    if (shot.converged > 0) {
      const Image fine_image = scene.render(supersampled(camera, shot.converged), l, variant, o.shading, o.filter,
                                            nullptr, shadowOptions(o, shot.converged));
      row.converged_rmse = compareImages(ref.image, downsample(fine_image, shot.converged)).rel_rmse_interior;
      row.converged_rays = shot.converged * shot.converged;
    }
    row.size_px = shot.size;
    row.view = shot.view;
    row.light = shot.light;
    row.variant = variant;
    row.lod = scene.index();
    row.triangles = scene.mesh().triangleCount();
    row.map_bytes = scene.mapBytes();
    row.clamped_covariances = stats.clamped_covariances;
    report.clamped_covariances += stats.clamped_covariances;
    report.rows.push_back(row);
    if (o.images && keptForStrip(variant, variants)) kept.emplace_back(variant, std::move(image));
  }
  return kept;
}

std::string csvText(const std::vector<SweepRow>& rows) {
  std::string csv;
  for (size_t i = 0; i < sweepColumns().size(); ++i) csv += (i ? "," : "") + sweepColumns()[i];
  csv += '\n';
  for (const SweepRow& r : rows) csv += csvRow(r);
  return csv;
}

}  // namespace

const std::vector<std::string>& sweepColumns() {
  static const std::vector<std::string> columns = {"size_px",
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
                                                   "ref_ms",
                                                   "variant_name",
                                                   "spp",
                                                   "silhouette_pixels",
                                                   "reference_cached",
                                                   "below_noise_floor",
                                                   "clamped_covariances",
                                                   "floor_rmse",
                                                   "converged_rmse",
                                                   "floor_converged_rmse",
                                                   "tonemapped_rmse",
                                                   "converged_rays",
                                                   "few_pixels",
                                                   "no_pixels"};
  return columns;
}

SweepMemory estimateSweepMemory(const Asset& asset, const Mesh& full, const SweepOptions& o) {
  using namespace sweep_memory;
  const AssetManifest& manifest = asset.manifest;
  std::vector<Variant> variants = o.variants;
  if (variants.empty()) variants.assign(std::begin(kSweepVariants), std::end(kSweepVariants));
  // The images renderVariants keeps for the strip.
  const uint64_t kept = o.images ? uint64_t(std::count_if(variants.begin(), variants.end(),
                                                          [&](Variant v) { return keptForStrip(v, variants); }))
                                 : 0;
  uint64_t lod_triangles = 0;
  for (const AssetLod& l : manifest.lods) lod_triangles += l.triangles;
  uint64_t textures = textureBytes(full);
  if (&full != &asset.meshes.front()) textures += textureBytes(asset.meshes.front());
  SweepMemory worst;
  for (double size : o.sizes) {
    const int lod = selectLod(manifest, size);
    const AssetLod& l = manifest.lods[static_cast<size_t>(lod)];
    SweepMemory m;
    m.size = size, m.lod = lod;
    m.held = kBaseBytes + kBytesPerFullTriangle * (full.triangleCount() + (lod > 0 ? l.triangles : 0)) +
             kBytesPerLodTriangle * lod_triangles + textures;
    m.maps = kMapCopies * l.mapFloatBytes();
    for (const Angles& view : o.views) {
      const Camera camera = makeCamera(manifest.sphere, full, view.azimuth, view.elevation, size, o.max_res);
      const uint64_t pixels = uint64_t(camera.width) * uint64_t(camera.height);
      const uint64_t strip = o.images ? kStripBytesPerPixel * pixels * (1 + 2 * kept) : 0;
      uint64_t converged = 0;
      if (o.converged > 1) {
        int n = o.converged;
        while (n > 1 && double(pixels) * n * n > kConvergedRayBudget) --n;
        converged = n > 1 ? kRayBytes * (uint64_t(n) * n * pixels + pixels) : 0;
      }
      const uint64_t frame = (kFrameBytesPerPixel + kKeptBytesPerPixel * kept) * pixels + std::max(strip, converged);
      if (frame > m.frame) m.frame = frame, m.width = camera.width, m.height = camera.height;
    }
    if (m.total() > worst.total()) worst = m;
  }
  return worst;
}

Result<SweepReport> runSweep(std::shared_ptr<EmbreeDevice> device, const SweepOptions& o) {
  auto log = [&](const std::string& line) {
    if (o.log) o.log(line);
  };
  auto asset = readAsset(o.asset, o.max_memory);
  if (!asset) return asset.error();
  const AssetManifest& manifest = asset.value().manifest;
  if (asset.value().meshes.empty()) return fileError(o.asset, "the asset has no LOD");
  if (o.sizes.empty() || o.views.empty() || o.lights.empty())
    return Error{"the sweep needs at least one size, view and light"};
  auto full = fullMesh(o, asset.value());
  if (!full) return full.error();
  // Before any scene is built or folder made: a sweep that would not fit is refused whole.
  if (const SweepMemory need = estimateSweepMemory(asset.value(), full.value().mesh, o);
      o.max_memory > 0 && need.total() > o.max_memory)
    return Error{o.asset + ": at " + numberText(need.size) + " px the sweep would need about " +
                 memoryText(need.total()) + " (its " + std::to_string(need.width) + " x " +
                 std::to_string(need.height) + " window's images " + memoryText(need.frame) + ", LOD " +
                 std::to_string(need.lod) + "'s maps " + memoryText(need.maps) + ", the meshes and the process " +
                 memoryText(need.held) + "), over " + memoryLimitText(o.max_memory) +
                 "; a smaller --max-res, fewer --variants or --no-images need less"};
  auto fine = FineSurface::build(device, full.value().mesh);
  if (!fine) return fine.error();
  const std::string cache_folder = o.cache.empty() ? (fs::path(o.out) / "reference-cache").string() : o.cache;
  if (auto made = makeFolders(o, cache_folder); !made) return made.error();
  const ReferenceCache cache(cache_folder);

  std::vector<Variant> variants = o.variants;
  if (variants.empty()) variants.assign(std::begin(kSweepVariants), std::end(kSweepVariants));
  const bool gltf = std::find(variants.begin(), variants.end(), Variant::Gltf) != variants.end();
  const Material& material = manifest.material;

  SweepReport report;
  std::vector<ReportStrip> strips;
  std::unique_ptr<LodScene> scene;
  const size_t total = o.sizes.size() * o.views.size() * o.lights.size();
  size_t done = 0;
  for (double size : o.sizes) {
    const int lod = selectLod(manifest, size);
    if (!scene || scene->index() != lod) {
      scene.reset();  // one LOD's maps in memory at a time
      auto loaded = LodScene::load(device, asset.value(), lod, gltf ? &o.gltf : nullptr);
      if (!loaded) return loaded.error();
      scene = std::move(loaded).value();
    }
    for (const Angles& view : o.views) {
      const Camera camera =
          makeCamera(manifest.sphere, full.value().mesh, view.azimuth, view.elevation, size, o.max_res);
      for (const Angles& light : o.lights) {
        bool cached = false;
        auto ref = reference(o, fine.value(), full.value(), material, cache, camera, size, view, light, cached);
        if (!ref) return ref.error();
        ++report.references;
        report.cache_hits += cached ? 1 : 0;
        log("reference " + floatText(size) + " px, view " + angleText(view) + ", light " + angleText(light) + ": " +
            std::to_string(camera.width) + "x" + std::to_string(camera.height) + ", " +
            std::to_string(ref.value().spp) + " spp, " +
            (cached ? "cache hit" : floatText(std::round(ref.value().ms)) + " ms") + ", noise floor " +
            floatText(ref.value().noise_floor));

        Shot shot;
        shot.size = size, shot.view = view, shot.light = light;
        measureFloor(o, *scene, fine.value(), floorOptions(o, manifest, scene->mesh(), lod), camera, ref.value(), shot);
        const std::vector<std::pair<Variant, Image>> kept =
            renderVariants(o, variants, *scene, camera, shot, ref.value(), cached, report);
        if (o.images) {
          auto strip = writeReportStrip(o.out, size, view, light, ref.value().image, kept);
          if (!strip) return strip.error();
          strip.value().lod = lod;
          strips.push_back(std::move(strip).value());
        }
        if (o.progress) o.progress(double(++done) / total);
      }
    }
  }

  // DESIGN 4.5: a clamp a user can hit warns once.
  if (report.clamped_covariances > 0)
    log("warning: " + std::to_string(report.clamped_covariances) +
        " LOD pixels had a slope covariance with a negative eigenvalue beyond rounding (the maps' stored precision "
        "or their filtering), clamped to positive semi-definite; sweep.csv's clamped_covariances says where");
  // A frame without interior pixels measures no interior error (its silhouette columns
  // still count): its row says so (no_pixels) and is never below the noise floor.
  const size_t empty =
      std::count_if(report.rows.begin(), report.rows.end(), [](const SweepRow& r) { return r.interior_pixels == 0; });
  if (empty > 0)
    log("warning: " + std::to_string(empty) + " of " + std::to_string(report.rows.size()) +
        " rows have no interior pixel (no_pixels=1 in sweep.csv): their interior errors measure nothing");
  report.csv = fs::absolute(fs::path(o.out) / "sweep.csv").lexically_normal().string();
  if (auto w = writeFileAtomic(report.csv, csvText(report.rows)); !w) return w.error();
  if (o.images) {
    scene.reset();
    auto panels =
        writeLodPanels(o.out, device, asset.value(), fine.value(), material, o.views.front(), o.lights.front());
    if (!panels) return panels.error();
    report.html = fs::absolute(fs::path(o.out) / "index.html").lexically_normal().string();
    if (auto w = writeFileAtomic(report.html, sweepHtml(manifest, o.asset, report.rows, strips, panels.value())); !w)
      return w.error();
  }
  return report;
}

}  // namespace aplod
