#include "prefilter/brdf.h"

#include <cmath>
#include <numbers>
#include <random>

#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include "prefilter/frame.h"
#include "prefilter/ggx.h"

namespace aplod {
namespace {

using std::numbers::pi;

glm::dvec3 randomUnit(std::mt19937& rng) {
  std::normal_distribution<double> g;
  return glm::normalize(glm::dvec3(g(rng), g(rng), g(rng)));
}

glm::dvec3 randomAbove(std::mt19937& rng, glm::dvec3 n) {
  glm::dvec3 w = randomUnit(rng);
  return glm::dot(w, n) < 0 ? -w : w;
}

// The glTF 2.0 specification's formulas (Appendix B), transcribed as written there, with
// its implementation section's height-correlated Smith V: the oracle for brdf.cpp.
glm::dvec3 gltfReference(glm::dvec3 N, glm::dvec3 L, glm::dvec3 V, glm::dvec3 baseColor, double roughness,
                         double metallic) {
  const glm::dvec3 H = glm::normalize(L + V);
  const double alpha = roughness * roughness;
  const double NdotL = glm::dot(N, L), NdotV = glm::dot(N, V), NdotH = glm::dot(N, H), VdotH = glm::dot(V, H);
  auto heaviside = [](double x) { return x > 0 ? 1.0 : 0.0; };
  const double D = alpha * alpha * heaviside(NdotH) / (pi * std::pow(NdotH * NdotH * (alpha * alpha - 1) + 1, 2));
  const double Vis = heaviside(glm::dot(H, L)) * heaviside(glm::dot(H, V)) * 0.5 /
                     (std::abs(NdotL) * std::sqrt(NdotV * NdotV * (1 - alpha * alpha) + alpha * alpha) +
                      std::abs(NdotV) * std::sqrt(NdotL * NdotL * (1 - alpha * alpha) + alpha * alpha));
  const double specular_brdf = Vis * D;
  const glm::dvec3 diffuse_brdf = (1 / pi) * baseColor;
  const glm::dvec3 conductor_fresnel = baseColor + (glm::dvec3(1.0) - baseColor) * std::pow(1 - std::abs(VdotH), 5);
  const glm::dvec3 metal_brdf = specular_brdf * conductor_fresnel;
  const double fresnel_mix = 0.04 + (1 - 0.04) * std::pow(1 - std::abs(VdotH), 5);
  const glm::dvec3 dielectric_brdf = glm::mix(diffuse_brdf, glm::dvec3(specular_brdf), fresnel_mix);
  return glm::mix(dielectric_brdf, metal_brdf, metallic) * NdotL;  // times the cosine: radiance
}

TEST(BaseMaterial, MatchesTheGltfSpecification) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(0, 1);
  for (int i = 0; i < 20000; ++i) {
    const glm::dvec3 n = randomUnit(rng), l = randomAbove(rng, n), v = randomAbove(rng, n);
    const glm::dvec3 k(u(rng), u(rng), u(rng));
    Material m;
    m.roughness = static_cast<float>(0.01 + 0.99 * u(rng));
    m.metallic = static_cast<float>(i % 3 == 0 ? 0.0 : i % 3 == 1 ? 1.0 : u(rng));
    const glm::dvec3 ours = shadeBaseMaterial(n, l, v, k, m), spec = gltfReference(n, l, v, k, m.roughness, m.metallic);
    for (int c = 0; c < 3; ++c)
      ASSERT_NEAR(ours[c], spec[c], 1e-9 * (1 + spec[c])) << "sample " << i;  // double rounding
  }
}

TEST(BaseMaterial, IsReciprocal) {
  std::mt19937 rng(2);
  for (int i = 0; i < 20000; ++i) {
    const glm::dvec3 n = randomUnit(rng), l = randomAbove(rng, n), v = randomAbove(rng, n);
    Material m;
    m.roughness = 0.05f + 0.9f * float(i % 10) / 10;
    m.metallic = i % 2 ? 1.0f : 0.0f;
    const glm::dvec3 k(0.9, 0.5, 0.1);
    const glm::dvec3 f_lv = shadeBaseMaterial(n, l, v, k, m) / glm::dot(n, l);
    const glm::dvec3 f_vl = shadeBaseMaterial(n, v, l, k, m) / glm::dot(n, v);
    for (int c = 0; c < 3; ++c) ASSERT_NEAR(f_lv[c], f_vl[c], 1e-9 * (1 + f_lv[c])) << i;
  }
}

// White furnace for the specular lobe (F = 1): the directional albedo
//   E(v) = integral over l of D(h) V(l, v) (n.l) dl
// by importance sampling h from D(h) (n.h) (pdf of l: D (n.h) / (4 v.h)), each sample
// weighing 4 V (n.l) (v.h) / (n.h). Single-scattering GGX loses energy only: E <= 1,
// and E -> 1 for smooth surfaces.
TEST(BaseMaterial, SpecularLobeConservesEnergy) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0, 1);
  for (double alpha : {1e-4, 0.01, 0.09, 0.25, 0.5, 1.0}) {
    for (double view_deg : {0.0, 30.0, 60.0, 80.0, 89.0}) {
      const glm::dvec3 n(0, 0, 1), v(std::sin(view_deg * pi / 180), 0, std::cos(view_deg * pi / 180));
      constexpr int kSamples = 200000;
      double sum = 0, sum2 = 0;
      for (int i = 0; i < kSamples; ++i) {
        const double xi = u(rng), phi = 2 * pi * u(rng);
        const double tan2 = alpha * alpha * xi / (1 - xi), cos_h = 1 / std::sqrt(1 + tan2);
        const double sin_h = std::sqrt(std::max(0.0, 1 - cos_h * cos_h));
        const glm::dvec3 h(sin_h * std::cos(phi), sin_h * std::sin(phi), cos_h);
        const glm::dvec3 l = 2 * glm::dot(v, h) * h - v;
        double x = 0;
        if (l.z > 0 && glm::dot(v, h) > 0) x = 4 * ggxVisibility(l.z, v.z, alpha) * l.z * glm::dot(v, h) / cos_h;
        sum += x;
        sum2 += x * x;
      }
      const double mean = sum / kSamples, stderr_ = std::sqrt((sum2 / kSamples - mean * mean) / kSamples);
      EXPECT_LE(mean, 1 + 4 * stderr_ + 1e-6) << "alpha " << alpha << " view " << view_deg;
      // Smooth and not grazing: no loss. (At 89 degrees Smith's masking alone takes 10%
      // even at alpha 0.01: alpha tan(theta) = 0.57.)
      if (alpha <= 0.01 && view_deg <= 80) {
        EXPECT_GT(mean, 0.99) << "alpha " << alpha << " view " << view_deg;
      }
    }
  }
}

TEST(Ggx, DistributionIsNormalized) {
  // integral of D(h) (n.h) dh over the hemisphere = 1, by quadrature in cos(theta_h).
  for (double alpha : {0.05, 0.2, 0.6, 1.0}) {
    constexpr int kSteps = 200000;
    double sum = 0;
    for (int i = 0; i < kSteps; ++i) {
      const double c = (i + 0.5) / kSteps;  // cos(theta_h), dh = 2 pi d(cos)
      sum += ggxD(c, alpha) * c * 2 * pi / kSteps;
    }
    EXPECT_NEAR(sum, 1.0, 2e-3) << alpha;  // midpoint rule on the lobe's peak at cos = 1
  }
}

TEST(Ggx, AnisotropicFormReducesToTheIsotropicOne) {
  std::mt19937 rng(4);
  for (int i = 0; i < 5000; ++i) {
    const glm::dvec3 m = randomUnit(rng), l = randomAbove(rng, m), v = randomAbove(rng, m);
    const double alpha = 0.02 + 0.9 * (i % 50) / 50.0;
    const Frame f = frameAbout(m, randomUnit(rng));
    const AnisotropicGgx a{f.t, f.b, f.n, alpha * alpha * glm::dmat2(1.0)};
    const glm::dvec3 h = glm::normalize(l + v);
    ASSERT_NEAR(a.D(h), ggxD(glm::dot(m, h), alpha), 1e-9 * (1 + ggxD(glm::dot(m, h), alpha)));
    ASSERT_NEAR(a.visibility(l, v), ggxVisibility(glm::dot(m, l), glm::dot(m, v), alpha),
                1e-9 * (1 + a.visibility(l, v)));
  }
}

TEST(Ggx, AnisotropicDistributionIsNormalized) {
  // A stretched and rotated lobe: integral of D(h) (m.h) dh = 1 by quadrature over the
  // slope plane, where dh (m.h) = ds / (1 + |s|^2)^2 ... here done on a fine (theta, phi) grid.
  const Frame f = frameAbout(glm::dvec3(0, 0, 1), glm::dvec3(1, 1, 0));
  const glm::dmat2 r(std::cos(0.4), std::sin(0.4), -std::sin(0.4), std::cos(0.4));
  const AnisotropicGgx a{f.t, f.b, f.n, r * glm::dmat2(0.3, 0, 0, 0.02) * glm::transpose(r)};
  constexpr int kTheta = 4000, kPhi = 720;
  double sum = 0;
  for (int i = 0; i < kTheta; ++i) {
    const double theta = (i + 0.5) / kTheta * pi / 2;
    for (int j = 0; j < kPhi; ++j) {
      const double phi = (j + 0.5) / kPhi * 2 * pi;
      const glm::dvec3 h =
          f.toWorld({std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta)});
      sum += a.D(h) * std::cos(theta) * std::sin(theta) * (pi / 2 / kTheta) * (2 * pi / kPhi);
    }
  }
  EXPECT_NEAR(sum, 1.0, 2e-3);  // quadrature of a narrow (alpha_y^2 = 0.02) lobe
}

TEST(BaseMaterial, HandlesDegenerateDirections) {
  Material m;
  const glm::dvec3 n(0, 0, 1);
  // Light from below, grazing, opposite to the view: finite, non-negative, zero from below.
  EXPECT_EQ(shadeBaseMaterial(n, {0, 0, -1}, n, glm::dvec3(0.5), m), glm::dvec3(0.0));
  const glm::dvec3 grazing = shadeBaseMaterial(n, glm::normalize(glm::dvec3(1, 0, 1e-9)), n, glm::dvec3(0.5), m);
  const glm::dvec3 opposite = shadeBaseMaterial(n, glm::normalize(glm::dvec3(1, 0, 1e-3)),
                                                glm::normalize(glm::dvec3(-1, 0, -1e-3)), glm::dvec3(0.5), m);
  for (int c = 0; c < 3; ++c) {
    EXPECT_TRUE(std::isfinite(grazing[c]) && grazing[c] >= 0);
    EXPECT_TRUE(std::isfinite(opposite[c]) && opposite[c] >= 0);
  }
  m.roughness = 0.0f;  // below the range: clamped to 0.01, still finite
  const glm::dvec3 mirror = shadeBaseMaterial(n, n, n, glm::dvec3(0.5), m);
  EXPECT_TRUE(std::isfinite(mirror.x) && mirror.x > 0);
}

}  // namespace
}  // namespace aplod
