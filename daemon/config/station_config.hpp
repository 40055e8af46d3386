// The [station] table of a uvdosed TOML configuration: where the instruments stand.
#pragma once

#include <string>

#include <toml++/toml.h>

#include "engine/common/result.hpp"

namespace uvdose::config {

struct Station {
  std::string name;
  double latitude_deg = 0;
  double longitude_deg = 0;
  double elevation_m = 0;
  std::string timezone = "UTC";  // IANA zone of the station's local day and schedules
  double pressure_hpa = 1013.25;
  double temperature_c = 15;
};

// Reads and validates [station] from a parsed document; errors name file, line and key.
Result<Station> parse_station(const toml::table& root, const std::string& file);

// Parses `path` and returns its [station].
Result<Station> load_station(const std::string& path);

}  // namespace uvdose::config
