# daemon: the uvdose command-line tool and the uvdosed daemon.
configure_file(version.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/daemon/version.hpp @ONLY)
# The API's OpenAPI document goes into the binary; a change of the file configures again.
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/http/openapi.json)
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/http/openapi.json UVDOSE_OPENAPI_JSON)
configure_file(http/openapi_document.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/daemon/http/openapi_document.hpp @ONLY)
find_package(SQLite3 REQUIRED)
pkg_check_modules(SYSTEMD REQUIRED IMPORTED_TARGET libsystemd)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)

# The daemon's parts (configuration, storage, alerts, process plumbing), shared by both programs.
add_library(uvdose_daemon STATIC
  config/station_config.cpp
  store/sqlite.cpp
  store/store.cpp
  store/minute_journal.cpp
  alerts/program_runner.cpp
  alerts/webhook.cpp
  alerts/outbox_worker.cpp
  alerts/alert_rules.cpp
  process/instance_lock.cpp
  process/systemd_notify.cpp
  config/daemon_config.cpp
  loop/clock_wait.cpp
  loop/instrument_poller.cpp
  loop/minute_loop.cpp
  loop/recovery.cpp
  loop/storage.cpp
  loop/snapshot.cpp
  loop/minute_row.cpp
  loop/day_replay.cpp
  http/api_json.cpp
  http/api_routes.cpp
  http/alert_routes.cpp
  http/body_routes.cpp
  http/history_routes.cpp
  http/event_broker.cpp
  http/guarded_server.cpp
  http/http_server.cpp
  http/map_renderer.cpp
  http/metrics_text.cpp
)
target_include_directories(uvdose_daemon PUBLIC ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(uvdose_daemon PUBLIC uvdose_engine uvdose_drivers tomlplusplus::tomlplusplus SQLite::SQLite3
  PkgConfig::SYSTEMD PkgConfig::HTTPLIB nlohmann_json::nlohmann_json spdlog::spdlog fmt::fmt Threads::Threads)

add_library(uvdose_cli STATIC
  cli/cmd_sun.cpp
  cli/cmd_backup.cpp
  cli/cmd_mannequin.cpp
  cli/cmd_viewfactors.cpp
)
target_include_directories(uvdose_cli PUBLIC ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(uvdose_cli PUBLIC uvdose_daemon uvdose_engine CLI11::CLI11 nlohmann_json::nlohmann_json spdlog::spdlog fmt::fmt)
# Instruments (issue 4): `uvdose poll` and `uvdose simulate-instrument`.
target_sources(uvdose_cli PRIVATE cli/cmd_poll.cpp cli/cmd_simulate.cpp cli/cmd_simulate_minutes.cpp)
target_link_libraries(uvdose_cli PUBLIC uvdose_drivers)

add_executable(uvdose cli/main.cpp)
target_link_libraries(uvdose PRIVATE uvdose_cli)

add_executable(uvdosed uvdosed_main.cpp)
target_link_libraries(uvdosed PRIVATE uvdose_cli)

install(TARGETS uvdose uvdosed RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# Installed layout: programs, the dashboard, the default configuration and profiles, systemd.
install(DIRECTORY web/ DESTINATION ${CMAKE_INSTALL_DATADIR}/uvdose/web)
install(FILES ${PROJECT_SOURCE_DIR}/config/uvdosed.toml DESTINATION ${CMAKE_INSTALL_SYSCONFDIR}/uvdose)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/config/profiles DESTINATION ${CMAKE_INSTALL_SYSCONFDIR}/uvdose)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/config/examples DESTINATION ${CMAKE_INSTALL_DATADIR}/uvdose)
# The unit names /usr/bin and /etc (a package's prefix); an install elsewhere gets its own paths.
file(READ ${PROJECT_SOURCE_DIR}/systemd/uvdosed.service unit_text)
string(REPLACE "/usr/bin/uvdosed" "${CMAKE_INSTALL_FULL_BINDIR}/uvdosed" unit_text "${unit_text}")
string(REPLACE "/etc/uvdose/" "${CMAKE_INSTALL_FULL_SYSCONFDIR}/uvdose/" unit_text "${unit_text}")
string(REPLACE "/usr/share/doc/uvdose/" "${CMAKE_INSTALL_FULL_DOCDIR}/" unit_text "${unit_text}")
file(GENERATE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/uvdosed.service CONTENT "${unit_text}")
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/systemd/uvdosed.service)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/uvdosed.service DESTINATION lib/systemd/system)
install(FILES ${PROJECT_SOURCE_DIR}/README.md ${PROJECT_SOURCE_DIR}/docs/instruments.md ${PROJECT_SOURCE_DIR}/docs/profiles.md
        ${PROJECT_SOURCE_DIR}/docs/performance.md DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(FILES ${PROJECT_SOURCE_DIR}/systemd/uvdose.sysusers DESTINATION lib/sysusers.d RENAME uvdose.conf)
# Where uvdosed looks for the dashboard when http.static_dir is not set.
target_compile_definitions(uvdose_daemon PUBLIC
  UVDOSE_INSTALLED_WEB_DIR="${CMAKE_INSTALL_FULL_DATADIR}/uvdose/web"
  UVDOSE_SOURCE_WEB_DIR="${CMAKE_CURRENT_SOURCE_DIR}/web")
# `uvdose expose`: the dose of a profile over a file of minute records (the daemon's code path).
target_sources(uvdose_cli PRIVATE cli/expose_job.cpp cli/cmd_expose.cpp)
# `uvdose expose` pictures: PLY with vertex colours and PNG views of the total dose (engine/render).
target_sources(uvdose_cli PRIVATE cli/expose_render.cpp)
# Station archives (issue 15): readers of WOUDC, BSRN, TOA5, InExEs and uvdose CSV files, the
# minute grid and the merge of many files; `uvdose import`, and the same readers behind `expose`.
find_package(ZLIB REQUIRED)
add_library(uvdose_archive STATIC
  archive/input_file.cpp
  archive/fields.cpp
  archive/archive_reader.cpp
  archive/stamp_intervals.cpp
  archive/minute_grid.cpp
  archive/archive_merge.cpp
  archive/woudc_reader.cpp
  archive/bsrn_reader.cpp
  archive/toa5_reader.cpp
  archive/inexes_reader.cpp
  archive/minute_csv_reader.cpp
)
target_include_directories(uvdose_archive PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(uvdose_archive PUBLIC uvdose_engine ZLIB::ZLIB nlohmann_json::nlohmann_json fmt::fmt)
target_sources(uvdose_cli PRIVATE cli/archive_options.cpp cli/import_job.cpp cli/import_doses.cpp cli/cmd_import.cpp cli/expose_report.cpp)
target_link_libraries(uvdose_cli PUBLIC uvdose_archive)
# Campaigns (issue 16): many stations x years x profiles as shards of `uvdose expose`'s job,
# run by Slurm job arrays or the local runner, then merged.
target_sources(uvdose_cli PRIVATE
  campaign/campaign_file.cpp
  campaign/manifest.cpp
  campaign/shard_hash.cpp
  campaign/cost_model.cpp
  campaign/slurm_script.cpp
  campaign/plan.cpp
  campaign/shard_state.cpp
  campaign/shard_runner.cpp
  campaign/local_runner.cpp
  campaign/merge.cpp
  campaign/status.cpp
  cli/cmd_campaign.cpp
)
