// jsonNumber: every JSON number either fits the type exactly or is refused, at the edges
// of each type's range (closed forms: 2^31, 2^64, FLT_MAX).
#include "util/json_number.h"

#include <gtest/gtest.h>

namespace aplod {
namespace {

using nlohmann::json;

TEST(JsonNumber, IntegersFitOrAreRefused) {
  EXPECT_EQ(jsonNumber<int>(json::parse("2147483647")), 2147483647);
  EXPECT_EQ(jsonNumber<int>(json::parse("-2147483648")), -2147483647 - 1);
  EXPECT_FALSE(jsonNumber<int>(json::parse("2147483648")));
  EXPECT_FALSE(jsonNumber<int>(json::parse("-2147483649")));
  EXPECT_EQ(jsonNumber<int>(json::parse("2147483647.0")), 2147483647);  // a whole float
  EXPECT_FALSE(jsonNumber<int>(json::parse("2147483648.0")));
  EXPECT_FALSE(jsonNumber<int>(json::parse("7e12")));
  EXPECT_FALSE(jsonNumber<int>(json::parse("2.5")));
  EXPECT_FALSE(jsonNumber<int>(json::parse("\"3\"")));
  EXPECT_FALSE(jsonNumber<int>(json::parse("true")));
}

TEST(JsonNumber, SizesAreWholeAndNotNegative) {
  EXPECT_EQ(jsonNumber<size_t>(json::parse("18446744073709551615")), SIZE_MAX);
  EXPECT_EQ(jsonNumber<size_t>(json::parse("1e19")), size_t{10000000000000000000u});
  EXPECT_FALSE(jsonNumber<size_t>(json::parse("18446744073709551616.0")));  // 2^64
  EXPECT_FALSE(jsonNumber<size_t>(json::parse("1.88889e+120")));
  EXPECT_FALSE(jsonNumber<size_t>(json::parse("-1")));
  EXPECT_FALSE(jsonNumber<size_t>(json::parse("-0.5")));
  EXPECT_EQ(jsonNumber<size_t>(json::parse("0")), size_t{0});
}

TEST(JsonNumber, FloatsWithinFloatRange) {
  EXPECT_EQ(jsonNumber<float>(json::parse("3.4028234663852886e38")), std::numeric_limits<float>::max());
  EXPECT_FALSE(jsonNumber<float>(json::parse("3.5e38")));
  EXPECT_FALSE(jsonNumber<float>(json::parse("-1e300")));
  EXPECT_EQ(jsonNumber<float>(json::parse("0.25")), 0.25f);
  EXPECT_EQ(jsonNumber<float>(json::parse("7")), 7.0f);
  EXPECT_EQ(jsonNumber<double>(json::parse("1e300")), 1e300);
}

}  // namespace
}  // namespace aplod
