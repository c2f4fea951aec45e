#include "bake/map_selection.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <glm/geometric.hpp>

#include "prefilter/brdf.h"
#include "prefilter/frame.h"
#include "util/check.h"

namespace aplod {

namespace {

using Blocks = std::vector<std::vector<SelectionTexel>>;

// The largest eigenvalue of the covariance of the normals projected on the plane of their
// mean direction (the slope variance along the widest direction).
double largestTangentialVariance(const Footprint& f) {
  const double r = glm::length(f.mean_normal);
  if (!(r > 1e-9)) return 1.0;  // no mean direction: normals all around
  const glm::dvec3 m = f.mean_normal / r;
  const glm::dmat3 cov = f.second_moment - glm::outerProduct(f.mean_normal, f.mean_normal);
  const Frame frame = frameAbout(m, glm::dvec3(1, 0, 0));
  const double a = glm::dot(frame.t, cov * frame.t), b = glm::dot(frame.t, cov * frame.b),
               d = glm::dot(frame.b, cov * frame.b);
  const double mean = 0.5 * (a + d), spread = std::sqrt(std::max(0.0, 0.25 * (a - d) * (a - d) + b * b));
  return std::max(0.0, mean + spread);
}

// The figures of kSelectionThreshold's comment for normal_moments, color and color_normal:
// of one footprint, or their largest (color_normal: 99th percentile) over many.
struct TexelFigures {
  double normal = 0, color = 0, color_normal = 0, material = 0;
};

TexelFigures texelFigures(const Footprint& f, glm::dvec3 g, glm::dvec3 coarse_color, const Material& material) {
  // The lobe the normals widen: the texel's narrowest base lobe where materials vary under
  // it (a glossy paint beside a rough metal needs its normal moments where the metal's
  // width would hide them), else the main material's.
  const double alpha = hasMaterialMoments(f) ? std::sqrt(baseLobes(f, material).alpha2[0]) : materialAlpha(material);
  TexelFigures out;
  // material: the lobe's relative change of width, sqrt(E[alpha^2]) / alpha - 1, or the
  // change of metalness, against the coarse LOD's own (the main) material.
  out.material = std::max(std::abs(std::sqrt(std::max(f.alpha2, 0.0)) / materialAlpha(material) - 1),
                          std::abs(f.metallic - static_cast<double>(material.metallic)));
  const double lambda = largestTangentialVariance(f);
  out.normal = std::max(std::sqrt(1 + 2 * lambda / (alpha * alpha)) - 1, 1 - glm::dot(f.mean_normal, g));
  const double brightest =
      std::max({f.color.r, f.color.g, f.color.b, coarse_color.r, coarse_color.g, coarse_color.b, 0.05});
  for (int c = 0; c < 3; ++c) out.color = std::max(out.color, std::abs(f.color[c] - coarse_color[c]) / brightest);
  const double r = std::max(glm::length(f.mean_normal), 0.1);
  for (int c = 0; c < 3; ++c)
    if (f.color[c] >= 1e-3)
      out.color_normal =
          std::max(out.color_normal, glm::length(f.color_normal[c] - f.color[c] * f.mean_normal) / (f.color[c] * r));
  return out;
}

// normal_moments, color and color_normal, at MIP levels 0 to 2 of the blocks.
TexelFigures surfaceFigures(const Blocks& blocks, int azimuths, const Material& material) {
  TexelFigures out;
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
          const TexelFigures figures =
              texelFigures(f, glm::normalize(sum.g_sum), sum.coarse_color_sum / double(sum.covered), material);
          out.normal = std::max(out.normal, figures.normal);
          out.material = std::max(out.material, figures.material);
          out.color = std::max(out.color, figures.color);
          cn.emplace_back(figures.color_normal, f.coverage);
          cn_weight += f.coverage;
        }
    // color_normal: the 99th percentile, by area: its per-texel figure is a covariance
    // estimated from s^2 samples, and its largest value over many texels is sampling noise.
    std::sort(cn.begin(), cn.end());
    double below = 0;
    for (const auto& [figure, weight] : cn) {
      out.color_normal = std::max(out.color_normal, figure);
      below += weight;
      if (below >= 0.99 * cn_weight) break;
    }
  }
  return out;
}

// horizon: the largest fraction of the area in cast shadow that only the map would cast.
double castShadowFigure(const Blocks& blocks, int azimuths, double margin) {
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
  const size_t stride = horizonRecordSize(azimuths);
  for (const std::vector<SelectionTexel>& block : blocks)
    for (const SelectionTexel& t : block) {
      // Each traced sample stands for coverage / (traced samples) of the texel's area.
      const size_t traced = t.horizons.size() / stride;
      for (size_t s = 0; s < traced; ++s) {
        const double* h = &t.horizons[s * stride];
        for (int i = 0; i < azimuths; ++i)
          for (int e = 0; e < kElevations; ++e)
            if (h[1 + 3 * i] > light[e] + margin &&
                cos_light[e] * h[2 + 3 * i] + sin_light[e] * h[0] > std::sin(margin) &&
                h[3 + 3 * i] < light[e] - margin)
              shadowed[static_cast<size_t>(i) * kElevations + e] += t.moments.coverage / traced;
      }
      if (traced > 0) horizon_weight += t.moments.coverage;
    }
  double horizon = 0;
  for (double s : shadowed) horizon = std::max(horizon, horizon_weight > 0 ? s / horizon_weight : 0.0);
  return horizon;
}

}  // namespace

SelectionBlocks::SelectionBlocks(int width, int height, int azimuths) : azimuths_(azimuths) {
  stride_ = std::min(width, height) >= 4 * kSelectionBlock * kSelectionStride ? kSelectionStride : 1;
  const int blocks_x = (width + kSelectionBlock - 1) / kSelectionBlock,
            blocks_y = (height + kSelectionBlock - 1) / kSelectionBlock;
  sparse_x_ = (blocks_x + stride_ - 1) / stride_;
  const int sparse_y = (blocks_y + stride_ - 1) / stride_;
  blocks_.assign(static_cast<size_t>(sparse_x_) * sparse_y,
                 std::vector<SelectionTexel>(kSelectionBlock * kSelectionBlock, SelectionTexel(azimuths)));
}

SelectionTexel& SelectionBlocks::at(int x, int y) {
  const int bx = x / kSelectionBlock, by = y / kSelectionBlock;
  const size_t block = static_cast<size_t>(by / stride_) * sparse_x_ + bx / stride_;
  DCHECK_LT(block, blocks_.size());
  return blocks_[block][static_cast<size_t>(y % kSelectionBlock) * kSelectionBlock + x % kSelectionBlock];
}

std::array<MapDecision, kMapKindCount> SelectionBlocks::measure(double margin, const Material& material) const {
  const TexelFigures surface = surfaceFigures(blocks_, azimuths_, material);
  std::array<MapDecision, kMapKindCount> d;
  d[0] = {MapKind::NormalMoments, false, surface.normal, kSelectionThreshold,
          "largest change of the specular lobe width or of the diffuse cosine"};
  d[1] = {MapKind::Color, false, surface.color, kSelectionThreshold,
          "largest relative difference of a texel's albedo from the coarse colour"};
  d[2] = {MapKind::ColorNormal, false, surface.color_normal, kSelectionThreshold,
          "99th percentile of |E[k n] - E[k] E[n]| / (E[k] |E[n]|)"};
  d[3] = {MapKind::Horizon, false, castShadowFigure(blocks_, azimuths_, margin), kSelectionThreshold,
          "largest fraction of the area in cast shadow, light elevations 5 to 90 degrees"};
  d[4] = {MapKind::Material, false, surface.material, kSelectionThreshold,
          "largest relative change of the base lobe's alpha, or of the metalness, from the main material's"};
  return d;
}

}  // namespace aplod
