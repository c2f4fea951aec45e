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

// The exposure is 1 / the 99th percentile of the largest channel over covered pixels: of
// values 1/1000 .. 1000/1000, the 991st (index 990); uncovered pixels do not count.
TEST(ToneMapping, ExposureFromTheReferencesNinetyNinthPercentile) {
  Image ref(1000, 2);
  for (int i = 0; i < 1000; ++i) {
    ref.rgb[i] = glm::vec3(0.0f, float(i + 1) / 1000, 0.0f), ref.coverage[i] = 1;
    ref.rgb[1000 + i] = glm::vec3(50.0f), ref.coverage[1000 + i] = 0;  // outside the object
  }
  EXPECT_NEAR(referenceExposure(ref), 1000.0 / 991, 1e-6);
  EXPECT_EQ(referenceExposure(Image(4, 4)), 1.0);  // nothing covered
}

// Closed form: a reference of 0.5 at exposure 2 displays as 1, a test of 0.25 as
// sRGB(0.5) = 0.7354; and a 100x brighter rim in the test counts as a white pixel, where
// the linear error would be dominated by it.
TEST(ToneMapping, ErrorOfDisplayedValues) {
  const Image ref = constant(10, 10, 0.5f), test = constant(10, 10, 0.25f);
  EXPECT_NEAR(toneMappedRmse(ref, test, 2.0), 1.0 - 0.735357, 1e-5);  // float sRGB
  EXPECT_EQ(toneMappedRmse(ref, ref, 2.0), 0.0);
  Image rim = ref;
  rim.rgb[0] = glm::vec3(50.0f);
  EXPECT_NEAR(toneMappedRmse(ref, rim, 1.0), std::sqrt((1 - 0.735357) * (1 - 0.735357) / 100) / 0.735357, 1e-5);
  EXPECT_GT(compareImages(ref, rim).rel_rmse_interior, 9.0);
}

// n x n blocks averaged, colours weighted by coverage, coverage the block's mean.
TEST(Downsample, AveragesBlocksWeightedByCoverage) {
  Image img(4, 2);
  for (int x = 0; x < 4; ++x)
    for (int y = 0; y < 2; ++y) img.rgb[y * 4 + x] = glm::vec3(float(x)), img.coverage[y * 4 + x] = 1;
  img.coverage[3] = 0, img.rgb[3] = glm::vec3(100.0f);  // an uncovered pixel's colour does not count
  const Image d = downsample(img, 2);
  ASSERT_EQ(d.width, 2);
  ASSERT_EQ(d.height, 1);
  EXPECT_FLOAT_EQ(d.rgb[0].x, 0.5f);
  EXPECT_FLOAT_EQ(d.coverage[0], 1.0f);
  EXPECT_FLOAT_EQ(d.rgb[1].x, (2 + 2 + 3) / 3.0f);
  EXPECT_FLOAT_EQ(d.coverage[1], 0.75f);
}

}  // namespace
}  // namespace aplod
