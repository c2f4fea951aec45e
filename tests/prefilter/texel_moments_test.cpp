#include "prefilter/texel_moments.h"

#include <random>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <glm/geometric.hpp>

namespace aplod {
namespace {

struct Sample {
  glm::dvec3 n, k;
  std::vector<double> horizon;
};

std::vector<Sample> randomSamples(int count, int azimuths, uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> g;
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<Sample> samples(count);
  for (Sample& s : samples) {
    s.n = glm::normalize(glm::dvec3(0.3 * g(rng), 0.3 * g(rng), 1));
    s.k = glm::dvec3(u(rng), u(rng), u(rng));
    for (int i = 0; i < azimuths; ++i) s.horizon.push_back(0.5 * u(rng) - 0.1);
  }
  return samples;
}

TEST(TexelMoments, AccumulationGivesTheMeans) {
  const auto samples = randomSamples(1000, 8, 1);
  MomentAccumulator acc(8);
  for (const Sample& s : samples) acc.addCovered(s.n, s.k, s.horizon.data());
  for (int i = 0; i < 250; ++i) acc.addUncovered();  // 80% coverage
  const TexelMoments t = acc.result();
  EXPECT_DOUBLE_EQ(t.coverage, 0.8);
  // Brute force in long double as the oracle.
  long double nz = 0, nxy = 0, kr_ny = 0, h3 = 0, h3sq = 0;
  for (const Sample& s : samples) {
    nz += s.n.z, nxy += s.n.x * s.n.y, kr_ny += s.k.r * s.n.y, h3 += s.horizon[3], h3sq += s.horizon[3] * s.horizon[3];
  }
  EXPECT_NEAR(t.n.z, double(nz / 1250), 1e-15);
  EXPECT_NEAR(t.nn.xy, double(nxy / 1250), 1e-15);
  EXPECT_NEAR(t.kn[0].y, double(kr_ny / 1250), 1e-15);
  EXPECT_NEAR(t.horizon[6], double(h3 / 1250), 1e-15);
  EXPECT_NEAR(t.horizon[7], double(h3sq / 1250), 1e-15);
  const Footprint f = normalizeMoments(t, MapSet{});
  EXPECT_NEAR(f.mean_normal.z, double(nz / 1000), 1e-14);
  EXPECT_NEAR(f.horizon[3].x, double(h3 / 1000), 1e-14);
}

// A MIP texel is the mean of its four children; with equal sample counts that is exactly
// the accumulation of all their samples at once.
TEST(TexelMoments, MipReductionEqualsAccumulatingAllSamples) {
  const auto samples = randomSamples(64, 4, 2);
  MomentAccumulator all(4),
      quarter[4] = {MomentAccumulator(4), MomentAccumulator(4), MomentAccumulator(4), MomentAccumulator(4)};
  for (size_t i = 0; i < samples.size(); ++i) {
    const bool covered = i % 5 != 0;  // holes in every child
    for (MomentAccumulator* a : {&all, &quarter[i % 4]}) {
      if (covered)
        a->addCovered(samples[i].n, samples[i].k, samples[i].horizon.data());
      else
        a->addUncovered();
    }
  }
  const TexelMoments mip =
      mipReduce(quarter[0].result(), quarter[1].result(), quarter[2].result(), quarter[3].result());
  const TexelMoments direct = all.result();
  EXPECT_NEAR(mip.coverage, direct.coverage, 1e-15);
  for (int a = 0; a < 3; ++a) EXPECT_NEAR(mip.n[a], direct.n[a], 1e-15);
  EXPECT_NEAR(mip.nn.yz, direct.nn.yz, 1e-15);
  EXPECT_NEAR(mip.kn[2].x, direct.kn[2].x, 1e-15);
  for (size_t i = 0; i < mip.horizon.size(); ++i) EXPECT_NEAR(mip.horizon[i], direct.horizon[i], 1e-15);
}

TEST(TexelMoments, ChannelsRoundTripInTheirNamedLayout) {
  const auto samples = randomSamples(10, 8, 3);
  MomentAccumulator acc(8);
  for (const Sample& s : samples) acc.addCovered(s.n, s.k, s.horizon.data());
  const TexelMoments t = acc.result();
  TexelMoments back(8);
  for (MapKind kind : kMapKinds) {
    const auto names = channelNames(kind, 8);
    ASSERT_EQ(static_cast<int>(names.size()), channelCount(kind, 8));
    EXPECT_EQ(names[0], "coverage");
    std::vector<float> channels(names.size());
    t.writeChannels(kind, channels.data());
    back.readChannels(kind, channels.data());
  }
  EXPECT_FLOAT_EQ(float(back.n.x), float(t.n.x));
  EXPECT_FLOAT_EQ(float(back.nn.xz), float(t.nn.xz));
  EXPECT_FLOAT_EQ(float(back.k.b), float(t.k.b));
  EXPECT_FLOAT_EQ(float(back.kn[1].z), float(t.kn[1].z));
  EXPECT_FLOAT_EQ(float(back.horizon[15]), float(t.horizon[15]));
  EXPECT_THAT(
      channelNames(MapKind::NormalMoments),
      ::testing::ElementsAre("coverage", "n.x", "n.y", "n.z", "nn.xx", "nn.yy", "nn.zz", "nn.xy", "nn.xz", "nn.yz"));
  EXPECT_EQ(channelNames(MapKind::Horizon, 2),
            (std::vector<std::string>{"coverage", "h0.mean", "h0.sq", "h1.mean", "h1.sq"}));
  EXPECT_EQ(channelNames(MapKind::ColorNormal)[4], "kn.g.x");
}

TEST(TexelMoments, MapNamesRoundTrip) {
  for (MapKind kind : kMapKinds) EXPECT_EQ(parseMapName(mapName(kind)), kind);
  EXPECT_FALSE(parseMapName("normals"));
}

TEST(TexelMoments, EmptyTexelsNormalizeToNothing) {
  MomentAccumulator acc(8);
  for (int i = 0; i < 16; ++i) acc.addUncovered();
  const Footprint f = normalizeMoments(acc.result(), MapSet{});
  EXPECT_EQ(f.coverage, 0);
  EXPECT_FALSE(f.maps.has(MapKind::NormalMoments));
  TexelMoments tiny(8);
  tiny.coverage = 1e-9;  // rounding residue left by filtering next to a chart border
  tiny.n = glm::dvec3(1e-9, 0, 0);
  EXPECT_EQ(normalizeMoments(tiny, MapSet{}).coverage, 0);
}

}  // namespace
}  // namespace aplod
