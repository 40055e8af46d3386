// Exposure minute benchmarks (issue 3): one profile's full minute update (K = 16 random bearings,
// midday summer sun, direct + diffuse + reflected) on the built-in mannequin, the DESIGN.md section 4
// shortcuts, the cost of the uncertainty budget on a daemon minute, and the dose error of K bearings
// and N view-factor directions against run time.
#include <benchmark/benchmark.h>
#include <time.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <date/date.h>

#include "drivers/sim/uv_model.hpp"
#include "common/time.hpp"
#include "engine/exposure/mannequin_provider.hpp"
#include "engine/exposure/profile_exposure.hpp"
#include "engine/pipeline/minute_budget.hpp"
#include "engine/profile/profile.hpp"
#include "engine/sky/sky_model.hpp"
#include "engine/solar/spa.hpp"

namespace {

using namespace uvdose;
using namespace std::chrono;

// Payerne, as config/uvdosed.toml.
const solar::Observer kPayerne{46.8123, 6.9422, 491, 955, 9};
// Midday of the summer solstice in Payerne: 11:30 UTC is 13:30 CEST, close to solar noon (~11:33 UTC).
const sys_seconds kMiddayMinute = date::sys_days{date::year{2026} / 6 / 21} + hours{11} + minutes{30};
const sys_seconds kNightMinute = date::sys_days{date::year{2026} / 6 / 21} + hours{0} + minutes{30};

std::string vf_cache_dir = "build/bench/vf-cache";

// A profile outdoors all day in one posture, turning at random over `bearings` bearings.
profile::Profile all_day_profile(int bearings) {
  const std::string toml = "name = \"bench K=" + std::to_string(bearings) +
                           "\"\ntimezone = \"UTC\"\nskin_type = 2\n[[period]]\nstart = \"00:00\"\nend = \"24:00\"\n"
                           "posture = \"standing\"\norientation = { mode = \"random\", bearings = " +
                           std::to_string(bearings) + " }\n";
  return profile::parse_profile(toml, "bench_profile.toml").value();
}

exposure::BodyProvider mannequin(const std::string& resolution, int directions, bool shortcuts, bool cache = true) {
  exposure::MannequinBodySettings s;
  s.resolution = resolution;
  s.visibility.directions = directions;
  s.visibility.threads = 1;  // the goal is per core
  s.visibility.cache_dir = cache ? vf_cache_dir : "";
  s.visibility.shortcuts = shortcuts;
  return exposure::mannequin_body_provider(s).value();
}

// Bodies are built once per (resolution, shortcuts) and shared by every benchmark that needs them.
exposure::BodyProvider& shared_provider(const std::string& resolution, bool shortcuts) {
  static std::map<std::string, exposure::BodyProvider> providers;
  const std::string key = resolution + (shortcuts ? "+" : "-");
  auto it = providers.find(key);
  if (it == providers.end()) it = providers.emplace(key, mannequin(resolution, 128, shortcuts)).first;
  return it->second;
}

// The station's clear-sky model (no clouds, no sensor noise) split into the three components.
exposure::MinuteInput clear_sky_minute(sys_seconds minute_start) {
  drivers::sim::UvModelConfig cfg;
  cfg.cloudiness = 0;
  cfg.noise_fraction = 0;
  cfg.noise_floor_wm2 = 0;
  cfg.dark_offset_wm2 = 0;
  const drivers::sim::UvModel model(cfg);
  const UtcMillis middle = UtcMillis(minute_start + seconds{30});
  const auto s = model.sample(middle);
  const auto sun = solar::sun_direction(to_unix_seconds(middle), kPayerne);
  exposure::MinuteInput in;
  in.minute_start_utc = minute_start;
  in.sun = {sun.zenith_deg, sun.azimuth_deg};
  in.components.global_wm2 = s.global_wm2;
  in.components.diffuse_wm2 = s.diffuse_wm2;
  in.components.direct_normal_wm2 = sun.zenith_deg < 90 ? s.direct_normal_wm2 : 0.0;
  in.components.reflected_wm2 = s.reflected_wm2;
  return in;
}

enum class Case { midday, midday_no_shortcuts, midday_table, overcast_no_direct, night };

// One minute's add_minute, as the daemon calls it (per-zone increments reported). Each iteration
// processes the next minute, so the random bearing offsets vary as they do in a real run.
// `sky_model`: the diffuse sky (issue 23 item 4: the anisotropic minute within 20 % of the isotropic).
void BM_MinuteUpdate(benchmark::State& state, std::string resolution, int bearings, Case which,
                     sky::SkyModel sky_model) {
  const bool shortcuts = which != Case::midday_no_shortcuts;
  const double table_step_deg = which == Case::midday_table ? exposure::kDefaultDirectTableStepDeg : 0.0;
  auto pe = exposure::ProfileExposure::create(
                all_day_profile(bearings), shared_provider(resolution, shortcuts),
                {.shortcuts = shortcuts, .direct_table_step_deg = table_step_deg, .sky_model = sky_model})
                .value();
  auto acc = pe.new_accumulator();
  exposure::MinuteInput in = clear_sky_minute(which == Case::night ? kNightMinute : kMiddayMinute);
  if (which == Case::night) in.components = {};  // after clipping the dark offset: no light at all
  if (which == Case::overcast_no_direct) {
    // A thick overcast: all of global is diffuse, E_b = 0.
    in.components.diffuse_wm2 = in.components.global_wm2;
    in.components.direct_normal_wm2 = 0;
  }
  const sys_seconds first = in.minute_start_utc;
  // The table's two nodes for this zenith are filled once, outside the timing: this is the warm
  // minute of a table that has seen the zenith before (the fills are counted in the day tables).
  if (which == Case::midday_table) pe.add_minute(in, acc);
  long minute = 0, calls = 0;
  for (auto _ : state) {
    in.minute_start_utc = first + minutes{minute++ % 60};
    const auto outcome = pe.add_minute(in, acc);
    calls += outcome.irradiance_calls;
    benchmark::DoNotOptimize(outcome.zone_increments.data());
  }
  state.counters["vertices"] = static_cast<double>(acc.vertex_count());
  state.counters["irr_calls"] = static_cast<double>(calls) / static_cast<double>(std::max<long>(minute, 1));
  state.counters["zenith_deg"] = in.sun.zenith_deg;
}

// uvdosed's minute of one profile with its uncertainty budget on or off (issue 24): add_minute with
// the direct tables (the daemon's default), then every zone's dose as the loop reads them for its
// daily rows; with `budget`, also the minute's budget terms (pipeline::add_to_day_budget) and
// each zone's U95 from the day's budget, as MinuteLoop::add_to_profiles does.
void BM_DaemonMinuteBudget(benchmark::State& state, std::string resolution, bool budget) {
  const profile::Profile prof = all_day_profile(16);
  auto pe = exposure::ProfileExposure::create(prof, shared_provider(resolution, true),
                                              {.direct_table_step_deg = exposure::kDefaultDirectTableStepDeg})
                .value();
  auto acc = pe.new_accumulator();
  exposure::MinuteInput in = clear_sky_minute(kMiddayMinute);
  pipeline::PreparedMinute prepared;
  prepared.sun.zenith_deg = in.sun.zenith_deg;
  prepared.sun.azimuth_deg = in.sun.azimuth_deg;
  prepared.components = in.components;
  dose::DayBudget day_budget{dose::UncertaintySettings{}};
  const sys_seconds first = in.minute_start_utc;
  pe.add_minute(in, acc);  // the table's nodes for this zenith, outside the timing
  long minute = 0;
  double sum = 0;
  for (auto _ : state) {
    in.minute_start_utc = prepared.minute_start_utc = first + minutes{minute++ % 60};
    const auto outcome = pe.add_minute(in, acc);
    if (budget) pipeline::add_to_day_budget(day_budget, prepared, prof, outcome.period, 0.03);
    for (const auto& z : acc.all_zone_doses()) {
      sum += z.mean.total_jm2();
      if (budget) sum += day_budget.zone(z.mean).U95_jm2();
    }
    benchmark::DoNotOptimize(sum);
  }
  state.counters["vertices"] = static_cast<double>(acc.vertex_count());
}

// ---- error against run time -------------------------------------------------------------------

// One sunny day (solstice, clear sky) sampled every 15 minutes from sunrise to sunset; each sampled
// minute stands for 15 (every configuration sees the same minutes, so the sampling cancels in the
// differences below).
constexpr int kSampleStepMin = 15;
std::vector<exposure::MinuteInput> sunny_day() {
  std::vector<exposure::MinuteInput> out;
  const sys_seconds day = date::sys_days{date::year{2026} / 6 / 21};
  for (int m = 0; m < 1440; m += kSampleStepMin) {
    auto in = clear_sky_minute(day + minutes{m});
    if (in.sun.zenith_deg < 90) out.push_back(in);
  }
  return out;
}

double thread_cpu_s() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + static_cast<double>(ts.tv_nsec) * 1e-9;
}

struct DayRun {
  std::vector<double> zone_total_jm2;  // the day's area-weighted mean dose per zone
  double ms_per_minute = 0;            // mean add_minute CPU time, one thread
};

DayRun run_day(exposure::ProfileExposure& pe, const std::vector<exposure::MinuteInput>& day) {
  auto acc = pe.new_accumulator();
  // CPU time of this thread (the bodies use one thread): a shared, loaded machine inflates wall time.
  const double t0 = thread_cpu_s();
  for (const auto& m : day) pe.add_minute(m, acc);
  DayRun r;
  r.ms_per_minute = 1e3 * (thread_cpu_s() - t0) / static_cast<double>(day.size());
  for (const auto& z : acc.all_zone_doses()) r.zone_total_jm2.push_back(z.mean.total_jm2() * kSampleStepMin);
  return r;
}

struct ZoneError {
  double rms_jm2, rms_relative, max_relative;
};
ZoneError zone_error(const DayRun& a, const DayRun& ref) {
  ZoneError e{0, 0, 0};
  std::size_t counted = 0;
  for (std::size_t z = 0; z < ref.zone_total_jm2.size(); ++z) {
    const double d = a.zone_total_jm2[z] - ref.zone_total_jm2[z];
    e.rms_jm2 += d * d;
    if (ref.zone_total_jm2[z] > 0) {
      const double rel = d / ref.zone_total_jm2[z];
      e.rms_relative += rel * rel;
      e.max_relative = std::max(e.max_relative, std::abs(rel));
      ++counted;
    }
  }
  e.rms_jm2 = std::sqrt(e.rms_jm2 / static_cast<double>(ref.zone_total_jm2.size()));
  e.rms_relative = std::sqrt(e.rms_relative / static_cast<double>(std::max<std::size_t>(counted, 1)));
  return e;
}

void error_against_run_time(const std::string& resolution) {
  const auto day = sunny_day();
  std::printf("\n### Dose error against run time: %s mannequin, one sunny day (%zu minutes sampled, every %d min)\n\n",
              resolution.c_str(), day.size(), kSampleStepMin);
  // Bearings: view factors fixed at N = 128 (the default configuration).
  auto& provider = shared_provider(resolution, true);
  auto make = [&](int k, exposure::BodyProvider& p) {
    return exposure::ProfileExposure::create(all_day_profile(k), p).value();
  };
  auto ref_pe = make(128, provider);
  const DayRun ref = run_day(ref_pe, day);
  double ref_day_mean = 0;
  for (double v : ref.zone_total_jm2) ref_day_mean += v;
  ref_day_mean /= static_cast<double>(ref.zone_total_jm2.size());
  std::printf("Reference K = 128 bearings: %.2f CPU ms per minute update; zone day doses average %.0f J/m2.\n\n",
              ref.ms_per_minute, ref_day_mean);
  std::printf("| bearings K | CPU ms per minute update (1 thread) | RMS over zones (J/m2/day) | RMS relative | max relative |\n");
  std::printf("|---:|---:|---:|---:|---:|\n");
  for (int k : {4, 8, 16, 32}) {
    auto pe = make(k, provider);
    const DayRun r = run_day(pe, day);
    const ZoneError e = zone_error(r, ref);
    std::printf("| %d | %.2f | %.2f | %.3f %% | %.3f %% |\n", k, r.ms_per_minute, e.rms_jm2, 100 * e.rms_relative,
                100 * e.max_relative);
  }
  // Directions: K = 16 fixed; the cost of N is the view-factor computation once per posture
  // (then cached on disk), not the minute update.
  std::printf("\n| directions N | view factors, CPU s (1 thread, uncached) | CPU ms per minute update | RMS over zones (J/m2/day) | RMS relative | max relative |\n");
  std::printf("|---:|---:|---:|---:|---:|---:|\n");
  std::map<int, DayRun> runs;
  std::map<int, double> build_s;
  for (int n : {1024, 64, 128, 256}) {
    auto p = mannequin(resolution, n, true, /*cache=*/false);
    const double t0 = thread_cpu_s();
    auto pe = make(16, p);  // builds the posed body: mesh, scene, view factors
    build_s[n] = thread_cpu_s() - t0;
    runs[n] = run_day(pe, day);
  }
  for (int n : {64, 128, 256, 1024}) {
    const ZoneError e = zone_error(runs[n], runs[1024]);
    std::printf("| %d%s | %.2f | %.2f | %.2f | %.3f %% | %.3f %% |\n", n, n == 1024 ? " (reference)" : "", build_s[n],
                runs[n].ms_per_minute, e.rms_jm2, 100 * e.rms_relative, 100 * e.max_relative);
  }

  // Direct-beam tables (K = 16, N = 128): the day once with empty tables (every node filled on the
  // way: the cost of a first day) and once more with the same tables (warm: every later day whose
  // sun stays within zeniths already seen), against the same K = 128 exact reference.
  std::printf("\n| direct table step | table memory (MiB) | CPU ms per minute, first day | CPU ms per minute, warm | RMS over zones (J/m2/day) | RMS relative | max relative |\n");
  std::printf("|---|---:|---:|---:|---:|---:|---:|\n");
  for (double step : {0.0, 0.25, 0.5, 1.0, 2.0}) {
    auto pe = exposure::ProfileExposure::create(all_day_profile(16), provider, {.direct_table_step_deg = step}).value();
    const DayRun first = run_day(pe, day);
    const DayRun warm = run_day(pe, day);
    const ZoneError e = zone_error(warm, ref);
    std::printf("| %s | %s | %.3f | %.3f | %.2f | %.3f %% | %.3f %% |\n",
                step == 0 ? "none (K = 16 casts per minute)" : (std::to_string(step).substr(0, 4) + " deg").c_str(),
                step == 0 ? "-" : std::to_string(pe.direct_table_bytes() / 1048576.0).substr(0, 5).c_str(),
                first.ms_per_minute, warm.ms_per_minute, e.rms_jm2, 100 * e.rms_relative, 100 * e.max_relative);
  }
  std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
  // --vf-cache DIR: where view factors are cached (the bench build's own by default).
  std::vector<char*> args;
  for (int i = 0; i < argc; ++i) {
    if (std::string(argv[i]) == "--vf-cache" && i + 1 < argc) {
      vf_cache_dir = argv[++i];
      continue;
    }
    args.push_back(argv[i]);
  }
  bool tables = true;
  for (char* a : args)
    if (std::string(a).rfind("--benchmark_filter", 0) == 0) tables = false;  // a filtered run: timings only
  for (const char* res : {"standard", "medium", "coarse"}) {
    const std::string r = res;
    benchmark::RegisterBenchmark(("minute_update/" + r + "/K16/midday").c_str(), BM_MinuteUpdate, r, 16, Case::midday, sky::SkyModel::isotropic)
        ->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime();
    benchmark::RegisterBenchmark(("minute_update/" + r + "/K16/midday_no_shortcuts").c_str(), BM_MinuteUpdate, r, 16,
                                 Case::midday_no_shortcuts, sky::SkyModel::isotropic)
        ->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime();
    benchmark::RegisterBenchmark(("minute_update/" + r + "/K16/midday_direct_table").c_str(), BM_MinuteUpdate, r, 16,
                                 Case::midday_table, sky::SkyModel::isotropic)
        ->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime();
    benchmark::RegisterBenchmark(("minute_update/" + r + "/K16/midday/brunger_hooper").c_str(), BM_MinuteUpdate, r, 16,
                                 Case::midday, sky::SkyModel::brunger_hooper)
        ->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime();
    benchmark::RegisterBenchmark(("minute_update/" + r + "/K16/midday_direct_table/brunger_hooper").c_str(), BM_MinuteUpdate,
                                 r, 16, Case::midday_table, sky::SkyModel::brunger_hooper)
        ->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime();
    benchmark::RegisterBenchmark(("minute_update/" + r + "/K16/overcast_Eb0").c_str(), BM_MinuteUpdate, r, 16,
                                 Case::overcast_no_direct, sky::SkyModel::isotropic)
        ->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime();
    benchmark::RegisterBenchmark(("minute_update/" + r + "/K16/night").c_str(), BM_MinuteUpdate, r, 16, Case::night, sky::SkyModel::isotropic)
        ->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime();
  }
  for (const char* res : {"standard", "coarse"})
    for (bool budget : {false, true})
      benchmark::RegisterBenchmark(("daemon_minute/" + std::string(res) + (budget ? "/uncertainty_on" : "/uncertainty_off")).c_str(),
                                   BM_DaemonMinuteBudget, std::string(res), budget)
          ->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime();
  int n = static_cast<int>(args.size());
  benchmark::Initialize(&n, args.data());
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  if (tables) error_against_run_time("standard");
  return 0;
}
