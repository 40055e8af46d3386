// The HTTP tests' and the router fuzzer's stored station: five measured minutes from t0 (one a
// minute, the UVI rising from 4), the gardener's forehead dose of each, and one alert.
#pragma once

#include <cstdint>

#include "store/store.hpp"

namespace uvdose::http::testing {

// Writes the rows into `store`; returns the alert's id.
inline std::int64_t write_station_rows(store::Store& store, std::int64_t t0) {
  for (int i = 0; i < 5; ++i) {
    store::MinuteCommit c;
    c.minute.minute_utc_s = t0 + 60 * i;
    c.minute.status = store::MinuteStatus::measured;
    c.minute.global_wm2 = 0.1 + 0.01 * i;
    c.minute.uvi = 4 + 0.4 * i;
    c.minute.e_g_wm2 = 0.1 + 0.01 * i;
    c.minute.zenith_deg = 40;
    c.doses.push_back(store::DoseRow{"gardener", "forehead", "2024-06-21", 10.0 * i, 1, 1, 10.0 * i + 2, 20, "Europe/Zurich", std::nullopt, std::nullopt, std::nullopt, std::nullopt});
    store.commit_minute(c);
  }
  store::AlertRow alert{0, t0, "r1", "gardener", "forehead", "2024-06-21", "dose", "forehead reached 1 SED", 100, 100, false,
                        "Europe/Zurich", std::nullopt, false};
  alert.U95 = 14;  // stored with it (schema 6)
  return *store.insert_alert(alert);
}

}  // namespace uvdose::http::testing
