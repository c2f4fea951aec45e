#include "bake/bake_maps.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <mutex>
#include <numbers>
#include <optional>

#include <glm/geometric.hpp>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "lod/hash_random.h"
#include "lod/memory_budget.h"
#include "prefilter/brdf.h"
#include "prefilter/frame.h"

namespace aplod {

namespace {

// Texels are baked in square tiles, each by one task, every texel from its own samples
// alone: the result does not depend on the order the tiles run in, hence not on the thread
// count either.
constexpr int kTile = 32;
// Map selection bakes blocks of kSelectionBlock^2 texels, one block in kSelectionStride^2.
constexpr int kSelectionBlock = 4;
constexpr int kSelectionStride = 4;
constexpr uint32_t kNone = UINT32_MAX;


// A coarse triangle as the rasterizer sees it.
struct Triangle {
  glm::dvec2 texel[3];      // corner positions in texels: x right, y down (row 0 at the top)
  glm::dvec2 e1, e2;        // texel[1] - texel[0], texel[2] - texel[0]
  double inv_det = 0;       // 1 / cross(e1, e2); 0: no area in the atlas, never sampled
  glm::ivec2 lo{0}, hi{-1};  // the texels its bounding box touches (inclusive)
  glm::dvec3 tangent{0.0};  // world-space dP/du of the atlas, the horizon azimuths' origin
};

// What one texel's samples produced.
struct TexelResult {
  TexelMoments moments;
  glm::dvec3 g_sum{0.0};          // coarse normals and colours over the covered samples,
  glm::dvec3 coarse_color_sum{0.0};  // for map selection
  std::vector<double> horizons;   // selection only: 1 + 3 N numbers per traced sample (see bakeTile)
  int covered = 0;
  explicit TexelResult(int azimuths) : moments(azimuths) {}
};

struct Counters {
  size_t samples = 0, covered = 0, misses = 0, rays = 0;
  void operator+=(const Counters& o) {
    samples += o.samples, covered += o.covered, misses += o.misses, rays += o.rays;
  }
};

class Baker {
 public:
  // `coarse_scene`: the coarse mesh's scene, for map selection's horizons (may be null
  // when no pass keeps them).
  Baker(const FineSurface& fine, const Mesh& coarse, const RayScene* coarse_scene, int width, int height, double error,
        const BakeOptions& options)
      : fine_(fine), coarse_(coarse), coarse_scene_(coarse_scene), width_(width), height_(height), o_(options) {
    const double diagonal = computeBounds(coarse.positions).diagonal();
    // An LOD whose error is (near) zero still needs a cage wider than the float rounding of
    // its coordinates: at least 1e-5 of its size.
    const double e = std::max(error, 1e-5 * std::max(diagonal, 1e-30));
    cage_ = o_.cage * e;
    radius_ = o_.horizon_radius * e;
    s_ = std::max(1, o_.samples);
    n_ = std::max(1, o_.horizon_azimuths);
    setUpTriangles();
    binTriangles();
    // The horizon samples of a texel: a diagonal walk through the s x s strata (stride
    // s + 1 is coprime to s^2) from the stratum at the centre, so that a few of them spread.
    const int count = s_ * s_;
    for (int k = 0; k < count; ++k) horizon_order_.push_back((k * (s_ + 1) + (s_ / 2) * s_ + s_ / 2) % count);
    for (int i = 0; i < n_; ++i) {
      const double phi = 2 * std::numbers::pi * i / n_;
      azimuth_cos_.push_back(std::cos(phi));
      azimuth_sin_.push_back(std::sin(phi));
    }
  }

  // Bakes the texels of the blocks of kSelectionBlock^2 with block x % stride == block y %
  // stride == stride / 2 (every texel for stride 1); `sink(x, y, result)` is called for
  // each, from many threads, each texel once.
  template <class Sink>
  Counters run(int stride, bool color, bool horizon, bool keep_horizons, const ProgressFn& progress, Sink&& sink) const {
    std::mutex mutex;
    std::atomic<size_t> done{0};
    std::vector<Counters> per_tile(static_cast<size_t>(tiles_x_) * tiles_y_);
    tbb::parallel_for(tbb::blocked_range<size_t>(0, per_tile.size(), 1), [&](const tbb::blocked_range<size_t>& range) {
      for (size_t tile = range.begin(); tile != range.end(); ++tile) {
        per_tile[tile] = bakeTile(tile, stride, color, horizon, keep_horizons, sink);
        const size_t finished = ++done;
        if (progress && finished % 16 == 0) {
          std::lock_guard lock(mutex);
          progress(double(finished) / per_tile.size());
        }
      }
    });
    Counters total;
    for (const Counters& c : per_tile) total += c;
    return total;
  }

  double cage() const { return cage_; }
  double radius() const { return radius_; }

 private:
  void setUpTriangles() {
    triangles_.resize(coarse_.triangleCount());
    if (!coarse_.hasUvs()) return;
    for (size_t f = 0; f < coarse_.triangleCount(); ++f) {
      Triangle& t = triangles_[f];
      glm::dvec2 uv[3];
      for (int k = 0; k < 3; ++k) {
        uv[k] = glm::dvec2(coarse_.corner_uvs[3 * f + k]);
        t.texel[k] = glm::dvec2(uv[k].x * width_, (1 - uv[k].y) * height_);
      }
      t.e1 = t.texel[1] - t.texel[0];
      t.e2 = t.texel[2] - t.texel[0];
      const double det = t.e1.x * t.e2.y - t.e1.y * t.e2.x;
      if (!(std::abs(det) > 1e-12) || !std::isfinite(det)) continue;
      t.inv_det = 1 / det;
      glm::dvec2 lo = glm::min(glm::min(t.texel[0], t.texel[1]), t.texel[2]);
      glm::dvec2 hi = glm::max(glm::max(t.texel[0], t.texel[1]), t.texel[2]);
      t.lo = glm::ivec2(std::clamp(static_cast<int>(std::floor(lo.x)), 0, width_ - 1),
                        std::clamp(static_cast<int>(std::floor(lo.y)), 0, height_ - 1));
      t.hi = glm::ivec2(std::clamp(static_cast<int>(std::floor(hi.x)), 0, width_ - 1),
                        std::clamp(static_cast<int>(std::floor(hi.y)), 0, height_ - 1));
      t.tangent = faceUvTangent(coarse_, f);
    }
  }

  void binTriangles() {
    tiles_x_ = (width_ + kTile - 1) / kTile;
    tiles_y_ = (height_ + kTile - 1) / kTile;
    tile_start_.assign(static_cast<size_t>(tiles_x_) * tiles_y_ + 1, 0);
    auto forTiles = [&](const Triangle& t, auto&& fn) {
      if (t.inv_det == 0) return;
      for (int ty = t.lo.y / kTile; ty <= t.hi.y / kTile; ++ty)
        for (int tx = t.lo.x / kTile; tx <= t.hi.x / kTile; ++tx) fn(static_cast<size_t>(ty) * tiles_x_ + tx);
    };
    for (const Triangle& t : triangles_) forTiles(t, [&](size_t tile) { ++tile_start_[tile + 1]; });
    for (size_t i = 1; i < tile_start_.size(); ++i) tile_start_[i] += tile_start_[i - 1];
    tile_triangles_.resize(tile_start_.back());
    std::vector<uint32_t> fill(tile_start_.begin(), tile_start_.end() - 1);
    for (uint32_t f = 0; f < triangles_.size(); ++f)
      forTiles(triangles_[f], [&](size_t tile) { tile_triangles_[fill[tile]++] = f; });
  }

  glm::dvec2 samplePosition(int x, int y, int j) const {
    const uint64_t h = splitmix(splitmix((static_cast<uint64_t>(y) << 32) | static_cast<uint32_t>(x)) + static_cast<uint64_t>(j));
    const double jx = unitInterval(h), jy = unitInterval(splitmix(h));
    return glm::dvec2(x + ((j % s_) + jx) / s_, y + ((j / s_) + jy) / s_);
  }

  // The highest occluded elevation in azimuth i of `frame` seen from `origin` (just above
  // a facet of `scene` with unit normal `facet`, facing g), within `reach`. Every
  // direction below the facet's own plane is occluded by the facet: the search bisects
  // from that elevation up to pi/2. (Bisecting from -pi/2 with an offset origin instead
  // lets rays just below a convex surface's tangent plane slip past it: a bias of
  // 2 sqrt(curvature x offset), 3 degrees on the tests' waves.)
  double horizonAngle(const RayScene& scene, float reach, glm::vec3 origin, glm::dvec3 facet, const Frame& frame, int i,
                      size_t& rays) const {
    const glm::dvec3 d = azimuth_cos_[i] * frame.t + azimuth_sin_[i] * frame.b;
    const double facing = glm::dot(facet, frame.n);
    double lo = facing > 1e-9 ? std::atan(-glm::dot(facet, d) / facing) : -std::numbers::pi / 2, hi = std::numbers::pi / 2;
    for (int step = 0; step < o_.horizon_steps; ++step) {
      const double mid = 0.5 * (lo + hi);
      const glm::dvec3 w = std::cos(mid) * d + std::sin(mid) * frame.n;
      ++rays;
      if (scene.occluded(origin, glm::vec3(w), 0.0f, reach))
        lo = mid;
      else
        hi = mid;
    }
    return 0.5 * (lo + hi);
  }

  // How far off a facet at p a horizon ray starts: a little more than the float rounding
  // of the coordinates.
  double offFacet(glm::dvec3 p) const {
    const double scale = std::max({std::abs(p.x), std::abs(p.y), std::abs(p.z)});
    return std::max(1e-4 * radius_, 4e-7 * scale);
  }

  template <class Sink>
  Counters bakeTile(size_t tile, int stride, bool color, bool horizon, bool keep_horizons, Sink& sink) const {
    Counters counters;
    const uint32_t* begin = tile_triangles_.data() + tile_start_[tile];
    const uint32_t* end = tile_triangles_.data() + tile_start_[tile + 1];
    if (begin == end) return counters;
    const int x0 = static_cast<int>(tile % tiles_x_) * kTile, y0 = static_cast<int>(tile / tiles_x_) * kTile;
    const int x1 = std::min(x0 + kTile, width_), y1 = std::min(y0 + kTile, height_);
    const int count = s_ * s_;
    auto baked = [&](int c) { return stride == 1 || (c / kSelectionBlock) % stride == stride / 2; };

    // Which triangle each sample falls in (the first in index order, for samples exactly on
    // a shared edge), and where.
    struct Claim {
      uint32_t face = kNone;
      glm::dvec2 bary{0.0};
    };
    std::vector<Claim> claims(static_cast<size_t>(kTile) * kTile * count);
    for (const uint32_t* it = begin; it != end; ++it) {
      const Triangle& t = triangles_[*it];
      for (int y = std::max(t.lo.y, y0); y <= std::min(t.hi.y, y1 - 1); ++y) {
        if (!baked(y)) continue;
        for (int x = std::max(t.lo.x, x0); x <= std::min(t.hi.x, x1 - 1); ++x) {
          if (!baked(x)) continue;
          Claim* texel_claims = &claims[(static_cast<size_t>(y - y0) * kTile + (x - x0)) * count];
          for (int j = 0; j < count; ++j) {
            if (texel_claims[j].face != kNone) continue;
            const glm::dvec2 d = samplePosition(x, y, j) - t.texel[0];
            const double b1 = (d.x * t.e2.y - d.y * t.e2.x) * t.inv_det, b2 = (t.e1.x * d.y - t.e1.y * d.x) * t.inv_det;
            if (b1 >= 0 && b2 >= 0 && b1 + b2 <= 1) texel_claims[j] = {*it, {b1, b2}};
          }
        }
      }
    }

    std::vector<double> angles(static_cast<size_t>(n_));
    for (int y = y0; y < y1; ++y) {
      if (!baked(y)) continue;
      for (int x = x0; x < x1; ++x) {
        if (!baked(x)) continue;
        const Claim* texel_claims = &claims[(static_cast<size_t>(y - y0) * kTile + (x - x0)) * count];
        if (std::none_of(texel_claims, texel_claims + count, [](const Claim& c) { return c.face != kNone; })) continue;
        TexelResult result(n_);
        MomentAccumulator acc(n_);
        int traced = 0;
        for (int k = 0; k < count; ++k) {
          const Claim& claim = texel_claims[horizon_order_[k]];
          if (claim.face == kNone) {
            acc.addUncovered();
            continue;
          }
          ++counters.samples;
          const glm::uvec3 tri = coarse_.triangles[claim.face];
          const double w1 = claim.bary.x, w2 = claim.bary.y, w0 = 1 - w1 - w2;
          const glm::dvec3 x_coarse = w0 * glm::dvec3(coarse_.positions[tri.x]) + w1 * glm::dvec3(coarse_.positions[tri.y]) +
                                      w2 * glm::dvec3(coarse_.positions[tri.z]);
          glm::dvec3 g = coarse_.hasNormals() ? w0 * glm::dvec3(coarse_.normals[tri.x]) + w1 * glm::dvec3(coarse_.normals[tri.y]) +
                                                    w2 * glm::dvec3(coarse_.normals[tri.z])
                                              : glm::dvec3(0.0);
          if (!(glm::length(g) > 1e-12)) g = faceNormalTimes2Area(coarse_, claim.face);
          const double g_len = glm::length(g);
          g = g_len > 0 ? g / g_len : glm::dvec3(0, 0, 1);

          // Along -g, then along +g no farther than the first hit: the nearer wins.
          const glm::vec3 origin(x_coarse), down(-g);
          std::optional<RayHit> hit = fine_.scene().intersect(origin, down, 0.0f, static_cast<float>(cage_));
          std::optional<RayHit> up = fine_.scene().intersect(origin, -down, 0.0f, hit ? hit->t : static_cast<float>(cage_));
          counters.rays += 2;
          if (up) hit = up;
          if (!hit) {
            ++counters.misses;
            acc.addUncovered();
            continue;
          }
          ++counters.covered;
          // The fine surface as seen from the coarse surface's side: a mesh wound (and
          // normalled) inside out, or a fold hit from behind, keeps its normals facing g,
          // as the reference renderer turns them to face the viewer.
          glm::dvec3 n = fine_.shadingNormal(hit->face, hit->uv);
          if (glm::dot(fine_.faceNormal(hit->face), g) < 0) n = -n;
          const glm::dvec3 k_fine = color ? fine_.albedo(hit->face, hit->uv) : glm::dvec3(0.0);
          const double* horizon_angles = nullptr;
          if (horizon && traced < o_.horizon_samples) {
            const glm::dvec3 p = fine_.point(hit->face, hit->uv);
            glm::dvec3 side = fine_.faceNormal(hit->face);
            if (glm::dot(side, g) < 0) side = -side;
            const glm::vec3 h_origin(p + offFacet(p) * side);
            const Frame frame = frameAbout(g, triangles_[claim.face].tangent);
            for (int i = 0; i < n_; ++i)
              angles[i] = horizonAngle(fine_.scene(), static_cast<float>(radius_), h_origin, side, frame, i, counters.rays);
            horizon_angles = angles.data();
            if (keep_horizons) {
              // For map selection: f.g, then per azimuth the horizon, f.d (f the fine facet's
              // normal, d the azimuth's tangent direction: whether a light there is above
              // the facet's plane, where only other geometry can shadow it) and the coarse
              // mesh's own horizon at x at any distance (what the renderer's shadow rays
              // against the LOD already darken).
              glm::dvec3 coarse_side = glm::normalize(faceNormalTimes2Area(coarse_, claim.face));
              if (glm::dot(coarse_side, g) < 0) coarse_side = -coarse_side;
              const glm::vec3 c_origin(x_coarse + offFacet(x_coarse) * coarse_side);
              result.horizons.push_back(glm::dot(side, frame.n));
              for (int i = 0; i < n_; ++i) {
                result.horizons.push_back(angles[i]);
                result.horizons.push_back(glm::dot(side, azimuth_cos_[i] * frame.t + azimuth_sin_[i] * frame.b));
                result.horizons.push_back(coarse_scene_ ? horizonAngle(*coarse_scene_, std::numeric_limits<float>::infinity(),
                                                                       c_origin, coarse_side, frame, i, counters.rays)
                                                        : -std::numbers::pi / 2);
              }
            }
            ++traced;
          }
          acc.addCovered(n, k_fine, horizon_angles);
          ++result.covered;
          result.g_sum += g;
          if (coarse_.hasColors())
            result.coarse_color_sum += w0 * glm::dvec3(coarse_.colors[tri.x]) + w1 * glm::dvec3(coarse_.colors[tri.y]) +
                                       w2 * glm::dvec3(coarse_.colors[tri.z]);
          else
            result.coarse_color_sum += glm::dvec3(coarse_.material.base_color);
        }
        result.moments = acc.result();
        sink(x, y, result);
      }
    }
    return counters;
  }

  const FineSurface& fine_;
  const Mesh& coarse_;
  const RayScene* coarse_scene_;
  int width_, height_;
  BakeOptions o_;
  int s_ = 4, n_ = 8;
  double cage_ = 0, radius_ = 0;
  std::vector<Triangle> triangles_;
  int tiles_x_ = 0, tiles_y_ = 0;
  std::vector<uint32_t> tile_start_, tile_triangles_;
  std::vector<int> horizon_order_;
  std::vector<double> azimuth_cos_, azimuth_sin_;
};

// The largest eigenvalue of the covariance of the normals projected on the plane of their
// mean direction (the slope variance along the widest direction).
double largestTangentialVariance(const Footprint& f) {
  const double r = glm::length(f.mean_normal);
  if (!(r > 1e-9)) return 1.0;  // no mean direction: normals all around
  const glm::dvec3 m = f.mean_normal / r;
  const glm::dmat3 cov = f.second_moment - glm::outerProduct(f.mean_normal, f.mean_normal);
  const Frame frame = frameAbout(m, glm::dvec3(1, 0, 0));
  const double a = glm::dot(frame.t, cov * frame.t), b = glm::dot(frame.t, cov * frame.b), d = glm::dot(frame.b, cov * frame.b);
  const double mean = 0.5 * (a + d), spread = std::sqrt(std::max(0.0, 0.25 * (a - d) * (a - d) + b * b));
  return std::max(0.0, mean + spread);
}

// What map selection keeps of a baked texel: sums, so that texels add up into MIP texels.
struct SelectionTexel {
  TexelMoments moments;  // premultiplied: texels average into the MIP level above
  glm::dvec3 g_sum{0.0}, coarse_color_sum{0.0};
  int covered = 0;
  std::vector<double> horizons;
  explicit SelectionTexel(int azimuths) : moments(azimuths) {}
};

// The per-texel figures of kSelectionThreshold's comment for one footprint.
struct TexelFigures {
  double normal = 0, color = 0, color_normal = 0;
};

TexelFigures texelFigures(const Footprint& f, glm::dvec3 g, glm::dvec3 coarse_color, double alpha) {
  TexelFigures out;
  const double lambda = largestTangentialVariance(f);
  out.normal = std::max(std::sqrt(1 + 2 * lambda / (alpha * alpha)) - 1, 1 - glm::dot(f.mean_normal, g));
  const double brightest = std::max({f.color.r, f.color.g, f.color.b, coarse_color.r, coarse_color.g, coarse_color.b, 0.05});
  for (int c = 0; c < 3; ++c) out.color = std::max(out.color, std::abs(f.color[c] - coarse_color[c]) / brightest);
  const double r = std::max(glm::length(f.mean_normal), 0.1);
  for (int c = 0; c < 3; ++c)
    if (f.color[c] >= 1e-3)
      out.color_normal = std::max(out.color_normal, glm::length(f.color_normal[c] - f.color[c] * f.mean_normal) / (f.color[c] * r));
  return out;
}

// The figures of kSelectionThreshold's comment, from the sparse pass: `blocks` of
// kSelectionBlock^2 texels each (row by row), measured at MIP levels 0, 1 and 2 of the
// blocks (an LOD is seen at level 0 at its switch distance and at coarser levels beyond).
// `margin`: the bisection's largest error, by which a horizon must clear the light.
std::array<MapDecision, 4> measureMaps(const std::vector<std::vector<SelectionTexel>>& blocks, int azimuths, double margin,
                                       const Material& material) {
  const double alpha = materialAlpha(material);
  double normal = 0, color = 0, color_normal = 0;
  for (int level = 0; (1 << level) <= kSelectionBlock; ++level) {
    const int span = 1 << level, per_side = kSelectionBlock / span;
    std::vector<std::pair<double, double>> cn;  // (figure, coverage) per texel of this level
    double cn_weight = 0;
    for (const std::vector<SelectionTexel>& block : blocks)
      for (int by = 0; by < per_side; ++by)
        for (int bx = 0; bx < per_side; ++bx) {
          SelectionTexel sum(azimuths);
          for (int y = by * span; y < (by + 1) * span; ++y)
            for (int x = bx * span; x < (bx + 1) * span; ++x) {
              const SelectionTexel& t = block[static_cast<size_t>(y) * kSelectionBlock + x];
              sum.moments += t.moments;
              sum.g_sum += t.g_sum;
              sum.coarse_color_sum += t.coarse_color_sum;
              sum.covered += t.covered;
            }
          sum.moments *= 1.0 / (span * span);
          if (sum.covered == 0 || sum.moments.coverage < kMinCoverage) continue;
          const Footprint f = normalizeMoments(sum.moments, MapSet{});
          const TexelFigures figures = texelFigures(f, glm::normalize(sum.g_sum), sum.coarse_color_sum / double(sum.covered), alpha);
          normal = std::max(normal, figures.normal);
          color = std::max(color, figures.color);
          cn.emplace_back(figures.color_normal, f.coverage);
          cn_weight += f.coverage;
        }
    // color_normal: the 99th percentile, by area: its per-texel figure is a covariance
    // estimated from s^2 samples, and its largest value over many texels is sampling noise.
    std::sort(cn.begin(), cn.end());
    double below = 0;
    for (const auto& [figure, weight] : cn) {
      color_normal = std::max(color_normal, figure);
      below += weight;
      if (below >= 0.99 * cn_weight) break;
    }
  }

  // Cast shadow at light elevations 5, 10, ..., 90 degrees in every stored azimuth that
  // only the horizon map would cast: the light is above the fine facet's plane (else the
  // facet itself hides it: an attached shadow, which the diffuse clamp on the normal
  // moments already darkens), below the fine horizon by more than the bisection's error
  // (else the facet's own plane, traced a little high, would pass for an occluder) and
  // above the coarse mesh's horizon by as much (else the shadow rays against the LOD
  // already darken it: an LOD that kept the relief needs no horizon map).
  constexpr int kElevations = 18;
  std::vector<double> shadowed(static_cast<size_t>(azimuths) * kElevations, 0.0);
  double horizon_weight = 0;
  std::array<double, kElevations> cos_light{}, sin_light{}, light{};
  for (int e = 0; e < kElevations; ++e) {
    light[e] = (5.0 * (e + 1)) * std::numbers::pi / 180;
    cos_light[e] = std::cos(light[e]);
    sin_light[e] = std::sin(light[e]);
  }
  const size_t stride = 1 + 3 * static_cast<size_t>(azimuths);
  for (const std::vector<SelectionTexel>& block : blocks)
    for (const SelectionTexel& t : block) {
      // Each traced sample stands for coverage / (traced samples) of the texel's area.
      const size_t traced = t.horizons.size() / stride;
      for (size_t s = 0; s < traced; ++s) {
        const double* h = &t.horizons[s * stride];
        for (int i = 0; i < azimuths; ++i)
          for (int e = 0; e < kElevations; ++e)
            if (h[1 + 3 * i] > light[e] + margin && cos_light[e] * h[2 + 3 * i] + sin_light[e] * h[0] > std::sin(margin) &&
                h[3 + 3 * i] < light[e] - margin)
              shadowed[static_cast<size_t>(i) * kElevations + e] += t.moments.coverage / traced;
      }
      if (traced > 0) horizon_weight += t.moments.coverage;
    }
  double horizon = 0;
  for (double s : shadowed) horizon = std::max(horizon, horizon_weight > 0 ? s / horizon_weight : 0.0);

  std::array<MapDecision, 4> d;
  d[0] = {MapKind::NormalMoments, false, normal, kSelectionThreshold, "largest change of the specular lobe width or of the diffuse cosine"};
  d[1] = {MapKind::Color, false, color, kSelectionThreshold, "largest relative difference of a texel's albedo from the coarse colour"};
  d[2] = {MapKind::ColorNormal, false, color_normal, kSelectionThreshold, "99th percentile of |E[k n] - E[k] E[n]| / (E[k] |E[n]|)"};
  d[3] = {MapKind::Horizon, false, horizon, kSelectionThreshold,
          "largest fraction of the area in cast shadow, light elevations 5 to 90 degrees"};
  return d;
}

}  // namespace

std::array<int, 4> keptChannels(const MapSet& kept, int azimuths) {
  std::array<int, 4> channels{};
  for (size_t i = 0; i < kMapKinds.size(); ++i)
    if (kept.has(kMapKinds[i])) channels[i] = channelCount(kMapKinds[i], azimuths);
  return channels;
}

BakedLod bakeLod(const FineSurface& fine, const Mesh& coarse, int width, int height, double error, const BakeOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  BakedLod baked;
  baked.width = width;
  baked.height = height;
  const int azimuths = std::max(1, options.horizon_azimuths);
  // The coarse mesh's own shadows, for map selection's horizon figure.
  std::optional<RayScene> coarse_scene;
  if (options.selection == BakeOptions::Selection::Auto) {
    Result<RayScene> scene = RayScene::build(fine.scene().device(), coarse);
    if (scene) coarse_scene.emplace(std::move(scene).value());
  }
  const Baker baker(fine, coarse, coarse_scene ? &*coarse_scene : nullptr, width, height, error, options);

  // Which maps: measured on a sparse subset for Auto.
  std::array<MapDecision, 4> decisions;
  if (options.selection == BakeOptions::Selection::Auto) {
    // Blocks of kSelectionBlock^2 texels, one in kSelectionStride^2 of them (every block of
    // small atlases); texels outside every chart stay empty.
    const int stride = std::min(width, height) >= 4 * kSelectionBlock * kSelectionStride ? kSelectionStride : 1;
    const int blocks_x = (width + kSelectionBlock - 1) / kSelectionBlock, blocks_y = (height + kSelectionBlock - 1) / kSelectionBlock;
    const int sparse_x = (blocks_x + stride - 1) / stride, sparse_y = (blocks_y + stride - 1) / stride;
    std::vector<std::vector<SelectionTexel>> blocks(static_cast<size_t>(sparse_x) * sparse_y,
                                                    std::vector<SelectionTexel>(kSelectionBlock * kSelectionBlock, SelectionTexel(azimuths)));
    const Counters c = baker.run(stride, true, true, true, {}, [&](int x, int y, const TexelResult& r) {
      const int bx = x / kSelectionBlock, by = y / kSelectionBlock;
      SelectionTexel& t = blocks[static_cast<size_t>(by / stride) * sparse_x + bx / stride]
                                [static_cast<size_t>(y % kSelectionBlock) * kSelectionBlock + x % kSelectionBlock];
      t.moments = r.moments;
      t.g_sum = r.g_sum;
      t.coarse_color_sum = r.coarse_color_sum;
      t.covered = r.covered;
      t.horizons = r.horizons;
    });
    baked.rays += c.rays;
    baked.samples = c.samples;  // replaced by the full pass's, when there is one
    baked.covered = c.covered;
    baked.misses = c.misses;
    decisions = measureMaps(blocks, azimuths, std::numbers::pi / std::pow(2.0, options.horizon_steps + 1), coarse.material);
    for (MapDecision& d : decisions) d.keep = d.measured >= d.threshold;
  } else {
    for (size_t i = 0; i < kMapKinds.size(); ++i) {
      const bool keep = options.selection == BakeOptions::Selection::All || options.list.has(kMapKinds[i]);
      decisions[i] = {kMapKinds[i], keep, 0, 0, ""};
    }
  }
  // Correlated colour shades with the colour map's E[k]: it needs it.
  if (decisions[2].keep && !decisions[1].keep) {
    decisions[1].keep = true;
    decisions[1].what += decisions[1].what.empty() ? "needed by color_normal" : "; kept: color_normal needs it";
  }
  for (const MapDecision& d : decisions) {
    baked.kept.set(d.kind, d.keep);
    baked.decisions.push_back(d);
  }

  const std::array<int, 4> channels = keptChannels(baked.kept, azimuths);
  if (const uint64_t bytes = estimateMapMemory(width, height, channels);
      options.map_memory > 0 && bytes > options.map_memory) {
    baked.refused_bytes = bytes;
    baked.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return baked;
  }
  const bool any = std::any_of(decisions.begin(), decisions.end(), [](const MapDecision& d) { return d.keep; });
  if (any) {
    for (size_t i = 0; i < kMapKinds.size(); ++i)
      if (channels[i] > 0) baked.level0[i].assign(static_cast<size_t>(width) * height * channels[i], 0.0f);
    const bool color = baked.kept.has(MapKind::Color) || baked.kept.has(MapKind::ColorNormal);
    const Counters c = baker.run(1, color, baked.kept.has(MapKind::Horizon), false, options.progress, [&](int x, int y, const TexelResult& r) {
      const size_t texel = static_cast<size_t>(y) * width + x;
      for (size_t i = 0; i < kMapKinds.size(); ++i)
        if (channels[i] > 0) r.moments.writeChannels(kMapKinds[i], baked.level0[i].data() + texel * channels[i]);
    });
    baked.samples = c.samples;
    baked.covered = c.covered;
    baked.misses = c.misses;
    baked.rays += c.rays;
  }
  baked.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return baked;
}

}  // namespace aplod
