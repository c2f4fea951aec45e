#include "prefilter/storage.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>
#include <glm/geometric.hpp>
#include <glm/gtc/packing.hpp>

namespace aplod {
namespace {

// The moments of `count` unit normals spread about `axis` (slopes of standard deviation
// `spread`), a fraction `coverage` of the texel covered; the covariance in double beside.
struct Texel {
  std::vector<float> linear = std::vector<float>(10);
  glm::dmat3 sigma{0.0};  // E[n n^T] - E[n] E[n]^T, from the samples in double
};

Texel sampleTexel(std::mt19937& rng, glm::dvec3 axis, double spread, double coverage) {
  std::normal_distribution<double> slope(0, spread);
  const glm::dvec3 t =
      glm::normalize(glm::cross(axis, std::abs(axis.x) < 0.9 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0)));
  const glm::dvec3 b = glm::cross(axis, t);
  constexpr int kCount = 64;
  TexelMoments m(8);
  glm::dvec3 mean(0.0);
  glm::dmat3 second(0.0);
  for (int i = 0; i < kCount; ++i) {
    const glm::dvec3 n = glm::normalize(axis + slope(rng) * t + slope(rng) * b);
    mean += n / double(kCount);
    second += glm::outerProduct(n, n) / double(kCount);
  }
  m.coverage = coverage;
  m.n = coverage * mean;
  m.nn = {coverage * second[0][0], coverage * second[1][1], coverage * second[2][2],
          coverage * second[1][0], coverage * second[2][0], coverage * second[2][1]};
  Texel out;
  m.writeChannels(MapKind::NormalMoments, out.linear.data());
  out.sigma = second - glm::outerProduct(mean, mean);
  return out;
}

// The covariance a reader gets from decoded linear channels, in double.
glm::dmat3 decodedSigma(const std::vector<float>& linear) {
  TexelMoments m(8);
  m.readChannels(MapKind::NormalMoments, linear.data());
  const glm::dvec3 mean = m.n / m.coverage;
  return m.nn.matrix() / m.coverage - glm::outerProduct(mean, mean);
}

double largest(const glm::dmat3& a) {
  double x = 0;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) x = std::max(x, std::abs(a[i][j]));
  return x;
}

// Stored as prefilter/storage.h says (storedPrecision: all half) and
// decoded, a texel's covariance comes back to its own size times half's rounding, whatever
// the direction of its mean normal; stored as E[n n^T] in half, it comes back to the
// rounding of E[n n^T]'s O(1) entries: on a near-mirror texel (slopes of 0.01) tilted off
// the axes, many times the covariance itself. The oracle is the samples' covariance in
// double. Coverage below 1 (premultiplied channels) and a texel nothing covers included.
TEST(Storage, TheCovarianceSurvivesRoundingTheStoredForm) {
  std::mt19937 rng(7);
  const std::vector<Precision> precision = storedPrecision(MapKind::NormalMoments);
  const auto toHalf = [](float x) { return glm::unpackHalf1x16(glm::packHalf1x16(x)); };
  for (const glm::dvec3 axis : {glm::dvec3(0, 0, 1), glm::normalize(glm::dvec3(1, 2, 2)), glm::dvec3(1, 0, 0),
                                glm::normalize(glm::dvec3(-0.3, 0.9, -0.2))})
    for (double spread : {0.01, 0.1, 0.5})
      for (double coverage : {1.0, 0.3}) {
        SCOPED_TRACE(testing::Message() << "axis " << axis.x << "," << axis.y << "," << axis.z << " spread " << spread
                                        << " coverage " << coverage);
        const Texel texel = sampleTexel(rng, axis, spread, coverage);
        std::vector<float> stored(10), linear(10);
        encodeNormalMoments(texel.linear.data(), stored.data());
        for (size_t c = 0; c < 10; ++c) stored[c] = quantize(precision[c], stored[c]);
        decodeNormalMoments(stored.data(), linear.data());
        const double size = largest(texel.sigma);
        // Half's relative rounding 2^-11 of Sigma's entries, and float's of the decoded
        // E[n n^T] (2^-24 of O(1) entries) cancelling in the reader's subtraction.
        EXPECT_LE(largest(decodedSigma(linear) - texel.sigma), 2e-3 * size + 4e-7);
        // The mean normal: half's rounding, relative.
        for (int a = 0; a < 3; ++a) EXPECT_NEAR(linear[1 + a], texel.linear[1 + a], 1e-3 * coverage);
        EXPECT_NEAR(linear[0], coverage, 1e-3 * coverage);
        if (spread == 0.01 && axis.x != 0 && axis.y != 0) {
          std::vector<float> raw = texel.linear;
          for (float& x : raw) x = toHalf(x);
          EXPECT_GT(largest(decodedSigma(raw) - texel.sigma), 0.5 * size) << "E[n n^T] in half loses the covariance";
        }
      }
  // Nothing covered: zeros both ways.
  std::vector<float> zero(10, 0.0f), stored(10, 1.0f), linear(10, 1.0f);
  encodeNormalMoments(zero.data(), stored.data());
  decodeNormalMoments(stored.data(), linear.data());
  for (int c = 0; c < 10; ++c) EXPECT_EQ(linear[c], 0.0f);
}

TEST(Storage, NamesAndPrecisionPerChannel) {
  EXPECT_EQ(
      storedChannelNames(MapKind::NormalMoments),
      (std::vector<std::string>{"coverage", "n.x", "n.y", "n.z", "s.tt", "s.bb", "s.dd", "s.tb", "s.td", "s.bd"}));
  EXPECT_TRUE(isStoredNormalMoments(storedChannelNames(MapKind::NormalMoments)));
  EXPECT_FALSE(isStoredNormalMoments(channelNames(MapKind::NormalMoments)));  // the older form reads as it is
  EXPECT_EQ(storedChannelNames(MapKind::Horizon, 4), channelNames(MapKind::Horizon, 4));
  EXPECT_EQ(storedBytesPerTexel(MapKind::NormalMoments), 10 * 2);
  EXPECT_EQ(storedBytesPerTexel(MapKind::Material), 3 * 4 + 5 * 2);
  EXPECT_EQ(storedBytesPerTexel(MapKind::Horizon, 8), 17 * 2);
  EXPECT_EQ(storedBytesPerTexel(MapKind::Color), 2 + 3);
  for (MapKind kind : kMapKinds) EXPECT_EQ(storedPrecision(kind).front(), Precision::Half) << "coverage";
  for (Precision p : {Precision::Unorm8, Precision::Snorm8, Precision::Half, Precision::Float})
    EXPECT_EQ(parsePrecision(precisionName(p)), p);
  EXPECT_EQ(parsePrecision("uint8"), std::nullopt);
}

// The 8-bit channels as the file's half channels hold them: every step k / 255 (k / 127)
// comes back exactly as k by round(255 x) (round(127 x)), what a GPU loader does; values
// between steps go to the nearest, and values outside the range to its ends.
TEST(Storage, EightBitStepsSurviveHalf) {
  for (int k = 0; k <= 255; ++k) {
    const float x = quantize(Precision::Unorm8, static_cast<float>(k) / 255.0f);
    EXPECT_EQ(std::lround(255.0f * x), k);
    EXPECT_NEAR(x, k / 255.0, 2.5e-4);  // half's rounding near 1: 2^-12
    EXPECT_EQ(quantize(Precision::Unorm8, x), x) << "a stored value is stored as it is";
  }
  for (int k = -127; k <= 127; ++k) {
    const float x = quantize(Precision::Snorm8, static_cast<float>(k) / 127.0f);
    EXPECT_EQ(std::lround(127.0f * x), k);
    EXPECT_EQ(quantize(Precision::Snorm8, x), x);
  }
  EXPECT_EQ(std::lround(255 * quantize(Precision::Unorm8, 0.5f / 255 + 1e-4f)), 1);
  EXPECT_EQ(std::lround(255 * quantize(Precision::Unorm8, 0.5f / 255 - 1e-4f)), 0);
  EXPECT_EQ(quantize(Precision::Unorm8, 1.7f), 1.0f);
  EXPECT_EQ(quantize(Precision::Unorm8, -0.2f), 0.0f);
  EXPECT_EQ(quantize(Precision::Snorm8, -3.0f), -1.0f);
  EXPECT_EQ(quantize(Precision::Float, 0.1234567f), 0.1234567f);
}

}  // namespace
}  // namespace aplod
