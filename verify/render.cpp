#include "verify/render.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <map>
#include <numbers>

#include <glm/geometric.hpp>
#include <tbb/blocked_range2d.h>
#include <tbb/parallel_for.h>

#include "lod/hash_random.h"
#include "prefilter/brdf.h"

namespace aplod {

namespace {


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
  const int n = std::max(1, static_cast<int>(std::ceil(std::sqrt(static_cast<double>(std::max(spp, 1))) - 1e-9)));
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
    for (int h = 0; h < 2; ++h)
      if (count[h] > 0) {
        half[h].rgb[i] = glm::vec3(sum[h] / double(count[h]));
        half[h].coverage[i] = static_cast<float>(double(hits[h]) / count[h]);
      }
  });
  ReferenceRender out;
  out.spp = n * n;
  out.noise_floor = n > 1 ? noiseFloor(half[0], half[1]) : 0.0;  // one sample: no halves to compare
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
  for (const std::vector<MapLevel>& levels : s->levels_)
    if (!levels.empty()) {
      for (const std::vector<MapLevel>& other : s->levels_)
        if (!other.empty() && (other.size() != levels.size() || other[0].width != levels[0].width || other[0].height != levels[0].height))
          return Error{asset.folder + ": LOD " + std::to_string(index) + ": its maps differ in size"};
      if (mesh.hasUvs()) s->labelCharts(levels[0].width, levels[0].height, static_cast<int>(levels.size()));
      break;
    }
  // The atlas's tangent per face (dP/du), the frame the horizon azimuths are measured in.
  s->tangents_.resize(mesh.triangleCount());
  for (size_t f = 0; f < mesh.triangleCount(); ++f) s->tangents_[f] = faceUvTangent(mesh, f);
  return s;
}

void LodScene::labelCharts(int width, int height, int levels) {
  const Mesh& mesh = *mesh_;
  const size_t nf = mesh.triangleCount();
  // Charts: faces joined across edges whose two corners have the same UVs on both sides.
  std::vector<uint32_t> parent(nf);
  for (uint32_t f = 0; f < nf; ++f) parent[f] = f;
  auto find = [&](uint32_t f) {
    while (parent[f] != f) f = parent[f] = parent[parent[f]];
    return f;
  };
  std::map<std::pair<uint32_t, uint32_t>, std::vector<std::pair<uint32_t, int>>> edges;  // -> (face, corner of the edge's start)
  for (uint32_t f = 0; f < nf; ++f)
    for (int k = 0; k < 3; ++k) {
      const uint32_t a = mesh.triangles[f][k], b = mesh.triangles[f][(k + 1) % 3];
      edges[{std::min(a, b), std::max(a, b)}].emplace_back(f, k);
    }
  for (const auto& [key, sides] : edges)
    for (size_t i = 1; i < sides.size(); ++i) {
      const auto [f, k] = sides[0];
      const auto [g, m] = sides[i];
      auto uvOf = [&](uint32_t face, int corner, uint32_t vertex) {
        for (int c = 0; c < 3; ++c)
          if (mesh.triangles[face][c] == vertex) return mesh.corner_uvs[3 * face + c];
        return mesh.corner_uvs[3 * face + corner];
      };
      if (uvOf(f, k, key.first) == uvOf(g, m, key.first) && uvOf(f, k, key.second) == uvOf(g, m, key.second)) parent[find(f)] = find(g);
    }

  // Level 0: a texel belongs to the charts whose triangles overlap its square.
  ChartLevel base{width, height, std::vector<int32_t>(static_cast<size_t>(width) * height, -1)};
  for (uint32_t f = 0; f < nf; ++f) {
    glm::dvec2 t[3];
    for (int k = 0; k < 3; ++k) {
      const glm::vec2 uv = mesh.corner_uvs[3 * f + k];
      t[k] = glm::dvec2(uv.x * width, (1 - uv.y) * height);
    }
    const glm::dvec2 lo = glm::min(glm::min(t[0], t[1]), t[2]), hi = glm::max(glm::max(t[0], t[1]), t[2]);
    const int x0 = std::max(0, static_cast<int>(std::floor(lo.x))), x1 = std::min(width - 1, static_cast<int>(std::floor(hi.x)));
    const int y0 = std::max(0, static_cast<int>(std::floor(lo.y))), y1 = std::min(height - 1, static_cast<int>(std::floor(hi.y)));
    const int32_t chart = static_cast<int32_t>(find(f));
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) {
        // Separating axes: the square's (covered by the bounding box) and the edges' normals.
        bool overlap = true;
        for (int k = 0; k < 3 && overlap; ++k) {
          const glm::dvec2 e = t[(k + 1) % 3] - t[k], n(-e.y, e.x);
          const double side = glm::dot(t[(k + 2) % 3] - t[k], n);
          double best = -1e300;
          for (int c = 0; c < 4; ++c) best = std::max(best, (side >= 0 ? 1 : -1) * glm::dot(glm::dvec2(x + (c & 1), y + (c >> 1)) - t[k], n));
          if (best < 0) overlap = false;
        }
        if (!overlap) continue;
        int32_t& id = base.id[static_cast<size_t>(y) * width + x];
        id = id == -1 || id == chart ? chart : -2;
      }
  }
  charts_.clear();
  charts_.push_back(std::move(base));
  while (static_cast<int>(charts_.size()) < levels) {
    const ChartLevel& fine = charts_.back();
    ChartLevel coarse{std::max(1, fine.width / 2), std::max(1, fine.height / 2), {}};
    coarse.id.assign(static_cast<size_t>(coarse.width) * coarse.height, -1);
    for (int y = 0; y < coarse.height; ++y)
      for (int x = 0; x < coarse.width; ++x) {
        int32_t id = -1;
        for (int dy = 0; dy < 2; ++dy)
          for (int dx = 0; dx < 2; ++dx) {
            const int fx = std::min(2 * x + dx, fine.width - 1), fy = std::min(2 * y + dy, fine.height - 1);
            const int32_t c = fine.id[static_cast<size_t>(fy) * fine.width + fx];
            if (c == -1) continue;
            id = id == -1 || id == c ? c : -2;
          }
        coarse.id[static_cast<size_t>(y) * coarse.width + x] = id;
      }
    charts_.push_back(std::move(coarse));
  }
}

bool LodScene::oneChart(int level, glm::dvec2 uv) const {
  if (charts_.empty()) return true;
  const ChartLevel& c = charts_[static_cast<size_t>(std::min(level, static_cast<int>(charts_.size()) - 1))];
  const double tx = uv.x * c.width - 0.5, ty = (1 - uv.y) * c.height - 0.5;
  const int ix = static_cast<int>(std::floor(tx)), iy = static_cast<int>(std::floor(ty));
  int32_t id = -1;
  for (int dy = 0; dy < 2; ++dy)
    for (int dx = 0; dx < 2; ++dx) {
      const int x = ix + dx, y = iy + dy;
      if (x < 0 || y < 0 || x >= c.width || y >= c.height) continue;
      const int32_t t = c.id[static_cast<size_t>(y) * c.width + x];
      if (t == -1) continue;
      if (t == -2 || (id != -1 && t != id)) return false;
      id = t;
    }
  return true;
}

void LodScene::probe(const std::vector<MapLevel>& levels, glm::dvec2 uv, double lod, double weight, std::vector<float>& sum) const {
  lod = std::clamp(lod, 0.0, static_cast<double>(levels.size() - 1));
  // The coarsest level used must keep its taps within the chart; finer ones then do too.
  for (int top = static_cast<int>(std::ceil(lod)); top > 0; --top)
    if (oneChart(top, uv)) break;
    else lod = std::min(lod, top - 1.0);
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
  // Cleared in place: the renderer calls this per pixel with a thread's own `out`.
  out.coverage = 0;
  out.n = out.k = glm::dvec3(0.0);
  out.nn = Sym3{};
  out.kn = glm::dmat3(0.0);
  out.horizon.assign(2 * static_cast<size_t>(azimuths_), 0.0);
  for (MapKind kind : kMapKinds) {
    const std::vector<MapLevel>& levels = levels_[static_cast<size_t>(kind)];
    if (levels.empty()) continue;
    const glm::dvec2 size(levels[0].width, levels[0].height);
    // The footprint's axes in level-0 texels.
    glm::dvec2 major = duv_dx * size, minor = duv_dy * size;
    if (glm::length(minor) > glm::length(major)) std::swap(major, minor);
    const double a = std::max(glm::length(major), 1e-12), b = std::max(glm::length(minor), 1e-12);
    scratch.assign(static_cast<size_t>(levels[0].channels), 0.0f);
    if (filter == MapFilter::Box) {
      // The pixel's parallelogram, covered by a grid of probes each a quarter of its minor
      // side (half per axis): close to the box filter the reference applies.
      const int nb = 2, na = std::min(2 * kMaxAnisotropy, nb * static_cast<int>(std::ceil(a / b - 1e-9)));
      const double level = std::log2(std::max(b / nb, a / na));
      const glm::dvec2 u_major = major / size, u_minor = minor / size;
      for (int i = 0; i < na; ++i)
        for (int j = 0; j < nb; ++j)
          probe(levels, uv + ((i + 0.5) / na - 0.5) * u_major + ((j + 0.5) / nb - 0.5) * u_minor, level, 1.0 / (na * nb), scratch);
    } else if (filter == MapFilter::Trilinear || a <= 1.5 * b) {
      probe(levels, uv, std::log2(a), 1.0, scratch);
    } else {
      // Probes evenly along the major axis, over the middle of each of `n` segments, at the
      // level of the segment length (the minor axis, or longer where n is capped).
      const int n = std::min(kMaxAnisotropy, static_cast<int>(std::ceil(a / b)));
      const double level = std::log2(std::max(b, a / n));
      const glm::dvec2 step = major / size / double(n);  // in UV
      for (int k = 0; k < n; ++k) probe(levels, uv + (k + 0.5 - 0.5 * n) * step, level, 1.0 / n, scratch);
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
