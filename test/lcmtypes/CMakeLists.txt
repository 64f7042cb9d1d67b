# The message set: a round trip of every type in Release.
add_executable(test_lcmtypes test_messages.cpp)
target_link_libraries(test_lcmtypes PRIVATE glint_lcmtypes GTest::gtest_main)
gtest_discover_tests(test_lcmtypes DISCOVERY_TIMEOUT 30)

# The pre-decode check under fuzzing (10^4 cases per type; the benchmark below runs 10^6).
add_executable(test_fuzz_decode test_fuzz_decode.cpp)
target_link_libraries(test_fuzz_decode PRIVATE glint_lcmtypes GTest::gtest_main)
gtest_discover_tests(test_fuzz_decode DISCOVERY_TIMEOUT 30)

if(GLINT_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_executable(bench_fuzz_decode bench_fuzz_decode.cpp)
  target_link_libraries(bench_fuzz_decode PRIVATE glint_lcmtypes benchmark::benchmark)
endif()

# A new count without a declared maximum stops the build and names it.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME lcmtypes.GeneratorRefusesACountWithoutMaximum
         COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/lcmtypes/gen_checks.py
                 ${CMAKE_CURRENT_BINARY_DIR}/unbounded_checks.hpp ${PROJECT_SOURCE_DIR}/lcmtypes/limits.yaml
                 ${CMAKE_CURRENT_SOURCE_DIR}/data/unbounded_t.lcm)
set_tests_properties(lcmtypes.GeneratorRefusesACountWithoutMaximum PROPERTIES
                     PASS_REGULAR_EXPRESSION "unbounded_t: the count num_items has no maximum")
