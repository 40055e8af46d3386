# Benchmarks (Google Benchmark): `make bench`; results go to docs/performance.md.
find_package(benchmark REQUIRED)
add_executable(bench_solar bench_solar.cpp)
target_link_libraries(bench_solar PRIVATE uvdose_engine benchmark::benchmark)
# Instrument drivers against the in-process simulator (issue 4).
add_executable(bench_drivers bench_drivers.cpp)
target_link_libraries(bench_drivers PRIVATE uvdose_drivers benchmark::benchmark)
