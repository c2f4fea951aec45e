#include "verify/map_sampler.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <utility>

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
  CHECK_LE(shape->size(), kMaxLevels);
  if (4 * s.lanes() > kMaxStride)
    return Error{asset.folder + ": LOD " + std::to_string(index) + ": its maps hold " + std::to_string(s.stride_) +
                 " channels, more than the renderer reads (" + std::to_string(kMaxStride) + ")"};
  for (size_t l = 0; l < shape->size(); ++l) {
    Level level{(*shape)[l].width, (*shape)[l].height, {}};
    const size_t count = static_cast<size_t>(level.width) * level.height;
    // The last texel's lanes read up to 3 floats past it (zero).
    level.texels.assign(count * static_cast<size_t>(s.stride_) + 3, 0.0f);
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

template <class Fn>
void MapSampler::forEachTap(const FilterProbe& p, Fn&& fn) const {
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
        fn(level, x, y, w_level * (dx ? ax : 1 - ax) * (dy ? ay : 1 - ay));
      }
  }
}

void footprintProbes(MapFilter filter, glm::dvec2 uv, glm::dvec2 duv_dx, glm::dvec2 duv_dy, glm::dvec2 size,
                     std::vector<FilterProbe>& probes) {
  probes.clear();
  // The footprint's axes in level-0 texels.
  glm::dvec2 major = duv_dx * size, minor = duv_dy * size;
  double a2 = glm::dot(major, major), b2 = glm::dot(minor, minor);
  if (b2 > a2) std::swap(major, minor), std::swap(a2, b2);
  const double a = std::max(std::sqrt(a2), 1e-12), b = std::max(std::sqrt(b2), 1e-12);
  if (filter == MapFilter::Box) {
    // The pixel's parallelogram, covered by a grid of probes each a quarter of its minor
    // side (half per axis): close to the box filter the reference applies.
    const int nb = 2, na = std::min(2 * kMaxAnisotropy, nb * static_cast<int>(std::ceil(a / b - 1e-9)));
    const double level = std::log2(std::max(b / nb, a / na)), weight = 1.0 / (na * nb);
    const glm::dvec2 u_major = major / size, u_minor = minor / size;
    probes.resize(static_cast<size_t>(na * nb));
    FilterProbe* p = probes.data();
    for (int i = 0; i < na; ++i) {
      const glm::dvec2 along = uv + ((i + 0.5) / na - 0.5) * u_major;
      for (int j = 0; j < nb; ++j) *p++ = {along + ((j + 0.5) / nb - 0.5) * u_minor, level, weight};
    }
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

// A MIP level's window of texel weights: the rectangle from (x0, y0), its weights from
// `offset` in the weight buffer, row by row.
struct Window {
  int x0, y0, width, height;
  size_t offset;
};

// The windows of a lookup, by level: at[l] is set where bit l of `used` is (nothing else is
// initialised: a lookup uses two or three of them).
// The texels (x0..x1, y0..y1, unclamped) whose bilinear taps start at the points of the UV
// box [lo, hi] on a level of width x height texels (centres at (i + 0.5) / width, v = 0 the
// bottom row): the floor of each point's texel coordinates, as forEachTap takes it.
struct TexelRange {
  int x0, x1, y0, y1;
};
TexelRange tapStarts(glm::dvec2 lo, glm::dvec2 hi, int width, int height) {
  return {static_cast<int>(std::floor(lo.x * width - 0.5)), static_cast<int>(std::floor(hi.x * width - 0.5)),
          static_cast<int>(std::floor((1 - hi.y) * height - 0.5)),
          static_cast<int>(std::floor((1 - lo.y) * height - 0.5))};
}

template <size_t Levels>
struct Windows {
  Window at[Levels];
  uint32_t used = 0;
  bool has(size_t level) const { return (used >> level) & 1; }
};

// out[k] += w texel[k] for every texel of the windows with a weight, lane by lane, `N`
// lanes of 4 floats a texel (0: `lanes`, known at run time only; a known count keeps the
// sums in registers); each weight is cleared as it is read.
template <size_t N, class Levels, class LevelWindows>
void sumWindows(const Levels& levels, const LevelWindows& windows, double* weights, size_t stride, size_t lanes,
                Lanes* out) {
  constexpr size_t kFixed = N == 0 ? 32 : N;
  const size_t n = N == 0 ? lanes : N;
  Lanes sum[kFixed];
  for (size_t k = 0; k < n; ++k) sum[k] = out[k];
  for (uint32_t used = windows.used; used != 0; used &= used - 1) {
    const size_t level = static_cast<size_t>(__builtin_ctz(used));
    const Window& window = windows.at[level];
    const auto& m = levels[level];
    double* row = weights + window.offset;
    for (int y = 0; y < window.height; ++y, row += window.width) {
      const float* texel = m.texels.data() + (static_cast<size_t>(window.y0 + y) * m.width + window.x0) * stride;
      for (int x = 0; x < window.width; ++x, texel += stride) {
        if (row[x] == 0) continue;
        const float w = static_cast<float>(row[x]);
        row[x] = 0;
        for (size_t k = 0; k < n; ++k) {
          Lanes v;
          __builtin_memcpy(&v, texel + 4 * k, sizeof v);
          sum[k] += w * v;
        }
      }
    }
  }
  for (size_t k = 0; k < n; ++k) out[k] = sum[k];
}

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
  footprintProbes(filter, uv, duv_dx, duv_dy, glm::dvec2(levels_[0].width, levels_[0].height), probes);
  // Neighbouring probes share texels: their weights are summed in a dense window per MIP
  // level (the probes' bounding box there and the next texel), and each texel is then read
  // once, row by row, for every map at once (a texel's channels of all the maps are
  // adjacent: Level). The window is cleared as it is read.
  glm::dvec2 lo = probes[0].uv, hi = lo;
  bool one_level = true;
  for (const FilterProbe& p : probes)
    lo = glm::min(lo, p.uv), hi = glm::max(hi, p.uv), one_level = one_level && p.level == probes[0].level;
  constexpr size_t kWeights = 4096;
  thread_local std::vector<double> weights(kWeights, 0.0);
  Windows<kMaxLevels> windows;
  size_t size = 0;
  // The window of `level` over the probes, clamped to the level's texels (`inside`: whether
  // it needed no clamping); false where the windows would not fit in the buffer.
  auto openWindow = [&](int level, bool* inside) {
    const Level& m = levels_[static_cast<size_t>(level)];
    Window& window = windows.at[static_cast<size_t>(level)];
    // The taps' starts and the next texel.
    const TexelRange r = tapStarts(lo, hi, m.width, m.height);
    const int x0 = r.x0, x1 = r.x1 + 1, y0 = r.y0, y1 = r.y1 + 1;
    if (inside) *inside = x0 >= 0 && y0 >= 0 && x1 < m.width && y1 < m.height;
    windows.used |= uint32_t{1} << level;
    window.x0 = std::max(0, x0), window.y0 = std::max(0, y0);
    window.width = std::max(0, std::min(m.width - 1, x1) - window.x0 + 1);
    window.height = std::max(0, std::min(m.height - 1, y1) - window.y0 + 1);
    window.offset = size;
    size += static_cast<size_t>(window.width) * window.height;
    return size <= kWeights;
  };
  // The common case: the probes share their level (every filter's do), their windows lie
  // inside the levels, and every probe's taps at the coarser level are in one chart, so
  // none backs off; then each probe's bilinear weights go straight into the windows.
  bool done = false;
  if (one_level) {
    const int last = static_cast<int>(levels_.size()) - 1;
    const double lod = std::clamp(probes[0].level, 0.0, static_cast<double>(last));
    const int top = static_cast<int>(std::ceil(lod));
    const int l0 = static_cast<int>(std::floor(lod)), l1 = std::min(l0 + 1, last);
    const double between = lod - l0;
    bool inside = true, fits = openWindow(l0, &inside);
    if (fits && inside && between > 0 && l1 != l0) fits = openWindow(l1, &inside);
    // The windows' texels are fetched while the charts are checked and the weights found.
    if (fits && inside)
      for (const int level : {l0, l1})
        if (windows.has(static_cast<size_t>(level))) {
          const Window& window = windows.at[static_cast<size_t>(level)];
          const Level& m = levels_[static_cast<size_t>(level)];
          const size_t row_bytes =
              (static_cast<size_t>(window.width) * static_cast<size_t>(stride_) + 3) * sizeof(float);
          for (int y = 0; y < window.height; ++y) {
            const char* row = reinterpret_cast<const char*>(
                m.texels.data() + (static_cast<size_t>(window.y0 + y) * m.width + window.x0) * stride_);
            for (size_t b = 0; b < row_bytes; b += 64) __builtin_prefetch(row + b);
            __builtin_prefetch(row + row_bytes - 1);
          }
        }
    bool shared = true;
    if (fits && inside && top > 0 && !charts_.empty()) {
      const ChartLevel& c = charts_[static_cast<size_t>(std::min(top, static_cast<int>(charts_.size()) - 1))];
      const TexelRange r = tapStarts(lo, hi, c.width, c.height);
      shared = r.x0 >= 0 && r.y0 >= 0 && r.x1 < c.width && r.y1 < c.height;
      for (int y = r.y0; y <= r.y1 && shared; ++y)
        for (int x = r.x0; x <= r.x1 && shared; ++x) shared = c.one[static_cast<size_t>(y) * c.width + x] != 0;
    }
    if (fits && inside && shared) {
      for (int pass = 0; pass < 2; ++pass) {
        const double share = pass == 0 ? 1 - between : between;
        if (share <= 0) continue;
        const int level = pass == 0 ? l0 : l1;
        const Level& m = levels_[static_cast<size_t>(level)];
        const Window& window = windows.at[static_cast<size_t>(level)];
        double* base = weights.data() + window.offset;
        for (const FilterProbe& p : probes) {
          const double w_level = p.weight * share;
          const double tx = p.uv.x * m.width - 0.5, ty = (1 - p.uv.y) * m.height - 0.5;
          // tx, ty >= 0 inside the window: truncation is floor.
          const int ix = static_cast<int>(tx), iy = static_cast<int>(ty);
          const double ax = tx - ix, ay = ty - iy;
          double* w = base + static_cast<size_t>(iy - window.y0) * window.width + (ix - window.x0);
          w[0] += w_level * (1 - ax) * (1 - ay);
          w[1] += w_level * ax * (1 - ay);
          w[window.width] += w_level * (1 - ax) * ay;
          w[window.width + 1] += w_level * ax * ay;
        }
      }
      done = true;
    } else {
      windows.used = 0;  // opened, nothing written yet
      size = 0;
    }
  }
  // Otherwise tap by tap, each probe at its own level: into windows clamped to the levels
  // where they fit (a tap outside a level is empty), else read at once.
  const size_t lanes = static_cast<size_t>(this->lanes());
  Lanes sum[kMaxStride / 4];
  for (size_t k = 0; k < lanes; ++k) sum[k] = Lanes{};
  if (!done) {
    bool fits = true;
    for (const FilterProbe& p : probes)
      forEachTap(p, [&](int level, int x, int y, double w) {
        if (!windows.has(static_cast<size_t>(level)) && fits && !openWindow(level, nullptr)) {
          std::fill_n(weights.begin(), std::min(size, kWeights), 0.0);
          fits = false;
        }
        if (!fits) return;
        const Window& window = windows.at[static_cast<size_t>(level)];
        weights[window.offset + static_cast<size_t>(y - window.y0) * window.width + (x - window.x0)] += w;
      });
    if (!fits) {
      for (const FilterProbe& p : probes)
        forEachTap(p, [&](int level, int x, int y, double w) {
          const Level& m = levels_[static_cast<size_t>(level)];
          const float* t = m.texels.data() + (static_cast<size_t>(y) * m.width + x) * static_cast<size_t>(stride_);
          for (size_t k = 0; k < lanes; ++k) {
            Lanes v;
            __builtin_memcpy(&v, t + 4 * k, sizeof v);
            sum[k] += static_cast<float>(w) * v;
          }
        });
      windows.used = 0;
    }
  }
  const size_t stride = static_cast<size_t>(stride_);
  // sumWindows with the lane count fixed where it is 8 or less.
  static constexpr auto kSums = []<size_t... N>(std::index_sequence<N...>) {
    return std::array{&sumWindows<N, std::vector<Level>, Windows<kMaxLevels>>...};
  }
  (std::make_index_sequence<9>{});
  kSums[lanes < kSums.size() ? lanes : 0](levels_, windows, weights.data(), stride, lanes, sum);
  float channels[kMaxStride];
  __builtin_memcpy(channels, sum, lanes * sizeof(Lanes));
  for (MapKind kind : kMapKinds)
    if (maps_.has(kind)) out.readChannels(kind, channels + offset_[static_cast<size_t>(kind)]);
}

}  // namespace aplod
