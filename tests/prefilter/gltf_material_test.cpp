// The glTF reduction of a footprint: the occlusion from horizon moments against quadrature
// of the visible fraction (S26) over the hemisphere, and the isotropic roughness that
// stands in for V3's anisotropic lobe, chosen by brute force over light and view directions.
#include "prefilter/gltf_material.h"

#include <cmath>
#include <cstdio>
#include <numbers>

#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include "prefilter/ggx.h"
#include "prefilter/horizon.h"

namespace aplod {
namespace {

using std::numbers::pi;

const Frame kCoarse{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};

// (1 / pi) integral V_A(w) (w.g)+ dw by the midpoint rule in (elevation, azimuth), with
// (w.g) dw = sin e cos e de dphi: visibleFraction itself, interpolation between azimuths
// included, so this is an oracle independent of ambientVisibility's closed form.
double visibilityByQuadrature(const std::vector<glm::dvec2>& moments, int elevations, int azimuths) {
  double sum = 0;
  for (int j = 0; j < azimuths; ++j)
    for (int i = 0; i < elevations; ++i) {
      const double e = (i + 0.5) * (pi / 2) / elevations, phi = (j + 0.5) * 2 * pi / azimuths;
      const glm::dvec3 w{std::cos(e) * std::cos(phi), std::cos(e) * std::sin(phi), std::sin(e)};
      sum += visibleFraction(moments, kCoarse, w) * std::sin(e) * std::cos(e);
    }
  return sum * (pi / 2 / elevations) * (2 * pi / azimuths) / pi;
}

std::vector<glm::dvec2> sameInEveryAzimuth(double mean, double sigma, int azimuths = 8) {
  return std::vector<glm::dvec2>(static_cast<size_t>(azimuths), glm::dvec2(mean, sigma * sigma + mean * mean));
}

TEST(AmbientVisibility, MatchesQuadratureOfTheVisibleFraction) {
  for (double mean : {-1.0, -0.2, 0.0, 0.3, 0.8, 1.4})
    for (double sigma : {0.0, 0.02, 0.2, 0.6}) {
      const std::vector<glm::dvec2> moments = sameInEveryAzimuth(mean, sigma);
      // 4000 elevation steps resolve the step at sigma 0 to about 1e-3 / 4000 of the slice.
      EXPECT_NEAR(ambientVisibility(moments), visibilityByQuadrature(moments, 4000, 8), 2e-4)
          << "mean " << mean << " sigma " << sigma;  // Simpson's rule with 32 intervals, and the step's quadrature
    }
  // Closed forms: nothing above the tangent plane sees all; a horizon at 30 degrees leaves cos^2 30.
  EXPECT_DOUBLE_EQ(ambientVisibility(sameInEveryAzimuth(-0.5, 0)), 1.0);
  EXPECT_NEAR(ambientVisibility(sameInEveryAzimuth(pi / 6, 0)), 0.75, 1e-12);
  EXPECT_EQ(ambientVisibility({}), 1.0);
}

// Horizons that change with azimuth: ambientVisibility averages the stored azimuths (the
// trapezoid rule), the quadrature integrates the interpolated moments' visibility.
TEST(AmbientVisibility, AzimuthsAveragedAsTheTrapezoidRule) {
  std::vector<glm::dvec2> moments;
  for (int i = 0; i < 8; ++i) {
    const double mean = 0.3 + 0.25 * std::cos(2 * pi * i / 8), sigma = 0.15 + 0.1 * std::sin(2 * pi * i / 8);
    moments.emplace_back(mean, sigma * sigma + mean * mean);
  }
  // Within 1/255: what an 8-bit occlusion texture resolves.
  EXPECT_NEAR(ambientVisibility(moments), visibilityByQuadrature(moments, 2000, 512), 1.0 / 255);
}

// The anisotropic lobe's specular radiance D Vis (m.l) and an isotropic one's, compared
// over light and view directions spread evenly over the hemisphere (midpoints in cos theta
// and phi: equal solid angles): the relative RMS difference, the sweep's error measure.
double isotropicError(const glm::dmat2& a2, double iso_alpha2) {
  const AnisotropicGgx aniso{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}, a2};
  const AnisotropicGgx iso{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}, iso_alpha2 * glm::dmat2(1.0)};
  constexpr int kRings = 10, kSectors = 20;
  std::vector<glm::dvec3> dirs;
  for (int i = 0; i < kRings; ++i)
    for (int j = 0; j < kSectors; ++j) {
      const double z = (i + 0.5) / kRings, r = std::sqrt(1 - z * z), phi = (j + 0.5) * 2 * pi / kSectors;
      dirs.emplace_back(r * std::cos(phi), r * std::sin(phi), z);
    }
  double diff2 = 0, ref2 = 0;
  for (const glm::dvec3& l : dirs)
    for (const glm::dvec3& v : dirs) {
      const glm::dvec3 h = glm::normalize(l + v);
      const double fa = aniso.D(h) * aniso.visibility(l, v) * l.z, fi = iso.D(h) * iso.visibility(l, v) * l.z;
      diff2 += (fa - fi) * (fa - fi);
      ref2 += fa * fa;
    }
  return std::sqrt(diff2 / ref2);
}

TEST(IsotropicFit, TheDefaultIsClosestToTheAnisotropicLobe) {
  const IsotropicFit fits[] = {IsotropicFit::Mean, IsotropicFit::GeometricMean, IsotropicFit::Largest};
  const char* names[] = {"mean", "geometric-mean", "largest"};
  double total[3] = {0, 0, 0}, best_total = 0;
  std::printf("isotropic_fit,a1,a2,angle,mean,geometric-mean,largest,best-alpha2-error\n");
  for (double a1 : {0.02, 0.1, 0.4})
    for (double ratio : {1.0, 2.0, 4.0, 10.0})
      for (double angle : {0.7}) {  // off the frame's axes: the off-diagonal terms count
        const double a2v = a1 / ratio, c = std::cos(angle), s = std::sin(angle);
        // R diag(a1, a2) R^T, column-major.
        const glm::dmat2 a2(c * c * a1 + s * s * a2v, c * s * (a1 - a2v), c * s * (a1 - a2v), s * s * a1 + c * c * a2v);
        double err[3];
        for (int f = 0; f < 3; ++f) total[f] += err[f] = isotropicError(a2, isotropicAlpha2(a2, fits[f]));
        // The best any isotropic alpha^2 could do (a scan): how much the fit leaves.
        double best = 1e9;
        for (double t = 0; t <= 1; t += 1.0 / 32) best = std::min(best, isotropicError(a2, a2v + t * (a1 - a2v)));
        best_total += best;
        std::printf("isotropic_fit,%g,%g,%g,%.4f,%.4f,%.4f,%.4f\n", a1, a2v, angle, err[0], err[1], err[2], best);
        if (ratio == 1.0) {
          for (int f = 0; f < 3; ++f) EXPECT_NEAR(err[f], 0, 1e-12) << names[f] << ": isotropic stays itself";
        }
      }
  std::printf("isotropic_fit,total,,,%.4f,%.4f,%.4f,%.4f\n", total[0], total[1], total[2], best_total);
  const int chosen = static_cast<int>(kDefaultIsotropicFit);
  for (int f = 0; f < 3; ++f) EXPECT_LE(total[chosen], total[f]) << names[chosen] << " against " << names[f];
}

// The same comparison for KHR_materials_anisotropy's lobe (anisotropicRoughness, shaded by
// shadeGltf's three.js formulas with a metal of albedo 1: F = 1, no diffuse), against the
// inverse-matrix anisotropic GGX of prefilter/ggx.h: exact where alpha_t fits in [0, 1],
// and where it is clamped still closer than the isotropic default.
double anisotropicError(const glm::dmat2& a2) {
  const AnisotropicGgx lobe{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}, a2};
  const AnisotropicRoughness fit = anisotropicRoughness(a2);
  GltfTexel texel;
  texel.roughness = fit.roughness;
  texel.anisotropic = true;
  texel.anisotropy = fit.strength;
  texel.anisotropy_t = {std::cos(fit.angle), std::sin(fit.angle), 0};
  texel.anisotropy_b = glm::cross(texel.normal, texel.anisotropy_t);
  texel.base_color = glm::dvec3(1.0);
  Material metal;
  metal.metallic = 1;
  constexpr int kRings = 10, kSectors = 20;
  double diff2 = 0, ref2 = 0;
  for (int i = 0; i < kRings * kSectors; ++i)
    for (int j = 0; j < kRings * kSectors; ++j) {
      auto dir = [](int k) {
        const double z = (k / kSectors + 0.5) / kRings, r = std::sqrt(1 - z * z),
                     phi = (k % kSectors + 0.5) * 2 * pi / kSectors;
        return glm::dvec3(r * std::cos(phi), r * std::sin(phi), z);
      };
      const glm::dvec3 l = dir(i), v = dir(j), h = glm::normalize(l + v);
      const double fa = lobe.D(h) * lobe.visibility(l, v) * l.z, fg = shadeGltf(texel, metal, l, v).x;
      diff2 += (fa - fg) * (fa - fg);
      ref2 += fa * fa;
    }
  return std::sqrt(diff2 / ref2);
}

TEST(AnisotropicRoughness, HoldsTheAnisotropicLobe) {
  for (double a1 : {0.02, 0.1, 0.4, 0.9})
    for (double ratio : {1.0, 2.0, 4.0, 10.0})
      for (double angle : {0.0, 0.7, -1.2, 1.5}) {
        const double a2v = a1 / ratio, c = std::cos(angle), s = std::sin(angle);
        const glm::dmat2 a2(c * c * a1 + s * s * a2v, c * s * (a1 - a2v), c * s * (a1 - a2v), s * s * a1 + c * c * a2v);
        const AnisotropicRoughness fit = anisotropicRoughness(a2);
        EXPECT_NEAR(std::pow(fit.roughness, 4), a2v, 1e-12);
        EXPECT_GE(fit.strength, 0);
        EXPECT_LE(fit.strength, 1);
        // The formulas differ (three.js's algebra against an inverse matrix and Smith's
        // Lambda); double rounding only.
        EXPECT_LT(anisotropicError(a2), 1e-9) << a1 << " " << ratio << " " << angle;
      }
  // alpha_t would be sqrt(4) = 2: clamped to 1, yet nearer than the isotropic fit.
  const glm::dmat2 wide(4.0, 0.0, 0.0, 0.04);
  const double clamped = anisotropicError(wide), iso = isotropicError(wide, isotropicAlpha2(wide));
  std::printf("anisotropic_fit,clamped,%.4f,isotropic,%.4f\n", clamped, iso);
  EXPECT_GT(clamped, 1e-3);
  EXPECT_LT(clamped, iso);
}

TEST(GltfTexel, AFlatFootprintKeepsTheMaterial) {
  Footprint flat;
  flat.coverage = 1;
  flat.maps = MapSet::none();
  flat.maps.set(MapKind::NormalMoments, true);
  flat.maps.set(MapKind::Color, true);
  const glm::dvec3 n = glm::normalize(glm::dvec3(0.3, -0.2, 1));
  flat.mean_normal = n;
  flat.second_moment = glm::outerProduct(n, n);
  flat.color = {0.2, 0.4, 0.6};
  Material material;
  material.roughness = 0.5f;
  const CoarsePoint coarse{kCoarse, glm::dvec3(0.9)};
  const GltfTexel t = gltfTexel(flat, material, coarse);
  EXPECT_NEAR(glm::length(t.normal - n), 0, 1e-12);
  EXPECT_NEAR(t.roughness, 0.5, 1e-6);  // float material roughness
  EXPECT_EQ(t.base_color, flat.color);
  EXPECT_EQ(t.occlusion, 1.0);
  // Spread normals widen it: half the normals tilted 0.3 rad each way about x.
  Footprint spread = flat;
  const glm::dvec3 a{std::sin(0.3), 0, std::cos(0.3)}, b{-std::sin(0.3), 0, std::cos(0.3)};
  spread.mean_normal = 0.5 * (a + b);
  spread.second_moment = 0.5 * (glm::outerProduct(a, a) + glm::outerProduct(b, b));
  const GltfTexel w = gltfTexel(spread, material, coarse);
  EXPECT_NEAR(glm::length(w.normal - glm::dvec3(0, 0, 1)), 0, 1e-12);
  // Slope variance tan^2 0.3 along x, none along y: eigenvalues 0.0625 + 2 tan^2 0.3 and
  // 0.0625, whose geometric mean the default fit takes.
  const double expected_alpha2 = std::sqrt((0.0625 + 2 * std::pow(std::tan(0.3), 2)) * 0.0625);
  EXPECT_NEAR(std::pow(w.roughness, 4), expected_alpha2, 1e-9);
  // No coverage: the coarse surface's own colour and the material.
  Footprint empty;
  const GltfTexel e = gltfTexel(empty, material, coarse);
  EXPECT_EQ(e.base_color, glm::dvec3(0.9));
  EXPECT_NEAR(e.roughness, 0.5, 1e-6);
}

}  // namespace
}  // namespace aplod
