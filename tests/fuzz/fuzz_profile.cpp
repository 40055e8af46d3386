// Fuzz target: an activity profile (engine/profile, docs/profiles.md) from TOML text, then what
// the minute loop asks of an accepted one: the period in force, the local day, sunscreen and
// clothing transmission, over instants that include both DST changes of 2024.
#include <chrono>
#include <cstdint>

#include "engine/profile/profile.hpp"
#include "tests/fuzz/fuzz_support.hpp"

using namespace uvdose;
using namespace std::chrono;

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  fuzz::quiet_logs();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  auto parsed = profile::parse_profile(fuzz::as_text(data, size), "fuzz_profile.toml");
  if (!parsed) return 0;
  const profile::Profile& p = *parsed;
  if (p.zone == nullptr) __builtin_trap();  // an accepted profile always has its time zone
  // Every 37 minutes across the spring-forward and fall-back weekends of Europe and the US, and a
  // new year's eve: local wall-clock gaps, repeated hours and a year change.
  const sys_days starts[] = {sys_days{2024y / March / 9}, sys_days{2024y / March / 30}, sys_days{2024y / October / 26},
                             sys_days{2024y / November / 2}, sys_days{2024y / December / 31}};
  for (const sys_days start : starts) {
    for (int m = 0; m < 3 * 1440; m += 37) {
      const sys_seconds t = start + minutes{m};
      const auto index = p.active_period_index(t);
      const profile::Period* period = p.active_period(t);
      if (index.has_value() != (period != nullptr)) __builtin_trap();
      (void)p.local_day(t);
      if (!period) continue;
      if (period->sunscreen) {
        const double s = profile::sunscreen_transmission(*period->sunscreen, *p.zone, t);
        if (!(s > 0 && s <= 1)) __builtin_trap();
      }
      for (const auto& c : period->clothing) {
        const double through = profile::clothing_transmission(c);
        if (!(through >= 0 && through <= 1)) __builtin_trap();
        for (const auto& pattern : c.zones) (void)profile::zone_matches(pattern, "forearm_left");
      }
    }
  }
  return 0;
}
