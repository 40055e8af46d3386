// A trace of a dose never reads as 0 once rounded; nothing stays 0 (engine/dose/dose_text.hpp).
#include "engine/dose/dose_text.hpp"

#include <gtest/gtest.h>

namespace uvdose::dose {
namespace {

TEST(DoseText, ATraceReadsAsBelowTheLastDigitAndNothingAsZero) {
  EXPECT_EQ(percent_med_text(0), "0 % MED");
  EXPECT_EQ(percent_med_text(0.004), "<1 % MED");
  EXPECT_EQ(percent_med_text(0.49), "<1 % MED");
  EXPECT_EQ(percent_med_text(0.51), "1 % MED");
  EXPECT_EQ(percent_med_text(17.4), "17 % MED");
  EXPECT_EQ(rounded_not_zero(0.04, 1), "<0.1");
  EXPECT_EQ(rounded_not_zero(0.05, 1), "0.1");
  EXPECT_EQ(rounded_not_zero(0, 1), "0.0");
  EXPECT_EQ(rounded_not_zero(3.14159, 2), "3.14");
  EXPECT_EQ(rounded_not_zero(1e-9, 2), "<0.01");
}

}  // namespace
}  // namespace uvdose::dose
