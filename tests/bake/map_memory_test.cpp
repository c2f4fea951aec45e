#include "bake/map_memory.h"

#include <gtest/gtest.h>

namespace aplod {
namespace {

// Every kept map's level 0 in floats, plus the MIP levels (a third) of the largest.
TEST(MapMemory, MapMemoryIsLevelZeroOfEveryMapAndTheLargestMipChain) {
  EXPECT_EQ(estimateMapMemory(256, 128, {10, 4, 10, 17}), 4u * 256 * 128 * (41 * 3 + 17) / 3);
  EXPECT_EQ(estimateMapMemory(1024, 1024, {10, 0, 0, 0}), 4u * 1024 * 1024 * 40 / 3);
  EXPECT_EQ(estimateMapMemory(1024, 1024, {0, 0, 0, 0}), 0u);
  EXPECT_EQ(estimateMapMemory(16384, 16384, {10, 4, 10, 65}), 4ull * 16384 * 16384 * (89 * 3 + 65) / 3);  // no overflow
}

}  // namespace
}  // namespace aplod
