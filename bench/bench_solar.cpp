// SPA throughput on one core: positions per second, with and without rise/transit/set.
#include <benchmark/benchmark.h>

#include "engine/solar/spa.hpp"

namespace {

using namespace uvdose::solar;

Observer payerne() {
  Observer o;
  o.latitude_deg = 46.8123;
  o.longitude_deg = 6.9422;
  o.elevation_m = 491;
  return o;
}

void BM_SpaPosition(benchmark::State& state) {
  const Observer o = payerne();
  double t = 1718964000.0;  // 2024-06-21T10:00:00Z
  for (auto _ : state) {
    benchmark::DoNotOptimize(solar_position(t, o));
    t += 60.0;
  }
  state.counters["positions_per_s"] = benchmark::Counter(double(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_SpaPosition);

void BM_SunDirection(benchmark::State& state) {
  const Observer o = payerne();
  double t = 1718964000.0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(sun_direction(t, o));
    t += 60.0;
  }
  state.counters["positions_per_s"] = benchmark::Counter(double(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_SunDirection);

void BM_SpaPositionWithRiseTransitSet(benchmark::State& state) {
  const Observer o = payerne();
  double t = 1718964000.0;
  int day = 1;
  for (auto _ : state) {
    benchmark::DoNotOptimize(solar_position(t, o));
    benchmark::DoNotOptimize(sun_events(2024, 6, day, 2.0, o));
    t += 60.0;
    day = day % 28 + 1;
  }
  state.counters["positions_per_s"] = benchmark::Counter(double(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_SpaPositionWithRiseTransitSet);

}  // namespace

BENCHMARK_MAIN();
