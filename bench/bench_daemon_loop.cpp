// Daemon minute loop benchmark (issue 5): CPU and wall time of one MinuteLoop iteration (median, p99)
// with the default configuration's profiles taken twice (10 profiles), the simulated station polled
// over loopback Modbus TCP, a real SQLite database, and a ManualClock stepped slot by slot.
// `--warm-tables on|off` (issue 28): with the background table warmer or without it. On, each
// minute waits (at most the minute's real 60 s) until the warmer has filled that minute's nodes,
// as a daemon's warmer has a real minute between two iterations; the waits are printed.
#include <sys/resource.h>
#include <time.h>
#include <unistd.h>

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include "station/daemon_config.hpp"
#include "daemon/loop/minute_loop.hpp"
#include "store/store.hpp"
#include "drivers/clock.hpp"
#include "engine/exposure/mannequin_provider.hpp"
#include "common/parse_number.hpp"

namespace {

using namespace uvdose;
using namespace std::chrono;

double thread_cpu_s() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + static_cast<double>(ts.tv_nsec) * 1e-9;
}

// User + system time of every thread of the process (the engine's worker threads included).
double process_cpu_s() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  auto s = [](const timeval& t) { return static_cast<double>(t.tv_sec) + static_cast<double>(t.tv_usec) * 1e-6; };
  return s(u.ru_utime) + s(u.ru_stime);
}

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const auto i = static_cast<std::size_t>(std::min<double>(static_cast<double>(v.size() - 1), p * static_cast<double>(v.size())));
  return v[i];
}

struct Args {
  std::string config = "config/uvdosed.toml";
  std::string resolution;  // empty: the configuration's
  std::string cache_dir = "build/bench/vf-cache";
  std::string start = "2026-06-22T05:00:00Z";  // a Monday: 07:00 CEST, the work profiles are out
  int minutes = 240;
  int warmup_minutes = 0;  // processed before the timed minutes, untimed
  int copies = 2;  // each configured profile this many times (2 x 5 = 10 profiles)
  std::string warm_tables;  // on, off; empty: the configuration's [engine] warm_direct_tables
};

}  // namespace

int main(int argc, char** argv) {
  Args a;
  for (int i = 1; i < argc; ++i) {
    const std::string k = argv[i];
    if (k.rfind("--benchmark", 0) == 0) continue;  // scripts/run-bench passes Google Benchmark flags to all
    if (i + 1 >= argc) {
      std::fprintf(stderr, "%s: %s needs a value\n", argv[0], k.c_str());
      return 2;
    }
    const std::string v = argv[++i];
    if (k == "--config") a.config = v;
    else if (k == "--resolution") a.resolution = v;
    else if (k == "--cache-dir") a.cache_dir = v;
    else if (k == "--start") a.start = v;
    else if (k == "--warm-tables" && (v == "on" || v == "off")) a.warm_tables = v;
    else if (k == "--minutes" || k == "--warmup-minutes" || k == "--copies") {
      const auto n = parse_integer(v, k == "--warmup-minutes" ? 0 : 1, 100000);  // the common parser
      if (!n) {
        std::fprintf(stderr, "%s: %s: %s\n", argv[0], k.c_str(), n.message().c_str());
        return 2;
      }
      (k == "--minutes" ? a.minutes : k == "--copies" ? a.copies : a.warmup_minutes) = static_cast<int>(*n);
    } else {
      std::fprintf(stderr, "usage: %s [--config F] [--resolution R] [--cache-dir D] [--start ISO] [--warmup-minutes W] [--minutes N] [--copies C] [--warm-tables on|off]\n", argv[0]);
      return 2;
    }
  }
  spdlog::set_level(spdlog::level::warn);
  auto config = config::load_daemon_config(a.config);
  if (!config) {
    std::fprintf(stderr, "%s\n", config.message().c_str());
    return 1;
  }
  if (!a.resolution.empty()) config->engine.resolution = a.resolution;
  if (!a.warm_tables.empty()) config->engine.warm_direct_tables = a.warm_tables == "on";
  const auto originals = config->profiles;
  config->profiles.clear();
  for (int c = 0; c < a.copies; ++c)
    for (auto ref : originals) {
      if (c > 0) ref.name.append("_").append(std::to_string(c + 1));
      config->profiles.push_back(std::move(ref));
    }
  const auto dir = std::filesystem::temp_directory_path() / ("uvdose-bench-loop-" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  config->storage.database = (dir / "uvdose.db").string();
  config->http.enabled = false;

  auto store = store::Store::open(config->storage.database);
  if (!store) {
    std::fprintf(stderr, "%s\n", store.message().c_str());
    return 1;
  }
  exposure::MannequinBodySettings body = config::body_settings(*config);
  body.visibility.cache_dir = a.cache_dir;
  auto provider = exposure::mannequin_body_provider(body).value();

  const UtcMillis start = parse_iso8601(a.start).value().utc;
  drivers::ManualClock clock(start);
  daemon::SnapshotBox snapshots;
  const auto t_build = steady_clock::now();
  daemon::MinuteLoop loop(*config, clock, *store, provider, snapshots, nullptr);
  if (auto s = loop.initialize(); !s) {
    std::fprintf(stderr, "%s\n", s.message().c_str());
    return 1;
  }
  const double build_s = duration<double>(steady_clock::now() - t_build).count();
  if (auto s = loop.start_polling(); !s) {
    std::fprintf(stderr, "%s\n", s.message().c_str());
    return 1;
  }

  int slot_s = 60;
  for (const auto& ic : config->instruments) slot_s = std::min(slot_s, static_cast<int>(ic.poll_interval_s));
  std::vector<double> thread_ms, process_ms, wall_ms, warmer_wait_ms;
  long samples = 0, dosed_profile_minutes = 0;
  // The first W minutes run untimed: the direct-beam tables fill as the sun passes new zeniths,
  // so a day of warm-up shows the steady state of a daemon that has run for a while.
  for (int i = 0; i < a.warmup_minutes + a.minutes; ++i) {
    const UtcMillis m = loop.resume_minute();
    // Step virtual time to each slot centre and give the poller thread time to poll: a jump over
    // a whole minute would make it skip the slots it missed, as a real overrun does.
    for (int t = slot_s / 2; t < 60; t += slot_s) {
      clock.set(m + seconds{t});
      std::this_thread::sleep_for(milliseconds(2));
    }
    clock.set(m + seconds{60} + milliseconds(config->loop.close_delay_ms));
    loop.wait_for_samples(seconds(5));
    if (auto* warmer = loop.table_warmer()) {
      // A daemon's warmer works through the real minute before the iteration: here it gets as
      // much of that minute as it needs for this minute's nodes (never more than 60 s).
      const auto w0 = steady_clock::now();
      warmer->wait_ready_through(floor<seconds>(m), seconds(60));
      if (i >= a.warmup_minutes) warmer_wait_ms.push_back(duration<double, std::milli>(steady_clock::now() - w0).count());
    }
    // Only process_next_minute is timed: the iteration the daemon's histogram measures.
    const double c0 = thread_cpu_s(), p0 = process_cpu_s();
    const auto w0 = steady_clock::now();
    loop.process_next_minute();
    if (i < a.warmup_minutes) continue;
    wall_ms.push_back(duration<double, std::milli>(steady_clock::now() - w0).count());
    thread_ms.push_back((thread_cpu_s() - c0) * 1e3);
    process_ms.push_back((process_cpu_s() - p0) * 1e3);
    const auto snap = loop.snapshot();
    if (snap->minute) samples += snap->minute->sample_count;
    for (const auto& p : snap->profiles) dosed_profile_minutes += p.outdoors;
  }
  const auto snap = loop.snapshot();
  std::printf("## Daemon minute loop iteration\n\n");
  std::printf("config %s, %zu profiles, resolution %s, directions %d, engine threads %d; %d minutes from %s; "
              "bodies built (or loaded from the cache) in %.1f s; timed after %d untimed minutes\n",
              a.config.c_str(), config->profiles.size(), config->engine.resolution.c_str(), config->engine.directions,
              config->engine.threads, a.minutes, a.start.c_str(), build_s, a.warmup_minutes);
  std::printf("samples per minute %.2f (of %d slots); profile-minutes outdoors %ld of %ld\n\n",
              static_cast<double>(samples) / a.minutes, 60 / slot_s, dosed_profile_minutes,
              static_cast<long>(a.minutes) * static_cast<long>(config->profiles.size()));
  std::printf("| per iteration | median (ms) | p99 (ms) | max (ms) | mean (ms) |\n|---|---:|---:|---:|---:|\n");
  auto row = [](const char* what, const std::vector<double>& v) {
    double sum = 0;
    for (double x : v) sum += x;
    std::printf("| %s | %.2f | %.2f | %.2f | %.2f |\n", what, percentile(v, 0.5), percentile(v, 0.99),
                *std::max_element(v.begin(), v.end()), sum / static_cast<double>(v.size()));
  };
  row("loop thread CPU (CLOCK_THREAD_CPUTIME_ID)", thread_ms);
  row("process CPU, all threads (getrusage)", process_ms);
  row("wall", wall_ms);
  // The cold start's goal (issue 28): p99 from the first minute within twice the warm p99.
  auto head = [](const std::vector<double>& v, std::size_t n) { return std::vector<double>(v.begin(), v.begin() + std::min(n, v.size())); };
  std::printf("\n| loop thread CPU | first minute (ms) | p99 first hour (ms) | p99 first 10 min (ms) |\n|---|---:|---:|---:|\n");
  std::printf("| warm tables %s | %.2f | %.2f | %.2f |\n", config->engine.warm_direct_tables ? "on" : "off", thread_ms.front(),
              percentile(head(thread_ms, 60), 0.99), percentile(head(thread_ms, 10), 0.99));
  std::printf("| wall | %.2f | %.2f | %.2f |\n", wall_ms.front(), percentile(head(wall_ms, 60), 0.99),
              percentile(head(wall_ms, 10), 0.99));
  if (auto* warmer = loop.table_warmer()) {
    const auto c = warmer->counts();
    double total = 0;
    for (double x : warmer_wait_ms) total += x;
    std::printf("\ntable warmer: %zu nodes planned, %zu filled by it (%d irradiance calls); waited for it before the "
                "first minute %.0f ms, at most %.0f ms before any minute, %.1f s in all\n",
                c.planned, c.filled, c.irradiance_calls, warmer_wait_ms.empty() ? 0.0 : warmer_wait_ms.front(),
                warmer_wait_ms.empty() ? 0.0 : *std::max_element(warmer_wait_ms.begin(), warmer_wait_ms.end()), total / 1e3);
  }
  std::printf("\nsnapshot histogram: %llu iterations, mean %.2f ms wall (uvdose_loop_duration_seconds)\n",
              static_cast<unsigned long long>(snap->loop_duration_count),
              snap->loop_duration_count ? 1e3 * snap->loop_duration_sum_s / static_cast<double>(snap->loop_duration_count) : 0.0);
  std::error_code ec;
  std::filesystem::remove_all(dir, ec);
  return 0;
}
