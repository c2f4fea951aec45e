#include "bake/bake_maps.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <mutex>
#include <numbers>
#include <optional>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <glm/geometric.hpp>

#include "asset/manifest.h"
#include "bake/horizon_search.h"
#include "bake/map_memory.h"
#include "bake/texel_raster.h"
#include "prefilter/brdf.h"
#include "util/check.h"
#include "util/memory.h"

namespace aplod {

namespace {

// What one texel's samples produced.
struct TexelResult {
  TexelMoments moments;
  glm::dvec3 g_sum{0.0};             // coarse normals and colours over the covered samples,
  glm::dvec3 coarse_color_sum{0.0};  // for map selection
  std::vector<double> horizons;      // selection only: horizonRecordSize() per traced sample
  int covered = 0;
  explicit TexelResult(int azimuths) : moments(azimuths) {}
};

struct Counters {
  size_t samples = 0, covered = 0, misses = 0, rays = 0;
  void operator+=(const Counters& o) { samples += o.samples, covered += o.covered, misses += o.misses, rays += o.rays; }
};

// What a pass over the texels computes.
struct Pass {
  TexelMask mask;              // the texels it bakes
  bool color = false;          // the fine albedo
  bool horizon = false;        // the fine horizons of horizon_samples samples per texel
  bool keep_horizons = false;  // map selection's records of them (horizonRecordSize())
  // Whether gutters are baked (the maps' pass); map selection measures the charts alone: a
  // gutter's continued points lie off the coarse mesh, whose own horizons it compares.
  bool gutter = false;
};

// A sample on the coarse surface: the point x, the unit interpolated normal g (the face's
// where the normals cancel) and the coarse surface's own colour there.
struct CoarseSample {
  uint32_t face = 0;
  uint32_t chart_face = 0;  // whose atlas tangent orients the horizons (the chart's, in a gutter)
  glm::dvec3 x{0.0}, g{0, 0, 1}, color{0.0};
};

class Baker {
 public:
  // `coarse_scene`: the coarse mesh's scene, for map selection's horizons (may be null
  // when no pass keeps them).
  Baker(const FineSurface& fine, const Mesh& coarse, const RayScene* coarse_scene, int width, int height, double error,
        const BakeOptions& options)
      : fine_(fine),
        coarse_(coarse),
        coarse_scene_(coarse_scene),
        o_(options),
        raster_(coarse, width, height, options.samples, options.gutter),
        horizons_(std::max(1, options.horizon_azimuths), options.horizon_steps) {
    const double diagonal = computeBounds(coarse.positions).diagonal();
    const double e = lodErrorScale(error, diagonal);
    cage_ = o_.cage * e;
    radius_ = o_.horizon_radius * e;
    // The horizon samples of a texel: a diagonal walk through the s x s strata (stride
    // s + 1 is coprime to s^2) from the stratum at the centre, so that a few of them spread.
    const int s = std::max(1, o_.samples), count = s * s;
    for (int k = 0; k < count; ++k) horizon_order_.push_back((k * (s + 1) + (s / 2) * s + s / 2) % count);
  }

  // Bakes the texels `pass` covers; `sink(x, y, result)` is called for each texel with a
  // sample on the charts, from many threads, each texel once.
  template <class Sink>
  Counters run(const Pass& pass, const ProgressFn& progress, Sink&& sink) const {
    std::mutex mutex;
    std::atomic<size_t> done{0};
    std::vector<Counters> per_tile(raster_.tileCount());
    tbb::parallel_for(tbb::blocked_range<size_t>(0, per_tile.size(), 1), [&](const tbb::blocked_range<size_t>& range) {
      TileClaims claims;
      for (size_t tile = range.begin(); tile != range.end(); ++tile) {
        per_tile[tile] = bakeTile(tile, pass, claims, sink);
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

 private:
  template <class Sink>
  Counters bakeTile(size_t tile, const Pass& pass, TileClaims& claims, Sink& sink) const {
    Counters counters;
    // A tile with no triangle of its own may still hold the gutter of one beside it.
    if (raster_.tileEmpty(tile, pass.gutter)) return counters;
    raster_.claimSamples(tile, pass.mask, claims, pass.gutter);
    int x0, y0, x1, y1;
    raster_.tileBounds(tile, x0, y0, x1, y1);
    const int count = raster_.samplesPerTexel();
    std::vector<double> angles(static_cast<size_t>(horizons_.azimuths()));
    std::vector<CoarseSample> coarse(static_cast<size_t>(count));
    // One texel's sums and result, reused texel after texel (no allocation per texel).
    MomentAccumulator acc(horizons_.azimuths());
    TexelResult result(horizons_.azimuths());
    for (int y = y0; y < y1; ++y) {
      if (!pass.mask.covers(y)) continue;
      for (int x = x0; x < x1; ++x) {
        if (!pass.mask.covers(x)) continue;
        const SampleClaim* texel_claims = claims.texel(static_cast<size_t>(y - y0) * kTile + (x - x0));
        if (!texel_claims ||
            std::none_of(texel_claims, texel_claims + count, [](const SampleClaim& c) { return c.face != kNoFace; }))
          continue;
        bakeTexel(texel_claims, pass, coarse, angles, counters, acc, result);
        sink(x, y, static_cast<const TexelResult&>(result));
      }
    }
    return counters;
  }

  // One texel from its samples' claims, the horizon samples first. `coarse`: room for the
  // texel's coarse samples.
  void bakeTexel(const SampleClaim* claims, const Pass& pass, std::vector<CoarseSample>& coarse,
                 std::vector<double>& angles, Counters& counters, MomentAccumulator& acc, TexelResult& result) const {
    acc.reset();
    result.g_sum = result.coarse_color_sum = glm::dvec3(0.0);
    result.horizons.clear();
    result.covered = 0;
    // Every coarse sample first: each is a chain of loads, a square root and a division
    // that its rays wait for, and found together they overlap one another (found one by
    // one, each waited for the last one's rays).
    for (int k = 0; k < raster_.samplesPerTexel(); ++k)
      if (const SampleClaim& claim = claims[horizon_order_[k]]; claim.face != kNoFace) coarse[k] = coarseSample(claim);
    int traced = 0;
    for (int k = 0; k < raster_.samplesPerTexel(); ++k) {
      const SampleClaim& claim = claims[horizon_order_[k]];
      if (claim.face == kNoFace) {
        acc.addUncovered();
        continue;
      }
      // The counters are the charts' (a gutter's miss is no hole in the LOD's coverage).
      const bool on_chart = claim.chart_face == kNoFace;
      counters.samples += on_chart ? 1 : 0;
      const CoarseSample& c = coarse[k];
      const std::optional<RayHit> hit = project(c, counters);
      if (!hit) {
        counters.misses += on_chart ? 1 : 0;
        acc.addUncovered();
        continue;
      }
      counters.covered += on_chart ? 1 : 0;
      // The fine surface as seen from the coarse surface's side: a mesh wound (and
      // normalled) inside out, or a fold hit from behind, keeps its normals facing g,
      // as the reference renderer turns them to face the viewer.
      glm::dvec3 n = fine_.shadingNormal(hit->face, hit->uv);
      // Embree's geometric normal is the face's, unnormalized (the same sign test).
      if (glm::dot(glm::dvec3(hit->geometric_normal), c.g) < 0) n = -n;
      const glm::dvec3 k_fine = pass.color ? fine_.albedo(hit->face, hit->uv) : glm::dvec3(0.0);
      const double* horizon_angles = nullptr;
      if (pass.horizon && traced < o_.horizon_samples) {
        traceHorizons(*hit, c, angles, pass.keep_horizons ? &result.horizons : nullptr, counters.rays);
        horizon_angles = angles.data();
        ++traced;
      }
      const Material material = fine_.material(hit->face, hit->uv, coarse_.material);
      const double alpha = materialAlpha(material);
      acc.addCovered(n, k_fine, horizon_angles, alpha * alpha, material.metallic);
      ++result.covered;
      result.g_sum += c.g;
      result.coarse_color_sum += c.color;
    }
    acc.resultInto(result.moments);
  }

  CoarseSample coarseSample(const SampleClaim& claim) const {
    DCHECK_LT(claim.face, coarse_.triangleCount());
    CoarseSample c;
    c.face = claim.face;
    c.chart_face = claim.chart_face != kNoFace ? claim.chart_face : claim.face;
    const glm::uvec3 tri = coarse_.triangles[claim.face];
    const double w1 = claim.bary.x, w2 = claim.bary.y, w0 = 1 - w1 - w2;
    c.x = w0 * glm::dvec3(coarse_.positions[tri.x]) + w1 * glm::dvec3(coarse_.positions[tri.y]) +
          w2 * glm::dvec3(coarse_.positions[tri.z]);
    glm::dvec3 g = coarse_.hasNormals()
                       ? w0 * glm::dvec3(coarse_.normals[tri.x]) + w1 * glm::dvec3(coarse_.normals[tri.y]) +
                             w2 * glm::dvec3(coarse_.normals[tri.z])
                       : glm::dvec3(0.0);
    double g_len = glm::length(g);
    if (!(g_len > 1e-12)) g = faceNormalTimes2Area(coarse_, claim.face), g_len = glm::length(g);
    c.g = g_len > 0 ? g / g_len : glm::dvec3(0, 0, 1);
    c.color = coarse_.hasColors() ? w0 * glm::dvec3(coarse_.colors[tri.x]) + w1 * glm::dvec3(coarse_.colors[tri.y]) +
                                        w2 * glm::dvec3(coarse_.colors[tri.z])
                                  : glm::dvec3(coarse_.material.base_color);
    return c;
  }

  // The fine surface under a coarse sample (FineSurface::projectFrom, two rays).
  std::optional<RayHit> project(const CoarseSample& c, Counters& counters) const {
    counters.rays += 2;
    return fine_.projectFrom(c.x, c.g, cage_);
  }

  // The fine horizons at the hit, in the coarse frame, into `angles`; with `record`, map
  // selection's record of them (horizonRecordSize()).
  void traceHorizons(const RayHit& hit, const CoarseSample& c, std::vector<double>& angles, std::vector<double>* record,
                     size_t& rays) const {
    const int n = horizons_.azimuths();
    const glm::dvec3 p = fine_.point(hit.face, hit.uv);
    glm::dvec3 side = fine_.faceNormal(hit.face);
    if (glm::dot(side, c.g) < 0) side = -side;
    const glm::vec3 h_origin(p + offFacet(p, radius_) * side);
    const Frame frame = frameAbout(c.g, raster_.triangle(c.chart_face).tangent);
    horizons_.angles(fine_.scene(), static_cast<float>(radius_), h_origin, side, frame, angles.data(), rays);
    if (!record) return;
    glm::dvec3 coarse_side = glm::normalize(faceNormalTimes2Area(coarse_, c.face));
    if (glm::dot(coarse_side, c.g) < 0) coarse_side = -coarse_side;
    const glm::vec3 c_origin(c.x + offFacet(c.x, radius_) * coarse_side);
    record->push_back(glm::dot(side, frame.n));
    for (int i = 0; i < n; ++i) {
      record->push_back(angles[i]);
      record->push_back(glm::dot(side, horizons_.direction(frame, i)));
      record->push_back(coarse_scene_ ? horizons_.angle(*coarse_scene_, std::numeric_limits<float>::infinity(),
                                                        c_origin, coarse_side, frame, i, rays)
                                      : -std::numbers::pi / 2);
    }
  }

  const FineSurface& fine_;
  const Mesh& coarse_;
  const RayScene* coarse_scene_;
  BakeOptions o_;
  TexelRaster raster_;
  HorizonSearch horizons_;
  double cage_ = 0, radius_ = 0;
  std::vector<int> horizon_order_;
};

// Which maps: measured on a sparse subset for Auto, else as asked; color_normal brings
// color (it shades with E[k_c]).
std::array<MapDecision, kMapKindCount> decideMaps(const Baker& baker, const Mesh& coarse, int width, int height,
                                                  const BakeOptions& options, BakedLod& baked) {
  std::array<MapDecision, kMapKindCount> decisions;
  if (options.selection == BakeOptions::Selection::Auto) {
    SelectionBlocks blocks(width, height, std::max(1, options.horizon_azimuths));
    const Counters c = baker.run({blocks.mask(), true, true, true, false}, {}, [&](int x, int y, const TexelResult& r) {
      SelectionTexel& t = blocks.at(x, y);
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
    decisions = blocks.measure(std::numbers::pi / std::pow(2.0, options.horizon_steps + 1), coarse.material);
    for (MapDecision& d : decisions) d.keep = d.measured >= d.threshold;
  } else {
    for (size_t i = 0; i < kMapKinds.size(); ++i) {
      const bool keep = options.selection == BakeOptions::Selection::All || options.list.has(kMapKinds[i]);
      decisions[i] = {kMapKinds[i], keep, 0, 0, ""};
    }
  }
  if (decisions[2].keep && !decisions[1].keep) {
    decisions[1].keep = true;
    decisions[1].what += decisions[1].what.empty() ? "needed by color_normal" : "; kept: color_normal needs it";
  }
  return decisions;
}

}  // namespace

BakedLod bakeLod(const FineSurface& fine, const Mesh& coarse, int width, int height, double error,
                 const BakeOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  BakedLod baked;
  baked.width = width;
  baked.height = height;
  CHECK_GT(width, 0);
  CHECK_GT(height, 0);
  checkMesh(coarse);
  CHECK(coarse.hasUvs());  // the atlas is made before the bake
  const int azimuths = std::max(1, options.horizon_azimuths);
  // The coarse mesh's own shadows, for map selection's horizon figure.
  std::optional<RayScene> coarse_scene;
  if (options.selection == BakeOptions::Selection::Auto && options.decided.empty()) {
    Result<RayScene> scene = RayScene::build(fine.scene().device(), coarse);
    if (scene) coarse_scene.emplace(std::move(scene).value());
  }
  const Baker baker(fine, coarse, coarse_scene ? &*coarse_scene : nullptr, width, height, error, options);

  std::vector<MapDecision> decisions = options.decided;
  if (decisions.empty()) {
    const std::array<MapDecision, kMapKindCount> made = decideMaps(baker, coarse, width, height, options, baked);
    decisions.assign(made.begin(), made.end());
  }
  // The selection's texels (hundreds of MiB on a large atlas, in small blocks allocated by
  // every thread) are freed: given back before the maps' level 0 is allocated, they would
  // otherwise stay resident beside it (measured on the 1M-triangle sphere: 452 MiB).
  releaseFreedMemory();
  CHECK_EQ(decisions.size(), kMapKinds.size());
  for (const MapDecision& d : decisions) {
    baked.kept.set(d.kind, d.keep);
    baked.decisions.push_back(d);
  }

  const std::array<int, kMapKindCount> channels = keptChannels(baked.kept, azimuths);
  if (const uint64_t bytes = mapGpuBytes(width, height, baked.kept, azimuths);
      options.max_map_bytes > 0 && bytes > options.max_map_bytes) {
    baked.over_budget_bytes = bytes;
    baked.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return baked;
  }
  if (const uint64_t bytes = estimateMapMemory(width, height, channels);
      options.map_memory > 0 && bytes > options.map_memory) {
    baked.refused_bytes = bytes;
    baked.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return baked;
  }
  const bool any = std::any_of(decisions.begin(), decisions.end(), [](const MapDecision& d) { return d.keep; });
  if (any) {
    // Zeroed (the texels no sample covers stay so), on huge pages where the kernel has them:
    // the first touch of up to hundreds of MiB of fresh pages cost a tenth of the bake on one
    // thread. So their pages are faulted in first, in chunks of 4 MiB over every map on every
    // thread (a map per thread left one thread with the largest while the other waited).
    constexpr size_t kChunk = size_t{4} << 20;     // bytes
    std::array<size_t, kMapKindCount> texels{};    // floats of each kept map's level 0
    std::vector<std::pair<char*, size_t>> chunks;  // (first byte, bytes)
    for (size_t i = 0; i < kMapKinds.size(); ++i) {
      if (channels[i] <= 0) continue;
      texels[i] = static_cast<size_t>(width) * height * channels[i];
      baked.level0[i].reserve(texels[i]);  // allocated, not yet touched
      char* data = reinterpret_cast<char*>(baked.level0[i].data());
      adviseHugePages(data, texels[i] * sizeof(float));
      for (size_t at = 0; at < texels[i] * sizeof(float); at += kChunk)
        chunks.emplace_back(data + at, std::min(kChunk, texels[i] * sizeof(float) - at));
    }
    tbb::parallel_for(size_t{0}, chunks.size(), [&](size_t k) { prefaultPages(chunks[k].first, chunks[k].second); });
    tbb::parallel_for(size_t{0}, kMapKinds.size(), [&](size_t i) {
      if (texels[i] > 0) baked.level0[i].assign(texels[i], 0.0f);
    });
    const bool color = baked.kept.has(MapKind::Color) || baked.kept.has(MapKind::ColorNormal) ||
                       baked.kept.has(MapKind::Material);  // E[m k]
    const Counters c =
        baker.run({{}, color, baked.kept.has(MapKind::Horizon), false, true}, options.progress,
                  [&](int x, int y, const TexelResult& r) {
                    const size_t texel = static_cast<size_t>(y) * width + x;
                    for (size_t i = 0; i < kMapKinds.size(); ++i)
                      if (channels[i] > 0)
                        r.moments.writeChannels(kMapKinds[i], baked.level0[i].data() + texel * channels[i]);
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
