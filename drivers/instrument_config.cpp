// Parsing of [[instrument]] tables and the instrument factory (including the in-process
// simulated station). Parse errors travel as an exception inside this file only and leave it
// as a Result naming file, line and key.
#include "drivers/instrument_config.hpp"

#include <spdlog/spdlog.h>

#include <cmath>
#include <set>
#include <sstream>

#include "drivers/sim/servers.hpp"
#include "drivers/sim/station.hpp"
#include "engine/solar/spa.hpp"

namespace uvdose::drivers {
namespace {

struct ConfigError {
  std::string message;
};

class Reader {
 public:
  Reader(const toml::table& table, const std::string& file, std::string context)
      : table_(table), file_(file), context_(std::move(context)) {}

  const toml::table& table() const { return table_; }
  Reader sub(const toml::table& t, std::string context) const { return Reader(t, file_, std::move(context)); }
  const std::string& context() const { return context_; }

  [[noreturn]] void fail(const toml::node* node, std::string_view key, const std::string& message) const {
    std::ostringstream s;
    s << file_ << ":" << (node ? node->source().begin.line : table_.source().begin.line) << ": " << context_;
    if (!key.empty()) s << ": key '" << key << "'";
    s << ": " << message;
    throw ConfigError{s.str()};
  }

  void only(const std::set<std::string>& known) const {
    for (auto&& [key, node] : table_) {
      if (!known.contains(std::string(key.str()))) {
        std::string list;
        for (const auto& k : known) list += (list.empty() ? "" : ", ") + k;
        fail(&node, key.str(), "unknown key (known here: " + list + ")");
      }
    }
  }

  const toml::node* get(std::string_view key) const { return table_.get(key); }

  std::optional<std::string> string(std::string_view key, bool required = false) const {
    const toml::node* n = get(key);
    if (!n) {
      if (required) fail(nullptr, key, "missing required key");
      return std::nullopt;
    }
    auto v = n->value<std::string>();
    if (!n->is_string() || !v) fail(n, key, "expected a string");
    return *v;
  }

  std::optional<double> number(std::string_view key, double lo, double hi, bool required = false) const {
    const toml::node* n = get(key);
    if (!n) {
      if (required) fail(nullptr, key, "missing required key");
      return std::nullopt;
    }
    if (!n->is_number()) fail(n, key, "expected a number");
    const double v = *n->value<double>();
    if (!std::isfinite(v) || v < lo || v > hi) {
      std::ostringstream s;
      s << v << " is outside [" << lo << ", " << hi << "]";
      fail(n, key, s.str());
    }
    return v;
  }

  std::optional<long long> integer(std::string_view key, long long lo, long long hi, bool required = false) const {
    const toml::node* n = get(key);
    if (!n) {
      if (required) fail(nullptr, key, "missing required key");
      return std::nullopt;
    }
    if (!n->is_integer()) fail(n, key, "expected an integer");
    const long long v = *n->value<long long>();
    if (v < lo || v > hi)
      fail(n, key, std::to_string(v) + " is outside [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    return v;
  }

  template <class E>
  std::optional<E> choice(std::string_view key, std::optional<E> (*parse)(std::string_view), const char* allowed,
                          bool required = false) const {
    auto text = string(key, required);
    if (!text) return std::nullopt;
    auto v = parse(*text);
    if (!v) fail(get(key), key, "'" + *text + "' is not one of " + allowed);
    return v;
  }

  std::vector<double> numbers(const toml::array& array, std::string_view key) const {
    std::vector<double> out;
    for (const auto& e : array) {
      if (!e.is_number()) fail(&e, key, "expected an array of numbers");
      out.push_back(*e.value<double>());
    }
    return out;
  }

 private:
  const toml::table& table_;
  const std::string& file_;
  std::string context_;
};

template <class T>
void set_if(std::optional<T> v, T& out) {
  if (v) out = *v;
}
void set_int(std::optional<long long> v, int& out) {
  if (v) out = static_cast<int>(*v);
}

constexpr const char* kRoles = "global, diffuse, direct_normal, reflected, other";
constexpr const char* kUnits = "med_per_hour, uvi, wm2, mwm2, volt";

ChannelCalibration read_calibration(const Reader& r) {
  r.only({"factor", "offset", "unit", "zenith_deg", "ozone_du", "factors"});
  ChannelCalibration c;
  set_if(r.number("factor", -1e12, 1e12), c.factor);
  set_if(r.number("offset", -1e12, 1e12), c.offset);
  c.unit = r.choice<ChannelUnit>("unit", channel_unit_from_string, kUnits);
  const bool any_table = r.get("zenith_deg") || r.get("ozone_du") || r.get("factors");
  if (any_table) {
    ZenithOzoneTable t;
    for (const char* key : {"zenith_deg", "ozone_du", "factors"})
      if (!r.get(key)) r.fail(nullptr, key, "a calibration table needs zenith_deg, ozone_du and factors");
    const toml::node* zn = r.get("zenith_deg");
    const toml::node* on = r.get("ozone_du");
    const toml::node* fn = r.get("factors");
    if (!zn->is_array()) r.fail(zn, "zenith_deg", "expected an array of numbers");
    if (!on->is_array()) r.fail(on, "ozone_du", "expected an array of numbers");
    if (!fn->is_array()) r.fail(fn, "factors", "expected an array of arrays (one row per zenith_deg)");
    t.zenith_deg = r.numbers(*zn->as_array(), "zenith_deg");
    t.ozone_du = r.numbers(*on->as_array(), "ozone_du");
    for (const auto& row : *fn->as_array()) {
      if (!row.is_array()) r.fail(&row, "factors", "expected an array of arrays (one row per zenith_deg)");
      t.factor.push_back(r.numbers(*row.as_array(), "factors"));
    }
    if (auto s = t.validate(); !s) r.fail(fn, "factors", s.message());
    c.table = std::move(t);
  }
  return c;
}

// Keys common to channels and the temperature source.
void read_spec(const Reader& r, ChannelSpec& spec, bool is_temperature) {
  if (is_temperature) {
    spec.name = r.string("name").value_or("detector_temperature");
  } else {
    spec.name = *r.string("name", true);
    if (spec.name.empty()) r.fail(r.get("name"), "name", "must not be empty");
    set_if(r.choice<ChannelRole>("role", channel_role_from_string, kRoles), spec.role);
    set_if(r.choice<ChannelUnit>("unit", channel_unit_from_string, kUnits), spec.unit);
    spec.saturation_raw = r.number("saturation_raw", -1e300, 1e300);
    set_if(r.number("stale_after_s", 0, 1e9), spec.stale_after_s);
    if (const toml::node* n = r.get("calibration")) {
      if (!n->is_table()) r.fail(n, "calibration", "expected a table");
      spec.calibration = read_calibration(r.sub(*n->as_table(), r.context() + ": calibration"));
    }
  }
  set_if(r.number("scale", -1e12, 1e12), spec.scale);
  set_if(r.number("offset", -1e12, 1e12), spec.offset);
  spec.valid_min = r.number("valid_min", -1e300, 1e300);
  spec.valid_max = r.number("valid_max", -1e300, 1e300);
  if (spec.valid_min && spec.valid_max && *spec.valid_min > *spec.valid_max)
    r.fail(r.get("valid_max"), "valid_max", "is below valid_min");
}

const std::set<std::string> kSpecKeys = {"name", "role", "unit", "scale", "offset", "valid_min", "valid_max",
                                         "saturation_raw", "stale_after_s", "calibration"};
const std::set<std::string> kTemperatureKeys = {"name", "scale", "offset", "valid_min", "valid_max"};

std::set<std::string> with(std::set<std::string> a, std::initializer_list<std::string> b) {
  a.insert(b.begin(), b.end());
  return a;
}

ModbusChannel read_modbus_channel(const Reader& r, bool is_temperature, int address_base) {
  r.only(with(is_temperature ? kTemperatureKeys : kSpecKeys, {"function", "address", "type", "order"}));
  ModbusChannel c;
  read_spec(r, c.spec, is_temperature);
  set_if(r.choice<RegisterFunction>("function", register_function_from_string, "input, holding"), c.function);
  set_if(r.choice<ValueType>("type", value_type_from_string, "int16, uint16, int32, uint32, float32, float64"), c.type);
  set_if(r.choice<ByteOrder>("order", byte_order_from_string, "ABCD, CDAB, BADC, DCBA"), c.order);
  const long long address = *r.integer("address", address_base, 65535 + address_base, true);
  c.address = static_cast<int>(address - address_base);
  if (c.address + register_count(c.type) > 65536)
    r.fail(r.get("address"), "address", "a " + std::string(to_string(c.type)) + " does not fit below register 65535");
  return c;
}

SerialField read_serial_field(const Reader& r, bool is_temperature) {
  r.only(with(is_temperature ? kTemperatureKeys : kSpecKeys, {"field"}));
  SerialField f;
  read_spec(r, f.spec, is_temperature);
  f.field = static_cast<std::size_t>(*r.integer("field", 0, 1000, true));
  return f;
}

SerialLineSettings read_line(const Reader& r) {
  SerialLineSettings line;
  line.device = *r.string("device", true);
  set_int(r.integer("baud", 50, 4000000), line.baud);
  if (auto p = r.string("parity")) {
    if (*p == "none") line.parity = 'N';
    else if (*p == "even") line.parity = 'E';
    else if (*p == "odd") line.parity = 'O';
    else r.fail(r.get("parity"), "parity", "'" + *p + "' is not one of none, even, odd");
  }
  set_int(r.integer("data_bits", 5, 8), line.data_bits);
  set_int(r.integer("stop_bits", 1, 2), line.stop_bits);
  return line;
}

std::string unescaped(const Reader& r, std::string_view key, const std::string& fallback) {
  auto text = r.string(key);
  if (!text) return fallback;
  auto bytes = unescape(*text);
  if (!bytes) r.fail(r.get(key), key, bytes.message());
  return *bytes;
}

template <class Channel>
void read_channels(const Reader& r, std::vector<Channel>& out, std::optional<Channel>& temperature,
                   const std::function<Channel(const Reader&, bool)>& read_one, bool required) {
  if (const toml::node* n = r.get("channel")) {
    if (!n->is_array_of_tables()) r.fail(n, "channel", "expected [[instrument.channel]] tables");
    std::set<std::string> names;
    int index = 0;
    for (const auto& element : *n->as_array()) {
      ++index;
      const toml::table& t = *element.as_table();
      std::string label = "channel #" + std::to_string(index);
      if (auto name = t.get("name"); name && name->is_string()) label = "channel '" + *name->value<std::string>() + "'";
      Channel c = read_one(r.sub(t, r.context() + ": " + label), false);
      if (!names.insert(c.spec.name).second) r.fail(&element, "name", "channel name '" + c.spec.name + "' is used twice");
      out.push_back(std::move(c));
    }
  }
  if (required && out.empty()) r.fail(nullptr, "channel", "an instrument needs at least one [[instrument.channel]]");
  if (const toml::node* n = r.get("temperature")) {
    if (!n->is_table()) r.fail(n, "temperature", "expected a table [instrument.temperature]");
    temperature = read_one(r.sub(*n->as_table(), r.context() + ": temperature"), true);
  }
}

InstrumentCommon read_common(const Reader& r, const std::string& name) {
  InstrumentCommon c;
  c.name = name;
  set_int(r.integer("timeout_ms", 1, 60000), c.timeout_ms);
  set_int(r.integer("reconnect_min_ms", 0, 3600000), c.reconnect_min_ms);
  set_int(r.integer("reconnect_max_ms", 0, 3600000), c.reconnect_max_ms);
  if (c.reconnect_max_ms < c.reconnect_min_ms)
    r.fail(r.get("reconnect_max_ms"), "reconnect_max_ms", "is below reconnect_min_ms");
  set_if(r.number("ozone_du", 100, 700), c.ozone_du);
  set_if(r.number("temperature_setpoint_c", -40, 80), c.temperature_band.setpoint_c);
  set_if(r.number("temperature_band_c", 0, 100), c.temperature_band.band_c);
  return c;
}

const std::set<std::string> kCommonKeys = {"name", "driver", "poll_interval_s", "timeout_ms", "reconnect_min_ms",
                                           "reconnect_max_ms", "ozone_du", "temperature_setpoint_c",
                                           "temperature_band_c", "channel", "temperature"};
const std::set<std::string> kModbusKeys = {"unit_id", "address_base", "pause_ms", "max_gap_registers",
                                           "max_registers_per_request"};
const std::set<std::string> kLineKeys = {"device", "baud", "parity", "data_bits", "stop_bits"};

ModbusInstrumentConfig read_modbus(const Reader& r, InstrumentCommon common, DriverKind kind) {
  ModbusInstrumentConfig m;
  m.common = std::move(common);
  int address_base = 0;
  if (auto b = r.integer("address_base", 0, 1)) address_base = static_cast<int>(*b);
  set_int(r.integer("unit_id", kind == DriverKind::modbus_rtu ? 1 : 0, kind == DriverKind::modbus_rtu ? 247 : 255),
          m.unit_id);
  set_int(r.integer("pause_ms", 0, 10000), m.pause_ms);
  set_int(r.integer("max_gap_registers", 0, kMaxRegistersPerRead - 1), m.max_gap_registers);
  set_int(r.integer("max_registers_per_request", 4, kMaxRegistersPerRead), m.max_registers_per_request);
  if (kind == DriverKind::modbus_tcp) {
    ModbusTcpTransport tcp;
    tcp.host = *r.string("host", true);
    set_int(r.integer("port", 1, 65535), tcp.port);
    m.transport = tcp;
  } else if (kind == DriverKind::modbus_rtu) {
    m.transport = ModbusRtuTransport{read_line(r)};
  }
  read_channels<ModbusChannel>(
      r, m.channels, m.temperature,
      [address_base](const Reader& cr, bool temp) { return read_modbus_channel(cr, temp, address_base); },
      kind != DriverKind::simulated);
  return m;
}

SerialInstrumentConfig read_serial(const Reader& r, InstrumentCommon common) {
  SerialInstrumentConfig s;
  s.common = std::move(common);
  s.line = read_line(r);
  LineDialect& d = s.dialect;
  d.request = unescaped(r, "request", d.request);
  d.terminator = unescaped(r, "terminator", d.terminator);
  if (d.terminator.empty()) r.fail(r.get("terminator"), "terminator", "must not be empty");
  d.separator = unescaped(r, "separator", d.separator);
  if (d.separator.empty()) r.fail(r.get("separator"), "separator", "must not be empty");
  d.start = unescaped(r, "start", d.start);
  set_if(r.choice<LineChecksum>("checksum", line_checksum_from_string, "none, nmea, crc16-modbus"), d.checksum);
  if (auto n = r.integer("max_line_bytes", 8, 65536)) d.max_line_bytes = static_cast<std::size_t>(*n);
  s.tag = r.string("tag");
  read_channels<SerialField>(r, s.channels, s.temperature, read_serial_field, true);
  return s;
}

SimulatedSettings read_simulation(const Reader& r) {
  SimulatedSettings s;
  const toml::node* n = r.get("simulation");
  if (!n) return s;
  if (!n->is_table()) r.fail(n, "simulation", "expected a table [instrument.simulation]");
  Reader sr = r.sub(*n->as_table(), r.context() + ": simulation");
  sr.only({"seed", "latitude_deg", "longitude_deg", "elevation_m", "ozone_du", "albedo", "cloudiness",
           "noise_fraction", "dark_offset_wm2", "detector_temperature_c", "update_interval_s", "faults"});
  auto& m = s.model;
  if (auto seed = sr.integer("seed", 0, std::numeric_limits<long long>::max())) m.seed = static_cast<std::uint64_t>(*seed);
  auto lat = sr.number("latitude_deg", -90, 90);
  auto lon = sr.number("longitude_deg", -180, 180);
  if (lat.has_value() != lon.has_value())
    sr.fail(sr.get(lat ? "latitude_deg" : "longitude_deg"), lat ? "longitude_deg" : "latitude_deg",
            "latitude_deg and longitude_deg go together");
  if (lat) {
    m.latitude_deg = *lat;
    m.longitude_deg = *lon;
    s.site_given = true;
  }
  set_if(sr.number("elevation_m", -1000, 9000), m.elevation_m);
  set_if(sr.number("ozone_du", 100, 700), m.ozone_du);
  set_if(sr.number("albedo", 0, 1), m.albedo);
  set_if(sr.number("cloudiness", 0, 1), m.cloudiness);
  set_if(sr.number("noise_fraction", 0, 1), m.noise_fraction);
  set_if(sr.number("dark_offset_wm2", -1, 1), m.dark_offset_wm2);
  set_if(sr.number("detector_temperature_c", -40, 80), m.detector_temperature_c);
  set_if(sr.number("update_interval_s", 0, 3600), m.update_interval_s);
  if (auto f = sr.string("faults")) {
    sim::FaultInjector probe;
    if (auto st = sim::apply_fault_spec(probe, *f); !st) sr.fail(sr.get("faults"), "faults", st.message());
    s.faults = *f;
  }
  return s;
}

InstrumentConfig read_instrument(const toml::table& t, const std::string& file, int index) {
  const Reader unnamed(t, file, "[[instrument]] #" + std::to_string(index));
  const std::string name = *unnamed.string("name", true);
  if (name.empty()) unnamed.fail(unnamed.get("name"), "name", "must not be empty");
  const Reader r(t, file, "instrument '" + name + "'");
  InstrumentConfig ic;
  ic.name = name;
  ic.file = file;
  ic.line = static_cast<int>(t.source().begin.line);
  const std::string driver = *r.string("driver", true);
  std::set<std::string> known = kCommonKeys;
  if (driver == "modbus-tcp") {
    ic.driver = DriverKind::modbus_tcp;
    known.insert({"host", "port"});
    known.insert(kModbusKeys.begin(), kModbusKeys.end());
  } else if (driver == "modbus-rtu") {
    ic.driver = DriverKind::modbus_rtu;
    known.insert(kModbusKeys.begin(), kModbusKeys.end());
    known.insert(kLineKeys.begin(), kLineKeys.end());
  } else if (driver == "serial") {
    ic.driver = DriverKind::serial;
    known.insert(kLineKeys.begin(), kLineKeys.end());
    known.insert({"request", "terminator", "separator", "start", "checksum", "max_line_bytes", "tag"});
  } else if (driver == "simulated") {
    ic.driver = DriverKind::simulated;
    known.insert(kModbusKeys.begin(), kModbusKeys.end());
    known.insert("simulation");
  } else {
    r.fail(r.get("driver"), "driver", "'" + driver + "' is not one of modbus-tcp, modbus-rtu, serial, simulated");
  }
  r.only(known);
  set_if(r.number("poll_interval_s", 0.01, 86400), ic.poll_interval_s);
  InstrumentCommon common = read_common(r, name);
  if (ic.driver == DriverKind::serial) {
    ic.settings = read_serial(r, std::move(common));
  } else {
    ic.settings = read_modbus(r, std::move(common), ic.driver);
  }
  if (ic.driver == DriverKind::simulated) {
    ic.simulated = read_simulation(r);
    auto& m = std::get<ModbusInstrumentConfig>(ic.settings);
    if (m.channels.empty()) {
      m.channels = sim::register_map_channels();
      if (!m.temperature) m.temperature = sim::register_map_temperature();
    }
  }
  return ic;
}

}  // namespace

std::string_view to_string(DriverKind kind) {
  switch (kind) {
    case DriverKind::modbus_tcp: return "modbus-tcp";
    case DriverKind::modbus_rtu: return "modbus-rtu";
    case DriverKind::serial: return "serial";
    case DriverKind::simulated: return "simulated";
  }
  return "?";
}

bool InstrumentConfig::needs_zenith() const {
  auto any = [](const auto& channels) {
    for (const auto& c : channels)
      if (c.spec.calibration.needs_zenith()) return true;
    return false;
  };
  if (const auto* m = std::get_if<ModbusInstrumentConfig>(&settings)) return any(m->channels);
  return any(std::get<SerialInstrumentConfig>(settings).channels);
}

Result<std::vector<InstrumentConfig>> parse_instruments(const toml::table& root, const std::string& file) {
  std::vector<InstrumentConfig> out;
  const toml::node* node = root.get("instrument");
  if (!node) return out;
  try {
    if (!node->is_array_of_tables()) {
      std::ostringstream s;
      s << file << ":" << node->source().begin.line << ": 'instrument' must be [[instrument]] tables";
      return make_error(s.str());
    }
    std::set<std::string> names;
    int index = 0;
    for (const auto& element : *node->as_array()) {
      InstrumentConfig ic = read_instrument(*element.as_table(), file, ++index);
      if (!names.insert(ic.name).second) {
        std::ostringstream s;
        s << file << ":" << ic.line << ": instrument '" << ic.name << "': key 'name': the name is used twice";
        return make_error(s.str());
      }
      out.push_back(std::move(ic));
    }
  } catch (const ConfigError& e) {
    return make_error(e.message);
  }
  return out;
}

Result<std::vector<InstrumentConfig>> load_instruments(const std::string& path) {
  try {
    return parse_instruments(toml::parse_file(path), path);
  } catch (const toml::parse_error& e) {
    std::ostringstream s;
    s << path << ":" << e.source().begin.line << ":" << e.source().begin.column << ": " << e.description();
    return make_error(s.str());
  }
}

namespace {

// driver = "simulated": the station, its loopback Modbus TCP server and a real Modbus client.
class SimulatedInstrument final : public Instrument {
 public:
  SimulatedInstrument(std::unique_ptr<sim::Station> station, std::unique_ptr<sim::ModbusTcpServer> server,
                      std::unique_ptr<ModbusInstrument> client)
      : station_(std::move(station)), server_(std::move(server)), client_(std::move(client)) {}
  ~SimulatedInstrument() override {
    client_.reset();  // the client goes before the server it talks to
    server_.reset();
  }
  const std::string& name() const override { return client_->name(); }
  Reading poll() override { return client_->poll(); }

 private:
  std::unique_ptr<sim::Station> station_;
  std::unique_ptr<sim::ModbusTcpServer> server_;
  std::unique_ptr<ModbusInstrument> client_;
};

}  // namespace

Result<std::unique_ptr<Instrument>> make_instrument(const InstrumentConfig& config, Clock& clock,
                                                    const std::optional<StationSite>& site) {
  const std::string where = config.file + ":" + std::to_string(config.line) + ": instrument '" + config.name + "'";
  ZenithFunction zenith;
  if (site) {
    solar::Observer observer;
    observer.latitude_deg = site->latitude_deg;
    observer.longitude_deg = site->longitude_deg;
    observer.elevation_m = site->elevation_m;
    zenith = [observer](UtcMillis t) { return solar::sun_direction(to_unix_seconds(t), observer).zenith_deg; };
  } else if (config.needs_zenith()) {
    return make_error(where + ": a calibration table needs the sun, but no station site was given");
  }
  try {
    switch (config.driver) {
      case DriverKind::modbus_tcp:
      case DriverKind::modbus_rtu:
        return std::unique_ptr<Instrument>(
            std::make_unique<ModbusInstrument>(std::get<ModbusInstrumentConfig>(config.settings), clock, zenith));
      case DriverKind::serial:
        return std::unique_ptr<Instrument>(
            std::make_unique<SerialInstrument>(std::get<SerialInstrumentConfig>(config.settings), clock, zenith));
      case DriverKind::simulated: {
        sim::UvModelConfig model = config.simulated ? config.simulated->model : sim::UvModelConfig{};
        if (!config.simulated || !config.simulated->site_given) {
          if (!site) return make_error(where + ": the simulated station needs a site ([station] or simulation.latitude_deg)");
          model.latitude_deg = site->latitude_deg;
          model.longitude_deg = site->longitude_deg;
          model.elevation_m = site->elevation_m;
        }
        auto station = std::make_unique<sim::Station>(model, clock, model.seed);
        if (config.simulated) {
          if (auto s = sim::apply_fault_spec(station->faults(), config.simulated->faults); !s)
            return make_error(where + ": simulation.faults: " + s.message());
        }
        auto server = sim::ModbusTcpServer::start(*station, sim::TcpServerOptions{"127.0.0.1", 0});
        if (!server) return make_error(where + ": " + server.message());
        ModbusInstrumentConfig m = std::get<ModbusInstrumentConfig>(config.settings);
        m.transport = ModbusTcpTransport{"127.0.0.1", (*server)->port()};
        auto client = std::make_unique<ModbusInstrument>(std::move(m), clock, zenith);
        spdlog::debug("instrument {}: simulated station on {}", config.name, (*server)->endpoint());
        return std::unique_ptr<Instrument>(
            std::make_unique<SimulatedInstrument>(std::move(station), std::move(*server), std::move(client)));
      }
    }
  } catch (const std::exception& e) {
    return make_error(where + ": " + e.what());
  }
  return make_error(where + ": unknown driver");
}

}  // namespace uvdose::drivers
