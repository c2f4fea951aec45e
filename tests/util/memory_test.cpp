// --max-memory's sizes: parsed as users write them, printed in the largest unit; the stage
// clock's times and peaks.
#include "util/memory.h"

#include <sys/resource.h>

#include <chrono>
#include <thread>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace aplod {
namespace {

using ::testing::HasSubstr;

TEST(Memory, ParsesSizesWithBinaryUnits) {
  EXPECT_EQ(parseMemorySize("300000000").value(), 300000000u);
  EXPECT_EQ(parseMemorySize("512M").value(), 512 * kMiB);
  EXPECT_EQ(parseMemorySize("512mb").value(), 512 * kMiB);
  EXPECT_EQ(parseMemorySize("8G").value(), 8 * kGiB);
  EXPECT_EQ(parseMemorySize("1.5GiB").value(), 3 * kGiB / 2);
  EXPECT_EQ(parseMemorySize("64k").value(), 65536u);
  EXPECT_EQ(parseMemorySize("2T").value(), 2048 * kGiB);
  EXPECT_EQ(parseMemorySize("none").value(), 0u);  // no limit
}

TEST(Memory, PercentIsOfTheAvailableMemory) {
  const uint64_t available = availableMemory();
  if (available == 0) GTEST_SKIP() << "this system does not say how much memory it has";
  // Exact up to the double product's rounding to whole bytes.
  EXPECT_NEAR(double(parseMemorySize("50%").value()), 0.5 * double(available), 1.0);
  EXPECT_NEAR(double(defaultMaxMemory()), kDefaultMemoryPercent / 100.0 * double(available), 1.0);
  EXPECT_NEAR(double(parseMemorySize("100%").value()), double(available), 1.0);
}

TEST(Memory, RefusesWhatIsNotASize) {
  for (const char* bad : {"", "G", "abc", "-5G", "0", "0.1", "12Q", "150%", "1e30G", "nan"}) {
    auto r = parseMemorySize(bad);
    EXPECT_FALSE(r) << bad;
    if (!r) {
      EXPECT_THAT(r.error().message, HasSubstr("'" + std::string(bad) + "'")) << bad;
    }
  }
  EXPECT_THAT(parseMemorySize("12Q").error().message, HasSubstr("unknown unit 'Q'"));
}

TEST(Memory, WritesSizesInTheLargestUnit) {
  EXPECT_EQ(memoryText(12), "12 bytes");
  EXPECT_EQ(memoryText(900 * 1024), "900 KiB");
  EXPECT_EQ(memoryText(512 * kMiB), "512 MiB");
  EXPECT_EQ(memoryText(1481 * kMiB), "1.45 GiB");
  EXPECT_THAT(memoryLimitText(defaultMaxMemory()), HasSubstr("(the default: 75% of "));
  EXPECT_EQ(memoryLimitText(defaultMaxMemory() + 1), "--max-memory " + memoryText(defaultMaxMemory() + 1));
}

// Each stage's peak: a stage that touches 256 MiB has a peak of at least that; the stage
// after it, which touches 16 MiB once the big block is gone, a peak well under it (the
// sampled resident set); the process's own peak, which getrusage reports, stays the big
// stage's; times add up to the sleeps.
TEST(Memory, StageClockMeasuresEachStagesPeak) {
  constexpr size_t kBig = 256 * kMiB, kSmall = 16 * kMiB;
  StageClock clock;
  {
    std::vector<char> big(kBig, 1);  // touched: resident
    std::this_thread::sleep_for(std::chrono::milliseconds(30));
    EXPECT_EQ(big[kBig / 2], 1);
  }
  clock.lap("big");
  {
    std::vector<char> small(kSmall, 1);
    std::this_thread::sleep_for(std::chrono::milliseconds(30));  // several samples
    EXPECT_EQ(small[kSmall / 2], 1);
  }
  clock.lap("small");
  ASSERT_EQ(clock.stages().size(), 2u);
  const StageClock::Stage &big = clock.stages()[0], &small = clock.stages()[1];
  EXPECT_EQ(big.name, "big");
  EXPECT_GE(big.peak_bytes, kBig);
  EXPECT_LT(small.peak_bytes + kBig / 2, big.peak_bytes) << "the small stage's own peak, not the process's";
  EXPECT_GE(small.peak_bytes, kSmall);
  EXPECT_GE(big.seconds, 0.03);
  EXPECT_GE(small.seconds, 0.03);
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  EXPECT_GE(uint64_t(usage.ru_maxrss) * 1024, kBig) << "the process's peak is never reset";
  EXPECT_EQ(stagesCsv(clock.stages()).substr(0, 25), "stage,seconds,peak_bytes\n");
}

}  // namespace
}  // namespace aplod
