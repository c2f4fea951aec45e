// --max-memory's sizes and the memory model's closed forms. The model's coefficients are
// checked against measured peaks in tests/cli (Cli.MemoryEstimateBoundsTheMeasuredPeak).
#include "lod/memory_budget.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace aplod {
namespace {

using ::testing::HasSubstr;

TEST(MemoryBudget, ParsesSizesWithBinaryUnits) {
  EXPECT_EQ(parseMemorySize("300000000").value(), 300000000u);
  EXPECT_EQ(parseMemorySize("512M").value(), 512 * kMiB);
  EXPECT_EQ(parseMemorySize("512mb").value(), 512 * kMiB);
  EXPECT_EQ(parseMemorySize("8G").value(), 8 * kGiB);
  EXPECT_EQ(parseMemorySize("1.5GiB").value(), 3 * kGiB / 2);
  EXPECT_EQ(parseMemorySize("64k").value(), 65536u);
  EXPECT_EQ(parseMemorySize("2T").value(), 2048 * kGiB);
  EXPECT_EQ(parseMemorySize("none").value(), 0u);  // no limit
}

TEST(MemoryBudget, PercentIsOfTheAvailableMemory) {
  const uint64_t available = availableMemory();
  if (available == 0) GTEST_SKIP() << "this system does not say how much memory it has";
  // Exact up to the double product's rounding to whole bytes.
  EXPECT_NEAR(double(parseMemorySize("50%").value()), 0.5 * double(available), 1.0);
  EXPECT_NEAR(double(defaultMaxMemory()), kDefaultMemoryPercent / 100.0 * double(available), 1.0);
  EXPECT_NEAR(double(parseMemorySize("100%").value()), double(available), 1.0);
}

TEST(MemoryBudget, RefusesWhatIsNotASize) {
  for (const char* bad : {"", "G", "abc", "-5G", "0", "0.1", "12Q", "150%", "1e30G", "nan"}) {
    auto r = parseMemorySize(bad);
    EXPECT_FALSE(r) << bad;
    if (!r) {
      EXPECT_THAT(r.error().message, HasSubstr("'" + std::string(bad) + "'")) << bad;
    }
  }
  EXPECT_THAT(parseMemorySize("12Q").error().message, HasSubstr("unknown unit 'Q'"));
}

TEST(MemoryBudget, WritesSizesInTheLargestUnit) {
  EXPECT_EQ(memoryText(12), "12 bytes");
  EXPECT_EQ(memoryText(900 * 1024), "900 KiB");
  EXPECT_EQ(memoryText(512 * kMiB), "512 MiB");
  EXPECT_EQ(memoryText(1481 * kMiB), "1.45 GiB");
  EXPECT_THAT(memoryLimitText(defaultMaxMemory()), HasSubstr("(the default: 75% of "));
  EXPECT_EQ(memoryLimitText(defaultMaxMemory() + 1), "--max-memory " + memoryText(defaultMaxMemory() + 1));
}

// Every kept map's level 0 in floats, plus the MIP levels (a third) of the largest.
TEST(MemoryBudget, MapMemoryIsLevelZeroOfEveryMapAndTheLargestMipChain) {
  EXPECT_EQ(estimateMapMemory(256, 128, {10, 4, 10, 17}), 4u * 256 * 128 * (41 * 3 + 17) / 3);
  EXPECT_EQ(estimateMapMemory(1024, 1024, {10, 0, 0, 0}), 4u * 1024 * 1024 * 40 / 3);
  EXPECT_EQ(estimateMapMemory(1024, 1024, {0, 0, 0, 0}), 0u);
  EXPECT_EQ(estimateMapMemory(16384, 16384, {10, 4, 10, 65}), 4ull * 16384 * 16384 * (89 * 3 + 65) / 3);  // no overflow
}

// The mesh-proportional terms: per triangle, per Hausdorff sample, the texture, the UVs.
TEST(MemoryBudget, MeshMemoryGrowsWithWhatTheMeshHolds) {
  using namespace memory_model;
  Mesh m;
  m.positions.resize(500);
  m.triangles.resize(1000);
  EXPECT_EQ(estimateHeldMemory(m), kBaseBytes + 1000 * kBytesPerTriangle);
  EXPECT_EQ(estimateMeshMemory(m, 1000), estimateHeldMemory(m) + 1000 * kBytesPerHausdorffSample);
  auto texture = std::make_shared<Texture>();
  texture->texels.resize(2048 * 2048);
  m.texture = texture;
  EXPECT_EQ(estimateHeldMemory(m), kBaseBytes + 1000 * kBytesPerTriangle + 2048 * 2048 * sizeof(glm::vec3));
  m.texture.reset();
  m.corner_uvs.resize(3000);
  EXPECT_EQ(estimateHeldMemory(m), kBaseBytes + 1000 * kBytesPerTriangle + 3000 * sizeof(glm::vec2));
  EXPECT_EQ(estimateLoadMemory(100 * kMiB), kBaseBytes + 200 * kMiB);
}

}  // namespace
}  // namespace aplod
