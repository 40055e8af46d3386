# Test suite: one GoogleTest executable per room of the source (tests/<room>/ mirrors <room>/),
# process tests of the programs, and the fuzz corpora replayed under ASan (tests/fuzz).
# Labels: `unit` (GoogleTest cases and corpus replays: `make check`), `process` (programs as
# processes over pseudo-terminals, loopback TCP and real files), `serial` (tests that want the
# machine to themselves: a load, a Slurm cluster; run one at a time), `quiet` (no other CPU-bound
# test beside them: a browser, kill -9 timings), `waits` (mostly asleep on a real or slow clock).
#
# CPU slots: ctest runs more tests than there are cores (Makefile's TEST_JOBS), but a test that
# computes takes one slot of the `cpus` resource (ctest-resources.json, one slot per core: the
# test preset's resource spec), so at most one per core computes at a time; the `waits` tests take
# none and run beside them, and the `quiet` ones take every slot. Measured (docs/performance.md,
# "The test loop"): the waiting tests use 3 to 10 % of a core over their wall time.
cmake_host_system_information(RESULT uvdose_test_cpus QUERY NUMBER_OF_LOGICAL_CORES)
file(WRITE ${CMAKE_BINARY_DIR}/ctest-resources.json
  "{\"version\": {\"major\": 1, \"minor\": 0},\n"
  " \"local\": [{\"cpus\": [{\"id\": \"0\", \"slots\": ${uvdose_test_cpus}}]}]}\n")
set(uvdose_one_cpu "cpus:1")
set(uvdose_every_cpu "cpus:${uvdose_test_cpus}")
find_package(GTest REQUIRED)
find_package(assimp REQUIRED)  # the render tests read back the PLY files they write
include(GoogleTest)

# uvdose_gtest(NAME SOURCES src... LIBS lib... [TIMEOUT s] [ENVIRONMENT var=value...]): a room's
# GoogleTest executable, each case a ctest test labelled `unit`.
function(uvdose_gtest name)
  cmake_parse_arguments(T "" "TIMEOUT" "SOURCES;LIBS;ENVIRONMENT" ${ARGN})
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 120)
  endif()
  add_executable(${name} ${T_SOURCES})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  # The precompiled header brings spdlog and fmt into every test unit: link them everywhere.
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest_main spdlog::spdlog fmt::fmt nlohmann_json::nlohmann_json)
  target_compile_definitions(${name} PRIVATE UVDOSE_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data"
                             UVDOSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                             UVDOSE_ARTEFACT_DIR="${CMAKE_BINARY_DIR}/artefacts")
  target_precompile_headers(${name} REUSE_FROM uvdose_test_pch)
  target_compile_options(${name} PRIVATE ${uvdose_test_code_flags})
  if(T_ENVIRONMENT)
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS unit TIMEOUT ${T_TIMEOUT}
                         RESOURCE_GROUPS ${uvdose_one_cpu} ENVIRONMENT "${T_ENVIRONMENT}")
  else()
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS unit TIMEOUT ${T_TIMEOUT}
                         RESOURCE_GROUPS ${uvdose_one_cpu})
  endif()
endfunction()

# The test code itself (not the libraries it tests, which keep the tree's -O1) is compiled at -O0
# in the fast test tree: it is mostly GoogleTest macros and fixtures, where the optimiser spends
# about half of each unit's compile time for no run time the suite can see (docs/performance.md,
# "The test loop"). The precompiled header must be built with the same -O as its users.
set(uvdose_test_code_flags "")
if(UVDOSE_FAST_TEST_BUILD)
  set(uvdose_test_code_flags -O0)
endif()

# The heavy headers of the tests, compiled once and shared by every test executable.
add_library(uvdose_test_pch OBJECT pch/test_pch.cpp)
target_compile_options(uvdose_test_pch PRIVATE ${uvdose_test_code_flags})
target_link_libraries(uvdose_test_pch PRIVATE GTest::gtest nlohmann_json::nlohmann_json spdlog::spdlog fmt::fmt)
target_compile_definitions(uvdose_test_pch PRIVATE UVDOSE_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data"
                           UVDOSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                           UVDOSE_ARTEFACT_DIR="${CMAKE_BINARY_DIR}/artefacts")
target_precompile_headers(uvdose_test_pch PRIVATE <gtest/gtest.h> <nlohmann/json.hpp> <spdlog/spdlog.h>
  <filesystem> <string> <vector> <map> <chrono> <functional>)

# uvdose_process_test(NAME TIMEOUT s [SERIAL|QUIET|WAITS] [COST s] COMMAND ...): a program run as
# a process, taking one CPU slot unless it is SERIAL (alone), QUIET (every slot) or WAITS (none).
# COST: its measured seconds, so that a fresh tree (no CTestCostData yet) starts the long ones first.
function(uvdose_process_test name)
  cmake_parse_arguments(T "SERIAL;QUIET;WAITS" "TIMEOUT;COST" "COMMAND" ${ARGN})
  add_test(NAME ${name} COMMAND ${T_COMMAND})
  set_tests_properties(${name} PROPERTIES TIMEOUT ${T_TIMEOUT})
  if(T_SERIAL)
    set_tests_properties(${name} PROPERTIES LABELS "process;serial" RUN_SERIAL TRUE)
  elseif(T_QUIET)
    set_tests_properties(${name} PROPERTIES LABELS "process;quiet" RESOURCE_GROUPS ${uvdose_every_cpu})
  elseif(T_WAITS)
    set_tests_properties(${name} PROPERTIES LABELS "process;waits")
  else()
    set_tests_properties(${name} PROPERTIES LABELS process RESOURCE_GROUPS ${uvdose_one_cpu})
  endif()
  if(T_COST)
    set_tests_properties(${name} PROPERTIES COST ${T_COST})
  endif()
endfunction()

set(py /usr/bin/python3)
set(uvdose_bin $<TARGET_FILE:uvdose>)
set(uvdosed_bin $<TARGET_FILE:uvdosed>)

# --- common/ ---
uvdose_gtest(common_tests LIBS uvdose_common SOURCES
  common/time_test.cpp
  common/time_zone_test.cpp
  common/toml_reader_test.cpp
  common/parallel_test.cpp
  common/atomic_file_test.cpp
  common/parse_number_test.cpp
)

# --- engine/: the sun, sky components, profiles, dose, meshes and bodies, visibility, the
# posed body, the minute pipeline and renders ---
uvdose_gtest(engine_tests LIBS uvdose_engine assimp::assimp SOURCES
  engine/solar/spa_test.cpp
  engine/solar/spa_reference_test.cpp
  engine/solar/spa_extremes_test.cpp
  engine/solar/delta_t_test.cpp
  engine/sky/derive_test.cpp
  engine/sky/clear_sky_test.cpp engine/sky/closure_test.cpp engine/sky/direct_bound_property_test.cpp
  engine/sky/sky_model_test.cpp
  engine/exposure/anisotropic_sky_test.cpp
  engine/profile/profile_test.cpp
  engine/dose/accumulator_test.cpp
  engine/dose/dose_text_test.cpp
  engine/dose/ambient_dose_test.cpp
  engine/dose/uncertainty_test.cpp
  engine/exposure/profile_exposure_test.cpp
  engine/exposure/direct_table_test.cpp
  engine/exposure/posed_body_test.cpp
  engine/exposure/finite_results_property_test.cpp
  engine/pipeline/minute_pipeline_test.cpp
  engine/pipeline/table_warmer_test.cpp
  engine/visibility/visibility_test.cpp
  engine/visibility/view_factor_cache_test.cpp
  engine/visibility/view_factor_seed_test.cpp
  engine/visibility/occluders_test.cpp
  engine/visibility/groove_oracle_test.cpp
  engine/visibility/hemisphere_rays_test.cpp
  engine/visibility/ground_directions_test.cpp
  engine/geometry/mesh_io_test.cpp
  engine/geometry/mesh_ops_test.cpp
  engine/geometry/mannequin_test.cpp
  engine/geometry/makehuman_body_test.cpp
  engine/geometry/skinning_test.cpp
  engine/geometry/body_kind_test.cpp
  engine/render/render_test.cpp
)

# --- drivers/: register maps, line dialects, calibration, faults, ptys and loopback TCP, and
# pymodbus through /usr/bin/python3 as the independent Modbus peer ---
uvdose_gtest(drivers_tests LIBS uvdose_drivers nlohmann_json::nlohmann_json TIMEOUT 60 SOURCES
  drivers/register_map_test.cpp
  drivers/line_protocol_test.cpp
  drivers/calibration_test.cpp
  drivers/calibration_certificate_test.cpp
  drivers/presets_test.cpp
  drivers/sim/preset_map_test.cpp
  drivers/instrument_config_test.cpp
  drivers/sim/uv_model_test.cpp
  drivers/sim/faults_test.cpp
  drivers/instrument_fault_test.cpp
  drivers/pymodbus_interop_test.cpp
  drivers/serial_port_test.cpp
)

# --- store/, station/, archive/, expose/, campaign/ ---
uvdose_gtest(store_tests LIBS uvdose_store uvdose_station SOURCES
  store/store_test.cpp
  store/backup_rotation_test.cpp
  store/sqlite_test.cpp
  store/minute_journal_test.cpp
  store/day_replay_test.cpp
)
# The UV report (report/) over a real database written through store/.
uvdose_gtest(report_tests LIBS uvdose_report SOURCES report/uv_report_test.cpp)
uvdose_gtest(station_tests LIBS uvdose_station SOURCES station/daemon_config_test.cpp station/notification_targets_test.cpp)
# The archive bombs bound the readers' peak memory: ASan's quarantine of freed blocks (256 MB by
# default) would count as theirs, so it is kept small for these tests (use after free is still
# caught within the last 16 MB freed).
uvdose_gtest(archive_tests LIBS uvdose_archive ENVIRONMENT ASAN_OPTIONS=quarantine_size_mb=16 SOURCES
  archive/input_file_test.cpp
  archive/woudc_reader_test.cpp
  archive/bsrn_reader_test.cpp
  archive/toa5_reader_test.cpp
  archive/inexes_reader_test.cpp
  archive/archive_merge_test.cpp
)
uvdose_gtest(expose_tests LIBS uvdose_expose assimp::assimp SOURCES
  expose/expose_job_test.cpp
  expose/expose_report_test.cpp
  expose/expose_render_test.cpp
  expose/expose_uncertainty_test.cpp
)
uvdose_gtest(cli_tests LIBS uvdose_cli SOURCES
  cli/import_job_test.cpp
  cli/numeric_options_test.cpp
  cli/vernez_comparison_test.cpp
)
uvdose_gtest(campaign_tests LIBS uvdose_campaign TIMEOUT 300 SOURCES
  campaign/campaign_file_test.cpp
  campaign/plan_test.cpp
  campaign/shard_runner_test.cpp
  campaign/output_guard_test.cpp
  campaign/merge_summary_test.cpp
)

# --- daemon/: alerts, process plumbing, the HTTP API, the minute loop ---
uvdose_gtest(daemon_tests LIBS uvdose_daemon SOURCES
  daemon/alerts/delivery_test.cpp
  daemon/alerts/alert_rules_test.cpp
  daemon/process/process_test.cpp
  daemon/process/station_log_time_test.cpp
  daemon/http/http_api_test.cpp
  daemon/http/event_broker_test.cpp
  daemon/http/route_table_test.cpp
  daemon/http/api_routes_test.cpp
  daemon/http/map_renderer_test.cpp
  daemon/http/snapshot_png_test.cpp
  daemon/http/alert_routes_test.cpp
  daemon/http/body_routes_test.cpp
  daemon/http/history_routes_test.cpp
  daemon/http/body_cache_test.cpp
  daemon/loop/minute_loop_test.cpp
  daemon/loop/journal_checks_test.cpp
  daemon/loop/instrument_poller_test.cpp
  daemon/loop/storage_backlog_test.cpp
  daemon/loop/report_schedule_test.cpp
)

# --- the programs as processes ---
set(src ${PROJECT_SOURCE_DIR})
set(t ${CMAKE_CURRENT_SOURCE_DIR})
uvdose_process_test(cli.sun TIMEOUT 120 COST 22 COMMAND ${t}/cli/sun_cli_test.sh ${uvdose_bin} ${src})
uvdose_process_test(cli.uvdosed_version TIMEOUT 60 COMMAND ${t}/cli/uvdosed_version_test.sh ${uvdosed_bin})
uvdose_process_test(cli.geometry TIMEOUT 300 COMMAND ${t}/cli/geometry_cli_test.sh ${uvdose_bin})
uvdose_process_test(cli.expose_render TIMEOUT 300 COMMAND ${t}/cli/expose_render_cli_test.sh ${uvdose_bin})
uvdose_process_test(cli.expose_profiles TIMEOUT 300 COST 16 COMMAND ${t}/cli/expose_profiles_test.sh ${uvdose_bin} ${src})
uvdose_process_test(cli.import TIMEOUT 300 COMMAND ${t}/cli/import_cli_test.sh ${uvdose_bin})
# The synthetic archive samples of docs/samples/ are what their generator writes (issue 27).
uvdose_process_test(scripts.archive_samples TIMEOUT 120 COST 2 COMMAND ${t}/scripts/archive_samples_test.sh ${uvdose_bin} ${src})
# `uvdose report` from simulated minutes in a database: text, HTML (html.parser), PNG, bad input.
uvdose_process_test(cli.report TIMEOUT 120 COMMAND ${py} ${t}/cli/report_cli_test.py ${uvdose_bin} ${uvdosed_bin} ${src})
uvdose_process_test(cli.poll_and_simulate TIMEOUT 120 COMMAND ${t}/drivers/poll_cli_test.sh ${uvdose_bin} ${src})
uvdose_process_test(cli.instruments_and_presets TIMEOUT 120
  COMMAND ${t}/cli/instruments_cli_test.sh ${uvdose_bin} ${uvdosed_bin} ${src})
uvdose_process_test(daemon.cmake_install TIMEOUT 300 COMMAND ${t}/daemon/install_test.sh ${CMAKE_BINARY_DIR})
# packaging/: the manual pages and completions against the live options and the config parser;
# the .deb of this very tree (cpack on it, no other build), lintian and a dpkg --root install.
uvdose_process_test(packaging.manuals TIMEOUT 120
  COMMAND ${py} ${t}/packaging/manuals_test.py ${uvdose_bin} ${uvdosed_bin} ${CMAKE_BINARY_DIR} ${src})
uvdose_process_test(packaging.deb TIMEOUT 300 COST 50 COMMAND ${t}/packaging/deb_package_test.sh ${CMAKE_BINARY_DIR} ${src})
uvdose_process_test(systemd.unit_verifies TIMEOUT 120 COMMAND ${t}/daemon/systemd_verify_test.sh ${src}/systemd ${uvdosed_bin})
# uvdosed as a process: a simulated day end to end (against `uvdose expose`), kill -9, the one
# minute pipeline (daemon and expose agree per profile and local day, across zones and DST),
# signals and faults, full and vanished disks.
uvdose_process_test(daemon.e2e_day TIMEOUT 900 COST 39 COMMAND ${py} ${t}/daemon/daemon_e2e_test.py ${uvdosed_bin} ${uvdose_bin})
# kill -9 compares ten killed runs with an uninterrupted one to the bit: at 750x, a loaded machine
# changes which samples each minute gets, so no computing test runs beside it (waiting ones may).
uvdose_process_test(daemon.kill9_restart TIMEOUT 900 QUIET COST 125 COMMAND ${py} ${t}/daemon/daemon_kill_test.py ${uvdosed_bin})
uvdose_process_test(daemon.pipeline_equality TIMEOUT 900 COST 48
  COMMAND ${py} ${t}/daemon/pipeline_equality_test.py ${uvdosed_bin} ${uvdose_bin})
uvdose_process_test(daemon.process_signals_and_faults TIMEOUT 600 WAITS COST 60
  COMMAND ${py} ${t}/daemon/daemon_process_test.py ${uvdosed_bin} ${uvdose_bin})
uvdose_process_test(daemon.storage_faults TIMEOUT 600 WAITS COST 18 COMMAND ${py} ${t}/daemon/daemon_storage_faults_test.py ${uvdosed_bin})
# Issue 25: minutes stored ahead of the clock (simulated into tomorrow, then the system clock; a
# journal record from 2100), and a -wal deleted under the daemon followed by kill -9.
uvdose_process_test(daemon.clock_ahead TIMEOUT 600 WAITS COST 77
  COMMAND ${py} ${t}/daemon/daemon_clock_ahead_test.py ${uvdosed_bin} ${uvdose_bin})
# libstdc++'s regex automaton, instantiated by this test's std::regex, trips GCC 12's
# -Wmaybe-uninitialized at -O1 with the sanitizers (inside <bits/regex_automaton.h>, not in our code).
set_source_files_properties(daemon/http/route_table_test.cpp PROPERTIES COMPILE_OPTIONS -Wno-maybe-uninitialized)
uvdose_process_test(daemon.first_minute TIMEOUT 400 WAITS COST 64 COMMAND ${py} ${t}/daemon/daemon_first_minute_test.py ${uvdosed_bin})
uvdose_process_test(daemon.wal_loss TIMEOUT 300 WAITS COST 8 COMMAND ${py} ${t}/daemon/daemon_wal_loss_test.py ${uvdosed_bin})
# The web side: promtool on a live /metrics, the Prometheus and Grafana files of config/, the
# OpenAPI document against the running server, the C++ routes and docs/api.md.
uvdose_process_test(web.metrics_promtool TIMEOUT 400 COMMAND ${py} ${t}/daemon/metrics_promtool_test.py ${uvdosed_bin})
uvdose_process_test(config.prometheus_scrape TIMEOUT 60 COMMAND ${py} ${t}/config/prometheus_config_test.py ${src})
uvdose_process_test(config.prometheus_rules TIMEOUT 120 COMMAND ${py} ${t}/config/prometheus_rules_test.py ${src})
uvdose_process_test(config.grafana_dashboard TIMEOUT 400
  COMMAND ${py} ${t}/config/grafana_dashboard_test.py ${uvdosed_bin} ${src}/config/grafana/uvdose-dashboard.json)
uvdose_process_test(web.openapi_document TIMEOUT 600 COMMAND ${py} ${t}/daemon/openapi_test.py ${uvdosed_bin})
# The dashboard in headless chromium and a real one-node Slurm (slurm-wlm, munge) with no other
# computing test beside them; 200 HTTP clients against the minute loop's deadlines alone (they use
# more than a core); every command line of the README.
uvdose_process_test(web.dashboard_browser TIMEOUT 900 QUIET COST 116
  COMMAND ${py} ${t}/daemon/dashboard_browser_test.py ${uvdosed_bin} ${CMAKE_BINARY_DIR}/artefacts ${uvdose_bin})
uvdose_process_test(web.http_load TIMEOUT 900 SERIAL COST 66
  COMMAND ${py} ${t}/daemon/http_load_test.py ${uvdosed_bin} --json ${CMAKE_BINARY_DIR}/artefacts/http_load.json)
uvdose_process_test(cli.readme_commands TIMEOUT 900 COST 40
  COMMAND ${py} ${t}/daemon/readme_commands_test.py ${uvdose_bin} ${uvdosed_bin})
# Issue 27, item 3: every command line of docs/*.md, on the synthetic samples of docs/samples/;
# its own test (103 s wall, 125 s CPU in the dev build) so it runs beside the README's.
uvdose_process_test(cli.docs_commands TIMEOUT 900 COST 105
  COMMAND ${py} ${t}/daemon/docs_commands_test.py ${uvdose_bin} ${uvdosed_bin})
uvdose_process_test(campaign.slurm_array TIMEOUT 600 QUIET COST 16 COMMAND ${py} ${t}/campaign/slurm_campaign_test.py ${uvdose_bin} ${src})
set_tests_properties(campaign.slurm_array PROPERTIES SKIP_RETURN_CODE 77)
# Issue 25: two `campaign run` at once (the second refused by the output's lock), a killed run's
# stale lock, outputs that are not the campaign's.
uvdose_process_test(campaign.concurrent_runs TIMEOUT 600 COMMAND ${py} ${t}/campaign/campaign_lock_test.py ${uvdose_bin} ${src})

# The fuzz targets' corpora, replayed under ASan and UBSan.
add_subdirectory(fuzz)
