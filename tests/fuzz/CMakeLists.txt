# libFuzzer targets, one per parser of outside input (issue 11), each with its seed corpus in
# corpus/<target>/. Two builds of the same sources:
# - the 'fuzz' preset (clang 14, UVDOSE_BUILD_FUZZ): libFuzzer's main, mutations by scripts/run-fuzz
#   (`make fuzz`); the 'uvdose_fuzzers' target builds them and only the libraries they link;
# - the test tree (UVDOSE_BUILD_TESTS, GCC with ASan and UBSan): the standalone main of
#   standalone_main.cpp, and a test per target that replays its corpus, so `make test` checks
#   every committed input without compiling the libraries a second time.
if(UVDOSE_BUILD_FUZZ)
  add_custom_target(uvdose_fuzzers)
endif()

# uvdose_fuzzer(NAME LIBS lib...): NAME.cpp as a libFuzzer target or a corpus-replay test.
function(uvdose_fuzzer name)
  cmake_parse_arguments(FUZZ "" "" "LIBS" ${ARGN})
  if(UVDOSE_BUILD_FUZZ)
    add_executable(${name} ${name}.cpp)
    target_link_options(${name} PRIVATE -fsanitize=fuzzer)
    add_dependencies(uvdose_fuzzers ${name})
  else()
    add_executable(${name} ${name}.cpp standalone_main.cpp)
    add_test(NAME fuzz.corpus.${name} COMMAND ${name} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
    set_tests_properties(fuzz.corpus.${name} PROPERTIES LABELS "unit;fuzz" TIMEOUT 300 RESOURCE_GROUPS cpus:1
      ENVIRONMENT "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/lsan.supp;ASAN_OPTIONS=allocator_may_return_null=1")
  endif()
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE ${FUZZ_LIBS})
endfunction()

uvdose_fuzzer(fuzz_daemon_config LIBS uvdose_station)
target_compile_definitions(fuzz_daemon_config PRIVATE UVDOSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
uvdose_fuzzer(fuzz_profile LIBS uvdose_engine spdlog::spdlog)
uvdose_fuzzer(fuzz_expose_csv LIBS uvdose_expose)
uvdose_fuzzer(fuzz_archive_readers LIBS uvdose_archive)
uvdose_fuzzer(fuzz_mesh_io LIBS uvdose_geometry)
uvdose_fuzzer(fuzz_register_map LIBS uvdose_drivers)
uvdose_fuzzer(fuzz_line_framer LIBS uvdose_drivers)
uvdose_fuzzer(fuzz_modbus_answer LIBS uvdose_drivers)
uvdose_fuzzer(fuzz_calibration_certificate LIBS uvdose_drivers)
uvdose_fuzzer(fuzz_http_router LIBS uvdose_daemon)
uvdose_fuzzer(fuzz_minute_journal LIBS uvdose_daemon)
