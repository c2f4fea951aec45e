#include "prefilter/variants.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <glm/geometric.hpp>
#include <glm/mat2x2.hpp>
#include <glm/matrix.hpp>

#include "prefilter/brdf.h"
#include "prefilter/gaussian.h"
#include "prefilter/ggx.h"
#include "prefilter/gltf_material.h"
#include "prefilter/horizon.h"

namespace aplod {

namespace {

using std::numbers::pi;

// Below this |E[n]| the mean direction is rounding noise: the coarse normal stands in.
constexpr double kMinMeanLength = 1e-6;

glm::dvec3 finiteNonNegative(glm::dvec3 c) {
  for (int i = 0; i < 3; ++i) c[i] = std::isfinite(c[i]) && c[i] > 0 ? c[i] : 0.0;
  return c;
}

// (S3.2.1) Toksvig: sigma^2 = (1 - r) / r widens a Blinn-Phong exponent s to s / (1 + s sigma^2).
// GGX is mapped to Blinn-Phong and back by the usual s = 2 / alpha^2 - 2, so
//   alpha'^2 = 2 / (s' + 2),
// which is alpha^2 + 2 sigma^2 to first order, like V3's widening.
double toksvigAlpha(double alpha, double r) {
  r = std::clamp(r, 1e-12, 1.0);
  const double sigma2 = (1 - r) / r;
  const double s = 2 / (alpha * alpha) - 2;
  const double s_wide = s / (1 + s * sigma2);
  return std::min(std::sqrt(2 / (s_wide + 2)), 1.0);
}

// The 2x2 symmetric matrix with negative eigenvalues raised to zero.
constexpr double kClampedEigenvalue = 1e-6;
glm::dmat2 clampToPsd(glm::dmat2 s, ShadingStats* stats) {
  const double a = s[0][0], b = s[1][0], d = s[1][1];
  const double mean = 0.5 * (a + d), radius = std::sqrt(0.25 * (a - d) * (a - d) + b * b);
  const double l1 = mean + radius, l2 = mean - radius;
  if (l2 >= 0) return s;
  // Rounding leaves negative eigenvalues down to about -1e-7: of 1,000 footprints of one
  // flat facet each, stored in floats as the maps are, half had one below -1e-9 and none
  // below -1e-7. Below -1e-6 it is real cancellation, which a user should hear of (the sweep
  // and the viewer count it; the GLSL port uses the same bound).
  if (stats && l2 < -kClampedEigenvalue) ++stats->clamped_covariances;
  if (l1 <= 0) return glm::dmat2(0.0);
  // Keep the positive eigen-direction: e1 for l1 is (b, l1 - a) or (l1 - d, b).
  glm::dvec2 e = std::abs(b) > 1e-300 ? glm::dvec2(b, l1 - a) : (a >= d ? glm::dvec2(1, 0) : glm::dvec2(0, 1));
  e = glm::normalize(e);
  return l1 * glm::outerProduct(e, e);
}

// ShadingOptions::Diffuse: how far weighting the facets by what the viewer sees moves the
// mean of X = n.l, Cov(X, Y) Phi(mu_Y / sigma_Y) / E[Y+] with Y the foreshortening n.v over
// n.g, for the normals' covariance `weighted` (the part of Sigma so weighted) and `spread`
// (the covariance that gives Y its spread); 0 where the mean normal leans too far from g
// (mu.g < 0.1).
double viewWeightedShift(glm::dvec3 mu, const glm::dmat3& weighted, const glm::dmat3& spread, glm::dvec3 g,
                         glm::dvec3 l, glm::dvec3 v) {
  const double mu_g = glm::dot(mu, g);
  if (!(mu_g >= 0.1)) return 0.0;  // NaN included
  const glm::dvec3 v_t = v - glm::dot(v, g) * g;
  const double mean_y = glm::dot(v, g) + glm::dot(mu, v_t) / mu_g;
  const double sigma_y = std::sqrt(std::max(glm::dot(v_t, spread * v_t), 0.0)) / mu_g;
  const double seen = clampedGaussianMean(mean_y, sigma_y);
  if (!(seen > 1e-9 && sigma_y > 1e-12)) return 0.0;
  return glm::dot(l, weighted * v_t) / mu_g * normalCdf(mean_y / sigma_y) / seen;
}

double diffuseShift(const ShadingOptions& options, glm::dvec3 mu, const glm::dmat3& sigma, const CoarsePoint& coarse,
                    glm::dvec3 l, glm::dvec3 v) {
  const glm::dvec3 g = coarse.frame.n;
  switch (options.diffuse) {
    case ShadingOptions::Diffuse::Uniform:
      return 0.0;
    case ShadingOptions::Diffuse::ViewWeighted:
      return viewWeightedShift(mu, sigma, sigma, g, l, v);
    case ShadingOptions::Diffuse::ReliefWeighted:
    case ShadingOptions::Diffuse::CurvatureCorrected: {
      // The relief's part of Sigma, taken in Sigma's shape (Sigma minus the coarse spread
      // can be indefinite, where the shift's ratio turns on rounding): the share of its
      // trace that the coarse normal's spread does not explain.
      const double total = sigma[0][0] + sigma[1][1] + sigma[2][2];
      const double curved = coarse.normal_spread[0][0] + coarse.normal_spread[1][1] + coarse.normal_spread[2][2];
      const double share = total > 0 ? std::clamp(1 - curved / total, 0.0, 1.0) : 0.0;
      const glm::dmat3 relief = share * sigma;
      double shift = viewWeightedShift(mu, relief, relief, g, l, v);
      if (options.diffuse == ShadingOptions::Diffuse::CurvatureCorrected)
        shift -= 0.5 * viewWeightedShift(mu, coarse.normal_spread, sigma, g, l, v);
      return shift;
    }
  }
  return 0.0;
}

}  // namespace

std::string_view variantId(Variant variant) {
  static constexpr std::string_view kIds[] = {"V0", "V1", "V2", "V3", "V4", "V5", "V6"};
  return kIds[static_cast<int>(variant)];
}

std::string_view variantName(Variant variant) {
  static constexpr std::string_view kNames[] = {"coarse",          "normal-map", "toksvig", "moments",
                                                "moments+horizon", "full",       "gltf"};
  return kNames[static_cast<int>(variant)];
}

std::optional<Variant> parseVariant(std::string_view text) {
  for (Variant v : kSweepVariants)
    if (text == variantId(v) || text == variantName(v)) return v;
  return std::nullopt;
}

MapSet mapsUsedBy(Variant variant) {
  MapSet maps = MapSet::none();
  if (variant == Variant::Coarse) return maps;
  maps.set(MapKind::NormalMoments, true);
  maps.set(MapKind::Color, true);
  maps.set(MapKind::Material, true);  // a roughness and metalness texture, as every engine has
  if (variant >= Variant::MomentsHorizon) maps.set(MapKind::Horizon, true);  // V6: its occlusion
  if (variant == Variant::Full) maps.set(MapKind::ColorNormal, true);
  return maps;
}

glm::dmat3 coarseNormalSpread(glm::dvec3 dg_dx, glm::dvec3 dg_dy) {
  const glm::dmat3 spread = (glm::outerProduct(dg_dx, dg_dx) + glm::outerProduct(dg_dy, dg_dy)) / 12.0;
  for (int c = 0; c < 3; ++c)
    for (int r = 0; r < 3; ++r)
      if (!std::isfinite(spread[c][r])) return glm::dmat3(0.0);
  return spread;
}

WidenedLobe widenedLobe(const Footprint& texel, const Material& base, const CoarsePoint& coarse,
                        const ShadingOptions& options, ShadingStats* stats) {
  return widenedLobeAt(texel, materialAlpha(texelMaterial(texel, base)), coarse, options, stats);
}

WidenedLobe widenedLobeAt(const Footprint& texel, double alpha, const CoarsePoint& coarse,
                          const ShadingOptions& options, ShadingStats* stats) {
  const glm::dvec3 g = coarse.frame.n;
  const bool has_normals = texel.coverage >= kMinCoverage && texel.maps.has(MapKind::NormalMoments);
  WidenedLobe out;
  out.mu = has_normals ? texel.mean_normal : g;
  out.r = glm::length(out.mu);
  const glm::dvec3 m = out.r > kMinMeanLength ? out.mu / out.r : g;
  // The normals under the footprint as a 3D Gaussian (S17), projected on m's plane.
  out.sigma = has_normals ? texel.second_moment - glm::outerProduct(out.mu, out.mu) : glm::dmat3(0.0);
  const Frame lobe = frameAbout(m, coarse.frame.t);
  const glm::dmat3& sigma = out.sigma;
  glm::dmat2 s(glm::dot(lobe.t, sigma * lobe.t), glm::dot(lobe.b, sigma * lobe.t), glm::dot(lobe.t, sigma * lobe.b),
               glm::dot(lobe.b, sigma * lobe.b));
  s = clampToPsd(s, stats);
  if (options.slopes == ShadingOptions::Slopes::ProjectedOverR2) s /= std::max(out.r * out.r, 1e-12);
  out.slopes = s;
  out.ggx = AnisotropicGgx{lobe.t, lobe.b, m, alpha * alpha * glm::dmat2(1.0) + 2.0 * s};
  return out;
}

namespace {

// The nodes of quadratureLobe along each axis of the slope covariance: 0 and +-c (in units
// of the axis' deviation) with weights 1 - 1/k and 1/(2k), the symmetric three-point rule
// whose variance is 1 and kurtosis k (k = 3: Gauss-Hermite; k = 1: two lobes, no centre),
// taking a share p of the covariance, the rest widening each node's lobe. The kurtosis of
// the slopes is what the normal moments hold of it: for unit normals the variance of n.m
// is (k - 1)(lambda_1^2 + lambda_2^2) / 4 to leading order in the angles (lambda_i: the
// second moments about m along its plane's axes; one k for both), 0 for normals at one
// angle from m (v-grooves, exactly) and lambda^2 / 2 per axis for Gaussian slopes. Where it
// is below 3 the nodes take the share p = max(kQuadratureShare, sqrt((3 - k) / 2)) with the
// rule's kurtosis k_p = 3 - (3 - k) / p^2, so that nodes plus widening have kurtosis k
// (a Gaussian added to the rule: 3 + p^2 (k_p - 3)); above 3, and where the spread is too
// small to measure it in float moments (lambda_1^2 + lambda_2^2 < 1e-3: rounding of 1e-7 in
// Var(n.m) then moves k by 4e-4 at most), the Gaussian rule.
struct SlopeNodes {
  bool gaussian = true;  // the Gauss-Hermite rule at kQuadratureShare
  double share = kQuadratureShare;
  double nodes[3] = {-std::sqrt(3.0), 0.0, std::sqrt(3.0)};
  double weights[3] = {1 / 6.0, 2 / 3.0, 1 / 6.0};
};

SlopeNodes slopeNodes(const WidenedLobe& widened, bool kurtosis_nodes) {
  SlopeNodes q;
  if (!kurtosis_nodes) return q;
  const AnisotropicGgx& lobe = widened.ggx;
  const glm::dmat3& sigma = widened.sigma;
  const double a = glm::dot(lobe.t, sigma * lobe.t), b = glm::dot(lobe.t, sigma * lobe.b),
               d = glm::dot(lobe.b, sigma * lobe.b);
  const double squares = a * a + 2 * b * b + d * d;  // lambda_1^2 + lambda_2^2
  if (!(squares >= 1e-3)) return q;
  const double along_m = std::max(glm::dot(lobe.m, sigma * lobe.m), 0.0);  // Var(n.m)
  // Within kKurtosisMargin of a Gaussian's 3 the estimate is not trusted: the rounding of
  // the stored moments moves it (half storage by about 0.05 on 30-degree bumps), and just
  // below 3 the rule's kurtosis turns fast (k_p = 3 - (3 - k) / 0.04). Below the margin the
  // deficit is stretched back over [0, 2].
  constexpr double kKurtosisMargin = 0.5;
  const double measured = std::clamp(1 + 4 * along_m / squares, 1.0, 3.0);
  const double k = 3 - 2 * std::clamp((3 - measured - kKurtosisMargin) / (2 - kKurtosisMargin), 0.0, 1.0);
  if (k >= 3) return q;
  q.gaussian = false;
  q.share = std::max(kQuadratureShare, std::sqrt((3 - k) / 2));
  const double k_p = std::max(3 - (3 - k) / (q.share * q.share), 1.0);
  q.nodes[0] = -std::sqrt(k_p), q.nodes[2] = std::sqrt(k_p);
  q.weights[0] = q.weights[2] = 1 / (2 * k_p), q.weights[1] = 1 - 1 / k_p;
  return q;
}

// The 3 x 3 nodes' normals and weights (summing to 1) along the axes of the slope
// covariance S.
// A direction's components in the widened lobe's frame (t, b, m).
struct Components {
  double t, b, m;
};

struct NodeNormals {
  SlopeNodes rule;
  glm::dvec3 t{0.0}, b{0.0}, m{0.0};  // the widened lobe's frame
  glm::dvec2 slope[9];                // node k's normal: (m - slope.x t - slope.y b) / u[k]
  double u[9];                        // sqrt(1 + |slope|^2)
  double inv_u[9], inv_lu[9];         // 1 / u, 1 / sqrt(1 + slope.y^2)
  double w[9];
  glm::dvec3 normal(int k) const { return (m - slope[k].x * t - slope[k].y * b) / u[k]; }
  Components components(glm::dvec3 x) const { return {glm::dot(x, t), glm::dot(x, b), glm::dot(x, m)}; }
  // n_k.x from x's components, without n_k.
  double along(int k, const Components& c) const { return (c.m - slope[k].x * c.t - slope[k].y * c.b) * inv_u[k]; }
};

NodeNormals nodeNormals(const WidenedLobe& widened, bool kurtosis_nodes) {
  const AnisotropicGgx& wide = widened.ggx;
  const glm::dmat2& s = widened.slopes;
  // Its axes: eigenvectors of the symmetric 2 x 2.
  const double a = s[0][0], b = s[1][0], d = s[1][1];
  const double mean = 0.5 * (a + d), half = std::sqrt(std::max(0.25 * (a - d) * (a - d) + b * b, 0.0));
  const double l1 = std::max(mean + half, 0.0), l2 = std::max(mean - half, 0.0);
  // The major axis (cos, sin) of the angle atan2(2 b, a - d) / 2, by the half-angle
  // formulas rather than a trigonometric call each: c2 = cos(2 angle), in [-1, 1].
  const double radius = std::sqrt(4 * b * b + (a - d) * (a - d));  // slopes: no overflow
  const double c2 = radius > 0 ? std::clamp((a - d) / radius, -1.0, 1.0) : 1.0;
  const double cosine = std::sqrt(0.5 * (1 + c2)), sine = std::copysign(std::sqrt(0.5 * (1 - c2)), b);
  const glm::dvec2 e1(cosine, sine), e2(-e1.y, e1.x);
  NodeNormals out;
  out.t = wide.t, out.b = wide.b, out.m = wide.m;
  out.rule = slopeNodes(widened, kurtosis_nodes);
  const SlopeNodes& q = out.rule;
  const double spread1 = std::sqrt(q.share * l1), spread2 = std::sqrt(q.share * l2);
  for (int k = 0; k < 9; ++k) {
    const int i = k / 3, j = k % 3;
    out.w[k] = q.weights[i] * q.weights[j];
    if (k > 4) {
      // The rule is symmetric (nodes[2] = -nodes[0], nodes[1] = 0): node 8 - k's slope
      // negated, exactly, with the same lengths.
      out.slope[k] = -out.slope[8 - k];
      out.u[k] = out.u[8 - k], out.inv_u[k] = out.inv_u[8 - k], out.inv_lu[k] = out.inv_lu[8 - k];
      continue;
    }
    const glm::dvec2 slope = q.nodes[i] * spread1 * e1 + q.nodes[j] * spread2 * e2;
    out.slope[k] = slope;
    if (slope.x == 0 && slope.y == 0) {  // the centre node (nodes[1] = 0): the lobe's own m
      out.u[k] = out.inv_u[k] = out.inv_lu[k] = 1;
      continue;
    }
    out.u[k] = std::sqrt(1 + glm::dot(slope, slope));
    out.inv_u[k] = 1 / out.u[k];
    out.inv_lu[k] = 1 / std::sqrt(1 + slope.y * slope.y);
  }
  return out;
}

// ShadingOptions::Lobe::Quadrature: D Vis (n.l) averaged over the slope Gaussian, a share of
// its covariance by a 3 x 3 Gauss-Hermite rule, the rest widening each node's lobe,
// weighted by the parallax Jacobian J = (n.v)+ / (n.g). The widened lobe where the
// footprint is no height field over g (mu.g < 0.1, as viewWeightedShift) or the viewer
// sees none of the nodes.
double quadratureLobe(const WidenedLobe& widened, const NodeNormals& nodes, double alpha, glm::dvec3 g, glm::dvec3 l,
                      glm::dvec3 v, glm::dvec3 h) {
  const AnisotropicGgx& wide = widened.ggx;
  auto widenedValue = [&] { return wide.D(h) * wide.visibility(l, v) * std::max(glm::dot(wide.m, l), 0.0); };
  if (!(glm::dot(widened.mu, g) >= 0.1)) return widenedValue();
  const glm::dmat2 node_a2 = alpha * alpha * glm::dmat2(1.0) + 2 * (1 - nodes.rule.share) * widened.slopes;
  // Every node's lobe has the same alpha^2 matrix: its determinant and inverse once (what
  // AnisotropicGgx::D finds per call, the same figures).
  const double det = glm::determinant(node_a2);
  const glm::dmat2 inverse = glm::inverse(node_a2);
  const double root_det = std::sqrt(det);
  // Each node's normal is n = (m - s_x t - s_y b) / U, U = sqrt(1 + |s|^2), in the widened
  // lobe's orthonormal frame (t, b, m), and its lobe's frame is frameAbout(n, t): t' = (t -
  // (t.n) n) / L with t.n = -s_x / U and L U = sqrt(1 + s_y^2), b' = n x t'. So every dot
  // product a node needs is a combination of each direction's three components in (t, b, m),
  // found once here: X.n = (X.m - s_x X.t - s_y X.b) / U, X.t' = (X.t + s_x X.n / U) / L,
  // X.b' = (X.b + s_y X.m) / (L U) (b x t = -m, m x t = b).
  const Components cl = nodes.components(l), cv = nodes.components(v), ch = nodes.components(h),
                   cg = nodes.components(g);
  // The node's lobe's alpha^2 matrix applied to a direction's (t', b') components.
  auto quadratic = [&](double x, double y) {
    return node_a2[0][0] * x * x + 2 * node_a2[1][0] * x * y + node_a2[1][1] * y * y;
  };
  double sum = 0, total = 0;
  for (int k = 0; k < 9; ++k) {
    const double sx = nodes.slope[k].x, sy = nodes.slope[k].y;
    const double u = nodes.u[k], inv_u = nodes.inv_u[k], inv_lu = nodes.inv_lu[k];
    const double n_v = nodes.along(k, cv), n_g = nodes.along(k, cg);
    const double jacobian = std::max(n_v, 0.0) / std::max(n_g, 1e-3);
    const double w = nodes.w[k] * jacobian;
    if (!(w > 0)) continue;
    total += w;
    // A node turned from the light or from the half vector adds nothing (D or n.l is 0).
    const double n_l = nodes.along(k, cl), hm = nodes.along(k, ch);
    const double n_dot_l = std::max(n_l, 0.0);
    if (!(n_dot_l > 0) || !(hm > 0) || !(det > 0)) continue;
    // The visibility term as 1 / denominator (0: none), so that it and D share a division.
    double denominator;
    glm::dvec2 slope;
    if (inv_u > 1e-6 * inv_lu) {        // frameAbout's own test (L = lu / u > 1e-6): its Gram-Schmidt frame
      const double inv_l = u * inv_lu;  // 1 / L
      auto tangential = [&](const Components& c, double n_c) {
        return glm::dvec2((c.t + sx * n_c * inv_u) * inv_l, (c.b + sy * c.m) * inv_lu);
      };
      // 1 / hm and 1 / (n.l)^2 from one division where their product is a normal number.
      const double n_l2 = std::max(n_l * n_l, 1e-300), product = hm * n_l2;
      const double r = 1 / product;
      const bool shared = product >= 1e-300;
      const double inv_hm = shared ? r * n_l2 : 1 / hm, inv_nl2 = shared ? r * hm : 1 / n_l2;
      slope = tangential(ch, hm) * inv_hm;
      // AnisotropicGgx::visibility with m.v = n_v > 0 (w > 0 above) and m.l = n_l > 0.
      const glm::dvec2 ls = tangential(cl, n_l), vs = tangential(cv, n_v);
      const double ml = std::min(n_l, 1.0), mv = std::min(n_v, 1.0);
      const double lambda_l = 0.5 * (-1 + std::sqrt(1 + quadratic(ls.x, ls.y) * inv_nl2));
      denominator = 4 * ml * (mv * (1 + lambda_l) + 0.5 * (std::sqrt(mv * mv + quadratic(vs.x, vs.y)) - mv));
    } else {  // a node at right angles to the tangent: frameAbout's other frame
      const glm::dvec3 n = nodes.normal(k);
      const Frame f = frameAbout(n, wide.t);
      const AnisotropicGgx lobe{f.t, f.b, n, node_a2};
      slope = glm::dvec2(glm::dot(h, f.t) / hm, glm::dot(h, f.b) / hm);
      const double visibility = lobe.visibility(l, v);
      denominator = visibility > 0 ? 1 / visibility : 0;
    }
    if (!(denominator > 0)) continue;
    const double q = 1 + glm::dot(slope, inverse * slope), hm2 = hm * hm;
    // w D Vis (n.l), D = 1 / (pi sqrt(det) hm^4 q^2).
    sum += w * n_dot_l / (std::numbers::pi * root_det * hm2 * hm2 * q * q * denominator);
  }
  return total > 0 ? sum / total : widenedValue();
}

}  // namespace

glm::dvec3 shadeVariant(Variant variant, const Footprint& texel, const Material& base, const CoarsePoint& coarse,
                        glm::dvec3 l, glm::dvec3 v, const ShadingOptions& options, ShadingStats* stats) {
  const glm::dvec3 g = coarse.frame.n;
  if (variant == Variant::Coarse || texel.coverage < kMinCoverage)
    return finiteNonNegative(shadeBaseMaterial(g, l, v, coarse.color, base, materialAlpha(base)));

  const Material material = texelMaterial(texel, base);
  if (variant == Variant::Gltf) return finiteNonNegative(shadeGltf(gltfTexel(texel, base, coarse), material, l, v));
  // The base lobes (one, or two where materials vary: baseLobes).
  const BaseLobes bases = baseLobes(texel, base);
  const double alpha = std::sqrt(bases.alpha2[0]);
  const glm::dvec3 albedo = texel.maps.has(MapKind::Color) ? texel.color : coarse.color;
  // The base BRDF's weights over the footprint: exact for varying metalness (E[m k]).
  const bool mixed = hasMaterialMoments(texel);
  const BrdfWeights w_albedo = mixed ? mixedBrdfWeights(l, v, albedo, texel.metallic, texel.metallic_albedo)
                                     : brdfWeights(l, v, albedo, material);
  // V1 and V2 use no covariance: they count no clamped ones.
  const WidenedLobe widened =
      widenedLobeAt(texel, alpha, coarse, options, variant >= Variant::Moments ? stats : nullptr);
  const glm::dvec3 mu = widened.mu, m = widened.ggx.m;
  const glm::dmat3& sigma = widened.sigma;
  const AnisotropicGgx& wide = widened.ggx;
  const Frame lobe{wide.t, wide.b, m};

  if (variant == Variant::NormalMap || variant == Variant::Toksvig) {
    glm::dvec3 sum(0.0);
    for (int i = 0; i < bases.count; ++i) {
      const double a = std::sqrt(bases.alpha2[i]);
      sum += bases.weight[i] *
             shadeWeights(m, l, v, w_albedo,
                          variant == Variant::NormalMap
                              ? a
                              : toksvigAlpha(a, texel.maps.has(MapKind::NormalMoments) ? widened.r : 1.0));
    }
    return finiteNonNegative(sum);
  }

  // V3 and up: specular from the widened lobe, normalized and masked as a microfacet lobe
  // on the macro normal m.
  const bool horizon = variant >= Variant::MomentsHorizon && texel.maps.has(MapKind::Horizon) && !texel.horizon.empty();
  const double visibility =
      horizon ? bidirectionalVisibility(visibleFraction(texel.horizon, coarse.frame, l),
                                        visibleFraction(texel.horizon, coarse.frame, v), glm::dot(l, v))
              : 1.0;
  const glm::dvec3 h = halfVector(l, v);
  const double m_dot_l = std::max(glm::dot(m, l), 0.0), m_dot_v = glm::dot(m, v);
  const NodeNormals nodes = nodeNormals(widened, options.kurtosis_nodes);
  // D Vis (m.l), the specular lobe without Fresnel, of one base lobe.
  auto lobeValue = [&](const WidenedLobe& widened_i, const NodeNormals& nodes_i, double alpha_i) {
    const AnisotropicGgx& wide_i = widened_i.ggx;
    if (horizon && options.horizon_lobe == ShadingOptions::HorizonLobe::Normalized) {
      const AnisotropicGgx micro{lobe.t, lobe.b, m, alpha_i * alpha_i * glm::dmat2(1.0)};
      return m_dot_v > 0 && m_dot_l > 0
                 ? wide_i.D(h) * visibility / (4 * m_dot_v * (1 + wide_i.lambda(v) + micro.lambda(l)))
                 : 0.0;
    }
    return options.lobe == ShadingOptions::Lobe::Quadrature
               ? quadratureLobe(widened_i, nodes_i, alpha_i, g, l, v, h) * visibility
               : wide_i.D(h) * wide_i.visibility(l, v) * m_dot_l * visibility;
  };
  double lobe_value = lobeValue(widened, nodes, alpha);
  if (bases.count == 2) {
    const double alpha_1 = std::sqrt(bases.alpha2[1]);
    const WidenedLobe widened_1 = widenedLobeAt(texel, alpha_1, coarse, options, nullptr);
    lobe_value = bases.weight[0] * lobe_value +
                 bases.weight[1] * lobeValue(widened_1, nodeNormals(widened_1, options.kurtosis_nodes), alpha_1);
  }
  // The diffuse weight per unit albedo, channel by channel (V5 weights each by E[k_c]).
  BrdfWeights w = w_albedo;
  w.diffuse = whiteDiffuseWeight(w_albedo, material);
  if (mixed)
    for (int c = 0; c < 3; ++c)
      if (albedo[c] > 1e-9) w.diffuse[c] = w_albedo.diffuse[c] / albedo[c];
  glm::dvec3 radiance = w_albedo.specular * lobe_value;

  // Diffuse: n.l ~ N(mu.l, l^T Sigma l), clamped; the mean optionally weighted by what
  // the viewer sees (ShadingOptions::Diffuse). With horizons, the visible fraction V
  // already holds the attached shadow (a horizon is never below the point's own facet),
  // which the clamp counts as well, as P(n.l > 0): the clamped mean is multiplied by the
  // cast-shadow part only, V / P(n.l > 0), at most 1 (where the Gaussian's tail says some
  // facets turn away but the horizons see every point lit, the clamp stands).
  // With horizons, where the slopes' kurtosis is below a Gaussian's
  // (ShadingOptions::kurtosis_nodes), n.l is the nodes' mixture: each node's offset from
  // their mean along l, plus a Gaussian of the variance they leave, so that the mean and
  // the variance of n.l stay the moments'. On v-grooves lit across the ridges the Gaussian
  // puts 58% of the facets in the light where half are, and clamps to 0.85 of the mean.
  // Without horizons (V3) the clamp's shortfall stands in for the cast shadows V3 lacks:
  // the mixture makes it worse (oracle 3.937 against 3.832, measured before the margin of
  // slopeNodes; the v-grooves' sweep 1.27
  // against 1.22 lit at 12 degrees), and is not used.
  const double sigma_l2 = std::max(glm::dot(l, sigma * l), 0.0);
  const double sigma_l = std::sqrt(sigma_l2);
  double offsets[9] = {}, residual = sigma_l;
  const bool mixture = horizon && !nodes.rule.gaussian && widened.r > kMinMeanLength;
  if (mixture) {
    double centre = 0, spread = 0;
    const Components cl = nodes.components(l);
    double along_l[9];
    for (int k = 0; k < 9; ++k) along_l[k] = nodes.along(k, cl);
    for (int k = 0; k < 9; ++k) centre += nodes.w[k] * along_l[k];
    for (int k = 0; k < 9; ++k) {
      offsets[k] = along_l[k] - centre;
      spread += nodes.w[k] * offsets[k] * offsets[k];
    }
    // The nodes are unit normals, the moments' spread is of normals shorter on average:
    // their offsets are scaled to the moments' variance where they exceed it.
    if (spread > sigma_l2 && spread > 0)
      for (double& o : offsets) o *= std::sqrt(sigma_l2 / spread);
    residual = std::sqrt(std::max(sigma_l2 - std::min(spread, sigma_l2), 0.0));
  }
  auto diffuseCosine = [&](double mean, double) {
    double clamped = 0, facing = 0;
    if (mixture) {
      for (int k = 0; k < 9; ++k) {
        const ClampedGaussian c = clampedGaussian(mean + offsets[k], residual);
        clamped += nodes.w[k] * c.mean;
        facing += nodes.w[k] * c.facing;
      }
    } else {
      const ClampedGaussian c = clampedGaussian(mean, sigma_l);
      clamped = c.mean, facing = c.facing;
    }
    if (!horizon) return clamped;
    return facing > 0 ? clamped * std::min(1.0, visibility / facing) : 0.0;
  };
  const double view_shift = diffuseShift(options, mu, sigma, coarse, l, v);
  if (variant == Variant::Full && texel.maps.has(MapKind::ColorNormal) && texel.maps.has(MapKind::Color)) {
    // (S8.1.2) per channel: W_c E_c[max(n.l, 0)] with W_c = E[k_c] and the colour-weighted
    // mean normal mu_c = E[k_c n] / W_c (the variance is the unweighted one: the maps hold
    // no colour-weighted second moments).
    for (int c = 0; c < 3; ++c) {
      const double weight = texel.color[c];
      const double mean_c = weight > 1e-9 ? glm::dot(texel.color_normal[c], l) / weight : glm::dot(mu, l);
      radiance[c] += w.diffuse[c] * weight * diffuseCosine(mean_c + view_shift, sigma_l);
    }
  } else {
    radiance += w.diffuse * albedo * diffuseCosine(glm::dot(mu, l) + view_shift, sigma_l);
  }
  return finiteNonNegative(radiance);
}

}  // namespace aplod
