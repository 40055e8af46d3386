// Parsing of [station]: required keys, ranges, the IANA zone, and unknown keys rejected.
#include "daemon/config/station_config.hpp"

#include <date/tz.h>

#include <sstream>

#include "daemon/config/toml_reader.hpp"

namespace uvdose::config {

Result<Station> parse_station(const toml::table& root, const std::string& file) {
  const toml::table* t = root["station"].as_table();
  if (!t) return make_error(file + ": missing table [station]");
  try {
    TableReader r(*t, file, "station");
    Station s;
    s.name = r.string("name", "");
    s.latitude_deg = r.required_number("latitude_deg", -90, 90);
    s.longitude_deg = r.required_number("longitude_deg", -180, 180);
    s.elevation_m = r.number("elevation_m", 0, -1000, 9000);
    s.pressure_hpa = r.number("pressure_hpa", s.pressure_hpa, 1, 1200);
    s.temperature_c = r.number("temperature_c", s.temperature_c, -90, 70);
    s.timezone = r.string("timezone", "UTC");
    try {
      date::locate_zone(s.timezone);
    } catch (const std::exception&) {
      r.fail("timezone", "unknown time zone '" + s.timezone + "'");
    }
    r.finish();
    return s;
  } catch (const ConfigError& e) {
    return make_error(e.what());
  }
}

Result<Station> load_station(const std::string& path) {
  try {
    toml::table root = toml::parse_file(path);
    return parse_station(root, path);
  } catch (const toml::parse_error& e) {
    std::ostringstream s;
    s << path << ":" << e.source().begin.line << ":" << e.source().begin.column << ": " << e.description();
    return make_error(s.str());
  }
}

}  // namespace uvdose::config
