#include "asset/lod_selection.h"

#include <gtest/gtest.h>

#include "asset/manifest.h"

namespace aplod {
namespace {

TEST(LodSelection, SwitchSizeFollowsTheProjection) {
  BoundingSphere s;
  s.radius = 2;
  // An error of 0.01 on a sphere of diameter 4 projects to tau = 0.5 px at D = 4 * 0.5 / 0.01.
  EXPECT_DOUBLE_EQ(switchSize(0.01, s, 0.5), 200.0);
  EXPECT_EQ(switchSize(0.0, s, 0.5), kExactSwitchSize);
}

// A manifest of three levels used at and below 1e9 (exact), 200 and 50 px.
TEST(LodSelection, TheCoarsestLevelWhoseSwitchSizeHoldsTheSize) {
  AssetManifest m;
  m.lods.resize(3);
  m.lods[0].switch_size_px = kExactSwitchSize;
  m.lods[1].switch_size_px = 200;
  m.lods[2].switch_size_px = 50;
  EXPECT_EQ(selectLod(m, 1000), 0);
  EXPECT_EQ(selectLod(m, 200.5), 0);
  EXPECT_EQ(selectLod(m, 200), 1);  // at the switch size itself
  EXPECT_EQ(selectLod(m, 51), 1);
  EXPECT_EQ(selectLod(m, 50), 2);
  EXPECT_EQ(selectLod(m, 1), 2);
}

}  // namespace
}  // namespace aplod
