#include "verify/sweep.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <sstream>

#include <glm/geometric.hpp>

#include "bake/fine_surface.h"
#include "lod/file_io.h"
#include "lod/mesh_io.h"
#include "lod/sha256.h"
#include "verify/image_io.h"
#include "verify/render.h"
#include "verify/report_html.h"

namespace aplod {

namespace fs = std::filesystem;

namespace {

// Bumped whenever the reference renderer's output changes: older cache entries then miss.
constexpr int kReferenceVersion = 3;
constexpr double kNoiseTarget = 0.02;
constexpr int kMaxAdaptiveSpp = 4096;
constexpr double kMaxAdaptiveSamples = 67108864;  // per reference image (2^26): 512 x 512 at 256 spp

std::string number(double v) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.9g", std::isfinite(v) ? v : 0.0);
  return buffer;
}

std::string csvRow(const SweepRow& r) {
  std::ostringstream s;
  s << number(r.size_px) << ',' << number(r.view.azimuth) << ',' << number(r.view.elevation) << ',' << number(r.light.azimuth) << ','
    << number(r.light.elevation) << ',' << variantId(r.variant) << ',' << r.lod << ',' << r.triangles << ',' << r.map_bytes << ','
    << r.interior_pixels << ',' << number(r.rel_rmse_interior) << ',' << number(r.rel_rmse_silhouette) << ',' << number(r.max_abs)
    << ',' << number(r.bias) << ',' << number(r.noise_floor) << ',' << number(r.frame_ms) << ',' << number(r.ref_ms) << ','
    << variantName(r.variant) << ',' << r.spp << ',' << r.silhouette_pixels << ',' << (r.reference_cached ? 1 : 0) << ','
    << (r.rel_rmse_interior <= r.noise_floor ? 1 : 0) << '\n';
  return s.str();
}

// What a reference depends on, hashed: the mesh (file hash, texture hash), the material,
// the camera (angles, size, frame, window), the light and the samples.
std::string referenceKey(const std::string& mesh_hash, const Material& m, const Camera& c, const Angles& view, const Angles& light,
                         double size_px, int spp) {
  std::ostringstream s;
  s << "aplod-reference-" << kReferenceVersion << "|" << mesh_hash << "|material " << number(m.base_color.r) << ' ' << number(m.base_color.g) << ' '
    << number(m.base_color.b) << ' ' << number(m.roughness) << ' ' << number(m.metallic) << "|view " << number(view.azimuth) << ' '
    << number(view.elevation) << "|size " << number(size_px) << "|frame " << c.frame << " window " << c.x0 << ' ' << c.y0 << ' '
    << c.width << ' ' << c.height << "|light " << number(light.azimuth) << ' ' << number(light.elevation) << "|spp " << spp;
  return sha256Hex(s.str()).substr(0, 32);
}

// The 99th percentile of the covered pixels' mean channel value: what the strips map to
// near white (a mean would let a bright crescent on a dark object saturate).
double brightPercentile(const Image& image) {
  std::vector<float> values;
  for (size_t i = 0; i < image.pixelCount(); ++i)
    if (image.coverage[i] > 0) values.push_back((image.rgb[i].x + image.rgb[i].y + image.rgb[i].z) / 3);
  if (values.empty()) return 1;
  const size_t k = std::min(values.size() - 1, values.size() * 99 / 100);
  std::nth_element(values.begin(), values.begin() + static_cast<long>(k), values.end());
  return values[k];
}

// Tone mapping shared by a strip's panels: linear times the exposure, sRGB-encoded.
std::vector<float> toneMapped(const Image& image, double exposure) {
  std::vector<float> out(image.pixelCount() * 3);
  for (size_t i = 0; i < image.pixelCount(); ++i)
    for (int c = 0; c < 3; ++c) out[3 * i + c] = srgbEncode(static_cast<float>(image.rgb[i][c] * exposure));
  return out;
}

// |test - reference| (mean over channels) relative to the mean reference, as a heat map
// whose top (white) is 50%.
std::vector<float> heatMap(const Image& reference, const Image& test, double mean_reference) {
  std::vector<float> out(reference.pixelCount() * 3);
  for (size_t i = 0; i < reference.pixelCount(); ++i) {
    const glm::vec3 d = glm::abs(test.rgb[i] - reference.rgb[i]);
    const glm::vec3 h = heatColor((d.x + d.y + d.z) / 3 / std::max(mean_reference, 1e-30) / 0.5);
    for (int c = 0; c < 3; ++c) out[3 * i + c] = h[c];
  }
  return out;
}

// Panels side by side with a 2-pixel dark gap.
Result<void> writeStrip(const std::string& path, int width, int height, const std::vector<std::vector<float>>& panels) {
  const int gap = 2, n = static_cast<int>(panels.size()), total = n * width + (n - 1) * gap;
  std::vector<float> rgb(static_cast<size_t>(total) * height * 3, 0.15f);
  for (int p = 0; p < n; ++p)
    for (int y = 0; y < height; ++y)
      for (int x = 0; x < width; ++x)
        for (int c = 0; c < 3; ++c)
          rgb[(static_cast<size_t>(y) * total + p * (width + gap) + x) * 3 + c] = panels[p][(static_cast<size_t>(y) * width + x) * 3 + c];
  return writePng(path, total, height, rgb);
}

std::string angleText(const Angles& a) { return number(a.azimuth) + ":" + number(a.elevation); }

}  // namespace

const std::vector<std::string>& sweepColumns() {
  static const std::vector<std::string> columns = {
      "size_px", "view_az", "view_el", "light_az", "light_el", "variant", "lod", "triangles", "map_bytes", "interior_pixels",
      "rel_rmse_interior", "rel_rmse_silhouette", "max_abs", "bias", "noise_floor", "frame_ms", "ref_ms",
      "variant_name", "spp", "silhouette_pixels", "reference_cached", "below_noise_floor"};
  return columns;
}

Result<SweepReport> runSweep(std::shared_ptr<EmbreeDevice> device, const SweepOptions& o) {
  auto log = [&](const std::string& line) {
    if (o.log) o.log(line);
  };
  auto asset = readAsset(o.asset);
  if (!asset) return asset.error();
  const AssetManifest& manifest = asset.value().manifest;
  if (asset.value().meshes.empty()) return fileError(o.asset, "the asset has no LOD");
  if (o.sizes.empty() || o.views.empty() || o.lights.empty()) return Error{"the sweep needs at least one size, view and light"};

  // The full mesh: the asset's lods[0] (the source as the build cleaned it, texture
  // included), or --source.
  Mesh source_mesh;
  std::string mesh_hash;
  if (!o.source.empty()) {
    LoadOptions load;
    load.texture = o.texture;
    auto mesh = loadMesh(o.source, load);
    if (!mesh) return mesh.error();
    source_mesh = std::move(mesh).value();
    source_mesh.material = manifest.material;
    auto hash = sha256File(o.source);
    if (!hash) return hash.error();
    mesh_hash = "source " + hash.value();
  } else {
    source_mesh = asset.value().meshes[0];
    mesh_hash = "asset-lod0 " + manifest.source.sha256;
  }
  if (source_mesh.texture && !source_mesh.texture->path.empty()) {
    auto hash = sha256File(source_mesh.texture->path);
    if (hash) mesh_hash += " texture " + hash.value();
  }
  if (source_mesh.triangles.empty()) return Error{(o.source.empty() ? o.asset : o.source) + ": the full mesh has no triangles"};
  auto fine = FineSurface::build(device, source_mesh);
  if (!fine) return fine.error();

  std::error_code ec;
  fs::create_directories(o.out, ec);
  if (ec) return fileError(o.out, "cannot create the output folder: " + ec.message());
  const std::string cache = o.cache.empty() ? (fs::path(o.out) / "reference-cache").string() : o.cache;
  fs::create_directories(cache, ec);
  if (ec) return fileError(cache, "cannot create the reference cache: " + ec.message());
  if (o.images) {
    fs::create_directories(fs::path(o.out) / "images", ec);
    if (ec) return fileError(o.out, "cannot create the images folder: " + ec.message());
  }

  std::vector<Variant> variants = o.variants;
  if (variants.empty()) variants.assign(std::begin(kVariants), std::end(kVariants));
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
      auto loaded = LodScene::load(device, asset.value(), lod);
      if (!loaded) return loaded.error();
      scene = std::move(loaded).value();
    }
    for (const Angles& view : o.views) {
      const Camera camera = makeCamera(manifest.sphere, source_mesh, view.azimuth, view.elevation, size, o.max_res);
      for (const Angles& light_angles : o.lights) {
        const glm::dvec3 light = directionFromAngles(light_angles.azimuth, light_angles.elevation);
        // Adaptive: from adaptiveSpp, 4x the samples while the noise floor is above
        // kNoiseTarget (glossy glints need many), up to kMaxAdaptiveSpp per pixel and
        // kMaxAdaptiveSamples per image.
        const int spp = o.spp > 0 ? o.spp : adaptiveSpp(source_mesh.triangleCount(), size);
        const std::string key = referenceKey(mesh_hash, material, camera, view, light_angles, size, o.spp > 0 ? spp : -spp);
        const std::string cached = (fs::path(cache) / ("ref-" + key + ".exr")).string();
        ReferenceRender ref;
        bool hit = false;
        if (fs::exists(cached, ec)) {
          auto file = readImageExr(cached, {"noise_floor", "ms", "spp"});
          if (file && file.value().image.width == camera.width && file.value().image.height == camera.height) {
            ref.image = std::move(file.value().image);
            ref.noise_floor = file.value().attributes["noise_floor"];
            ref.ms = file.value().attributes["ms"];
            ref.spp = static_cast<int>(file.value().attributes["spp"]);
            hit = true;
          }
        }
        if (!hit) {
          ref = renderReference(fine.value(), material, camera, light, spp);
          double ms = ref.ms;
          const double pixels = double(camera.width) * camera.height;
          while (o.spp == 0 && ref.noise_floor > kNoiseTarget && ref.spp * 4 <= kMaxAdaptiveSpp &&
                 pixels * ref.spp * 4 <= kMaxAdaptiveSamples) {
            ref = renderReference(fine.value(), material, camera, light, ref.spp * 4);
            ms += ref.ms;
          }
          ref.ms = ms;
          auto written = writeImageExr(cached, ref.image, {{"noise_floor", ref.noise_floor}, {"ms", ref.ms}, {"spp", ref.spp}});
          if (!written) return written.error();
        }
        ++report.references;
        report.cache_hits += hit ? 1 : 0;
        log("reference " + number(size) + " px, view " + angleText(view) + ", light " + angleText(light_angles) + ": " +
            std::to_string(camera.width) + "x" + std::to_string(camera.height) + ", " + std::to_string(ref.spp) + " spp, " +
            (hit ? "cache hit" : number(std::round(ref.ms)) + " ms") + ", noise floor " + number(ref.noise_floor));

        std::vector<std::pair<Variant, Image>> kept;  // for the strip
        for (Variant variant : variants) {
          const auto start = std::chrono::steady_clock::now();
          Image image = scene->render(camera, light, variant, o.shading, o.filter);
          const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
          const ImageMetrics m = compareImages(ref.image, image);
          SweepRow row;
          row.size_px = size;
          row.view = view;
          row.light = light_angles;
          row.variant = variant;
          row.lod = lod;
          row.triangles = scene->mesh().triangleCount();
          row.map_bytes = scene->mapBytes();
          row.interior_pixels = m.interior_pixels;
          row.silhouette_pixels = m.silhouette_pixels;
          row.rel_rmse_interior = m.rel_rmse_interior;
          row.rel_rmse_silhouette = m.rel_rmse_silhouette;
          row.max_abs = m.max_abs;
          row.bias = m.bias;
          row.noise_floor = ref.noise_floor;
          row.frame_ms = ms;
          row.ref_ms = ref.ms;
          row.spp = ref.spp;
          row.reference_cached = hit;
          report.rows.push_back(row);
          if (o.images && (variant == Variant::NormalMap || variant == variants.back())) kept.emplace_back(variant, std::move(image));
        }
        if (o.images) {
          const ImageMetrics self = compareImages(ref.image, ref.image);
          const double exposure = 0.85 / std::max(brightPercentile(ref.image), 1e-30);
          std::vector<std::vector<float>> panels = {toneMapped(ref.image, exposure)};
          ReportStrip strip;
          strip.size_px = size;
          strip.view = view;
          strip.light = light_angles;
          for (const auto& [variant, image] : kept) {
            panels.push_back(toneMapped(image, exposure));
            panels.push_back(heatMap(ref.image, image, self.mean_reference));
            strip.variants.push_back(variant);
          }
          strip.file = "images/strip-" + number(size) + "-v" + number(view.azimuth) + "_" + number(view.elevation) + "-l" +
                       number(light_angles.azimuth) + "_" + number(light_angles.elevation) + ".png";
          auto written = writeStrip((fs::path(o.out) / strip.file).string(), camera.width, camera.height, panels);
          if (!written) return written.error();
          strips.push_back(strip);
        }
        if (o.progress) o.progress(double(++done) / total);
      }
    }
  }

  std::string csv;
  for (size_t i = 0; i < sweepColumns().size(); ++i) csv += (i ? "," : "") + sweepColumns()[i];
  csv += '\n';
  for (const SweepRow& r : report.rows) csv += csvRow(r);
  report.csv = fs::absolute(fs::path(o.out) / "sweep.csv").lexically_normal().string();
  if (auto w = writeFileAtomic(report.csv, csv); !w) return w.error();
  if (o.images) {
    report.html = fs::absolute(fs::path(o.out) / "index.html").lexically_normal().string();
    if (auto w = writeFileAtomic(report.html, sweepHtml(manifest, o.asset, report.rows, strips)); !w) return w.error();
  }
  return report;
}

}  // namespace aplod
