// Shading a filtered texel: every variant of DESIGN 4.4 behind one signature, so that the
// reference comparison, the LOD renderer, the viewer and the tests treat them alike.
//
//   V0 coarse          the coarse surface alone: its own normal and colour
//   V1 normal-map      the normalized mean normal E[n] / |E[n]| and the mean colour E[k]
//   V2 toksvig         V1 with the lobe widened by Toksvig's |E[n]| (S3.2.1)
//   V3 moments         anisotropic GGX about the mean normal widened by the slope covariance
//                      (LEAN / Olano-North in the world frame), and the diffuse clamp
//                      E[max(n.l, 0)] through the Gaussian of n.l
//   V4 moments+horizon V3 times the bidirectional visibility of the horizon moments (S26, S28)
//   V5 full            V4 with the diffuse of each colour channel from E[k_c n] (S8.1.2)
//   V6 gltf            what a stock glTF engine can hold of it: V3's lobe reduced to one
//                      normal and one isotropic roughness (prefilter/gltf_material.h) under
//                      the base material's BRDF. Shaded from a footprint it is that reduction
//                      of the filtered moments; the sweep renders it instead from the export's
//                      own 8-bit textures, filtered as an engine filters them (verify/gltf_sampler.h)
//
// Based on: Toksvig. Mipmapping normal maps. 2005. Olano, Baker. LEAN mapping. 2010.
//           Kaplanyan et al. Filtering distributions of normals for shading antialiasing. 2016.
#pragma once

#include <optional>
#include <string_view>

#include <glm/mat3x3.hpp>
#include <glm/vec3.hpp>

#include "prefilter/frame.h"
#include "prefilter/ggx.h"
#include "prefilter/material.h"
#include "prefilter/texel_moments.h"

namespace aplod {

enum class Variant { Coarse = 0, NormalMap, Toksvig, Moments, MomentsHorizon, Full, Gltf };
// The variants of the moments (what the viewer's GLSL port shades), and with V6 those the
// sweep renders.
inline constexpr Variant kVariants[] = {Variant::Coarse,  Variant::NormalMap,      Variant::Toksvig,
                                        Variant::Moments, Variant::MomentsHorizon, Variant::Full};
inline constexpr Variant kSweepVariants[] = {Variant::Coarse,  Variant::NormalMap,      Variant::Toksvig,
                                             Variant::Moments, Variant::MomentsHorizon, Variant::Full,
                                             Variant::Gltf};

std::string_view variantId(Variant variant);  // "V0" .. "V6"
std::string_view variantName(
    Variant variant);  // "coarse", "normal-map", "toksvig", "moments", "moments+horizon", "full", "gltf"
std::optional<Variant> parseVariant(std::string_view id_or_name);
// The maps a variant reads (a variant shades with what a footprint has of them).
MapSet mapsUsedBy(Variant variant);

// The coarse surface at the shaded point.
struct CoarsePoint {
  Frame frame;            // n: interpolated coarse normal g; t, b: from the atlas UV derivatives
  glm::dvec3 color{0.8};  // the coarse surface's own linear colour (what V0 shades with)
  // The covariance of g itself over the footprint: the part of the footprint's normal
  // spread that is curvature the coarse surface resolves, not relief under it
  // (coarseNormalSpread). Zero where unknown: all of the spread is taken as relief.
  glm::dmat3 normal_spread{0.0};
};

// The covariance of the interpolated coarse normal over a pixel's footprint, a uniform
// parallelogram spanned by the normal's change to the next pixels, dg_dx and dg_dy:
// (dg_dx dg_dx^T + dg_dy dg_dy^T) / 12.
glm::dmat3 coarseNormalSpread(glm::dvec3 dg_dx, glm::dvec3 dg_dy);

// Approximations with an alternative; the defaults are those the oracle tests chose
// (tests/prefilter/variants_oracle_test.cpp prints the comparison). The reference they
// approximate is the pre-filtering equation (S4) over the fine samples under the texel:
//   tau = E[J f (n.l)+ V(l) V(v)] / E[J V(v)],  J = (n.v)+ / (n.g)  (the parallax Jacobian).
inline constexpr double kQuadratureShare = 0.2;  // of the slope covariance, by the quadrature's nodes

struct ShadingOptions {
  // Slope covariance from the covariance of normals: the DESIGN's projection of
  // Sigma = E[n n^T] - mu mu^T onto the plane of the mean normal m, or that divided by
  // r^2 = |E[n]|^2. A slope is n_t / (n.m), and E[n.m] = r, so for spread normals the
  // projected normal components understate slopes by about r.
  enum class Slopes { Projected, ProjectedOverR2 } slopes = Slopes::ProjectedOverR2;

  // The diffuse clamp: the DESIGN's E[max(n.l, 0)] over the footprint, or the same
  // weighted by the parallax Jacobian, E[J (n.l)+] / E[J], which favours the facets that
  // face the viewer. For a height field over g, J = (n.v)+ / (n.g) = Y+ with
  //   Y = v.g + s.v_t,  s = n_t / (n.g) the slope, v_t = v - (v.g) g,
  // linear in the slopes; with X = n.l and Y jointly Gaussian (s ~ N(mu_t / mu_g,
  // Sigma_t / mu_g^2), mu_g = E[n].g), Stein's lemma E[(Y - mu_Y) f(Y)] = sigma_Y^2 E[f'(Y)]
  // for f = Y+ gives
  //   E[X Y+] / E[Y+] = mu_X + Cov(X, Y) Phi(mu_Y / sigma_Y) / E[Y+],  Cov(X, Y) = l^T Sigma v_t / mu_g,
  // the mean of n.l over what the viewer sees (no change for a vertical view); the clamp is
  // then applied to a Gaussian of that mean and X's variance. Footprints that are no height
  // field over g (mu_g < 0.1) keep the unweighted mean.
  // That weighting is right for relief under the coarse surface, whose facets the viewer
  // sees through the footprint in proportion to J; it is wrong for curvature the coarse
  // surface resolves, which the footprint (the linearized preimage of the pixel on the
  // coarse surface) has already mapped to screen area: weighting it by J again biases the
  // mean of n.l three times as far from the pixel's as the uniform average does (to second
  // order in the footprint on a cylinder, whose exact correction is -1/2 of J's shift).
  // ReliefWeighted weights only the relief: Sigma times the share of its trace that
  // CoarsePoint::normal_spread does not explain (Sigma minus the spread itself can be
  // indefinite, where the shift's ratio turns on rounding); CurvatureCorrected adds -1/2 of
  // the shift of the resolved curvature.
  // Measured (VariantsOracle.DiffuseWeightingSeparatesCurvatureFromRelief: V3's mean
  // relative error summed over the relief surfaces and over pixels of a cylinder with and
  // without relief): Uniform 7.188, ViewWeighted 6.012, ReliefWeighted 5.997,
  // CurvatureCorrected 5.989; on the cylinder alone 0.206, 0.213, 0.206, 0.202, as the
  // analysis says. So the weighting is kept for the relief, which is where nearly all of
  // its gain is. On the sweep (V5, medians over the default views and lights of igea, the
  // armadillo and the bumpy sphere at 64-16 px, 8 rows) ReliefWeighted is 0.1-0.8% below
  // ViewWeighted, with the coarse normal's change taken within the hit triangle (the
  // LOD's triangles are mostly larger than a pixel there, so little of a pixel's spread is
  // curvature they resolve; the v-grooves unchanged). Not worth the viewer's per-triangle
  // data that it would need to match (its derivatives extrapolate the vertex normals
  // beyond triangles smaller than a pixel): ViewWeighted stays the default, within 0.4% of
  // the best on the oracle. Uniform is lower at 1 ray per pixel on the real meshes (igea at
  // 64 px 0.118 against 0.124, the armadillo at 16 px 0.307 against 0.381) but up to 1.5x
  // higher converged (igea at 16 px 0.067 against 0.044), where aliasing does not hide
  // what the shading gets wrong; and the exact footprint average itself (the sweep's
  // floor_rmse, which weights by J) is 3-30% lower at 1 ray without J and higher
  // converged: at a whole pixel's footprint the parallax weighting is worth less to a
  // single ray even when exact, so the converged columns decide.
  enum class Diffuse { Uniform, ViewWeighted, ReliefWeighted, CurvatureCorrected } diffuse = Diffuse::ViewWeighted;

  // The specular lobe with horizon visibility (V4, V5). The DESIGN multiplies V3's lobe,
  // masked by Smith's G2 of the widened lobe, by V_A(l, v): the macro-bumps' masking then
  // counts twice (once statistically, once from the horizons). If visibility is taken as
  // uncorrelated with the facet orientation, the Jacobian-weighted average of the lobe
  // (micro alpha -> 0, p_A(n) = D(n) (n.g) for a height field) is
  //   E[J f (n.l)] / E[J] = F D(h) / (4 integral D(n) (n.v)+ dn) = F D(h) / (4 (m.v) (1 + Lambda(v))),
  // by Smith's identity integral D (n.v)+ = (m.v)(1 + Lambda(v)): G2 is replaced by
  // V_A(l, v) / (1 + Lambda(v) + Lambda_micro(l)), which keeps the widened lobe's
  // projected-area normalization, takes the macro shadowing from the horizons and keeps
  // the micro lobe's own shadowing (so that a flat patch gets exactly G2 back).
  // Measured (with the diffuse's cast-shadow visibility below): Normalized is worse
  // summed over the oracle surfaces (2.821 against 2.635 mean relative error with the
  // quadrature lobe below, docs/figures/shading_alternatives.csv; 2.721 with one widened
  // lobe): the DESIGN's WidenedG2 stays the default.
  //
  // The diffuse with horizons (V4, V5) is not the DESIGN's clamp times V_A(l, v): the
  // horizons are traced from each point's own facet, so V_A already holds the attached
  // shadow that the clamp's P(n.l > 0) holds too. The clamped mean is multiplied by
  // min(1, V_A / P(n.l > 0)) instead, the cast-shadow part: summed V4 error 2.721
  // against 2.843 for the plain product (measured with one widened lobe; better on every
  // oracle surface but the v-grooves, 0.607 against 0.521, whose bimodal horizons a
  // Gaussian fits badly).
  enum class HorizonLobe { WidenedG2, Normalized } horizon_lobe = HorizonLobe::WidenedG2;

  // The specular lobe of V3 and up (with HorizonLobe::WidenedG2): one anisotropic GGX
  // about the mean normal m, its alpha^2 widened by twice the slope covariance S, masked
  // by its own Smith G2 (Widened); or the lobe integrated over the slopes (Quadrature):
  // half of S by a 3 x 3 Gauss-Hermite rule along S's axes, the other half widening each
  // node's GGX, every node (normal n_i) masked by its own G2 and weighted by what the
  // viewer sees of it, J_i = (n_i.v)+ / (n_i.g), as the footprint average (S4) weights its
  // facets; so masking, the facets' own n.l and the parallax weighting follow the normals
  // at grazing angles instead of being taken at the mean.
  // Measured on the oracle surfaces (summed mean relative error), with the share of S the
  // nodes take (kQuadratureShare): Widened 7.178 for V3, 2.721 for V4, 2.775 for V5;
  // Quadrature at 0.2: 5.737, 2.635, 2.690 (at 0.05, 0.25, 0.5, 0.75: V3 6.103, 5.750,
  // 6.277, 8.335; the nodes of a narrow lobe and a wide spread leave gaps between them).
  // On the sweep's medians over the default views and lights, V5 0.1-3% lower on igea, the
  // armadillo and the bumpy sphere at 64-16 px; igea seen from 150:35 and lit from 0:12 at
  // 64 px 1.288 against 1.217. (Those figures are with the Gaussian's nodes everywhere;
  // with kurtosis_nodes below the quadrature sums to 3.822, 2.337 and 2.392.)
  enum class Lobe { Widened, Quadrature } lobe = Lobe::Quadrature;
  // The quadrature's nodes matched to the slopes' kurtosis as the normal moments give it
  // (two lobes where the normals keep one angle from the mean, as on v-grooves: a two-lobe
  // fit where one lobe cannot hold the distribution), and with horizons the diffuse clamp
  // over the same nodes; or the Gaussian's nodes at every footprint. Measured (summed mean
  // relative error on the oracle surfaces): V3 3.822 against 5.737, V4 2.337 against
  // 2.635, V5 2.392 against 2.690; the v-grooves V3 0.739 against 2.420, V4 0.312 against
  // 0.544; better or equal on every surface but the cylinders' V3 (0.275 against 0.264). An
  // estimate within 0.5 of 3 counts as Gaussian (slopeNodes: the moments' rounding moves
  // it). On the sweep, the v-grooves' V5 lit at 12 degrees across the ridges (two views) at
  // 64 px 0.634 and 0.577 against 0.730 and 0.649 (the two lobes alone, without the
  // diffuse's mixture: 0.718 and 0.648); the medians over the default views and lights
  // (docs/figures/floor.csv) of the v-grooves at 64, 32 and 16 px 0.069, 0.064 and 0.065
  // against 0.080, 0.076 and 0.078; of igea, the armadillo and the bumpy sphere within 1%,
  // but at 16 px the bumpy sphere's 0.136 against 0.142 and the armadillo's 0.366 against
  // 0.381.
  bool kurtosis_nodes = true;
};

struct ShadingStats {
  size_t clamped_covariances = 0;  // slope covariances with a negative eigenvalue set to 0
};

// V3's specular lobe of a footprint, shared by shadeVariant and the glTF export: the
// mean normal mu = E[n] (r = |mu|), the covariance of normals Sigma = E[n n^T] - mu mu^T,
// and anisotropic GGX about m = mu / r (the coarse normal where r is rounding noise or
// there are no normal moments) in the frame about m whose tangent follows the coarse t,
// with alpha_eff^2 = alpha^2 I + 2 Sigma_s (the LEAN convolution of two slope Gaussians,
// Beckmann's alpha^2 being twice the slope variance).
struct WidenedLobe {
  glm::dvec3 mu{0.0};
  double r = 1;
  glm::dmat3 sigma{0.0};
  glm::dmat2 slopes{0.0};  // the slope covariance S in (ggx.t, ggx.b): ggx.a2 = alpha^2 I + 2 S
  AnisotropicGgx ggx;
};
WidenedLobe widenedLobe(const Footprint& texel, const Material& material, const CoarsePoint& coarse,
                        const ShadingOptions& options = {}, ShadingStats* stats = nullptr);
// The same about a given base GGX alpha (one of baseLobes' lobes); widenedLobe takes the
// footprint's texelMaterial's.
WidenedLobe widenedLobeAt(const Footprint& texel, double alpha, const CoarsePoint& coarse,
                          const ShadingOptions& options = {}, ShadingStats* stats = nullptr);

// Reflected radiance per channel for a directional light of unit irradiance from l, seen
// from v (unit vectors), of the footprint `texel` on the coarse point `coarse`. A texel
// without coverage, or without the maps a variant needs, shades with what it has (V0 when
// it has nothing). Never NaN, never negative.
glm::dvec3 shadeVariant(Variant variant, const Footprint& texel, const Material& material, const CoarsePoint& coarse,
                        glm::dvec3 l, glm::dvec3 v, const ShadingOptions& options = {}, ShadingStats* stats = nullptr);

}  // namespace aplod
