#include "prefilter/horizon.h"

#include <cmath>
#include <numbers>
#include <random>

#include <gtest/gtest.h>

#include "prefilter/gaussian.h"

namespace aplod {
namespace {

using std::numbers::pi;

const Frame kCoarse{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};

glm::dvec3 direction(double elevation, double azimuth) {
  return {std::cos(elevation) * std::cos(azimuth), std::cos(elevation) * std::sin(azimuth), std::sin(elevation)};
}

TEST(ClampedGaussian, MatchesQuadrature) {
  for (double mean : {-2.0, -0.3, 0.0, 0.4, 1.5})
    for (double sigma : {1e-3, 0.1, 0.5, 2.0}) {
      // E[max(X, 0)] by the midpoint rule over +-12 sigma.
      constexpr int kSteps = 200000;
      const double lo = mean - 12 * sigma, step = 24 * sigma / kSteps;
      double sum = 0;
      for (int i = 0; i < kSteps; ++i) {
        const double x = lo + (i + 0.5) * step;
        sum += std::max(x, 0.0) * normalPdf((x - mean) / sigma) / sigma * step;
      }
      EXPECT_NEAR(clampedGaussianMean(mean, sigma), sum, 1e-7 * (1 + sum)) << mean << " " << sigma;  // quadrature error
    }
  EXPECT_EQ(clampedGaussianMean(0.3, 0.0), 0.3);
  EXPECT_EQ(clampedGaussianMean(-0.3, 0.0), 0.0);
}

// Seeded Monte Carlo: horizons drawn from the Gaussian the moments describe; the visible
// fraction is the share below the direction's elevation.
TEST(Horizon, VisibleFractionMatchesMonteCarlo) {
  const double mean = 0.3, sigma = 0.15;
  std::vector<glm::dvec2> moments(8, glm::dvec2(mean, mean * mean + sigma * sigma));
  std::mt19937 rng(5);
  std::normal_distribution<double> theta(mean, sigma);
  for (double elevation : {0.0, 0.2, 0.3, 0.45, 0.7}) {
    int visible = 0;
    constexpr int kSamples = 200000;
    for (int i = 0; i < kSamples; ++i) visible += theta(rng) < elevation;
    // 3 sigma of a binomial proportion of 2e5 draws: <= 0.0034.
    EXPECT_NEAR(visibleFraction(moments, kCoarse, direction(elevation, 1.0)), double(visible) / kSamples, 0.0034)
        << elevation;
  }
}

TEST(Horizon, MomentsInterpolateBetweenAzimuths) {
  // Azimuth 0 has its horizon at 0.1, azimuth 1 (of 4, pi/2) at 0.5; halfway between the
  // moments are averaged: the mean is 0.3 and the two-point mixture has sigma 0.2.
  std::vector<glm::dvec2> moments = {{0.1, 0.01}, {0.5, 0.25}, {0.1, 0.01}, {0.1, 0.01}};
  const glm::dvec2 g = horizonGaussian(moments, pi / 4);
  EXPECT_NEAR(g.x, 0.3, 1e-12);
  EXPECT_NEAR(g.y, 0.2, 1e-12);
  EXPECT_NEAR(horizonGaussian(moments, 2 * pi - 1e-12).x, 0.1, 1e-9);  // wraps around
  EXPECT_NEAR(horizonGaussian(moments, pi / 2).x, 0.5, 1e-12);
}

TEST(Horizon, StepWhenTheSpreadVanishes) {
  std::vector<glm::dvec2> moments(8, glm::dvec2(0.4, 0.16));
  EXPECT_EQ(visibleFraction(moments, kCoarse, direction(0.5, 2.0)), 1.0);
  EXPECT_EQ(visibleFraction(moments, kCoarse, direction(0.3, 2.0)), 0.0);
  // Rounding may leave E[theta^2] a little below E[theta]^2: still a step, not a NaN.
  std::vector<glm::dvec2> rounded(8, glm::dvec2(0.4, 0.16 - 1e-17));
  EXPECT_EQ(visibleFraction(rounded, kCoarse, direction(0.5, 2.0)), 1.0);
}

TEST(Horizon, BidirectionalVisibilityProperties) {
  std::mt19937 rng(6);
  std::uniform_real_distribution<double> u(0, 1);
  for (int i = 0; i < 100000; ++i) {
    const double vl = u(rng), vv = u(rng), lv = 2 * u(rng) - 1;
    const double both = bidirectionalVisibility(vl, vv, lv);
    ASSERT_GE(both, 0);
    ASSERT_LE(both, 1);
    ASSERT_NEAR(bidirectionalVisibility(vl, vl, 1.0), 1.0, 1e-12);  // hotspot: V(l, l) = 1
    ASSERT_NEAR(bidirectionalVisibility(1.0, vv, lv), 1.0, 1e-12);  // fully lit
    ASSERT_NEAR(bidirectionalVisibility(vl, 1.0, lv), vl, 1e-12);   // fully visible: V_A(l)
  }
  // Nothing visible: finite, and the limit a = (1 + l.v) / 2 for a partly lit footprint.
  EXPECT_NEAR(bidirectionalVisibility(0.5, 0.0, 0.0), 0.5, 1e-9);
  EXPECT_EQ(bidirectionalVisibility(0.0, 0.0, -1.0), 0.0);
}

TEST(Horizon, ElevationAndAzimuthInTheCoarseFrame) {
  const Frame tilted{{0, 1, 0}, {0, 0, 1}, {1, 0, 0}};  // g = +x
  const glm::dvec2 ea = elevationAzimuth(tilted, glm::normalize(glm::dvec3(1, 0, 1)));
  EXPECT_NEAR(ea.x, pi / 4, 1e-12);
  EXPECT_NEAR(ea.y, pi / 2, 1e-12);  // along b
}

}  // namespace
}  // namespace aplod
