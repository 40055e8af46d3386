// The one check every numeric command-line option goes through (`uvdose`'s subcommands, the
// archive options `import` and `expose` share): the text must be a whole finite number inside the
// option's range. CLI11's own Range lets NaN through (every comparison with NaN is false), so
// `--cloudiness nan` once wrote 1,440 rows of nan; "inf" and "1e999" (which overflows to inf) are
// refused alike. Header-only so that cli/ and expose/ (which registers the shared archive options)
// both use it without an include climbing back up; it needs CLI11's headers and the number parser.
#pragma once

#include <CLI/CLI.hpp>

#include <charconv>
#include <cmath>
#include <cstdint>
#include <sstream>
#include <string>

#include "common/parse_number.hpp"

namespace uvdose {

// The name every such validator carries, so a test can find the options that lack it.
inline constexpr const char* kFiniteNumberCheck = "finite-number";

namespace detail {
inline std::string format_bound(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

// `lowest_excluded`: the range is (lowest, highest] (a positive number: lowest 0).
inline CLI::Validator finite_number_check(double lowest, double highest, bool lowest_excluded) {
  const std::string range = (lowest_excluded ? "(" : "[") + format_bound(lowest) + ", " + format_bound(highest) + "]";
  CLI::Validator v(
      [lowest, highest, lowest_excluded, range](std::string& text) -> std::string {
        const auto parsed = parse_double(text, {.blanks = true, .non_finite = true});  // 1e999 gives inf
        if (!parsed) return "'" + text + "' is not a number";
        const double value = *parsed;
        if (!std::isfinite(value)) return "'" + text + "' is not a finite number (the range is " + range + ")";
        if (value < lowest || value > highest || (lowest_excluded && value == lowest))
          return format_bound(value) + " is outside " + range;
        return std::string();
      },
      "FINITE in " + range, kFiniteNumberCheck);
  return v;
}
}  // namespace detail

// A whole number in [lowest, highest], read exactly as an unsigned 64-bit integer: a seed near 2^64
// cannot go through a double (2^64 itself rounds to the bound 1.8446744073709552e19 and was taken,
// then clamped). NaN and infinity get the finite check's words; "2.5", "-1", "1e3" are refused.
inline CLI::Validator whole_number_in(std::uint64_t lowest, std::uint64_t highest) {
  const std::string range = "[" + std::to_string(lowest) + ", " + std::to_string(highest) + "]";
  CLI::Validator v(
      [lowest, highest, range](std::string& text) -> std::string {
        const auto parsed = parse_double(text, {.blanks = true, .non_finite = true});
        if (!parsed) return "'" + text + "' is not a number";
        if (!std::isfinite(*parsed)) return "'" + text + "' is not a finite number (the range is " + range + ")";
        const auto first = text.find_first_not_of(" \t");
        const auto last = text.find_last_not_of(" \t");
        if (first == std::string::npos) return "'" + text + "' is not a number";
        const char* begin = text.data() + first;
        const char* end = text.data() + last + 1;
        std::uint64_t value = 0;
        const auto [stop, error] = std::from_chars(begin, end, value);
        if (error == std::errc::result_out_of_range) return "'" + text + "' is outside " + range;
        if (error != std::errc() || stop != end) return "'" + text + "' is not a whole number in " + range;
        if (value < lowest || value > highest) return std::to_string(value) + " is outside " + range;
        return std::string();
      },
      "WHOLE in " + range, kFiniteNumberCheck);
  return v;
}

// A finite number in [lowest, highest].
inline CLI::Validator finite_in(double lowest, double highest) {
  return detail::finite_number_check(lowest, highest, false);
}
// A finite number in (0, highest].
inline CLI::Validator finite_positive(double highest) { return detail::finite_number_check(0.0, highest, true); }

}  // namespace uvdose
