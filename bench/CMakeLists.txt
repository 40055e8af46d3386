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

# Exposure minute and year, daemon loop (issues 3 and 5): docs/performance.md "Exposure minute and
# year" and "Daemon".
add_executable(bench_exposure bench_exposure.cpp)
target_link_libraries(bench_exposure PRIVATE uvdose_engine uvdose_drivers benchmark::benchmark)
add_executable(bench_expose_year bench_expose_year.cpp)
target_link_libraries(bench_expose_year PRIVATE uvdose_drivers fmt::fmt)
target_compile_definitions(bench_expose_year PRIVATE UVDOSE_CLI_PATH="$<TARGET_FILE:uvdose>")
add_dependencies(bench_expose_year uvdose uvdosed)
add_executable(bench_daemon_loop bench_daemon_loop.cpp)
target_link_libraries(bench_daemon_loop PRIVATE uvdose_daemon)
# Station archives (issue 15): each reader's records per second on one core, and a decade of
# minutes through `uvdose expose` (--decade): docs/performance.md "Station archives".
add_executable(bench_archives bench_archives.cpp)
target_link_libraries(bench_archives PRIVATE uvdose_archive uvdose_drivers fmt::fmt)
target_compile_definitions(bench_archives PRIVATE UVDOSE_CLI_PATH="$<TARGET_FILE:uvdose>")
add_dependencies(bench_archives uvdose)
# Dose replay of a stored day (issue 14: the viewer's time slider, `uvdose import --doses`):
# docs/performance.md "Dose replay of a stored day".
add_executable(bench_day_replay bench_day_replay.cpp)
target_link_libraries(bench_day_replay PRIVATE uvdose_daemon)
# Hemisphere-ray casts (issue 28, item 2): the view factors' rays through each Embree entry point,
# bit-compared with compute_view_factors: docs/performance.md "Hemisphere rays: streams, packets or
# single rays".
add_executable(bench_view_factor_casts bench_view_factor_casts.cpp)
target_link_libraries(bench_view_factor_casts PRIVATE uvdose_engine)
