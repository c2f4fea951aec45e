#include "prefilter/color.h"

#include <cmath>

#include <gtest/gtest.h>

namespace aplod {
namespace {

// Reference values from the sRGB specification's worked figures (IEC 61966-2-1): mid-grey
// 0.5 encodes linear 0.214041, and the two pieces of the curve meet at 0.04045 / 0.0031308.
TEST(Srgb, KnownValues) {
  EXPECT_NEAR(srgbToLinear(0.5f), 0.214041f, 1e-6f);  // 1e-6: float rounding of pow
  EXPECT_FLOAT_EQ(srgbToLinear(0.0f), 0.0f);
  EXPECT_FLOAT_EQ(srgbToLinear(1.0f), 1.0f);
  EXPECT_NEAR(srgbToLinear(0.04045f), 0.0031308f, 1e-7f);  // the knee, from either side
  EXPECT_NEAR(linearToSrgb(0.0031308f), 0.04045f, 1e-6f);
}

TEST(Srgb, EveryByteRoundTrips) {
  for (int byte = 0; byte < 256; ++byte) {
    const float encoded = byte / 255.0f;
    const float back = linearToSrgb(srgbToLinear(encoded));
    // Half a byte step would change the stored 8-bit value; the round trip stays far below.
    EXPECT_NEAR(back, encoded, 1e-5f) << "byte " << byte;
  }
}

TEST(Srgb, MonotoneAndContinuous) {
  float previous = -1.0f;
  for (int i = 0; i <= 10000; ++i) {
    const float linear = srgbToLinear(i / 10000.0f);
    EXPECT_GT(linear, previous) << i;
    // No step larger than the steepest slope of the curve (2.4 / 1.055 ^ 2.4 near 1, ~2.2)
    // times the input step: the two pieces join without a jump.
    if (i > 0) {
      EXPECT_LT(linear - previous, 2.5f / 10000.0f) << i;
    }
    previous = linear;
  }
}

TEST(Srgb, ClampsOutOfRange) {
  EXPECT_EQ(srgbToLinear(-0.5f), 0.0f);
  EXPECT_EQ(srgbToLinear(2.0f), 1.0f);
  EXPECT_EQ(linearToSrgb(-1.0f), 0.0f);
  EXPECT_EQ(linearToSrgb(5.0f), 1.0f);
}

}  // namespace
}  // namespace aplod
