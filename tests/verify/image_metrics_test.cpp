#include "verify/image_metrics.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

namespace aplod {
namespace {

Image constant(int w, int h, float value, float coverage = 1.0f) {
  Image img(w, h);
  for (size_t i = 0; i < img.pixelCount(); ++i) img.rgb[i] = glm::vec3(value), img.coverage[i] = coverage;
  return img;
}

TEST(ImageMetrics, IdenticalImagesHaveNoError) {
  const Image a = constant(8, 4, 0.3f);
  const ImageMetrics m = compareImages(a, a);
  EXPECT_EQ(m.interior_pixels, 32u);
  EXPECT_EQ(m.silhouette_pixels, 0u);
  EXPECT_EQ(m.rel_rmse_interior, 0.0);
  EXPECT_EQ(m.max_abs, 0.0);
  EXPECT_EQ(m.bias, 0.0);
}

TEST(ImageMetrics, ConstantOffsetClosedForm) {
  // test = reference + 0.1 everywhere: RMSE 0.1, relative 0.1 / 0.5, bias +0.1.
  const ImageMetrics m = compareImages(constant(16, 16, 0.5f), constant(16, 16, 0.6f));
  EXPECT_NEAR(m.rel_rmse_interior, 0.2, 1e-6);  // float pixels
  EXPECT_NEAR(m.bias, 0.1, 1e-6);
  EXPECT_NEAR(m.max_abs, 0.1, 1e-6);
  EXPECT_NEAR(m.mean_reference, 0.5, 1e-7);
}

// Three pixels: both full (interior), reference full / test half (silhouette), neither.
TEST(ImageMetrics, PixelsAreSortedByCoverage) {
  Image ref(3, 1), test(3, 1);
  ref.coverage = {1, 1, 0};
  test.coverage = {1, 0.5f, 0};
  ref.rgb = {glm::vec3(1), glm::vec3(1), glm::vec3(0)};
  test.rgb = {glm::vec3(1), glm::vec3(0.5f), glm::vec3(0)};
  const ImageMetrics m = compareImages(ref, test);
  EXPECT_EQ(m.interior_pixels, 1u);
  EXPECT_EQ(m.silhouette_pixels, 1u);
  EXPECT_EQ(m.rel_rmse_interior, 0.0);
  EXPECT_NEAR(m.rel_rmse_silhouette, 0.5, 1e-7);  // error 0.5 on a reference of 1
  EXPECT_NEAR(m.max_abs, 0.5, 1e-7);
}

TEST(ImageMetrics, EmptyOrBlackImagesGiveZerosNotNaN) {
  const ImageMetrics none = compareImages(constant(4, 4, 0, 0), constant(4, 4, 0, 0));
  EXPECT_EQ(none.interior_pixels + none.silhouette_pixels, 0u);
  const ImageMetrics black = compareImages(constant(4, 4, 0), constant(4, 4, 0.1f));
  EXPECT_EQ(black.rel_rmse_interior, 0.0);  // undefined relative error is reported as 0
  EXPECT_FALSE(std::isnan(black.bias));
  EXPECT_NEAR(black.max_abs, 0.1, 1e-7);
}

// Two halves of a Monte Carlo render: mean mu, independent Gaussian noise of sigma per
// value. The floor must come out as sigma / mu.
TEST(ImageMetrics, NoiseFloorOfIndependentHalves) {
  const float mu = 0.4f, sigma = 0.02f;
  Image a = constant(256, 256, mu), b = constant(256, 256, mu);
  std::mt19937 rng(11);
  std::normal_distribution<float> noise(0.0f, sigma);
  for (size_t i = 0; i < a.pixelCount(); ++i)
    for (int c = 0; c < 3; ++c) a.rgb[i][c] += noise(rng), b.rgb[i][c] += noise(rng);
  // 196k values: the RMSE estimate's relative standard deviation is about 1/sqrt(2 n) = 0.16%.
  EXPECT_NEAR(noiseFloor(a, b), sigma / mu, 0.01 * sigma / mu);
}

}  // namespace
}  // namespace aplod
