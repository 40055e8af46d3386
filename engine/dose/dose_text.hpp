// Doses in words for people (the snapshot's bars, the campaign's chart): rounded for reading, but
// a dose that is not zero never reads as 0, which says "no exposure" (issue 27: "0 % MED").
#pragma once

#include <string>

namespace uvdose::dose {

// `value` with `decimals` decimals; a positive value that rounds to 0 is "<" the smallest step
// ("<1" for decimals 0, "<0.1" for 1); 0, negative or not finite values (none expected) as fixed.
std::string rounded_not_zero(double value, int decimals);

// "12 % MED", "<1 % MED" for a trace, "0 % MED" only for no dose at all.
std::string percent_med_text(double percent_of_med);

}  // namespace uvdose::dose
