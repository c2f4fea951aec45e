#include "asset/map_file.h"

#include <cmath>
#include <fstream>
#include <limits>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "tests/test_support.h"

namespace aplod {
namespace {

using ::testing::HasSubstr;

MapLevel ramp(int w, int h, int channels) {
  MapLevel m{w, h, channels, {}};
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < channels; ++c) m.texels.push_back(static_cast<float>(x + 10 * y + 100 * c));
  return m;
}

TEST(MapFile, ReductionIsTheMeanOfTheFourTexelsAbove) {
  const MapLevel m = ramp(4, 2, 2);
  const MapLevel r = reduceLevel(m);
  ASSERT_EQ(r.width, 2);
  ASSERT_EQ(r.height, 1);
  for (int x = 0; x < 2; ++x)
    for (int c = 0; c < 2; ++c) {
      double mean = 0;
      for (int dy = 0; dy < 2; ++dy)
        for (int dx = 0; dx < 2; ++dx) mean += m.texel(2 * x + dx, dy)[c] / 4.0;
      EXPECT_EQ(r.texel(x, 0)[c], static_cast<float>(mean));
    }
  // One row left: pairs.
  const MapLevel last = reduceLevel(reduceLevel(r));
  EXPECT_EQ(last.width, 1);
  EXPECT_EQ(last.height, 1);
}

TEST(MapFile, ChainGoesDownToOneTexelAndKeepsTheMean) {
  const std::vector<MapLevel> levels = mipChain(ramp(64, 32, 3));
  ASSERT_EQ(levels.size(), 7u);  // 64x32, 32x16, ..., 2x1, 1x1
  EXPECT_EQ(levels[5].width, 2);
  EXPECT_EQ(levels[5].height, 1);
  EXPECT_EQ(levels[6].width, 1);
  // Every level's mean is level 0's: the ramp's mean, 31.5 + 10 * 15.5 + 100 c.
  for (const MapLevel& l : levels)
    for (int c = 0; c < 3; ++c) {
      double mean = 0;
      for (int y = 0; y < l.height; ++y)
        for (int x = 0; x < l.width; ++x) mean += l.texel(x, y)[c];
      EXPECT_NEAR(mean / (l.width * l.height), 31.5 + 155 + 100 * c, 1e-3) << l.width;
    }
}

// Odd sides (atlases are multiples of 4, so their third level on may be odd): a coarse
// texel is the area average of the texels above over the part of the atlas it covers.
// 3 x 5 reduces to 1 x 2: across, the mean of 0, 1, 2; down, texels 0, 1 and half of 2 for
// the first row ((0 + 1 + 0.5 * 2) / 2.5 = 0.8), the other half of 2, 3 and 4 for the
// second ((1 + 3 + 4) / 2.5 = 3.2).
TEST(MapFile, OddSidesReduceByAreaAverages) {
  const MapLevel r = reduceLevel(ramp(3, 5, 1));
  ASSERT_EQ(r.width, 1);
  ASSERT_EQ(r.height, 2);
  EXPECT_NEAR(r.texel(0, 0)[0], 1 + 10 * 0.8, 1e-5);  // float texels
  EXPECT_NEAR(r.texel(0, 1)[0], 1 + 10 * 3.2, 1e-5);
  // Down a whole chain with odd sides, every level's mean is level 0's.
  const std::vector<MapLevel> levels = mipChain(ramp(12, 20, 2));
  ASSERT_EQ(levels.size(), 5u);  // 12x20, 6x10, 3x5, 1x2, 1x1
  for (const MapLevel& l : levels)
    for (int c = 0; c < 2; ++c) {
      double mean = 0;
      for (int y = 0; y < l.height; ++y)
        for (int x = 0; x < l.width; ++x) mean += l.texel(x, y)[c];
      EXPECT_NEAR(mean / (l.width * l.height), 5.5 + 95 + 100 * c, 1e-4) << l.width << "x" << l.height;
    }
}

TEST(MapFile, WritesTiledMipMappedExrThatReadsBack) {
  test::TempDir dir;
  const std::vector<MapLevel> levels = mipChain(ramp(128, 64, 4));
  // Not in name order: OpenEXR sorts the channels, the reader puts them back.
  const std::vector<std::string> names = {"coverage", "k.r", "k.g", "k.b"};
  // Every channel float, every one half, and a mix (per channel, as the normal moments are).
  const std::vector<std::pair<const char*, std::vector<bool>>> precisions = {
      {"float.exr", {false, false, false, false}},
      {"half.exr", {true, true, true, true}},
      {"mixed.exr", {true, false, true, false}}};
  for (const auto& [name, halves] : precisions) {
    const std::string path = dir.file(name);
    ASSERT_TRUE(writeMapFile(path, levels, names, halves));
    auto file = readMapFile(path, names);
    ASSERT_TRUE(file) << file.error().message;
    EXPECT_EQ(file.value().channels, names);
    EXPECT_EQ(file.value().half, halves) << name;
    ASSERT_EQ(file.value().levels.size(), levels.size());
    for (size_t l = 0; l < levels.size(); ++l) {
      ASSERT_EQ(file.value().levels[l].width, levels[l].width);
      ASSERT_EQ(file.value().levels[l].height, levels[l].height);
      for (size_t i = 0; i < levels[l].texels.size(); ++i) {
        const float expected = levels[l].texels[i];
        // Half keeps 11 significant bits: relative rounding 2^-11.
        if (halves[i % names.size()])
          ASSERT_NEAR(file.value().levels[l].texels[i], expected, std::abs(expected) * 0x1p-11f) << l << " " << i;
        else
          ASSERT_EQ(file.value().levels[l].texels[i], expected) << l << " " << i;
      }
    }
  }
  auto other = readMapFile(dir.file("float.exr"), {"coverage", "k.r", "k.g", "k.x"});
  ASSERT_FALSE(other);
  EXPECT_THAT(other.error().message, HasSubstr("has no channel \"k.x\""));
  // Nothing but the three files: no temporaries left.
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir.path()), {}), 3);
}

// A non-finite texel can only come from a bug (the bake's inputs are finite): it is an
// invariant, checked before anything is written.
TEST(MapFileDeathTest, NonFiniteTexelIsAnInvariantNeverWritten) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");  // OpenImageIO keeps threads
  test::TempDir dir;
  MapLevel m = ramp(8, 8, 1);
  m.texels[5] = std::numeric_limits<float>::quiet_NaN();
  EXPECT_DEATH((void)writeMapFile(dir.file("nan.exr"), mipChain(m), {"coverage"}, false),
               "CHECK failed: std::isfinite\\(v\\)");
  EXPECT_DEATH((void)writeMapFile(dir.file("names.exr"), mipChain(ramp(8, 8, 2)), {"coverage"}, false),
               "CHECK failed: .*names.size.* == levels.front\\(\\).channels \\(1 vs 2\\)");
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir.path()), {}), 0) << "nothing written";
}

TEST(MapFile, NamesBadFiles) {
  test::TempDir dir;

  std::ofstream(dir.file("junk.exr")) << "not an image";
  const auto junk = readMapFile(dir.file("junk.exr"), {"coverage"});
  ASSERT_FALSE(junk);
  EXPECT_THAT(junk.error().message, HasSubstr("junk.exr"));
  const auto missing = readMapFile(dir.file("missing.exr"), {"coverage"});
  ASSERT_FALSE(missing);
  EXPECT_THAT(missing.error().message, HasSubstr("missing.exr"));
}

}  // namespace
}  // namespace aplod
