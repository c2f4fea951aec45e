#include "verify/report_panels.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <map>
#include <numbers>

#include <glm/geometric.hpp>

#include "asset/lod_selection.h"
#include "util/image_io.h"
#include "verify/lod_renderer.h"
#include "verify/reference_renderer.h"
#include "verify/report_strips.h"

namespace aplod {

namespace {

namespace fs = std::filesystem;

// An RGB picture of display-encoded floats, row 0 at the top.
struct Picture {
  int width = 0, height = 0;
  std::vector<float> rgb;
  void set(int x, int y, glm::vec3 c) {
    if (x < 0 || y < 0 || x >= width || y >= height) return;
    float* p = &rgb[(static_cast<size_t>(y) * width + x) * 3];
    p[0] = c.r, p[1] = c.g, p[2] = c.b;
  }
};

Picture blank(int width, int height, float grey) {
  return {width, height, std::vector<float>(static_cast<size_t>(width) * height * 3, grey)};
}

// The level's visible edges over its render (dimmed), at `m` times the window's pixels: each
// edge marched in steps of half a magnified pixel, drawn where the ray to the point finds
// nothing nearer (the level's own surface hides it).
Picture wireframe(const Mesh& mesh, const RayScene& scene, const Camera& camera, const Picture& under, int m) {
  Picture out = under;
  for (float& v : out.rgb) v = 0.35f * v + 0.1f;
  const glm::vec3 ink(1.0f, 0.85f, 0.2f);
  const glm::dvec3 eye = camera.eye;
  // Every edge once (two triangles share most), whichever way its faces wind (a scan's may
  // face inwards): the rays decide what shows.
  std::vector<std::pair<uint32_t, uint32_t>> edges;
  edges.reserve(3 * mesh.triangleCount());
  for (const glm::uvec3& t : mesh.triangles)
    for (int k = 0; k < 3; ++k) edges.emplace_back(std::minmax(t[k], t[(k + 1) % 3]));
  std::sort(edges.begin(), edges.end());
  edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
  for (const auto& [a, b] : edges) {
    const glm::dvec3 p(mesh.positions[a]), q(mesh.positions[b]);
    const glm::dvec3 pp = camera.project(p), pq = camera.project(q);
    if (pp.z <= 0 || pq.z <= 0) continue;
    const double length = m * std::hypot(pq.x - pp.x, pq.y - pp.y);
    const int steps = std::max(1, static_cast<int>(std::ceil(2 * length)));
    for (int s = 0; s <= steps; ++s) {
      const glm::dvec3 x = p + (q - p) * (double(s) / steps);
      const glm::dvec3 px = camera.project(x);
      const int ix = static_cast<int>(std::floor(px.x * m)), iy = static_cast<int>(std::floor(px.y * m));
      if (ix < 0 || iy < 0 || ix >= out.width || iy >= out.height) continue;
      const glm::dvec3 to = x - eye;
      const double distance = glm::length(to);
      // The ray stops short of the point by a little of its distance: the edge's own faces
      // do not hide it.
      if (scene.occluded(glm::vec3(eye), glm::vec3(to / distance), 0.0f, static_cast<float>(distance * (1 - 1e-3))))
        continue;
      out.set(ix, iy, ink);
    }
  }
  return out;
}

// A pale colour per chart (a golden-ratio walk round the hue circle).
glm::vec3 chartColour(size_t chart) {
  const double h = std::fmod(0.618033988749895 * double(chart), 1.0) * 6;
  const int i = static_cast<int>(h);
  const float f = static_cast<float>(h - i);
  const glm::vec3 hues[6] = {{1, f, 0}, {1 - f, 1, 0}, {0, 1, f}, {0, 1 - f, 1}, {f, 0, 1}, {1, 0, 1 - f}};
  return 0.55f + 0.4f * hues[i];
}

// The atlas's layout at most kPreviewSide on a side: each triangle filled with its chart's
// colour, chart borders outlined. Charts are the faces joined across edges whose two
// corners have the same UVs on both sides (the atlas cut the mesh at every other edge).
Picture atlasLayout(const Mesh& mesh, int atlas_width, int atlas_height) {
  const double scale = double(kPreviewSide) / std::max(atlas_width, atlas_height);
  Picture out = blank(std::max(1, static_cast<int>(std::lround(atlas_width * scale))),
                      std::max(1, static_cast<int>(std::lround(atlas_height * scale))), 0.12f);
  const size_t n = mesh.triangleCount();
  std::vector<size_t> parent(n);
  for (size_t f = 0; f < n; ++f) parent[f] = f;
  auto root = [&](size_t f) {
    while (parent[f] != f) f = parent[f] = parent[parent[f]];
    return f;
  };
  // Each directed edge's face and corner, to find the face across it.
  std::map<std::pair<uint32_t, uint32_t>, std::pair<size_t, int>> edges;
  for (size_t f = 0; f < n; ++f)
    for (int k = 0; k < 3; ++k) edges[{mesh.triangles[f][k], mesh.triangles[f][(k + 1) % 3]}] = {f, k};
  auto uv = [&](size_t f, int k) { return mesh.corner_uvs[3 * f + static_cast<size_t>(k)]; };
  std::vector<std::array<bool, 3>> border(n, {true, true, true});
  for (size_t f = 0; f < n; ++f)
    for (int k = 0; k < 3; ++k) {
      const auto across = edges.find({mesh.triangles[f][(k + 1) % 3], mesh.triangles[f][k]});
      if (across == edges.end()) continue;
      const auto [g, j] = across->second;
      // Edge k of f runs corner k -> k+1; edge j of g runs its corner j -> j+1 the other way.
      if (uv(f, k) == uv(g, (j + 1) % 3) && uv(f, (k + 1) % 3) == uv(g, j)) {
        border[f][static_cast<size_t>(k)] = false;
        parent[root(f)] = root(g);
      }
    }
  auto toPixel = [&](glm::vec2 t) { return glm::dvec2(t.x * out.width, (1.0 - t.y) * out.height); };
  for (size_t f = 0; f < n; ++f) {
    const glm::dvec2 a = toPixel(uv(f, 0)), b = toPixel(uv(f, 1)), c = toPixel(uv(f, 2));
    const double area = (b.x - a.x) * (c.y - a.y) - (c.x - a.x) * (b.y - a.y);
    if (area == 0) continue;
    const glm::vec3 colour = chartColour(root(f));
    const int x0 = std::max(0, static_cast<int>(std::floor(std::min({a.x, b.x, c.x})))),
              x1 = std::min(out.width - 1, static_cast<int>(std::ceil(std::max({a.x, b.x, c.x})))),
              y0 = std::max(0, static_cast<int>(std::floor(std::min({a.y, b.y, c.y})))),
              y1 = std::min(out.height - 1, static_cast<int>(std::ceil(std::max({a.y, b.y, c.y}))));
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) {
        const glm::dvec2 p(x + 0.5, y + 0.5);
        const double w0 = ((b.x - p.x) * (c.y - p.y) - (c.x - p.x) * (b.y - p.y)) / area,
                     w1 = ((c.x - p.x) * (a.y - p.y) - (a.x - p.x) * (c.y - p.y)) / area;
        if (w0 >= 0 && w1 >= 0 && w0 + w1 <= 1) out.set(x, y, colour);
      }
  }
  for (size_t f = 0; f < n; ++f)
    for (int k = 0; k < 3; ++k) {
      if (!border[f][static_cast<size_t>(k)]) continue;
      const glm::dvec2 p = toPixel(uv(f, k)), q = toPixel(uv(f, (k + 1) % 3));
      const int steps = std::max(1, static_cast<int>(std::ceil(2 * glm::length(q - p))));
      for (int s = 0; s <= steps; ++s) {
        const glm::dvec2 x = p + (q - p) * (double(s) / steps);
        out.set(static_cast<int>(x.x), static_cast<int>(x.y), glm::vec3(0.05f));
      }
    }
  return out;
}

// The first MIP level no larger than kPreviewSide on a side (level 0 where all are).
const MapLevel& previewLevel(const std::vector<MapLevel>& levels) {
  for (const MapLevel& l : levels)
    if (std::max(l.width, l.height) <= kPreviewSide) return l;
  return levels.back();
}

// A map's level as a picture: `shade` of each covered texel's channels divided by its
// coverage; uncovered texels dark grey.
template <class Shade>
Picture mapPicture(const MapLevel& level, Shade&& shade) {
  Picture out = blank(level.width, level.height, 0.12f);
  std::vector<float> moments(static_cast<size_t>(level.channels));
  for (int y = 0; y < level.height; ++y)
    for (int x = 0; x < level.width; ++x) {
      const float* t = level.texel(x, y);
      if (!(t[0] > 1e-3f)) continue;
      for (int c = 1; c < level.channels; ++c) moments[static_cast<size_t>(c)] = t[c] / t[0];
      out.set(x, y, glm::clamp(shade(moments.data()), glm::vec3(0.0f), glm::vec3(1.0f)));
    }
  return out;
}

// The previews of one level's maps: (file stem, caption, picture).
struct Preview {
  std::string stem, caption;
  Picture picture;
};

std::vector<Preview> mapPreviews(const LodMaps& maps) {
  std::vector<Preview> out;
  if (maps.maps.has(MapKind::NormalMoments)) {
    const MapLevel& l = previewLevel(maps.of(MapKind::NormalMoments));
    out.push_back({"mean-normal", "mean normal E[n] (world axes as RGB)", mapPicture(l, [](const float* m) {
                     const glm::vec3 n(m[1], m[2], m[3]);
                     const float r = glm::length(n);
                     return r > 0 ? 0.5f * n / r + 0.5f : glm::vec3(0.5f);
                   })});
    // The lobe widening: the normals' spread under a texel, 1 - |E[n]|, as the roughness it
    // adds (Toksvig's: sigma^2 = (1 - |E[n]|) / |E[n]|), displayed as sqrt(sigma), white at 1.
    out.push_back({"lobe-widening", "lobe widening: the normals' spread as added roughness (white: 1)",
                   mapPicture(l, [](const float* m) {
                     const float r = std::clamp(glm::length(glm::vec3(m[1], m[2], m[3])), 1e-6f, 1.0f);
                     return glm::vec3(srgbEncode(std::sqrt(std::sqrt((1 - r) / r))));
                   })});
  }
  if (maps.maps.has(MapKind::Color)) {
    const MapLevel& l = previewLevel(maps.of(MapKind::Color));
    out.push_back({"albedo", "albedo E[k]", mapPicture(l, [](const float* m) {
                     return glm::vec3(srgbEncode(m[1]), srgbEncode(m[2]), srgbEncode(m[3]));
                   })});
  }
  if (maps.maps.has(MapKind::Horizon)) {
    const MapLevel& l = previewLevel(maps.of(MapKind::Horizon));
    const int azimuths = (l.channels - 1) / 2;
    out.push_back({"horizon", "horizon visibility: open sky above the mean horizon (white: all of it)",
                   mapPicture(l, [azimuths](const float* m) {
                     // The share of the upper hemisphere's elevations above each azimuth's mean
                     // horizon, averaged over the azimuths.
                     double open = 0;
                     for (int i = 0; i < azimuths; ++i)
                       open += 1 - std::clamp(double(m[1 + 2 * i]), 0.0, std::numbers::pi / 2) / (std::numbers::pi / 2);
                     return glm::vec3(srgbEncode(static_cast<float>(open / azimuths)));
                   })});
  }
  if (maps.maps.has(MapKind::Material)) {
    const MapLevel& l = previewLevel(maps.of(MapKind::Material));
    out.push_back(
        {"material", "base roughness E[alpha^2]^(1/4) (R) and metalness E[m] (G)", mapPicture(l, [](const float* m) {
           return glm::vec3(std::pow(std::max(m[1], 0.0f), 0.25f), std::clamp(m[4], 0.0f, 1.0f), 0.0f);
         })});
  }
  return out;
}

Result<std::string> writePicture(const std::string& out_dir, const std::string& file, const Picture& p, int m) {
  if (auto ok = writePng((fs::path(out_dir) / file).string(), p.width * m, p.height * m,
                         magnified(p.rgb, p.width, p.height, m));
      !ok)
    return ok.error();
  return file;
}

}  // namespace

Result<std::vector<LodPanel>> writeLodPanels(const std::string& out_dir, std::shared_ptr<EmbreeDevice> device,
                                             const Asset& asset, const FineSurface& fine, const Material& material,
                                             const Angles& view, const Angles& light) {
  const AssetManifest& manifest = asset.manifest;
  const Camera camera = makeCamera(manifest.sphere, asset.meshes.front(), view.azimuth, view.elevation, kPanelSizePx,
                                   static_cast<int>(kPanelSizePx));
  const glm::dvec3 l = directionFromAngles(light.azimuth, light.elevation);
  const ReferenceRender reference = renderReference(fine, material, camera, l, 64);
  const double exposure = 0.85 / std::max(brightPercentile(reference.image), 1e-30);
  const int m = kPanelMagnification;
  auto tone = [&](const Image& image) { return Picture{image.width, image.height, toneMapped(image, exposure)}; };
  auto reference_file = writePicture(out_dir, "images/full-mesh.png", tone(reference.image), m);
  if (!reference_file) return reference_file.error();
  std::vector<LodPanel> panels;
  for (size_t i = 0; i < manifest.lods.size(); ++i) {
    const AssetLod& level = manifest.lods[i];
    LodPanel panel;
    panel.lod = static_cast<int>(i);
    panel.triangles = level.triangles;
    panel.mesh_bytes = level.meshGpuBytes(), panel.map_bytes = level.mapGpuBytes();
    panel.used_to = level.switch_size_px;
    panel.used_above = i + 1 < manifest.lods.size() ? manifest.lods[i + 1].switch_size_px : 0;
    panel.magnification = m;
    panel.pictures.push_back({reference_file.value(), "the full mesh (reference, 64 rays per pixel)"});
    auto scene = LodScene::load(device, asset, static_cast<int>(i));
    if (!scene) return scene.error();
    const std::string stem = "images/lod-" + std::to_string(i) + "-";
    const Picture render = tone(scene.value()->render(camera, l, Variant::MomentsHorizon));
    auto render_file = writePicture(out_dir, stem + "render.png", render, m);
    if (!render_file) return render_file.error();
    panel.pictures.push_back({render_file.value(), i == 0 ? "the full mesh at 1 ray per pixel"
                                                          : "LOD " + std::to_string(i) + ", V5, 1 ray per pixel"});
    Picture big{render.width * m, render.height * m, magnified(render.rgb, render.width, render.height, m)};
    auto wire_file = writePicture(out_dir, stem + "wireframe.png",
                                  wireframe(asset.meshes[i], scene.value()->rays(), camera, big, m), 1);
    if (!wire_file) return wire_file.error();
    panel.pictures.push_back({wire_file.value(), "its wireframe (visible edges)"});
    scene.value().reset();  // its maps go before the previews read them again (the sweep's memory model)
    if (level.atlas && asset.meshes[i].hasUvs()) {
      auto atlas_file = writePicture(out_dir, stem + "atlas.png",
                                     atlasLayout(asset.meshes[i], level.atlas->width, level.atlas->height), 1);
      if (!atlas_file) return atlas_file.error();
      panel.pictures.push_back({atlas_file.value(), "its atlas, " + std::to_string(level.atlas->width) + " x " +
                                                        std::to_string(level.atlas->height) +
                                                        " texels: charts filled, borders outlined"});
    }
    auto maps = readLodMaps(asset, static_cast<int>(i));
    if (!maps) return maps.error();
    for (const Preview& p : mapPreviews(maps.value())) {
      const int scale = std::max(
          1, static_cast<int>(std::lround(double(kPreviewSide) / std::max(p.picture.width, p.picture.height))));
      auto file = writePicture(out_dir, stem + p.stem + ".png", p.picture, scale);
      if (!file) return file.error();
      panel.pictures.push_back({file.value(), p.caption});
    }
    panels.push_back(std::move(panel));
  }
  return panels;
}

}  // namespace aplod
