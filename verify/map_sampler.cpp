#include "verify/map_sampler.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>

#include <glm/common.hpp>
#include <glm/geometric.hpp>

#include "util/check.h"

namespace aplod {

Result<MapSampler> MapSampler::load(const Asset& asset, int index) {
  CHECK(index >= 0 && static_cast<size_t>(index) < asset.meshes.size());
  const Mesh& mesh = asset.meshes[static_cast<size_t>(index)];
  MapSampler s;
  auto maps = readLodMaps(asset, index);
  if (!maps) return maps.error();
  s.azimuths_ = maps.value().azimuths;
  s.map_bytes_ = maps.value().bytes;
  s.maps_ = maps.value().maps;
  // Every map over the same atlas, with the same levels: filter() finds its taps once, and
  // reads every map's channels of a texel from one place.
  const std::vector<MapLevel>* shape = nullptr;
  for (MapKind kind : kMapKinds) {
    const std::vector<MapLevel>& levels = maps.value().levels[static_cast<size_t>(kind)];
    if (levels.empty()) continue;
    if (!shape) shape = &levels;
    CHECK_EQ(levels.size(), shape->size());
    for (size_t l = 0; l < levels.size(); ++l)
      CHECK(levels[l].width == (*shape)[l].width && levels[l].height == (*shape)[l].height);
    s.offset_[static_cast<size_t>(kind)] = s.stride_;
    s.stride_ += levels[0].channels;
  }
  if (!shape) return s;
  s.stride_ = (s.stride_ + 3) / 4 * 4;
  if (s.stride_ > kMaxStride)
    return Error{asset.folder + ": LOD " + std::to_string(index) + ": its maps hold " + std::to_string(s.stride_) +
                 " channels, more than the renderer reads (" + std::to_string(kMaxStride) + ")"};
  for (size_t l = 0; l < shape->size(); ++l) {
    Level level{(*shape)[l].width, (*shape)[l].height, {}};
    const size_t count = static_cast<size_t>(level.width) * level.height;
    level.texels.assign(count * static_cast<size_t>(s.stride_), 0.0f);
    for (MapKind kind : kMapKinds) {
      std::vector<MapLevel>& levels = maps.value().levels[static_cast<size_t>(kind)];
      if (levels.empty()) continue;
      const int channels = levels[l].channels;
      const float* from = levels[l].texels.data();
      float* to = level.texels.data() + s.offset_[static_cast<size_t>(kind)];
      for (size_t t = 0; t < count; ++t)
        std::copy_n(from + t * channels, channels, to + t * static_cast<size_t>(s.stride_));
      std::vector<float>().swap(levels[l].texels);  // each map's copy freed as it is merged
    }
    s.levels_.push_back(std::move(level));
  }
  if (mesh.hasUvs())
    s.labelCharts(mesh, s.levels_[0].width, s.levels_[0].height, static_cast<int>(s.levels_.size()),
                  static_cast<size_t>(index) < asset.manifest.lods.size()
                      ? asset.manifest.lods[static_cast<size_t>(index)].gutter
                      : 0);
  return s;
}

void MapSampler::labelCharts(const Mesh& mesh, int width, int height, int levels, int gutter) {
  const size_t nf = mesh.triangleCount();
  // Charts: faces joined across edges whose two corners have the same UVs on both sides.
  std::vector<uint32_t> parent(nf);
  for (uint32_t f = 0; f < nf; ++f) parent[f] = f;
  auto find = [&](uint32_t f) {
    while (parent[f] != f) f = parent[f] = parent[parent[f]];
    return f;
  };
  std::map<std::pair<uint32_t, uint32_t>, std::vector<std::pair<uint32_t, int>>>
      edges;  // -> (face, corner of the edge's start)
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
      if (uvOf(f, k, key.first) == uvOf(g, m, key.first) && uvOf(f, k, key.second) == uvOf(g, m, key.second))
        parent[find(f)] = find(g);
    }

  // Level 0: a texel belongs to the charts whose triangles overlap its square.
  ChartLevel base{width, height, std::vector<int32_t>(static_cast<size_t>(width) * height, -1), {}};
  for (uint32_t f = 0; f < nf; ++f) {
    glm::dvec2 t[3];
    for (int k = 0; k < 3; ++k) {
      const glm::vec2 uv = mesh.corner_uvs[3 * f + k];
      t[k] = glm::dvec2(uv.x * width, (1 - uv.y) * height);
    }
    const glm::dvec2 lo = glm::min(glm::min(t[0], t[1]), t[2]), hi = glm::max(glm::max(t[0], t[1]), t[2]);
    const int x0 = std::max(0, static_cast<int>(std::floor(lo.x))),
              x1 = std::min(width - 1, static_cast<int>(std::floor(hi.x)));
    const int y0 = std::max(0, static_cast<int>(std::floor(lo.y))),
              y1 = std::min(height - 1, static_cast<int>(std::floor(hi.y)));
    const int32_t chart = static_cast<int32_t>(find(f));
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) {
        // Separating axes: the square's (covered by the bounding box) and the edges' normals.
        bool overlap = true;
        for (int k = 0; k < 3 && overlap; ++k) {
          const glm::dvec2 e = t[(k + 1) % 3] - t[k], n(-e.y, e.x);
          const double side = glm::dot(t[(k + 2) % 3] - t[k], n);
          double best = -1e300;
          for (int c = 0; c < 4; ++c)
            best = std::max(best, (side >= 0 ? 1 : -1) * glm::dot(glm::dvec2(x + (c & 1), y + (c >> 1)) - t[k], n));
          if (best < 0) overlap = false;
        }
        if (!overlap) continue;
        int32_t& id = base.id[static_cast<size_t>(y) * width + x];
        id = id == -1 || id == chart ? chart : -2;
      }
  }
  // The gutter (bake/texel_raster.h) holds each chart's surface continued: its texels
  // within `gutter` + 1 of the chart's (a sample within `gutter` of a triangle is at most
  // one texel farther) are the chart's too, so that a level mixing two charts' gutters is
  // seen as mixing charts. The packer keeps 2 `gutter` + 1 texels between two charts.
  for (int pass = 0; pass <= gutter && gutter > 0; ++pass) {
    const std::vector<int32_t> before = base.id;
    for (int y = 0; y < height; ++y)
      for (int x = 0; x < width; ++x) {
        int32_t& id = base.id[static_cast<size_t>(y) * width + x];
        if (before[static_cast<size_t>(y) * width + x] != -1) continue;
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx) {
            const int nx = x + dx, ny = y + dy;
            if (nx < 0 || ny < 0 || nx >= width || ny >= height) continue;
            const int32_t c = before[static_cast<size_t>(ny) * width + nx];
            if (c == -1) continue;
            id = id == -1 || id == c ? c : -2;
          }
      }
  }
  charts_.clear();
  charts_.push_back(std::move(base));
  while (static_cast<int>(charts_.size()) < levels) {
    const ChartLevel& fine = charts_.back();
    ChartLevel coarse{std::max(1, fine.width / 2), std::max(1, fine.height / 2), {}, {}};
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
  for (ChartLevel& c : charts_) {
    c.one.resize(c.id.size());
    for (int y = 0; y < c.height; ++y)
      for (int x = 0; x < c.width; ++x) c.one[static_cast<size_t>(y) * c.width + x] = oneChartAt(c, x, y) ? 1 : 0;
  }
}

bool MapSampler::oneChart(int level, glm::dvec2 uv) const {
  if (charts_.empty()) return true;
  const ChartLevel& c = charts_[static_cast<size_t>(std::min(level, static_cast<int>(charts_.size()) - 1))];
  const double tx = uv.x * c.width - 0.5, ty = (1 - uv.y) * c.height - 0.5;
  const int ix = static_cast<int>(std::floor(tx)), iy = static_cast<int>(std::floor(ty));
  if (ix >= 0 && iy >= 0 && ix < c.width && iy < c.height) return c.one[static_cast<size_t>(iy) * c.width + ix] != 0;
  return oneChartAt(c, ix, iy);
}

bool MapSampler::oneChartAt(const ChartLevel& c, int ix, int iy) {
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

void MapSampler::addTaps(const FilterProbe& p, std::vector<Tap>& taps) const {
  double lod = std::clamp(p.level, 0.0, static_cast<double>(levels_.size() - 1));
  // The coarsest level used must keep its taps within the chart; finer ones then do too.
  for (int top = static_cast<int>(std::ceil(lod)); top > 0; --top)
    if (oneChart(top, p.uv))
      break;
    else
      lod = std::min(lod, top - 1.0);
  const int l0 = static_cast<int>(std::floor(lod)), l1 = std::min(l0 + 1, static_cast<int>(levels_.size()) - 1);
  const double between = lod - l0;
  for (int pass = 0; pass < 2; ++pass) {
    const double w_level = p.weight * (pass == 0 ? 1 - between : between);
    if (w_level <= 0) continue;
    const int level = pass == 0 ? l0 : l1;
    const Level& m = levels_[static_cast<size_t>(level)];
    // Texel centres at (i + 0.5) / width; v = 0 is the bottom row; outside the map is empty.
    const double tx = p.uv.x * m.width - 0.5, ty = (1 - p.uv.y) * m.height - 0.5;
    const int ix = static_cast<int>(std::floor(tx)), iy = static_cast<int>(std::floor(ty));
    const double ax = tx - ix, ay = ty - iy;
    for (int dy = 0; dy < 2; ++dy)
      for (int dx = 0; dx < 2; ++dx) {
        const int x = ix + dx, y = iy + dy;
        if (x < 0 || y < 0 || x >= m.width || y >= m.height) continue;
        taps.push_back(
            {level, static_cast<uint32_t>(y * m.width + x), w_level * (dx ? ax : 1 - ax) * (dy ? ay : 1 - ay)});
      }
  }
}

void footprintProbes(MapFilter filter, glm::dvec2 uv, glm::dvec2 duv_dx, glm::dvec2 duv_dy, glm::dvec2 size,
                     std::vector<FilterProbe>& probes) {
  probes.clear();
  // The footprint's axes in level-0 texels.
  glm::dvec2 major = duv_dx * size, minor = duv_dy * size;
  if (glm::length(minor) > glm::length(major)) std::swap(major, minor);
  const double a = std::max(glm::length(major), 1e-12), b = std::max(glm::length(minor), 1e-12);
  if (filter == MapFilter::Box) {
    // The pixel's parallelogram, covered by a grid of probes each a quarter of its minor
    // side (half per axis): close to the box filter the reference applies.
    const int nb = 2, na = std::min(2 * kMaxAnisotropy, nb * static_cast<int>(std::ceil(a / b - 1e-9)));
    const double level = std::log2(std::max(b / nb, a / na));
    const glm::dvec2 u_major = major / size, u_minor = minor / size;
    for (int i = 0; i < na; ++i)
      for (int j = 0; j < nb; ++j)
        probes.push_back(
            {uv + ((i + 0.5) / na - 0.5) * u_major + ((j + 0.5) / nb - 0.5) * u_minor, level, 1.0 / (na * nb)});
  } else if (filter == MapFilter::Trilinear || a <= 1.5 * b) {
    probes.push_back({uv, std::log2(a), 1.0});
  } else {
    // Probes evenly along the major axis, over the middle of each of `n` segments, at the
    // level of the segment length (the minor axis, or longer where n is capped).
    const int n = std::min(kMaxAnisotropy, static_cast<int>(std::ceil(a / b)));
    const double level = std::log2(std::max(b, a / n));
    const glm::dvec2 step = major / size / double(n);  // in UV
    for (int k = 0; k < n; ++k) probes.push_back({uv + (k + 0.5 - 0.5 * n) * step, level, 1.0 / n});
  }
}

namespace {

// Four float lanes (SSE2, which every x86-64 has; GCC and Clang lower it elsewhere).
typedef float Lanes __attribute__((vector_size(16)));

}  // namespace

void MapSampler::filter(MapFilter filter, glm::dvec2 uv, glm::dvec2 duv_dx, glm::dvec2 duv_dy,
                        TexelMoments& out) const {
  // Cleared in place: the renderer calls this per pixel with a thread's own `out`.
  out.coverage = 0;
  out.n = out.k = glm::dvec3(0.0);
  out.nn = Sym3{};
  out.kn = glm::dmat3(0.0);
  out.horizon.assign(2 * static_cast<size_t>(azimuths_), 0.0);
  if (levels_.empty()) return;
  thread_local std::vector<FilterProbe> probes;
  thread_local std::vector<Tap> taps, merged;
  footprintProbes(filter, uv, duv_dx, duv_dy, glm::dvec2(levels_[0].width, levels_[0].height), probes);
  taps.clear();
  for (const FilterProbe& p : probes) addTaps(p, taps);
  // Neighbouring probes share texels: each texel is read once, with its weights summed,
  // found through a small open-addressed table (at most 64 probes of 8 taps, so at most
  // half full), whose slots are cleared by a new generation rather than rewritten.
  constexpr int kTableBits = 10;
  struct Slot {
    uint64_t key = 0;
    uint32_t generation = 0, tap = 0;
  };
  thread_local std::vector<Slot> table(size_t{1} << kTableBits);
  thread_local uint32_t generation = 0;
  if (++generation == 0) std::fill(table.begin(), table.end(), Slot{}), generation = 1;
  CHECK_LE(taps.size(), table.size() / 2);
  merged.clear();
  for (const Tap& tap : taps) {
    const uint64_t key = (static_cast<uint64_t>(tap.level) << 32) | tap.index;
    size_t slot = (key * 0x9E3779B97F4A7C15ull) >> (64 - kTableBits);
    while (table[slot].generation == generation && table[slot].key != key) slot = (slot + 1) & (table.size() - 1);
    if (table[slot].generation == generation) {
      merged[table[slot].tap].weight += tap.weight;
    } else {
      table[slot] = {key, generation, static_cast<uint32_t>(merged.size())};
      merged.push_back(tap);
    }
  }
  // Every map at once: a texel's channels of all the maps are adjacent (Level).
  const size_t lanes = static_cast<size_t>(stride_) / 4;
  Lanes sum[kMaxStride / 4] = {};
  for (const Tap& tap : merged) {
    const float* t = levels_[static_cast<size_t>(tap.level)].texels.data() + size_t{tap.index} * stride_;
    const float w = static_cast<float>(tap.weight);
    for (size_t k = 0; k < lanes; ++k) {
      Lanes v;
      __builtin_memcpy(&v, t + 4 * k, sizeof v);
      sum[k] += w * v;
    }
  }
  float channels[kMaxStride];
  __builtin_memcpy(channels, sum, static_cast<size_t>(stride_) * sizeof(float));
  for (MapKind kind : kMapKinds)
    if (maps_.has(kind)) out.readChannels(kind, channels + offset_[static_cast<size_t>(kind)]);
}

}  // namespace aplod
