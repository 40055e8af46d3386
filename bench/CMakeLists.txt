# Benchmarks (Google Benchmark): `make bench`; results go to docs/performance.md.
find_package(benchmark REQUIRED)
add_executable(bench_solar bench_solar.cpp)
target_link_libraries(bench_solar PRIVATE uvdose_engine benchmark::benchmark)
