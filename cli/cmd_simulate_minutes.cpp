// `uvdose simulate-minutes`: days of the simulated station's sky as a minute-record CSV (the input
// `uvdose expose` reads), for demos, studies of a clear day and the benchmarks.
#include <date/date.h>

#include <iostream>
#include <optional>

#include "common/number_option.hpp"
#include "cli/commands.hpp"
#include "common/time.hpp"
#include "drivers/sim/minute_file.hpp"

namespace uvdose::cli {
namespace {

struct SimulateMinutesOptions {
  std::string config_path, start = "2025-01-01", out;
  std::optional<double> latitude_deg, longitude_deg, elevation_m;
  int days = 1;
  double cloudiness = 0.3, albedo = 0.03, ozone_du = drivers::sim::UvModelConfig{}.ozone_du;
  bool fixed_ozone = false;
  std::uint64_t seed = 1;
};

int run_simulate_minutes(const SimulateMinutesOptions& o) {
  auto fail = [](const std::string& m) { return std::cerr << "uvdose simulate-minutes: " << m << "\n", 1; };
  drivers::sim::UvModelConfig model;
  if (auto s = set_simulated_site(model, o.config_path, o.latitude_deg, o.longitude_deg, o.elevation_m); !s)
    return fail(s.message());
  model.cloudiness = o.cloudiness;
  model.albedo = o.albedo;
  model.ozone_du = o.ozone_du;
  model.seasonal_ozone = !o.fixed_ozone;
  model.seed = o.seed;
  const auto first = parse_iso_day(o.start);  // the calendar day parser every input uses
  if (!first) return fail("--start: '" + o.start + "' is not a date YYYY-MM-DD");
  if (auto s = drivers::sim::write_minute_csv(o.out, drivers::sim::UvModel(model),
                                             date::sys_days(std::chrono::duration_cast<date::days>(first->time_since_epoch())), o.days); !s)
    return fail(s.message());
  std::cout << "Wrote " << o.days * 1440 << " minutes from " << o.start << " to " << o.out << "\n";
  return 0;
}

}  // namespace

void register_simulate_minutes(CLI::App& app, Runner& run) {
  auto opt = std::make_shared<SimulateMinutesOptions>();
  auto* sub = app.add_subcommand("simulate-minutes", "write days of the simulated station's sky as minute records (CSV)");
  sub->add_option("--config", opt->config_path, "take the site from this uvdosed TOML file's [station]");
  sub->add_option("--lat", opt->latitude_deg, "latitude, degrees north (default Payerne)")->check(finite_in(-90.0, 90.0));
  sub->add_option("--lon", opt->longitude_deg, "longitude, degrees east")->check(finite_in(-180.0, 180.0));
  sub->add_option("--elevation", opt->elevation_m, "elevation, m")->check(finite_in(-500.0, 9000.0));
  sub->add_option("--start", opt->start, "first day (UTC), YYYY-MM-DD")->capture_default_str();
  sub->add_option("--days", opt->days, "number of days")->check(finite_in(1, 36600))->capture_default_str();
  sub->add_option("--cloudiness", opt->cloudiness, "0 clear .. 1 overcast")->check(finite_in(0.0, 1.0))->capture_default_str();
  sub->add_option("--albedo", opt->albedo, "erythemal ground albedo")->check(finite_in(0.0, 1.0))->capture_default_str();
  sub->add_option("--ozone-du", opt->ozone_du, "total ozone, DU: the annual mean of a seasonal cycle (Arosa's), or all year with --fixed-ozone")
      ->check(finite_in(100.0, 700.0))
      ->capture_default_str();
  sub->add_flag("--fixed-ozone", opt->fixed_ozone, "the same total ozone every day (no seasonal cycle)");
  sub->add_option("--seed", opt->seed, "seed of clouds and noise")->check(whole_number_in(0, UINT64_MAX))->capture_default_str();
  sub->add_option("--out", opt->out, "output CSV")->required();
  sub->callback([&run, opt] { run = [opt] { return run_simulate_minutes(*opt); }; });
}

}  // namespace uvdose::cli
