// Neumaier's compensated summation (Kahan-Babuska): the running sum of many small doses
// in double without the O(n eps) drift of a naive sum; error about 2 eps of the total.
#pragma once

#include <cmath>

namespace uvdose::dose {

struct NeumaierSum {
  double sum = 0;
  double compensation = 0;  // the low-order bits lost by `sum`, recovered at the end

  void add(double x) {
    const double t = sum + x;
    // Whichever operand is larger keeps its bits in t; recover what the smaller one lost.
    if (std::fabs(sum) >= std::fabs(x))
      compensation += (sum - t) + x;
    else
      compensation += (x - t) + sum;
    sum = t;
  }
  double value() const { return sum + compensation; }
};

}  // namespace uvdose::dose
