#include "verify/render.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <numbers>

#include <glm/geometric.hpp>
#include <tbb/blocked_range2d.h>
#include <tbb/parallel_for.h>

#include "prefilter/brdf.h"

namespace aplod {

namespace {

uint64_t splitmix(uint64_t x) {
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}

double unitInterval(uint64_t h) { return static_cast<double>(h >> 11) * 0x1.0p-53; }

// How far off a surface a shadow ray starts: a little more than the float rounding of the
// coordinates, and a millionth of the object.
double rayOffset(glm::dvec3 p, double object_radius) {
  const double scale = std::max({std::abs(p.x), std::abs(p.y), std::abs(p.z)});
  return std::max(4e-7 * scale, 1e-6 * object_radius);
}

template <class PixelFn>
void forEachPixel(const Camera& camera, PixelFn&& fn) {
  tbb::parallel_for(tbb::blocked_range2d<int>(0, camera.height, 8, 0, camera.width, 8), [&](const tbb::blocked_range2d<int>& r) {
    for (int y = r.rows().begin(); y != r.rows().end(); ++y)
      for (int x = r.cols().begin(); x != r.cols().end(); ++x) fn(x, y);
  });
}

double millisecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

int adaptiveSpp(size_t triangles, double size_px) {
  const double disc = std::numbers::pi / 4 * size_px * size_px;
  const double per_pixel = 0.5 * static_cast<double>(triangles) / std::max(disc, 1.0);
  const double wanted = std::clamp(4 * per_pixel, 64.0, 1024.0);
  const int n = static_cast<int>(std::ceil(std::sqrt(wanted) - 1e-9));
  return n * n;
}

ReferenceRender renderReference(const FineSurface& fine, const Material& material, const Camera& camera, glm::dvec3 light,
                                int spp, uint64_t seed) {
  const auto start = std::chrono::steady_clock::now();
  const int n = std::max(2, static_cast<int>(std::ceil(std::sqrt(static_cast<double>(std::max(spp, 4))) - 1e-9)));
  const double radius = computeBounds(fine.mesh().positions).diagonal() / 2;
  Image half[2] = {Image(camera.width, camera.height), Image(camera.width, camera.height)};
  const glm::vec3 eye(camera.eye);
  forEachPixel(camera, [&](int x, int y) {
    glm::dvec3 sum[2] = {glm::dvec3(0.0), glm::dvec3(0.0)};
    int hits[2] = {0, 0}, count[2] = {0, 0};
    const uint64_t pixel_key = splitmix(seed ^ splitmix((static_cast<uint64_t>(y + camera.y0) << 32) ^ static_cast<uint32_t>(x + camera.x0)));
    for (int j = 0; j < n * n; ++j) {
      const int sx = j % n, sy = j / n, h = (sx + sy) & 1;
      const uint64_t r = splitmix(pixel_key + static_cast<uint64_t>(j));
      const glm::dvec3 dir = camera.direction(x + (sx + unitInterval(r)) / n, y + (sy + unitInterval(splitmix(r))) / n);
      ++count[h];
      const std::optional<RayHit> hit = fine.scene().intersect(eye, glm::vec3(dir), 0.0f, std::numeric_limits<float>::infinity());
      if (!hit) continue;
      ++hits[h];
      const glm::dvec3 v = -dir;
      glm::dvec3 ng = fine.faceNormal(hit->face), ns = fine.shadingNormal(hit->face, hit->uv);
      if (glm::dot(ng, v) < 0) ng = -ng, ns = -ns;
      if (glm::dot(ng, light) <= 0) continue;  // the face turns away from the light
      // The hit from its barycentrics: eye + t dir carries the float rounding of t at the
      // camera's distance, enough to put shadow rays below the surface.
      const glm::dvec3 p = fine.point(hit->face, hit->uv);
      if (fine.scene().occluded(glm::vec3(p + rayOffset(p, radius) * ng), glm::vec3(light), 0.0f, std::numeric_limits<float>::infinity()))
        continue;
      sum[h] += shadeBaseMaterial(ns, light, v, fine.albedo(hit->face, hit->uv), material);
    }
    const size_t i = static_cast<size_t>(y) * camera.width + x;
    for (int h = 0; h < 2; ++h) {
      half[h].rgb[i] = glm::vec3(sum[h] / double(count[h]));
      half[h].coverage[i] = static_cast<float>(double(hits[h]) / count[h]);
    }
  });
  ReferenceRender out;
  out.spp = n * n;
  out.noise_floor = noiseFloor(half[0], half[1]);
  // The halves' weights: n^2 odd leaves one more sample in half 0.
  const int c0 = (n * n + 1) / 2, c1 = n * n / 2;
  out.image = Image(camera.width, camera.height);
  for (size_t i = 0; i < out.image.pixelCount(); ++i) {
    out.image.rgb[i] = (float(c0) * half[0].rgb[i] + float(c1) * half[1].rgb[i]) / float(c0 + c1);
    out.image.coverage[i] = (float(c0) * half[0].coverage[i] + float(c1) * half[1].coverage[i]) / float(c0 + c1);
  }
  out.ms = millisecondsSince(start);
  return out;
}

int selectLod(const AssetManifest& manifest, double size_px) {
  int chosen = 0;
  for (size_t i = 1; i < manifest.lods.size(); ++i)
    if (manifest.lods[i].switch_size_px >= size_px) chosen = static_cast<int>(i);
  return chosen;
}

Result<std::unique_ptr<LodScene>> LodScene::load(std::shared_ptr<EmbreeDevice> device, const Asset& asset, int index) {
  if (index < 0 || static_cast<size_t>(index) >= asset.meshes.size()) return Error{asset.folder + ": no LOD " + std::to_string(index)};
  const Mesh& mesh = asset.meshes[static_cast<size_t>(index)];
  auto scene = RayScene::build(std::move(device), mesh);
  if (!scene) return Error{asset.folder + ": LOD " + std::to_string(index) + ": " + scene.error().message};
  std::unique_ptr<LodScene> s(new LodScene(mesh, std::move(scene).value()));
  s->index_ = index;
  const AssetLod& lod = asset.manifest.lods[static_cast<size_t>(index)];
  if (asset.manifest.bake) s->azimuths_ = std::max(1, asset.manifest.bake->horizon_azimuths);
  // A gutter of g empty texels keeps other charts out of a bilinear lookup up to MIP level
  // log2(g); coarser levels mix charts that are neighbours in the atlas only.
  s->max_lod_ = lod.gutter > 0 ? std::log2(static_cast<double>(lod.gutter)) : 0.0;
  for (const MapEntry& entry : lod.maps) {
    const std::optional<MapKind> kind = parseMapName(entry.name);
    if (!kind) continue;  // a map of a later version: not ours to shade with
    const std::string path = (std::filesystem::path(asset.folder) / entry.file).string();
    auto file = readMapFile(path, entry.channels);
    if (!file) return file.error();
    if (static_cast<int>(entry.channels.size()) != channelCount(*kind, s->azimuths_))
      return Error{path + ": " + std::to_string(entry.channels.size()) + " channels, expected " +
                   std::to_string(channelCount(*kind, s->azimuths_))};
    MapFile& f = file.value();
    if (f.levels.empty()) return Error{path + ": no MIP level"};
    s->map_bytes_ += static_cast<size_t>(f.levels[0].width) * f.levels[0].height * f.channels.size() * (f.half ? 2 : 4);
    s->levels_[static_cast<size_t>(*kind)] = std::move(f.levels);
    s->maps_.set(*kind, true);
  }
  // The atlas's tangent per face (dP/du), the frame the horizon azimuths are measured in.
  s->tangents_.assign(mesh.triangleCount(), glm::dvec3(0.0));
  if (mesh.hasUvs())
    for (size_t f = 0; f < mesh.triangleCount(); ++f) {
      const glm::uvec3 t = mesh.triangles[f];
      const glm::dvec3 p0(mesh.positions[t.x]), dp1 = glm::dvec3(mesh.positions[t.y]) - p0, dp2 = glm::dvec3(mesh.positions[t.z]) - p0;
      const glm::dvec2 uv0(mesh.corner_uvs[3 * f]), duv1 = glm::dvec2(mesh.corner_uvs[3 * f + 1]) - uv0,
          duv2 = glm::dvec2(mesh.corner_uvs[3 * f + 2]) - uv0;
      const double det = duv1.x * duv2.y - duv1.y * duv2.x;
      if (!(std::abs(det) > 0)) continue;
      const glm::dvec3 dpdu = (dp1 * duv2.y - dp2 * duv1.y) / det;
      const double len = glm::length(dpdu);
      if (len > 0 && std::isfinite(len)) s->tangents_[f] = dpdu / len;
    }
  return s;
}

void LodScene::probe(const std::vector<MapLevel>& levels, glm::dvec2 uv, double lod, double max_lod, double weight,
                     std::vector<float>& sum) {
  lod = std::clamp(lod, 0.0, std::min(max_lod, static_cast<double>(levels.size() - 1)));
  const int l0 = static_cast<int>(std::floor(lod)), l1 = std::min(l0 + 1, static_cast<int>(levels.size()) - 1);
  const double between = lod - l0;
  for (int pass = 0; pass < 2; ++pass) {
    const double w_level = weight * (pass == 0 ? 1 - between : between);
    if (w_level <= 0) continue;
    const MapLevel& m = levels[static_cast<size_t>(pass == 0 ? l0 : l1)];
    // Texel centres at (i + 0.5) / width; v = 0 is the bottom row; outside the map is empty.
    const double tx = uv.x * m.width - 0.5, ty = (1 - uv.y) * m.height - 0.5;
    const int ix = static_cast<int>(std::floor(tx)), iy = static_cast<int>(std::floor(ty));
    const double ax = tx - ix, ay = ty - iy;
    for (int dy = 0; dy < 2; ++dy)
      for (int dx = 0; dx < 2; ++dx) {
        const int x = ix + dx, y = iy + dy;
        if (x < 0 || y < 0 || x >= m.width || y >= m.height) continue;
        const double w = w_level * (dx ? ax : 1 - ax) * (dy ? ay : 1 - ay);
        const float* t = m.texel(x, y);
        for (int c = 0; c < m.channels; ++c) sum[static_cast<size_t>(c)] += static_cast<float>(w * t[c]);
      }
  }
}

void LodScene::filter(MapFilter filter, glm::dvec2 uv, glm::dvec2 duv_dx, glm::dvec2 duv_dy, TexelMoments& out,
                      std::vector<float>& scratch) const {
  out = TexelMoments(azimuths_);
  for (MapKind kind : kMapKinds) {
    const std::vector<MapLevel>& levels = levels_[static_cast<size_t>(kind)];
    if (levels.empty()) continue;
    const glm::dvec2 size(levels[0].width, levels[0].height);
    // The footprint's axes in level-0 texels.
    glm::dvec2 major = duv_dx * size, minor = duv_dy * size;
    if (glm::length(minor) > glm::length(major)) std::swap(major, minor);
    const double a = std::max(glm::length(major), 1e-12), b = std::max(glm::length(minor), 1e-12);
    scratch.assign(static_cast<size_t>(levels[0].channels), 0.0f);
    if (filter == MapFilter::Trilinear || a <= 1.5 * b) {
      probe(levels, uv, std::log2(a), max_lod_, 1.0, scratch);
    } else {
      // Probes evenly along the major axis, over the middle of each of `n` segments, at the
      // level of the segment length (the minor axis, or longer where n is capped).
      const int n = std::min(kMaxAnisotropy, static_cast<int>(std::ceil(a / b)));
      const double level = std::log2(std::max(b, a / n));
      const glm::dvec2 step = major / size / double(n);  // in UV
      for (int k = 0; k < n; ++k) probe(levels, uv + (k + 0.5 - 0.5 * n) * step, level, max_lod_, 1.0 / n, scratch);
    }
    out.readChannels(kind, scratch.data());
  }
}

Image LodScene::render(const Camera& camera, glm::dvec3 light, Variant variant, const ShadingOptions& options, MapFilter map_filter) const {
  Image image(camera.width, camera.height);
  const Mesh& mesh = *mesh_;
  const double radius = computeBounds(mesh.positions).diagonal() / 2;
  const glm::vec3 eye(camera.eye);
  const MapSet used = mapsUsedBy(variant);
  MapSet present = MapSet::none();
  for (MapKind k : kMapKinds) present.set(k, maps_.has(k) && used.has(k));
  forEachPixel(camera, [&](int x, int y) {
    const glm::dvec3 d = camera.rawDirection(x + 0.5, y + 0.5), dir = glm::normalize(d);
    const std::optional<RayHit> hit = scene_.intersect(eye, glm::vec3(dir), 0.0f, std::numeric_limits<float>::infinity());
    if (!hit) return;
    const size_t i = static_cast<size_t>(y) * camera.width + x;
    image.coverage[i] = 1.0f;
    const glm::uvec3 tri = mesh.triangles[hit->face];
    const double w1 = hit->uv.x, w2 = hit->uv.y, w0 = 1 - w1 - w2;
    const glm::dvec3 a(mesh.positions[tri.x]), b(mesh.positions[tri.y]), c(mesh.positions[tri.z]);
    glm::dvec3 ng = glm::cross(b - a, c - a);
    const double ng_len = glm::length(ng);
    ng = ng_len > 0 ? ng / ng_len : -dir;
    glm::dvec3 g = mesh.hasNormals() ? w0 * glm::dvec3(mesh.normals[tri.x]) + w1 * glm::dvec3(mesh.normals[tri.y]) +
                                           w2 * glm::dvec3(mesh.normals[tri.z])
                                     : ng;
    g = glm::length(g) > 1e-12 ? glm::normalize(g) : ng;
    const glm::dvec3 v = -dir;
    const bool back = glm::dot(ng, v) < 0;
    if (back) ng = -ng, g = -g;
    if (glm::dot(ng, light) <= 0) return;  // the face turns away from the light
    const glm::dvec3 p = w0 * a + w1 * b + w2 * c;
    if (scene_.occluded(glm::vec3(p + rayOffset(p, radius) * ng), glm::vec3(light), 0.0f, std::numeric_limits<float>::infinity()))
      return;

    CoarsePoint coarse;
    coarse.frame = frameAbout(g, tangents_[hit->face]);
    if (mesh.hasColors())
      coarse.color = w0 * glm::dvec3(mesh.colors[tri.x]) + w1 * glm::dvec3(mesh.colors[tri.y]) + w2 * glm::dvec3(mesh.colors[tri.z]);
    else if (mesh.texture && mesh.hasUvs())  // the full mesh as lods[0]
      coarse.color = glm::dvec3(mesh.texture->sample(glm::vec2(w0 * glm::dvec2(mesh.corner_uvs[3 * hit->face]) +
                                                               w1 * glm::dvec2(mesh.corner_uvs[3 * hit->face + 1]) +
                                                               w2 * glm::dvec2(mesh.corner_uvs[3 * hit->face + 2]))));
    else
      coarse.color = glm::dvec3(mesh.material.base_color);
    Footprint footprint;
    thread_local std::vector<float> scratch;
    thread_local TexelMoments moments;
    if (!back && mesh.hasUvs() && (present.has(MapKind::NormalMoments) || present.has(MapKind::Color) ||
                                   present.has(MapKind::ColorNormal) || present.has(MapKind::Horizon))) {
      // Ray differentials: the next pixel's rays meet the triangle's plane at p + dp.
      auto onPlane = [&](glm::dvec3 ray) { return camera.eye + ray * (glm::dot(a - camera.eye, ng) / glm::dot(ray, ng)); };
      const glm::dvec3 e1 = b - a, e2 = c - a;
      const double d11 = glm::dot(e1, e1), d12 = glm::dot(e1, e2), d22 = glm::dot(e2, e2), det = d11 * d22 - d12 * d12;
      const glm::dvec2 uv0(mesh.corner_uvs[3 * hit->face]), uv1(mesh.corner_uvs[3 * hit->face + 1]), uv2(mesh.corner_uvs[3 * hit->face + 2]);
      auto uvAt = [&](glm::dvec3 q) {
        const glm::dvec3 r = q - a;
        const double r1 = glm::dot(r, e1), r2 = glm::dot(r, e2);
        const double s = (d22 * r1 - d12 * r2) / det, t = (d11 * r2 - d12 * r1) / det;
        return (1 - s - t) * uv0 + s * uv1 + t * uv2;
      };
      const glm::dvec2 uv = w0 * uv0 + w1 * uv1 + w2 * uv2;
      glm::dvec2 duv_dx(0.0), duv_dy(0.0);
      if (std::abs(det) > 0) {
        const glm::dvec3 px = onPlane(camera.rawDirection(x + 1.5, y + 0.5)), py = onPlane(camera.rawDirection(x + 0.5, y + 1.5));
        duv_dx = uvAt(px) - uv, duv_dy = uvAt(py) - uv;
        if (!std::isfinite(duv_dx.x + duv_dx.y + duv_dy.x + duv_dy.y)) duv_dx = duv_dy = glm::dvec2(0.0);
      }
      filter(map_filter, uv, duv_dx, duv_dy, moments, scratch);
      footprint = normalizeMoments(moments, present);
    }
    image.rgb[i] = glm::vec3(shadeVariant(variant, footprint, mesh.material, coarse, light, v, options));
  });
  return image;
}

}  // namespace aplod
