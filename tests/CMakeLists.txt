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

# Dose side of the exposure engine: sky components, profiles, dose accumulation, ProfileExposure
# (against an analytic test double of PosedBody), and the `uvdose expose` job.
add_executable(dose_tests
  engine/sky_derive_test.cpp
  engine/profile_test.cpp
  engine/dose_accumulator_test.cpp
  engine/profile_exposure_test.cpp
  cli/expose_job_test.cpp
)
target_link_libraries(dose_tests PRIVATE uvdose_engine uvdose_cli GTest::gtest_main)
target_compile_definitions(dose_tests PRIVATE UVDOSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(dose_tests DISCOVERY_TIMEOUT 60)
# Geometry side of issue 3: meshes, mannequin, Embree visibility, PosedBody, renders.
add_executable(geometry_tests
  engine/geometry/visibility_test.cpp
  engine/geometry/mesh_io_test.cpp
  engine/geometry/mannequin_test.cpp
  engine/geometry/posed_body_test.cpp
)
target_include_directories(geometry_tests PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(geometry_tests PRIVATE uvdose_engine GTest::gtest_main)
target_compile_definitions(geometry_tests PRIVATE UVDOSE_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
gtest_discover_tests(geometry_tests DISCOVERY_TIMEOUT 60)
add_test(NAME cli.geometry COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/geometry_cli_test.sh $<TARGET_FILE:uvdose>)
# One topology for all mannequin postures (branch topology): the skinning unit tests, and
# `uvdose expose` over every shipped profile.
target_sources(geometry_tests PRIVATE engine/geometry/skinning_test.cpp)
add_test(NAME cli.expose_profiles COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/expose_profiles_test.sh $<TARGET_FILE:uvdose>
         ${PROJECT_SOURCE_DIR})
