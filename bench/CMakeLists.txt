# Benchmarks (Google Benchmark): `make bench`; results go to docs/performance.md.
find_package(benchmark REQUIRED)
add_executable(bench_solar bench_solar.cpp)
target_link_libraries(bench_solar PRIVATE uvdose_engine benchmark::benchmark)

# Exposure geometry (issue 3): view-factor error against run time, direct visibility throughput.
add_executable(bench_geometry bench_geometry.cpp)
target_link_libraries(bench_geometry PRIVATE uvdose_engine)
# Instrument drivers against the in-process simulator (issue 4).
add_executable(bench_drivers bench_drivers.cpp)
target_link_libraries(bench_drivers PRIVATE uvdose_drivers benchmark::benchmark)

# Renders (issue 3, item 9): one 400x800 view of the 20k-vertex mannequin, PNG, render_dose_png.
add_executable(bench_render bench_render.cpp)
target_link_libraries(bench_render PRIVATE uvdose_engine)
