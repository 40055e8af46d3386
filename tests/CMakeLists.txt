# Test suite: GoogleTest units per source folder, plus process tests of the programs.
find_package(GTest REQUIRED)
include(GoogleTest)

add_executable(engine_tests
  engine/solar_spa_test.cpp
  engine/solar_reference_test.cpp
  engine/solar_extremes_test.cpp
  engine/time_test.cpp
)
target_link_libraries(engine_tests PRIVATE uvdose_engine GTest::gtest_main)
target_compile_definitions(engine_tests PRIVATE UVDOSE_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
gtest_discover_tests(engine_tests DISCOVERY_TIMEOUT 60)

add_test(NAME cli.sun COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/sun_cli_test.sh $<TARGET_FILE:uvdose>
         ${PROJECT_SOURCE_DIR})
add_test(NAME cli.uvdosed_version COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/uvdosed_version_test.sh
         $<TARGET_FILE:uvdosed>)

# --- daemon: storage, alerts delivery, process plumbing ---
add_executable(daemon_tests
  daemon/store_test.cpp
  daemon/alerts_delivery_test.cpp
  daemon/process_test.cpp
  daemon/http_api_test.cpp
)
target_link_libraries(daemon_tests PRIVATE uvdose_daemon GTest::gtest_main)
gtest_discover_tests(daemon_tests DISCOVERY_TIMEOUT 60)
add_test(NAME systemd.unit_verifies COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/daemon/systemd_verify_test.sh
         ${PROJECT_SOURCE_DIR}/systemd $<TARGET_FILE:uvdosed>)
