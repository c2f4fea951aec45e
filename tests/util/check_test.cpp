// CHECK and its relatives abort with the expression, both values and file:line; DCHECK does
// the same in debug and sanitizer builds and evaluates nothing in Release.
#include "util/check.h"

#include <gtest/gtest.h>

namespace aplod {
namespace {

TEST(CheckDeathTest, FailurePrintsTheExpressionAndTheValues) {
  const int three = 3, four = 4;
  EXPECT_DEATH(CHECK_EQ(three, four), "check_test.cpp:[0-9]+: CHECK failed: three == four \\(3 vs 4\\)");
  EXPECT_DEATH(CHECK_LT(four, three), "CHECK failed: four < three \\(4 vs 3\\)");
  EXPECT_DEATH(CHECK(three > four), "CHECK failed: three > four");
}

TEST(Check, PassingChecksDoNothing) {
  int evaluated = 0;
  CHECK_EQ(++evaluated, 1);  // the operands are evaluated once
  CHECK_LE(evaluated, 1);
  CHECK_GE(evaluated, 1);
  CHECK_NE(evaluated, 2);
  CHECK_GT(evaluated, 0);
  CHECK(evaluated == 1);
  EXPECT_EQ(evaluated, 1);
}

TEST(Check, DcheckEvaluatesNothingWithoutDebug) {
  int evaluated = 0;
  DCHECK_EQ(++evaluated, 1);
#if defined(NDEBUG) && !defined(APLOD_DCHECK_ALWAYS)
  EXPECT_EQ(evaluated, 0);
#else
  EXPECT_EQ(evaluated, 1);
#endif
}

}  // namespace
}  // namespace aplod
