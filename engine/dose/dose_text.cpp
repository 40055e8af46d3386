// Rounded dose words that keep a trace apart from nothing (dose_text.hpp).
#include "engine/dose/dose_text.hpp"

#include <fmt/format.h>

#include <cmath>

namespace uvdose::dose {

std::string rounded_not_zero(double value, int decimals) {
  const double step = std::pow(10.0, -decimals);
  // What fixed formatting would print as zero: below half of the last digit.
  if (std::isfinite(value) && value > 0 && value < step / 2) return "<" + fmt::format("{:.{}f}", step, decimals);
  return fmt::format("{:.{}f}", value, decimals);
}

std::string percent_med_text(double percent_of_med) { return rounded_not_zero(percent_of_med, 0) + " % MED"; }

}  // namespace uvdose::dose
