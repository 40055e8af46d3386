# daemon: uvdosed, the station daemon: its minute loop, HTTP server, alerts and process plumbing.
# The API's OpenAPI document goes into the binary; a change of the file configures again.
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/http/openapi.json)
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/http/openapi.json UVDOSE_OPENAPI_JSON)
configure_file(http/openapi_document.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/daemon/http/openapi_document.hpp @ONLY)
pkg_check_modules(SYSTEMD REQUIRED IMPORTED_TARGET libsystemd)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)

# uvdosed's parts: alerts, process plumbing, the minute loop and the HTTP server.
add_library(uvdose_daemon STATIC
  alerts/program_runner.cpp
  alerts/webhook.cpp
  alerts/outbox_worker.cpp
  alerts/alert_rules.cpp
  process/instance_lock.cpp
  process/systemd_notify.cpp
  process/station_log_time.cpp
  loop/clock_wait.cpp
  loop/instrument_poller.cpp
  loop/instrument_state.cpp
  loop/journal_checks.cpp
  loop/minute_loop.cpp
  loop/recovery.cpp
  loop/report_schedule.cpp
  loop/storage.cpp
  loop/storage_backlog.cpp
  loop/snapshot.cpp
  http/api_json.cpp
  http/api_routes.cpp
  http/snapshot_png.cpp
  http/body_cache.cpp
  http/route_table.cpp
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
target_link_libraries(uvdose_daemon PUBLIC uvdose_report uvdose_station uvdose_store uvdose_engine uvdose_drivers
  tomlplusplus::tomlplusplus PkgConfig::SYSTEMD PkgConfig::HTTPLIB nlohmann_json::nlohmann_json spdlog::spdlog fmt::fmt
  Threads::Threads)

uvdose_precompile(uvdose_daemon <httplib.h> <nlohmann/json.hpp> <spdlog/spdlog.h> <fmt/format.h>)

add_executable(uvdosed uvdosed_main.cpp)
target_link_libraries(uvdosed PRIVATE uvdose_daemon uvdose_help_export)

install(TARGETS uvdosed RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# The dashboard; the rest of the installed layout (configuration, systemd, documents, manual
# pages) and the .deb are packaging/'s.
install(DIRECTORY web/ DESTINATION ${CMAKE_INSTALL_DATADIR}/uvdose/web)
# Where uvdosed looks for the dashboard when http.static_dir is not set.
target_compile_definitions(uvdose_daemon PUBLIC
  UVDOSE_INSTALLED_WEB_DIR="${CMAKE_INSTALL_FULL_DATADIR}/uvdose/web"
  UVDOSE_SOURCE_WEB_DIR="${CMAKE_CURRENT_SOURCE_DIR}/web")
