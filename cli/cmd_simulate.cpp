// `uvdose simulate-instrument`: the simulated UV station on Modbus TCP, Modbus RTU (pty) or the
// line dialect (pty), with fault injection; prints where it listens and runs until SIGINT/SIGTERM.
#include <pthread.h>
#include <signal.h>

#include <cmath>
#include <cstdlib>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "common/number_option.hpp"
#include "common/parse_number.hpp"
#include "cli/commands.hpp"
#include "station/station_config.hpp"
#include "drivers/clock.hpp"
#include "drivers/presets.hpp"
#include "drivers/sim/preset_map.hpp"
#include "drivers/sim/servers.hpp"
#include "drivers/sim/station.hpp"
#include "common/time.hpp"

namespace uvdose::cli {
namespace {

struct SimulateOptions {
  std::string protocol;
  std::string host = "127.0.0.1";
  int port = 1502;
  std::string link;
  int unit_id = 1;
  std::string config_path;
  std::optional<double> latitude_deg, longitude_deg, elevation_m;
  std::string clock = "system";
  double speed = 1.0;
  std::string start;
  std::uint64_t seed = 1;
  double ozone_du = drivers::sim::UvModelConfig{}.ozone_du, albedo = 0.03, cloudiness = 0.3, detector_temperature_c = 25;
  bool fixed_ozone = false;
  std::string faults;
  int late_ms = 1500, exception_code = 4, disconnect_ms = 3000;
  std::string checksum = "nmea";
  std::string request = "R\\r\\n";
  std::string preset;
  std::vector<std::string> values;     // NAME=X
  std::vector<std::string> registers;  // ADDRESS=WORD
  std::string word_order;
};

// --preset's overrides: "--value irradiance=997", "--register 4=2" (a 0-based address; the word
// decimal or 0x hexadecimal), "--word-order CDAB".
Result<drivers::sim::PresetSimulationOptions> preset_options(const SimulateOptions& opt) {
  drivers::sim::PresetSimulationOptions out;
  for (const auto& v : opt.values) {
    const auto eq = v.find('=');
    const auto x = eq == std::string::npos ? Result<double>(make_error("no '='")) : parse_double(std::string_view(v).substr(eq + 1));
    if (eq == 0 || !x) return make_error("--value '" + v + "': expected NAME=NUMBER");
    out.values[v.substr(0, eq)] = *x;
  }
  for (const auto& r : opt.registers) {
    const auto eq = r.find('=');
    const std::string_view text = r;
    const auto address = parse_integer(text.substr(0, eq), 0, 65535);
    const auto word = eq == std::string::npos ? Result<long long>(make_error("no '='"))
                                              : parse_integer(text.substr(eq + 1), 0, 65535, {.hex = true});
    if (!address || !word)
      return make_error("--register '" + r + "': expected ADDRESS=WORD (0-based address, word 0..65535 or 0x0..0xFFFF)");
    out.registers[static_cast<int>(*address)] = static_cast<std::uint16_t>(*word);
  }
  if (!opt.word_order.empty()) {
    out.word_order = drivers::byte_order_from_string(opt.word_order);
    if (!out.word_order) return make_error("--word-order: '" + opt.word_order + "' is not one of ABCD, CDAB, BADC, DCBA");
  }
  return out;
}

int run_simulate(const SimulateOptions& opt) {
  using namespace drivers;
  auto fail = [](const std::string& msg) {
    std::cerr << "uvdose simulate-instrument: " << msg << "\n";
    return 1;
  };
  sim::UvModelConfig model;
  if (auto s = set_simulated_site(model, opt.config_path, opt.latitude_deg, opt.longitude_deg, opt.elevation_m); !s)
    return fail(s.message());
  model.seed = opt.seed;
  model.ozone_du = opt.ozone_du;
  model.seasonal_ozone = !opt.fixed_ozone;
  model.albedo = opt.albedo;
  model.cloudiness = opt.cloudiness;
  model.detector_temperature_c = opt.detector_temperature_c;

  std::unique_ptr<Clock> clock;
  if (opt.clock == "system") {
    clock = std::make_unique<SystemClock>();
  } else {
    UtcMillis start = SystemClock().now();
    if (!opt.start.empty()) {
      auto t = parse_iso8601(opt.start);
      if (!t) return fail("--start: " + t.message());
      start = t->utc;
    }
    clock = std::make_unique<SimulatedClock>(start, opt.speed);
  }
  std::shared_ptr<const sim::WireMap> map = sim::builtin_wire_map();
  std::string protocol = opt.protocol;
  std::optional<SerialInstrumentConfig> preset_line;
  if (!opt.preset.empty()) {
    const Preset* preset = find_preset(opt.preset);
    if (!preset) return fail("--preset: '" + opt.preset + "' is not a preset (presets: " + preset_names() + ")");
    auto overrides = preset_options(opt);
    if (!overrides) return fail(overrides.message());
    auto simulation = sim::make_preset_simulation(*preset, *overrides);
    if (!simulation) return fail(simulation.message());
    map = simulation->map;
    const bool line_preset = simulation->instrument.driver == DriverKind::serial;
    if (protocol.empty()) protocol = line_preset ? "serial" : std::string(to_string(simulation->instrument.driver));
    if (line_preset != (protocol == "serial"))
      return fail("--protocol " + protocol + " does not carry preset " + preset->name + " (" + preset->transport + ")");
    if (line_preset) preset_line = std::get<SerialInstrumentConfig>(simulation->instrument.settings);
  } else if (protocol.empty()) {
    return fail("--protocol or --preset is required");
  } else if (!opt.values.empty() || !opt.registers.empty() || !opt.word_order.empty()) {
    return fail("--value, --register and --word-order go with --preset");
  }
  sim::Station station(model, *clock, opt.seed, map);
  if (auto s = sim::apply_fault_spec(station.faults(), opt.faults); !s) return fail("--faults: " + s.message());
  sim::FaultParameters params;
  params.late_ms = opt.late_ms;
  params.exception_code = opt.exception_code;
  params.disconnect_ms = opt.disconnect_ms;
  station.faults().set_parameters(params);

  // Signals are taken by sigwait in this thread; the server threads inherit the blocked mask.
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGINT);
  sigaddset(&signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);

  std::unique_ptr<sim::SimServer> server;
  sim::PtyServerOptions pty;
  pty.link_path = opt.link;
  pty.unit_id = opt.unit_id;
  if (protocol == "modbus-tcp") {
    auto s = sim::ModbusTcpServer::start(station, {opt.host, opt.port});
    if (!s) return fail(s.message());
    server = std::move(*s);
  } else if (protocol == "modbus-rtu") {
    auto s = sim::ModbusRtuServer::start(station, pty);
    if (!s) return fail(s.message());
    server = std::move(*s);
  } else if (preset_line) {
    pty.dialect = preset_line->dialect;  // the preset's line: its own checksum and request
    pty.stream_interval_ms = 1000;
    auto s = sim::LineServer::start(station, pty);
    if (!s) return fail(s.message());
    server = std::move(*s);
  } else {
    auto checksum = line_checksum_from_string(opt.checksum);
    if (!checksum) return fail("--checksum: '" + opt.checksum + "' is not one of none, nmea, crc16-modbus");
    pty.dialect.checksum = *checksum;
    auto request = unescape(opt.request);
    if (!request) return fail("--request: " + request.message());
    pty.dialect.request = *request;
    auto s = sim::LineServer::start(station, pty);
    if (!s) return fail(s.message());
    server = std::move(*s);
  }
  std::string extra;
  if (auto* p = dynamic_cast<sim::PtyServer*>(server.get())) extra = " (" + p->slave_path() + ")";
  std::cout << "uvdose simulate-instrument: " << protocol << (opt.preset.empty() ? "" : " (preset " + opt.preset + ")")
            << " listening on " << server->endpoint() << extra
            << std::endl;
  std::cout << "station at " << model.site.latitude_deg << ", " << model.site.longitude_deg << "; clock " << opt.clock
            << (opt.clock == "simulated" ? " x" + std::to_string(opt.speed) : "") << "; faults "
            << (opt.faults.empty() ? "none" : opt.faults) << std::endl;
  int sig = 0;
  sigwait(&signals, &sig);
  std::cout << "uvdose simulate-instrument: stopping (" << server->requests_received() << " requests, "
            << server->answers_sent() << " answers)" << std::endl;
  server->stop();
  return 0;
}

}  // namespace

Status set_simulated_site(drivers::sim::UvModelConfig& model, const std::string& config_path,
                          std::optional<double> latitude_deg, std::optional<double> longitude_deg,
                          std::optional<double> elevation_m) {
  if (!config_path.empty()) {
    auto station = config::load_station(config_path);
    if (!station) return station.error();
    model.site = config::station_observer(*station);
  }
  if (latitude_deg) model.site.latitude_deg = *latitude_deg;
  if (longitude_deg) model.site.longitude_deg = *longitude_deg;
  if (elevation_m) model.site.elevation_m = *elevation_m;
  return Ok{};
}

void register_simulate_instrument(CLI::App& app, Runner& run) {
  auto opt = std::make_shared<SimulateOptions>();
  auto* sub = app.add_subcommand("simulate-instrument", "run the simulated UV station on a wire protocol");
  sub->add_option("--protocol", opt->protocol, "modbus-tcp, modbus-rtu or serial (with --preset: the preset's)")
      ->check(CLI::IsMember({"modbus-tcp", "modbus-rtu", "serial"}));
  sub->add_option("--host", opt->host, "TCP address to listen on");
  sub->add_option("--port", opt->port, "TCP port (0: any free port)")->check(finite_in(0, 65535));
  sub->add_option("--link", opt->link, "pty protocols: the symlink to create for the device (default: in a temp dir)");
  sub->add_option("--unit-id", opt->unit_id, "Modbus RTU slave id")->check(finite_in(1, 247));
  sub->add_option("--config", opt->config_path, "take the site from this uvdosed TOML file's [station]");
  sub->add_option("--lat", opt->latitude_deg, "latitude, degrees north")->check(finite_in(-90.0, 90.0));
  sub->add_option("--lon", opt->longitude_deg, "longitude, degrees east")->check(finite_in(-180.0, 180.0));
  sub->add_option("--elevation", opt->elevation_m, "elevation, m")->check(finite_in(-500.0, 9000.0));
  sub->add_option("--clock", opt->clock, "system or simulated")->check(CLI::IsMember({"system", "simulated"}));
  sub->add_option("--speed", opt->speed, "simulated clock: virtual seconds per real second")
      ->check(finite_in(0.001, 1e7));
  sub->add_option("--start", opt->start, "simulated clock: ISO 8601 start instant (default: now)");
  sub->add_option("--seed", opt->seed, "seed of clouds, noise and fault draws")->check(whole_number_in(0, UINT64_MAX));
  sub->add_option("--ozone-du", opt->ozone_du, "total ozone, DU: the annual mean of a seasonal cycle (Arosa's), or all year with --fixed-ozone")
      ->check(finite_in(100.0, 700.0));
  sub->add_flag("--fixed-ozone", opt->fixed_ozone, "the same total ozone every day (no seasonal cycle)");
  sub->add_option("--albedo", opt->albedo, "erythemal ground albedo")->check(finite_in(0.0, 1.0));
  sub->add_option("--cloudiness", opt->cloudiness, "0 clear .. 1 overcast")->check(finite_in(0.0, 1.0));
  sub->add_option("--detector-temperature", opt->detector_temperature_c, "detector temperature set point, C")->check(finite_in(-60.0, 100.0));
  sub->add_option("--faults", opt->faults,
                  "e.g. no_response:0.1,garbage:0.05 (faults: no_response, late_response, corrupt_crc, garbage, "
                  "exception, wrong_unit, stuck_value, out_of_range, disconnect)");
  sub->add_option("--late-ms", opt->late_ms, "late_response: delay of the answer, ms")->check(finite_in(0, 3'600'000));
  sub->add_option("--exception-code", opt->exception_code, "exception: Modbus exception code")->check(finite_in(1, 11));
  sub->add_option("--disconnect-ms", opt->disconnect_ms, "disconnect drawn with probability < 1: outage length, ms")
      ->check(finite_in(0, 86'400'000));
  sub->add_option("--checksum", opt->checksum, "serial: none, nmea or crc16-modbus");
  sub->add_option("--request", opt->request, "serial: the request line it answers (escapes allowed; empty: stream)");
  sub->add_option("--preset", opt->preset, "serve this preset's register map or line (uvdose instruments presets)");
  sub->add_option("--value", opt->values, "--preset: NAME=X, a channel's value before calibration (repeatable)");
  sub->add_option("--register", opt->registers,
                  "--preset: ADDRESS=WORD, a 0-based register's word, e.g. a scale factor or status flags (repeatable)");
  sub->add_option("--word-order", opt->word_order, "--preset: the word order of its 32-bit values (ABCD, CDAB, ...)");
  sub->callback([&run, opt] { run = [opt] { return run_simulate(*opt); }; });
}

}  // namespace uvdose::cli
