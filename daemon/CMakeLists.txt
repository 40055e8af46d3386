# daemon: the uvdose command-line tool and the uvdosed daemon.
configure_file(version.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/daemon/version.hpp @ONLY)

add_library(uvdose_cli STATIC
  cli/cmd_sun.cpp
  cli/cmd_mannequin.cpp
  cli/cmd_viewfactors.cpp
  config/station_config.cpp
)
target_include_directories(uvdose_cli PUBLIC ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(uvdose_cli PUBLIC uvdose_engine tomlplusplus::tomlplusplus CLI11::CLI11 nlohmann_json::nlohmann_json spdlog::spdlog fmt::fmt)

add_executable(uvdose cli/main.cpp)
target_link_libraries(uvdose PRIVATE uvdose_cli)

add_executable(uvdosed uvdosed_main.cpp)
target_link_libraries(uvdosed PRIVATE uvdose_cli)

install(TARGETS uvdose uvdosed RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# `uvdose expose`: the dose of a profile over a file of minute records (the daemon's code path).
target_sources(uvdose_cli PRIVATE cli/expose_job.cpp cli/cmd_expose.cpp)
# `uvdose expose` pictures: PLY with vertex colours and PNG views of the total dose (engine/render).
target_sources(uvdose_cli PRIVATE cli/expose_render.cpp)
