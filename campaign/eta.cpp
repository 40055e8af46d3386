// The ETA arithmetic of eta.hpp.
#include "campaign/eta.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace uvdose::campaign {

std::optional<double> eta_seconds(std::size_t remaining, std::size_t finished, double finished_seconds_sum, int workers) {
  if (finished == 0 || !std::isfinite(finished_seconds_sum) || finished_seconds_sum < 0) return std::nullopt;
  const double mean_s = finished_seconds_sum / static_cast<double>(finished);
  return static_cast<double>(remaining) * mean_s / std::max(1, workers);
}

std::string format_duration(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "unknown";
  const auto s = static_cast<long long>(std::ceil(seconds));
  if (s < 60) return fmt::format("{} s", s);
  const long long min = (s + 59) / 60;
  if (min < 60) return fmt::format("{} min", min);
  if (min < 48 * 60) return fmt::format("{} h {:02} min", min / 60, min % 60);
  const long long h = (min + 59) / 60;
  return fmt::format("{} d {:02} h", h / 24, h % 24);
}

}  // namespace uvdose::campaign
