// Poll latency (median, p99) and CPU per poll of the Modbus TCP (loopback) and Modbus RTU (pty)
// drivers, and the serial line driver (pty), against the in-process simulator; results go to
// docs/performance.md (## Drivers).
#include <benchmark/benchmark.h>

#include <time.h>

#include <algorithm>
#include <chrono>
#include <vector>

#include "drivers/modbus_instrument.hpp"
#include "drivers/serial_instrument.hpp"
#include "drivers/sim/servers.hpp"
#include "drivers/sim/station.hpp"

namespace {

using namespace uvdose;
using namespace uvdose::drivers;

double cpu_s(clockid_t id) {
  timespec ts{};
  clock_gettime(id, &ts);
  return static_cast<double>(ts.tv_sec) + static_cast<double>(ts.tv_nsec) * 1e-9;
}

// Runs polls, one per iteration, and reports latency percentiles and CPU per poll: the polling
// thread alone (the driver's cost) and the whole process (driver + simulator thread).
void run_polls(benchmark::State& state, Instrument& instrument, ManualClock& clock) {
  std::vector<double> latency_us;
  latency_us.reserve(100000);
  std::size_t failures = 0;
  const double thread0 = cpu_s(CLOCK_THREAD_CPUTIME_ID), process0 = cpu_s(CLOCK_PROCESS_CPUTIME_ID);
  for (auto _ : state) {
    clock.advance(std::chrono::seconds(1));
    const auto t0 = std::chrono::steady_clock::now();
    const Reading r = instrument.poll();
    latency_us.push_back(std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count());
    for (const auto& c : r.channels) failures += c.status != ChannelStatus::ok;
    benchmark::DoNotOptimize(r);
  }
  const double n = static_cast<double>(latency_us.size());
  const double thread_cpu = cpu_s(CLOCK_THREAD_CPUTIME_ID) - thread0;
  const double process_cpu = cpu_s(CLOCK_PROCESS_CPUTIME_ID) - process0;
  std::sort(latency_us.begin(), latency_us.end());
  auto pct = [&](double p) { return latency_us[std::min(latency_us.size() - 1, static_cast<std::size_t>(p * n))]; };
  state.counters["median_us"] = pct(0.5);
  state.counters["p99_us"] = pct(0.99);
  state.counters["driver_cpu_us_per_poll"] = thread_cpu / n * 1e6;
  state.counters["process_cpu_us_per_poll"] = process_cpu / n * 1e6;
  state.counters["failed_channels"] = static_cast<double>(failures);
}

ModbusInstrumentConfig modbus_config() {
  ModbusInstrumentConfig c;
  c.common.name = "bench";
  c.common.timeout_ms = 1000;
  c.channels = sim::register_map_channels();  // 8 registers + temperature: one request
  c.temperature = sim::register_map_temperature();
  return c;
}

void BM_ModbusTcpPoll(benchmark::State& state) {
  ManualClock clock(parse_iso8601("2024-06-21T10:00:00Z")->utc);
  sim::Station station({}, clock);
  auto server = sim::ModbusTcpServer::start(station, {"127.0.0.1", 0}).value();
  auto config = modbus_config();
  config.transport = ModbusTcpTransport{"127.0.0.1", server->port()};
  ModbusInstrument instrument(config, clock);
  instrument.poll();  // connect outside the timing
  run_polls(state, instrument, clock);
}
BENCHMARK(BM_ModbusTcpPoll)->Iterations(5000)->Unit(benchmark::kMicrosecond);

void BM_ModbusRtuPollOverPty(benchmark::State& state) {
  ManualClock clock(parse_iso8601("2024-06-21T10:00:00Z")->utc);
  sim::Station station({}, clock);
  auto server = sim::ModbusRtuServer::start(station, {}).value();
  auto config = modbus_config();
  config.transport = ModbusRtuTransport{SerialLineSettings{server->endpoint(), 115200, 'N', 8, 1}};
  ModbusInstrument instrument(config, clock);
  instrument.poll();
  run_polls(state, instrument, clock);
}
BENCHMARK(BM_ModbusRtuPollOverPty)->Iterations(2000)->Unit(benchmark::kMicrosecond);

void BM_SerialLinePollOverPty(benchmark::State& state) {
  ManualClock clock(parse_iso8601("2024-06-21T10:00:00Z")->utc);
  sim::Station station({}, clock);
  auto server = sim::LineServer::start(station, {}).value();
  SerialInstrumentConfig config;
  config.common.name = "bench";
  config.common.timeout_ms = 1000;
  config.line.device = server->endpoint();
  config.line.baud = 115200;
  config.channels = sim::default_dialect_channels();
  config.temperature = sim::default_dialect_temperature();
  SerialInstrument instrument(config, clock);
  instrument.poll();
  run_polls(state, instrument, clock);
}
BENCHMARK(BM_SerialLinePollOverPty)->Iterations(2000)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
